#!/usr/bin/env bash
# A TypeScript client generated from the committed OpenAPI document (openapi-generator's
# typescript-fetch, from PyPI's openapi-generator-cli, which bundles its jar; needs Java 11+)
# compiles with tsc --strict (from npm) and calls POST /tvi against the service started with an
# API key: $TVI_SERVICE, by default the release binary of this checkout's target directory.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m pip install --quiet --disable-pip-version-check "openapi-generator-cli==7.*"
source scripts/service.sh
work="$(mktemp -d)"
trap 'stop_service; rm -rf "$work"' EXIT
openapi-generator-cli generate -i openapi/openapi.json -g typescript-fetch -o "$work/client" \
  > "$work/generate.log" 2>&1 || { cat "$work/generate.log"; exit 1; }
# A warning is a piece of the API the client may lack; two say nothing about the document: the
# generator's OpenAPI 3.1 support is "beta", and it logs "Failed to get the schema name: null"
# for each inline item of a oneOf (a string beside objects), which it then generates.
unexpected="$(grep -E '\bWARN\b' "$work/generate.log" \
  | grep -v -e 'OpenAPI 3.1 support is still in beta' -e 'Failed to get the schema name: null' || true)"
if [ -n "$unexpected" ]; then
  echo "typescript-fetch warned: the client may lack what the document describes"
  echo "$unexpected"
  exit 1
fi
(cd "$work" && npm install --silent --no-audit --no-fund --no-save typescript@5 @types/node@20 >/dev/null)
cp scripts/typescript_client_check.ts "$work/check.ts"
# From the work directory: tsc finds the types of node (for `fs`) under ./node_modules/@types.
(cd "$work" && node_modules/.bin/tsc --strict --target es2020 --module commonjs --lib es2020,dom \
  --types node --skipLibCheck --outDir out check.ts) 2>&1 | tee "$work/tsc.log" || true
if [ -s "$work/tsc.log" ]; then
  echo "the generated TypeScript client (or the check) does not compile"
  exit 1
fi
start_service --api-keys ci-key
node "$work/out/check.js" "http://127.0.0.1:$port" ci-key
