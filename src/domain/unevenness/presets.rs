//! Track and wheel unevenness presets, with the provenance of every parameter and table.
//!
//! Research note: `shared/research/vehicle-model.md` §3 (sources, tables and cross-checks).

use super::{Fra, OreB176, Segment, Term, Unevenness};

/// A preset's id, description and source text, for a GET endpoint listing them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PresetInfo {
    pub id: &'static str,
    pub description: &'static str,
    pub source: &'static str,
}

/// Ids accepted by [`track_preset`].
pub const TRACK_PRESETS: &[&str] = &[
    "ballasted-normal",
    "german-low",
    "german-high",
    "fra-class-6",
];

/// Ids accepted by [`wheel_preset`]. A perfectly smooth wheel ("none") is not a preset: the caller
/// leaves the wheel term out.
pub const WHEEL_PRESETS: &[&str] = &["high", "high@1", "composite-block", "disc-braked"];

/// What preset `high` (version 2, the default) adds to the CNOSSOS-EU cast-iron
/// tread (EU3), calibrated on T2's ΔTVI of paper Table 4 (docs/calc/calibrate_presets.py): the
/// paper's measured high roughness (its ref. [14]) is not public, and no published wheel
/// roughness above EU3 was found, so this raise lies outside the published classes.
pub const CALIBRATED_HIGH_WHEEL_RAISE_DB: f64 = 5.0;

// ---------------------------------------------------------------------------------------------
// ORE B176 / "German" vertical-level spectra
// ---------------------------------------------------------------------------------------------

/// ORE B176 / German high-speed track spectra, vertical level:
/// S(Ω) = A_v·Ω_c² / ((Ω² + Ω_r²)(Ω² + Ω_c²)) in m²/(rad/m), Ω in rad/m (one-sided).
/// Ω_c = 0.8246 rad/m, Ω_r = 0.0206 rad/m; A_v in m·rad below. Transcribed (research note §3.1)
/// from a stored MATLAB file of the "high speed railway German spectra" (index id 20344660125,
/// repository not identified: A_v = 4.032e-7 "very good", 10.80e-7 "good", λ 0.5–80 m), a second
/// full transcription (index id 54524734296) and TTB-2D `A04_Options.m` @ebb0721d (low level only,
/// via Guo, Xia, De Roeck & Liu 2012). Independent check: the GENSYS TRC_IPSD "ORE B176 high
/// level" breakpoints (<http://www.gensys.se/doc_html/trc_ipsd.html>) equal 2π·S_high(2πn) to 4
/// digits (tested below).
const ORE_B176_OMEGA_C_RAD_PER_M: f64 = 0.8246;
const ORE_B176_OMEGA_R_RAD_PER_M: f64 = 0.0206;
/// "Low disturbance" level (the "very good" of the MATLAB source).
const ORE_B176_A_V_LOW: f64 = 4.032e-7;
/// "High disturbance" level (the "good" of the MATLAB source).
const ORE_B176_A_V_HIGH: f64 = 1.080e-6;
/// Validity of the German spectra as stated by the MATLAB source (λ 0.5–80 m); the presets stop
/// there. (TTB-2D uses 3–150 m.)
const ORE_B176_SHORTEST_M: f64 = 0.5;
const ORE_B176_LONGEST_M: f64 = 80.0;

// ---------------------------------------------------------------------------------------------
// FRA class 6
// ---------------------------------------------------------------------------------------------

/// US FRA track-class vertical-profile spectrum in its k = 0.25 form:
/// S(Ω) = k·A_v·Ω_c² / (Ω²(Ω² + Ω_c²)) in cm²/(rad/m) with A_v in cm²·rad/m, Ω in rad/m.
/// k = 0.25, Ω_c = 0.8245 rad/m, class 6 (the best class) A_v = 0.0339 cm²·rad/m, valid
/// λ = 1.524–304.8 m (5–1000 ft). From TTB-2D `A04_Options.m` @ebb0721d (citing Berawi, PhD
/// thesis, FEUP), with the same A_v and factor 0.25 (λ 1.5–300 m) in the stored MATLAB file
/// above (index id 20344660125). Conflicts, unresolved (research note §3.1): STEM
/// `docs/formulation.rst` @93fee8d3 (citing Lei & Noda 2002) has the same A_v without k and
/// with an extra 2π, and TTB-2D's Frýba (Dynamics of Railway Bridges, 1996) form gives class 6
/// 11–19 dB lower at 10 m. Do not mix the forms.
const FRA_K: f64 = 0.25;
const FRA_OMEGA_C_RAD_PER_M: f64 = 0.8245;
const FRA_CLASS_6_A_V_CM2_RAD_PER_M: f64 = 0.0339;
const FRA_SHORTEST_M: f64 = 1.524;
const FRA_LONGEST_M: f64 = 304.8;
/// cm² → m².
const CM2_TO_M2: f64 = 1e-4;

