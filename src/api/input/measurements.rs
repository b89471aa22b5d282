//! A measurement (a passage's velocity levels or record, and the line transfer mobility) and
//! impacts along a line, parsed into domain types.

/// One passage at one receiver.
#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Measurement {
    /// Free-field vibration velocity level during the passage (default re 5e-8 m/s). Exactly
    /// one of `velocity_level` and `velocity_time_history`.
    #[serde(default)]
    pub velocity_level: Option<Spectrum>,
    /// The recorded velocity (or acceleration) of the passage instead of `velocity_level`: its
    /// band levels are computed as `POST /spectra/time-history` does (the L_eq over its window,
    /// or with a time weighting the maximum running level).
    #[serde(default)]
    pub velocity_time_history: Option<TimeHistoryRequest>,
    /// Line-source transfer mobility to the same receiver (default re 1 (m/s)/(N/m^0.5)).
    /// Exactly one of `transfer_mobility` and `point_transfer_mobilities`.
    #[serde(default)]
    pub transfer_mobility: Option<Spectrum>,
    /// Hammer impacts along the line instead of `transfer_mobility`: TM_L is computed from them as
    /// `POST /transfer-mobility/line` does.
    #[serde(default)]
    pub point_transfer_mobilities: Option<ImpactLine>,
    /// Perpendicular distance of the velocity receiver to the track in metres.
    #[serde(default)]
    #[schema(example = 16)]
    pub distance_m: Option<f64>,
    /// Receiver distance of the transfer mobility, if measured separately; a difference of more
    /// than 1 % from `distance_m` is warned about.
    #[serde(default)]
    pub transfer_mobility_distance_m: Option<f64>,
    /// Noise floor of the transfer-mobility measurement (same references as
    /// `transfer_mobility`); bands below it are warned about.
    #[serde(default)]
    pub transfer_mobility_noise_floor: Option<Spectrum>,
    /// When the passage was measured (informative, echoed nowhere, kept for the caller's records).
    #[serde(default)]
    #[schema(example = "2026-05-03T10:12Z")]
    pub passage: Option<String>,
    /// `POST /tvi` with `transposition`: the id of the site (of `sites`) where it was measured.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = "X")]
    pub site: Option<String>,
}

use crate::api::http::exclusive_fields::ExclusiveFields;
use crate::api::http::exclusive_fields::Variant;
use crate::api::input::parser::Parser;
use crate::api::input::spectrum::Spectrum;
use crate::api::input::time_history;
use crate::api::input::time_history::dto::TimeHistoryRequest;
use crate::domain::assessment;
use crate::domain::bands::Band;
use crate::domain::line_transfer_mobility::LineFromImpacts;
use crate::domain::line_transfer_mobility::line_from_impacts;
use crate::domain::line_transfer_mobility::{self, ImpactError};
use crate::domain::reference::LineTransferMobility;
use crate::domain::reference::PointTransferMobility;
use crate::domain::reference::Velocity;
use crate::domain::spectrum::BandSpectrum;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

/// A measurement's velocity (band levels or a time signal) and its line transfer mobility (given,
/// or computed from hammer impacts along the line): one of each.
pub(crate) const MEASUREMENT_SOURCES: ExclusiveFields = ExclusiveFields {
    schema: "Measurement",
    description: "One passage at one receiver: exactly one of `velocity_level` and \
                  `velocity_time_history`, and exactly one of `transfer_mobility` and \
                  `point_transfer_mobilities`.",
    variants: &[
        Variant {
            name: "MeasurementWithLineMobility",
            fields: &["velocity_level", "transfer_mobility"],
            description: "One passage at one receiver: its velocity level, with the line \
                          transfer mobility measured to it.",
        },
        Variant {
            name: "MeasurementWithImpacts",
            fields: &["velocity_level", "point_transfer_mobilities"],
            description: "One passage at one receiver: its velocity level, with hammer impacts \
                          along the line from which its line transfer mobility is computed.",
        },
        Variant {
            name: "RecordedMeasurementWithLineMobility",
            fields: &["velocity_time_history", "transfer_mobility"],
            description: "One passage at one receiver: its recorded velocity signal, with the \
                          line transfer mobility measured to it.",
        },
        Variant {
            name: "RecordedMeasurementWithImpacts",
            fields: &["velocity_time_history", "point_transfer_mobilities"],
            description: "One passage at one receiver: its recorded velocity signal, with hammer \
                          impacts along the line from which its line transfer mobility is \
                          computed.",
        },
    ],
};

/// Impacts along the track with the point transfer mobility from each to one receiver.
#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ImpactLine {
    /// Perpendicular distance of the receiver to the track in metres.
    #[schema(example = 16)]
    pub receiver_distance_m: Option<f64>,
    /// Two or more impacts at distinct positions, any spacing and order.
    pub impacts: Vec<Impact>,
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Impact {
    /// Position along the track in metres (0 opposite the receiver, or any origin).
    #[schema(example = -12.0)]
    pub position_m: f64,
    /// TM_P from this impact to the receiver (default re 1 (m/s)/N; FTA `1 (uin/s)/lbf`).
    pub point_transfer_mobility: Spectrum,
}

