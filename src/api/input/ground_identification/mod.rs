//! A site's ground identified from its measured TM_L: the body of `POST /ground/identify` (and,
//! as it is shared, of the sites of requests that identify their ground), its parse into a
//! domain problem, and the answer made of a domain identification.

pub mod answer;
pub mod dto;
pub mod parse;
