//! The worker pool and the queue's housekeeping.
//!
//! Each of the configured workers is an async task that claims a job from the
//! database, runs the CPU-bound [`Localizer`](super::localizer::Localizer) on
//! tokio's blocking thread pool (`spawn_blocking`), and writes the end. A
//! panicking pipeline only fails its job. Beside the workers: a heartbeat
//! renewing the leases of the jobs whose pipeline is still running here, a
//! reaper re-queueing jobs whose lease expired (their server died, or their end
//! could not be written), and the retention cleanup.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use tokio::task::JoinHandle;

use crate::engine::deadline::Deadline;
use crate::engine::result::Stage;

use super::clock::now_ms;
use super::db::{Finish, JobRecord, JobState};
use super::localizer::{LocalizeError, LocalizeRequest};
use super::state::AppState;

/// The pipeline's deadline for one job: its time limit, or the server's interrupt.
struct JobDeadline {
    until: Instant,
    interrupt: Arc<AtomicBool>,
}

impl Deadline for JobDeadline {
    fn expired(&self) -> bool {
        self.interrupt.load(Ordering::Relaxed) || Instant::now() >= self.until
    }
}

pub fn spawn_workers(state: &AppState) -> Vec<JoinHandle<()>> {
    (0..state.settings.workers())
        .map(|i| {
            let st = state.clone();
            tokio::spawn(async move { worker_loop(st, i).await })
        })
        .collect()
}

async fn worker_loop(state: AppState, index: usize) {
    let worker_id = format!("{}/{index}", state.instance_id);
    let poll = Duration::from_millis(state.settings.jobs.poll_interval_ms.max(10));
    let lease = state.settings.jobs.lease_seconds as i64 * 1000;
    while !state.is_stopping() {
        // Only jobs this node can run: for the locations it holds loaded (see `Db::claim`).
        let held = super::cluster::held(&state);
        if held.is_empty() {
            tokio::select! {
                _ = state.work_queued.notified() => {}
                _ = tokio::time::sleep(poll) => {}
            }
            continue;
        }
        let now = now_ms();
        match state
            .db
            .claim(&worker_id, &state.instance_id, now, now + lease, &held)
            .await
        {
            Ok(Some(job)) => run_job(&state, &worker_id, job).await,
            Ok(None) => {
                tokio::select! {
                    _ = state.work_queued.notified() => {}
                    _ = tokio::time::sleep(poll) => {}
                }
            }
            Err(e) => {
                tracing::warn!(error = %e, worker = %worker_id, "claiming a job failed");
                tokio::time::sleep(poll).await;
            }
        }
    }
    tracing::debug!(worker = %worker_id, "worker stopped");
}

fn panic_message(p: Box<dyn std::any::Any + Send>) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "(no message)".into()
    }
}

fn failed(error: String, webhook: bool) -> Finish {
    Finish {
        state: JobState::Failed,
        result: None,
        outcome: None,
        error: Some(error),
        stage: None,
        webhook,
    }
}

/// Keeps a job's lease renewed while it exists (the pipeline is running).
struct LeaseHeld<'a> {
    state: &'a AppState,
    id: String,
}

impl<'a> LeaseHeld<'a> {
    fn new(state: &'a AppState, id: &str) -> Self {
        state
            .leased_jobs
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .insert(id.to_string());
        Self {
            state,
            id: id.to_string(),
        }
    }
}

impl Drop for LeaseHeld<'_> {
    fn drop(&mut self) {
        self.state
            .leased_jobs
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .remove(&self.id);
    }
}

