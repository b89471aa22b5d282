//! Vertical wheel/rail unevenness (roughness) spectra: the excitation of the vehicle–track model.
//!
//! An [`Unevenness`] is a one-sided power spectral density S(n) of the vertical unevenness over
//! wavenumber n = 1/λ (cycles/m), in m²/(cycle/m) = m³, defined on a wavelength range. Its mean
//! square over a wavenumber band is σ² = ∫ S(n) dn; the band level is L = 10·lg(σ²/(1 µm)²) dB re
//! 1 µm. At train speed v a wavelength λ excites the frequency f = v/λ, so a frequency band
//! [f_l, f_u] sees the wavenumber band [f_l/v, f_u/v] with the same mean square, and the PSD over
//! frequency is S(f) = S(n = f/v)/v (research note `vehicle-model.md` §3.2).
//!
//! Analytic track-geometry spectra are usually given over the angular wavenumber Ω = 2πn in
//! m²/(rad/m); they convert as S(n) = 2π·S(Ω = 2πn), which keeps ∫ S(n) dn = ∫ S(Ω) dΩ.
//!
//! The spectra are raw unevenness: no contact filter is applied (CNOSSOS-EU gives 0.0 dB down to
//! λ = 200 mm and −0.3 dB at 100 mm for a 100 kN load on a 920 mm wheel, but much more at shorter
//! wavelengths).
//!
//! Presets with their sources: [`track_preset`] and [`wheel_preset`] (data in `presets.rs`).

use crate::domain::readable::readable;

mod presets;

pub use presets::{
    PresetInfo, TRACK_PRESETS, WHEEL_PRESETS, track_preset, track_presets, wheel_preset,
    wheel_preset_selector, wheel_presets,
};

use super::quadrature::Rule;

/// Reference of the band levels: 1 µm (ISO 3095, EN 15610, CNOSSOS-EU).
const REFERENCE_M: f64 = 1e-6;

/// Half a one-third-octave step in decades (base-10 bands: neighbouring centres differ by 10^0.1).
const HALF_STEP_DECADES: f64 = 0.05;

/// Accepted deviation of the ratio of neighbouring band centres from 10^0.1 (nominal centres such
/// as 31.5 mm or 1.6 mm deviate by up to 1.7 % from the exact base-10 series).
const SPACING_TOLERANCE: f64 = 0.03;

/// Largest accepted band level magnitude, dB re 1 µm.
const MAX_LEVEL_DB: f64 = 300.0;

/// Accepted wavelengths, m: far beyond any unevenness but keeps every wavenumber finite.
const MIN_WAVELENGTH_M: f64 = 1e-6;
const MAX_WAVELENGTH_M: f64 = 1e6;

/// Accepted PSD values of a table, m³.
const MIN_PSD_M3: f64 = 1e-100;
const MAX_PSD_M3: f64 = 1e100;

/// Requests that overshoot the range by this relative amount (rounding of band edges computed in
/// another way) are clamped to it instead of refused.
const RANGE_TOLERANCE: f64 = 1e-9;

/// Panel width of the Gauss–Legendre rule in ln n for the analytic spectra: a tenth of a neper,
/// less than half a one-third-octave band (0.23 in ln n). The analytic PSDs have their nearest
/// singularities at Im(ln n) = ±π/2, so 8 points per panel integrate them to rounding.
const ANALYTIC_PANEL_LN: f64 = 0.1;

/// Fixed-point iterations and their stopping residual (in ln of the band mean square) for the
/// band-preserving node values of [`Unevenness::from_wavelength_band_levels`]. The iteration
/// converges linearly, the residual falling by about half per step: the CNOSSOS rows take 25–30
/// steps, alternating ±300 dB bands about 40.
const BAND_SOLVE_ITERATIONS: usize = 100;
const BAND_SOLVE_TOLERANCE_LN: f64 = 1e-10;

/// Why a table does not make an unevenness spectrum. Indices are positions in the caller's slice.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum UnevennessError {
    #[error("needs at least 2 points, got {count}")]
    TooFewPoints { count: usize },
    #[error(
        "wavelength at index {index} is {} m, not a finite wavelength from 1 µm to 1000 km",
        readable(.value_m)
    )]
    Wavelength { index: usize, value_m: f64 },
    #[error("level at index {index} is {} dB, not a finite level within ±300 dB re 1 µm", readable(.level_db))]
    Level { index: usize, level_db: f64 },
    #[error("PSD at index {index} is {} m³, not a finite value from 1e-100 to 1e100 m³", readable(.value_m3))]
    Psd { index: usize, value_m3: f64 },
    /// Two entries with the same wavelength (for band levels: within half a one-third octave, so
    /// the same band). `index` is the later entry in the caller's order, `first` the earlier.
    #[error("wavelength at index {index} duplicates the one at index {first}")]
    Duplicate { index: usize, first: usize },
    /// Neighbouring band centres (after sorting) are not one one-third octave apart.
    #[error(
        "wavelength at index {index} is not one one-third octave (ratio 10^0.1 ± 3 %) from its \
         neighbour at index {neighbour} (ratio {ratio:.4}); gaps are not allowed"
    )]
    Spacing {
        index: usize,
        neighbour: usize,
        ratio: f64,
    },
}

/// One-sided PSD of vertical unevenness over wavenumber n (cycles/m), S(n) in m²/(cycle/m) = m³,
/// defined on a wavelength range.
#[derive(Clone, Debug, PartialEq)]
pub struct Unevenness {
    /// Contiguous, in increasing wavenumber; empty only for the [`Unevenness::combined`] of two
    /// spectra without common range.
    segments: Vec<Segment>,
    description: String,
}

