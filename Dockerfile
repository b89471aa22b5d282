# syntax=docker/dockerfile:1
# Build: docker build -t tvi-service .
# Run:   docker run --rm -p 8080:8080 tvi-service

FROM rust:1.95-slim-bookworm AS build
WORKDIR /src
# Dependencies first, so that a change to the sources does not rebuild them.
COPY Cargo.toml Cargo.lock ./
RUN mkdir -p src benches && echo 'fn main() {}' > src/main.rs && touch src/lib.rs \
    && echo 'fn main() {}' > benches/core.rs && cp benches/core.rs benches/http.rs && cp benches/core.rs benches/load.rs \
    && cp benches/core.rs benches/track_ground.rs \
    && cargo build --release --locked \
    && rm -rf src benches
COPY src ./src
COPY examples ./examples
COPY benches ./benches
# Make sure the placeholder build above is not taken for the real one.
RUN touch src/main.rs src/lib.rs && cargo build --release --locked --bin tvi-service

FROM debian:bookworm-slim AS runtime
RUN useradd --system --uid 10001 --no-create-home tvi
COPY --from=build /src/target/release/tvi-service /usr/local/bin/tvi-service
USER tvi
ENV TVI_LISTEN=0.0.0.0:8080
EXPOSE 8080
# SIGTERM drains requests in flight before the process exits.
STOPSIGNAL SIGTERM
ENTRYPOINT ["/usr/local/bin/tvi-service"]
