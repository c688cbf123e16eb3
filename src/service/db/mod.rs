//! The job store: SQLite (embedded default) or PostgreSQL (shared by several
//! servers). Queries are written once with `$N` parameters (both dialects
//! accept them) and run on whichever pool is configured; where the dialects
//! differ (claiming a job) each backend has its own statement. Schema changes
//! live in `migrations/sqlite` and `migrations/postgres` and run at start.
//!
//! Claiming is the one place concurrency matters: SQLite serialises writers,
//! so `UPDATE … WHERE id = (SELECT …) RETURNING *` is atomic; PostgreSQL uses
//! `FOR UPDATE SKIP LOCKED` so concurrent claimers never get the same row.
//! Every later write of a running job is guarded by its `worker_id` and
//! `attempts`, so a worker whose claim was taken away cannot overwrite anything.

use std::path::Path;
use std::str::FromStr;
use std::time::Duration;

use sqlx::migrate::{Migration, MigrationType, Migrator};
use sqlx::postgres::{PgPool, PgPoolOptions};
use sqlx::sqlite::{
    SqliteConnectOptions, SqliteJournalMode, SqlitePool, SqlitePoolOptions, SqliteSynchronous,
};
use sqlx::{Row, SqlStr};

use super::config::DatabaseSettings;

use super::error::ServiceError;
pub use cluster::{CATALOG_CHANNEL, CHUNK_BYTES, CatalogEntry, Holding, LocationLock};

#[derive(Clone, Debug)]
enum Pool {
    Sqlite(SqlitePool),
    Postgres(PgPool),
}

#[derive(Clone, Debug)]
pub struct Db {
    pool: Pool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum JobState {
    Queued,
    Running,
    Done,
    Failed,
    Cancelled,
}

impl JobState {
    pub fn as_str(self) -> &'static str {
        match self {
            JobState::Queued => "queued",
            JobState::Running => "running",
            JobState::Done => "done",
            JobState::Failed => "failed",
            JobState::Cancelled => "cancelled",
        }
    }

    pub fn parse(s: &str) -> Option<Self> {
        [
            JobState::Queued,
            JobState::Running,
            JobState::Done,
            JobState::Failed,
            JobState::Cancelled,
        ]
        .into_iter()
        .find(|x| x.as_str() == s)
    }

    pub fn is_final(self) -> bool {
        matches!(self, JobState::Done | JobState::Failed | JobState::Cancelled)
    }
}

/// A job row.
#[derive(Clone, Debug, PartialEq)]
pub struct JobRecord {
    pub id: String,
    pub owner: String,
    pub state: JobState,
    pub stage: Option<String>,
    pub location: Option<String>,
    pub focal_px: Option<f64>,
    /// The caller's position hint (`hint_latitude`, `hint_longitude`, `hint_radius_m`).
    pub hint: Option<HintRecord>,
    pub client_ref: Option<String>,
    pub callback_url: Option<String>,
    pub photo_sha256: String,
    pub media_type: String,
    pub width: i64,
    pub height: i64,
    pub idempotency_key: Option<String>,
    pub request_hash: Option<String>,
    pub result: Option<String>,
    pub outcome: Option<String>,
    pub error: Option<String>,
    pub attempts: i64,
    pub worker_id: Option<String>,
    pub created_at: i64,
    pub started_at: Option<i64>,
    pub finished_at: Option<i64>,
    pub webhook_state: Option<String>,
    pub webhook_attempts: i64,
    pub promoted_at: Option<i64>,
}

/// A job's position hint as stored: WGS 84 degrees and a radius in metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HintRecord {
    pub latitude_deg: f64,
    pub longitude_deg: f64,
    pub radius_m: f64,
}

impl HintRecord {
    /// The three columns, all set or the hint is absent (the submission
    /// writes all three or none).
    fn from_columns(latitude: Option<f64>, longitude: Option<f64>, radius_m: Option<f64>) -> Option<Self> {
        Some(Self {
            latitude_deg: latitude?,
            longitude_deg: longitude?,
            radius_m: radius_m?,
        })
    }
}

