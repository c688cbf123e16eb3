# A GAIL cluster: three identical nodes on one PostgreSQL, with no shared volume (each
# node's data directory is its own, a cache it rebuilds from the database).
#
#   GAIL_CLIENT_KEY=$(openssl rand -hex 24) GAIL_ADMIN_KEY=$(openssl rand -hex 24) \
#     docker compose -f deploy/compose.yaml up --build
#
# Nodes answer on 127.0.0.1:8081, :8082 and :8083 (put a load balancer in front). Register
# or upload a location on any node (admin key): every node fetches it from the database.
name: gail

x-node: &node
  build:
    context: ..
  depends_on:
    db:
      condition: service_healthy
  restart: unless-stopped
  stop_grace_period: 40s
  environment: &node-env
    GAIL__DATABASE__URL: postgres://gail:gail@db:5432/gail
    GAIL__AUTH__KEYS: '[{name="client",key="${GAIL_CLIENT_KEY:?set GAIL_CLIENT_KEY}",role="client"},{name="admin",key="${GAIL_ADMIN_KEY:?set GAIL_ADMIN_KEY}",role="admin"}]'
    GAIL__JOBS__WORKERS: "0"
  # Ready means able to work: the database answers and the locations are loaded (the
  # image's own `gail healthcheck --ready` asks /readyz; the Dockerfile's HEALTHCHECK asks
  # only /healthz, alive).
  healthcheck:
    test: ["CMD", "gail", "healthcheck", "--ready", "http://127.0.0.1:8080"]
    interval: 10s
    timeout: 5s
    start_period: 600s
    retries: 3

services:
  db:
    image: postgres:16
    environment:
      POSTGRES_USER: gail
      POSTGRES_PASSWORD: gail
      POSTGRES_DB: gail
      # 3 nodes × (database.max_connections 8 + 1 listener), and room for psql.
    command: ["postgres", "-c", "max_connections=60"]
    volumes:
      - db-data:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD", "pg_isready", "-U", "gail", "-d", "gail"]
      interval: 5s
      timeout: 5s
      retries: 10

  gail-1:
    <<: *node
    environment:
      <<: *node-env
      GAIL__CLUSTER__ADVERTISE: http://gail-1:8080
    ports: ["127.0.0.1:8081:8080"]
  gail-2:
    <<: *node
    environment:
      <<: *node-env
      GAIL__CLUSTER__ADVERTISE: http://gail-2:8080
    ports: ["127.0.0.1:8082:8080"]
  gail-3:
    <<: *node
    environment:
      <<: *node-env
      GAIL__CLUSTER__ADVERTISE: http://gail-3:8080
    ports: ["127.0.0.1:8083:8080"]

# Only the database has a volume; a node's data directory lives and dies with its container.
volumes:
  db-data:
