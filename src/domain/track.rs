//! Railway tracks as layers continuous along x (docs/ground-model.md §C): the equations of motion
//! of each track type in the along-track wavenumber domain, for a unit vertical load on the rails.
//!
//! Both rails are one Euler–Bernoulli beam (twice the stiffness and mass of one rail) loaded at
//! the track centre; discrete railpads, fasteners and sleepers are smeared over their spacing.
//! Time convention e^{+iωt}; hysteretic loss factors multiply stiffnesses by (1 + iη).

use crate::domain::readable::readable;

use num_complex::Complex64;

/// One rail (the model doubles it for both rails). Paper Table 2: UIC 60.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rail {
    /// Bending stiffness of one rail, EI, in N·m².
    pub bending_stiffness_n_m2: f64,
    /// Mass of one rail per metre.
    pub mass_kg_m: f64,
    pub loss_factor: f64,
}

/// Ballasted track: rail, railpads, sleepers, ballast on a strip of the ground.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BallastedTrack {
    pub rail: Rail,
    /// Stiffness of one railpad in N/m.
    pub railpad_stiffness_n_m: f64,
    pub railpad_loss_factor: f64,
    /// Spacing of fasteners and sleepers in m.
    pub sleeper_spacing_m: f64,
    /// Mass of one sleeper in kg.
    pub sleeper_mass_kg: f64,
    /// Ballast mass per metre of track.
    pub ballast_mass_kg_m: f64,
    /// Ballast stiffness under one sleeper in N/m.
    pub ballast_stiffness_n_m: f64,
    pub ballast_loss_factor: f64,
    /// Width of the ballast's foot: the strip of ground the track loads.
    pub ballast_bottom_width_m: f64,
    /// Length of a sleeper across the track, m: where coupling `ballast_spread` starts.
    pub sleeper_length_m: f64,
    /// Distance between the two rails' centres (the rail seats), m.
    pub rail_seat_spacing_m: f64,
    /// Depth of ballast under the sleepers, m.
    pub ballast_height_m: f64,
    /// How far the load spreads sideways per metre of depth in the ballast (each side).
    pub load_spread_slope: f64,
}

/// Slab track: rail, fasteners, a concrete slab as a beam on a strip of the ground.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlabTrack {
    pub rail: Rail,
    /// Stiffness of one fastener (rail pad included) in N/m.
    pub fastener_stiffness_n_m: f64,
    pub fastener_loss_factor: f64,
    pub fastener_spacing_m: f64,
    pub slab_mass_kg_m: f64,
    /// Width of the slab: the strip of ground the track loads.
    pub slab_width_m: f64,
    pub slab_bending_stiffness_n_m2: f64,
    pub slab_loss_factor: f64,
}

/// A track, or none: a vertical point load on the bare ground (the soil-only case of profile v1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Track {
    None,
    Ballasted(BallastedTrack),
    Slab(SlabTrack),
}

/// Rail pads of the paper's site S2 ("about 70 % softer"), N/m per pad.
pub const SOFT_RAILPAD_STIFFNESS_N_M: f64 = 40e6;

impl Rail {
    /// Paper Table 2: EI 6.4 MN·m², 60 kg/m, loss factor 0.01 (per rail).
    pub const fn table2() -> Self {
        Self {
            bending_stiffness_n_m2: 6.4e6,
            mass_kg_m: 60.0,
            loss_factor: 0.01,
        }
    }
}

impl BallastedTrack {
    /// Paper Table 2, ballasted track: railpad 150 MN/m, η 0.3, spacing 0.6 m; sleeper 325 kg
    /// (2.6 × 0.25 × 0.2 m); ballast 1485 kg/m, 500 MN/m per sleeper, η 0.15, 0.3 m high, 3.0 m
    /// wide at the top and 3.6 m at the bottom; gauge (rail seats) 1.5 m. The mass per metre is
    /// what 1500 kg/m³ of ballast over 0.99 m² weighs. The sleeper's length, the gauge and the
    /// ballast's height enter only coupling `ballast_spread`, with the spread slope
    /// [`LOAD_SPREAD_SLOPE_2V_1H`].
    pub const fn table2() -> Self {
        Self {
            rail: Rail::table2(),
            railpad_stiffness_n_m: 150e6,
            railpad_loss_factor: 0.3,
            sleeper_spacing_m: 0.6,
            sleeper_mass_kg: 325.0,
            ballast_mass_kg_m: 1485.0,
            ballast_stiffness_n_m: 500e6,
            ballast_loss_factor: 0.15,
            ballast_bottom_width_m: 3.6,
            sleeper_length_m: 2.6,
            rail_seat_spacing_m: 1.5,
            ballast_height_m: 0.3,
            load_spread_slope: LOAD_SPREAD_SLOPE_2V_1H,
        }
    }

