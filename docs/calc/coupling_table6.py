"""The paper's Table 6 trends under each track–soil coupling.

Shown in docs/ground-model.md §G and docs/validation.md.

Posts `examples/paper-table-6.json` to a running service once per coupling, with that coupling
at every situation (the slab track keeps `average` under `ballast_spread`, which needs ballast),
and once with no track at all, and prints T1's overall vibration dB(W_m) and noise dB(A) relative
to W1 at 16 m, beside the paper's. The force density is T1's model on the service's nominal
site, the same in every situation (paper §7), so each column differs only by TM_L.

Run: `cargo run --release` in one shell, then `python3 docs/calc/coupling_table6.py`
(TVI_URL to point elsewhere; about a minute per coupling when nothing is cached).
"""
import copy
import json
import os
import urllib.request

URL = os.environ.get("TVI_URL", "http://127.0.0.1:8080")

# Paper Table 6, T1: (situation, distance) -> (vibration dB(W_m), noise dB(A)).
PAPER = {
    ("W1", 8): (57.0, 54.5), ("W1", 16): (53.5, 48.1), ("W1", 32): (49.0, 37.4),
    ("W2", 16): (53.5, 48.7), ("W3", 16): (51.8, 43.4),
    ("W4", 16): (61.1, 43.0), ("W4", 32): (57.4, 29.1),
    ("W5", 16): (45.4, 49.3), ("W5", 32): (41.6, 42.1),
}
COLUMNS = [("W2", 16), ("W3", 16), ("W4", 16), ("W5", 16), ("W1", 8), ("W1", 32), ("W4", 32), ("W5", 32)]


def levels(body):
    request = urllib.request.Request(
        URL + "/levels", data=json.dumps(body).encode(), headers={"content-type": "application/json"}
    )
    with urllib.request.urlopen(request, timeout=900) as response:
        answer = json.load(response)
    return {
        (s["id"], d["distance_m"]): (d["vehicles"][0]["vibration_db"], d["vehicles"][0]["noise_dba"])
        for s in answer["situations"]
        for d in s["distances"]
    }


def variant(coupling):
    body = copy.deepcopy(json.load(open("examples/paper-table-6.json")))
    for situation in body["situations"]:
        site = situation.setdefault("site", {})
        if coupling == "none":
            site["track"] = {"type": "none"}
            continue
        slab = site.get("track", {}).get("type") == "slab"
        site["coupling"] = "average" if coupling == "ballast_spread" and slab else coupling
    return body


def row(label, table, index):
    cells = [f"{table[c][index] - table[('W1', 16)][index]:+.1f}".replace("-", "−") for c in COLUMNS]
    return f"| {label} | " + " | ".join(cells) + f" | {table[('W1', 16)][index]:.1f} |"


if __name__ == "__main__":
    header = " | ".join(f"{s} {d} m" for s, d in COLUMNS)
    print(f"| T1 relative to W1 at 16 m | {header} | W1 16 m |")
    print("|---|" + "---:|" * (len(COLUMNS) + 1))
    results = {name: levels(variant(name)) for name in ["average", "centre", "rigid_strip", "ballast_spread", "none"]}
    for index, quantity in [(0, "vibration"), (1, "noise")]:
        print(row(f"paper (SILVARSTAR tool), {quantity}", PAPER, index))
        for name, table in results.items():
            label = "no track (bare soil)" if name == "none" else f"`{name}`"
            print(row(f"{label}, {quantity}", table, index))
