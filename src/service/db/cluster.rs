//! The cluster's tables (migration 0003): the catalog of locations (`locations`, with a
//! version and manifest), the node registry (`nodes`, `node_locations`) and the
//! content-addressed blobs (`blobs`, `blob_chunks`). Written once for both backends;
//! SQLite holds one node, PostgreSQL a cluster.

use sqlx::Row;

use super::{Db, Pool};

/// The NOTIFY channel of catalog changes (payload: the location's name).
pub const CATALOG_CHANNEL: &str = "gail_catalog";

/// Bytes per row of `blob_chunks`.
pub const CHUNK_BYTES: usize = 4 << 20;

/// A location of the catalog.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CatalogEntry {
    pub name: String,
    /// The folder it was registered from, on the node that registered it.
    pub dir: String,
    /// SHA-256 of the manifest; `None` for a row written before the cluster migration.
    pub version: Option<String>,
    /// The manifest (JSON), when its files are blobs in the database.
    pub manifest: Option<String>,
    /// The registering node's `LocationInfo` (JSON).
    pub info: Option<String>,
}

/// The first key of the two-key advisory locks on location changes ("GAIL" as bytes);
/// the second is the location name's `hashtext`. (Two-key locks never meet the
/// one-key admission lock.)
const LOCATION_LOCK_CLASS: i32 = 0x4741_494c;

/// The cluster-wide lock on one location's changes ([`Db::lock_location`]).
pub struct LocationLock {
    tx: Option<sqlx::Transaction<'static, sqlx::Postgres>>,
}

impl LocationLock {
    /// Release the lock now (its transaction rolled back; it wrote nothing).
    pub async fn release(mut self) {
        if let Some(tx) = self.tx.take() {
            let _ = tx.rollback().await;
        }
    }
}

/// One location a live node holds loaded.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Holding {
    pub node_id: String,
    pub addr: String,
    pub name: String,
    pub version: String,
    pub info: String,
}

impl Db {
    /// Write this node's heartbeat (registering it on the first).
    pub async fn heartbeat(
        &self,
        node_id: &str,
        addr: &str,
        started_at: i64,
        now: i64,
    ) -> Result<(), sqlx::Error> {
        on_pool!(self, p => sqlx::query(
            "INSERT INTO nodes (node_id, addr, started_at, heartbeat_at) VALUES ($1, $2, $3, $4) \
             ON CONFLICT (node_id) DO UPDATE SET heartbeat_at = excluded.heartbeat_at, addr = excluded.addr",
        )
        .bind(node_id)
        .bind(addr)
        .bind(started_at)
        .bind(now)
        .execute(p)
        .await
        .map(|_| ()))
    }

    /// Replace what this node says it holds: (name, version, info JSON).
    pub async fn set_holdings(
        &self,
        node_id: &str,
        held: &[(String, String, String)],
    ) -> Result<(), sqlx::Error> {
        macro_rules! write {
            ($tx:expr) => {{
                let tx = $tx;
                sqlx::query("DELETE FROM node_locations WHERE node_id = $1")
                    .bind(node_id)
                    .execute(&mut *tx)
                    .await?;
                for (name, version, info) in held {
                    sqlx::query(
                        "INSERT INTO node_locations (node_id, name, version, info) VALUES ($1, $2, $3, $4)",
                    )
                    .bind(node_id)
                    .bind(name)
                    .bind(version)
                    .bind(info)
                    .execute(&mut *tx)
                    .await?;
                }
            }};
        }
        match &self.pool {
            Pool::Sqlite(p) => {
                let mut tx = p.begin().await?;
                write!(&mut *tx);
                tx.commit().await
            }
            Pool::Postgres(p) => {
                let mut tx = p.begin().await?;
                write!(&mut *tx);
                tx.commit().await
            }
        }
    }

