#!/usr/bin/env bash
# Server CPU per request of POST /tvi against its fair floor (benches/server_cpu.rs), about two
# minutes. CPU_ROUNDS and CPU_SECONDS set the length.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --locked --features bench-echo --target-dir target/load
cargo bench --locked --bench server_cpu
