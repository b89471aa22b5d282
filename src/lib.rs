//! tvi-service: the track-independent vehicle indicator (TVI) of railway vehicles.

pub mod domain;
