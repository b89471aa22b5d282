//! Measurement sites and the transposition target as requests give them.

use serde::{Deserialize, Deserializer, Serialize, de};
use serde_json::Value;
use utoipa::ToSchema;

use crate::api::http::problem::excerpt;
use crate::api::http::strict_json::strict_from_value;

use crate::api::input::ground_identification::dto::{
    BoundsInput, DispersionCurve, FixedInput, GroundModelInput, MeasuredMobility,
};
use crate::api::input::site::dto::{CouplingInput, GroundInput, TrackInput};

/// A site where vehicles were measured: its track, and its ground given or identified from the
/// site's measured TM_L (as `POST /ground/identify` does).
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"track": {"type": "ballasted", "railpad_stiffness_n_m": 40e6}, "ground": "identify", "line_transfer_mobilities": [{"distance_m": 8, "line_transfer_mobility": {"frequencies_hz": [10, 12.5, 16, 20], "levels_db": [-139.5, -137.9, -136.6, -135.9]}}]}))]
pub struct MeasurementSite {
    /// Default the ballasted track of paper Table 2.
    #[serde(default)]
    pub track: Option<TrackInput>,
    #[serde(default)]
    pub coupling: Option<CouplingInput>,
    /// A ground as `POST /transfer-mobility/predict` takes it, or `"identify"` (the default when
    /// `line_transfer_mobilities` are given; else the paper's medium soil), or
    /// `{"identify": {"model": ..., "fixed": ..., "bounds": ...}}`.
    #[serde(default)]
    pub ground: Option<SiteGround>,
    /// TM_L measured at the site at 1 to 10 distances, for `"identify"`.
    #[serde(default)]
    pub line_transfer_mobilities: Option<Vec<MeasuredMobility>>,
    /// The site's Rayleigh-wave dispersion curve, fitted with its TM_L when its ground is
    /// identified.
    #[serde(default)]
    pub rayleigh_dispersion: Option<DispersionCurve>,
}

/// A site's ground: identified from its TM_L, or given.
#[derive(Clone, Debug, PartialEq, Serialize, ToSchema)]
#[serde(untagged)]
pub enum SiteGround {
    Identify(IdentifyKeyword),
    IdentifyWith(IdentifyWith),
    Given(GroundInput),
}

/// Read by what the value is (a string, an object with `identify`, another object), so that a
/// malformed ground gets its own field's message rather than serde's "did not match any
/// variant" of an untagged enum.
impl<'de> Deserialize<'de> for SiteGround {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        match Value::deserialize(deserializer)? {
            Value::String(word) if word == "identify" => {
                Ok(SiteGround::Identify(IdentifyKeyword::Identify))
            }
            Value::String(word) => Err(de::Error::custom(format_args!(
                "`{}` is not a ground: give \"identify\", {{\"identify\": {{\"model\": ...}}}}, or a \
                 ground as POST /transfer-mobility/predict takes it",
                excerpt(&word, 40)
            ))),
            value @ Value::Object(_) if value.get("identify").is_some() => {
                strict_from_value(value).map(SiteGround::IdentifyWith)
            }
            value @ Value::Object(_) => strict_from_value(value).map(SiteGround::Given),
            _ => Err(de::Error::custom(
                "a ground is \"identify\", {\"identify\": {...}}, or an object of a ground's terms",
            )),
        }
    }
}

/// `"identify"`: the ground identified from the site's `line_transfer_mobilities` with the
/// defaults of `POST /ground/identify`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
pub enum IdentifyKeyword {
    #[serde(rename = "identify")]
    Identify,
}

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct IdentifyWith {
    pub identify: IdentifyOptions,
}

/// How to identify a site's ground, as in `POST /ground/identify`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct IdentifyOptions {
    #[serde(default)]
    pub model: Option<GroundModelInput>,
    #[serde(default)]
    pub fixed: Option<FixedInput>,
    #[serde(default)]
    pub bounds: Option<BoundsInput>,
}

/// Every measured force density corrected band by band by L_F,model(to) − L_F,model(its site)
/// of its vehicle's `transposition_model`.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct TranspositionInput {
    /// `"nominal"` (the ballasted track of Table 2 on the medium soil, the nominal profile's
    /// site), the id of one of `sites`, or a site described as `sites` are.
    pub to: TranspositionTarget,
}

#[derive(Clone, Debug, PartialEq, Serialize, ToSchema)]
#[serde(untagged)]
pub enum TranspositionTarget {
    /// `"nominal"` or a site id.
    Named(String),
    Site(Box<MeasurementSite>),
}

/// A name or a site, the site's own field named when it is malformed.
impl<'de> Deserialize<'de> for TranspositionTarget {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        match Value::deserialize(deserializer)? {
            Value::String(name) => Ok(TranspositionTarget::Named(name)),
            value @ Value::Object(_) => strict_from_value(value).map(TranspositionTarget::Site),
            _ => Err(de::Error::custom(
                "`to` is \"nominal\", the id of one of `sites`, or a site described as `sites` are",
            )),
        }
    }
}
