# syntax=docker/dockerfile:1
# Build: docker build -t tvi-service .
# Run:   docker run --rm -p 8080:8080 tvi-service
#
# Base images: pin them by digest for reproducible builds, e.g.
#   docker build --build-arg RUST_IMAGE=rust:1.95-slim-bookworm@sha256:<digest> \
#                --build-arg RUNTIME_IMAGE=debian:bookworm-slim@sha256:<digest> .
# with the digests of `docker buildx imagetools inspect rust:1.95-slim-bookworm` and
# `… debian:bookworm-slim` (this repository's build machines cannot reach Docker Hub to fill
# them in; the tags below are the fallback).
#
# A binary built elsewhere instead of the Rust stage (CI's `cargo build --release --locked`, checked
# by scripts/image-check.sh): put it at target/release/tvi-service of a build context of its own
# (this directory's .dockerignore leaves target/ out) and pass
#   --build-arg BINARY_SOURCE=prebuilt
# Only the stages the runtime stage needs are built, so the Rust stage is then skipped.
ARG RUST_IMAGE=rust:1.95-slim-bookworm
ARG RUNTIME_IMAGE=debian:bookworm-slim
ARG BINARY_SOURCE=build

FROM ${RUST_IMAGE} AS build
WORKDIR /src
# A stripped binary without debug line tables: about a fifth of the size of the default release
# build (BENCHMARKS.md), which keeps its line tables for backtraces in development.
ENV CARGO_PROFILE_RELEASE_STRIP=symbols \
    CARGO_PROFILE_RELEASE_DEBUG=false
# Dependencies first, so that a change to the sources does not rebuild them.
COPY Cargo.toml Cargo.lock ./
RUN mkdir -p src benches && echo 'fn main() {}' > src/main.rs && touch src/lib.rs \
    && for bench in $(grep -A1 '^\[\[bench\]\]' Cargo.toml | sed -n 's/^name = "\(.*\)"/\1/p'); do \
         echo 'fn main() {}' > "benches/$bench.rs"; done \
    && cargo build --release --locked \
    && rm -rf src benches
COPY src ./src
COPY examples ./examples
COPY benches ./benches
# Make sure the placeholder build above is not taken for the real one.
RUN touch src/main.rs src/lib.rs && cargo build --release --locked --bin tvi-service

# The binary, from one of two stages chosen by BINARY_SOURCE: built above (`build`, the default),
# or taken from the build context (`prebuilt`).
FROM scratch AS binary-build
COPY --from=build /src/target/release/tvi-service /tvi-service

FROM scratch AS binary-prebuilt
COPY target/release/tvi-service /tvi-service

# The `:-build` repeats the default for buildah (podman build), whose choice of the stages to build
# (1.28, Debian bookworm's) does not see an ARG's default and would skip `binary-build`.
# hadolint ignore=DL3006
FROM binary-${BINARY_SOURCE:-build} AS binary

FROM ${RUNTIME_IMAGE} AS runtime
RUN useradd --system --uid 10001 --no-create-home tvi \
    && mkdir -p /var/cache/tvi-service && chown tvi /var/cache/tvi-service
COPY --from=binary /tvi-service /usr/local/bin/tvi-service
USER tvi
ENV TVI_LISTEN=0.0.0.0:8080
# The persistent model cache (computed sites, rail receptances): mount a volume here so that a
# new container answers the sites an earlier one computed at cache speed.
ENV TVI_CACHE_DIR=/var/cache/tvi-service
VOLUME /var/cache/tvi-service
EXPOSE 8080
# Ready as soon as it listens (the built-in profiles are tables); the image has no curl, so the
# binary asks `/readyz` itself (exit status 0 for a 200).
HEALTHCHECK --interval=30s --timeout=5s --start-period=5s --retries=3 \
    CMD ["/usr/local/bin/tvi-service", "healthcheck", "--timeout-seconds", "3"]
# SIGTERM drains requests in flight before the process exits.
STOPSIGNAL SIGTERM
ENTRYPOINT ["/usr/local/bin/tvi-service"]