// ---------------------------------------------------------------------------------------------
// CNOSSOS-EU roughness tables
// ---------------------------------------------------------------------------------------------

/// Number of CNOSSOS-EU roughness bands: one-third-octave wavelength bands 2000 mm → 0.8 mm.
const CNOSSOS_BANDS: usize = 35;

/// Centre wavelength of CNOSSOS band i (0 = 2000 mm … 34 = 0.8 mm): the exact base-10 series
/// λ_i = 10^((33 − i)/10) mm, as NoiseModelling evaluates it (`RailwayCnossos.getLWRoughness`,
/// `Math.pow(10, m / 10)` for m = 33 … −1) @35d2da1b.
fn cnossos_centre_m(i: usize) -> f64 {
    10f64.powf((33.0 - i as f64) / 10.0) * 1e-3
}

/// CNOSSOS-EU rail roughness "average network" (EU4, "normally maintained smooth"), one-third-
/// octave wavelength band levels in dB re 1 µm, bands 2000 → 0.8 mm (nominal centres in the
/// comments, exact centres from [`cnossos_centre_m`]). Source: CNOSSOS-EU (Kephalopoulos, Paviotti & Anfosso-Lédée
/// 2012, JRC Reference Report EUR 25379 EN), railway roughness input data from the IMAGINE
/// project (the table number in the report was not verified here). Values transcribed from
/// NoiseModelling (GPL-3; data only, no code) `noisemodelling-emission/src/main/resources/org/
/// noise_planet/noisemodelling/emission/railway/RailwayEmissionCnossos.json`,
/// `Track.RailRoughness.EU4.Values`, @35d2da1b5d871927779430c7e7807b5765e2bdc1; the 2000–50 mm
/// values agree with the research note's §3.4 table (tested below).
const CNOSSOS_RAIL_AVERAGE_NETWORK_DB: [f64; CNOSSOS_BANDS] = [
    35.0,  // 2000 mm
    31.0,  // 1600 mm
    28.0,  // 1250 mm
    25.0,  // 1000 mm
    23.0,  // 800 mm
    20.0,  // 630 mm
    17.0,  // 500 mm
    13.5,  // 400 mm
    10.5,  // 315 mm
    9.0,   // 250 mm
    6.5,   // 200 mm
    5.5,   // 160 mm
    5.0,   // 125 mm
    3.5,   // 100 mm
    2.0,   // 80 mm
    0.1,   // 63 mm
    -0.2,  // 50 mm
    -0.3,  // 40 mm
    -0.8,  // 31.5 mm
    -3.0,  // 25 mm
    -5.0,  // 20 mm
    -7.0,  // 16 mm
    -8.0,  // 12.5 mm
    -9.0,  // 10 mm
    -10.0, // 8 mm
    -12.0, // 6.3 mm
    -13.0, // 5 mm
    -14.0, // 4 mm
    -15.0, // 3.15 mm
    -16.0, // 2.5 mm
    -17.0, // 2 mm
    -18.0, // 1.6 mm
    -19.0, // 1.25 mm
    -19.0, // 1 mm
    -19.0, // 0.8 mm
];

/// CNOSSOS-EU wheel roughness, cast-iron block-braked tread (EU3, "cast iron tread"), dB re 1 µm,
/// same 35 bands and source as [`CNOSSOS_RAIL_AVERAGE_NETWORK_DB`]:
/// `Vehicle.WheelRoughness.EU3.Values` @35d2da1b (full stored precision). The values above about
/// 200 mm and below 2 mm are flat continuations in the source.
const CNOSSOS_WHEEL_CAST_IRON_DB: [f64; CNOSSOS_BANDS] = [
    2.168461586134174,  // 2000 mm
    2.168461586134174,  // 1600 mm
    2.168461586134174,  // 1250 mm
    2.168461586134174,  // 1000 mm
    2.168461586134174,  // 800 mm
    2.168461586134174,  // 630 mm
    2.168461586134174,  // 500 mm
    2.168461586134174,  // 400 mm
    2.168461586134174,  // 315 mm
    2.168461586134174,  // 250 mm
    2.168461586134174,  // 200 mm
    2.367004589322595,  // 160 mm
    0.614781263900754,  // 125 mm
    2.610924413363449,  // 100 mm
    5.756528561202869,  // 80 mm
    8.778461586134174,  // 63 mm
    11.11001151291529,  // 50 mm
    10.95837155865965,  // 40 mm
    9.791459375057219,  // 31.5 mm
    7.491604590973592,  // 25 mm
    5.148695207491488,  // 20 mm
    3.022589893365378,  // 16 mm
    1.28616199715323,   // 12.5 mm
    0.167997434442427,  // 10 mm
    -0.702413370803574, // 8 mm
    -1.167439464293351, // 6.3 mm
    -1.02041103167661,  // 5 mm
    0.271557355244967,  // 4 mm
    0.238403459692385,  // 3.15 mm
    1.321311142906995,  // 2.5 mm
    3.097108457482452,  // 2 mm
    3.097108457482452,  // 1.6 mm
    3.097108457482452,  // 1.25 mm
    3.097108457482452,  // 1 mm
    3.097108457482452,  // 0.8 mm
];

