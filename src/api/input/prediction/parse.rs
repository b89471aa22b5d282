//! The `POST /transfer-mobility/predict` use case: a site through the track–ground model.

use crate::domain::bands::Band;
use crate::domain::profile::profile_bands;
use crate::domain::track_ground::Site;

use crate::api::http::problem::ApiError;
use crate::api::input::parser::Parser;
use crate::api::input::prediction::dto::{ParametersUsed, PredictRequest};
use crate::api::input::site::echo;
use crate::api::input::site::parse as site;

/// Most receiver distances in one request.
pub(crate) const MAX_DISTANCES: usize = 10;

pub struct ParsedPredict {
    pub site: Site,
    pub bands: Vec<Band>,
    pub averaging: crate::domain::track_ground::BandAveraging,
    pub used: ParametersUsed,
}

pub fn parse(request: &PredictRequest) -> Result<ParsedPredict, ApiError> {
    let mut parser = Parser::default();
    let track = site::track(&mut parser, request.track.as_ref(), "/track");
    let ground = site::ground(&mut parser, request.ground.as_ref(), "/ground");
    let averaging = site::averaging(
        &mut parser,
        request.band_averaging,
        request.frequencies_per_band,
        "/",
    );
    if request.distances_m.is_empty() || request.distances_m.len() > MAX_DISTANCES {
        parser.error(
            "/distances_m",
            format!(
                "give 1 to {MAX_DISTANCES} distances, got {}",
                request.distances_m.len()
            ),
        );
    }
    let listed = request.distances_m.len().min(MAX_DISTANCES);
    site::receiver_distances(&mut parser, &request.distances_m[..listed], "/distances_m");
    let bands = match &request.bands_hz {
        None => profile_bands(),
        Some(list) => {
            if list.is_empty() {
                parser.error("/bands_hz", "list at least one band, or leave it out");
            }
            let mut bands = Vec::new();
            for (i, &f) in list.iter().enumerate() {
                match Band::from_frequency(f) {
                    Ok(band) if bands.contains(&band) => {
                        parser.error(format!("/bands_hz/{i}"), format!("{band} is listed twice"))
                    }
                    Ok(band) => bands.push(band),
                    Err(error) => parser.error(format!("/bands_hz/{i}"), error.to_string()),
                }
            }
            bands.sort();
            bands
        }
    };
    let coupling = site::coupling(&mut parser, track.as_ref(), request.coupling, "/coupling");
    let parsed = match (track, ground, averaging) {
        (Some(track), Some(ground), Some(averaging)) => {
            let (band_averaging, frequencies_per_band) = echo::averaging_echo(averaging);
            Some(ParsedPredict {
                used: ParametersUsed {
                    track: echo::track_echo(&track),
                    ground: echo::ground_echo(&ground),
                    distances_m: request.distances_m.clone(),
                    bands_hz: bands.iter().map(|b| b.nominal_hz()).collect(),
                    band_averaging,
                    frequencies_per_band,
                    coupling: echo::coupling_echo(coupling),
                },
                site: Site {
                    track,
                    ground,
                    coupling,
                },
                bands,
                averaging,
            })
        }
        _ => None,
    };
    parser.finish(parsed)
}
