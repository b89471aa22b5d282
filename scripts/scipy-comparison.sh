#!/usr/bin/env bash
# The levels of POST /spectra/time-history against scipy's sosfilt bank on the same signals
# (scripts/time_history_scipy.py compare): within 0.1 dB in every band. Needs the release binary
# (cargo build --release; $TVI_SERVICE for another) and PyPI (scipy, numpy).
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m pip install --quiet --disable-pip-version-check scipy numpy
source scripts/service.sh
trap stop_service EXIT
start_service
python3 scripts/time_history_scipy.py compare "http://127.0.0.1:$port"