/// What a submission stores.
#[derive(Clone, Debug)]
pub struct NewJob {
    pub id: String,
    pub owner: String,
    pub location: Option<String>,
    pub focal_px: Option<f64>,
    /// The caller's position hint (`hint_latitude`, `hint_longitude`, `hint_radius_m`).
    pub hint: Option<HintRecord>,
    pub client_ref: Option<String>,
    pub callback_url: Option<String>,
    pub photo_sha256: String,
    pub media_type: String,
    pub width: i64,
    pub height: i64,
    pub idempotency_key: Option<String>,
    pub request_hash: Option<String>,
    pub created_at: i64,
}

/// What [`Db::admit_job`] did.
#[derive(Debug)]
pub enum Inserted {
    New(JobRecord),
    /// A job with the same owner and idempotency key existed already.
    Existing(JobRecord),
    /// Refused, nothing stored: `QueueBounds::max_queued` jobs are queued.
    QueueFull,
    /// Refused, nothing stored: the owner has `QueueBounds::max_queued_per_owner` queued jobs.
    OwnerLimit,
}

/// The queue's bounds, checked by [`Db::admit_job`] in the same transaction as the insert.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct QueueBounds {
    /// Queued jobs of all owners.
    pub max_queued: i64,
    /// Queued jobs of one owner.
    pub max_queued_per_owner: i64,
}

/// Queued jobs of all owners (`n`) and of owner `$1` (`mine`), in one scan.
const QUEUED_COUNTS: &str = "SELECT COUNT(*) AS n, COUNT(CASE WHEN owner = $1 THEN 1 END) AS mine \
     FROM jobs WHERE state = 'queued'";

/// The PostgreSQL advisory lock key serialising admissions ("GAILADMT" as bytes): any
/// constant works as long as nothing else in the database uses it.
const ADMISSION_LOCK: i64 = 0x4741_494c_4144_4d54;

fn insert_statement<DB: sqlx::Database>(
    j: &NewJob,
) -> sqlx::query::Query<'_, DB, <DB as sqlx::Database>::Arguments>
where
    for<'q> String: sqlx::Encode<'q, DB> + sqlx::Type<DB>,
    for<'q> Option<String>: sqlx::Encode<'q, DB> + sqlx::Type<DB>,
    for<'q> Option<f64>: sqlx::Encode<'q, DB> + sqlx::Type<DB>,
    for<'q> i64: sqlx::Encode<'q, DB> + sqlx::Type<DB>,
{
    sqlx::query(
        "INSERT INTO jobs (id, owner, state, location, focal_px, client_ref, callback_url, photo_sha256, \
         media_type, width, height, idempotency_key, request_hash, created_at, \
         hint_latitude, hint_longitude, hint_radius_m) \
         VALUES ($1, $2, 'queued', $3, $4, $5, $6, $7, $8, $9, $10, $11, $12, $13, $14, $15, $16)",
    )
    .bind(j.id.clone())
    .bind(j.owner.clone())
    .bind(j.location.clone())
    .bind(j.focal_px)
    .bind(j.client_ref.clone())
    .bind(j.callback_url.clone())
    .bind(j.photo_sha256.clone())
    .bind(j.media_type.clone())
    .bind(j.width)
    .bind(j.height)
    .bind(j.idempotency_key.clone())
    .bind(j.request_hash.clone())
    .bind(j.created_at)
    .bind(j.hint.map(|h| h.latitude_deg))
    .bind(j.hint.map(|h| h.longitude_deg))
    .bind(j.hint.map(|h| h.radius_m))
}

/// Filters of a job listing (all optional), newest first, `before` = cursor (an id).
#[derive(Clone, Debug, Default)]
pub struct JobFilter {
    pub owner: Option<String>,
    pub state: Option<String>,
    pub location: Option<String>,
    pub outcome: Option<String>,
    pub client_ref: Option<String>,
    pub before: Option<String>,
    pub limit: i64,
}

/// How a job ended, as written by its worker.
#[derive(Clone, Debug)]
pub struct Finish {
    pub state: JobState,
    pub result: Option<String>,
    pub outcome: Option<String>,
    pub error: Option<String>,
    pub stage: Option<String>,
    /// Whether a callback should be delivered (the job has a callback_url).
    pub webhook: bool,
}

macro_rules! on_pool {
    ($db:expr, $p:ident => $body:expr) => {
        match &$db.pool {
            Pool::Sqlite($p) => $body,
            Pool::Postgres($p) => $body,
        }
    };
}

