-- Localization jobs (SQLite). Times are Unix milliseconds.
CREATE TABLE jobs (
    id               TEXT PRIMARY KEY NOT NULL, -- time-ordered hex: sorting by id sorts by submission
    owner            TEXT NOT NULL,             -- API key name (or "anonymous")
    state            TEXT NOT NULL,             -- queued | running | done | failed | cancelled
    stage            TEXT,                      -- progress: the stage running now
    location         TEXT,
    focal_px         REAL,
    client_ref       TEXT,
    callback_url     TEXT,
    photo_sha256     TEXT NOT NULL,
    media_type       TEXT NOT NULL,
    width            INTEGER NOT NULL,
    height           INTEGER NOT NULL,
    idempotency_key  TEXT,
    request_hash     TEXT,
    result           TEXT,                      -- LocalizationResult JSON when done
    outcome          TEXT,                      -- accepted | rejected when done
    error            TEXT,                      -- why it failed
    attempts         INTEGER NOT NULL DEFAULT 0,
    worker_id        TEXT,
    instance_id      TEXT,
    lease_until      INTEGER,
    created_at       INTEGER NOT NULL,
    started_at       INTEGER,
    finished_at      INTEGER,
    webhook_state    TEXT,                      -- pending | delivered | failed
    webhook_attempts INTEGER NOT NULL DEFAULT 0,
    webhook_next_at  INTEGER,
    promoted_at      INTEGER
);
CREATE UNIQUE INDEX jobs_idempotency ON jobs (owner, idempotency_key) WHERE idempotency_key IS NOT NULL;
CREATE INDEX jobs_state ON jobs (state, id);
CREATE INDEX jobs_owner ON jobs (owner, id);
CREATE INDEX jobs_photo ON jobs (photo_sha256);
CREATE INDEX jobs_webhook ON jobs (webhook_state, webhook_next_at);

-- Locations registered over the admin API (those from the configuration are not stored).
CREATE TABLE locations (
    name          TEXT PRIMARY KEY NOT NULL,
    dir           TEXT NOT NULL,
    registered_at INTEGER NOT NULL
);
