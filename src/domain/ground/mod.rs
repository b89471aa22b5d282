//! Ground models: transfer mobilities from first principles.

pub mod halfspace;
pub mod line_source;

pub use halfspace::{HalfSpace, HalfSpaceError, LambDiscretisation, SurfaceGreen};
pub use line_source::{LineLength, line_transfer_mobility};
