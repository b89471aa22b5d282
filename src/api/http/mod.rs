//! HTTP plumbing that knows no endpoint: problems, bodies, limits, route rules, the pooled
//! handler and the SVG writer.

pub mod allowed_methods;
pub mod body;
pub mod csv;
pub mod exclusive_fields;
pub mod limits;
pub mod negotiation;
pub mod pooled;
pub mod problem;
pub mod query_string;
pub mod route_rules;
pub mod strict_json;
pub mod svg;