/// CNOSSOS-EU wheel roughness, composite block-braked tread (EU4, "composite"), dB re 1 µm:
/// `Vehicle.WheelRoughness.EU4.Values` @35d2da1b. Flat continuation above 100 mm and below 2 mm.
const CNOSSOS_WHEEL_COMPOSITE_DB: [f64; CNOSSOS_BANDS] = [
    -3.95419018689975,  // 2000 mm
    -3.95419018689975,  // 1600 mm
    -3.95419018689975,  // 1250 mm
    -3.95419018689975,  // 1000 mm
    -3.95419018689975,  // 800 mm
    -3.95419018689975,  // 630 mm
    -3.95419018689975,  // 500 mm
    -3.95419018689975,  // 400 mm
    -3.95419018689975,  // 315 mm
    -3.95419018689975,  // 250 mm
    -3.95419018689975,  // 200 mm
    -3.95419018689975,  // 160 mm
    -3.95419018689975,  // 125 mm
    -3.95419018689975,  // 100 mm
    -4.341299537395543, // 80 mm
    -4.620974767837635, // 63 mm
    -4.897055026064954, // 50 mm
    -5.222436281288831, // 40 mm
    -6.308578167786185, // 31.5 mm
    -6.798467723797528, // 25 mm
    -7.240263355022869, // 20 mm
    -7.269624675426479, // 16 mm
    -7.271295786579055, // 12.5 mm
    -7.139967758266058, // 10 mm
    -6.937736627618217, // 8 mm
    -6.6786309297519,   // 6.3 mm
    -5.991369963895746, // 5 mm
    -3.748676578106019, // 4 mm
    -2.376692988528715, // 3.15 mm
    -2.590206897753383, // 2.5 mm
    -2.464430278717203, // 2 mm
    -2.464430278717203, // 1.6 mm
    -2.464430278717203, // 1.25 mm
    -2.464430278717203, // 1 mm
    -2.464430278717203, // 0.8 mm
];

/// CNOSSOS-EU wheel roughness, disc-braked wheel (EU5, "disc brake"), dB re 1 µm:
/// `Vehicle.WheelRoughness.EU5.Values` @35d2da1b. Flat continuation above 315 mm and below
/// 3.15 mm.
const CNOSSOS_WHEEL_DISC_DB: [f64; CNOSSOS_BANDS] = [
    -5.93,  // 2000 mm
    -5.93,  // 1600 mm
    -5.93,  // 1250 mm
    -5.93,  // 1000 mm
    -5.93,  // 800 mm
    -5.93,  // 630 mm
    -5.93,  // 500 mm
    -5.93,  // 400 mm
    -5.93,  // 315 mm
    2.32,   // 250 mm
    2.82,   // 200 mm
    2.56,   // 160 mm
    1.22,   // 125 mm
    2.06,   // 100 mm
    0.92,   // 80 mm
    -0.25,  // 63 mm
    -1.57,  // 50 mm
    -2.85,  // 40 mm
    -4.94,  // 31.5 mm
    -7.0,   // 25 mm
    -8.58,  // 20 mm
    -9.32,  // 16 mm
    -9.51,  // 12.5 mm
    -10.12, // 10 mm
    -10.25, // 8 mm
    -10.33, // 6.3 mm
    -10.81, // 5 mm
    -10.91, // 4 mm
    -9.52,  // 3.15 mm
    -9.52,  // 2.5 mm
    -9.52,  // 2 mm
    -9.52,  // 1.6 mm
    -9.52,  // 1.25 mm
    -9.52,  // 1 mm
    -9.52,  // 0.8 mm
];

// ---------------------------------------------------------------------------------------------
// Preset catalogue
// ---------------------------------------------------------------------------------------------

