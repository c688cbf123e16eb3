-- A cluster of nodes on one database (issue 18). Times are Unix milliseconds.

-- The catalog of locations: each location's version is the SHA-256 of its manifest, the
-- JSON list of its files (path, SHA-256, size; .gail-* entries excluded), whose contents
-- are blobs below. `info` is the publishing node's LocationInfo (for listings).
ALTER TABLE locations ADD COLUMN version  TEXT;
ALTER TABLE locations ADD COLUMN manifest TEXT;
ALTER TABLE locations ADD COLUMN info     TEXT;

-- Nodes: each writes its row every cluster.heartbeat_ms; a row older than
-- cluster.node_timeout_ms is a dead node.
CREATE TABLE nodes (
    node_id      TEXT PRIMARY KEY NOT NULL,
    addr         TEXT NOT NULL,
    started_at   INTEGER NOT NULL,
    heartbeat_at INTEGER NOT NULL
);
-- What each node holds loaded (and at which version): what admission and listings read.
CREATE TABLE node_locations (
    node_id TEXT NOT NULL,
    name    TEXT NOT NULL,
    version TEXT NOT NULL, -- '' for a location this node alone has (not in the catalog)
    info    TEXT NOT NULL,
    PRIMARY KEY (node_id, name)
);
CREATE INDEX node_locations_name ON node_locations (name);

-- Content-addressed blobs (photos, location files), in chunks; a `blobs` row is written
-- after its chunks, so a blob listed there is complete.
CREATE TABLE blobs (
    sha256     TEXT PRIMARY KEY NOT NULL,
    size       INTEGER NOT NULL,
    chunks     INTEGER NOT NULL,
    created_at INTEGER NOT NULL
);
CREATE TABLE blob_chunks (
    sha256 TEXT NOT NULL,
    seq    INTEGER NOT NULL,
    data   BLOB NOT NULL,
    PRIMARY KEY (sha256, seq)
);