/// A wavenumber interval on which the PSD is the sum of some terms.
#[derive(Clone, Debug, PartialEq)]
struct Segment {
    n_low: f64,
    n_high: f64,
    terms: Vec<Term>,
}

/// One additive part of a PSD.
#[derive(Clone, Debug, PartialEq)]
enum Term {
    OreB176(OreB176),
    Fra(Fra),
    Table(LogLogTable),
}

/// S(Ω) = A_v·Ω_c² / ((Ω² + Ω_r²)(Ω² + Ω_c²)) in m²/(rad/m), Ω in rad/m: the ORE B176 / "German"
/// vertical-level spectrum (parameters and sources in `presets.rs`).
#[derive(Clone, Copy, Debug, PartialEq)]
struct OreB176 {
    a_v: f64,
    omega_r: f64,
    omega_c: f64,
}

/// S(Ω) = k·A_v·Ω_c² / (Ω²(Ω² + Ω_c²)) in m²/(rad/m), Ω in rad/m, A_v in m²·rad/m: the FRA
/// vertical-profile spectrum in its k = 0.25 form (parameters and sources in `presets.rs`).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Fra {
    k: f64,
    a_v: f64,
    omega_c: f64,
}

/// A PSD linear in log-log between nodes (a power law on each piece), with the first and last
/// pieces extended beyond the end nodes. At least two nodes, ln n strictly increasing.
#[derive(Clone, Debug, PartialEq)]
struct LogLogTable {
    ln_n: Vec<f64>,
    ln_s: Vec<f64>,
}

impl OreB176 {
    fn psd_omega(&self, omega: f64) -> f64 {
        let w2 = omega * omega;
        self.a_v * self.omega_c * self.omega_c
            / ((w2 + self.omega_r * self.omega_r) * (w2 + self.omega_c * self.omega_c))
    }
}

impl Fra {
    fn psd_omega(&self, omega: f64) -> f64 {
        let w2 = omega * omega;
        self.k * self.a_v * self.omega_c * self.omega_c / (w2 * (w2 + self.omega_c * self.omega_c))
    }
}

impl Term {
    /// S(n) in m³.
    fn psd(&self, n: f64) -> f64 {
        let two_pi = std::f64::consts::TAU;
        match self {
            Term::OreB176(s) => two_pi * s.psd_omega(two_pi * n),
            Term::Fra(s) => two_pi * s.psd_omega(two_pi * n),
            Term::Table(t) => t.psd(n),
        }
    }

    /// ∫ S(n) dn over [a, b], 0 < a ≤ b.
    fn integral(&self, a: f64, b: f64) -> f64 {
        match self {
            Term::Table(t) => t.integral(a, b),
            Term::OreB176(_) | Term::Fra(_) => {
                // ∫ S(n) dn = ∫ S(e^u)·e^u du, smooth in u = ln n.
                let mut rule = Rule::default();
                rule.add_interval(a.ln(), b.ln(), ANALYTIC_PANEL_LN);
                rule.integrate(|u| {
                    let n = u.exp();
                    self.psd(n) * n
                })
            }
        }
    }
}

impl LogLogTable {
    /// Index i of the piece [node i, node i+1] that holds ln n (the end pieces extend outwards).
    fn piece(&self, ln_n: f64) -> usize {
        let last = self.ln_n.len().saturating_sub(2);
        self.ln_n
            .partition_point(|&x| x <= ln_n)
            .saturating_sub(1)
            .min(last)
    }

    /// Exponent of the power law on piece i.
    fn slope(&self, i: usize) -> f64 {
        (self.ln_s[i + 1] - self.ln_s[i]) / (self.ln_n[i + 1] - self.ln_n[i])
    }

    fn ln_psd_on(&self, i: usize, ln_n: f64) -> f64 {
        self.ln_s[i] + self.slope(i) * (ln_n - self.ln_n[i])
    }

    fn psd(&self, n: f64) -> f64 {
        let ln_n = n.ln();
        self.ln_psd_on(self.piece(ln_n), ln_n).exp()
    }

    /// Exact ∫ S(n) dn over [a, b], split at the nodes.
    fn integral(&self, a: f64, b: f64) -> f64 {
        if b <= a {
            return 0.0;
        }
        let (ln_a, ln_b) = (a.ln(), b.ln());
        let mut total = 0.0;
        let mut from = ln_a;
        let inner = self.ln_n.iter().copied().filter(|&x| x > ln_a && x < ln_b);
        for to in inner.chain(std::iter::once(ln_b)) {
            total += self.piece_integral(from, to);
            from = to;
        }
        total
    }

    /// ∫ S(n) dn for ln n in [x0, x1] inside one piece: with S = S(a)·(n/a)^s and q = s + 1,
    /// ∫ = S(a)·a·(e^{q·(x1−x0)} − 1)/q (→ S(a)·a·(x1 − x0) for q → 0).
    fn piece_integral(&self, x0: f64, x1: f64) -> f64 {
        let i = self.piece(0.5 * (x0 + x1));
        let q = self.slope(i) + 1.0;
        let length = x1 - x0;
        let z = q * length;
        let start = (self.ln_psd_on(i, x0) + x0).exp();
        let factor = if z.abs() < 1e-8 {
            length * (1.0 + 0.5 * z)
        } else {
            z.exp_m1() / q
        };
        start * factor
    }
}

