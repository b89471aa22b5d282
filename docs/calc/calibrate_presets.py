"""Calibration of the parameters the paper does not print, against its Tables 4 and 6.

The paper's Table 1 (its IC and freight vehicles) is not in its text, nor are T2's measured wheel
roughness (its ref. [14]) or the building terms of W6. This study chooses each of them, one
after another, from what the paper does publish: the ΔTVI of Table 4 and the differences of
Table 6, with profile `nominal@4` and the service's own endpoints (`POST /tvi` with `model`
vehicles, `POST /levels`). Each parameter is searched on a grid that stays inside the range
published vehicles and buildings of its kind have (the ranges and their sources are printed with
the result), and the sensitivity of every ΔTVI to every parameter is reported.

Every request names the uncalibrated presets (`intercity@1`, `intercity-articulated@1`,
`freight@1`) and gives each calibrated value explicitly, so the study does not depend on which
preset version is the default and reruns to the same output.

Run: `cargo run --release` in one shell, then
`python3 docs/calc/calibrate_presets.py > docs/calc/calibrate_presets.out.md`
(TVI_URL to point elsewhere; about a minute when nothing is cached).
"""
import copy
import re
import os

import paper_tables as pt

# The CNOSSOS-EU cast-iron tread (EU3, preset `high`), bands 2000 → 0.8 mm, read from the source
# the service itself uses.
SOURCE = os.path.join(os.path.dirname(__file__), "..", "..", "src", "domain", "unevenness", "presets.rs")


def cnossos_cast_iron():
    text = open(SOURCE, encoding="utf-8").read()
    block = text.split("const CNOSSOS_WHEEL_CAST_IRON_DB")[1].split("];")[0]
    levels = [float(x) for x in re.findall(r"(-?\d+\.\d+),\s*//", block)]
    assert len(levels) == 35, len(levels)
    wavelengths = [10 ** ((33 - i) / 10) * 1e-3 for i in range(35)]
    return wavelengths, levels


# What is calibrated, the value preset version 1 has, the grid searched and the published range.
PARAMETERS = {
    "ic_wheelset_kg": dict(
        v1=1700, grid=[1200, 1250, 1300, 1350, 1400, 1500, 1700],
        range="1184–2200 kg: railFE EC EW4 Panorama coach 1184 kg, ROSE IC/Sprinter 1500 kg, "
              "STEM passenger light/heavy 1700/1900 kg, TTB-2D Manchester 1813, ICE3 1800, "
              "Pioneer M 2200 kg (shared/research/vehicle-model.md §1.1–1.4)",
    ),
    "articulated_wheelset_kg": dict(
        v1=1700, grid=[1200, 1250, 1300, 1400, 1500, 1700, 1900],
        range="as the IC (paper §4: \"unless otherwise stated, the same properties\"); the Eurostar "
              "EC2–EC8 articulated trailer of TTB-2D has 1900 kg",
    ),
    "freight_secondary_n_m": dict(
        v1=1.2e7, grid=[6e6, 1.2e7, 2.4e7, 5e7, 1e8],
        range="published 1.2e7–2.37e8 N/m per bogie: STEM freight 1.2e7, ROSE wagons Tapps 2.4e7, "
              "Sgns 3.27e7, Falns 2.37e8 (as coded); the grid also tries 6e6, below the range",
    ),
    "freight_body_kg": dict(
        v1=81000, grid=[30000, 50000, 65000, 81000],
        range="29–81 t: ROSE Sgns 29.5 t, Falns 60 t, Tapps 65 t (as coded ×2), STEM freight loaded "
              "81 t (22.5 t per axle, the European maximum for 4-axle wagons)",
    ),
    "t2_wheel_offset_db": dict(
        v1=0.0, grid=[0, 2, 3, 4, 5, 6, 7, 8, 9, 12, 15],
        range="EU3 (CNOSSOS cast-iron tread, the roughest published class) raised by 0–15 dB; no "
              "published wheel roughness above EU3 was found (the paper's ref. [14], RIVAS D2.4, is "
              "not public), so any raise is outside the published classes",
    ),
}