const CNOSSOS_SOURCE: &str = "CNOSSOS-EU, Kephalopoulos, Paviotti & Anfosso-Lédée 2012, JRC \
     Reference Report EUR 25379 EN (IMAGINE roughness data); values from NoiseModelling \
     RailwayEmissionCnossos.json @35d2da1b";

const TRACK_INFO: [PresetInfo; 4] = [
    PresetInfo {
        id: "ballasted-normal",
        description: "Normally maintained ballasted track, λ 0.71 mm–80 m: the ORE B176 / German \
             low-disturbance vertical-level PSD for λ 2.24–80 m joined to the CNOSSOS-EU \
             'average network' rail roughness (EU4) for λ 0.71 mm–2.24 m; at the join the \
             CNOSSOS PSD lies 2.7 dB above the German one (2 m band levels 35.0 vs 32.8 dB).",
        source: "ORE B176 / German high-speed spectra (A_v = 4.032e-7 m·rad, Ω_c = 0.8246 rad/m, \
             Ω_r = 0.0206 rad/m, valid λ 0.5–80 m), as transcribed in TTB-2D A04_Options.m \
             @ebb0721d and stored MATLAB sources (research note vehicle-model.md §3.1); \
             CNOSSOS-EU, Kephalopoulos et al. 2012, JRC report EUR 25379 EN, rail roughness \
             'average network' EU4 (IMAGINE), values from NoiseModelling \
             RailwayEmissionCnossos.json @35d2da1b",
    },
    PresetInfo {
        id: "german-low",
        description: "ORE B176 / German low-disturbance vertical track level, λ 0.5–80 m.",
        source: "ORE B176 / German high-speed spectra, A_v = 4.032e-7 m·rad, Ω_c = 0.8246 rad/m, \
             Ω_r = 0.0206 rad/m, valid λ 0.5–80 m; as transcribed in TTB-2D A04_Options.m \
             @ebb0721d and stored MATLAB sources (research note vehicle-model.md §3.1)",
    },
    PresetInfo {
        id: "german-high",
        description: "ORE B176 / German high-disturbance vertical track level, λ 0.5–80 m.",
        source: "ORE B176 / German high-speed spectra, A_v = 1.080e-6 m·rad, Ω_c = 0.8246 rad/m, \
             Ω_r = 0.0206 rad/m, valid λ 0.5–80 m (stored MATLAB sources, research note \
             vehicle-model.md §3.1); equal to 4 digits to the GENSYS TRC_IPSD 'ORE B176 high \
             level' table (gensys.se/doc_html/trc_ipsd.html)",
    },
    PresetInfo {
        id: "fra-class-6",
        description: "US FRA class 6 (best class) vertical track profile, k = 0.25 form, \
             λ 1.524–304.8 m. The Frýba (1996) form of the FRA spectra is 11–19 dB lower for \
             the same class; the conflict is unresolved.",
        source: "FRA track-class spectrum S(Ω) = k·A_v·Ω_c²/(Ω²(Ω²+Ω_c²)), k = 0.25, \
             A_v = 0.0339 cm²·rad/m, Ω_c = 0.8245 rad/m; TTB-2D A04_Options.m @ebb0721d (citing \
             Berawi, PhD thesis, FEUP) and a stored MATLAB transcription (research note \
             vehicle-model.md §3.1)",
    },
];

const WHEEL_INFO: [PresetInfo; 4] = [
    PresetInfo {
        id: "high",
        description: "High wheel roughness, version 2 (also `high@2`): the CNOSSOS-EU cast-iron \
             block-braked tread (EU3) raised by 5 dB in every band, λ 0.71 mm–2.24 m, calibrated \
             on the paper's T2 (ΔTVI_2 +2.0 to +2.4 dB in Table 4; +2.3 dB here, EU3 alone gives \
             +0.7 dB). The \
             measured roughness the paper used (its ref. [14]) is not public and no published \
             wheel roughness above EU3 was found: the raise is a calibration, outside the \
             published classes (docs/calc/calibrate_presets.py).",
        source: CNOSSOS_SOURCE,
    },
    PresetInfo {
        id: "high@1",
        description: "High wheel roughness, version 1: CNOSSOS-EU cast-iron block-braked tread \
             (EU3), the roughest published wheel class, λ 0.71 mm–2.24 m. The T2 source of the \
             SILVARSTAR case (RIVAS D2.4, Gratacos & Mora 2013) is not public, so this stood in \
             for it.",
        source: CNOSSOS_SOURCE,
    },
    PresetInfo {
        id: "composite-block",
        description: "CNOSSOS-EU composite block-braked tread (EU4), λ 0.71 mm–2.24 m.",
        source: CNOSSOS_SOURCE,
    },
    PresetInfo {
        id: "disc-braked",
        description: "CNOSSOS-EU disc-braked wheel (EU5), λ 0.71 mm–2.24 m.",
        source: CNOSSOS_SOURCE,
    },
];