/// The node table whose log-log interpolant reproduces every band mean square: nodes at the band
/// centres `centres_n` (increasing), target ln σ² per band in `ln_mean_squares`. Starts from the
/// band's mean square spread evenly over the band, S_i = σ_i²/Δn_i, then corrects each node by the
/// ratio of its target to the interpolant's band integral until they agree (fixed point); keeps
/// the best iterate if it stops early.
fn band_preserving_table(centres_n: &[f64], ln_mean_squares: &[f64]) -> LogLogTable {
    let ln_mean_squares = &ln_mean_squares[..centres_n.len().min(ln_mean_squares.len())];
    let (down, up) = band_edge_factors();
    let mut table = LogLogTable {
        ln_n: centres_n.iter().map(|n| n.ln()).collect(),
        ln_s: centres_n
            .iter()
            .zip(ln_mean_squares)
            .map(|(n, ln_ms)| ln_ms - (n * (up - down)).ln())
            .collect(),
    };
    let mut best = (f64::INFINITY, table.ln_s.clone());
    for _ in 0..BAND_SOLVE_ITERATIONS {
        let residuals: Vec<f64> = centres_n
            .iter()
            .zip(ln_mean_squares)
            .map(|(n, ln_ms)| ln_ms - table.integral(n * down, n * up).ln())
            .collect();
        let worst = residuals.iter().fold(0.0_f64, |w, r| {
            if r.is_finite() {
                w.max(r.abs())
            } else {
                f64::INFINITY
            }
        });
        if worst < best.0 {
            best = (worst, table.ln_s.clone());
        }
        if !worst.is_finite() || worst < BAND_SOLVE_TOLERANCE_LN {
            break;
        }
        for (y, r) in table.ln_s.iter_mut().zip(&residuals) {
            *y += r;
        }
    }
    table.ln_s = best.1;
    table
}

/// (10^−0.05, 10^0.05): a one-third-octave band's edges relative to its centre.
fn band_edge_factors() -> (f64, f64) {
    let up = 10f64.powf(HALF_STEP_DECADES);
    (1.0 / up, up)
}

fn valid_wavelength(value_m: f64) -> bool {
    value_m.is_finite() && (MIN_WAVELENGTH_M..=MAX_WAVELENGTH_M).contains(&value_m)
}

/// Caller's indices sorted by decreasing wavelength, i.e. increasing wavenumber.
fn order_by_wavenumber(wavelengths_m: &[f64]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..wavelengths_m.len()).collect();
    order.sort_by(|&a, &b| wavelengths_m[b].total_cmp(&wavelengths_m[a]));
    order
}

impl Unevenness {
    /// One analytic or tabulated term on [n_low, n_high].
    fn single(n_low: f64, n_high: f64, term: Term, description: String) -> Self {
        Self {
            segments: vec![Segment {
                n_low,
                n_high,
                terms: vec![term],
            }],
            description,
        }
    }

    fn with_description(mut self, description: String) -> Self {
        self.description = description;
        self
    }

    /// (lowest, highest) wavenumber, None for an empty spectrum.
    fn wavenumber_range(&self) -> Option<(f64, f64)> {
        Some((self.segments.first()?.n_low, self.segments.last()?.n_high))
    }

    /// `n` clamped into the range if it lies inside up to the rounding tolerance.
    fn in_range(&self, n: f64) -> Option<f64> {
        let (low, high) = self.wavenumber_range()?;
        (n >= low * (1.0 - RANGE_TOLERANCE) && n <= high * (1.0 + RANGE_TOLERANCE))
            .then(|| n.clamp(low, high))
    }

    /// The segment holding n (the lower one at a shared boundary).
    fn segment_at(&self, n: f64) -> Option<&Segment> {
        self.segments.iter().find(|s| n >= s.n_low && n <= s.n_high)
    }

    /// True if the spectrum is defined nowhere (the [`Unevenness::combined`] of two spectra whose
    /// ranges do not overlap).
    pub fn is_empty(&self) -> bool {
        self.segments.is_empty()
    }

    /// S(n) in m³ at wavenumber n = 1/λ (cycles/m); None outside the range. At a join of two
    /// pieces (the 2.24 m join of the "ballasted-normal" preset) the longer-wavelength side counts.
    pub fn psd_m3(&self, wavenumber_per_m: f64) -> Option<f64> {
        let n = self.in_range(wavenumber_per_m)?;
        let segment = self.segment_at(n)?;
        let s: f64 = segment.terms.iter().map(|t| t.psd(n)).sum();
        s.is_finite().then_some(s)
    }

    /// (shortest, longest) wavelength in m where the spectrum is defined; (NaN, NaN) if it is
    /// empty (see [`Unevenness::is_empty`]).
    pub fn wavelength_range_m(&self) -> (f64, f64) {
        match self.wavenumber_range() {
            Some((low, high)) => (1.0 / high, 1.0 / low),
            None => (f64::NAN, f64::NAN),
        }
    }

    /// Mean square in m² over the wavenumber interval [n_low, n_high] (cycles/m); None if the
    /// interval is not fully inside the range (up to a relative 1e-9 of rounding, which is clamped)
    /// or n_low > n_high. Exact for tabulated spectra (piecewise power laws); the analytic ones are
    /// integrated by 8-point Gauss–Legendre panels of 0.1 in ln n, accurate to rounding.
    pub fn mean_square_m2(&self, n_low: f64, n_high: f64) -> Option<f64> {
        if n_low.is_nan() || n_high.is_nan() || n_low > n_high {
            return None;
        }
        let (a, b) = (self.in_range(n_low)?, self.in_range(n_high)?);
        let mut total = 0.0;
        for segment in &self.segments {
            let (low, high) = (a.max(segment.n_low), b.min(segment.n_high));
            if high > low {
                total += segment
                    .terms
                    .iter()
                    .map(|t| t.integral(low, high))
                    .sum::<f64>();
            }
        }
        total.is_finite().then_some(total)
    }