    /// Coupling `ballast_spread`'s footprint: (distance between the strips' centres, width of
    /// each) at the ballast's foot. Each rail seat bears on the sleeper length symmetric about it
    /// out to the sleeper's end, L − g (the sleeper's middle carries little: the tamped support
    /// under the rail seats, AREMA's and Eisenmann's effective bearing), widened on each side by
    /// the slope times the ballast's height. When the width reaches the spacing the two strips
    /// merge into one of width spacing + width.
    pub fn spread_footprint(&self) -> (f64, f64) {
        let bearing = self.sleeper_length_m - self.rail_seat_spacing_m;
        (
            self.rail_seat_spacing_m,
            bearing + 2.0 * self.load_spread_slope * self.ballast_height_m,
        )
    }
}

/// Sideways spread of load in ballast per unit depth: 2 vertical to 1 horizontal, the
/// geotechnical approximation for stress under a footing (about 27°). Eurocode EN 1991-2 §6.3.6.2
/// spreads rail loads through ballast at 4:1 (0.25); 45° (1.0) is the widest common rule.
pub const LOAD_SPREAD_SLOPE_2V_1H: f64 = 0.5;

impl SlabTrack {
    /// Paper Table 2, slab track: the same rail; fastener 120 MN/m, η 0.15, spacing 0.6 m; slab
    /// 3720 kg/m, 3.4 m wide, EI 233 MN·m², η 0.015. (The slab's torsion and mass moment of inertia
    /// do not enter a vertical model with a centred load.)
    pub const fn table2() -> Self {
        Self {
            rail: Rail::table2(),
            fastener_stiffness_n_m: 120e6,
            fastener_loss_factor: 0.15,
            fastener_spacing_m: 0.6,
            slab_mass_kg_m: 3720.0,
            slab_width_m: 3.4,
            slab_bending_stiffness_n_m2: 233e6,
            slab_loss_factor: 0.015,
        }
    }
}

/// A track parameter that is not physical, named as in the API.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{parameter} must lie between {min} and {max}, got {}", readable(.value))]
pub struct TrackError {
    pub parameter: &'static str,
    pub min: f64,
    pub max: f64,
    pub value: f64,
}

/// Physical ranges of the track parameters, about two decades around the Table 2 values and
/// covering real tracks (light rail to heavy haul, resilient to stiff fastenings). They also bound
/// the model's wavenumber grids, which the rail's wavenumbers set.
pub mod ranges {
    pub const RAIL_BENDING_STIFFNESS_N_M2: (f64, f64) = (1e5, 1e8);
    pub const RAIL_MASS_KG_M: (f64, f64) = (10.0, 200.0);
    /// Loss factors: below 1e-3 the track's free waves are nearly undamped poles on the real
    /// axis, which no finite quadrature resolves.
    pub const LOSS_FACTOR: (f64, f64) = (1e-3, 1.0);
    pub const SUPPORT_STIFFNESS_N_M: (f64, f64) = (1e6, 1e10);
    pub const SPACING_M: (f64, f64) = (0.3, 1.0);
    pub const SLEEPER_MASS_KG: (f64, f64) = (20.0, 1000.0);
    pub const BALLAST_MASS_KG_M: (f64, f64) = (50.0, 10_000.0);
    pub const STRIP_WIDTH_M: (f64, f64) = (0.5, 10.0);
    pub const SLAB_MASS_KG_M: (f64, f64) = (200.0, 20_000.0);
    pub const SLAB_BENDING_STIFFNESS_N_M2: (f64, f64) = (1e6, 1e11);
    /// Rail seats: metre gauge (about 1.07 m between rail centres) to broad gauge (1.74 m).
    pub const RAIL_SEAT_SPACING_M: (f64, f64) = (0.8, 2.0);
    /// Sleepers: at least 0.2 m longer than the rail seats are apart, at most 3.5 m.
    pub const SLEEPER_OVERHANG_M: f64 = 0.2;
    pub const SLEEPER_LENGTH_MAX_M: f64 = 3.5;
    pub const BALLAST_HEIGHT_M: (f64, f64) = (0.1, 1.0);
    /// 0 (no spread) to 45°.
    pub const LOAD_SPREAD_SLOPE: (f64, f64) = (0.0, 1.0);
}

