-- One row per server instance, rewritten by /readyz: a database that cannot be
-- written (read-only, disk full) is not ready, though `SELECT 1` still answers.
CREATE TABLE write_probe (
    instance_id TEXT PRIMARY KEY NOT NULL,
    checked_at  BIGINT NOT NULL
);
