//! The rigid strip's k_y integrals beyond the surface-wave poles, as product rules on panels
//! that follow the remainder R alone (docs/ground-model.md §G). There R is smooth on the scale of
//! a quarter of the slowest shear wavenumber, while the strip's basis Φ_n(k_y) = ±J_2n(k_y a)
//! oscillates with period 2π/a and the receivers' cos(k_y y) with 2π/y. On each panel R is
//! replaced by its polynomial through the panel's eight Gauss nodes, Σ_i R_i ℓ_i(k_y), and what
//! multiplies it is integrated once per frequency on sub-panels of half a period of sin(2k_y a),
//! cos(k_y y) by the product rule of `cosine_product`:
//!
//! ```text
//! G_mn ⊃ Σ_i R_i · (1/π) ∫ ℓ_i Φ_m Φ_n dk_y,     ũ(y) ⊃ Σ_n c_n Σ_i R_i · (1/π) ∫ ℓ_i Φ_n taper cos(k_y y) dk_y.
//! ```
//!
//! Where the panels are no wider than the sub-panels (low frequencies, narrow strips) this is the
//! plain Gauss rule on them.

use crate::domain::quadrature::{NODES_PER_PANEL, Rule};

use super::cosine_product::cosine_product_weights;

/// What the coarse panels put on each of their nodes.
pub(super) struct PanelWeights {
    /// The nodes, panel by panel.
    pub(super) nodes: Vec<f64>,
    /// Nodes below this index lie within the strip's own integral (the Galerkin matrix's).
    pub(super) galerkin_nodes: usize,
    /// Per Galerkin node, (1/π)∫ ℓ_i Φ_mΦ_n dk_y packed as the strip's products are.
    pub(super) products: Vec<f64>,
    /// Per node, per receiver, per basis function: (1/π)∫ ℓ_i Φ_n taper cos(k_y y) dk_y.
    pub(super) receivers: Vec<f64>,
}

/// The layout of [`panel_weights`].
pub(super) struct Panels<'a> {
    pub(super) start: f64,
    pub(super) coupling_end: f64,
    pub(super) taper_end: f64,
    /// Width of the panels R is interpolated on, and of the sub-panels that resolve the basis.
    pub(super) panel: f64,
    pub(super) sub_panel: f64,
    pub(super) terms: usize,
    pub(super) distances_m: &'a [f64],
    /// Φ_n(k_y) for n < terms.
    pub(super) basis: &'a dyn Fn(f64, &mut [f64]),
    pub(super) taper: &'a dyn Fn(f64) -> f64,
}

/// The Lagrange basis of the eight nodes at x: exactly 1 and 0 at the nodes themselves, where each
/// factor (x − k_j)/(k_i − k_j) is 1 or one of them is 0.
fn lagrange_basis(nodes: &[f64], x: f64) -> [f64; NODES_PER_PANEL] {
    let mut out = [0.0; NODES_PER_PANEL];
    for (i, value) in out.iter_mut().enumerate() {
        *value = nodes
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != i)
            .map(|(_, &k)| (x - k) / (nodes[i] - k))
            .product();
    }
    out
}