fn within(parameter: &'static str, value: f64, (min, max): (f64, f64)) -> Result<(), TrackError> {
    if value.is_finite() && (min..=max).contains(&value) {
        Ok(())
    } else {
        Err(TrackError {
            parameter,
            min,
            max,
            value,
        })
    }
}

impl Rail {
    fn validate(&self) -> Result<(), TrackError> {
        within(
            "rail_bending_stiffness_n_m2",
            self.bending_stiffness_n_m2,
            ranges::RAIL_BENDING_STIFFNESS_N_M2,
        )?;
        within("rail_mass_kg_m", self.mass_kg_m, ranges::RAIL_MASS_KG_M)?;
        within("rail_loss_factor", self.loss_factor, ranges::LOSS_FACTOR)
    }
    /// Both rails: EI*(1 + iη)·k⁴ − mω² per metre.
    fn dynamic_stiffness(&self, k: f64, omega: f64) -> Complex64 {
        2.0 * (self.bending_stiffness_n_m2 * Complex64::new(1.0, self.loss_factor) * k.powi(4)
            - self.mass_kg_m * omega * omega)
    }
}

impl Track {
    /// Checks every parameter against `ranges`; the first offending one is named.
    pub fn validate(&self) -> Result<(), TrackError> {
        use ranges::*;
        match self {
            Track::None => Ok(()),
            Track::Ballasted(t) => {
                t.rail.validate()?;
                within(
                    "railpad_stiffness_n_m",
                    t.railpad_stiffness_n_m,
                    SUPPORT_STIFFNESS_N_M,
                )?;
                within("railpad_loss_factor", t.railpad_loss_factor, LOSS_FACTOR)?;
                within("sleeper_spacing_m", t.sleeper_spacing_m, SPACING_M)?;
                within("sleeper_mass_kg", t.sleeper_mass_kg, SLEEPER_MASS_KG)?;
                within("ballast_mass_kg_m", t.ballast_mass_kg_m, BALLAST_MASS_KG_M)?;
                within(
                    "ballast_stiffness_n_m",
                    t.ballast_stiffness_n_m,
                    SUPPORT_STIFFNESS_N_M,
                )?;
                within("ballast_loss_factor", t.ballast_loss_factor, LOSS_FACTOR)?;
                within(
                    "ballast_bottom_width_m",
                    t.ballast_bottom_width_m,
                    STRIP_WIDTH_M,
                )?;
                within(
                    "rail_seat_spacing_m",
                    t.rail_seat_spacing_m,
                    RAIL_SEAT_SPACING_M,
                )?;
                within(
                    "sleeper_length_m",
                    t.sleeper_length_m,
                    (
                        t.rail_seat_spacing_m + SLEEPER_OVERHANG_M,
                        SLEEPER_LENGTH_MAX_M,
                    ),
                )?;
                within("ballast_height_m", t.ballast_height_m, BALLAST_HEIGHT_M)?;
                within("load_spread_slope", t.load_spread_slope, LOAD_SPREAD_SLOPE)
            }
            Track::Slab(t) => {
                t.rail.validate()?;
                within(
                    "fastener_stiffness_n_m",
                    t.fastener_stiffness_n_m,
                    SUPPORT_STIFFNESS_N_M,
                )?;
                within("fastener_loss_factor", t.fastener_loss_factor, LOSS_FACTOR)?;
                within("fastener_spacing_m", t.fastener_spacing_m, SPACING_M)?;
                within("slab_mass_kg_m", t.slab_mass_kg_m, SLAB_MASS_KG_M)?;
                within("slab_width_m", t.slab_width_m, STRIP_WIDTH_M)?;
                within(
                    "slab_bending_stiffness_n_m2",
                    t.slab_bending_stiffness_n_m2,
                    SLAB_BENDING_STIFFNESS_N_M2,
                )?;
                within("slab_loss_factor", t.slab_loss_factor, LOSS_FACTOR)
            }
        }
    }

