# GAIL localization service: build with the Rust toolchain, run on Debian slim.
# libheif decodes HEIC (libde265 plugin) and AVIF (dav1d plugin): trixie ships
# its codecs as separate plugin packages.
#   docker build -t gail .
#   docker run -p 8080:8080 -v gail-data:/var/lib/gail \
#     -e GAIL__AUTH__KEYS='[{name="app",key="<32+ random chars>",role="client"},{name="ops",key="<…>",role="admin"}]' \
#     gail
# Without API keys the server refuses to listen on 0.0.0.0 (anonymous mode is loopback only).

FROM rust:1.95-slim-trixie AS builder
# HEIC/HEIF photos: the crate links the system libheif (found by pkg-config).
RUN apt-get update \
    && apt-get install -y --no-install-recommends pkg-config libheif-dev \
    && rm -rf /var/lib/apt/lists/*
WORKDIR /src
# Dependencies first, so that source edits do not rebuild them.
COPY Cargo.toml Cargo.lock ./
RUN mkdir -p src tests/integration \
    && echo 'fn main() {}' > src/main.rs && touch src/lib.rs tests/integration/main.rs \
    && cargo build --release --locked --bin gail \
    && rm -rf src tests
COPY src ./src
COPY config ./config
COPY migrations ./migrations
# The web page, built and checked in (web/build.mjs), embedded by the binary.
COPY web/dist ./web/dist
COPY tests ./tests
RUN touch src/main.rs src/lib.rs && cargo build --release --locked --bin gail

FROM debian:trixie-slim
RUN apt-get update \
    && apt-get install -y --no-install-recommends ca-certificates \
       libheif1 libheif-plugin-libde265 libheif-plugin-dav1d \
    && rm -rf /var/lib/apt/lists/* \
    && useradd --system --uid 10001 --home-dir /var/lib/gail --shell /usr/sbin/nologin gail \
    && mkdir -p /var/lib/gail/data \
    && chown -R gail /var/lib/gail
COPY --from=builder /src/target/release/gail /usr/local/bin/gail
USER gail
WORKDIR /var/lib/gail
ENV GAIL__SERVER__DATA_DIR=/var/lib/gail/data \
    GAIL__LOG__FORMAT=json
VOLUME ["/var/lib/gail"]
EXPOSE 8080
STOPSIGNAL SIGTERM
ENTRYPOINT ["gail", "serve"]
CMD ["--listen", "0.0.0.0:8080"]