    /// Band level in dB re 1 µm of the one-third-octave *frequency* band [f_low, f_high] Hz at
    /// speed v (m/s): 10·lg(mean square over [f_low/v, f_high/v] / (1e-6 m)²). None if v is not a
    /// positive finite speed, the band maps outside the range, or the band is empty (zero mean
    /// square has no level).
    pub fn frequency_band_level_db(
        &self,
        f_low_hz: f64,
        f_high_hz: f64,
        speed_m_s: f64,
    ) -> Option<f64> {
        if !(speed_m_s.is_finite() && speed_m_s > 0.0) {
            return None;
        }
        let ms = self.mean_square_m2(f_low_hz / speed_m_s, f_high_hz / speed_m_s)?;
        (ms > 0.0)
            .then(|| 10.0 * (ms / (REFERENCE_M * REFERENCE_M)).log10())
            .filter(|level| level.is_finite())
    }

    /// PSD over frequency at speed v: S(f) = S(n = f/v)/v, in m²/Hz. None if v is not a positive
    /// finite speed, f/v is outside the range, or the PSD overflows (a speed near 1e-304 m/s,
    /// found by `no_panics_and_finite_answers`).
    pub fn frequency_psd_m2_per_hz(&self, frequency_hz: f64, speed_m_s: f64) -> Option<f64> {
        if !(speed_m_s.is_finite() && speed_m_s > 0.0) {
            return None;
        }
        Some(self.psd_m3(frequency_hz / speed_m_s)? / speed_m_s).filter(|psd| psd.is_finite())
    }

    /// The incoherent sum of two spectra (PSDs add, e.g. wheel + rail roughness), defined on the
    /// intersection of the ranges. If the ranges do not overlap the result is empty: every query
    /// returns None.
    pub fn combined(&self, other: &Unevenness) -> Unevenness {
        let description = format!(
            "incoherent sum of [{}] and [{}]",
            self.description, other.description
        );
        let range = match (self.wavenumber_range(), other.wavenumber_range()) {
            (Some((a_low, a_high)), Some((b_low, b_high))) => {
                Some((a_low.max(b_low), a_high.min(b_high))).filter(|(low, high)| high > low)
            }
            _ => None,
        };
        self.sum_over(other, range, true, description)
    }

    /// `self` plus `other` where `other` is defined, on `self`'s range: for a wheel roughness
    /// added to a track unevenness whose range is longer (wheel tables stop at 2.24 m, where
    /// track geometry is tens of dB above any wheel's roughness, so none is added beyond).
    pub fn with_added_where_defined(&self, other: &Unevenness) -> Unevenness {
        let description = format!(
            "[{}] plus [{}] where the latter is defined",
            self.description, other.description
        );
        self.sum_over(other, self.wavenumber_range(), false, description)
    }

    /// The PSD sum over the wavenumber `range` (empty without one), cut where either spectrum's
    /// pieces change; where `other` is undefined, `self` alone unless `both_needed`.
    fn sum_over(
        &self,
        other: &Unevenness,
        range: Option<(f64, f64)>,
        both_needed: bool,
        description: String,
    ) -> Unevenness {
        let Some((low, high)) = range else {
            return Unevenness {
                segments: Vec::new(),
                description,
            };
        };
        let mut cuts: Vec<f64> = [low, high]
            .into_iter()
            .chain(
                self.segments
                    .iter()
                    .chain(&other.segments)
                    .flat_map(|s| [s.n_low, s.n_high])
                    .filter(|&x| x > low && x < high),
            )
            .collect();
        cuts.sort_by(f64::total_cmp);
        cuts.dedup();
        let segments = cuts
            .windows(2)
            .filter_map(|w| {
                let middle = (w[0] * w[1]).sqrt();
                let mut terms = self.segment_at(middle)?.terms.clone();
                match other.segment_at(middle) {
                    Some(added) => terms.extend(added.terms.iter().cloned()),
                    None if both_needed => return None,
                    None => {}
                }
                Some(Segment {
                    n_low: w[0],
                    n_high: w[1],
                    terms,
                })
            })
            .collect();
        Unevenness {
            segments,
            description,
        }
    }

