//! A photo's name and its calibration: what the calibration readers and
//! writers (`colmap`, `bundler`) and `import` exchange. A leaf, so that the
//! formats need not import the importer that uses them.

use crate::engine::geometry::Camera;

/// A photo's name and its calibration, as the readers and writers exchange them.
#[derive(Clone, Debug, PartialEq)]
pub struct CalibratedPhoto {
    /// Path of the photo relative to an image folder, forward slashes.
    pub name: String,
    pub camera: Camera,
}
