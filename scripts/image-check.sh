#!/usr/bin/env bash
# Checks the container image without a Docker engine or Docker Hub (CI's machines have neither):
# builds the Dockerfile's runtime stage with podman around the release binary CI already built
# (`--build-arg BINARY_SOURCE=prebuilt`), on a Debian bookworm base made with debootstrap in place
# of debian:bookworm-slim, then runs the image's root file system with chroot as the image's user
# (OCI runtimes cannot set rlimits in this sandbox) and checks that it answers /readyz and
# POST /tvi, that `tvi-service healthcheck` exits 0, that the model cache it writes to the
# volume is the image user's, and that SIGTERM stops it with exit status 0. Runs as root on a
# Debian bookworm machine with Debian's packages; everything it makes is under one temporary
# directory, removed at exit. Environment:
#   TVI_SERVICE             the binary (default target/release/tvi-service; built when missing)
#   DEBIAN_MIRROR           the mirror of debootstrap (default: this machine's apt source)
#   IMAGE_CHECK_STORAGE     podman's storage driver (default vfs: no mounts to leave behind)
set -euo pipefail
cd "$(dirname "$0")/.."

started=$SECONDS
step() { echo "== image-check: $*"; }
fail() { echo "image-check: FAILED: $*" >&2; exit 1; }
checked=()
ok() { checked+=("$*"); echo "   ok: $*"; }

[ "$(id -u)" = 0 ] || fail "needs root (debootstrap, podman's storage, chroot, mount)"