macro_rules! job_from_row {
    ($row:expr) => {{
        let r = &$row;
        let state: String = r.try_get("state")?;
        JobRecord {
            id: r.try_get("id")?,
            owner: r.try_get("owner")?,
            state: JobState::parse(&state)
                .ok_or_else(|| sqlx::Error::Decode(format!("job state {state:?}").into()))?,
            stage: r.try_get("stage")?,
            location: r.try_get("location")?,
            focal_px: r.try_get("focal_px")?,
            hint: HintRecord::from_columns(
                r.try_get("hint_latitude")?,
                r.try_get("hint_longitude")?,
                r.try_get("hint_radius_m")?,
            ),
            client_ref: r.try_get("client_ref")?,
            callback_url: r.try_get("callback_url")?,
            photo_sha256: r.try_get("photo_sha256")?,
            media_type: r.try_get("media_type")?,
            width: r.try_get("width")?,
            height: r.try_get("height")?,
            idempotency_key: r.try_get("idempotency_key")?,
            request_hash: r.try_get("request_hash")?,
            result: r.try_get("result")?,
            outcome: r.try_get("outcome")?,
            error: r.try_get("error")?,
            attempts: r.try_get("attempts")?,
            worker_id: r.try_get("worker_id")?,
            created_at: r.try_get("created_at")?,
            started_at: r.try_get("started_at")?,
            finished_at: r.try_get("finished_at")?,
            webhook_state: r.try_get("webhook_state")?,
            webhook_attempts: r.try_get("webhook_attempts")?,
            promoted_at: r.try_get("promoted_at")?,
        }
    }};
}

/// At most one job row from a statement, on either backend: one SQL text for both, or
/// one per dialect (`sqlite: …, postgres: …`) where they differ. Evaluates to
/// `Result<Option<JobRecord>, sqlx::Error>`; a query error returns early (`?`).
macro_rules! optional_job {
    ($db:expr, sqlite: $sqlite:expr, postgres: $postgres:expr $(, $arg:expr)* $(,)?) => {{
        // Each arm decodes its own backend's row type.
        let job: Result<Option<JobRecord>, sqlx::Error> = match &$db.pool {
            Pool::Sqlite(p) => match sqlx::query($sqlite)$(.bind($arg))*.fetch_optional(p).await? {
                Some(r) => Ok(Some(job_from_row!(r))),
                None => Ok(None),
            },
            Pool::Postgres(p) => match sqlx::query($postgres)$(.bind($arg))*.fetch_optional(p).await? {
                Some(r) => Ok(Some(job_from_row!(r))),
                None => Ok(None),
            },
        };
        job
    }};
    ($db:expr, $sql:expr $(, $arg:expr)* $(,)?) => {
        optional_job!($db, sqlite: $sql, postgres: $sql $(, $arg)*)
    };
}

fn migration(version: i64, name: &'static str, sql: &'static str) -> Migration {
    Migration::new(
        version,
        name.into(),
        MigrationType::Simple,
        SqlStr::from_static(sql),
        false,
    )
}

fn sqlite_migrator() -> Migrator {
    Migrator::with_migrations(vec![
        migration(
            1,
            "jobs",
            include_str!("../../../migrations/sqlite/0001_jobs.sql"),
        ),
        migration(
            2,
            "write_probe",
            include_str!("../../../migrations/sqlite/0002_write_probe.sql"),
        ),
        migration(
            3,
            "cluster",
            include_str!("../../../migrations/sqlite/0003_cluster.sql"),
        ),
        migration(
            4,
            "hints",
            include_str!("../../../migrations/sqlite/0004_hints.sql"),
        ),
    ])
}

fn postgres_migrator() -> Migrator {
    Migrator::with_migrations(vec![
        migration(
            1,
            "jobs",
            include_str!("../../../migrations/postgres/0001_jobs.sql"),
        ),
        migration(
            2,
            "write_probe",
            include_str!("../../../migrations/postgres/0002_write_probe.sql"),
        ),
        migration(
            3,
            "cluster",
            include_str!("../../../migrations/postgres/0003_cluster.sql"),
        ),
        migration(
            4,
            "hints",
            include_str!("../../../migrations/postgres/0004_hints.sql"),
        ),
    ])
}

const CLAIM_SQLITE: &str = "UPDATE jobs SET state = 'running', worker_id = $1, instance_id = $2, lease_until = $3, \
     started_at = $4, attempts = attempts + 1, stage = NULL \
     WHERE id = (SELECT id FROM jobs WHERE state = 'queued' \
     AND (location IN (SELECT value FROM json_each($5)) OR (location IS NULL AND json_array_length($5) > 0)) \
     ORDER BY id LIMIT 1) RETURNING *";