async fn run_job(state: &AppState, worker_id: &str, job: JobRecord) {
    let lease = LeaseHeld::new(state, &job.id);
    let started = Instant::now();
    let webhook = job.callback_url.is_some();
    tracing::info!(job = %job.id, worker = %worker_id, attempt = job.attempts, "job started");
    let photo = match state.load_photo(&job.photo_sha256).await {
        Ok(p) => p,
        Err(e) => {
            let f = failed(format!("the stored photo cannot be read: {e}"), webhook);
            drop(lease);
            end_job(state, worker_id, &job, f, started).await;
            return;
        }
    };
    let request = LocalizeRequest {
        job_id: job.id.clone(),
        location: job.location.clone(),
        focal_px: job.focal_px,
        hint: job.hint.map(|h| crate::engine::pipeline::PositionHint {
            latitude_deg: h.latitude_deg,
            longitude_deg: h.longitude_deg,
            radius_m: h.radius_m,
            from_gps: false,
        }),
        media_type: job.media_type.clone(),
        width: job.width as u32,
        height: job.height as u32,
    };

    // Progress: stages reported from the blocking thread, written here.
    let (tx, mut rx) = tokio::sync::mpsc::unbounded_channel::<Stage>();
    let progress_task = {
        let db = state.db.clone();
        let (id, wid) = (job.id.clone(), worker_id.to_string());
        tokio::spawn(async move {
            while let Some(stage) = rx.recv().await {
                if let Err(e) = db.set_stage(&id, &wid, stage.as_str()).await {
                    tracing::warn!(job = %id, error = %e, "recording progress failed");
                }
            }
        })
    };

    let localizer = state.localizer.clone();
    let interrupt = state.interrupt.clone();
    let until = Instant::now() + Duration::from_secs(state.settings.jobs.timeout_seconds);
    let outcome = tokio::task::spawn_blocking(move || {
        let deadline = JobDeadline { until, interrupt };
        let progress = move |s: Stage| {
            let _ = tx.send(s);
        };
        localizer.localize(&photo, &request, &progress, &deadline)
    })
    .await;
    let _ = progress_task.await;

    let mut accepted = None;
    let finish = match outcome {
        Ok(Ok(result)) => {
            let json = serde_json::to_string(&result).expect("result serialises");
            for st in Stage::ALL {
                let ms = result.timings_ms.of(st);
                if ms > 0 {
                    metrics::histogram!("gail_stage_seconds", "stage" => st.as_str())
                        .record(ms as f64 / 1000.0);
                }
            }
            let finish = Finish {
                state: JobState::Done,
                outcome: Some(result.status.as_str().to_string()),
                stage: result.stage.map(|s| s.as_str().to_string()),
                result: Some(json),
                error: None,
                webhook,
            };
            if result.is_accepted() {
                accepted = Some(result);
            }
            finish
        }
        Ok(Err(LocalizeError::Interrupted)) if state.interrupt.load(Ordering::SeqCst) => {
            drop(lease);
            match state.db.requeue(&job.id, worker_id, job.attempts).await {
                Ok(true) => tracing::info!(job = %job.id, "job interrupted by shutdown; re-queued"),
                Ok(false) => tracing::warn!(job = %job.id, "job interrupted by shutdown; claim was lost"),
                Err(e) => tracing::warn!(job = %job.id, error = %e, "re-queueing failed; the lease will"),
            }
            return;
        }
        // The location went between the claim and the run (removed, or being replaced
        // by a new version): not this job's fault. It goes back to the queue, for a node
        // that holds the location.
        Ok(Err(LocalizeError::UnknownLocation(name))) => {
            drop(lease);
            match state.db.requeue(&job.id, worker_id, job.attempts).await {
                Ok(_) => tracing::info!(job = %job.id, location = %name,
                    "the location is not loaded here any more; job re-queued"),
                Err(e) => tracing::warn!(job = %job.id, error = %e, "re-queueing failed; the lease will"),
            }
            // Not at once: this node's view of what it holds catches up first.
            tokio::time::sleep(Duration::from_millis(
                state.settings.jobs.poll_interval_ms.max(10),
            ))
            .await;
            state.work_queued.notify_one();
            return;
        }
        Ok(Err(LocalizeError::Interrupted)) => failed(
            format!("time limit of {} s exceeded", state.settings.jobs.timeout_seconds),
            webhook,
        ),
        Ok(Err(e)) => failed(e.to_string(), webhook),
        Err(e) if e.is_panic() => {
            let msg = panic_message(e.into_panic());
            tracing::error!(job = %job.id, panic = %msg, "the pipeline panicked");
            failed(format!("internal error: the pipeline panicked: {msg}"), webhook)
        }
        Err(e) => failed(format!("internal error: {e}"), webhook),
    };
    drop(lease);
    let written = end_job(state, worker_id, &job, finish, started).await;
    // Self-training (`jobs.auto_promote`): only once the result is stored, so that
    // whatever happens to the promotion, the job keeps its result.
    if written && let Some(result) = accepted {
        super::promotion::auto_promote(state, &job, &result).await;
    }
}