# ---------------------------------------------------------------------------------------------
step "tools (podman, debootstrap, curl, jq)"
packages=()
command -v podman >/dev/null 2>&1 || packages+=(podman)
command -v debootstrap >/dev/null 2>&1 || packages+=(debootstrap)
command -v curl >/dev/null 2>&1 || packages+=(curl)
command -v jq >/dev/null 2>&1 || packages+=(jq)
if [ ${#packages[@]} -gt 0 ]; then
  command -v apt-get >/dev/null 2>&1 || fail "no apt-get to install ${packages[*]}"
  timeout 900 apt-get install -y --no-install-recommends "${packages[@]}" >/dev/null 2>&1 \
    || { timeout 300 apt-get update >/dev/null 2>&1 \
         && timeout 900 apt-get install -y --no-install-recommends "${packages[@]}" >/dev/null 2>&1; } \
    || fail "could not install ${packages[*]}"
fi

binary="${TVI_SERVICE:-${CARGO_TARGET_DIR:-target}/release/tvi-service}"
if [ ! -x "$binary" ]; then
  if [ -z "${TVI_SERVICE:-}" ] && command -v cargo >/dev/null 2>&1; then
    step "no release binary at $binary: cargo build --release --locked --bin tvi-service"
    cargo build --release --locked --bin tvi-service
  fi
  [ -x "$binary" ] || fail "no release binary at $binary (CI builds it with cargo build --release --locked)"
fi

# ---------------------------------------------------------------------------------------------
work="$(mktemp -d -t tvi-image-check.XXXXXX)"
rootfs="$work/rootfs"          # the image's root file system, run with chroot
cache="$work/cache-volume"     # the host directory standing in for the /var/cache/tvi-service volume
mounted=()                     # mount points to undo, last first
service_log="$work/service.log"
svc=""
podman_cmd=(podman --root "$work/storage" --runroot "$work/run" --tmpdir "$work/libpod"
            --storage-driver "${IMAGE_CHECK_STORAGE:-vfs}" --events-backend none)
export TMPDIR="$work/tmp"      # podman's copies of images (default /var/tmp)
mkdir -p "$TMPDIR" "$work/libpod"

cleanup() {
  local status=$?
  set +e
  if [ -n "$svc" ] && kill -0 "$svc" 2>/dev/null; then
    kill -TERM "$svc" 2>/dev/null
    for _ in $(seq 1 100); do kill -0 "$svc" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$svc" 2>/dev/null
    wait "$svc" 2>/dev/null
  fi
  if [ "$status" != 0 ] && [ -s "${service_log:-}" ]; then
    echo "image-check: the service's log (last lines):" >&2
    tail -n 20 "$service_log" >&2
  fi
  local i
  for ((i = ${#mounted[@]} - 1; i >= 0; i--)); do
    umount "${mounted[i]}" 2>/dev/null || umount -l "${mounted[i]}" 2>/dev/null
  done
  "${podman_cmd[@]}" image umount --all >/dev/null 2>&1
  # What a storage driver other than vfs mounted in podman's storage (overlay's own home).
  awk -v w="$work/storage/" 'index($2, w) == 1 || $2 == substr(w, 1, length(w) - 1) { print $2 }' /proc/mounts \
    | sort -r | while read -r point; do umount "$point" 2>/dev/null || umount -l "$point"; done
  # Never remove the directory while anything is still mounted under it (/dev, /proc).
  if awk -v w="$work/" 'index($2, w) == 1 { found = 1 } END { exit !found }' /proc/mounts; then
    echo "image-check: something is still mounted under $work; not removing it:" >&2
    awk -v w="$work/" 'index($2, w) == 1 { print "   " $2 }' /proc/mounts >&2
  else
    rm -rf --one-file-system "$work"
  fi
  exit "$status"
}
trap cleanup EXIT
trap 'exit 130' INT TERM
echo "   $(podman --version), buildah $("${podman_cmd[@]}" info --format '{{.Host.BuildahVersion}}' 2>/dev/null || echo '?'), debootstrap $(dpkg-query -W -f '${Version}' debootstrap 2>/dev/null || echo '?')"

# ---------------------------------------------------------------------------------------------
# The mirror of this machine's apt sources (bookworm, main), so that debootstrap reaches the same
# archive as apt-get does here.
this_machines_mirror() {
  {
    if [ -f /etc/apt/sources.list ]; then
      # deb [options] URI bookworm main …
      sed -e 's/\[[^]]*\]//' /etc/apt/sources.list \
        | awk '$1 == "deb" && $3 == "bookworm" { print $2 }'
    fi
    for f in /etc/apt/sources.list.d/*.sources; do
      [ -f "$f" ] || continue
      # deb822 stanzas: Types: deb, Suites containing bookworm, Components containing main.
      awk 'BEGIN { RS = ""; FS = "\n" }
           { types = suites = comps = uris = ""
             for (i = 1; i <= NF; i++) {
               if ($i ~ /^Types:/) types = $i
               else if ($i ~ /^Suites:/) suites = $i
               else if ($i ~ /^Components:/) comps = $i
               else if ($i ~ /^URIs:/) uris = $i
             }
             if (types ~ /[ \t]deb([ \t]|$)/ && suites ~ /[ \t]bookworm([ \t]|$)/ &&
                 comps ~ /[ \t]main([ \t]|$)/) { sub(/^URIs:[ \t]*/, "", uris); split(uris, u, /[ \t]+/); print u[1] } }' "$f"
    done
    for f in /etc/apt/sources.list.d/*.list; do
      [ -f "$f" ] || continue
      sed -e 's/\[[^]]*\]//' "$f" | awk '$1 == "deb" && $3 == "bookworm" { print $2 }'
    done
  } | head -n 1
}
mirror="${DEBIAN_MIRROR:-$(this_machines_mirror)}"
mirror="${mirror:-http://deb.debian.org/debian}"

step "base image: debootstrap --variant=minbase bookworm from $mirror (stands in for debian:bookworm-slim)"
base_tag=localhost/tvi-image-check/debian:bookworm-slim
t0=$SECONDS
timeout 900 debootstrap --variant=minbase bookworm "$work/base" "$mirror" >"$work/debootstrap.log" 2>&1 \
  || { tail -n 20 "$work/debootstrap.log" >&2; fail "debootstrap"; }
# As the slim image: no downloaded packages, no package lists.
rm -rf "$work/base/var/cache/apt/archives/"*.deb "$work/base/var/lib/apt/lists/"*
tar -C "$work/base" --numeric-owner -c . \
  | timeout 300 "${podman_cmd[@]}" import --quiet - "$base_tag" >/dev/null
rm -rf --one-file-system "$work/base"
ok "base $base_tag imported ($(( SECONDS - t0 )) s, $("${podman_cmd[@]}" image inspect "$base_tag" --format '{{.Size}}' | awk '{ printf "%.0f MB", $1 / 1e6 }'))"

# ---------------------------------------------------------------------------------------------
# A build context of its own: the Dockerfile and the binary at the path its `binary-prebuilt`
# stage copies (the repository's .dockerignore leaves target/ out, and target/ is large). The
# Rust stage strips the binary (CARGO_PROFILE_RELEASE_STRIP=symbols); so is this copy, when
# binutils are there.
step "podman build --isolation=chroot --format docker --build-arg BINARY_SOURCE=prebuilt (runtime stage around $binary)"
context="$work/context"
mkdir -p "$context/target/release"
cp Dockerfile "$context/Dockerfile"
if command -v strip >/dev/null 2>&1; then
  strip --strip-all -o "$context/target/release/tvi-service" "$binary"
  stripped="stripped copy"
else
  cp "$binary" "$context/target/release/tvi-service"
  stripped="not stripped: no binutils"
fi
echo "   binary: $(stat -c %s "$binary") bytes, in the image $(stat -c %s "$context/target/release/tvi-service") bytes ($stripped)"
image=localhost/tvi-image-check/tvi-service:check
t0=$SECONDS
# --format docker: the OCI image format has no HEALTHCHECK, which podman would drop.
timeout 600 "${podman_cmd[@]}" build --isolation=chroot --format docker --pull=never \
  --build-arg BINARY_SOURCE=prebuilt --build-arg RUNTIME_IMAGE="$base_tag" \
  -t "$image" "$context" >"$work/build.log" 2>&1 \
  || { cat "$work/build.log" >&2; fail "podman build"; }
grep -E '^\[[0-9]+/[0-9]+\] STEP 1/' "$work/build.log" | sed 's/^/   /'
if grep -q 'AS build$' "$work/build.log" || grep -q 'AS binary-build$' "$work/build.log"; then
  fail "the Rust stage was built although BINARY_SOURCE=prebuilt"
fi
ok "image built from the runtime stage, the Rust stage skipped ($(( SECONDS - t0 )) s)"

# The from-source path (the default BINARY_SOURCE) cannot be built here (no Rust image), but its
# choice of stages can be seen: with the base as RUST_IMAGE, it starts with the Rust stage and
# stops at its first cargo.
step "the default (from source) path picks the Rust stage"
source_context="$work/source-context"
mkdir -p "$source_context"
cp Dockerfile Cargo.toml Cargo.lock "$source_context/"
if timeout 300 "${podman_cmd[@]}" build --isolation=chroot --format docker --pull=never \
     --build-arg RUST_IMAGE="$base_tag" --build-arg RUNTIME_IMAGE="$base_tag" \
     "$source_context" >"$work/source-build.log" 2>&1; then
  fail "the from-source build succeeded without a Rust toolchain?"
fi
if ! grep -qE '^\[1/[0-9]+\] STEP 1/[0-9]+: FROM .* AS build$' "$work/source-build.log" \
   || ! grep -q 'cargo: not found' "$work/source-build.log"; then
  cat "$work/source-build.log" >&2
  fail "the default path did not start with the Rust stage"
fi
ok "without BINARY_SOURCE, podman builds the Rust stage first (and stops at cargo: no Rust image here)"

# ---------------------------------------------------------------------------------------------
step "image configuration (podman image inspect)"
config="$("${podman_cmd[@]}" image inspect "$image" | jq '.[0]')"
expect() { # expect DESCRIPTION JQ-FILTER EXPECTED-JSON
  local got
  got="$(jq -c "$2" <<<"$config")"
  [ "$got" = "$(jq -c . <<<"$3")" ] || fail "$1: $2 is $got, expected $3"
  ok "$1: $got"
}
expect "user" '.Config.User' '"tvi"'
expect "entrypoint" '.Config.Entrypoint' '["/usr/local/bin/tvi-service"]'
expect "command" '.Config.Cmd' 'null'
expect "healthcheck" '(.Healthcheck // .Config.Healthcheck) | {Test, Interval, Timeout, StartPeriod, Retries}' \
  '{"Test":["CMD","/usr/local/bin/tvi-service","healthcheck","--timeout-seconds","3"],
    "Interval":30000000000,"Timeout":5000000000,"StartPeriod":5000000000,"Retries":3}'
expect "stop signal" '.Config.StopSignal' '"SIGTERM"'
expect "volume" '.Config.Volumes | keys' '["/var/cache/tvi-service"]'
expect "exposed port" '.Config.ExposedPorts | keys' '["8080/tcp"]'
expect "TVI_ environment" '[.Config.Env[] | select(startswith("TVI_"))]' \
  '["TVI_LISTEN=0.0.0.0:8080","TVI_CACHE_DIR=/var/cache/tvi-service"]'

# ---------------------------------------------------------------------------------------------
step "the image's root file system"
mkdir -p "$rootfs"
layers="$("${podman_cmd[@]}" image mount "$image")"
tar -C "$layers" --numeric-owner -c . | tar -C "$rootfs" --numeric-owner -x
"${podman_cmd[@]}" image umount "$image" >/dev/null
# USER tvi, resolved as the container runtime does: uid and primary group from /etc/passwd.
IFS=: read -r _ _ uid gid _ home _ < <(grep "^$(jq -r .Config.User <<<"$config"):" "$rootfs/etc/passwd") \
  || fail "the image's /etc/passwd has no user $(jq -r .Config.User <<<"$config")"
[ "$uid" = 10001 ] || fail "user tvi has uid $uid in the image's /etc/passwd, expected 10001"
ok "/etc/passwd: tvi is uid $uid, gid $gid"
[ "$(stat -c '%u %a' "$rootfs/usr/local/bin/tvi-service")" = "0 755" ] \
  || fail "/usr/local/bin/tvi-service: $(stat -c 'owner %u mode %a' "$rootfs/usr/local/bin/tvi-service")"
ok "/usr/local/bin/tvi-service: root's, mode 755 (the service cannot change it)"
volume_dir="$(jq -r '.Config.Volumes | keys[0]' <<<"$config")"
[ "$(stat -c %u "$rootfs$volume_dir")" = "$uid" ] || fail "$volume_dir is not the image user's"
ok "$volume_dir: $(stat -c 'owner %u:%g mode %a' "$rootfs$volume_dir")"

# The volume: a new one is initialised from the image's directory (owner and mode), as Docker
# does with a named volume.
mkdir -p "$cache"
chown --reference="$rootfs$volume_dir" "$cache"
chmod --reference="$rootfs$volume_dir" "$cache"
mount --bind "$cache" "$rootfs$volume_dir"; mounted+=("$rootfs$volume_dir")
# /proc (the runtime's), and a minimal /dev as a container's instead of the host's.
if mount -t proc -o nosuid,nodev,noexec proc "$rootfs/proc" 2>/dev/null; then
  mounted+=("$rootfs/proc")
else
  mount --bind /proc "$rootfs/proc"; mounted+=("$rootfs/proc")
fi
if mount -t tmpfs -o nosuid,mode=755,size=65536k tmpfs "$rootfs/dev" 2>/dev/null; then
  mounted+=("$rootfs/dev")
  for device in "null 1 3" "zero 1 5" "full 1 7" "random 1 8" "urandom 1 9" "tty 5 0"; do
    read -r name major minor <<<"$device"
    mknod -m 666 "$rootfs/dev/$name" c "$major" "$minor"
  done
  mkdir -m 1777 "$rootfs/dev/shm"
  ln -s /proc/self/fd "$rootfs/dev/fd"
else
  mount --bind /dev "$rootfs/dev"; mounted+=("$rootfs/dev")
fi
ok "volume $cache bound at $volume_dir; /proc and /dev mounted"

# ---------------------------------------------------------------------------------------------
# The image's environment, with the listening port moved to a free loopback one (chroot shares the
# host's network).
port="$(python3 scripts/free_port.py)"
image_listen="$(jq -r '.Config.Env[] | select(startswith("TVI_LISTEN=")) | sub("^TVI_LISTEN="; "")' <<<"$config")"
environment=()
while IFS= read -r variable; do
  case "$variable" in TVI_LISTEN=*) ;; *) environment+=("$variable") ;; esac
done < <(jq -r '.Config.Env[]' <<<"$config")
environment+=("HOME=${home:-/}" "HOSTNAME=tvi-image-check")
mapfile -t entrypoint < <(jq -r '(.Config.Entrypoint // []) + (.Config.Cmd // []) | .[]' <<<"$config")
chroot_bin="$(command -v chroot)"
# `in_image LISTEN COMMAND…` sets `run` to the command line that runs COMMAND as the image's user
# in its root file system, with the image's environment and TVI_LISTEN=LISTEN; env and chroot
# exec it, so that `$!` of `"${run[@]}" &` is the command's own process.
in_image() {
  run=(env -i "${environment[@]}" "TVI_LISTEN=$1"
       "$chroot_bin" --userspec="$uid:$gid" --groups="$gid" "$rootfs" "${@:2}")
}

step "run the entrypoint (${entrypoint[*]}) with chroot --userspec=$uid:$gid, TVI_LISTEN=127.0.0.1:$port"
in_image "127.0.0.1:$port" "${entrypoint[@]}"
"${run[@]}" >"$service_log" 2>&1 &
svc=$!
ready=""
for _ in $(seq 1 300); do
  if curl -fsS --max-time 2 -o "$work/readyz.json" "http://127.0.0.1:$port/readyz" 2>/dev/null; then
    ready=1; break
  fi
  kill -0 "$svc" 2>/dev/null || break
  sleep 0.1
done
[ -n "$ready" ] || { tail -n 30 "$service_log" >&2; fail "the service did not answer /readyz within 30 s"; }
ok "GET /readyz: 200 $(cat "$work/readyz.json")"
[ "$(awk '/^Uid:/ { print $2 }' "/proc/$svc/status")" = "$uid" ] || fail "the service does not run as uid $uid"
ok "the service runs as $(awk '/^Uid:/ { u = $2 } /^Gid:/ { g = $2 } /^Groups:/ { $1 = ""; s = $0 } END { printf "uid %s gid %s groups%s", u, g, s }' "/proc/$svc/status")"

status="$(curl -sS --max-time 60 -o "$work/tvi.json" -w '%{http_code}' "http://127.0.0.1:$port/tvi" \
  -H 'content-type: application/json' --data @examples/tvi-request.json)"
[ "$status" = 200 ] || { head -c 2000 "$work/tvi.json" >&2; fail "POST /tvi answered $status"; }
vehicles="$(jq '.vehicles | length' examples/tvi-request.json)"
jq -e --argjson n "$vehicles" '(.vehicles | length) == $n and $n > 0
    and all(.vehicles[]; (.tvi.vibration_db | type) == "number" and (.tvi.noise_dba | type) == "number"
                         and (.rank.vibration | type) == "number" and (.rank.noise | type) == "number")' \
  "$work/tvi.json" >/dev/null || { head -c 2000 "$work/tvi.json" >&2; fail "POST /tvi: not the ranking of $vehicles vehicles"; }
ok "POST /tvi examples/tvi-request.json: 200, $vehicles vehicles ranked: $(jq -c '[.vehicles[] | "\(.id) \(.tvi.vibration_db * 10 | round / 10) dB rank \(.rank.vibration)"]' "$work/tvi.json")"

# A site's model, computed and persisted to the cache directory (the volume).
status="$(curl -sS --max-time 120 -o "$work/predict.json" -w '%{http_code}' "http://127.0.0.1:$port/transfer-mobility/predict" \
  -H 'content-type: application/json' --data @examples/predict-ballasted.json)"
[ "$status" = 200 ] || { head -c 2000 "$work/predict.json" >&2; fail "POST /transfer-mobility/predict answered $status"; }
ok "POST /transfer-mobility/predict examples/predict-ballasted.json: 200"

# The image's HEALTHCHECK command, as its scheduler would run it, with the image's address
# (0.0.0.0, which the command asks on loopback) on this run's port.
mapfile -t health < <(jq -r '(.Healthcheck // .Config.Healthcheck).Test
  | if .[0] == "CMD" then .[1:][] else error("HEALTHCHECK is not in the exec form") end' <<<"$config")
healthcheck_listen="${image_listen%:*}:$port"
in_image "$healthcheck_listen" "${health[@]}"
if "${run[@]}"; then
  ok "HEALTHCHECK ${health[*]} (TVI_LISTEN=$healthcheck_listen): exit status 0"
else
  fail "HEALTHCHECK ${health[*]} exited $?"
fi

# Written files: an entry per model result, under a directory per model version.
entries=""
for _ in $(seq 1 300); do
  entries="$(find "$cache" -type f -name '*.entry' | wc -l)"
  [ "$entries" -ge 2 ] && break   # the prediction and the warmed rail receptance
  sleep 0.1
done
[ "$entries" -ge 1 ] || fail "nothing written to the cache volume"
not_owned="$(find "$cache" -mindepth 1 ! -uid "$uid")"
[ -z "$not_owned" ] || fail "files in the cache volume not owned by uid $uid: $not_owned"
(cd "$cache" && find . -mindepth 1 -printf '   %M %U:%G %10s %P\n' | sort -k4)
ok "the cache volume holds $entries model entries, every file and directory uid $uid's"

step "SIGTERM"
kill -TERM "$svc"
for _ in $(seq 1 400); do kill -0 "$svc" 2>/dev/null || break; sleep 0.1; done
kill -0 "$svc" 2>/dev/null && fail "the service did not stop within 40 s of SIGTERM"
exit_status=0
wait "$svc" || exit_status=$?
svc=""
[ "$exit_status" = 0 ] || { tail -n 30 "$service_log" >&2; fail "the service exited $exit_status after SIGTERM"; }
ok "stopped by SIGTERM with exit status 0: $(grep -o '"message":"stopped[^"]*"' "$service_log" | tail -n 1)"
in_image "$healthcheck_listen" "${health[@]}"
health_status=0
"${run[@]}" 2>/dev/null || health_status=$?
[ "$health_status" != 0 ] || fail "tvi-service healthcheck exited 0 with the service stopped"
ok "HEALTHCHECK fails (exit status $health_status) once the service is stopped"

# ---------------------------------------------------------------------------------------------
echo
echo "image-check: passed in $(( SECONDS - started )) s: ${#checked[@]} checks"
cat <<'EOF'
What still differs from `docker build -t tvi-service .` and `docker run`:
- The Rust build stage (rust:1.95-slim-bookworm, the dependency-caching placeholder build and
  `cargo build --release --locked --bin tvi-service` with CARGO_PROFILE_RELEASE_STRIP=symbols and
  CARGO_PROFILE_RELEASE_DEBUG=false) is not run: the binary is CI's own release build, from the
  same sources and Cargo.lock but with this machine's toolchain and glibc and the release profile
  of Cargo.toml (its copy in the image stripped with `strip --strip-all` when binutils are there).
- The base is a debootstrap --variant=minbase of bookworm from this machine's mirror, not the
  (digest-pinned) debian:bookworm-slim of Docker Hub: same release, other package set and date.
- buildah (podman build), not BuildKit: the same Dockerfile and stages, but BuildKit's own
  choice of the stages to build (`FROM binary-${BINARY_SOURCE:-build}`) is not exercised.
- chroot instead of an OCI runtime: no namespaces (the host's network and PIDs), no cgroup limits
  (the worker count sees the machine's CPUs), no rlimits, no seccomp or dropped capabilities, no
  /sys, /etc/hosts or /etc/resolv.conf of a container, and no HEALTHCHECK scheduler: the health
  command is run once by hand, as the scheduler would run it.
EOF
