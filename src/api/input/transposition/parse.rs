//! Measurement sites and the transposition target parsed: each site's track and coupling, and
//! its ground given or to be identified (the identification runs with the request's models).

use crate::domain::ground::LayeredGround;
use crate::domain::track::Track;
use crate::domain::track_ground::StripCoupling;

use crate::api::input::ground_identification::dto::IdentifyRequest;
use crate::api::input::ground_identification::parse::{
    IdentifyPointers, ParsedIdentify, identify_request,
};
use crate::api::input::parser::Parser;
use crate::api::input::site::parse as site;
use crate::api::input::transposition::dto::{
    IdentifyOptions, MeasurementSite, SiteGround, TranspositionTarget,
};

/// Where a site's ground comes from.
// One per site: its size does not matter.
#[allow(clippy::large_enum_variant)]
pub enum GroundSource {
    Given(LayeredGround),
    Identify(Box<ParsedIdentify>),
}

/// A measurement site in domain terms, with where it was given.
pub struct ParsedMeasurementSite {
    pub track: Track,
    pub coupling: StripCoupling,
    pub ground: GroundSource,
    pub pointer: String,
}

/// The site every force density is transposed to.
pub enum ParsedTarget {
    /// The nominal profile's site.
    Nominal,
    /// One of the request's sites, by index.
    Site(usize),
    Described(Box<ParsedMeasurementSite>),
}

/// The site given at `pointer`.
pub(crate) fn measurement_site(
    parser: &mut Parser,
    given: &MeasurementSite,
    pointer: &str,
) -> Option<ParsedMeasurementSite> {
    let track = site::track(parser, given.track.as_ref(), &format!("{pointer}/track"));
    let coupling = site::coupling(
        parser,
        track.as_ref(),
        given.coupling,
        &format!("{pointer}/coupling"),
    );
    if let Some(track) = &track
        && track.rail().is_none()
    {
        parser.error(
            format!("{pointer}/track"),
            "vehicles were measured running on a track: this site has track `none`",
        );
        return None;
    }
    // An identification parses the track again: only a track without errors, so that each
    // error is reported once.
    let track = track?;
    let ground = ground_source(parser, given, pointer)?;
    Some(ParsedMeasurementSite {
        track,
        coupling,
        ground,
        pointer: pointer.to_string(),
    })
}

/// Whether a site's ground is to be identified from its TM_L (`"identify"`, the identify object,
/// or TM_L given without a ground).
pub(crate) fn identifies_ground(given: &MeasurementSite) -> bool {
    matches!(
        (&given.ground, &given.line_transfer_mobilities),
        (
            Some(SiteGround::Identify(_) | SiteGround::IdentifyWith(_)),
            _
        ) | (None, Some(_))
    )
}

/// What identifies a ground, given at a site whose ground is not identified: an error each
/// (whether any was).
pub(crate) fn refuse_identification_data(
    parser: &mut Parser,
    given: &MeasurementSite,
    pointer: &str,
) -> bool {
    if given.line_transfer_mobilities.is_some() {
        parser.error(
            format!("{pointer}/line_transfer_mobilities"),
            "the site's TM_L identify its ground, and this site gives its ground: give \
             `\"ground\": \"identify\"`, or leave the TM_L out",
        );
    }
    if given.rayleigh_dispersion.is_some() {
        parser.error(
            format!("{pointer}/rayleigh_dispersion"),
            "a dispersion curve is fitted when the site's ground is identified from its TM_L: \
             give `line_transfer_mobilities` too, or leave the curve out",
        );
    }
    given.line_transfer_mobilities.is_some() || given.rayleigh_dispersion.is_some()
}

/// Where the ground of the site at `pointer` comes from: given (parsed here), or to be
/// identified from its TM_L (the identification parsed, not run).
pub(crate) fn ground_source(
    parser: &mut Parser,
    given: &MeasurementSite,
    pointer: &str,
) -> Option<GroundSource> {
    let measured = &given.line_transfer_mobilities;
    let options = match (&given.ground, measured) {
        (Some(SiteGround::Identify(_)), _) | (None, Some(_)) => Some(IdentifyOptions::default()),
        (Some(SiteGround::IdentifyWith(with)), _) => Some(with.identify),
        (Some(SiteGround::Given(_)), Some(_)) => {
            refuse_identification_data(parser, given, pointer);
            return None;
        }
        (Some(SiteGround::Given(_)) | None, None) => {
            if refuse_identification_data(parser, given, pointer) {
                return None;
            }
            None
        }
    };
    let ground = match (options, measured) {
        (None, _) => {
            let given_ground = match &given.ground {
                Some(SiteGround::Given(ground)) => Some(ground),
                _ => None,
            };
            let ground = site::ground(parser, given_ground, &format!("{pointer}/ground"))?;
            GroundSource::Given(ground)
        }
        (Some(_), None) => {
            parser.error(
                format!("{pointer}/line_transfer_mobilities"),
                "identifying the site's ground needs its TM_L measured at one or more distances",
            );
            return None;
        }
        (Some(options), Some(measurements)) => {
            let request = IdentifyRequest {
                track: given.track.clone(),
                coupling: given.coupling,
                measurements: measurements.clone(),
                rayleigh_dispersion: given.rayleigh_dispersion.clone(),
                model: options.model,
                fixed: options.fixed,
                bounds: options.bounds,
                predict_distances_m: None,
            };
            let at = IdentifyPointers {
                site: pointer.to_string(),
                measurements: format!("{pointer}/line_transfer_mobilities"),
                dispersion: format!("{pointer}/rayleigh_dispersion"),
                options: format!("{pointer}/ground/identify"),
            };
            GroundSource::Identify(Box::new(identify_request(parser, &request, &at)?))
        }
    };
    Some(ground)
}

/// The transposition target at `pointer`: `nominal`, a site id of `site_ids`, or a site.
pub fn target(
    parser: &mut Parser,
    given: &TranspositionTarget,
    site_ids: &[&str],
    pointer: &str,
) -> Option<ParsedTarget> {
    match given {
        TranspositionTarget::Named(name) if name == "nominal" => Some(ParsedTarget::Nominal),
        TranspositionTarget::Named(name) => match site_ids.iter().position(|id| id == name) {
            Some(index) => Some(ParsedTarget::Site(index)),
            None => {
                parser.error(
                    pointer,
                    format!(
                        "\"{name}\" is neither \"nominal\" nor a site of `sites` (known: {})",
                        site_ids.join(", ")
                    ),
                );
                None
            }
        },
        TranspositionTarget::Site(site) => measurement_site(parser, site, pointer)
            .map(|parsed| ParsedTarget::Described(Box::new(parsed))),
    }
}
