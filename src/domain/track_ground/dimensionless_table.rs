//! The remainder table of a homogeneous half-space, computed once for every frequency and every
//! soil of the same speed ratio and damping (docs/ground-model.md §D). With hysteretic damping
//! the moduli do not depend on frequency, and scaling every wavenumber by κ = ω/c_s gives
//!
//! ```text
//! H(k, ω) = h(k/κ) / (G κ),   h = H of the soil with c_s = 1 m/s, ρ = 1 kg/m³ at ω = 1 rad/s,
//! ```
//!
//! G = ρ c_s² its real shear modulus, and h depends only on c_p/c_s and the damping ratio; the
//! asymptote A scales the same way, so the remainder R = H − A does too. The table's grid is
//! uniform in k/κ (`TableGrid`), so every frequency's table is the same numbers times 1/(Gκ):
//! a layered ground, whose layers set a length of their own, computes its table per frequency.

use std::sync::{Arc, Mutex};

use num_complex::Complex64;

use crate::domain::ground::halfspace::compliance_asymptote;
use crate::domain::ground::{HalfSpace, LayeredGround};

/// The remainder table's grid in units of the slowest shear wavenumber: the same at every
/// frequency of a ground (its fine part over the surface-wave poles, its coarse part beyond).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct TableGrid {
    pub(super) fine_step: f64,
    pub(super) fine_count: usize,
    pub(super) coarse_start: f64,
    pub(super) coarse_step: f64,
}

/// h − A in the dimensionless wavenumber, on a [`TableGrid`].
struct Dimensionless {
    ratio_bits: u64,
    damping_bits: u64,
    grid: TableGrid,
    fine: Vec<Complex64>,
    coarse: Vec<Complex64>,
}

/// Tables kept: one per speed ratio, damping and grid in use (the paper's sites share one).
const KEPT: usize = 16;
/// A coarse part longer than this (1 MiB) is computed for its request and not kept.
const MAX_KEPT_COARSE: usize = 1 << 16;

static TABLES: Mutex<Vec<Arc<Dimensionless>>> = Mutex::new(Vec::new());

/// The remainder at one frequency on `grid` scaled by κ: `fine_count` points from 0 and
/// `coarse_count` from the coarse start; from the shared dimensionless table where the ground is
/// homogeneous, else computed by `direct` (at each wavenumber in rad/m).
pub(super) fn remainder_values(
    ground: &LayeredGround,
    kappa: f64,
    grid: &TableGrid,
    coarse_count: usize,
    direct: impl Fn(f64) -> Complex64,
) -> (Vec<Complex64>, Vec<Complex64>) {
    let fine_k = |i: usize| i as f64 * grid.fine_step * kappa;
    let coarse_k = |i: usize| (grid.coarse_start + i as f64 * grid.coarse_step) * kappa;
    let soil = ground.halfspace();
    let table = if ground.layers().is_empty() {
        shared(soil, grid, coarse_count)
    } else {
        None
    };
    let Some(table) = table else {
        return (
            (0..grid.fine_count).map(|i| direct(fine_k(i))).collect(),
            (0..coarse_count).map(|i| direct(coarse_k(i))).collect(),
        );
    };
    let scale = 1.0 / (soil.shear_modulus_pa() * kappa);
    (
        table.fine.iter().map(|&v| v * scale).collect(),
        table.coarse[..coarse_count]
            .iter()
            .map(|&v| v * scale)
            .collect(),
    )
}

