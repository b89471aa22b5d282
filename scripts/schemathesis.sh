#!/usr/bin/env bash
# Property-based fuzzing of the HTTP API from its own OpenAPI document with schemathesis (PyPI):
# every operation, every check but positive_data_acceptance (schema-valid bodies whose values cannot
# be computed are a documented 422; RELIABILITY.md lists why per operation): server errors, schema
# conformance of status codes, headers, content types and bodies, and refusal of invalid data. ST_MAX_EXAMPLES per operation (default 1000 here; .ci/run passes a small
# number). Exits non-zero on any failure. Schemathesis checks the contract, not speed, and counts
# every 5xx as a failure: on a busy CI machine a legitimate model computation (the Table 5 study
# example) can outlast the default 30 s request timeout and answer 503. So the server here gets a
# 300 s timeout (ST_REQUEST_TIMEOUT_SECONDS) and the client waits a little longer than that.
# Jobs likewise: the fuzzer sends `Prefer: respond-async, wait=5` with bodies that are real model
# work (a ground identification takes seconds), and on 2 cores the job lane has one place
# (workers − 1), so a quick job queued behind one answered 202 after its wait (the fuzzer's
# "schema-violating request accepted", a body the job refuses once it runs) and the key's fifth
# unfinished job 503 `too-many-jobs` (both documented, both counted as failures). The server here
# gets 8 workers (7 job places) and 64 jobs per key, so that a job's answer, not its queueing, is
# what the fuzzer checks.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -c "import schemathesis" 2>/dev/null || python3 -m pip install --quiet --disable-pip-version-check "schemathesis>=4.3,<5"
# Through the interpreter rather than the `st` entry point, which a fresh pyenv may not have on PATH.
st() { python3 -c 'import sys; from schemathesis.cli import schemathesis; sys.exit(schemathesis())' "$@"; }
port="${ST_PORT:-$(python3 scripts/free_port.py)}"
binary="${TVI_BINARY:-target/release/tvi-service}"
[ -x "$binary" ] || cargo build --release --locked
timeout_s="${ST_REQUEST_TIMEOUT_SECONDS:-300}"
"$binary" --listen "127.0.0.1:$port" --request-timeout-seconds "$timeout_s" \
  --workers "${ST_WORKERS:-8}" --max-jobs 64 --max-jobs-per-key 64 \
  >"${ST_SERVER_LOG:=$(mktemp -t tvi-schemathesis-server.XXXXXX)}" 2>&1 &
server=$!
trap 'kill "$server" 2>/dev/null || true' EXIT
for _ in $(seq 1 200); do
  curl -fs "http://127.0.0.1:$port/readyz" >/dev/null 2>&1 && break
  sleep 0.05
done
# The service must be the one answering: one that could not bind has exited.
kill -0 "$server" 2>/dev/null || { echo "the service did not start:"; cat "$ST_SERVER_LOG"; exit 1; }
st run openapi/openapi.json --url "http://127.0.0.1:$port" \
  --checks all --exclude-checks "${ST_EXCLUDE_CHECKS:-positive_data_acceptance}" --max-examples "${ST_MAX_EXAMPLES:-1000}" --seed "${ST_SEED:-1}" \
  --request-timeout "$((timeout_s + 15))" --max-response-time "$((timeout_s + 15))" --workers 2 \
  --suppress-health-check all