/// Write a job's end. The pipeline is over, so its lease is no longer renewed: the
/// write is retried until the lease has run out, and a job whose end could not be
/// written by then is left to the reaper, which re-queues it (it is run again rather
/// than left `running` for good). True when this worker's end was written.
async fn end_job(state: &AppState, worker_id: &str, job: &JobRecord, f: Finish, started: Instant) -> bool {
    let outcome = f.outcome.clone().unwrap_or_else(|| f.state.as_str().to_string());
    let stage = f.stage.clone().unwrap_or_else(|| "none".into());
    let give_up = Instant::now() + Duration::from_secs(state.settings.jobs.lease_seconds);
    let mut delay = Duration::from_millis(100);
    let mut attempt = 0u32;
    let written = loop {
        match state
            .db
            .finish(&job.id, worker_id, job.attempts, now_ms(), &f)
            .await
        {
            Ok(true) => {
                metrics::counter!("gail_jobs_total", "outcome" => outcome.clone(), "stage" => stage.clone())
                    .increment(1);
                metrics::histogram!("gail_job_seconds").record(started.elapsed().as_secs_f64());
                tracing::info!(job = %job.id, outcome = %outcome, stage = %stage,
                    ms = started.elapsed().as_millis() as u64, "job ended");
                break true;
            }
            Ok(false) => {
                tracing::warn!(job = %job.id, "job ended but its claim was lost (cancelled or re-queued)");
                break false;
            }
            Err(e) if Instant::now() + delay >= give_up => {
                metrics::counter!("gail_job_end_write_failures_total").increment(1);
                tracing::error!(job = %job.id, error = %e, attempt,
                    "writing the job's end failed until its lease ran out: the job goes back to the queue");
                break false;
            }
            Err(e) => {
                tracing::warn!(job = %job.id, error = %e, attempt, "writing the job's end failed; retrying");
                tokio::time::sleep(delay).await;
                delay = (delay * 2).min(Duration::from_secs(2));
                attempt += 1;
            }
        }
    };
    state.job_ended.notify_waiters();
    written
}

/// Renew this instance's leases, re-queue jobs of dead servers, delete old jobs.
pub fn spawn_housekeeping(state: &AppState) -> Vec<JoinHandle<()>> {
    let lease = Duration::from_secs(state.settings.jobs.lease_seconds);
    let mut tasks = Vec::new();
    {
        let st = state.clone();
        tasks.push(tokio::spawn(async move {
            let mut tick = tokio::time::interval(lease / 3);
            loop {
                tick.tick().await;
                let until = now_ms() + lease.as_millis() as i64;
                let ids: Vec<String> = st
                    .leased_jobs
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .iter()
                    .cloned()
                    .collect();
                for id in ids {
                    if let Err(e) = st.db.renew_lease(&id, &st.instance_id, until).await {
                        tracing::warn!(job = %id, error = %e, "renewing a lease failed");
                    }
                }
            }
        }));
    }
    {
        let st = state.clone();
        tasks.push(tokio::spawn(async move {
            let mut tick = tokio::time::interval(lease / 2);
            tick.tick().await;
            loop {
                tick.tick().await;
                recover(&st, false).await;
            }
        }));
    }
    {
        let st = state.clone();
        tasks.push(tokio::spawn(async move {
            let every = Duration::from_secs(st.settings.jobs.cleanup_interval_seconds.max(1));
            let mut tick = tokio::time::interval(every);
            loop {
                tick.tick().await;
                cleanup(&st).await;
            }
        }));
    }
    tasks
}

/// Re-queue jobs left running by a dead server: every running job (`all`, used at start
/// with SQLite, whose database belongs to one server) or those whose lease expired.
pub async fn recover(state: &AppState, all: bool) {
    let now = now_ms();
    let cutoff = if all { None } else { Some(now) };
    match state
        .db
        .recover_orphans(cutoff, state.settings.jobs.max_attempts as i64, now)
        .await
    {
        Ok((0, 0)) => {}
        Ok((requeued, failed)) => {
            tracing::warn!(
                requeued,
                failed,
                "recovered jobs left running by a stopped server"
            );
            if requeued > 0 {
                for _ in 0..requeued.min(64) {
                    state.work_queued.notify_one();
                }
            }
        }
        Err(e) => tracing::warn!(error = %e, "recovering orphaned jobs failed"),
    }
}