impl Parser {
    /// TM_L from impacts along the line (`POST /transfer-mobility/line` and measurements).
    pub(crate) fn impact_line(
        &mut self,
        line: &ImpactLine,
        pointer: &str,
    ) -> Option<LineFromImpacts> {
        let impacts: Vec<Option<line_transfer_mobility::Impact>> = line
            .impacts
            .iter()
            .enumerate()
            .map(|(index, impact)| {
                let spectrum = self.spectrum::<PointTransferMobility>(
                    &impact.point_transfer_mobility,
                    &format!("{pointer}/impacts/{index}/point_transfer_mobility"),
                )?;
                Some(line_transfer_mobility::Impact {
                    position_m: impact.position_m,
                    point_transfer_mobility: spectrum,
                })
            })
            .collect();
        let impacts: Vec<line_transfer_mobility::Impact> =
            impacts.into_iter().collect::<Option<_>>()?;
        match line_from_impacts(&impacts) {
            Ok(line) => {
                if !line.partial_bands.is_empty() {
                    self.note(
                        "partial_impact_bands",
                        format!("{pointer}/impacts"),
                        "bands some impacts lack, left out of the line transfer mobility",
                        &line.partial_bands,
                    );
                }
                Some(line)
            }
            Err(errors) => {
                for error in errors {
                    let at = match &error {
                        ImpactError::NonFinitePosition { index, .. }
                        | ImpactError::DuplicatePosition { index, .. } => {
                            format!("{pointer}/impacts/{index}/position_m")
                        }
                        ImpactError::TooFewImpacts | ImpactError::NoCommonBand => {
                            format!("{pointer}/impacts")
                        }
                    };
                    self.error(at, error.to_string());
                }
                None
            }
        }
    }

    pub fn measurement(
        &mut self,
        measurement: &Measurement,
        pointer: &str,
    ) -> Option<assessment::Measurement> {
        let velocity_distance_m =
            self.distance_at(measurement.distance_m, || format!("{pointer}/distance_m"));
        let mut transfer_mobility_distance_m = self
            .distance_at(measurement.transfer_mobility_distance_m, || {
                format!("{pointer}/transfer_mobility_distance_m")
            });
        let velocity = match (
            &measurement.velocity_level,
            &measurement.velocity_time_history,
        ) {
            (Some(spectrum), None) => {
                let at = format!("{pointer}/velocity_level");
                let parsed = self.spectrum::<Velocity>(spectrum, &at);
                if let Some(parsed) = &parsed {
                    self.plausible(parsed, spectrum, &at);
                }
                parsed
            }
            (None, Some(record)) => {
                self.time_history(record, &format!("{pointer}/velocity_time_history"))
            }
            (Some(_), Some(_)) => {
                self.error(
                    pointer,
                    "give velocity_level or velocity_time_history, not both",
                );
                None
            }
            (None, None) => {
                self.error(
                    pointer,
                    "give velocity_level (band levels) or velocity_time_history (the recorded signal)",
                );
                None
            }
        };
        let transfer_mobility = match (
            &measurement.transfer_mobility,
            &measurement.point_transfer_mobilities,
        ) {
            (Some(_), Some(_)) => {
                self.error(
                    pointer,
                    "give transfer_mobility or point_transfer_mobilities, not both",
                );
                None
            }
            (None, None) => {
                self.error(pointer, "give transfer_mobility (a line transfer mobility) or point_transfer_mobilities (impacts along the line)");
                None
            }
            (Some(spectrum), None) => {
                let at = format!("{pointer}/transfer_mobility");
                let parsed = self.spectrum::<LineTransferMobility>(spectrum, &at);
                if let Some(parsed) = &parsed {
                    self.plausible(parsed, spectrum, &at);
                }
                parsed
            }
            (None, Some(line)) => {
                let line_pointer = format!("{pointer}/point_transfer_mobilities");
                let receiver = self.distance(
                    line.receiver_distance_m,
                    &format!("{line_pointer}/receiver_distance_m"),
                );
                transfer_mobility_distance_m = transfer_mobility_distance_m.or(receiver);
                self.impact_line(line, &line_pointer)
                    .map(|l| l.line_transfer_mobility)
            }
        };
        let noise_floor = match &measurement.transfer_mobility_noise_floor {
            None => None,
            Some(floor) => Some(self.spectrum::<LineTransferMobility>(
                floor,
                &format!("{pointer}/transfer_mobility_noise_floor"),
            )?),
        };
        Some(assessment::Measurement {
            velocity: velocity?,
            transfer_mobility: transfer_mobility?,
            velocity_distance_m,
            transfer_mobility_distance_m,
            transfer_mobility_noise_floor: noise_floor,
            force_density_correction_db: None,
        })
    }

    /// The velocity levels of a recorded passage (as `POST /spectra/time-history` computes
    /// them), with notes on the bands left out or uncertain.
    fn time_history(
        &mut self,
        input: &TimeHistoryRequest,
        pointer: &str,
    ) -> Option<BandSpectrum<Velocity>> {
        let parsed = time_history::parse::parse(self, input, pointer)?;
        let analysis = time_history::analysis::run(self, &parsed, pointer)?;
        let dropped: Vec<Band> = analysis.dropped.iter().map(|d| d.band()).collect();
        if !dropped.is_empty() {
            self.note(
                "time_history_bands_left_out",
                pointer.to_string(),
                "bands the record cannot give (sampling rate, record length or silence; POST /spectra/time-history says which)",
                &dropped,
            );
        }
        let uncertain: Vec<Band> = analysis.warnings.iter().map(|w| w.band()).collect();
        if !uncertain.is_empty() {
            self.note(
                "time_history_bands_uncertain",
                pointer.to_string(),
                "bands whose level is uncertain (filter not settled at the window's start, or a short window for the bandwidth)",
                &uncertain,
            );
        }
        Some(time_history::analysis::velocity_spectrum(
            &analysis, &parsed,
        ))
    }
}
