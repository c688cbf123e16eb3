//! Tsai's camera calibration (Tsai 1987, non-coplanar case) as the paper
//! uses it: principal point at the image centre, square pixels, no
//! distortion; unknown `f`, `R`, `t`.
//!
//! 1. The radial alignment constraint: a centred image point is parallel to
//!    the camera-frame point's `(x, y)`, so `v·(r1·X + tx) = u·(r2·X + ty)`,
//!    linear in `(r1, tx, r2, ty)`. Tsai divides by `ty`; we solve it
//!    homogeneously (the null vector of the n×8 system), which is the same
//!    constraint without the singularity at `ty = 0`. Seven or more
//!    non-coplanar points fix `r1`, `r2` (made orthonormal), `tx`, `ty` up to a
//!    common sign; `r3 = r1 × r2`.
//! 2. `f` and `tz` from `u·(r3·X + tz) = f·(r1·X + tx)` (and the same in `v`) by
//!    least squares; a negative `f` selects the other sign of step 1.
//!
//! Tsai's third step, Levenberg–Marquardt on the reprojection error over `R`,
//! `t`, `f`, is not here: the solvers stay below the optimiser. The estimator
//! (`estimators::absolute_pose::TsaiEstimator`) runs `optim`'s
//! `refine_absolute_pose` on each sample's linear estimate and on the inliers.

use nalgebra::{Matrix2, Matrix3, Point3, SMatrix, Vector2, Vector3};

use super::dlt::{MIN_NONLINEARITY, MIN_NONPLANARITY};
use super::{PoseError, PoseFocal, check_input, point_cloud_shape};
use crate::engine::cmp::not_above;
use crate::engine::geometry::Rigid3;

/// The fewest correspondences [`tsai_linear`] solves from (its linear
/// system, the radial alignment constraint, has 7 unknowns).
pub const TSAI_MIN_POINTS: usize = 7;

