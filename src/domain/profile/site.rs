//! Site profiles: a caller's own track, ground, distance and building, computed on demand with
//! the track–ground model.

use std::time::Instant;

use super::builder::{MissingBuildingBand, ProfileIdentity, assemble};
use super::site_model::SiteModel;
use super::{SITE_MODEL_VERSION, WeightingProfile};
use crate::domain::building::BuildingTerms;
use crate::domain::ground::LineLength;
use crate::domain::track_ground::DeadlinePassed;
use crate::domain::weighting::WmConvention;

/// Why a site profile was not made.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SiteProfileError {
    #[error(transparent)]
    MissingBuildingBand(#[from] MissingBuildingBand),
    #[error(transparent)]
    DeadlinePassed(#[from] DeadlinePassed),
}

/// The profile `site@4` (`SITE_MODEL_VERSION`) for a site model, receiver distance, building
/// terms and W_m convention, over 1–250 Hz.
pub fn site_profile(
    model: &SiteModel,
    distance_m: f64,
    building: &BuildingTerms,
    wm_convention: WmConvention,
    threads: usize,
    deadline: Option<Instant>,
) -> Result<WeightingProfile, SiteProfileError> {
    let started = Instant::now();
    let tm_l = model.line_transfer_mobility(distance_m, threads, deadline)?;
    assemble(
        ProfileIdentity {
            id: "site",
            version: SITE_MODEL_VERSION,
            description: "A site described in the request: its track and ground through the \
                track–ground model, its receiver distance and building terms; W_m in the \
                request's convention (default the W_m curve, as paper Eq. 3) and A-weighting.",
            limitations: "TM_L comes from this service's 2.5-D track–ground model (rails as one \
                beam at the track centre, smeared supports, uniform stress across the loaded \
                strip). Outside 4–80 Hz the nominal C_b^vib is held, unless given.",
            distance_m,
            line_length: LineLength::Infinite,
            site: Some(model.clone()),
            wm_convention,
        },
        &tm_l,
        "Computed by this service's 2.5-D track–ground model for the site of the request \
            (docs/ground-model.md)."
            .into(),
        building,
        started,
    )
    .map_err(SiteProfileError::from)
}
