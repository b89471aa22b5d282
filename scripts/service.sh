# Sourced by the scripts that call a running service. `start_service [FLAG…]` starts the release
# binary ($TVI_SERVICE, by default the one of this checkout's target directory; CARGO_TARGET_DIR
# is honoured) on a free loopback port, sets $port and $server, and returns once it answers
# /readyz; `stop_service` stops it and waits for it: on SIGTERM it writes its model cache, which
# must be done before the caller removes the cache directory.
server=""
start_service() {
  port="$(python3 scripts/free_port.py)"
  local binary="${TVI_SERVICE:-${CARGO_TARGET_DIR:-target}/release/tvi-service}"
  RUST_LOG=warn "$binary" --listen "127.0.0.1:$port" --warm-vehicle-model false "$@" &
  server=$!
  for _ in $(seq 1 100); do
    if python3 -c "import urllib.request; urllib.request.urlopen('http://127.0.0.1:$port/readyz')" 2>/dev/null; then
      return 0
    fi
    kill -0 "$server" 2>/dev/null || break
    sleep 0.1
  done
  echo "the service did not start on port $port"
  return 1
}
stop_service() {
  if [ -n "$server" ]; then
    kill "$server" 2>/dev/null && wait "$server" 2>/dev/null
  fi
  return 0
}