/// Steps 1–2 on image points centred on the principal point (pixels):
/// the pose and focal length in pixels.
pub fn tsai_linear(centred: &[Vector2<f64>], points: &[Point3<f64>]) -> Result<PoseFocal, PoseError> {
    check_input(centred, points, TSAI_MIN_POINTS)?;
    if centred.iter().any(|p| !p.x.is_finite() || !p.y.is_finite()) {
        return Err(PoseError::NonFinite);
    }
    let (mean, rms, shape) = point_cloud_shape(points.iter());
    if shape[1] < MIN_NONLINEARITY || not_above(rms, 0.0) {
        return Err(PoseError::CollinearPoints);
    }
    if shape[2] < MIN_NONPLANARITY {
        return Err(PoseError::CoplanarPoints);
    }
    let n = points.len() as f64;
    let si = (centred.iter().map(|u| u.norm_squared()).sum::<f64>() / n).sqrt();
    if not_above(si, 0.0) {
        return Err(PoseError::Degenerate {
            condition: f64::INFINITY,
        });
    }
    let xs: Vec<Vector3<f64>> = points.iter().map(|p| (p.coords - mean) / rms).collect();
    let us: Vec<Vector2<f64>> = centred.iter().map(|u| u / si).collect();

    // Step 1: v (r1·X + tx) − u (r2·X + ty) = 0, unknowns (r1, tx, r2, ty).
    let mut ata = SMatrix::<f64, 8, 8>::zeros();
    for (x, u) in xs.iter().zip(&us) {
        let row = SMatrix::<f64, 8, 1>::from_column_slice(&[
            u.y * x.x,
            u.y * x.y,
            u.y * x.z,
            u.y,
            -u.x * x.x,
            -u.x * x.y,
            -u.x * x.z,
            -u.x,
        ]);
        ata += row * row.transpose();
    }
    let eig = ata.symmetric_eigen();
    let mut order: [usize; 8] = std::array::from_fn(|i| i);
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let (l0, l1, lmax) = (
        eig.eigenvalues[order[0]].max(0.0),
        eig.eigenvalues[order[1]].max(0.0),
        eig.eigenvalues[order[7]],
    );
    // A second (near) null vector: the constraint does not fix the camera.
    if not_above(l1, 1e-10 * lmax) || l0 > 0.5 * l1 {
        return Err(PoseError::Degenerate {
            condition: l0 / l1.max(1e-300),
        });
    }
    let v = eig.eigenvectors.column(order[0]);
    let a1 = Vector3::new(v[0], v[1], v[2]);
    let b1 = Vector3::new(v[4], v[5], v[6]);
    let s = 0.5 * (a1.norm() + b1.norm());
    if not_above(s, 0.0) {
        return Err(PoseError::Degenerate { condition: 0.0 });
    }
    let (r1, r2) = (a1 / a1.norm(), b1 / b1.norm());
    let e = r1.dot(&r2);
    let r1 = (r1 - r2 * (0.5 * e)).normalize();
    let r2 = (r2 - r1 * (0.5 * e)).normalize();
    let r3 = r1.cross(&r2);
    let (tx, ty) = (v[3] / s, v[7] / s);

    // Step 2: [r1·X + tx, −u] (f, tz) = u r3·X, and likewise in v.
    let solve_f_tz = |r1: &Vector3<f64>, r2: &Vector3<f64>, tx: f64, ty: f64| -> Option<(f64, f64)> {
        let mut m = Matrix2::zeros();
        let mut b = Vector2::zeros();
        for (x, u) in xs.iter().zip(&us) {
            let z3 = r3.dot(x);
            for (num, obs) in [(r1.dot(x) + tx, u.x), (r2.dot(x) + ty, u.y)] {
                let row = Vector2::new(num, -obs);
                m += row * row.transpose();
                b += row * (obs * z3);
            }
        }
        let sol = m.lu().solve(&b)?;
        Some((sol[0], sol[1]))
    };
    let (mut r1, mut r2, mut tx, mut ty) = (r1, r2, tx, ty);
    let (mut f, mut tz) = solve_f_tz(&r1, &r2, tx, ty).ok_or(PoseError::Degenerate { condition: 0.0 })?;
    if f < 0.0 {
        (r1, r2, tx, ty) = (-r1, -r2, -tx, -ty);
        (f, tz) = solve_f_tz(&r1, &r2, tx, ty).ok_or(PoseError::Degenerate { condition: 0.0 })?;
    }
    if not_above(f, 0.0) || !f.is_finite() {
        return Err(PoseError::BadFocal { focal: f * si });
    }
    let t = Vector3::new(tx, ty, tz);
    let behind = xs.iter().filter(|x| r3.dot(x) + tz <= 0.0).count();
    if behind * 2 > xs.len() {
        return Err(PoseError::Cheirality {
            behind,
            total: xs.len(),
        });
    }
    let r = Matrix3::from_rows(&[r1.transpose(), r2.transpose(), r3.transpose()]);
    let rotation = super::quaternion_from_matrix(&r);
    // Back to the caller's units: x_cam = R (X − mean) + rms t.
    let translation = t * rms - rotation * mean;
    Ok(PoseFocal {
        cam_from_world: Rigid3::new(rotation, translation),
        focal: f * si,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::geometry::{Camera, Intrinsics};
    use crate::engine::solvers::test_support::{centred_on_image, tsai_scene};
    use nalgebra::Point2;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// Steps 1–2 on the pixels of a 1600 × 1200 image, principal point at the centre.
    fn linear_camera(px: &[Point2<f64>], pts: &[Point3<f64>]) -> Result<Camera, PoseError> {
        let pf = tsai_linear(&centred_on_image(px, 1600, 1200), pts)?;
        Ok(Camera::new(
            Intrinsics::centred(1600, 1200, pf.focal),
            pf.cam_from_world,
        ))
    }

    #[test]
    fn exact_points_give_the_exact_camera() {
        let mut rng = ChaCha8Rng::seed_from_u64(41);
        for _ in 0..50 {
            let (cam, px, pts) = tsai_scene(&mut rng, 20, 0.0, false);
            let c = linear_camera(&px, &pts).unwrap();
            assert!(c.cam_from_world.rotation_angle_to(&cam.cam_from_world) < 1e-8);
            assert!((c.position() - cam.position()).norm() < 1e-6);
            assert!((c.intrinsics.fx - cam.intrinsics.fx).abs() < 1e-6 * cam.intrinsics.fx);
        }
    }

    #[test]
    fn degenerate_inputs_are_errors() {
        let mut rng = ChaCha8Rng::seed_from_u64(43);
        let (_, px, pts) = tsai_scene(&mut rng, 20, 0.0, true);
        assert_eq!(linear_camera(&px, &pts).unwrap_err(), PoseError::CoplanarPoints);
        let (_, px, pts) = tsai_scene(&mut rng, 6, 0.0, false);
        assert_eq!(
            linear_camera(&px, &pts).unwrap_err(),
            PoseError::TooFewPoints { have: 6, need: 7 }
        );
        let line: Vec<Point3<f64>> = (0..10)
            .map(|i| Point3::new(i as f64, 1.0, 2.0 * i as f64))
            .collect();
        let px: Vec<Point2<f64>> = (0..10).map(|i| Point2::new(100.0 + i as f64, 50.0)).collect();
        assert_eq!(linear_camera(&px, &line).unwrap_err(), PoseError::CollinearPoints);
    }
}