const CLAIM_POSTGRES: &str = "UPDATE jobs SET state = 'running', worker_id = $1, instance_id = $2, lease_until = $3, \
     started_at = $4, attempts = attempts + 1, stage = NULL \
     WHERE id = (SELECT id FROM jobs WHERE state = 'queued' \
     AND (location IN (SELECT jsonb_array_elements_text($5::jsonb)) \
          OR (location IS NULL AND jsonb_array_length($5::jsonb) > 0)) \
     ORDER BY id LIMIT 1 FOR UPDATE SKIP LOCKED) RETURNING *";

// A due delivery whose callback's origin (`scheme://authority`, as written) is not one
// of $3 (a JSON array: the origins whose deliveries hold all their slots now).
const CLAIM_WEBHOOK_SQLITE: &str = "UPDATE jobs SET webhook_next_at = $1 WHERE id = (SELECT id FROM jobs \
     WHERE webhook_state = 'pending' AND webhook_next_at <= $2 \
     AND NOT EXISTS (SELECT 1 FROM json_each($3) AS b WHERE callback_url = b.value \
          OR substr(callback_url, 1, length(b.value) + 1) IN (b.value || '/', b.value || '?', b.value || '#')) \
     ORDER BY webhook_next_at LIMIT 1) RETURNING *";

const CLAIM_WEBHOOK_POSTGRES: &str = "UPDATE jobs SET webhook_next_at = $1 WHERE id = (SELECT id FROM jobs \
     WHERE webhook_state = 'pending' AND webhook_next_at <= $2 \
     AND NOT EXISTS (SELECT 1 FROM jsonb_array_elements_text($3::jsonb) AS b(value) WHERE callback_url = b.value \
          OR substr(callback_url, 1, length(b.value) + 1) IN (b.value || '/', b.value || '?', b.value || '#')) \
     ORDER BY webhook_next_at LIMIT 1 \
     FOR UPDATE SKIP LOCKED) RETURNING *";

impl Db {
    /// Connect (creating the SQLite file under `data_dir` when no URL is set) and migrate.
    pub async fn connect(settings: &DatabaseSettings, data_dir: &Path) -> Result<Self, ServiceError> {
        let url = settings.url.trim();
        let pool = if url.starts_with("postgres://") || url.starts_with("postgresql://") {
            let pool = PgPoolOptions::new()
                .max_connections(settings.max_connections)
                .acquire_timeout(Duration::from_secs(10))
                .connect(url)
                .await?;
            Pool::Postgres(pool)
        } else {
            let opts = if url.is_empty() {
                SqliteConnectOptions::new().filename(data_dir.join("gail.sqlite"))
            } else if url.starts_with("sqlite:") {
                SqliteConnectOptions::from_str(url)?
            } else {
                return Err(ServiceError::Config(format!(
                    "database.url {url:?}: expected empty, sqlite:… or postgres://…"
                )));
            };
            refuse_a_lost_database(opts.get_filename(), data_dir, settings.create_if_missing)?;
            let opts = opts
                .create_if_missing(true)
                .journal_mode(SqliteJournalMode::Wal)
                .synchronous(SqliteSynchronous::Full)
                .busy_timeout(Duration::from_secs(15));
            let pool = SqlitePoolOptions::new()
                .max_connections(settings.max_connections)
                .acquire_timeout(Duration::from_secs(15))
                .connect_with(opts)
                .await?;
            Pool::Sqlite(pool)
        };
        let db = Db { pool };
        match &db.pool {
            Pool::Sqlite(p) => sqlite_migrator().run(p).await?,
            Pool::Postgres(p) => postgres_migrator().run(p).await?,
        }
        Ok(db)
    }

