//! The analysis of a parsed record into band levels, within the request's budget; shared by
//! `POST /spectra/time-history` and measurements given as records.

use crate::api::http::limits::ModelWorkAnswer;
use crate::api::input::parser::Parser;
use crate::api::input::spectrum::DroppedBand;
use crate::api::input::spectrum::Spectrum;
use crate::api::input::time_history::parse::ParsedTimeHistory;
use crate::domain::bands::Band;
use crate::domain::reference::Quantity;
use crate::domain::reference::Velocity;
use crate::domain::spectrum::BandSpectrum;
use crate::domain::time_history::Analysis;
use crate::domain::time_history::AnalysisError;
use crate::domain::time_history::DroppedBand as DomainDropped;
use crate::domain::time_history::TimeWeighting;
use crate::domain::time_history::analyse_until;
use crate::domain::time_history::cost;
use crate::domain::time_history::filter_bank::FilterBank;

/// Analyses a parsed record found at `pointer` within what is left of the parser's analysis
/// budget. An analysis that cannot be done, one estimated to take longer than the time left
/// (refused before it starts), or one that leaves no band at all, is reported to `parser` at its
/// field (a 422); one that runs past the deadline stops there and makes the request a 503.
pub fn run(parser: &mut Parser, parsed: &ParsedTimeHistory, pointer: &str) -> Option<Analysis> {
    let budget = parser.analysis_budget();
    let bank = FilterBank::for_rate(parsed.record.rate_hz());
    let estimate_s = cost::estimated_seconds(&bank, parsed.record.samples().len(), parsed.options);
    if let Some(refusal) = budget.analysis_refusal(estimate_s) {
        parser.error(format!("{pointer}/samples"), refusal);
        return None;
    }
    let deadline = budget.deadline();
    let analysis = match analyse_until(&bank, &parsed.record, parsed.options, deadline) {
        Ok(analysis) => analysis,
        Err(AnalysisError::DeadlinePassed) => {
            parser.time_out(budget.timeout());
            return None;
        }
        Err(error) => {
            let field = match &error {
                AnalysisError::WindowOutsideRecord { .. } => "/window",
                AnalysisError::Threshold(_) => "/passage_threshold_db",
                AnalysisError::NoPassage => "/samples",
                AnalysisError::WindowShorterThanAveraging { .. } => "/time_weighting",
                AnalysisError::NoBandFits { .. } => "/sampling_rate_hz",
                AnalysisError::DeadlinePassed => unreachable!("handled above"),
            };
            parser.error(format!("{pointer}{field}"), error.to_string());
            return None;
        }
    };
    if analysis.bands.is_empty() {
        let why: Vec<String> = analysis
            .dropped
            .iter()
            .map(|d| {
                let d = dropped(d);
                format!("{} Hz {}", d.frequency_hz, d.reason)
            })
            .collect();
        parser.error(
            format!("{pointer}/samples"),
            format!(
                "no band of 1–315 Hz could be computed from this record: {}",
                why.join(", ")
            ),
        );
        return None;
    }
    Some(analysis)
}

/// The velocity levels `POST /tvi` takes from a time history: the L_eq over the window, or with
/// a time weighting its maximum running level (the Max-Hold spectrum of E DIN 45672-3).
pub(crate) fn velocity_spectrum(
    analysis: &Analysis,
    parsed: &ParsedTimeHistory,
) -> BandSpectrum<Velocity> {
    BandSpectrum::from_canonical(analysis.bands.iter().map(|b| {
        let level = match parsed.options.time_weighting {
            TimeWeighting::Leq => b.leq_db,
            _ => b.max_db.unwrap_or(b.leq_db),
        };
        (b.band, level)
    }))
}

pub(crate) fn spectrum_of(levels: impl Iterator<Item = (Band, f64)>) -> Spectrum {
    let (frequencies_hz, levels_db) = levels.map(|(b, l)| (b.nominal_hz(), l)).unzip();
    Spectrum {
        frequencies_hz,
        levels_db,
        reference: Some(Velocity::canonical_reference().label.to_string()),
    }
}

/// What a dropped band's entry says.
pub fn dropped(band: &DomainDropped) -> DroppedBand {
    let (band, reason, detail) = match band {
        DomainDropped::BeyondSamplingRate { band, limit_hz } => (
            band,
            "beyond_sampling_rate",
            format!(
                "its upper edge {:.4} Hz is beyond 45 % of the sampling rate ({limit_hz} Hz)",
                band.upper_edge_hz()
            ),
        ),
        DomainDropped::NotSettled {
            band,
            settling_time_s,
            window_end_s,
        } => (
            band,
            "not_settled",
            format!(
                "the window ends {window_end_s:.3} s after the first sample, before the band's filter has settled ({settling_time_s:.2} s): record more before and during the passage"
            ),
        ),
        DomainDropped::WindowTooShort { band, period_s } => (
            band,
            "window_too_short",
            format!(
                "the window is shorter than one period of the band's lower edge ({period_s:.3} s)"
            ),
        ),
        DomainDropped::NoSignal { band } => (
            band,
            "no_signal",
            "no signal in the band over the window: its level would be −∞ dB".to_string(),
        ),
    };
    DroppedBand {
        frequency_hz: band.nominal_hz(),
        reason: reason.to_string(),
        detail,
    }
}