pub(super) fn panel_weights(layout: &Panels) -> PanelWeights {
    let pi = std::f64::consts::PI;
    let terms = layout.terms;
    let receivers = layout.distances_m.len();
    let products = terms * (terms + 1) / 2;
    let mut rule = Rule::default();
    rule.add_interval(layout.start, layout.coupling_end, layout.panel);
    rule.add_interval(layout.coupling_end, layout.taper_end, layout.panel);
    let galerkin_nodes = rule
        .nodes
        .iter()
        .take_while(|&&k| k < layout.coupling_end)
        .count();
    let mut weights = PanelWeights {
        nodes: rule.nodes.clone(),
        galerkin_nodes,
        products: vec![0.0; galerkin_nodes * products],
        receivers: vec![0.0; rule.nodes.len() * receivers * terms],
    };
    let mut phi = vec![0.0; terms];
    for interval in &rule.intervals {
        for p in 0..interval.panels {
            let first = interval.first_node + p * NODES_PER_PANEL;
            let nodes = &rule.nodes[first..first + NODES_PER_PANEL];
            let centre = nodes.iter().sum::<f64>() / NODES_PER_PANEL as f64;
            let half = 0.5 * interval.width;
            let in_galerkin = first < galerkin_nodes;
            let mut sub = Rule::default();
            if interval.width <= layout.sub_panel {
                // The panel is its own sub-panel: the same nodes, exactly.
                sub.nodes.extend_from_slice(nodes);
                sub.weights
                    .extend_from_slice(&rule.weights[first..first + NODES_PER_PANEL]);
                sub.intervals
                    .push(crate::domain::quadrature::UniformPanels {
                        first_node: 0,
                        panels: 1,
                        width: interval.width,
                    });
            } else {
                sub.add_interval(centre - half, centre + half, layout.sub_panel);
            }
            let sub_interval = sub.intervals[0];
            for s in 0..sub_interval.panels {
                let sub_first = s * NODES_PER_PANEL;
                let sub_nodes = &sub.nodes[sub_first..sub_first + NODES_PER_PANEL];
                let sub_weights = &sub.weights[sub_first..sub_first + NODES_PER_PANEL];
                let sub_centre = sub_nodes.iter().sum::<f64>() / NODES_PER_PANEL as f64;
                let cosines: Vec<[f64; NODES_PER_PANEL]> = layout
                    .distances_m
                    .iter()
                    .map(|&y| {
                        cosine_product_weights(
                            sub_nodes,
                            sub_weights,
                            sub_centre,
                            0.5 * sub_interval.width,
                            y,
                        )
                    })
                    .collect();
                for (q, (&k, &w)) in sub_nodes.iter().zip(sub_weights).enumerate() {
                    (layout.basis)(k, &mut phi);
                    let basis = lagrange_basis(nodes, k);
                    let tapered = (layout.taper)(k) / pi;
                    for (i, &l) in basis.iter().enumerate() {
                        if l == 0.0 {
                            continue;
                        }
                        let node = first + i;
                        if in_galerkin {
                            let row = &mut weights.products[node * products..][..products];
                            let mut index = 0;
                            for m in 0..terms {
                                for n in m..terms {
                                    row[index] += w * l * phi[m] * phi[n] / pi;
                                    index += 1;
                                }
                            }
                        }
                        let row =
                            &mut weights.receivers[node * receivers * terms..][..receivers * terms];
                        for (d, cosine) in cosines.iter().enumerate() {
                            for n in 0..terms {
                                row[d * terms + n] += cosine[q] * l * phi[n] * tapered;
                            }
                        }
                    }
                }
            }
        }
    }
    weights
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The panels' weights against a direct fine rule, for a smooth R and a basis and receivers
    /// that oscillate many times across each panel.
    #[test]
    fn panel_weights_integrate_a_smooth_remainder_against_the_oscillating_factors() {
        let a = 1.8;
        let basis = |k: f64, out: &mut [f64]| {
            for (n, v) in out.iter_mut().enumerate() {
                *v = (k * a + n as f64).cos() / (1.0 + k * a).sqrt();
            }
        };
        let taper = |k: f64| {
            if k < 20.0 {
                1.0
            } else {
                (1.0 - (k - 20.0) / 10.0).max(0.0)
            }
        };
        let remainder = |k: f64| 1.0 / (1.0 + 0.1 * k * k).powf(2.5);
        let distances = [8.0, 32.0];
        let terms = 3;
        let layout = Panels {
            start: 4.0,
            coupling_end: 20.0,
            taper_end: 26.0,
            panel: 2.0,
            sub_panel: 0.5 * std::f64::consts::PI / a,
            terms,
            distances_m: &distances,
            basis: &basis,
            taper: &taper,
        };
        let weights = panel_weights(&layout);
        let mut fine = Rule::default();
        fine.add_interval(4.0, 20.0, 0.002);
        fine.add_interval(20.0, 26.0, 0.002);
        let mut phi = [0.0; 3];
        let (mut galerkin, mut reference) = (0.0, 0.0);
        for (&k, &w) in fine.nodes.iter().zip(&fine.weights) {
            basis(k, &mut phi);
            if k < 20.0 {
                reference += w * remainder(k) * phi[1] * phi[2] / std::f64::consts::PI;
            }
        }
        for (i, &k) in weights.nodes[..weights.galerkin_nodes].iter().enumerate() {
            // (m, n) = (1, 2) packed: row 0 holds 3, row 1 holds 2, so index 3 + 1.
            galerkin += remainder(k) * weights.products[i * 6 + 4];
        }
        assert!(
            (galerkin - reference).abs() < 1e-7 * reference.abs(),
            "Galerkin {galerkin} vs {reference}"
        );
        for (d, &y) in distances.iter().enumerate() {
            for n in 0..terms {
                let mut reference = 0.0;
                for (&k, &w) in fine.nodes.iter().zip(&fine.weights) {
                    basis(k, &mut phi);
                    reference +=
                        w * remainder(k) * phi[n] * taper(k) * (k * y).cos() / std::f64::consts::PI;
                }
                let got: f64 = weights
                    .nodes
                    .iter()
                    .enumerate()
                    .map(|(i, &k)| remainder(k) * weights.receivers[(i * 2 + d) * terms + n])
                    .sum();
                let scale: f64 = fine
                    .nodes
                    .iter()
                    .zip(&fine.weights)
                    .map(|(&k, &w)| w * remainder(k) / std::f64::consts::PI)
                    .sum();
                assert!(
                    (got - reference).abs() < 1e-7 * scale,
                    "y {y}, n {n}: {got} vs {reference}"
                );
            }
        }
    }
}
