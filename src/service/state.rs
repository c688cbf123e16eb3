//! What every handler and background task shares.

use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, OnceLock};

use axum::extract::FromRef;
use metrics_exporter_prometheus::{PrometheusBuilder, PrometheusHandle};
use tokio::sync::Notify;

use super::auth::Auth;
use super::clock::now_ms;
use super::config::Settings;
use super::db::Db;
use super::error::ServiceError;
use super::localizer::Localizer;
use super::node::Cluster;
use super::photo::PhotoStore;

#[derive(Clone)]
pub struct AppState(Arc<Inner>);

pub struct Inner {
    pub settings: Settings,
    pub db: Db,
    pub photos: PhotoStore,
    pub localizer: Arc<dyn Localizer>,
    pub auth: Auth,
    /// Unique per server process start: marks the jobs this instance runs.
    pub instance_id: String,
    /// Signalled when a job is queued here (wakes one idle worker).
    pub work_queued: Notify,
    /// Signalled when any job of this instance ends (wakes `?wait=` requests, webhooks).
    pub job_ended: Notify,
    /// Jobs this instance is running whose pipeline has not ended yet: the only leases
    /// the heartbeat renews. Once the pipeline ends the lease runs out unless the end is
    /// written, so a job whose result cannot be stored goes back to the queue.
    pub leased_jobs: Mutex<BTreeSet<String>>,
    /// Set on shutdown: workers take no new jobs.
    pub stopping: AtomicBool,
    /// Set when the shutdown grace period is over: running jobs' deadlines expire.
    pub interrupt: Arc<AtomicBool>,
    /// Folder of each loaded location: the one name → folder registry (reloads, the
    /// viewer's assets, promotions, publishing; the localizer keeps none).
    pub location_dirs: Mutex<BTreeMap<String, PathBuf>>,
    /// Held while a location is registered: one at a time, so two uploads of one name
    /// cannot stage into the same folder.
    pub location_admin: tokio::sync::Mutex<()>,
    /// Held while a photo is decoded outside the workers (an overlay, a promotion): one
    /// at a time, so memory stays within workers + 1 decoding budgets.
    pub decode_slot: Arc<tokio::sync::Semaphore>,
    pub http: reqwest::Client,
    pub metrics: PrometheusHandle,
    /// This node in the cluster: what it holds, what it is loading.
    pub cluster: Cluster,
}

impl std::ops::Deref for AppState {
    type Target = Inner;
    fn deref(&self) -> &Inner {
        &self.0
    }
}

/// What the [`super::auth::Caller`] extractor needs of the state.
impl FromRef<AppState> for Auth {
    fn from_ref(state: &AppState) -> Auth {
        state.auth.clone()
    }
}

impl AppState {
    pub fn new(inner: Inner) -> Self {
        Self(Arc::new(inner))
    }

    /// Whether the location files and photos live in the database (PostgreSQL: a
    /// cluster with no shared disk).
    pub fn blobs_in_db(&self) -> bool {
        !self.db.is_sqlite()
    }

    pub fn is_stopping(&self) -> bool {
        self.stopping.load(Ordering::SeqCst)
    }

    /// Store a photo durably: in the local store, and in a cluster (PostgreSQL) as a
    /// content-addressed blob in the database too, so that any node can run its job.
    pub async fn store_photo(&self, bytes: axum::body::Bytes) -> Result<String, ServiceError> {
        let photos = self.photos.clone();
        let b = bytes.clone();
        let sha = tokio::task::spawn_blocking(move || photos.put(&b))
            .await
            .map_err(|e| ServiceError::Corrupt(format!("storing a photo panicked: {e}")))??;
        if self.blobs_in_db() {
            self.db.put_blob(&sha, &bytes, now_ms()).await?;
        }
        Ok(sha)
    }

    /// A stored photo: from the local store, else (a photo another node took) from the
    /// database, kept locally from then on.
    pub async fn load_photo(&self, sha: &str) -> Result<Vec<u8>, ServiceError> {
        let photos = self.photos.clone();
        let s = sha.to_string();
        let local = tokio::task::spawn_blocking(move || photos.get(&s))
            .await
            .map_err(|e| ServiceError::Corrupt(format!("reading a photo panicked: {e}")))?;
        match local {
            Ok(b) => Ok(b),
            Err(e) if self.blobs_in_db() => match self.db.get_blob(sha).await? {
                Some(b) => {
                    let photos = self.photos.clone();
                    let copy = b.clone();
                    let _ = tokio::task::spawn_blocking(move || photos.put(&copy)).await;
                    Ok(b)
                }
                None => Err(e),
            },
            Err(e) => Err(e),
        }
    }

    /// Remove a photo no job refers to any more, here and from the database.
    pub async fn remove_photo(&self, sha: &str) -> Result<(), ServiceError> {
        let photos = self.photos.clone();
        let s = sha.to_string();
        tokio::task::spawn_blocking(move || photos.remove(&s))
            .await
            .map_err(|e| ServiceError::Corrupt(format!("removing a photo panicked: {e}")))??;
        if self.blobs_in_db() {
            self.db.delete_blob(sha).await?;
        }
        Ok(())
    }
}

/// A new job id: 12 hex digits of milliseconds then 20 random ones, so ids
/// sort by submission time (the listing's cursor relies on it).
pub fn new_job_id(now: i64) -> String {
    let r: u128 = rand::random::<u128>() & ((1u128 << 80) - 1);
    format!("{:012x}{:020x}", now.max(0) as u64 & 0xffff_ffff_ffff, r)
}

pub fn is_job_id(s: &str) -> bool {
    s.len() == 32
        && s.bytes()
            .all(|b| b.is_ascii_digit() || (b'a'..=b'f').contains(&b))
}

/// The process-wide Prometheus recorder (installed once; every server instance
/// in the process shares it).
pub fn prometheus() -> PrometheusHandle {
    static HANDLE: OnceLock<PrometheusHandle> = OnceLock::new();
    HANDLE
        .get_or_init(|| {
            let builder = PrometheusBuilder::new()
                .set_buckets(&[
                    0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.5, 5.0, 10.0, 30.0, 60.0, 120.0,
                ])
                .expect("non-empty buckets");
            let recorder = builder.build_recorder();
            let handle = recorder.handle();
            if metrics::set_global_recorder(recorder).is_err() {
                tracing::warn!("a metrics recorder was installed already; /metrics will be empty");
            }
            super::exposition::describe();
            handle
        })
        .clone()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_and_times() {
        let a = new_job_id(1_700_000_000_000);
        let b = new_job_id(1_700_000_000_001);
        assert!(is_job_id(&a) && a < b);
        assert!(!is_job_id("xyz") && !is_job_id(&a.to_uppercase()));
    }
}
