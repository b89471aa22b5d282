"""The paper's Tables 4, 5 and 6 and how this service's answers compare with them.

Shared by `calibrate_presets.py` (which chooses the parameters the paper does not print) and
usable alone: `python3 docs/calc/paper_tables.py` posts `examples/paper-table-3.json`,
`paper-table-5.json` and `paper-table-6.json` to a running service as they are and prints the
counts of agreement, band by band and difference by difference. Run `cargo run --release` first (TVI_URL to point elsewhere).
"""
import json
import os
import urllib.request

URL = os.environ.get("TVI_URL", "http://127.0.0.1:8080")
CASES = ["T2", "T3", "T4", "T5", "T6"]

# Table 4: case -> ΔTVI_1 of (TRAFFIC, MOTIV, SILVARSTAR), then ΔTVI_2.
TABLE4 = {
    "T2": ((0.3, 0.2, 0.2), (2.0, 2.3, 2.4)),
    "T3": ((3.9, 3.9, 3.9), (1.9, 1.1, 2.0)),
    "T4": ((-3.2, -3.2, -2.4), (-1.5, -0.9, -2.2)),
    "T5": ((1.5, 1.8, 2.1), (2.2, 2.6, 2.2)),
    "T6": ((9.3, 10.3, 9.6), (1.9, 1.2, 1.7)),
}
TABLE4_T1 = {"vibration": (51.6, 51.0, 53.5), "noise": (46.1, 46.2, 48.1)}

# Table 5 (SILVARSTAR tool): site -> (T1, T2−T1 … T6−T1) for vibration, then noise.
TABLE5 = {
    "S1": ((53.5, 0.2, 3.9, -2.4, 2.1, 9.6), (48.1, 2.4, 2.0, -2.4, 2.2, 1.7)),
    "S2": ((54.8, 0.2, 4.5, -2.4, 2.1, 8.7), (47.4, 1.3, 1.2, -2.3, 2.2, 1.4)),
    "S3": ((53.4, 0.3, 3.8, -2.3, 2.1, 9.7), (54.5, 2.8, 1.9, -2.4, 2.3, 2.0)),
    "S4": ((53.2, 0.2, 3.5, -2.4, 2.0, 9.5), (49.9, 2.8, 2.0, -1.9, 2.3, 0.7)),
    "S5": ((53.7, 0.2, 4.1, -2.5, 2.0, 9.6), (47.7, 2.0, 2.7, -2.4, 2.2, 2.0)),
    "S6": ((53.7, 0.2, 3.7, -2.3, 2.0, 9.6), (48.8, 2.5, 1.9, -2.1, 2.2, 1.3)),
}

# Table 6: (situation, distance) -> (T1, T2−T1 … T6−T1) for vibration, then noise.
TABLE6 = {
    ("W1", 8): ((57.0, 0.2, 3.9, -2.5, 2.0, 9.3), (54.5, 2.6, 1.7, -2.5, 2.2, 1.5)),
    ("W1", 16): ((53.5, 0.2, 3.9, -2.4, 2.1, 9.6), (48.1, 2.4, 2.0, -2.4, 2.2, 1.7)),
    ("W1", 32): ((49.0, 0.1, 3.6, -2.5, 2.0, 10.8), (37.4, 1.7, 3.0, -2.3, 2.3, 2.1)),
    ("W2", 8): ((56.8, 0.2, 3.8, -2.5, 2.0, 9.5), (56.4, 3.2, 1.2, -2.4, 2.3, 1.3)),
    ("W2", 16): ((53.5, 0.2, 3.8, -2.5, 2.0, 9.6), (48.7, 2.7, 1.8, -2.4, 2.3, 1.6)),
    ("W2", 32): ((49.0, 0.1, 3.6, -2.4, 2.0, 10.8), (38.1, 1.8, 2.7, -2.4, 2.2, 2.0)),
    ("W3", 8): ((54.2, 0.1, 3.4, -2.5, 1.9, 11.7), (48.9, 2.9, 1.5, -2.4, 2.3, 1.4)),
    ("W3", 16): ((51.8, 0.1, 3.5, -2.5, 1.9, 11.0), (43.4, 2.6, 2.0, -2.4, 2.3, 1.7)),
    ("W3", 32): ((48.1, 0.1, 3.4, -2.5, 1.9, 11.6), (33.5, 1.5, 3.2, -2.3, 2.3, 2.2)),
    ("W4", 8): ((64.5, 0.1, 2.8, -2.5, 1.8, 13.6), (54.7, 2.6, 1.7, -2.5, 2.2, 1.5)),
    ("W4", 16): ((61.1, 0.1, 2.6, -2.4, 1.8, 14.1), (43.0, 1.6, 3.2, -2.3, 2.3, 2.2)),
    ("W4", 32): ((57.4, 0.0, 1.9, -2.5, 1.6, 14.9), (29.1, 0.6, 4.1, -2.4, 2.2, 2.5)),
    ("W5", 8): ((48.4, 0.6, 3.8, -2.4, 2.1, 6.8), (53.3, 3.0, 1.3, -2.4, 2.3, 1.4)),
    ("W5", 16): ((45.4, 0.6, 3.9, -2.4, 2.1, 6.6), (49.3, 2.8, 1.4, -2.4, 2.3, 1.4)),
    ("W5", 32): ((41.6, 0.4, 4.0, -2.4, 2.1, 6.8), (42.1, 2.4, 1.8, -2.4, 2.2, 1.6)),
    ("W6", 8): ((62.3, 0.2, 3.9, -2.5, 2.0, 9.2), (60.5, 2.8, 1.5, -2.5, 2.2, 1.4)),
    ("W6", 16): ((58.8, 0.2, 3.9, -2.5, 2.1, 9.4), (53.9, 2.6, 1.9, -2.4, 2.3, 1.7)),
    ("W6", 32): ((54.2, 0.1, 3.6, -2.5, 2.0, 10.6), (42.9, 1.8, 2.9, -2.3, 2.3, 2.1)),
}
# The twelve situation differences most telling of the site trends: W1 at 8 and 32 m, W2–W5 at 16 m.
KEY_SITUATIONS = [("W1", 8), ("W1", 32), ("W2", 16), ("W3", 16), ("W4", 16), ("W5", 16)]