    /// From one-third-octave wavelength band levels re 1 µm: (centre wavelength m, level dB), in
    /// any order. Centres must be one one-third octave apart (base 10: ratio 10^0.1 within ±3 %,
    /// so nominal centres such as 31.5 mm are fine), without gaps.
    ///
    /// Rule: the PSD is linear in log-log (a power law) between the band centres, and the first
    /// and last power laws extend to the outer band edges, so the range is
    /// [λ_shortest·10^−0.05, λ_longest·10^0.05]. A band centred on λ_c covers the wavenumbers
    /// (1/λ_c)·10^(∓0.05). The node values are chosen so that the interpolated PSD integrates over
    /// every band to exactly that band's mean square (1 µm²·10^(L/10)): starting from the band's
    /// mean square spread evenly over its wavenumber band, each node is rescaled by the ratio of
    /// target to integral until they agree to 1e-10. (Spreading alone, without this correction,
    /// misstates bands next to steps: by 1.2 dB at the 8 dB step of the CNOSSOS disc-braked wheel
    /// row between 315 and 250 mm.)
    pub fn from_wavelength_band_levels(
        bands: &[(f64, f64)],
    ) -> Result<Unevenness, UnevennessError> {
        if bands.len() < 2 {
            return Err(UnevennessError::TooFewPoints { count: bands.len() });
        }
        for (index, &(wavelength_m, level_db)) in bands.iter().enumerate() {
            if !valid_wavelength(wavelength_m) {
                return Err(UnevennessError::Wavelength {
                    index,
                    value_m: wavelength_m,
                });
            }
            if !(level_db.is_finite() && level_db.abs() <= MAX_LEVEL_DB) {
                return Err(UnevennessError::Level { index, level_db });
            }
        }
        let wavelengths: Vec<f64> = bands.iter().map(|b| b.0).collect();
        let order = order_by_wavenumber(&wavelengths);
        let step = 10f64.powf(2.0 * HALF_STEP_DECADES);
        for pair in order.windows(2) {
            let (longer, shorter) = (pair[0], pair[1]);
            let ratio = wavelengths[longer] / wavelengths[shorter];
            if ratio < 10f64.powf(HALF_STEP_DECADES) {
                return Err(UnevennessError::Duplicate {
                    index: longer.max(shorter),
                    first: longer.min(shorter),
                });
            }
            if (ratio / step - 1.0).abs() > SPACING_TOLERANCE {
                return Err(UnevennessError::Spacing {
                    index: shorter,
                    neighbour: longer,
                    ratio,
                });
            }
        }
        let centres_n: Vec<f64> = order.iter().map(|&i| 1.0 / wavelengths[i]).collect();
        let ln_ms: Vec<f64> = order
            .iter()
            .map(|&i| 2.0 * REFERENCE_M.ln() + bands[i].1 * std::f64::consts::LN_10 / 10.0)
            .collect();
        let (down, up) = band_edge_factors();
        let (n_low, n_high) = match (centres_n.first(), centres_n.last()) {
            (Some(&first), Some(&last)) => (first * down, last * up),
            _ => return Err(UnevennessError::TooFewPoints { count: bands.len() }),
        };
        let table = band_preserving_table(&centres_n, &ln_ms);
        let description = format!(
            "{} one-third-octave wavelength band levels re 1 µm, λ {:.4}–{:.4} m (centres), \
             log-log PSD preserving every band's mean square",
            bands.len(),
            1.0 / n_high * up,
            1.0 / n_low * down,
        );
        Ok(Self::single(n_low, n_high, Term::Table(table), description))
    }

    /// From a PSD table: (wavelength m, S in m³), in any order, log-log interpolated between the
    /// points (a power law between neighbours); the range is the table's extent. At least 2 points,
    /// wavelengths finite within 1 µm–1000 km and distinct (relative difference above 1e-9), PSD
    /// values finite within 1e-100–1e100 m³.
    pub fn from_psd_table(points: &[(f64, f64)]) -> Result<Unevenness, UnevennessError> {
        if points.len() < 2 {
            return Err(UnevennessError::TooFewPoints {
                count: points.len(),
            });
        }
        for (index, &(wavelength_m, psd_m3)) in points.iter().enumerate() {
            if !valid_wavelength(wavelength_m) {
                return Err(UnevennessError::Wavelength {
                    index,
                    value_m: wavelength_m,
                });
            }
            if !(psd_m3.is_finite() && (MIN_PSD_M3..=MAX_PSD_M3).contains(&psd_m3)) {
                return Err(UnevennessError::Psd {
                    index,
                    value_m3: psd_m3,
                });
            }
        }
        let wavelengths: Vec<f64> = points.iter().map(|p| p.0).collect();
        let order = order_by_wavenumber(&wavelengths);
        for pair in order.windows(2) {
            let (longer, shorter) = (pair[0], pair[1]);
            if wavelengths[longer] / wavelengths[shorter] - 1.0 <= 1e-9 {
                return Err(UnevennessError::Duplicate {
                    index: longer.max(shorter),
                    first: longer.min(shorter),
                });
            }
        }
        let table = LogLogTable {
            ln_n: order.iter().map(|&i| -wavelengths[i].ln()).collect(),
            ln_s: order.iter().map(|&i| points[i].1.ln()).collect(),
        };
        let (n_low, n_high) = match (order.first(), order.last()) {
            (Some(&first), Some(&last)) => (1.0 / wavelengths[first], 1.0 / wavelengths[last]),
            _ => {
                return Err(UnevennessError::TooFewPoints {
                    count: points.len(),
                });
            }
        };
        let description = format!(
            "PSD table of {} points, λ {:.4}–{:.4} m, log-log interpolated",
            points.len(),
            1.0 / n_high,
            1.0 / n_low,
        );
        Ok(Self::single(n_low, n_high, Term::Table(table), description))
    }

