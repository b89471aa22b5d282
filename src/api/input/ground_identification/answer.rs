//! The answer of an identification: the domain result in the API's shapes, with its warnings.

use crate::domain::ground_identification::{
    DistanceLevels as DomainLevels, Estimate, Identification, Part,
};

use crate::api::input::ground_identification::dto::{
    DistanceFit, DistanceLevels, FittedParameter, IdentifyParametersUsed, IdentifyResponse,
    PhaseVelocityFitted, SiteIdentification,
};
use crate::api::input::site::echo::ground_echo;
use crate::api::input::spectrum::Spectrum;
use crate::api::input::warning::Warning;

const TM_L_REFERENCE: &str = "1 (m/s)/(N/m^0.5)";

fn spectrum(levels: &DomainLevels, reference: Option<&str>) -> Spectrum {
    Spectrum {
        frequencies_hz: levels
            .levels_db
            .iter()
            .map(|(b, _)| b.nominal_hz())
            .collect(),
        levels_db: levels.levels_db.iter().map(|(_, l)| *l).collect(),
        reference: reference.map(str::to_string),
    }
}

fn part_name(part: Part) -> String {
    match part {
        Part::Layer(i) => format!("layer {i}"),
        Part::HalfSpace => "halfspace".into(),
        Part::All => "all".into(),
    }
}

/// One fitted parameter as the answer shows it.
pub fn parameter(estimate: &Estimate) -> FittedParameter {
    FittedParameter {
        name: estimate.parameter.quantity.name().into(),
        of: part_name(estimate.parameter.part),
        value: estimate.value,
        interval: [estimate.interval.0, estimate.interval.1],
        bounds: [estimate.parameter.bounds.0, estimate.parameter.bounds.1],
        identified: estimate.identified,
    }
}

/// The warnings of a fit, pointing at the measured TM_L (`measurements`) and the object
/// holding the fit's `bounds` (`options`).
pub fn warnings(found: &Identification, measurements: &str, options: &str) -> Vec<Warning> {
    let mut warnings = Vec::new();
    for estimate in &found.estimates {
        let name = format!(
            "{} of {}",
            estimate.parameter.quantity.name(),
            part_name(estimate.parameter.part)
        );
        if !estimate.identified {
            warnings.push(Warning {
                code: "parameter_not_identified".into(),
                pointer: measurements.to_string(),
                detail: format!(
                    "the data do not identify {name}: its 95 % interval {:.4}–{:.4} spans more \
                     than half its searched range {}–{}; fix it (`fixed`), narrow its bounds, or \
                     add distances and bands",
                    estimate.interval.0,
                    estimate.interval.1,
                    estimate.parameter.bounds.0,
                    estimate.parameter.bounds.1
                ),
                bands_hz: Vec::new(),
            });
        }
        if let Some(upper) = estimate.at_bound {
            let (side, bound) = if upper {
                ("upper", estimate.parameter.bounds.1)
            } else {
                ("lower", estimate.parameter.bounds.0)
            };
            warnings.push(Warning {
                code: "fit_at_bound".into(),
                pointer: format!("{options}/bounds"),
                detail: format!(
                    "{name} ends at its {side} bound {bound}: the best fit may lie beyond it; \
                     widen the bounds if the site allows"
                ),
                bands_hz: Vec::new(),
            });
        }
    }
    if !found.unreached_bands.is_empty() {
        warnings.push(Warning {
            code: "bands_not_reached".into(),
            pointer: measurements.to_string(),
            detail: "the fitted model stays more than three standard deviations (at least 3 dB) \
                     from the measured TM_L in these bands at some distance: a ground this model \
                     describes cannot give them (a layer more, another track, or a measurement to \
                     check)"
                .into(),
            bands_hz: found
                .unreached_bands
                .iter()
                .map(|b| b.nominal_hz())
                .collect(),
        });
    }
    warnings
}

/// The dispersion curve's fit, when the identification had one.
fn dispersion_fit(found: &Identification) -> Option<Vec<PhaseVelocityFitted>> {
    (!found.dispersion.is_empty()).then(|| {
        (found.dispersion.iter())
            .map(|fit| PhaseVelocityFitted {
                frequency_hz: fit.frequency_hz,
                measured_m_s: fit.measured_m_s,
                fitted_m_s: fit.fitted_m_s,
            })
            .collect()
    })
}

pub(crate) fn identify_response(
    found: &Identification,
    used: IdentifyParametersUsed,
    cached: bool,
) -> IdentifyResponse {
    let fit = found
        .fitted
        .iter()
        .zip(&found.residuals)
        .map(|(fitted, residual)| {
            let n = residual.levels_db.len().max(1) as f64;
            DistanceFit {
                distance_m: fitted.distance_m,
                line_transfer_mobility: spectrum(fitted, Some(TM_L_REFERENCE)),
                residual_db: spectrum(residual, None),
                rms_misfit_db: (residual.levels_db.iter().map(|(_, r)| r * r).sum::<f64>() / n)
                    .sqrt(),
            }
        })
        .collect();
    IdentifyResponse {
        ground: ground_echo(&found.ground),
        parameters: found.estimates.iter().map(parameter).collect(),
        rms_misfit_db: found.rms_misfit_db,
        fit,
        dispersion_fit: dispersion_fit(found),
        predicted: found
            .predicted
            .iter()
            .map(|p| DistanceLevels {
                distance_m: p.distance_m,
                line_transfer_mobility: spectrum(p, Some(TM_L_REFERENCE)),
            })
            .collect(),
        evaluations: found.evaluations,
        residual_scale: found.residual_scale,
        warnings: warnings(found, "/measurements", ""),
        parameters_used: used,
        computation_time_ms: found.computation_seconds * 1e3,
        cached,
    }
}

/// A site's identification as requests with sites report it: the site given at `site`, its TM_L
/// under `line_transfer_mobilities` and its fit's options under `ground/identify`.
pub(crate) fn site_identification(
    found: &Identification,
    cached: bool,
    site: &str,
) -> SiteIdentification {
    SiteIdentification {
        parameters: found.estimates.iter().map(parameter).collect(),
        rms_misfit_db: found.rms_misfit_db,
        dispersion_fit: dispersion_fit(found),
        evaluations: found.evaluations,
        warnings: warnings(
            found,
            &format!("{site}/line_transfer_mobilities"),
            &format!("{site}/ground/identify"),
        ),
        cached,
    }
}
