//! How finely the model's integrals are resolved: the numerical parameters that the cross-track
//! integrals (`cross_track`) and the along-track integrals of [`super::Site`] (its responses and
//! its rail receptance table) read.

/// Discretisation of the model's integrals; the defaults converge TM_L to better than 0.05 dB
/// against `refined()` (tested), and `docs/ground-model.md` §E lists the differences per band.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Discretisation {
    /// k_y panels (8 Gauss points each) per half-width β·k of the sharpest surface-wave pole.
    pub panels_per_pole_width: f64,
    /// k_y panels per period of cos(k_y y) at the farthest receiver.
    pub panels_per_period: f64,
    /// Points of the compliance table per pole half-width.
    pub table_points_per_pole_width: f64,
    /// The cross-track integral of the remainder ends at this many slowest S wavenumbers.
    pub max_wavenumber_factor: f64,
    /// …and no earlier than this many over the thinnest layer's thickness (layer effects decay
    /// like e^{−2kh}).
    pub layer_decay_lengths: f64,
    /// The along-track integral ends where e^{−k_x·d} has decayed by this many e-folds over the
    /// nearest receiver's distance d to the strip…
    pub decay_lengths: f64,
    /// …and beyond this many rail wavenumbers.
    pub rail_reach: f64,
    /// Relative tolerance of the adaptive along-track integral.
    pub along_track_tolerance: f64,
    /// Interval budget of the adaptive along-track integral.
    pub max_intervals: usize,
    /// Basis functions of the rigid strip's contact stress: at least this many…
    pub rigid_strip_min_terms: usize,
    /// …and one more per this much of κ·a beyond the first (κ the slowest shear wavenumber, a
    /// the strip's half-width), as the stress's shape grows more detailed.
    pub rigid_strip_kappa_a_per_term: f64,
}

impl Default for Discretisation {
    fn default() -> Self {
        Self {
            panels_per_pole_width: 1.0,
            panels_per_period: 1.0,
            table_points_per_pole_width: 16.0,
            max_wavenumber_factor: 6.0,
            layer_decay_lengths: 12.0,
            decay_lengths: 15.0,
            rail_reach: 8.0,
            along_track_tolerance: 1e-4,
            max_intervals: 400,
            rigid_strip_min_terms: 3,
            rigid_strip_kappa_a_per_term: 2.5,
        }
    }
}

impl Discretisation {
    /// Twice as fine in every respect, integrals reaching 1.5 times as far and a tolerance ten
    /// times tighter: the convergence check.
    pub fn refined(self) -> Self {
        Self {
            panels_per_pole_width: 2.0 * self.panels_per_pole_width,
            panels_per_period: 2.0 * self.panels_per_period,
            table_points_per_pole_width: 2.0 * self.table_points_per_pole_width,
            max_wavenumber_factor: 1.5 * self.max_wavenumber_factor,
            layer_decay_lengths: 1.5 * self.layer_decay_lengths,
            decay_lengths: 1.5 * self.decay_lengths,
            rail_reach: 1.5 * self.rail_reach,
            along_track_tolerance: 0.1 * self.along_track_tolerance,
            max_intervals: 4 * self.max_intervals,
            rigid_strip_min_terms: self.rigid_strip_min_terms + 2,
            rigid_strip_kappa_a_per_term: 0.5 * self.rigid_strip_kappa_a_per_term,
        }
    }
}
