#!/usr/bin/env bash
# Coverage-guided fuzzing of request parsing and computation (cargo-fuzz, libFuzzer) on stable Rust
# without a sanitizer. FUZZ_SECONDS (default 300) bounds the run; the corpus starts from examples/
# and stays in fuzz/corpus (not committed).
set -euo pipefail
cd "$(dirname "$0")/.."
command -v cargo-fuzz >/dev/null || cargo install --locked cargo-fuzz
mkdir -p fuzz/corpus/request_bodies
cp examples/*.json fuzz/corpus/request_bodies/
cd fuzz
cargo fuzz run -s none request_bodies corpus/request_bodies -- \
  -max_total_time="${FUZZ_SECONDS:-300}" -max_len=65536 -dict=../scripts/fuzz.dict
