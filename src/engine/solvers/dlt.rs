//! The direct linear transform: a 3×4 camera matrix from six or more 2D–3D
//! correspondences (Hartley-normalised), decomposed into `K [R | t]` by an RQ
//! decomposition. Used as a non-minimal fit and fallback; it has 11 degrees
//! of freedom (skew, two focal lengths, principal point), so it needs
//! points that are not coplanar.

use nalgebra::{Matrix3, Matrix3x4, Point2, Point3, SMatrix, UnitQuaternion, Vector3, Vector4};

use super::{PoseError, PoseFocal, check_input, point_cloud_shape};
use crate::engine::cmp::not_above;
use crate::engine::geometry::{Camera, Intrinsics, Rigid3};

/// Below this ratio of the thinnest to the largest spread, points count as
/// coplanar (DLT and Tsai cannot use them).
pub(crate) const MIN_NONPLANARITY: f64 = 1e-3;
/// Below this ratio of the second spread to the largest, points count as collinear.
pub(crate) const MIN_NONLINEARITY: f64 = 1e-6;

/// A camera from the DLT: the projection matrix (scaled so that `‖P[2, :3]‖ = 1`)
/// and its decomposition.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DltCamera {
    pub projection: Matrix3x4<f64>,
    /// Upper triangular with positive diagonal and `k[(2, 2)] = 1`.
    pub k: Matrix3<f64>,
    pub cam_from_world: Rigid3,
}

impl DltCamera {
    /// A `Camera` of the given image size (skew dropped).
    pub fn camera(&self, width: u32, height: u32) -> Camera {
        let k = &self.k;
        let intrinsics = Intrinsics {
            width,
            height,
            fx: k[(0, 0)],
            fy: k[(1, 1)],
            cx: k[(0, 2)],
            cy: k[(1, 2)],
            distortion: Default::default(),
        };
        Camera::new(intrinsics, self.cam_from_world)
    }

    /// Pose and the mean of the two focal lengths: a start for the
    /// paper's camera model (the principal point is dropped).
    pub fn pose_focal(&self) -> PoseFocal {
        PoseFocal {
            cam_from_world: self.cam_from_world,
            focal: 0.5 * (self.k[(0, 0)] + self.k[(1, 1)]),
        }
    }
}