    pub fn rail(&self) -> Option<&Rail> {
        match self {
            Track::None => None,
            Track::Ballasted(t) => Some(&t.rail),
            Track::Slab(t) => Some(&t.rail),
        }
    }

    /// Width of the strip of ground the track loads; 0 for a point load.
    pub fn strip_width_m(&self) -> f64 {
        match self {
            Track::None => 0.0,
            Track::Ballasted(t) => t.ballast_bottom_width_m,
            Track::Slab(t) => t.slab_width_m,
        }
    }

    /// Wavenumber in rad/m beyond which the rails' bending dominates their support: the decay
    /// wavenumber of the rail on its pads, or its free bending wavenumber, whichever is larger.
    /// The along-track integral must reach well beyond it.
    pub fn rail_wavenumber_rad_m(&self, omega: f64) -> f64 {
        let (rail, support_per_m) = match self {
            Track::None => return 0.0,
            Track::Ballasted(t) => (t.rail, 2.0 * t.railpad_stiffness_n_m / t.sleeper_spacing_m),
            Track::Slab(t) => (
                t.rail,
                2.0 * t.fastener_stiffness_n_m / t.fastener_spacing_m,
            ),
        };
        let ei = 2.0 * rail.bending_stiffness_n_m2;
        let support = (support_per_m / ei).powf(0.25);
        let free = (2.0 * rail.mass_kg_m * omega * omega / ei).powf(0.25);
        support.max(free)
    }

    /// Response at along-track wavenumber `k` to a unit load on the rails, given the compliance
    /// `ground` (m²/N) of the loaded strip for a unit force per metre (0 for a rigid foundation).
    pub fn respond(&self, k: f64, omega: f64, ground: Complex64) -> TrackResponse {
        let w2 = omega * omega;
        match self {
            Track::None => TrackResponse {
                rail_displacement: None,
                ground_force: Complex64::ONE,
            },
            Track::Ballasted(t) => {
                let pad = 2.0 * t.railpad_stiffness_n_m / t.sleeper_spacing_m
                    * Complex64::new(1.0, t.railpad_loss_factor);
                let ballast = t.ballast_stiffness_n_m / t.sleeper_spacing_m
                    * Complex64::new(1.0, t.ballast_loss_factor);
                let sleeper_mass = t.sleeper_mass_kg / t.sleeper_spacing_m;
                // Ballast as a column with consistent mass: M/6·[2 1; 1 2] (Sheng et al. 1999).
                let coupling = ballast + t.ballast_mass_kg_m * w2 / 6.0;
                let ballast_diagonal = ballast - t.ballast_mass_kg_m * w2 / 3.0;
                // Force into the ground per sleeper displacement, with the foot on the ground:
                // F = coupling·w_s / (1 + G·ballast_diagonal), finite for a rigid ground (G = 0).
                let foot = 1.0 + ground * ballast_diagonal;
                let ground_force_per_sleeper = coupling / foot;
                let sleeper_stiffness = pad + ballast_diagonal
                    - sleeper_mass * w2
                    - coupling * ground * coupling / foot;
                let rail = t.rail.dynamic_stiffness(k, omega) + pad - pad * pad / sleeper_stiffness;
                let rail_displacement = 1.0 / rail;
                let sleeper_displacement = pad * rail_displacement / sleeper_stiffness;
                TrackResponse {
                    rail_displacement: Some(rail_displacement),
                    ground_force: ground_force_per_sleeper * sleeper_displacement,
                }
            }
            Track::Slab(t) => {
                let fastener = 2.0 * t.fastener_stiffness_n_m / t.fastener_spacing_m
                    * Complex64::new(1.0, t.fastener_loss_factor);
                let slab = t.slab_bending_stiffness_n_m2
                    * Complex64::new(1.0, t.slab_loss_factor)
                    * k.powi(4)
                    - t.slab_mass_kg_m * w2
                    + fastener;
                // Slab on the ground: F = w_slab/G = fastener·w_r / (1 + G·slab).
                let foot = 1.0 + ground * slab;
                let rail = t.rail.dynamic_stiffness(k, omega) + fastener
                    - fastener * fastener * ground / foot;
                let rail_displacement = 1.0 / rail;
                TrackResponse {
                    rail_displacement: Some(rail_displacement),
                    ground_force: fastener * rail_displacement / foot,
                }
            }
        }
    }
}

