#!/usr/bin/env bash
# Server CPU per request of POST /tvi against its two floors, the service's own /_echo and a bare
# axum route in a process of its own (benches/server_cpu.rs), a few minutes. CPU_ROUNDS and
# CPU_SECONDS set the length; CPU_BASELINE_BINARY=path/to/an/earlier/build (built with
# `--features bench-echo`) measures it in the same rounds, before and after side by side.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --locked --features bench-echo --target-dir target/load
cargo bench --locked --bench server_cpu