def vehicles(p):
    """T1–T6 of paper Table 3 with the parameters `p`."""
    wavelengths, eu3 = cnossos_cast_iron()
    ic = {"preset": "intercity@1", "wheelset_mass_kg": p["ic_wheelset_kg"]}
    wheel = {"wavelengths_m": wavelengths, "levels_db": [l + p["t2_wheel_offset_db"] for l in eu3]}
    return [
        {"id": "T1", "model": {"vehicle": dict(ic), "speed_km_h": 100}},
        {"id": "T2", "model": {"vehicle": dict(ic), "speed_km_h": 100,
                               "unevenness": {"track": "ballasted-normal", "wheel_roughness": wheel}}},
        {"id": "T3", "model": {"vehicle": dict(ic, wheelset_mass_kg=1800), "speed_km_h": 100}},
        {"id": "T4", "model": {"vehicle": {"preset": "intercity-articulated@1",
                                           "wheelset_mass_kg": p["articulated_wheelset_kg"]},
                               "speed_km_h": 100}},
        {"id": "T5", "model": {"vehicle": dict(ic), "speed_km_h": 120}},
        {"id": "T6", "model": {"vehicle": {"preset": "freight@1",
                                           "secondary_stiffness_n_m": p["freight_secondary_n_m"],
                                           "body_mass_kg": p["freight_body_kg"]},
                               "speed_km_h": 100}},
    ]


def table4(p):
    return pt.table4({"profile": "nominal@4", "reference_vehicle": "T1", "vehicles": vehicles(p)})


def table6(p, w6_building="concrete-floors-fe-20"):
    body = pt.example("paper-table-6")
    body["vehicles"] = vehicles(p)
    body["vibration_weighting"] = "wm_curve"
    for s in body["situations"]:
        if s["id"] == "W6":
            s["building"] = w6_building
    return pt.table6(body)


def table5(p):
    body = pt.example("paper-table-5")
    body["vehicles"] = vehicles(p)
    body["profile"] = "nominal@4"
    return pt.table5(body)


def table4_cost(t4, cases):
    """Sum of squares of the ΔTVI of `cases` against the paper's three-model mean."""
    errors = pt.table4_mean_error(t4)
    return sum(e * e for (case, _), e in errors.items() if case in cases)


def table6_train_cost(t6, case):
    """Sum of squares of one train's differences in all of Table 6 against the paper's."""
    i = pt.CASES.index(case) + 1
    return sum((t6[row][q][i] - paper[q][i]) ** 2 for row, paper in pt.TABLE6.items() for q in range(2))


def table6_situation_cost(t6):
    """Sum of squares of T1's 34 situation differences (to W1 at 16 m) against the paper's."""
    total = 0.0
    for row, paper in pt.TABLE6.items():
        for q in range(2):
            ours = t6[row][q][0] - t6[("W1", 16)][q][0]
            total += (ours - (paper[q][0] - pt.TABLE6[("W1", 16)][q][0])) ** 2
    return total


def fmt(x):
    return f"{x:+.1f}".replace("-", "−")


def search(p, name, cost, log):
    """Sets p[name] to the grid value of least cost and logs the scan."""
    rows = []
    for value in PARAMETERS[name]["grid"]:
        trial = dict(p, **{name: value})
        rows.append((cost(trial), value))
    best = min(rows)[1]
    log.append(f"\n### `{name}`\n\nRange: {PARAMETERS[name]['range']}.\n")
    log.append("| value | cost (dB²) |\n|---:|---:|")
    for c, v in rows:
        log.append(f"| {v:g}{' **chosen**' if v == best else ''} | {c:.2f} |")
    p[name] = best


