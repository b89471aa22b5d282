#!/usr/bin/env bash
# The levels of POST /spectra/time-history against scipy's sosfilt bank on the same signals
# (scripts/time_history_scipy.py compare): within 0.1 dB in every band. Needs the release binary
# (cargo build --release) and PyPI (scipy, numpy).
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m pip install --quiet --disable-pip-version-check scipy numpy
port="${SCIPY_COMPARISON_PORT:-$(python3 scripts/free_port.py)}"
RUST_LOG=warn target/release/tvi-service --listen "127.0.0.1:$port" --warm-vehicle-model false &
server=$!
# Waited for: on SIGTERM the service writes its model cache, which must be done before the
# caller removes the cache directory.
trap 'kill "$server" 2>/dev/null && wait "$server" 2>/dev/null; true' EXIT
for _ in $(seq 1 100); do
  if python3 -c "import urllib.request; urllib.request.urlopen('http://127.0.0.1:$port/readyz')" 2>/dev/null; then
    break
  fi
  sleep 0.1
done
kill -0 "$server" 2>/dev/null || { echo "the service did not start on port $port"; exit 1; }
python3 scripts/time_history_scipy.py compare "http://127.0.0.1:$port"