/// Each track preset's id, description and source text.
pub fn track_presets() -> Vec<PresetInfo> {
    TRACK_INFO.to_vec()
}

/// Each wheel preset's id, description and source text.
pub fn wheel_presets() -> Vec<PresetInfo> {
    WHEEL_INFO.to_vec()
}

fn info(catalogue: &[PresetInfo], id: &str) -> Option<PresetInfo> {
    catalogue.iter().copied().find(|p| p.id == id)
}

fn preset_description(info: &PresetInfo) -> String {
    format!("{}: {} Source: {}.", info.id, info.description, info.source)
}

/// A CNOSSOS table (35 bands 2000 → 0.8 mm) as a band-preserving log-log PSD.
fn cnossos_spectrum(levels_db: &[f64; CNOSSOS_BANDS]) -> Option<Unevenness> {
    let bands: Vec<(f64, f64)> = levels_db
        .iter()
        .enumerate()
        .map(|(i, &level)| (cnossos_centre_m(i), level))
        .collect();
    Unevenness::from_wavelength_band_levels(&bands).ok()
}

fn ore_b176(a_v: f64) -> Term {
    Term::OreB176(OreB176 {
        a_v,
        omega_r: ORE_B176_OMEGA_R_RAD_PER_M,
        omega_c: ORE_B176_OMEGA_C_RAD_PER_M,
    })
}

fn german(a_v: f64, info: &PresetInfo) -> Unevenness {
    Unevenness::single(
        1.0 / ORE_B176_LONGEST_M,
        1.0 / ORE_B176_SHORTEST_M,
        ore_b176(a_v),
        preset_description(info),
    )
}

/// German low for λ > 2.24 m, CNOSSOS average network up to 2.24 m. The join is the outer edge of
/// the CNOSSOS 2000 mm band (λ = 10^0.35 m), so every CNOSSOS band keeps its level and every
/// German band from 2.51 m up is the formula's. The long-wavelength limit is the German
/// formula's stated validity, 80 m. At the join the CNOSSOS PSD lies 2.7 dB above the German one
/// (2.56e-8 vs 4.76e-8 m³; band levels at 2 m: 35.0 vs 32.8 dB), a difference the research note's
/// cross-check (§3.4) finds typical: the two agree within 1–2 dB in band level over 0.4–2 m.
fn ballasted_normal(info: &PresetInfo) -> Option<Unevenness> {
    let rail = cnossos_spectrum(&CNOSSOS_RAIL_AVERAGE_NETWORK_DB)?;
    let (rail_low, rail_high) = rail.wavenumber_range()?;
    let rail_terms = rail.segments.first()?.terms.clone();
    Some(Unevenness {
        segments: vec![
            Segment {
                n_low: 1.0 / ORE_B176_LONGEST_M,
                n_high: rail_low,
                terms: vec![ore_b176(ORE_B176_A_V_LOW)],
            },
            Segment {
                n_low: rail_low,
                n_high: rail_high,
                terms: rail_terms,
            },
        ],
        description: preset_description(info),
    })
}

/// Track unevenness preset by id (see [`TRACK_PRESETS`] and [`track_presets`]).
pub fn track_preset(id: &str) -> Option<Unevenness> {
    let info = info(&TRACK_INFO, id)?;
    match id {
        "ballasted-normal" => ballasted_normal(&info),
        "german-low" => Some(german(ORE_B176_A_V_LOW, &info)),
        "german-high" => Some(german(ORE_B176_A_V_HIGH, &info)),
        "fra-class-6" => Some(Unevenness::single(
            1.0 / FRA_LONGEST_M,
            1.0 / FRA_SHORTEST_M,
            Term::Fra(Fra {
                k: FRA_K,
                a_v: FRA_CLASS_6_A_V_CM2_RAD_PER_M * CM2_TO_M2,
                omega_c: FRA_OMEGA_C_RAD_PER_M,
            }),
            preset_description(&info),
        )),
        _ => None,
    }
}

/// The name of exactly the version `id` selects: `high` is `high@2`.
pub fn wheel_preset_selector(id: &str) -> &str {
    if id == "high" { HIGH_VERSION_2 } else { id }
}

/// The name of `high`'s current version, accepted as an alias of `high`.
const HIGH_VERSION_2: &str = "high@2";