/// Fit a camera to `pixels[i] ↔ points[i]` (at least six, not coplanar).
pub fn dlt(pixels: &[Point2<f64>], points: &[Point3<f64>]) -> Result<DltCamera, PoseError> {
    check_input(pixels, points, 6)?;
    if pixels.iter().any(|p| !p.x.is_finite() || !p.y.is_finite()) {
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
    let img_mean = pixels
        .iter()
        .fold(Vector3::zeros(), |a, p| a + Vector3::new(p.x, p.y, 0.0))
        / n;
    let img_rms = (pixels
        .iter()
        .map(|p| (p.x - img_mean.x).powi(2) + (p.y - img_mean.y).powi(2))
        .sum::<f64>()
        / n)
        .sqrt();
    if not_above(img_rms, 0.0) {
        return Err(PoseError::Degenerate {
            condition: f64::INFINITY,
        });
    }
    let si = std::f64::consts::SQRT_2 / img_rms;
    let sw = 3f64.sqrt() / rms;
    // Normal equations AᵀA of the 2n×12 system, accumulated directly.
    let mut ata = SMatrix::<f64, 12, 12>::zeros();
    for (u, p) in pixels.iter().zip(points) {
        let x = (p.coords - mean) * sw;
        let xh = Vector4::new(x.x, x.y, x.z, 1.0);
        let uu = (u.x - img_mean.x) * si;
        let vv = (u.y - img_mean.y) * si;
        let mut r1 = SMatrix::<f64, 12, 1>::zeros();
        let mut r2 = SMatrix::<f64, 12, 1>::zeros();
        for j in 0..4 {
            r1[j] = xh[j];
            r1[8 + j] = -uu * xh[j];
            r2[4 + j] = xh[j];
            r2[8 + j] = -vv * xh[j];
        }
        ata += r1 * r1.transpose() + r2 * r2.transpose();
    }
    let eig = ata.symmetric_eigen();
    let mut order: Vec<usize> = (0..12).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let (l0, l1) = (
        eig.eigenvalues[order[0]].max(0.0),
        eig.eigenvalues[order[1]].max(0.0),
    );
    if not_above(l1, 1e-14 * eig.eigenvalues[order[11]]) {
        return Err(PoseError::Degenerate {
            condition: l0 / l1.max(1e-300),
        });
    }
    let v = eig.eigenvectors.column(order[0]);
    let pn = Matrix3x4::from_row_slice(v.as_slice());
    // Undo the normalisations: P = Ti⁻¹ · Pn · Tw.
    let ti_inv = Matrix3::new(
        1.0 / si,
        0.0,
        img_mean.x,
        0.0,
        1.0 / si,
        img_mean.y,
        0.0,
        0.0,
        1.0,
    );
    let mut tw = SMatrix::<f64, 4, 4>::identity() * sw;
    tw[(3, 3)] = 1.0;
    tw.fixed_view_mut::<3, 1>(0, 3).copy_from(&(-mean * sw));
    let p = ti_inv * pn * tw;
    let dc = decompose_projection(&p)?;
    // Cheirality: most points in front.
    let behind = points
        .iter()
        .filter(|x| dc.cam_from_world.transform_point(x).z <= 0.0)
        .count();
    if behind * 2 > points.len() {
        return Err(PoseError::Cheirality {
            behind,
            total: points.len(),
        });
    }
    Ok(dc)
}

/// `P = λ K [R | t]` with `λ > 0`, `K` upper triangular with positive
/// diagonal; `P` is first negated if its left block has a negative
/// determinant.
pub fn decompose_projection(p: &Matrix3x4<f64>) -> Result<DltCamera, PoseError> {
    if !p.iter().all(|v| v.is_finite()) {
        return Err(PoseError::NonFinite);
    }
    let mut p = *p;
    let m: Matrix3<f64> = p.fixed_view::<3, 3>(0, 0).into_owned();
    let det = m.determinant();
    if not_above(det.abs(), 1e-14 * m.norm().powi(3)) {
        return Err(PoseError::Degenerate { condition: det });
    }
    if det < 0.0 {
        p = -p;
    }
    let m: Matrix3<f64> = p.fixed_view::<3, 3>(0, 0).into_owned();
    // RQ via QR of the row-reversed transpose.
    let j = Matrix3::new(0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0);
    let qr = (j * m).transpose().qr();
    let (q, r) = (qr.q(), qr.r());
    let mut k = j * r.transpose() * j;
    let mut rot = j * q.transpose();
    for i in 0..3 {
        if k[(i, i)] < 0.0 {
            k.set_column(i, &(-k.column(i)));
            rot.set_row(i, &(-rot.row(i)));
        }
    }
    if rot.determinant() < 0.0 {
        return Err(PoseError::Degenerate { condition: -1.0 });
    }
    let t = k
        .lu()
        .solve(&p.column(3).into_owned())
        .ok_or(PoseError::Degenerate { condition: 0.0 })?;
    let scale = k[(2, 2)];
    let k = k / scale;
    let rotation = UnitQuaternion::from_matrix_eps(&rot, 1e-12, 50, UnitQuaternion::identity());
    let norm3 = p.fixed_view::<1, 3>(2, 0).norm();
    Ok(DltCamera {
        projection: p / norm3,
        k,
        cam_from_world: Rigid3::new(rotation, t),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn scene(
        rng: &mut ChaCha8Rng,
        n: usize,
        noise: f64,
        planar: bool,
    ) -> (Camera, Vec<Point2<f64>>, Vec<Point3<f64>>) {
        let mut k = Intrinsics::centred(1600, 1200, rng.random_range(800.0..2500.0));
        k.cx += rng.random_range(-30.0..30.0);
        k.cy += rng.random_range(-30.0..30.0);
        let cam = Camera::look_at(
            k,
            Point3::new(rng.random_range(-5.0..5.0), -15.0, rng.random_range(0.0..5.0)),
            Point3::new(0.0, 0.0, 1.0),
            Vector3::z(),
        );
        let mut px = Vec::new();
        let mut pts = Vec::new();
        while pts.len() < n {
            let p = if planar {
                Point3::new(rng.random_range(-4.0..4.0), 0.0, rng.random_range(-2.0..4.0))
            } else {
                Point3::new(
                    rng.random_range(-4.0..4.0),
                    rng.random_range(-4.0..4.0),
                    rng.random_range(-2.0..4.0),
                )
            };
            if let Some(u) = cam.project(&p).filter(|u| k.contains(u)) {
                px.push(u + Vector2::new(rng.random_range(-noise..=noise), rng.random_range(-noise..=noise)));
                pts.push(p);
            }
        }
        (cam, px, pts)
    }

    #[test]
    fn exact_points_give_the_exact_camera() {
        let mut rng = ChaCha8Rng::seed_from_u64(31);
        for _ in 0..50 {
            let (cam, px, pts) = scene(&mut rng, 6, 0.0, false);
            let d = dlt(&px, &pts).unwrap();
            let c = d.camera(1600, 1200);
            assert!(c.cam_from_world.rotation_angle_to(&cam.cam_from_world) < 1e-6);
            assert!((c.position() - cam.position()).norm() < 1e-5);
            assert!((c.intrinsics.fx - cam.intrinsics.fx).abs() < 1e-4 * cam.intrinsics.fx);
            assert!((c.intrinsics.cy - cam.intrinsics.cy).abs() < 1e-3);
            assert!(d.k[(0, 1)].abs() < 1e-6 * cam.intrinsics.fx);
        }
    }

    #[test]
    fn noisy_points_give_a_close_camera() {
        let mut rng = ChaCha8Rng::seed_from_u64(32);
        let (cam, px, pts) = scene(&mut rng, 200, 1.0, false);
        let c = dlt(&px, &pts).unwrap().camera(1600, 1200);
        assert!(c.cam_from_world.rotation_angle_to(&cam.cam_from_world) < 0.01);
        assert!((c.intrinsics.fx - cam.intrinsics.fx).abs() < 0.02 * cam.intrinsics.fx);
    }

    #[test]
    fn degenerate_inputs_are_errors() {
        let mut rng = ChaCha8Rng::seed_from_u64(33);
        let (_, px, pts) = scene(&mut rng, 50, 0.0, true);
        assert_eq!(dlt(&px, &pts).unwrap_err(), PoseError::CoplanarPoints);
        let (_, px, pts) = scene(&mut rng, 5, 0.0, false);
        assert_eq!(
            dlt(&px, &pts).unwrap_err(),
            PoseError::TooFewPoints { have: 5, need: 6 }
        );
        let line: Vec<Point3<f64>> = (0..10)
            .map(|i| Point3::new(i as f64, 2.0 * i as f64, 1.0))
            .collect();
        let px: Vec<Point2<f64>> = (0..10).map(|i| Point2::new(i as f64, 0.0)).collect();
        assert_eq!(dlt(&px, &line).unwrap_err(), PoseError::CollinearPoints);
        assert!(matches!(
            dlt(&px[..9], &line),
            Err(PoseError::LengthMismatch { .. })
        ));
    }
}
