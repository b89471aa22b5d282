#!/usr/bin/env bash
# The model at interactive speed (benches/model_speed.rs): start to ready, and the paper's Table 6
# and Table 5 examples cold, warm and after a restart, client wall-clock and server CPU, a few
# minutes. MODEL_SPEED_BINARIES=a,b compares builds side by side in one run (default: this
# checkout's release build); MODEL_SPEED_STARTS sets the number of timed starts.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --locked
cargo bench --locked --bench model_speed