def main():
    log = []
    p = {k: v["v1"] for k, v in PARAMETERS.items()}
    start = dict(p)
    t4_start = table4(p)

    # 1. The IC's wheelset: T3 differs from T1 only in its 1800 kg wheelsets, so T3's ΔTVI
    #    (+3.9 dB in all three models) fix T1's; T2 and T5 (the same vehicle) hardly move with it.
    #    T4 and T6 are left to their own parameters below.
    #    Table 6 counts as well: T1's situation differences (the P2 resonance, which the wheelset
    #    places, shapes the noise) and the differences of T2, T3 and T5 in every situation.
    search(p, "ic_wheelset_kg", lambda q: table4_cost(table4(q), ["T2", "T3", "T5"])
           + table6_situation_cost(table6(q)) / 34
           + sum(table6_train_cost(table6(q), c) for c in ["T2", "T3", "T5"]) / 36, log)
    # 2. The articulated train's wheelset (it shares the IC's vehicles): T4's ΔTVI.
    search(p, "articulated_wheelset_kg", lambda q: table4_cost(table4(q), ["T4"]), log)
    # 3. The freight wagon: T6 in Table 4 and in every situation of Table 6.
    t6_cost = lambda q: table4_cost(table4(q), ["T6"]) + table6_train_cost(table6(q), "T6") / 36
    search(p, "freight_secondary_n_m", t6_cost, log)
    search(p, "freight_body_kg", t6_cost, log)
    # 4. T2's wheel roughness: its ΔTVI_2 (the paper: +2.0 to +2.4 dB; ΔTVI_1 stays ≈ 0.2).
    search(p, "t2_wheel_offset_db", lambda q: table4_cost(table4(q), ["T2"]), log)

    # 5. W6: which catalogue building reproduces W6 − W1 (+5.3 dB vibration, +5.8 dB noise at
    #    16 m, and the 8 and 32 m rows).
    log.append("\n### W6, the small building with concrete floors\n")
    log.append("W6 − W1 at 16 m, vibration / noise (paper +5.3 / +5.8 dB), per catalogue building:\n")
    log.append("| building | vibration | noise | cost over W6's six differences (dB²) |\n|---|---:|---:|---:|")
    w6_costs = []
    for building in ["concrete-floors-fe-16", "concrete-floors-fe-20", "concrete-floors-fe-25",
                     "concrete-floors-fe-31.5", "fta-single-residential", "fta-1-2-storey-commercial",
                     "fta-2-4-storey-masonry"]:
        t6 = table6(p, building)
        w6, w1 = t6[("W6", 16)], t6[("W1", 16)]
        cost = sum(
            (t6[("W6", d)][q][0] - w1[q][0] - (pt.TABLE6[("W6", d)][q][0] - pt.TABLE6[("W1", 16)][q][0])) ** 2
            for d in (8, 16, 32) for q in range(2)
        )
        w6_costs.append((cost, building))
        log.append(f"| `{building}` | {fmt(w6[0][0] - w1[0][0])} | {fmt(w6[1][0] - w1[1][0])} | {cost:.2f} |")
    w6_building = min(w6_costs)[1]
    log.append(f"\nChosen: `{w6_building}` (Nelson 1987's single-family residential foundation and "
               "the floor term of the catalogue; the paper's W6 terms are not public).")
    t6_final = table6(p, w6_building)

    # Sensitivity: every ΔTVI of Table 4 per step of every parameter, about the calibrated values.
    steps = {"ic_wheelset_kg": 100, "articulated_wheelset_kg": 100, "freight_secondary_n_m": None,
             "freight_body_kg": 10000, "t2_wheel_offset_db": 3}
    base = table4(p)
    log.append("\n## Sensitivity of every ΔTVI (dB) at the calibrated values\n")
    log.append("| parameter, step | " + " | ".join(f"{c} ΔTVI_1 | {c} ΔTVI_2" for c in pt.CASES) + " |")
    log.append("|---|" + "---:|" * 10)
    for name, step in steps.items():
        up = dict(p)
        if step is None:
            up[name] = p[name] * 2
            label = f"`{name}` × 2"
        else:
            up[name] = p[name] + step
            label = f"`{name}` + {step:g}"
        t = table4(up)
        cells = []
        for c in pt.CASES:
            cells += [fmt(t[c][1] - base[c][1]), fmt(t[c][3] - base[c][3])]
        log.append(f"| {label} | " + " | ".join(cells) + " |")

    print("# Calibration of the presets against the paper (docs/calc/calibrate_presets.py)\n")
    print("Profile `nominal@4` (the W_m curve on velocity levels); costs are sums of squared "
          "differences to the paper's three-model mean (Table 4) or to its Table 6 values.\n")
    print("## Chosen values\n\n| parameter | version 1 | calibrated |\n|---|---:|---:|")
    for name in PARAMETERS:
        print(f"| `{name}` | {start[name]:g} | {p[name]:g} |")
    print(f"| W6 building | `concrete-floors-fe-20` | `{w6_building}` |")
    print("\n## Table 4 before and after (ΔTVI_1 / ΔTVI_2, dB)\n")
    print("| case | paper TRAFFIC / MOTIV / SILVARSTAR | version-1 values | calibrated |")
    print("|---|---|---:|---:|")
    t4 = table4(p)
    for c in pt.CASES:
        paper = " / ".join(f"{a:+.1f}, {b:+.1f}" for a, b in zip(*pt.TABLE4[c]))
        print(f"| {c} | {paper} | {fmt(t4_start[c][1])} / {fmt(t4_start[c][3])} | "
              f"{fmt(t4[c][1])} / {fmt(t4[c][3])} |")
    t5 = table5(p)
    print("\n" + "\n".join(f"- {line}" for line in pt.summary(t4, t5, t6_final)))
    print("\n## The scans\n" + "\n".join(log))


if __name__ == "__main__":
    main()
