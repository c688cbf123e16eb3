//! Two-view geometry shared by the relative-pose solvers, triangulation and
//! refinement.
//!
//! Convention: `E = [t]× R` for `cam2_from_cam1 = (R, t)`, so that
//! `x2ᵀ E x1 = 0` for the images `x1`, `x2` (homogeneous normalised
//! coordinates or bearing vectors) of one point.

use nalgebra::{Matrix3, Vector3};

use super::Rigid3;

/// `[v]×`, the matrix of `w ↦ v × w`.
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// `E = [t]× R` of a relative pose.
pub fn essential_from_pose(cam2_from_cam1: &Rigid3) -> Matrix3<f64> {
    skew(&cam2_from_cam1.translation) * cam2_from_cam1.rotation_matrix()
}
