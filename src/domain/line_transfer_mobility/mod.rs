//! Line-source transfer mobility TM_L from measured point-source transfer mobilities TM_P
//! (method §6.3; FTA/FRA detailed procedure): directly from impacts along the track, or from a
//! regression of TM_P on distance integrated over a line.

pub mod from_impacts;
pub mod regression;

pub use from_impacts::{Impact, ImpactError, LineFromImpacts, line_from_impacts};
pub use regression::{
    BandFit, RegressionError, RegressionLine, RegressionPoint, RegressionRequest,
    line_from_regression,
};
