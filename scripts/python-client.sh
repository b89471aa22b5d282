#!/usr/bin/env bash
# A Python client generated from the committed OpenAPI document (openapi-python-client) calls
# POST /tvi against the service started with an API key: $TVI_SERVICE, by default the release
# binary of this checkout's target directory (cargo build --release; CARGO_TARGET_DIR is
# honoured). Needs PyPI.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m pip install --quiet --disable-pip-version-check "openapi-python-client>=0.26,<1"
source scripts/service.sh
work="$(mktemp -d)"
trap 'stop_service; rm -rf "$work"' EXIT
openapi-python-client generate --path openapi/openapi.json --meta none \
  --config scripts/openapi-python-client.yaml --output-path "$work/tvi_client" \
  > "$work/generate.log" 2>&1 || { cat "$work/generate.log"; exit 1; }
# A warning is a piece of the API the client lacks (a body it cannot send, an answer it drops):
# the document must generate without one.
if grep -qi "warning" "$work/generate.log"; then
  echo "openapi-python-client warned: the client lacks what the document describes"
  cat "$work/generate.log"
  exit 1
fi
start_service --api-keys ci-key
PYTHONPATH="$work" python3 scripts/python_client_check.py "http://127.0.0.1:$port" ci-key
