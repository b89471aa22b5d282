#!/usr/bin/env bash
# The run command (`cargo run --release`) and the test command (`cargo test --release`) share one
# build only if every crate the service depends on is compiled with the same features in both:
# Cargo unifies the tests' dependencies' features into the crates they share with the service.
# Lists every shared crate whose features differ (and fails), using `cargo tree -e features`.
set -euo pipefail
cd "$(dirname "$0")/.."
features() {
  cargo tree --locked --prefix none -f '{p} [{f}]' -e "$1" | sed 's/ (\*)$//' | sort -u
}
service="$(features normal,build)"
with_tests="$(features normal,build,dev)"
# Crates (name and version) of the service's tree whose feature line is not in the tests' tree.
differing="$(comm -23 <(echo "$service") <(echo "$with_tests"))"
if [ -n "$differing" ]; then
  echo "features the tests' dependencies change (the test command would rebuild these and all above them):"
  echo "$differing" | while read -r name version _; do
    echo "$service" | grep -F "$name $version " | sed 's/^/  service: /'
    echo "$with_tests" | grep -F "$name $version " | sed 's/^/  tests:   /'
  done | sort -u
  exit 1
fi
echo "the run and the test command share every dependency's build ($(echo "$service" | wc -l) crates)"
