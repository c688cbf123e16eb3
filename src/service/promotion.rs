//! Promotion, the paper's self-training: an accepted photo joins its location's
//! support set, by an admin (`POST /v1/localizations/{id}/promote`) or, under
//! `jobs.auto_promote`, by the worker that finished its job when its `quality`
//! passes the stricter thresholds of [`auto_promote_verdict`].
//!
//! Both go through [`promote_job`]: one change to the location at a time on this
//! node (`AppState::location_admin`) and, in a cluster, across the nodes (a
//! PostgreSQL advisory lock per location, `Db::lock_location`); under both, the job
//! is read again (promoted meanwhile?) and this node must hold the catalog's current
//! version of the location — a promotion appends one photo to the folder this node
//! holds and publishes the result as the next version, so appending to an older one
//! would drop what another node promoted. A node whose copy is behind waits for its
//! sync to catch up, for a while.

use std::sync::Arc;
use std::time::{Duration, Instant};

use crate::engine::cmp::not_at_most;
use crate::engine::result::{FocalSource, LocalizationResult};

use super::clock::now_ms;
use super::config::JobSettings;
use super::db::JobRecord;
use super::localizer::LocationInfo;
use super::problem::Problem;
use super::state::AppState;

/// How long a promotion waits for another node's promotion of the same location, and
/// for this node's copy to reach the catalog's version.
const LOCK_WAIT: Duration = Duration::from_secs(30);

/// Why an accepted result is not promoted automatically (`Err`, in words), or `Ok`
/// when it passes every `jobs.auto_promote_*` threshold.
pub fn auto_promote_verdict(jobs: &JobSettings, result: &LocalizationResult) -> Result<(), String> {
    if !result.is_accepted() {
        return Err("not accepted".into());
    }
    let camera = result.camera.as_ref().ok_or("no camera")?;
    let quality = result.quality.as_ref().ok_or("the result states no quality")?;
    let validation = result
        .validation
        .as_ref()
        .ok_or("the result has no validation figures")?;
    if !validation.passed {
        return Err("the validation did not pass".into());
    }
    if camera.focal_source == Some(FocalSource::Reconstruction) {
        return Err("the focal length is the local reconstruction's, not checked by the validation".into());
    }
    if quality.inliers < jobs.auto_promote_min_inliers {
        return Err(format!(
            "{} inliers < {}",
            quality.inliers, jobs.auto_promote_min_inliers
        ));
    }
    let rms = quality.inlier_rms_px;
    if not_at_most(rms, jobs.auto_promote_max_inlier_rms_px) {
        return Err(format!(
            "inlier RMS {rms:.3} px > {} px",
            jobs.auto_promote_max_inlier_rms_px
        ));
    }
    let keep = 1.0 - jobs.auto_promote_min_validation_margin;
    for (name, value, max) in [
        ("E_XOR", validation.e_xor, quality.max_e_xor),
        ("E_SSD", validation.e_ssd, quality.max_e_ssd),
    ] {
        if not_at_most(value, keep * max) {
            return Err(format!(
                "{name} {value:.4} is above {keep:.2} of its threshold {max} (margin {:.2} < {})",
                1.0 - value / max,
                jobs.auto_promote_min_validation_margin
            ));
        }
    }
    let rot = quality.rotation_accuracy_deg;
    if not_at_most(rot, jobs.auto_promote_max_rotation_accuracy_deg) {
        return Err(format!(
            "rotation accuracy {rot:.3}° > {}°",
            jobs.auto_promote_max_rotation_accuracy_deg
        ));
    }
    if jobs.auto_promote_max_position_accuracy_m > 0.0
        && let Some(m) = quality.position_accuracy_m
        && not_at_most(m, jobs.auto_promote_max_position_accuracy_m)
    {
        return Err(format!(
            "position accuracy {m:.3} m > {} m",
            jobs.auto_promote_max_position_accuracy_m
        ));
    }
    if let Some(pct) = quality.focal_accuracy_pct
        && not_at_most(pct, jobs.auto_promote_max_focal_accuracy_pct)
    {
        return Err(format!(
            "focal length accuracy {pct:.2} % > {} %",
            jobs.auto_promote_max_focal_accuracy_pct
        ));
    }
    Ok(())
}