/// Wheel roughness preset by id (see [`WHEEL_PRESETS`] and [`wheel_presets`]).
pub fn wheel_preset(id: &str) -> Option<Unevenness> {
    let id = if id == HIGH_VERSION_2 { "high" } else { id };
    let info = info(&WHEEL_INFO, id)?;
    let (levels, raise_db) = match id {
        "high" => (&CNOSSOS_WHEEL_CAST_IRON_DB, CALIBRATED_HIGH_WHEEL_RAISE_DB),
        "high@1" => (&CNOSSOS_WHEEL_CAST_IRON_DB, 0.0),
        "composite-block" => (&CNOSSOS_WHEEL_COMPOSITE_DB, 0.0),
        "disc-braked" => (&CNOSSOS_WHEEL_DISC_DB, 0.0),
        _ => return None,
    };
    let raised = levels.map(|level| level + raise_db);
    Some(cnossos_spectrum(&raised)?.with_description(preset_description(&info)))
}

#[cfg(test)]
mod tests {
    use super::super::band_edge_factors;
    use super::*;

    fn band_level(u: &Unevenness, centre_m: f64) -> Option<f64> {
        let (down, up) = band_edge_factors();
        let ms = u.mean_square_m2(down / centre_m, up / centre_m)?;
        Some(10.0 * (ms / 1e-12).log10())
    }

    fn preset(id: &str) -> Unevenness {
        track_preset(id)
            .or_else(|| wheel_preset(id))
            .expect("known preset")
    }

    /// Research note §3.3 [CALC] (scipy quad of the same formulas): wavelength band levels in
    /// dB re 1 µm of German low / German high / FRA class 6, bands centred on λ = 10^(k/10) m.
    /// Rows: (k, German low, German high, FRA 6). The German 0.501 m band reaches below the
    /// stated validity 0.5 m and is refused.
    const RESEARCH_BAND_LEVELS: [(i32, f64, f64, f64); 7] = [
        (17, 58.5, 62.8, 61.8), // 50.1 m
        (15, 56.4, 60.7, 59.7), // 31.6 m
        (13, 54.1, 58.4, 57.3), // 20.0 m
        (10, 49.7, 54.0, 53.0), // 10.0 m
        (7, 43.5, 47.8, 46.8),  // 5.01 m
        (5, 38.4, 42.7, 41.7),  // 3.16 m
        (3, 32.8, 37.1, 36.1),  // 2.00 m
    ];

    /// ORE B176 and FRA band levels reproduce the research note's independent calculation
    /// (§3.3) to its printed 0.1 dB (tolerance 0.15 dB: rounding of the printed values).
    #[test]
    fn analytic_band_levels_match_the_research_table() {
        let (low, high, fra) = (
            preset("german-low"),
            preset("german-high"),
            preset("fra-class-6"),
        );
        for (k, l_low, l_high, l_fra) in RESEARCH_BAND_LEVELS {
            let centre = 10f64.powf(f64::from(k) / 10.0);
            for (u, expected) in [(&low, l_low), (&high, l_high), (&fra, l_fra)] {
                let level = band_level(u, centre).expect("in range");
                assert!(
                    (level - expected).abs() < 0.15,
                    "{centre} m: {level} vs {expected}"
                );
            }
        }
        // 1.00 m band: 24.1 / 28.3 dB; FRA class 6 is defined only from 1.524 m.
        assert!((band_level(&low, 1.0).expect("in range") - 24.1).abs() < 0.15);
        assert!((band_level(&high, 1.0).expect("in range") - 28.3).abs() < 0.15);
        assert_eq!(band_level(&fra, 1.0), None);
        assert_eq!(band_level(&low, 10f64.powf(-0.3)), None);
        assert_eq!(low.wavelength_range_m(), (0.5, 80.0));
        assert_eq!(fra.wavelength_range_m(), (1.524, 304.8));
    }

    /// Independent source for German high: the GENSYS TRC_IPSD "ORE B176 high level" table gives
    /// S(n) in m²/(1/m) at n = 0.02, 0.1, 0.2 1/m, to 4 digits.
    #[test]
    fn german_high_matches_the_gensys_table() {
        let high = preset("german-high");
        for (n, gensys) in [(0.02, 4.0897e-4), (0.1, 1.0863e-5), (0.2, 1.2931e-6)] {
            let s = high.psd_m3(n).expect("in range");
            assert!(
                (s / gensys - 1.0).abs() < 1e-4,
                "n {n}: {s:e} vs {gensys:e}"
            );
        }
    }