    pub fn backend(&self) -> &'static str {
        match self.pool {
            Pool::Sqlite(_) => "sqlite",
            Pool::Postgres(_) => "postgres",
        }
    }

    pub fn is_sqlite(&self) -> bool {
        matches!(self.pool, Pool::Sqlite(_))
    }

    pub async fn close(&self) {
        on_pool!(self, p => p.close().await)
    }

    pub async fn ping(&self) -> Result<(), sqlx::Error> {
        on_pool!(self, p => sqlx::query("SELECT 1").execute(p).await.map(|_| ()))
    }

    /// Write this instance's row of `write_probe` (and drop rows of instances gone for
    /// a day): whether the database takes writes, which `ping` cannot tell.
    pub async fn probe_write(&self, instance_id: &str, now: i64) -> Result<(), sqlx::Error> {
        on_pool!(self, p => {
            sqlx::query(
                "INSERT INTO write_probe (instance_id, checked_at) VALUES ($1, $2) \
                 ON CONFLICT (instance_id) DO UPDATE SET checked_at = excluded.checked_at",
            )
            .bind(instance_id)
            .bind(now)
            .execute(p)
            .await?;
            sqlx::query("DELETE FROM write_probe WHERE checked_at < $1")
                .bind(now - 86_400_000)
                .execute(p)
                .await
                .map(|_| ())
        })
    }

    /// Admit a job: in one serialised transaction, return the job with the same owner and
    /// idempotency key if there is one (a replay adds nothing, so it passes a full queue),
    /// else refuse it if the queue or the owner's share of it is full, else insert it.
    ///
    /// Checking and inserting must be one step: counted apart, concurrent submissions
    /// all see room and all get in. SQLite takes its write lock up front
    /// (`BEGIN IMMEDIATE`), so admissions run one at a time; PostgreSQL has no lock a
    /// count could take on rows that do not exist yet, so admissions take one
    /// transaction-scoped advisory lock (each statement after it, under READ COMMITTED,
    /// sees every admission committed before).
    pub async fn admit_job(&self, j: &NewJob, bounds: QueueBounds) -> Result<Inserted, sqlx::Error> {
        macro_rules! admit {
            ($tx:expr) => {{
                let tx = $tx;
                let existing = match &j.idempotency_key {
                    Some(key) => {
                        sqlx::query("SELECT * FROM jobs WHERE owner = $1 AND idempotency_key = $2")
                            .bind(&j.owner)
                            .bind(key)
                            .fetch_optional(&mut *tx)
                            .await?
                    }
                    None => None,
                };
                if let Some(r) = existing {
                    Inserted::Existing(job_from_row!(r))
                } else {
                    let row = sqlx::query(QUEUED_COUNTS)
                        .bind(&j.owner)
                        .fetch_one(&mut *tx)
                        .await?;
                    let (all, mine): (i64, i64) = (row.try_get("n")?, row.try_get("mine")?);
                    if all >= bounds.max_queued {
                        Inserted::QueueFull
                    } else if mine >= bounds.max_queued_per_owner {
                        Inserted::OwnerLimit
                    } else {
                        insert_statement(j).execute(&mut *tx).await?;
                        let r = sqlx::query("SELECT * FROM jobs WHERE id = $1")
                            .bind(&j.id)
                            .fetch_one(&mut *tx)
                            .await?;
                        Inserted::New(job_from_row!(r))
                    }
                }
            }};
        }
        match &self.pool {
            Pool::Sqlite(p) => {
                let mut tx = p.begin_with("BEGIN IMMEDIATE").await?;
                let out = admit!(&mut *tx);
                tx.commit().await?;
                Ok(out)
            }
            Pool::Postgres(p) => {
                let mut tx = p.begin().await?;
                sqlx::query("SELECT pg_advisory_xact_lock($1)")
                    .bind(ADMISSION_LOCK)
                    .execute(&mut *tx)
                    .await?;
                let out = admit!(&mut *tx);
                tx.commit().await?;
                Ok(out)
            }
        }
    }

    pub async fn job_by_key(&self, owner: &str, key: &str) -> Result<Option<JobRecord>, sqlx::Error> {
        optional_job!(
            self,
            "SELECT * FROM jobs WHERE owner = $1 AND idempotency_key = $2",
            owner,
            key
        )
    }

    pub async fn job(&self, id: &str) -> Result<Option<JobRecord>, sqlx::Error> {
        optional_job!(self, "SELECT * FROM jobs WHERE id = $1", id)
    }

    pub async fn list_jobs(&self, f: &JobFilter) -> Result<Vec<JobRecord>, sqlx::Error> {
        on_pool!(self, p => {
            let rows = sqlx::query(
                "SELECT * FROM jobs WHERE ($1 IS NULL OR owner = $1) AND ($2 IS NULL OR state = $2) \
                 AND ($3 IS NULL OR location = $3) AND ($4 IS NULL OR outcome = $4) \
                 AND ($5 IS NULL OR client_ref = $5) AND ($6 IS NULL OR id < $6) \
                 ORDER BY id DESC LIMIT $7",
            )
            .bind(&f.owner)
            .bind(&f.state)
            .bind(&f.location)
            .bind(&f.outcome)
            .bind(&f.client_ref)
            .bind(&f.before)
            .bind(f.limit)
            .fetch_all(p)
            .await?;
            let mut out = Vec::with_capacity(rows.len());
            for r in rows {
                out.push(job_from_row!(r));
            }
            Ok(out)
        })
    }

    /// Queued jobs of all owners, and of `owner`.
    pub async fn queued_counts(&self, owner: &str) -> Result<(i64, i64), sqlx::Error> {
        on_pool!(self, p => {
            let row = sqlx::query(QUEUED_COUNTS).bind(owner).fetch_one(p).await?;
            Ok((row.try_get("n")?, row.try_get("mine")?))
        })
    }

    /// Jobs per state, for metrics.
    pub async fn count_by_state(&self) -> Result<Vec<(String, i64)>, sqlx::Error> {
        on_pool!(self, p => {
            let rows = sqlx::query("SELECT state, COUNT(*) AS n FROM jobs GROUP BY state").fetch_all(p).await?;
            let mut out = Vec::new();
            for r in rows {
                out.push((r.try_get::<String, _>("state")?, r.try_get::<i64, _>("n")?));
            }
            Ok(out)
        })
    }

    /// Cancel a queued job; false if it is not queued (any more).
    pub async fn cancel(&self, id: &str, now: i64) -> Result<bool, sqlx::Error> {
        on_pool!(self, p => sqlx::query(
            "UPDATE jobs SET state = 'cancelled', finished_at = $2 WHERE id = $1 AND state = 'queued'",
        )
        .bind(id)
        .bind(now)
        .execute(p)
        .await
        .map(|r| r.rows_affected() == 1))
    }

    /// Claim the oldest queued job this node can run for `worker_id` until `lease_until`:
    /// a job for one of the locations `held` (loaded here), or a job naming no location
    /// when `held` is not empty. Jobs for other locations stay queued for the nodes that
    /// hold them.
    pub async fn claim(
        &self,
        worker_id: &str,
        instance_id: &str,
        now: i64,
        lease_until: i64,
        held: &[String],
    ) -> Result<Option<JobRecord>, sqlx::Error> {
        let held = serde_json::to_string(held).expect("names serialise");
        optional_job!(
            self,
            sqlite: CLAIM_SQLITE,
            postgres: CLAIM_POSTGRES,
            worker_id,
            instance_id,
            lease_until,
            now,
            &held
        )
    }

    pub async fn set_stage(&self, id: &str, worker_id: &str, stage: &str) -> Result<(), sqlx::Error> {
        on_pool!(self, p => sqlx::query(
            "UPDATE jobs SET stage = $3 WHERE id = $1 AND worker_id = $2 AND state = 'running'",
        )
        .bind(id)
        .bind(worker_id)
        .bind(stage)
        .execute(p)
        .await
        .map(|_| ()))
    }

    /// Write a running job's end; false if the claim was lost (nothing written).
    pub async fn finish(
        &self,
        id: &str,
        worker_id: &str,
        attempts: i64,
        now: i64,
        f: &Finish,
    ) -> Result<bool, sqlx::Error> {
        let webhook_state: Option<&str> = f.webhook.then_some("pending");
        let webhook_next: Option<i64> = f.webhook.then_some(now);
        on_pool!(self, p => sqlx::query(
            "UPDATE jobs SET state = $4, result = $5, outcome = $6, error = $7, stage = $8, finished_at = $9, \
             lease_until = NULL, webhook_state = $10, webhook_next_at = $11 \
             WHERE id = $1 AND worker_id = $2 AND attempts = $3 AND state = 'running'",
        )
        .bind(id)
        .bind(worker_id)
        .bind(attempts)
        .bind(f.state.as_str())
        .bind(&f.result)
        .bind(&f.outcome)
        .bind(&f.error)
        .bind(&f.stage)
        .bind(now)
        .bind(webhook_state)
        .bind(webhook_next)
        .execute(p)
        .await
        .map(|r| r.rows_affected() == 1))
    }

    /// Put a running job back in the queue (interrupted by a shutdown): the attempt does not count.
    pub async fn requeue(&self, id: &str, worker_id: &str, attempts: i64) -> Result<bool, sqlx::Error> {
        on_pool!(self, p => sqlx::query(
            "UPDATE jobs SET state = 'queued', worker_id = NULL, instance_id = NULL, lease_until = NULL, \
             stage = NULL, attempts = attempts - 1 \
             WHERE id = $1 AND worker_id = $2 AND attempts = $3 AND state = 'running'",
        )
        .bind(id)
        .bind(worker_id)
        .bind(attempts)
        .execute(p)
        .await
        .map(|r| r.rows_affected() == 1))
    }

    /// Extend the lease of a job this server instance is running.
    pub async fn renew_lease(
        &self,
        id: &str,
        instance_id: &str,
        lease_until: i64,
    ) -> Result<u64, sqlx::Error> {
        on_pool!(self, p => sqlx::query(
            "UPDATE jobs SET lease_until = $3 WHERE id = $1 AND instance_id = $2 AND state = 'running'",
        )
        .bind(id)
        .bind(instance_id)
        .bind(lease_until)
        .execute(p)
        .await
        .map(|r| r.rows_affected()))
    }

    /// Jobs left `running` by a dead server: those whose lease ended before `expired_before`
    /// (every running job when `None`) go back to the queue, or fail once they have used up
    /// `max_attempts`. Returns (re-queued, failed).
    pub async fn recover_orphans(
        &self,
        expired_before: Option<i64>,
        max_attempts: i64,
        now: i64,
    ) -> Result<(u64, u64), sqlx::Error> {
        let cutoff = expired_before.unwrap_or(i64::MAX);
        let failed = on_pool!(self, p => sqlx::query(
            "UPDATE jobs SET state = 'failed', finished_at = $3, lease_until = NULL, \
             error = 'abandoned: the job was interrupted (server crash) too many times', \
             webhook_state = CASE WHEN callback_url IS NULL THEN NULL ELSE 'pending' END, \
             webhook_next_at = CASE WHEN callback_url IS NULL THEN NULL ELSE $3 END \
             WHERE state = 'running' AND lease_until < $1 AND attempts >= $2",
        )
        .bind(cutoff)
        .bind(max_attempts)
        .bind(now)
        .execute(p)
        .await?
        .rows_affected());
        let requeued = on_pool!(self, p => sqlx::query(
            "UPDATE jobs SET state = 'queued', worker_id = NULL, instance_id = NULL, lease_until = NULL, \
             stage = NULL WHERE state = 'running' AND lease_until < $1",
        )
        .bind(cutoff)
        .execute(p)
        .await?
        .rows_affected());
        Ok((requeued, failed))
    }

    /// Take one due callback delivery, hiding it from other claimers until `hold_until`.
    /// Claim a due delivery (held until `hold_until`) whose callback's origin is not in
    /// `busy` (origins as [`super::webhook::callback_origin`] writes them).
    pub async fn claim_webhook(
        &self,
        now: i64,
        hold_until: i64,
        busy: &[String],
    ) -> Result<Option<JobRecord>, sqlx::Error> {
        let busy = serde_json::to_string(busy).expect("strings serialise");
        optional_job!(
            self,
            sqlite: CLAIM_WEBHOOK_SQLITE,
            postgres: CLAIM_WEBHOOK_POSTGRES,
            hold_until,
            now,
            busy.as_str()
        )
    }

    /// Record a delivery attempt: delivered, retry at `next_at`, or given up (`state = failed`).
    pub async fn webhook_attempted(
        &self,
        id: &str,
        state: &str,
        next_at: Option<i64>,
    ) -> Result<(), sqlx::Error> {
        on_pool!(self, p => sqlx::query(
            "UPDATE jobs SET webhook_state = $2, webhook_next_at = $3, webhook_attempts = webhook_attempts + 1 \
             WHERE id = $1",
        )
        .bind(id)
        .bind(state)
        .bind(next_at)
        .execute(p)
        .await
        .map(|_| ()))
    }

    pub async fn mark_promoted(&self, id: &str, now: i64) -> Result<(), sqlx::Error> {
        on_pool!(self, p => sqlx::query("UPDATE jobs SET promoted_at = $2 WHERE id = $1")
            .bind(id)
            .bind(now)
            .execute(p)
            .await
            .map(|_| ()))
    }

    /// Delete finished jobs older than `before` (no callback pending); returns the photo
    /// hashes no remaining job uses.
    pub async fn cleanup(&self, before: i64) -> Result<(u64, Vec<String>), sqlx::Error> {
        let shas: Vec<String> = on_pool!(self, p => {
            let rows = sqlx::query(
                "DELETE FROM jobs WHERE state IN ('done', 'failed', 'cancelled') AND finished_at < $1 \
                 AND (webhook_state IS NULL OR webhook_state <> 'pending') RETURNING photo_sha256",
            )
            .bind(before)
            .fetch_all(p)
            .await?;
            let mut v = Vec::new();
            for r in rows {
                v.push(r.try_get::<String, _>("photo_sha256")?);
            }
            v
        });
        let deleted = shas.len() as u64;
        let mut unique = shas;
        unique.sort_unstable();
        unique.dedup();
        let mut orphans = Vec::new();
        for sha in unique {
            if !self.photo_referenced(&sha).await? {
                orphans.push(sha);
            }
        }
        Ok((deleted, orphans))
    }

    /// Whether any job still refers to the photo `sha`.
    pub async fn photo_referenced(&self, sha: &str) -> Result<bool, sqlx::Error> {
        let n: i64 = on_pool!(self, p => sqlx::query("SELECT COUNT(*) AS n FROM jobs WHERE photo_sha256 = $1")
            .bind(sha)
            .fetch_one(p)
            .await?
            .try_get("n")?);
        Ok(n > 0)
    }

    pub async fn save_location(&self, name: &str, dir: &str, now: i64) -> Result<(), sqlx::Error> {
        on_pool!(self, p => sqlx::query(
            "INSERT INTO locations (name, dir, registered_at) VALUES ($1, $2, $3) \
             ON CONFLICT (name) DO UPDATE SET dir = excluded.dir, registered_at = excluded.registered_at",
        )
        .bind(name)
        .bind(dir)
        .bind(now)
        .execute(p)
        .await
        .map(|_| ()))
    }

    pub async fn delete_location(&self, name: &str) -> Result<(), sqlx::Error> {
        on_pool!(self, p => sqlx::query("DELETE FROM locations WHERE name = $1")
            .bind(name)
            .execute(p)
            .await
            .map(|_| ()))
    }

    pub async fn saved_locations(&self) -> Result<Vec<(String, String)>, sqlx::Error> {
        on_pool!(self, p => {
            let rows = sqlx::query("SELECT name, dir FROM locations ORDER BY name").fetch_all(p).await?;
            let mut v = Vec::new();
            for r in rows {
                v.push((r.try_get::<String, _>("name")?, r.try_get::<String, _>("dir")?));
            }
            Ok(v)
        })
    }
}