def post(path, body):
    request = urllib.request.Request(
        URL + path, data=json.dumps(body).encode(), headers={"content-type": "application/json"}
    )
    with urllib.request.urlopen(request, timeout=900) as response:
        return json.load(response)


def example(name):
    with open(os.path.join(os.path.dirname(__file__), "..", "..", "examples", name + ".json")) as f:
        return json.load(f)


def table4(body):
    """case -> (TVI_1, ΔTVI_1, TVI_2, ΔTVI_2) from `POST /tvi`."""
    answer = post("/tvi", body)
    return {
        v["id"]: (v["tvi"]["vibration_db"], v["delta_tvi"]["vibration_db"],
                  v["tvi"]["noise_dba"], v["delta_tvi"]["noise_db"])
        for v in answer["vehicles"]
    }


def table5(body):
    """site -> ((T1, T2−T1 …), (T1, T2−T1 …)) from `POST /studies/robustness`."""
    answer = post("/studies/robustness", body)
    out = {}
    for site in answer["sites"]:
        vs = site["vehicles"]
        out[site["id"]] = tuple(
            tuple([vs[0][level]] + [v[delta] for v in vs[1:]])
            for level, delta in [("vibration_db", "delta_vibration_db"), ("noise_dba", "delta_noise_db")]
        )
    return out


def table6(body):
    """(situation, distance) -> ((T1, T2−T1 …), (T1, T2−T1 …)) from `POST /levels`."""
    answer = post("/levels", body)
    out = {}
    for s in answer["situations"]:
        for d in s["distances"]:
            vs = d["vehicles"]
            out[(s["id"], round(d["distance_m"]))] = tuple(
                tuple([vs[0][level]] + [v[delta] for v in vs[1:]])
                for level, delta in [("vibration_db", "delta_vibration_db"), ("noise_dba", "delta_noise_db")]
            )
    return out


def table4_misses(t4):
    """Distance (dB) of each ΔTVI outside the three models' spread widened by 1 dB."""
    misses = {}
    for case, paper in TABLE4.items():
        for index, (name, column) in enumerate([("ΔTVI_1", 1), ("ΔTVI_2", 3)]):
            low, high = min(paper[index]) - 1.0, max(paper[index]) + 1.0
            value = t4[case][column]
            misses[(case, name)] = max(low - value, value - high, 0.0)
    return misses


def table4_mean_error(t4):
    """Each ΔTVI minus the paper's three-model mean."""
    return {
        (case, name): t4[case][column] - sum(TABLE4[case][index]) / 3
        for case in CASES
        for index, (name, column) in enumerate([("ΔTVI_1", 1), ("ΔTVI_2", 3)])
    }


def table6_counts(t6):
    """(situation differences within 2 dB of 34, of the key 12, train differences within 1.5 of 180)."""
    situations = key = trains = 0
    for (row, paper) in TABLE6.items():
        for q in range(2):
            ours = t6[row][q][0] - t6[("W1", 16)][q][0]
            theirs = paper[q][0] - TABLE6[("W1", 16)][q][0]
            if row != ("W1", 16):
                hit = abs(ours - theirs) <= 2.0
                situations += hit
                key += hit and row in KEY_SITUATIONS
            trains += sum(abs(t6[row][q][i] - paper[q][i]) <= 1.5 for i in range(1, 6))
    return situations, key, trains


def table5_counts(t5):
    """(T1 site differences within 1 dB of 10, ΔTVI within 1 dB of 60)."""
    sites = deltas = 0
    for site, paper in TABLE5.items():
        for q in range(2):
            if site != "S1":
                ours = t5[site][q][0] - t5["S1"][q][0]
                sites += abs(ours - (paper[q][0] - TABLE5["S1"][q][0])) <= 1.0
            deltas += sum(abs(t5[site][q][i] - paper[q][i]) <= 1.0 for i in range(1, 6))
    return sites, deltas


def summary(t4, t5, t6):
    misses = table4_misses(t4)
    within = sum(m == 0.0 for m in misses.values())
    situations, key, trains = table6_counts(t6)
    sites, deltas = table5_counts(t5)
    t1 = t4["T1"]
    return [
        f"Table 4: {within} of 10 ΔTVI within the three models' spread ± 1 dB",
        f"T1 TVI_1 − TVI_2: {t1[0] - t1[2]:.1f} dB (paper 4.8–5.5)",
        f"Table 6: key situation differences within 2 dB: {key} of 12; all: {situations} of 34; "
        f"train differences within 1.5 dB: {trains} of 180",
        f"Table 5: T1 site differences within 1 dB: {sites} of 10; ΔTVI within 1 dB: {deltas} of 60",
    ]


if __name__ == "__main__":
    t4 = table4(example("paper-table-3"))
    t5 = table5(example("paper-table-5"))
    t6 = table6(example("paper-table-6"))
    print("\n".join(summary(t4, t5, t6)))
