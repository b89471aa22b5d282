//! HTTP plumbing that knows no endpoint: problems, bodies, limits, access control, route rules,
//! negotiation, the SVG writer, and the frame and canonical request of the HTML reports.

pub mod allowed_methods;
pub mod auth;
pub mod body;
pub mod body_problems;
pub mod canonical_request;
pub mod csv;
pub mod exclusive_fields;
pub mod html_report;
pub mod limits;
pub mod negotiation;
pub mod problem;
pub mod query_string;
pub mod route_rules;
pub mod serde_wording;
pub mod strict_json;
pub mod svg;
pub mod typed_answer;