    /// A node leaving (graceful stop), and nodes dead since before `dead_before`.
    pub async fn drop_nodes(&self, node_id: &str, dead_before: i64) -> Result<(), sqlx::Error> {
        on_pool!(self, p => {
            sqlx::query(
                "DELETE FROM node_locations WHERE node_id = $1 OR node_id IN \
                 (SELECT node_id FROM nodes WHERE heartbeat_at < $2)",
            )
            .bind(node_id)
            .bind(dead_before)
            .execute(p)
            .await?;
            sqlx::query("DELETE FROM nodes WHERE node_id = $1 OR heartbeat_at < $2")
                .bind(node_id)
                .bind(dead_before)
                .execute(p)
                .await
                .map(|_| ())
        })
    }

    /// What live nodes (heartbeat at or after `alive_since`) hold, by name then node.
    pub async fn holdings(&self, alive_since: i64) -> Result<Vec<Holding>, sqlx::Error> {
        on_pool!(self, p => {
            let rows = sqlx::query(
                "SELECT nl.node_id, n.addr, nl.name, nl.version, nl.info FROM node_locations nl \
                 JOIN nodes n ON n.node_id = nl.node_id WHERE n.heartbeat_at >= $1 \
                 ORDER BY nl.name, nl.node_id",
            )
            .bind(alive_since)
            .fetch_all(p)
            .await?;
            let mut out = Vec::with_capacity(rows.len());
            for r in rows {
                out.push(Holding {
                    node_id: r.try_get("node_id")?,
                    addr: r.try_get("addr")?,
                    name: r.try_get("name")?,
                    version: r.try_get("version")?,
                    info: r.try_get("info")?,
                });
            }
            Ok(out)
        })
    }

    /// Whether a live node holds `name` (any location, when `None`).
    pub async fn held_by_live_node(&self, name: Option<&str>, alive_since: i64) -> Result<bool, sqlx::Error> {
        let n: i64 = on_pool!(self, p => sqlx::query(
            "SELECT COUNT(*) AS n FROM node_locations nl JOIN nodes n ON n.node_id = nl.node_id \
             WHERE n.heartbeat_at >= $1 AND ($2 IS NULL OR nl.name = $2)",
        )
        .bind(alive_since)
        .bind(name)
        .fetch_one(p)
        .await?
        .try_get("n")?);
        Ok(n > 0)
    }

    /// The catalog, by name.
    pub async fn catalog(&self) -> Result<Vec<CatalogEntry>, sqlx::Error> {
        on_pool!(self, p => {
            let rows = sqlx::query("SELECT name, dir, version, manifest, info FROM locations ORDER BY name")
                .fetch_all(p)
                .await?;
            let mut out = Vec::with_capacity(rows.len());
            for r in rows {
                out.push(CatalogEntry {
                    name: r.try_get("name")?,
                    dir: r.try_get("dir")?,
                    version: r.try_get("version")?,
                    manifest: r.try_get("manifest")?,
                    info: r.try_get("info")?,
                });
            }
            Ok(out)
        })
    }

    /// The catalog's version of `name` (`None`: not in the catalog, or a row written
    /// before versions existed).
    pub async fn catalog_version(&self, name: &str) -> Result<Option<String>, sqlx::Error> {
        on_pool!(self, p => {
            let row = sqlx::query("SELECT version FROM locations WHERE name = $1")
                .bind(name)
                .fetch_optional(p)
                .await?;
            match row {
                Some(r) => r.try_get("version"),
                None => Ok(None),
            }
        })
    }