    /// Research note §3.5 [CALC]: German low on the frequency axis, bands at 10^(k/10) Hz, at
    /// 100 and 120 km/h (f = v/λ); the 63 Hz band at 100 km/h maps below 0.5 m and is refused.
    #[test]
    fn german_low_frequency_bands_match_the_research_table() {
        let low = preset("german-low");
        let (down, up) = band_edge_factors();
        let rows = [
            (0, 55.8, 56.7),
            (3, 52.0, 53.1),
            (6, 46.8, 48.3),
            (9, 39.6, 41.6),
            (12, 31.2, 33.5),
            (15, 22.4, 24.7),
        ];
        for (k, at_100, at_120) in rows {
            let f = 10f64.powf(f64::from(k) / 10.0);
            for (kmh, expected) in [(100.0, at_100), (120.0, at_120)] {
                let level = low
                    .frequency_band_level_db(f * down, f * up, kmh / 3.6)
                    .expect("in range");
                assert!(
                    (level - expected).abs() < 0.15,
                    "{f} Hz, {kmh} km/h: {level}"
                );
            }
        }
        let f = 10f64.powf(1.8);
        assert_eq!(
            low.frequency_band_level_db(f * down, f * up, 100.0 / 3.6),
            None
        );
    }

    /// The transcribed CNOSSOS rows agree with the research note's §3.4 table (printed to 0.1 dB)
    /// for its bands 2000 → 50 mm.
    #[test]
    fn cnossos_tables_match_the_research_note() {
        let research: [(&[f64; CNOSSOS_BANDS], [f64; 17]); 4] = [
            (
                &CNOSSOS_RAIL_AVERAGE_NETWORK_DB,
                [
                    35.0, 31.0, 28.0, 25.0, 23.0, 20.0, 17.0, 13.5, 10.5, 9.0, 6.5, 5.5, 5.0, 3.5,
                    2.0, 0.1, -0.2,
                ],
            ),
            (
                &CNOSSOS_WHEEL_CAST_IRON_DB,
                [
                    2.2, 2.2, 2.2, 2.2, 2.2, 2.2, 2.2, 2.2, 2.2, 2.2, 2.2, 2.4, 0.6, 2.6, 5.8, 8.8,
                    11.1,
                ],
            ),
            (&CNOSSOS_WHEEL_COMPOSITE_DB, {
                let mut row = [-4.0; 17];
                row[14] = -4.3;
                row[15] = -4.6;
                row[16] = -4.9;
                row
            }),
            (
                &CNOSSOS_WHEEL_DISC_DB,
                [
                    -5.9, -5.9, -5.9, -5.9, -5.9, -5.9, -5.9, -5.9, -5.9, 2.3, 2.8, 2.6, 1.2, 2.1,
                    0.9, -0.2, -1.6,
                ],
            ),
        ];
        for (table, printed) in research {
            for (i, (value, expected)) in table.iter().zip(printed).enumerate() {
                assert!((value - expected).abs() <= 0.05 + 1e-9, "band {i}: {value}");
            }
        }
        let nominal_mm = [2000.0, 50.0, 40.0, 10.0, 0.8];
        for (i, nominal) in [0, 16, 17, 23, 34].into_iter().zip(nominal_mm) {
            assert!((cnossos_centre_m(i) * 1e3 / nominal - 1.0).abs() < 0.01);
        }
    }

    /// Every CNOSSOS band level comes back from the preset spectra: the band-preserving node
    /// values reproduce each band's mean square to the solver tolerance (4e-10 dB; 1e-6 allows
    /// rounding). Spreading each band's mean square evenly and interpolating log-log without the
    /// correction (the solver's start) would misstate the bands at the 8 dB step of the
    /// disc-braked row by more than 1 dB.
    /// `high` (version 2) is EU3 raised by the calibrated 5 dB in every band: its PSD is EU3's
    /// times 10^0.5 at every wavenumber, and `high@2` names it too.
    #[test]
    fn high_version_2_is_eu3_raised_by_the_calibrated_level() {
        let v1 = preset("high@1");
        let v2 = preset("high");
        assert_eq!(preset("high@2").segments, v2.segments);
        for wavelength_m in [1.5, 0.5, 0.1, 0.01, 0.002] {
            let ratio =
                v2.psd_m3(1.0 / wavelength_m).unwrap() / v1.psd_m3(1.0 / wavelength_m).unwrap();
            let raise = 10.0 * ratio.log10();
            assert!(
                (raise - CALIBRATED_HIGH_WHEEL_RAISE_DB).abs() < 1e-6,
                "{wavelength_m} m: {raise}"
            );
        }
    }