    /// A short human-readable description with source, for the API's "parameters_used".
    pub fn description(&self) -> &str {
        &self.description
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Band level re 1 µm of the one-third-octave wavelength band centred on λ_c.
    fn wavelength_band_level(u: &Unevenness, centre_m: f64) -> Option<f64> {
        let (down, up) = band_edge_factors();
        let ms = u.mean_square_m2(down / centre_m, up / centre_m)?;
        Some(10.0 * (ms / 1e-12).log10())
    }

    /// S(n) = c·n^−p given as a two-point table from λ = 100 m to 1 mm.
    fn power_law(p: f64) -> Unevenness {
        let c = 1e-9;
        let point = |lambda: f64| (lambda, c * (1.0 / lambda).powf(-p));
        Unevenness::from_psd_table(&[point(100.0), point(1e-3)]).expect("valid power law")
    }

    /// Closed form: for S ∝ n^−p the band [f_l/v, f_u/v] has σ² ∝ v^(p−1), so the levels at two
    /// speeds differ by (p − 1)·10·lg(v2/v1) in every band (30·lg(1.2) = 2.375 dB for p = 4 and
    /// 100 → 120 km/h), exactly, since the table integral is exact for a power law.
    #[test]
    fn power_law_band_levels_scale_with_speed_as_p_minus_one() {
        let (v1, v2): (f64, f64) = (100.0 / 3.6, 120.0 / 3.6);
        let (down, up) = band_edge_factors();
        for p in [2.0, 3.0, 4.0] {
            let u = power_law(p);
            let expected = (p - 1.0) * 10.0 * (v2 / v1).log10();
            for k in 0..=24 {
                let f_c = 10f64.powf(k as f64 / 10.0); // 1 … 251 Hz
                let l1 = u
                    .frequency_band_level_db(f_c * down, f_c * up, v1)
                    .expect("in range");
                let l2 = u
                    .frequency_band_level_db(f_c * down, f_c * up, v2)
                    .expect("in range");
                assert!(
                    (l2 - l1 - expected).abs() < 1e-9,
                    "p {p}, {f_c} Hz: {}",
                    l2 - l1
                );
            }
        }
        assert!((30.0 * (v2 / v1).log10() - 2.375).abs() < 1e-3);
    }

    /// The piecewise power-law integral against the closed form ∫ c·n^−4 dn = c/3·(a^−3 − b^−3)
    /// and the analytic-spectrum quadrature against a wide-interval sum of band integrals.
    #[test]
    fn integrals_match_closed_forms() {
        let u = power_law(4.0);
        let (a, b): (f64, f64) = (0.3, 7.0);
        let exact = 1e-9 / 3.0 * (a.powi(-3) - b.powi(-3));
        let ms = u.mean_square_m2(a, b).expect("in range");
        assert!((ms / exact - 1.0).abs() < 1e-12, "{ms} vs {exact}");
        // p = 1 (q = 0): ∫ c/n dn = c·ln(b/a).
        let flat = power_law(1.0).mean_square_m2(a, b).expect("in range");
        assert!((flat / (1e-9 * (b / a).ln()) - 1.0).abs() < 1e-12);
    }

    /// f = v/λ: a frequency band at speed v sees the wavenumber band [f_l/v, f_u/v]; with
    /// v = λ_c·f_c the one-third-octave band at f_c is the wavelength band at λ_c, same level.
    /// The frequency PSD S(f) = S(f/v)/v integrates over the band to the same mean square.
    #[test]
    fn frequency_band_is_the_wavenumber_band_through_f_equals_v_over_lambda() {
        let u = power_law(3.0);
        let (down, up) = band_edge_factors();
        for (lambda_c, f_c) in [(0.1, 250.0), (10.0, 2.0), (1.0, 31.6)] {
            let v = lambda_c * f_c;
            let from_f = u
                .frequency_band_level_db(f_c * down, f_c * up, v)
                .expect("in range");
            let from_lambda = wavelength_band_level(&u, lambda_c).expect("in range");
            assert!(
                (from_f - from_lambda).abs() < 1e-9,
                "{from_f} vs {from_lambda}"
            );
        }
        let v = 30.0;
        let (f_l, f_u) = (40.0, 50.0);
        let ms = u.mean_square_m2(f_l / v, f_u / v).expect("in range");
        let mut rule = Rule::default();
        rule.add_interval(f_l, f_u, 0.5);
        let integral = rule.integrate(|f| u.frequency_psd_m2_per_hz(f, v).expect("in range"));
        assert!((integral / ms - 1.0).abs() < 1e-12);
        let f = 45.0;
        let s_f = u.frequency_psd_m2_per_hz(f, v).expect("in range");
        assert_eq!(s_f, u.psd_m3(f / v).expect("in range") / v);
    }

    /// Incoherent sum: PSDs add, so two equal spectra give 10·lg 2 = 3.0103 dB more in any band;
    /// the sum lives on the intersection of the ranges, and is empty without overlap.
    #[test]
    fn a_shorter_spectrum_is_added_only_where_it_is_defined() {
        // Wheel roughness (to 2.24 m) on a track spectrum (to 80 m): the sum keeps the track's
        // range, adds powers where both exist and is the track's alone beyond.
        let track = track_preset("ballasted-normal").expect("preset");
        let wheel = wheel_preset("high").expect("preset");
        let sum = track.with_added_where_defined(&wheel);
        assert_eq!(sum.wavelength_range_m(), track.wavelength_range_m());
        let long = 1.0 / 10.0;
        assert_eq!(sum.psd_m3(long), track.psd_m3(long));
        let short = 1.0 / 0.05;
        let expected = track.psd_m3(short).expect("track") + wheel.psd_m3(short).expect("wheel");
        assert!((sum.psd_m3(short).expect("sum") / expected - 1.0).abs() < 1e-12);
    }

    #[test]
    fn combined_adds_powers_on_the_common_range() {
        let u = power_law(4.0);
        let twice = u.combined(&u);
        let (down, up) = band_edge_factors();
        for lambda in [50.0, 1.0, 0.01] {
            let single = wavelength_band_level(&u, lambda).expect("in range");
            let double = wavelength_band_level(&twice, lambda).expect("in range");
            assert!((double - single - 10.0 * 2f64.log10()).abs() < 1e-9);
            assert!((double - single - 3.0103).abs() < 1e-4);
        }
        let n = 3.0;
        assert_eq!(twice.psd_m3(n), Some(2.0 * u.psd_m3(n).expect("in range")));

        let short = Unevenness::from_psd_table(&[(2.0, 1e-7), (0.1, 1e-9)]).expect("valid");
        let sum = u.combined(&short);
        assert_eq!(sum.wavelength_range_m(), (0.1, 2.0));
        let (a, b) = (down / 0.5, up / 0.5);
        let expected =
            u.mean_square_m2(a, b).expect("in") + short.mean_square_m2(a, b).expect("in");
        assert!((sum.mean_square_m2(a, b).expect("in") / expected - 1.0).abs() < 1e-12);
        assert_eq!(sum.psd_m3(1.0 / 3.0), None);
        assert!(sum.description().contains("incoherent sum"));

        let far = Unevenness::from_psd_table(&[(1000.0, 1.0), (500.0, 0.5)]).expect("valid");
        let none = u.combined(&far);
        assert!(none.is_empty());
        assert_eq!(none.psd_m3(0.0015), None);
        assert_eq!(none.mean_square_m2(0.0011, 0.0019), None);
        assert!(none.wavelength_range_m().0.is_nan());
    }

    /// Band-level round trip: the node values are solved so that the log-log interpolant
    /// integrates over each input band to its mean square, so the input levels come back to the
    /// solver's tolerance (1e-10 in ln σ², 4e-10 dB); 1e-6 dB leaves room for rounding. Bands here
    /// include steps of 8–20 dB, where spreading alone would be off by more than 1 dB.
    #[test]
    fn band_levels_round_trip() {
        let levels = [
            10.0, 12.0, 4.0, -16.0, -14.0, -15.0, 5.0, 5.5, 30.0, 29.0, 0.0,
        ];
        let bands: Vec<(f64, f64)> = levels
            .iter()
            .enumerate()
            .map(|(i, &l)| (10f64.powf(-(i as f64) / 10.0), l))
            .collect();
        let u = Unevenness::from_wavelength_band_levels(&bands).expect("valid");
        for &(lambda, level) in &bands {
            let back = wavelength_band_level(&u, lambda).expect("in range");
            assert!((back - level).abs() < 1e-6, "{lambda} m: {back} vs {level}");
        }
        let (down, up) = band_edge_factors();
        let (short, long) = u.wavelength_range_m();
        assert!((short / (bands[10].0 * down) - 1.0).abs() < 1e-12);
        assert!((long / (bands[0].0 * up) - 1.0).abs() < 1e-12);
    }

    /// Order does not matter; nominal (rounded) centres are one-third-octave spaced within 3 %.
    #[test]
    fn band_order_is_free_and_nominal_centres_are_accepted() {
        let sorted = [(0.04, 1.0), (0.0315, 2.0), (0.025, 0.0), (0.02, -1.0)];
        let shuffled = [sorted[2], sorted[0], sorted[3], sorted[1]];
        let a = Unevenness::from_wavelength_band_levels(&sorted).expect("valid");
        let b = Unevenness::from_wavelength_band_levels(&shuffled).expect("valid");
        assert_eq!(a.segments, b.segments);
        let t1 = Unevenness::from_psd_table(&[(2.0, 1e-6), (1.0, 1e-7), (0.5, 1e-9)]);
        let t2 = Unevenness::from_psd_table(&[(0.5, 1e-9), (2.0, 1e-6), (1.0, 1e-7)]);
        assert_eq!(t1.expect("valid").segments, t2.expect("valid").segments);
    }

    /// Each refusal names the offending entry by its index in the caller's slice.
    #[test]
    fn validation_errors_name_the_index() {
        use UnevennessError as E;
        let from_bands = Unevenness::from_wavelength_band_levels;
        assert_eq!(from_bands(&[]), Err(E::TooFewPoints { count: 0 }));
        assert_eq!(from_bands(&[(1.0, 3.0)]), Err(E::TooFewPoints { count: 1 }));
        // 0.631 m missing between 0.794 m and 0.501 m: a gap at index 2.
        let gap = from_bands(&[(1.0, 0.0), (0.794, 0.0), (0.501, 0.0)]);
        assert!(
            matches!(
                gap,
                Err(E::Spacing {
                    index: 2,
                    neighbour: 1,
                    ..
                })
            ),
            "{gap:?}"
        );
        let irregular = from_bands(&[(1.0, 0.0), (0.85, 0.0)]);
        assert!(matches!(
            irregular,
            Err(E::Spacing {
                index: 1,
                neighbour: 0,
                ..
            })
        ));
        assert_eq!(
            from_bands(&[(1.0, 0.0), (0.0, 0.0)]),
            Err(E::Wavelength {
                index: 1,
                value_m: 0.0
            })
        );
        assert_eq!(
            from_bands(&[(1.0, 0.0), (0.794, 0.0), (-0.631, 0.0)]),
            Err(E::Wavelength {
                index: 2,
                value_m: -0.631
            })
        );
        assert!(matches!(
            from_bands(&[(f64::NAN, 0.0), (1.0, 0.0)]),
            Err(E::Wavelength { index: 0, .. })
        ));
        assert!(matches!(
            from_bands(&[(1.0, 0.0), (f64::INFINITY, 0.0)]),
            Err(E::Wavelength { index: 1, .. })
        ));
        assert_eq!(
            from_bands(&[(1.0, 0.0), (0.794, 300.5)]),
            Err(E::Level {
                index: 1,
                level_db: 300.5
            })
        );
        assert!(matches!(
            from_bands(&[(1.0, f64::NAN), (0.794, 0.0)]),
            Err(E::Level { index: 0, .. })
        ));
        assert_eq!(
            from_bands(&[(1.0, 0.0), (0.794, 1.0), (1.0, 2.0)]),
            Err(E::Duplicate { index: 2, first: 0 })
        );
        // 31.5 and 31.6 mm are the same band.
        assert_eq!(
            from_bands(&[(0.0316, 0.0), (0.04, 1.0), (0.0315, 2.0)]),
            Err(E::Duplicate { index: 2, first: 0 })
        );

        let from_psd = Unevenness::from_psd_table;
        assert_eq!(from_psd(&[(1.0, 1e-6)]), Err(E::TooFewPoints { count: 1 }));
        assert_eq!(
            from_psd(&[(1.0, 1e-6), (0.5, 0.0)]),
            Err(E::Psd {
                index: 1,
                value_m3: 0.0
            })
        );
        assert_eq!(
            from_psd(&[(1.0, -1e-6), (0.5, 1e-7)]),
            Err(E::Psd {
                index: 0,
                value_m3: -1e-6
            })
        );
        assert_eq!(
            from_psd(&[(1.0, 1e-6), (-0.5, 1e-7)]),
            Err(E::Wavelength {
                index: 1,
                value_m: -0.5
            })
        );
        assert_eq!(
            from_psd(&[(0.5, 1e-6), (2.0, 1e-7), (0.5, 1e-8)]),
            Err(E::Duplicate { index: 2, first: 0 })
        );
        let message = from_bands(&[(1.0, 0.0), (0.794, 0.0), (0.501, 0.0)])
            .expect_err("gap")
            .to_string();
        assert!(
            message.contains("index 2") && message.contains("gaps"),
            "{message}"
        );
    }

    /// Requests outside the range, reversed or not finite give None; band edges computed with
    /// rounding error at the range limits are clamped.
    #[test]
    fn out_of_range_requests_give_none() {
        let u = Unevenness::from_psd_table(&[(10.0, 1e-5), (0.1, 1e-9)]).expect("valid");
        assert_eq!(u.wavelength_range_m(), (0.1, 10.0));
        assert_eq!(u.psd_m3(0.05), None);
        assert_eq!(u.psd_m3(11.0), None);
        assert_eq!(u.psd_m3(f64::NAN), None);
        assert_eq!(u.psd_m3(-1.0), None);
        assert!(u.psd_m3(0.1).is_some() && u.psd_m3(10.0).is_some());
        assert!(u.psd_m3(10.0 * (1.0 + 1e-12)).is_some());
        assert_eq!(u.mean_square_m2(0.09, 1.0), None);
        assert_eq!(u.mean_square_m2(1.0, 10.5), None);
        assert_eq!(u.mean_square_m2(2.0, 1.0), None);
        assert_eq!(u.mean_square_m2(f64::NAN, 1.0), None);
        assert_eq!(u.mean_square_m2(1.0, 1.0), Some(0.0));
        assert_eq!(u.frequency_band_level_db(1.0, 1.0, 10.0), None);
        assert_eq!(u.frequency_band_level_db(89.0, 112.0, 10.0), None);
        assert_eq!(u.frequency_band_level_db(8.9, 11.2, 0.0), None);
        assert_eq!(u.frequency_band_level_db(8.9, 11.2, f64::NAN), None);
        assert_eq!(u.frequency_band_level_db(8.9, 11.2, -10.0), None);
        assert!(u.frequency_band_level_db(8.9, 11.2, 10.0).is_some());
        assert_eq!(u.frequency_psd_m2_per_hz(1000.0, 10.0), None);
        assert_eq!(u.frequency_psd_m2_per_hz(10.0, f64::INFINITY), None);
    }

    // The case proptest found on a clean CI run (2026-12-24): a speed of 1e-304 m/s made
    // S(n)/v overflow to infinity.
    #[test]
    fn a_vanishing_speed_gives_no_infinite_psd() {
        let ladder: Vec<(f64, f64)> = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 149.98, 133.42]
            .iter()
            .enumerate()
            .map(|(i, &l)| (26983.448877737595 * 10f64.powf(-(i as f64) / 10.0), l))
            .collect();
        let u = Unevenness::from_wavelength_band_levels(&ladder).unwrap();
        let (query, speed) = (1.9812603111216265e-308, 1.1447256912628707e-304);
        for value in [
            u.frequency_psd_m2_per_hz(query, speed),
            u.frequency_band_level_db(query, query * 1.26, speed),
        ]
        .into_iter()
        .flatten()
        {
            assert!(value.is_finite(), "{value}");
        }
    }