    /// Take the cluster-wide lock on changes to the folder of location `name` (a
    /// promotion appends a photo to the catalog's current version, so two nodes must
    /// not each append to the same version): a PostgreSQL transaction-level advisory
    /// lock, tried until `wait` has passed (`None` then). With SQLite (one node) there
    /// is no one else to exclude: a guard that holds nothing. Release it with
    /// [`LocationLock::release`] (dropping it releases it too, once its connection is
    /// next used or closed).
    pub async fn lock_location(
        &self,
        name: &str,
        wait: std::time::Duration,
    ) -> Result<Option<LocationLock>, sqlx::Error> {
        let p = match &self.pool {
            Pool::Sqlite(_) => return Ok(Some(LocationLock { tx: None })),
            Pool::Postgres(p) => p,
        };
        let until = std::time::Instant::now() + wait;
        let mut tx = p.begin().await?;
        loop {
            let got: bool = sqlx::query_scalar("SELECT pg_try_advisory_xact_lock($1, hashtext($2))")
                .bind(LOCATION_LOCK_CLASS)
                .bind(name)
                .fetch_one(&mut *tx)
                .await?;
            if got {
                return Ok(Some(LocationLock { tx: Some(tx) }));
            }
            if std::time::Instant::now() >= until {
                let _ = tx.rollback().await;
                return Ok(None);
            }
            tokio::time::sleep(std::time::Duration::from_millis(100)).await;
        }
    }

    /// Insert or replace a catalog entry; false when it was there already at this version.
    pub async fn publish_location(&self, e: &CatalogEntry, now: i64) -> Result<bool, sqlx::Error> {
        let changed = on_pool!(self, p => sqlx::query(
            "INSERT INTO locations (name, dir, registered_at, version, manifest, info) \
             VALUES ($1, $2, $3, $4, $5, $6) \
             ON CONFLICT (name) DO UPDATE SET dir = excluded.dir, registered_at = excluded.registered_at, \
             version = excluded.version, manifest = excluded.manifest, info = excluded.info \
             WHERE locations.version IS NULL OR locations.version <> excluded.version \
             OR locations.dir <> excluded.dir",
        )
        .bind(&e.name)
        .bind(&e.dir)
        .bind(now)
        .bind(&e.version)
        .bind(&e.manifest)
        .bind(&e.info)
        .execute(p)
        .await?
        .rows_affected());
        Ok(changed > 0)
    }

    /// Tell every node that the catalog entry `name` changed (PostgreSQL NOTIFY; with
    /// SQLite there is no other node to tell).
    pub async fn notify_catalog(&self, name: &str) -> Result<(), sqlx::Error> {
        match &self.pool {
            Pool::Sqlite(_) => Ok(()),
            Pool::Postgres(p) => sqlx::query("SELECT pg_notify($1, $2)")
                .bind(CATALOG_CHANNEL)
                .bind(name)
                .execute(p)
                .await
                .map(|_| ()),
        }
    }

    /// A listener on the catalog channel (PostgreSQL only).
    pub async fn catalog_listener(&self) -> Result<Option<sqlx::postgres::PgListener>, sqlx::Error> {
        match &self.pool {
            Pool::Sqlite(_) => Ok(None),
            Pool::Postgres(p) => {
                let mut l = sqlx::postgres::PgListener::connect_with(p).await?;
                l.listen(CATALOG_CHANNEL).await?;
                Ok(Some(l))
            }
        }
    }

    pub async fn blob_exists(&self, sha: &str) -> Result<bool, sqlx::Error> {
        let n: i64 = on_pool!(self, p => sqlx::query("SELECT COUNT(*) AS n FROM blobs WHERE sha256 = $1")
            .bind(sha)
            .fetch_one(p)
            .await?
            .try_get("n")?);
        Ok(n > 0)
    }

    /// Store `chunks` (in order) as the blob `sha`, unless it is stored already. The
    /// `blobs` row comes last, so a blob is listed only once it is whole.
    pub async fn put_blob_chunk(&self, sha: &str, seq: i64, data: &[u8]) -> Result<(), sqlx::Error> {
        on_pool!(self, p => sqlx::query(
            "INSERT INTO blob_chunks (sha256, seq, data) VALUES ($1, $2, $3) \
             ON CONFLICT (sha256, seq) DO NOTHING",
        )
        .bind(sha)
        .bind(seq)
        .bind(data)
        .execute(p)
        .await
        .map(|_| ()))
    }

