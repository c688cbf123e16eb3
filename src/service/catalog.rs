//! The [`Localizer`] `gail serve` runs with until the pipeline (issue 7) exists:
//! it reads each location's `location.json` and lists it, and says plainly
//! that it cannot localize. Nothing here pretends to compute a camera.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::RwLock;

use crate::engine::deadline::Deadline;
use crate::engine::result::{LocalizationResult, Stage};
use crate::io::location::read_location_file;

use super::localizer::{LocalizeError, LocalizeRequest, Localizer, LocationInfo};

const NO_PIPELINE: &str = "this build has no localization pipeline yet (issue 7)";

#[derive(Debug, Default)]
pub struct CatalogOnly {
    locations: RwLock<BTreeMap<String, (PathBuf, LocationInfo)>>,
}

impl CatalogOnly {
    pub fn new() -> Self {
        Self::default()
    }
}

impl Localizer for CatalogOnly {
    fn can_localize(&self) -> bool {
        false
    }

    fn locations(&self) -> Vec<LocationInfo> {
        let map = self.locations.read().unwrap_or_else(|e| e.into_inner());
        map.values().map(|(_, info)| info.clone()).collect()
    }

    fn localize(
        &self,
        _photo: &[u8],
        _request: &LocalizeRequest,
        _progress: &dyn Fn(Stage),
        _deadline: &dyn Deadline,
    ) -> Result<LocalizationResult, LocalizeError> {
        Err(LocalizeError::Unavailable(NO_PIPELINE.into()))
    }

    fn overlay(&self, _photo: &[u8], _result: &LocalizationResult) -> Result<Vec<u8>, LocalizeError> {
        Err(LocalizeError::Unavailable(NO_PIPELINE.into()))
    }

    fn load_location(&self, dir: &Path) -> Result<LocationInfo, LocalizeError> {
        let meta = read_location_file(dir)?;
        let info = LocationInfo {
            name: meta.name.clone(),
            units: meta.units.clone(),
            photos: meta.photos.len(),
            triangles: None,
            ready: false,
            geo_referenced: meta.geo.is_some(),
        };
        let mut map = self.locations.write().unwrap_or_else(|e| e.into_inner());
        map.insert(meta.name, (dir.to_path_buf(), info.clone()));
        Ok(info)
    }

    fn remove_location(&self, name: &str) -> Result<(), LocalizeError> {
        let mut map = self.locations.write().unwrap_or_else(|e| e.into_inner());
        map.remove(name)
            .map(|_| ())
            .ok_or_else(|| LocalizeError::UnknownLocation(name.into()))
    }

    fn promote(&self, _photo: &[u8], _result: &LocalizationResult) -> Result<LocationInfo, LocalizeError> {
        Err(LocalizeError::Unavailable(NO_PIPELINE.into()))
    }
}
