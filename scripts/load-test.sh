#!/usr/bin/env bash
# Load, overload and shutdown-under-load tests on loopback, bounded in time (about 3 minutes with
# the defaults). LOAD_SECONDS (per run, default 5) and LOAD_REPEATS (default 3) set the length.
set -euo pipefail
cd "$(dirname "$0")/.."
# The binary under test gets its own target directory: `cargo bench` rebuilds target/release
# without the feature.
cargo build --release --locked --features bench-echo --target-dir target/load
cargo bench --locked --bench load