/// Delete jobs finished before the retention period, and their photos when unused.
pub async fn cleanup(state: &AppState) {
    let before = now_ms() - state.settings.jobs.retention_hours as i64 * 3_600_000;
    // A photo whose last job was just deleted may be being submitted again right now
    // (stored, not yet admitted): `put` made it young, and young photos stay.
    let spare_after = std::time::SystemTime::now() - Duration::from_millis(UNREFERENCED_MIN_AGE_MS as u64);
    match state.db.cleanup(before).await {
        Ok((0, _)) => {}
        Ok((deleted, orphans)) => {
            let photos = state.photos.clone();
            let removed: Vec<String> = tokio::task::spawn_blocking(move || {
                let mut removed = Vec::new();
                for sha in orphans {
                    match photos.remove_if_untouched_since(&sha, spare_after) {
                        Ok(true) => removed.push(sha),
                        Ok(false) => {}
                        Err(e) => tracing::warn!(error = %e, "removing an old photo failed"),
                    }
                }
                removed
            })
            .await
            .unwrap_or_default();
            let n = removed.len();
            // The cluster's copy of each photo removed here goes with it.
            if state.blobs_in_db() {
                for sha in &removed {
                    if let Err(e) = state.db.delete_blob(sha).await {
                        tracing::warn!(error = %e, "removing an old photo's blob failed");
                    }
                }
            }
            tracing::info!(deleted, photos = n, "retention cleanup");
        }
        Err(e) => tracing::warn!(error = %e, "retention cleanup failed"),
    }
    sweep_unreferenced_photos(state, before).await;
}

/// Photos no job refers to: a submission refused by the atomic admission
/// check after its photo was stored, or a crash between the two. Only files
/// older than the retention and at least an hour old are candidates, so a
/// photo stored for a submission being admitted right now is never one (a
/// re-submitted photo is made young again by `PhotoStore::put`).
/// Photos touched (stored or submitted again) within this long are never removed.
const UNREFERENCED_MIN_AGE_MS: i64 = 3_600_000;

async fn sweep_unreferenced_photos(state: &AppState, before_ms: i64) {
    let cutoff_ms = before_ms.min(now_ms() - UNREFERENCED_MIN_AGE_MS).max(0);
    let cutoff = std::time::UNIX_EPOCH + Duration::from_millis(cutoff_ms as u64);
    let photos = state.photos.clone();
    let candidates = match tokio::task::spawn_blocking(move || photos.stored_before(cutoff)).await {
        Ok(Ok(c)) => c,
        Ok(Err(e)) => return tracing::warn!(error = %e, "listing stored photos failed"),
        Err(e) => return tracing::warn!(error = %e, "listing stored photos failed"),
    };
    let mut removed = 0usize;
    for sha in candidates {
        match state.db.photo_referenced(&sha).await {
            Ok(true) => {}
            Ok(false) => {
                let photos = state.photos.clone();
                let r =
                    tokio::task::spawn_blocking(move || photos.remove_if_untouched_since(&sha, cutoff)).await;
                match r {
                    Ok(Ok(true)) => removed += 1,
                    Ok(Ok(false)) => {}
                    Ok(Err(e)) => tracing::warn!(error = %e, "removing an unreferenced photo failed"),
                    Err(e) => tracing::warn!(error = %e, "removing an unreferenced photo failed"),
                }
            }
            Err(e) => return tracing::warn!(error = %e, "photo sweep stopped"),
        }
    }
    // In a cluster, blobs too: photos stored by any node, and files of location versions
    // the catalog no longer names.
    if state.blobs_in_db() {
        match state.db.unreferenced_blobs(cutoff_ms).await {
            Ok(shas) => {
                for sha in shas {
                    match state.db.delete_blob(&sha).await {
                        Ok(()) => removed += 1,
                        Err(e) => tracing::warn!(error = %e, "removing an unreferenced blob failed"),
                    }
                }
            }
            Err(e) => tracing::warn!(error = %e, "listing unreferenced blobs failed"),
        }
    }
    if removed > 0 {
        tracing::info!(photos = removed, "removed photos no job refers to");
    }
}