/// What a unit rail load produces at one along-track wavenumber.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackResponse {
    /// Rail displacement per unit load in m (per rad/m); none without a track.
    pub rail_displacement: Option<Complex64>,
    /// Force per metre the track puts on the ground strip, per unit load.
    pub ground_force: Complex64,
}

/// Receptance at the load of an infinite Euler beam, EI·w'''' − mω²w + s·w = δ(x), on a
/// foundation of complex stiffness `foundation_n_m2` per metre: the analytic oracle of the
/// rigid-foundation tests. See [`winkler_beam_transfer_receptance`].
pub fn winkler_beam_receptance(
    bending_stiffness: Complex64,
    mass_kg_m: f64,
    foundation_n_m2: Complex64,
    omega: f64,
) -> Complex64 {
    winkler_beam_transfer_receptance(bending_stiffness, mass_kg_m, foundation_n_m2, omega, 0.0)
}

/// Displacement at a separation x from a unit load on the same beam, by residues:
/// (1/2π)∫e^{ik|x|}dk/(EI k⁴ + q) = (i/4EI) Σ e^{ik_j|x|}/k_j³ over the roots of k⁴ = −q/EI in the
/// upper half plane, q = s − mω².
pub fn winkler_beam_transfer_receptance(
    bending_stiffness: Complex64,
    mass_kg_m: f64,
    foundation_n_m2: Complex64,
    omega: f64,
    separation_m: f64,
) -> Complex64 {
    let q = (foundation_n_m2 - mass_kg_m * omega * omega) / bending_stiffness;
    let root = (-q).powf(0.25);
    let mut sum = Complex64::ZERO;
    for j in 0..4 {
        let k = root * Complex64::from_polar(1.0, std::f64::consts::FRAC_PI_2 * j as f64);
        if k.im > 0.0 {
            sum += (Complex64::i() * k * separation_m.abs()).exp() / k.powi(3);
        }
    }
    Complex64::new(0.0, 0.25) * sum / bending_stiffness
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table2_tracks_are_valid_and_a_bad_parameter_is_named() {
        assert!(
            Track::Ballasted(BallastedTrack::table2())
                .validate()
                .is_ok()
        );
        assert!(Track::Slab(SlabTrack::table2()).validate().is_ok());
        let mut track = BallastedTrack::table2();
        track.ballast_loss_factor = -0.1;
        let err = Track::Ballasted(track).validate().unwrap_err();
        assert_eq!(err.parameter, "ballast_loss_factor");
    }

    #[test]
    fn static_winkler_beam_receptance_is_the_textbook_one() {
        // Static: w(0) = 1/(8 EI β³), β = (s/4EI)^{1/4} (Hetényi 1946).
        let (ei, s): (f64, f64) = (12.8e6, 500e6);
        let beta = (s / (4.0 * ei)).powf(0.25);
        let expected = 1.0 / (8.0 * ei * beta.powi(3));
        let got =
            winkler_beam_receptance(Complex64::new(ei, 0.0), 0.0, Complex64::new(s, 0.0), 0.0);
        assert!((got.re - expected).abs() < 1e-12 * expected && got.im.abs() < 1e-12 * expected);
    }

    #[test]
    fn a_rigid_ground_takes_the_whole_load_statically() {
        // At ω = 0 and k = 0 the track is springs in series on a rigid base: all of the unit
        // load reaches the ground.
        for track in [
            Track::Ballasted(BallastedTrack::table2()),
            Track::Slab(SlabTrack::table2()),
        ] {
            let response = track.respond(0.0, 0.0, Complex64::ZERO);
            assert!((response.ground_force - 1.0).norm() < 1e-12, "{track:?}");
        }
    }
}
