//! The stand-in pipeline of the service benchmarks (`bench_service`, `bench_cluster`):
//! a fixed cost, then a rejection, so that the API, queue and database are measured
//! apart from the pipeline (the shipped binary has no such fake).

use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use gail::engine::deadline::Deadline;
use gail::engine::result::{LocalizationResult, Stage};
use gail::service::{LocalizeError, LocalizeRequest, Localizer, LocationInfo};

/// A stand-in pipeline: waits `work` (honouring the deadline), then rejects.
pub struct Fixed {
    pub work: Duration,
    pub calls: AtomicUsize,
}

impl Localizer for Fixed {
    fn can_localize(&self) -> bool {
        true
    }
    fn locations(&self) -> Vec<LocationInfo> {
        vec![LocationInfo {
            name: "bench".into(),
            units: "m".into(),
            photos: 0,
            triangles: None,
            ready: true,
            geo_referenced: false,
        }]
    }
    fn localize(
        &self,
        _photo: &[u8],
        request: &LocalizeRequest,
        _progress: &dyn Fn(Stage),
        deadline: &dyn Deadline,
    ) -> Result<LocalizationResult, LocalizeError> {
        self.calls.fetch_add(1, Ordering::Relaxed);
        let until = Instant::now() + self.work;
        while Instant::now() < until {
            if deadline.expired() {
                return Err(LocalizeError::Interrupted);
            }
            std::thread::sleep(Duration::from_millis(1).min(self.work));
        }
        Ok(LocalizationResult::rejected(
            request.location.clone(),
            gail::engine::result::RejectionCode::NoSimilarPhoto,
            "bench stand-in",
        ))
    }
    fn overlay(&self, _: &[u8], _: &LocalizationResult) -> Result<Vec<u8>, LocalizeError> {
        Err(LocalizeError::Unavailable("bench".into()))
    }
    fn load_location(&self, _: &std::path::Path) -> Result<LocationInfo, LocalizeError> {
        Err(LocalizeError::Unavailable("bench".into()))
    }
    fn remove_location(&self, _: &str) -> Result<(), LocalizeError> {
        Err(LocalizeError::Unavailable("bench".into()))
    }
    fn promote(
        &self,
        _: Option<&std::path::Path>,
        _: &[u8],
        _: &LocalizationResult,
    ) -> Result<LocationInfo, LocalizeError> {
        Err(LocalizeError::Unavailable("bench".into()))
    }
}
