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
# A crate may be built twice (for the target and, as a build dependency, for the host): compare
# the set of feature lines of every crate (name and version) of the service's tree.
differing=0
while read -r crate; do
  in_service="$(grep -F "$crate [" <<<"$service" || true)"
  in_tests="$(grep -F "$crate [" <<<"$with_tests" || true)"
  if [ "$in_service" != "$in_tests" ]; then
    [ "$differing" != 0 ] || echo "features the tests' dependencies change (the test command would rebuild these and all above them):"
    differing=$((differing + 1))
    sed 's/^/  service: /' <<<"$in_service"
    sed 's/^/  tests:   /' <<<"$in_tests"
  fi
done < <(sed 's/ \[.*//' <<<"$service" | sort -u)
if [ "$differing" != 0 ]; then
  exit 1
fi
echo "the run and the test command share every dependency's build ($(sed 's/ \[.*//' <<<"$service" | sort -u | wc -l) crates)"