/// The kept table of this soil's kind with at least `coarse_count` coarse points, computed (or
/// lengthened) outside the lock: the values at a point never depend on which request made them.
/// None where the normalised soil is not valid (a speed ratio at the bound, rounded below it).
fn shared(soil: &HalfSpace, grid: &TableGrid, coarse_count: usize) -> Option<Arc<Dimensionless>> {
    let ratio = soil.p_wave_m_s() / soil.s_wave_m_s();
    let (ratio_bits, damping_bits) = (ratio.to_bits(), soil.damping_ratio().to_bits());
    let matches = |t: &Dimensionless| {
        t.ratio_bits == ratio_bits && t.damping_bits == damping_bits && t.grid == *grid
    };
    let kept = lock().iter().find(|t| matches(t)).cloned();
    if let Some(table) = &kept
        && table.coarse.len() >= coarse_count
    {
        return Some(table.clone());
    }
    let normalised = HalfSpace::new(1.0, ratio, 1.0, soil.damping_ratio()).ok()?;
    let unit = LayeredGround::homogeneous(normalised);
    let (c1, c3) = compliance_asymptote(&normalised);
    let shear = normalised.complex_shear_modulus_pa();
    let (a1, a3) = (c1 / shear, (c3 + 0.5 * c1) / shear);
    let remainder = |x: f64| {
        let q = x * x + 1.0;
        unit.surface_compliance(x, 1.0) - a1 / q.sqrt() - a3 / (q * q.sqrt())
    };
    let (fine, mut coarse) = match kept {
        Some(table) => (table.fine.clone(), table.coarse.clone()),
        None => (
            (0..grid.fine_count)
                .map(|i| remainder(i as f64 * grid.fine_step))
                .collect(),
            Vec::new(),
        ),
    };
    let from = coarse.len();
    coarse.extend(
        (from..coarse_count).map(|i| remainder(grid.coarse_start + i as f64 * grid.coarse_step)),
    );
    let table = Arc::new(Dimensionless {
        ratio_bits,
        damping_bits,
        grid: *grid,
        fine,
        coarse,
    });
    if table.coarse.len() <= MAX_KEPT_COARSE {
        let mut tables = lock();
        tables.retain(|t| !matches(t));
        if tables.len() >= KEPT {
            tables.remove(0);
        }
        tables.push(table.clone());
    }
    Some(table)
}

fn lock() -> std::sync::MutexGuard<'static, Vec<Arc<Dimensionless>>> {
    // The tables hold only finished values: a panic elsewhere cannot leave one half-made.
    TABLES
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The scaling law itself: the shared table at two frequencies and two soils of one kind
    /// against the compliance computed at each wavenumber.
    #[test]
    fn a_homogeneous_table_is_the_direct_one_scaled() {
        let grid = TableGrid {
            fine_step: 0.9 * 0.025 / 16.0,
            fine_count: 1071,
            coarse_start: 1068.0 * 0.9 * 0.025 / 16.0,
            coarse_step: 1.0 / 16.0,
        };
        for (s_wave, frequency_hz) in [(200.0, 3.15), (200.0, 250.0), (100.0, 40.0)] {
            let soil = HalfSpace::new(s_wave, 2.0 * s_wave, 1800.0, 0.025).unwrap();
            let ground = LayeredGround::homogeneous(soil);
            let omega = 2.0 * std::f64::consts::PI * frequency_hz;
            let kappa = omega / s_wave;
            let (c1, c3) = compliance_asymptote(&soil);
            let shear = soil.complex_shear_modulus_pa();
            let (a1, a3) = (c1 / shear, (c3 + 0.5 * c1) * kappa * kappa / shear);
            let direct = |k: f64| {
                let q = k * k + kappa * kappa;
                ground.surface_compliance(k, omega) - a1 / q.sqrt() - a3 / (q * q.sqrt())
            };
            let (fine, coarse) = remainder_values(&ground, kappa, &grid, 300, direct);
            let layered = LayeredGround::new(
                vec![crate::domain::ground::Layer {
                    soil,
                    thickness_m: 5.0,
                }],
                soil,
            )
            .unwrap();
            let (fine_direct, coarse_direct) =
                remainder_values(&layered, kappa, &grid, 300, direct);
            let scale = fine_direct.iter().map(|v| v.norm()).fold(0.0, f64::max);
            for (got, expected) in fine
                .iter()
                .chain(&coarse)
                .zip(fine_direct.iter().chain(&coarse_direct))
            {
                assert!(
                    (got - expected).norm() < 1e-12 * scale,
                    "{s_wave} m/s, {frequency_hz} Hz: {got} vs {expected}"
                );
            }
        }
    }
}
