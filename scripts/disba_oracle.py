#!/usr/bin/env python3
"""Fundamental Rayleigh-mode phase velocities of the grounds of
src/domain/ground/dispersion.rs's tests, computed by disba (BSD-3, `pip install disba`), an
implementation independent of the service's: the values the test compares with.

Each ground is (thickness m, S-wave m/s, Poisson's ratio) per layer, then the half-space's
(S-wave m/s, Poisson's ratio); density 1800 kg/m³ throughout.
"""
import numpy as np
from disba import PhaseDispersion

GROUNDS = {
    "ONE_LAYER_DISBA": ([(3.0, 120.0, 0.3)], (300.0, 0.3)),
    "TWO_LAYERS_DISBA": ([(2.0, 100.0, 0.35), (6.0, 200.0, 0.3)], (400.0, 0.25)),
}
FREQUENCIES_HZ = [2.0, 4.0, 5.0, 8.0, 10.0, 16.0, 20.0, 31.5, 40.0, 63.0, 80.0, 125.0]


def p_wave(s_wave, poisson):
    return s_wave * np.sqrt((2 - 2 * poisson) / (1 - 2 * poisson))


for name, (layers, (s_half, nu_half)) in GROUNDS.items():
    rows = [(h, p_wave(s, nu), s) for h, s, nu in layers] + [(1000.0, p_wave(s_half, nu_half), s_half)]
    # disba: thickness km, P and S km/s, density g/cm³; the last layer is the half-space.
    model = np.array([[h / 1e3, p / 1e3, s / 1e3, 1.8] for h, p, s in rows])
    dispersion = PhaseDispersion(*model.T, dc=1e-5)
    periods = np.sort(1 / np.array(FREQUENCIES_HZ))
    curve = dispersion(periods, mode=0, wave="rayleigh")
    pairs = sorted(zip(1 / curve.period, curve.velocity * 1e3))
    print(f"    const {name}: [(f64, f64); {len(pairs)}] = [")
    for f, c in pairs:
        print(f"        ({f:.1f}, {c:.4f}),")
    print("    ];")