    #[test]
    fn cnossos_presets_round_trip_their_tables() {
        let cases: [(Unevenness, &[f64; CNOSSOS_BANDS]); 4] = [
            (
                cnossos_spectrum(&CNOSSOS_RAIL_AVERAGE_NETWORK_DB).expect("valid"),
                &CNOSSOS_RAIL_AVERAGE_NETWORK_DB,
            ),
            (preset("high@1"), &CNOSSOS_WHEEL_CAST_IRON_DB),
            (preset("composite-block"), &CNOSSOS_WHEEL_COMPOSITE_DB),
            (preset("disc-braked"), &CNOSSOS_WHEEL_DISC_DB),
        ];
        for (u, table) in &cases {
            for (i, &level) in table.iter().enumerate() {
                let back = band_level(u, cnossos_centre_m(i)).expect("in range");
                assert!((back - level).abs() < 1e-6, "band {i}: {back} vs {level}");
            }
            let (short, long) = u.wavelength_range_m();
            assert!((short - 10f64.powf(-3.15)).abs() < 1e-12, "{short}");
            assert!((long - 10f64.powf(0.35)).abs() < 1e-12, "{long}");
        }

        let (down, up) = band_edge_factors();
        let centres: Vec<f64> = (0..CNOSSOS_BANDS)
            .map(|i| 1.0 / cnossos_centre_m(i))
            .collect();
        let spread = super::super::LogLogTable {
            ln_n: centres.iter().map(|n| n.ln()).collect(),
            ln_s: centres
                .iter()
                .zip(&CNOSSOS_WHEEL_DISC_DB)
                .map(|(n, l)| (1e-12 * 10f64.powf(l / 10.0) / (n * (up - down))).ln())
                .collect(),
        };
        let worst = centres
            .iter()
            .zip(&CNOSSOS_WHEEL_DISC_DB)
            .map(|(n, l)| (10.0 * (spread.integral(n * down, n * up) / 1e-12).log10() - l).abs())
            .fold(0.0, f64::max);
        assert!(worst > 1.0, "{worst}");
    }

    /// The composite: German low from 80 m down to the outer edge of the CNOSSOS 2 m band
    /// (2.24 m), CNOSSOS average network below; so the German bands from 2.51 m up and all
    /// CNOSSOS bands keep their levels, the range covers 0.05–50 m, and the PSD steps up by
    /// 2.7 dB at the join (the documented step).
    #[test]
    fn ballasted_normal_joins_german_low_and_cnossos() {
        let composite = preset("ballasted-normal");
        let german = preset("german-low");
        let (short, long) = composite.wavelength_range_m();
        assert!(short < 0.05 && long > 50.0);
        assert_eq!(long, 80.0);
        for k in 4..=18 {
            let centre = 10f64.powf(f64::from(k) / 10.0); // 2.51 … 63.1 m
            let a = band_level(&composite, centre).expect("in range");
            let b = band_level(&german, centre).expect("in range");
            assert!((a - b).abs() < 1e-9, "{centre} m");
        }
        for (i, &level) in CNOSSOS_RAIL_AVERAGE_NETWORK_DB.iter().enumerate() {
            let back = band_level(&composite, cnossos_centre_m(i)).expect("in range");
            assert!((back - level).abs() < 1e-6, "band {i}");
        }
        let join = 10f64.powf(-0.35);
        let german_side = composite.psd_m3(join).expect("in range");
        let cnossos_side = composite.psd_m3(join * (1.0 + 1e-6)).expect("in range");
        let step_db = 10.0 * (cnossos_side / german_side).log10();
        assert!((2.6..2.8).contains(&step_db), "{step_db}");
        assert!((german_side / german.psd_m3(join).expect("in range") - 1.0).abs() < 1e-12);
    }

    /// The catalogue and the constructors agree; every preset builds; unknown ids are None.
    #[test]
    fn preset_catalogue_is_consistent() {
        let track_ids: Vec<&str> = track_presets().iter().map(|p| p.id).collect();
        let wheel_ids: Vec<&str> = wheel_presets().iter().map(|p| p.id).collect();
        assert_eq!(track_ids, TRACK_PRESETS);
        assert_eq!(wheel_ids, WHEEL_PRESETS);
        for info in track_presets() {
            let u = track_preset(info.id).expect("builds");
            assert!(u.description().starts_with(info.id) && u.description().contains("Source"));
            assert!(!info.source.is_empty());
        }
        for info in wheel_presets() {
            let u = wheel_preset(info.id).expect("builds");
            assert!(u.description().contains("CNOSSOS-EU"));
        }
        assert!(track_preset("none").is_none() && wheel_preset("none").is_none());
        assert!(track_preset("high").is_none() && wheel_preset("german-low").is_none());
    }
}
