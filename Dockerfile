# GAIL localization service: build with the Rust toolchain, run on Debian slim.
# libheif decodes HEIC (libde265 plugin) and AVIF (dav1d plugin): trixie ships
# its codecs as separate plugin packages.
#   docker build -t gail .
#   docker run -p 8080:8080 -v gail-data:/var/lib/gail \
#     -e GAIL__AUTH__KEYS='[{name="app",key="<16+ random chars>",role="client"},{name="ops",key="<16+ random chars>",role="admin"}]' \
#     gail
# Without API keys the server refuses to listen on 0.0.0.0 (anonymous mode is loopback only);
# a key has at least 16 characters (`openssl rand -hex 24` makes a good one).
#
# Paths in the image (one volume, /var/lib/gail, keeps the state across containers):
#   /var/lib/gail/data               server.data_dir (GAIL__SERVER__DATA_DIR)
#   /var/lib/gail/data/gail.sqlite   the job store (SQLite, unless database.url names PostgreSQL)
#   /var/lib/gail/data/photos/       submitted photos (content-addressed)
#   /var/lib/gail/data/locations/    locations.root: folders registered or uploaded over the API
#   /var/lib/gail/data/cache/        a cluster node's copies of the catalog's locations
# Location folders of your own: mount them (writable if photos are to be promoted into them,
# as self-training appends to the folder) and name them, e.g.
#   docker run … -v "$PWD/sites:/var/lib/gail/sites" gail --location /var/lib/gail/sites/sceaux
# or put them under the data volume's locations/ and register them: POST /v1/locations {"path": "sceaux"}.

FROM rust:1.95-slim-trixie AS builder
# HEIC/HEIF photos: the crate links the system libheif (found by pkg-config).
RUN apt-get update \
    && apt-get install -y --no-install-recommends pkg-config libheif-dev \
    && rm -rf /var/lib/apt/lists/*
WORKDIR /src
# Dependencies first, so that source edits do not rebuild them. The `dist` profile
# (Cargo.toml) is release without debug information, symbols stripped.
COPY Cargo.toml Cargo.lock ./
RUN mkdir -p src tests/integration \
    && echo 'fn main() {}' > src/main.rs && touch src/lib.rs tests/integration/main.rs \
    && cargo build --profile dist --locked --bin gail \
    && rm -rf src tests
COPY src ./src
COPY config ./config
COPY migrations ./migrations
# The web page, built and checked in (web/build.mjs), embedded by the binary.
COPY web/dist ./web/dist
COPY tests ./tests
RUN touch src/main.rs src/lib.rs && cargo build --profile dist --locked --bin gail

FROM debian:trixie-slim
RUN apt-get update \
    && apt-get install -y --no-install-recommends ca-certificates \
       libheif1 libheif-plugin-libde265 libheif-plugin-dav1d \
    && rm -rf /var/lib/apt/lists/* \
    && useradd --system --uid 10001 --home-dir /var/lib/gail --shell /usr/sbin/nologin gail \
    && mkdir -p /var/lib/gail/data \
    && chown -R gail /var/lib/gail
COPY --from=builder /src/target/dist/gail /usr/local/bin/gail
USER gail
WORKDIR /var/lib/gail
# The listen address as configuration, not as a flag: `gail healthcheck` (below) reads
# the same variable, so a port changed with -e GAIL__SERVER__LISTEN=… is the port asked.
ENV GAIL__SERVER__DATA_DIR=/var/lib/gail/data \
    GAIL__SERVER__LISTEN=0.0.0.0:8080 \
    GAIL__LOG__FORMAT=json
VOLUME ["/var/lib/gail"]
EXPOSE 8080
STOPSIGNAL SIGTERM
# Alive: /healthz answers (it does at once; /readyz, `--ready`, waits for the locations,
# which may take minutes to load: a readiness check for a load balancer or compose's
# depends_on, deploy/compose.yaml).
# With no target it asks server.listen (GAIL__SERVER__LISTEN), the wildcard on loopback.
HEALTHCHECK --interval=30s --timeout=5s --start-period=10s --retries=3 \
    CMD ["gail", "healthcheck", "--timeout", "3"]
ENTRYPOINT ["gail", "serve"]