/// Promote the accepted job `job` (its `result`): the photo joins the support set of the
/// result's location, the job is marked promoted, and the location's new version is
/// published to the catalog (every other node holding it loads it). The refusals are
/// problems: 409 `already-promoted` (this job, or the same photo), 503
/// `location-busy` (another promotion of the location, or this node's copy behind the
/// catalog, for longer than the wait), and the localizer's own.
pub async fn promote_job(
    state: &AppState,
    job: &JobRecord,
    result: &LocalizationResult,
) -> Result<LocationInfo, Problem> {
    let location = result
        .location
        .clone()
        .ok_or_else(|| Problem::conflict("conflict", "the result names no location"))?;
    let until = Instant::now() + LOCK_WAIT;
    loop {
        // The cluster's lock first, then this node's: waiting for another node's
        // promotion leaves this node's sync free to load what that one publishes.
        let wait = until.saturating_duration_since(Instant::now());
        let lock = state
            .db
            .lock_location(&location, wait)
            .await?
            .ok_or_else(|| busy(state, format!("another node is changing location {location:?}")))?;
        // The outcome under both locks; `None` while this node's copy is behind.
        let outcome = {
            // Not while a location folder is being installed, replaced or synced on
            // this node: the photo goes into the folder its location was loaded from.
            let _one_at_a_time = state.location_admin.lock().await;
            // This node must hold the catalog's version: another node's promotion (or
            // reload) reaches this node's copy through its sync, which may be on its way.
            match state.db.catalog_version(&location).await {
                Err(e) => Some(Err(e.into())),
                Ok(catalog) if catalog.is_none() || catalog == state.cluster.version_of(&location) => {
                    Some(promote_locked(state, job, result).await)
                }
                Ok(_) => None,
            }
        };
        // This node's lock is free again (dropped above), then the cluster's.
        lock.release().await;
        if let Some(outcome) = outcome {
            return outcome;
        }
        if Instant::now() >= until {
            return Err(busy(
                state,
                format!("this node's copy of location {location:?} is behind the catalog; try again soon"),
            ));
        }
        state.cluster.changed.notify_one();
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
}

fn busy(state: &AppState, detail: String) -> Problem {
    Problem::unavailable("location-busy", detail).retry_after(state.settings.jobs.retry_after_seconds)
}

/// Under both locks, at the catalog's version.
async fn promote_locked(
    state: &AppState,
    job: &JobRecord,
    result: &LocalizationResult,
) -> Result<LocationInfo, Problem> {
    // Promoted meanwhile (by an admin, or by another node)?
    let fresh = state
        .db
        .job(&job.id)
        .await?
        .ok_or_else(|| Problem::not_found("no such job"))?;
    if fresh.promoted_at.is_some() {
        return Err(Problem::conflict(
            "already-promoted",
            "this photo was promoted already",
        ));
    }
    let photo = state.load_photo(&job.photo_sha256).await?;
    // The service's registry of folders: the localizer writes the photo into this one.
    let folder_of = |name: &str| {
        state
            .location_dirs
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .get(name)
            .cloned()
    };
    let dir = folder_of(result.location.as_deref().unwrap_or_default());
    let slot = Arc::clone(&state.decode_slot)
        .acquire_owned()
        .await
        .map_err(Problem::internal)?;
    let st = state.clone();
    let r = result.clone();
    let folder = dir.clone();
    let info = tokio::task::spawn_blocking(move || -> Result<_, Problem> {
        let _slot = slot;
        st.localizer
            .promote(folder.as_deref(), &photo, &r)
            .map_err(Problem::from)
    })
    .await
    .map_err(Problem::internal)??;
    state.db.mark_promoted(&job.id, now_ms()).await?;
    tracing::info!(job = %job.id, location = %info.name, photos = info.photos, "photo promoted to the support set");
    // The location's folder changed: a new version for the catalog, which every other
    // node holding it loads and swaps in.
    if let Some(dir) = dir {
        super::cluster::publish(state, &info, &dir).await?;
    }
    Ok(info)
}

/// The worker's hook, after an accepted job's end was written: promote it when
/// `jobs.auto_promote` is on and its quality passes. Never fails the job (it is done
/// already): a refusal or failure is logged and counted
/// (`gail_auto_promotions_total{outcome}`: `promoted`, `below-thresholds`,
/// `already-promoted`, `failed`).
pub async fn auto_promote(state: &AppState, job: &JobRecord, result: &LocalizationResult) {
    if !state.settings.jobs.auto_promote || !result.is_accepted() {
        return;
    }
    let count = |outcome: &'static str| {
        metrics::counter!("gail_auto_promotions_total", "outcome" => outcome).increment(1)
    };
    if let Err(why) = auto_promote_verdict(&state.settings.jobs, result) {
        count("below-thresholds");
        tracing::info!(job = %job.id, location = ?result.location, reason = %why, "not promoted automatically");
        return;
    }
    match promote_job(state, job, result).await {
        Ok(info) => {
            count("promoted");
            tracing::info!(job = %job.id, location = %info.name, "promoted automatically");
        }
        Err(p) if p.code == "already-promoted" => {
            count("already-promoted");
            tracing::info!(job = %job.id, location = ?result.location, reason = %p.detail, "not promoted automatically");
        }
        Err(p) => {
            count("failed");
            tracing::warn!(job = %job.id, location = ?result.location, code = p.code, error = %p.detail,
                "automatic promotion failed; the job keeps its result");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::result::{CameraResult, PoseJson, Quality, Status, Timings, ValidationResult};
    use crate::service::config::Settings;

    fn result(quality: Option<Quality>) -> LocalizationResult {
        LocalizationResult {
            status: Status::Accepted,
            location: Some("plaza".into()),
            stage: None,
            reason: None,
            code: None,
            units: None,
            frame: None,
            camera: Some(CameraResult {
                width: 640,
                height: 480,
                focal_px: 500.0,
                principal_point: [320.0, 240.0],
                cam_from_world: PoseJson {
                    rotation_wxyz: [1.0, 0.0, 0.0, 0.0],
                    translation: [0.0, 0.0, 5.0],
                },
                position: [0.0, 0.0, -5.0],
                focal_source: Some(FocalSource::Calibration),
                intrinsics: None,
            }),
            validation: Some(ValidationResult {
                e_xor: 0.03,
                e_ssd: 0.01,
                passed: true,
            }),
            quality,
            timings_ms: Timings::default(),
            geopose: None,
        }
    }

    fn good() -> Quality {
        Quality {
            position_accuracy: 0.02,
            position_accuracy_m: Some(0.02),
            rotation_accuracy_deg: 0.1,
            focal_accuracy_pct: Some(0.4),
            inliers: 900,
            correspondences: 1100,
            inlier_rms_px: 0.7,
            max_e_xor: 0.15,
            max_e_ssd: 0.05,
        }
    }

    #[test]
    fn every_threshold_is_applied() {
        let jobs = Settings::from_toml("[jobs]\nauto_promote_max_position_accuracy_m = 0.05")
            .unwrap()
            .jobs;
        assert_eq!(auto_promote_verdict(&jobs, &result(Some(good()))), Ok(()));
        let refused = |q: Quality| auto_promote_verdict(&jobs, &result(Some(q))).unwrap_err();
        assert!(
            refused(Quality {
                inliers: 10,
                ..good()
            })
            .contains("inliers")
        );
        assert!(
            refused(Quality {
                inlier_rms_px: 9.0,
                ..good()
            })
            .contains("RMS")
        );
        assert!(
            refused(Quality {
                inlier_rms_px: f64::NAN,
                ..good()
            })
            .contains("RMS")
        );
        assert!(
            refused(Quality {
                max_e_xor: 0.05,
                ..good()
            })
            .contains("E_XOR")
        );
        assert!(
            refused(Quality {
                max_e_ssd: 0.015,
                ..good()
            })
            .contains("E_SSD")
        );
        assert!(
            refused(Quality {
                rotation_accuracy_deg: 2.0,
                ..good()
            })
            .contains("rotation")
        );
        assert!(
            refused(Quality {
                position_accuracy_m: Some(0.2),
                ..good()
            })
            .contains("position")
        );
        assert!(
            refused(Quality {
                focal_accuracy_pct: Some(8.0),
                ..good()
            })
            .contains("focal")
        );
        // Unknown metres (SfM units) and a given focal length: judged by the rest.
        let sfm = Quality {
            position_accuracy_m: None,
            focal_accuracy_pct: None,
            ..good()
        };
        assert_eq!(auto_promote_verdict(&jobs, &result(Some(sfm))), Ok(()));
        // No quality, a focal length the validation did not check, a rejection.
        assert!(auto_promote_verdict(&jobs, &result(None)).is_err());
        let mut r = result(Some(good()));
        r.camera.as_mut().unwrap().focal_source = Some(FocalSource::Reconstruction);
        assert!(
            auto_promote_verdict(&jobs, &r)
                .unwrap_err()
                .contains("reconstruction")
        );
        let mut r = result(Some(good()));
        r.status = Status::Rejected;
        assert!(auto_promote_verdict(&jobs, &r).is_err());
        // The position limit is off by default.
        let defaults = Settings::from_toml("").unwrap().jobs;
        assert!(!defaults.auto_promote);
        let far = Quality {
            position_accuracy_m: Some(50.0),
            ..good()
        };
        assert_eq!(auto_promote_verdict(&defaults, &result(Some(far))), Ok(()));
    }

    #[test]
    fn thresholds_out_of_range_are_refused() {
        for bad in [
            "auto_promote_min_validation_margin = 1.0",
            "auto_promote_min_validation_margin = -0.1",
            "auto_promote_max_inlier_rms_px = -1.0",
            "auto_promote_max_rotation_accuracy_deg = nan",
        ] {
            let e = Settings::from_toml(&format!("[jobs]\n{bad}")).unwrap_err();
            assert!(e.to_string().contains("auto_promote"), "{bad}: {e}");
        }
    }
}