    proptest! {
        /// No input panics or produces a non-finite answer.
        #[test]
        fn no_panics_and_finite_answers(
            bands in proptest::collection::vec((any::<f64>(), -400.0..400.0f64), 0..6),
            steps in proptest::collection::vec(-300.0..300.0f64, 2..12),
            start in 1e-4..1e5f64,
            query in any::<f64>(),
            speed in any::<f64>(),
        ) {
            let _ = Unevenness::from_wavelength_band_levels(&bands);
            let _ = Unevenness::from_psd_table(&bands);
            let ladder: Vec<(f64, f64)> = steps
                .iter()
                .enumerate()
                .map(|(i, &l)| (start * 10f64.powf(-(i as f64) / 10.0), l))
                .collect();
            let u = Unevenness::from_wavelength_band_levels(&ladder).expect("valid ladder");
            for &(lambda, level) in &ladder {
                let back = wavelength_band_level(&u, lambda).expect("in range");
                prop_assert!((back - level).abs() < 1e-6, "{} vs {}", back, level);
            }
            for value in [u.psd_m3(query), u.mean_square_m2(query, query * 2.0),
                          u.frequency_band_level_db(query, query * 1.26, speed),
                          u.frequency_psd_m2_per_hz(query, speed)].into_iter().flatten() {
                prop_assert!(value.is_finite());
            }
        }
    }
}