// After the macros above, which it uses.
mod cluster;
/// A missing SQLite file is created only on a first start: when the data directory
/// holds nothing of an earlier run (no stored photo, no location folder in
/// `DATA_DIR/locations`, no upload, no SQLite journal), or when the operator says so
/// (`database.create_if_missing`). Otherwise the file was lost, moved or not mounted, and
/// starting on an empty queue would silently forget every job and registered location.
fn refuse_a_lost_database(file: &Path, data_dir: &Path, create_anyway: bool) -> Result<(), ServiceError> {
    let name = file.to_string_lossy();
    if create_anyway || name.is_empty() || name == ":memory:" || file.exists() {
        return Ok(());
    }
    let non_empty = |dir: &Path| std::fs::read_dir(dir).is_ok_and(|mut d| d.next().is_some());
    let journal = |ext: &str| {
        let mut p = file.as_os_str().to_owned();
        p.push(ext);
        std::path::PathBuf::from(p).exists()
    };
    let earlier = if non_empty(&data_dir.join("photos")) {
        Some("photos/ holds stored photos")
    } else if non_empty(&data_dir.join("locations")) {
        Some("locations/ holds location folders")
    } else if non_empty(&data_dir.join("uploads")) {
        Some("uploads/ holds uploads")
    } else if journal("-wal") || journal("-journal") {
        Some("its journal is still there")
    } else {
        None
    };
    match earlier {
        None => Ok(()),
        Some(why) => Err(ServiceError::Config(format!(
            "the database {} is missing, but the data directory {} was used before ({why}); \
             restore the database file, or set database.create_if_missing = true \
             (GAIL__DATABASE__CREATE_IF_MISSING=true) to start with an empty queue",
            file.display(),
            data_dir.display()
        ))),
    }
}
