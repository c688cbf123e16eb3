//! Minimal and linear solvers (pure functions on geometry).
//!
//! Relative pose and structure: `five_point`, `eight_point` (and seven-point),
//! `essential` (decomposition), `triangulation`, `similarity` (Umeyama).
//!
//! Absolute pose, on 2D–3D correspondences:
//!
//! Conventions (see `geometry`): poses are `cam_from_world`, the camera looks
//! down +z, pixels have (0, 0) at the top-left corner. Solvers that take
//! "centred" image points want pixels minus the principal point (x right,
//! y down); those that take bearings want directions in the camera frame.
//!
//! - [`p3p`]: known intrinsics, three bearings, up to four poses (Lambda
//!   Twist-style: a degenerate conic factored into two planes).
//! - [`p4pf`]: unknown focal length, four points, principal point known.
//! - [`dlt`]: normalised direct linear transform from six or more points,
//!   decomposed into `K`, `R`, `t`.
//! - [`tsai`]: Tsai's calibration (radial alignment constraint, then focal
//!   and depth), the paper's calibration step; its non-linear refinement is
//!   the optimiser's, run by the estimator.

pub mod dlt;
pub mod eight_point;
pub mod essential;
pub mod five_point;
pub mod p3p;
pub mod p4pf;
pub mod poly;
pub mod similarity;
mod sturm;
#[cfg(test)]
pub(crate) mod test_support;
pub mod triangulation;
pub mod tsai;

use nalgebra::{Matrix3, Point3, Rotation3, UnitQuaternion, Vector3};

use super::geometry::Rigid3;

pub use dlt::{DltCamera, dlt};
pub use p3p::{p3p, p3p_fixed};
pub use p4pf::p4pf;
pub use tsai::tsai_linear;

/// A camera pose with a focal length in pixels (square pixels, zero skew,
/// principal point known elsewhere): the paper's 7-parameter camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoseFocal {
    pub cam_from_world: Rigid3,
    pub focal: f64,
}

/// Why an absolute-pose solver gave no answer.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PoseError {
    #[error("{have} correspondences, but {need} are needed")]
    TooFewPoints { have: usize, need: usize },
    #[error("{pixels} image points but {points} world points")]
    LengthMismatch { pixels: usize, points: usize },
    #[error("the world points are (nearly) collinear")]
    CollinearPoints,
    #[error("the world points are (nearly) coplanar, which this method cannot use")]
    CoplanarPoints,
    #[error("the linear system is degenerate (condition {condition:.3e})")]
    Degenerate { condition: f64 },
    #[error("the solution puts {behind} of {total} points behind the camera")]
    Cheirality { behind: usize, total: usize },
    #[error("the estimated focal length {focal} is not positive and finite")]
    BadFocal { focal: f64 },
    #[error("a non-finite value in the input or the solution")]
    NonFinite,
    #[error("lens distortion is not supported here; undistort the points first")]
    DistortionNotSupported,
}

/// Check lengths and finiteness of a correspondence set.
pub(crate) fn check_input<P>(pixels: &[P], points: &[Point3<f64>], need: usize) -> Result<(), PoseError> {
    if pixels.len() != points.len() {
        return Err(PoseError::LengthMismatch {
            pixels: pixels.len(),
            points: points.len(),
        });
    }
    if points.len() < need {
        return Err(PoseError::TooFewPoints {
            have: points.len(),
            need,
        });
    }
    if points.iter().any(|p| !p.coords.iter().all(|v| v.is_finite())) {
        return Err(PoseError::NonFinite);
    }
    Ok(())
}

/// Shape of a point cloud: centroid, RMS radius and the singular values of
/// the centred points (descending) divided by that radius. `s[1] ≈ 0` means
/// collinear, `s[2] ≈ 0` coplanar.
pub(crate) fn point_cloud_shape<'a>(
    points: impl Iterator<Item = &'a Point3<f64>> + Clone,
) -> (Vector3<f64>, f64, [f64; 3]) {
    let mut n = 0.0f64;
    let mut mean = Vector3::zeros();
    for p in points.clone() {
        mean += p.coords;
        n += 1.0;
    }
    mean /= n.max(1.0);
    let mut cov = Matrix3::zeros();
    for p in points {
        let d = p.coords - mean;
        cov += d * d.transpose();
    }
    cov /= n.max(1.0);
    let rms = cov.trace().sqrt();
    let mut ev: Vec<f64> = cov
        .symmetric_eigenvalues()
        .iter()
        .map(|v| v.max(0.0).sqrt())
        .collect();
    ev.sort_by(|a, b| b.total_cmp(a));
    let r = if rms > 0.0 { rms } else { 1.0 };
    (mean, rms, [ev[0] / r, ev[1] / r, ev[2] / r])
}

/// The unit quaternion of a (nearly) orthonormal matrix, normalised: nalgebra's
/// conversion assumes an exact rotation and would otherwise return a
/// quaternion of non-unit norm, which then acts as a scaled rotation.
pub fn quaternion_from_matrix(r: &Matrix3<f64>) -> UnitQuaternion<f64> {
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*r));
    UnitQuaternion::from_quaternion(*q.quaternion())
}