    pub async fn finish_blob(&self, sha: &str, size: i64, chunks: i64, now: i64) -> Result<(), sqlx::Error> {
        on_pool!(self, p => sqlx::query(
            "INSERT INTO blobs (sha256, size, chunks, created_at) VALUES ($1, $2, $3, $4) \
             ON CONFLICT (sha256) DO NOTHING",
        )
        .bind(sha)
        .bind(size)
        .bind(chunks)
        .bind(now)
        .execute(p)
        .await
        .map(|_| ()))
    }

    /// A small blob whole (a photo: one or a few chunks).
    pub async fn put_blob(&self, sha: &str, bytes: &[u8], now: i64) -> Result<(), sqlx::Error> {
        if self.blob_exists(sha).await? {
            return Ok(());
        }
        let mut n = 0i64;
        for (i, chunk) in bytes.chunks(CHUNK_BYTES).enumerate() {
            self.put_blob_chunk(sha, i as i64, chunk).await?;
            n += 1;
        }
        self.finish_blob(sha, bytes.len() as i64, n, now).await
    }

    /// The number of chunks of a whole blob, `None` if it is not stored.
    pub async fn blob_chunks(&self, sha: &str) -> Result<Option<i64>, sqlx::Error> {
        on_pool!(self, p => {
            let row = sqlx::query("SELECT chunks FROM blobs WHERE sha256 = $1")
                .bind(sha)
                .fetch_optional(p)
                .await?;
            match row {
                Some(r) => Ok(Some(r.try_get::<i64, _>("chunks")?)),
                None => Ok(None),
            }
        })
    }

    pub async fn blob_chunk(&self, sha: &str, seq: i64) -> Result<Vec<u8>, sqlx::Error> {
        on_pool!(self, p => sqlx::query("SELECT data FROM blob_chunks WHERE sha256 = $1 AND seq = $2")
            .bind(sha)
            .bind(seq)
            .fetch_one(p)
            .await?
            .try_get::<Vec<u8>, _>("data"))
    }

    /// A whole blob, `None` if it is not stored.
    pub async fn get_blob(&self, sha: &str) -> Result<Option<Vec<u8>>, sqlx::Error> {
        let Some(n) = self.blob_chunks(sha).await? else {
            return Ok(None);
        };
        let mut out = Vec::new();
        for seq in 0..n {
            out.extend_from_slice(&self.blob_chunk(sha, seq).await?);
        }
        Ok(Some(out))
    }

    pub async fn delete_blob(&self, sha: &str) -> Result<(), sqlx::Error> {
        on_pool!(self, p => {
            sqlx::query("DELETE FROM blobs WHERE sha256 = $1").bind(sha).execute(p).await?;
            sqlx::query("DELETE FROM blob_chunks WHERE sha256 = $1")
                .bind(sha)
                .execute(p)
                .await
                .map(|_| ())
        })
    }

    /// Blobs stored before `before` that no job refers to and no catalog manifest names:
    /// a refused submission's photo, files of location versions replaced since (see
    /// `jobs::cleanup`).
    pub async fn unreferenced_blobs(&self, before: i64) -> Result<Vec<String>, sqlx::Error> {
        on_pool!(self, p => {
            let rows = sqlx::query(
                "SELECT b.sha256 FROM blobs b WHERE b.created_at < $1 \
                 AND NOT EXISTS (SELECT 1 FROM jobs j WHERE j.photo_sha256 = b.sha256) \
                 AND NOT EXISTS (SELECT 1 FROM locations l WHERE l.manifest LIKE '%' || b.sha256 || '%')",
            )
            .bind(before)
            .fetch_all(p)
            .await?;
            let mut v = Vec::new();
            for r in rows {
                v.push(r.try_get::<String, _>("sha256")?);
            }
            Ok(v)
        })
    }
}
