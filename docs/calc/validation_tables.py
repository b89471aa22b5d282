"""The rows of the paper's Tables 4, 5 and 6 in docs/validation.md, this service's figures in bold.

Posts `examples/paper-table-3.json`, `paper-table-5.json` and `paper-table-6.json` to a running
service (`cargo run --release`; TVI_URL to point elsewhere) and prints the rows; the drift tests
of docs/validation.md (tests/api/vehicles.rs, studies.rs, levels.rs) hold them to the service.
"""
import paper_tables as pt


def f(x, sign=True):
    s = f"{x:+.1f}" if sign else f"{x:.1f}"
    if s in ("+0.0", "-0.0"):
        s = "0.0"
    return s.replace("-", "−")


T4_LABELS = {
    "T1": "T1", "T2": "T2 high wheel roughness", "T3": "T3 wheelsets 1800 kg",
    "T4": "T4 articulated", "T5": "T5 120 km/h", "T6": "T6 freight",
}
T4_PAPER = {  # case -> (TVI_1 of the three models, TVI_2 of the three models)
    "T1": ((51.6, 51.0, 53.5), (46.1, 46.2, 48.1)),
    "T2": ((51.9, 51.2, 53.7), (48.1, 48.5, 50.5)),
    "T3": ((55.5, 54.9, 57.4), (48.0, 47.3, 50.1)),
    "T4": ((48.4, 47.8, 51.1), (44.6, 44.9, 45.9)),
    "T5": ((53.1, 52.8, 55.6), (48.3, 48.8, 50.3)),
    "T6": ((60.9, 61.3, 63.1), (48.0, 47.4, 49.8)),
}
T5_LABELS = {"S1": "S1 reference", "S2": "S2 soft pads 40 MN/m", "S3": "S3 slab track",
             "S4": "S4 soft soil 100/200 m/s", "S5": "S5 stiff soil 400/800 m/s", "S6": "S6 at 12 m"}
T6_LABELS = {"W1": "W1 reference", "W2": "W2 soft pads", "W3": "W3 slab track",
             "W4": "W4 soft soil", "W5": "W5 stiff soil", "W6": "W6 small building"}


def table4_rows(t4):
    rows = []
    for case, (p1, p2) in T4_PAPER.items():
        cells = []
        for q, paper in enumerate((p1, p2)):
            deltas = pt.TABLE4.get(case, ((None,) * 3, (None,) * 3))[q]
            for tvi, d in zip(paper, deltas):
                cells.append(f"{tvi:.1f} / {'–' if d is None else f(d)}")
            ours_tvi, ours_d = t4[case][2 * q], t4[case][2 * q + 1]
            cells.append(f"**{ours_tvi:.1f} / {'–' if case == 'T1' else f(ours_d)}**")
        rows.append(f"| {T4_LABELS[case]} | " + " | ".join(cells) + " |")
    return rows


def spread(values):
    return max(values) - min(values)


def table5_rows(t5, q):
    rows = []
    for site, paper in pt.TABLE5.items():
        p = paper[q]
        ours = t5[site][q]
        cells = [f(p[0], False)] + [f(x) for x in p[1:]] + [f"**{f(ours[0], False)}**"] + [f"**{f(x)}**" for x in ours[1:]]
        rows.append(f"| {T5_LABELS[site]} | " + " | ".join(cells) + " |")
    paper_spread = [f"{spread([pt.TABLE5[s][q][i] for s in pt.TABLE5]):.1f}" for i in range(1, 6)]
    ours_spread = [f"**{spread([t5[s][q][i] for s in t5]):.1f}**" for i in range(1, 6)]
    rows.append("| spread of ΔTVI (max − min) | | " + " | ".join(paper_spread) + " | | " + " | ".join(ours_spread) + " |")
    return rows


def table6_rows(t6, q):
    rows = []
    for (site, d), paper in pt.TABLE6.items():
        p = paper[q]
        ours = t6[(site, d)][q]
        cells = [f(p[0], False)] + [f(x) for x in p[1:]] + [f"**{f(ours[0], False)}**"] + [f"**{f(x)}**" for x in ours[1:]]
        rows.append(f"| {T6_LABELS[site]} | {d} m | " + " | ".join(cells) + " |")
    return rows


if __name__ == "__main__":
    t4 = pt.table4(pt.example("paper-table-3"))
    t5 = pt.table5(pt.example("paper-table-5"))
    t6 = pt.table6(pt.example("paper-table-6"))
    print("## Table 4\n" + "\n".join(table4_rows(t4)))
    print("\n## Table 5 vibration\n" + "\n".join(table5_rows(t5, 0)))
    print("\n## Table 5 noise\n" + "\n".join(table5_rows(t5, 1)))
    print("\n## Table 6 vibration\n" + "\n".join(table6_rows(t6, 0)))
    print("\n## Table 6 noise\n" + "\n".join(table6_rows(t6, 1)))
    print("\n## Summary\n" + "\n".join(pt.summary(t4, t5, t6)))
