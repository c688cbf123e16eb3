//! The essential matrix and the relative pose it encodes.
//!
//! Convention: `E = [t]× R` for `cam2_from_cam1 = (R, t)`, so that
//! `x2ᵀ E x1 = 0` for the images `x1`, `x2` (homogeneous normalised
//! coordinates or bearing vectors) of one point. `t` is known only up to scale:
//! decompositions return `|t| = 1`.
//! `E` of a known pose is [`crate::engine::geometry::essential_from_pose`].

use nalgebra::{Matrix3, Vector3};

use super::triangulation::triangulate_midpoint_depths;
use crate::engine::cmp::not_above;
use crate::engine::geometry::Rigid3;

/// Why an essential matrix gave no pose.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EssentialError {
    #[error("not an essential matrix: singular values {singular_values:?}")]
    NotEssential { singular_values: [f64; 3] },
    #[error("{x1} points in image 1 but {x2} in image 2")]
    LengthMismatch { x1: usize, x2: usize },
    #[error("no correspondence triangulates in front of both cameras")]
    NoPointInFront,
}

/// The essential matrix nearest to `m` in Frobenius norm: singular values
/// `(s, s, 0)` with `s` the mean of the two largest. Unit Frobenius norm.
pub fn closest_essential(m: &Matrix3<f64>) -> Matrix3<f64> {
    let svd = m.svd(true, true);
    let (u, v_t) = (svd.u.unwrap(), svd.v_t.unwrap());
    let d = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 0.0));
    (u * d * v_t) / 2f64.sqrt()
}

/// The four relative poses `(R₁, t), (R₁, −t), (R₂, t), (R₂, −t)` an essential
/// matrix allows (`|t| = 1`). Refused when the two largest singular values
/// differ by more than 1 %, the smallest exceeds 1 % of the largest, or the
/// matrix is zero (project a noisy estimate with [`closest_essential`] first).
pub fn decompose_essential(e: &Matrix3<f64>) -> Result<[Rigid3; 4], EssentialError> {
    let svd = e.svd(true, true);
    let s = svd.singular_values;
    let singular_values = [s[0], s[1], s[2]];
    if not_above(s[0], 0.0) || !s[0].is_finite() || s[0] - s[1] > 1e-2 * s[0] || s[2] > 1e-2 * s[0] {
        return Err(EssentialError::NotEssential { singular_values });
    }
    let mut u = svd.u.unwrap();
    let mut v_t = svd.v_t.unwrap();
    if u.determinant() < 0.0 {
        u = -u;
    }
    if v_t.determinant() < 0.0 {
        v_t = -v_t;
    }
    let w = Matrix3::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
    let r1 = u * w * v_t;
    let r2 = u * w.transpose() * v_t;
    let t: Vector3<f64> = u.column(2).into_owned();
    Ok([
        Rigid3::from_rotation_matrix(&r1, t),
        Rigid3::from_rotation_matrix(&r1, -t),
        Rigid3::from_rotation_matrix(&r2, t),
        Rigid3::from_rotation_matrix(&r2, -t),
    ])
}

/// Number of correspondences that triangulate in front of both cameras.
pub fn count_in_front(cam2_from_cam1: &Rigid3, x1: &[Vector3<f64>], x2: &[Vector3<f64>]) -> usize {
    x1.iter()
        .zip(x2)
        .filter(|(a, b)| {
            triangulate_midpoint_depths(cam2_from_cam1, a, b).is_some_and(|(d1, d2)| d1 > 0.0 && d2 > 0.0)
        })
        .count()
}

/// The relative pose among the four of [`decompose_essential`] that puts the
/// most correspondences in front of both cameras (cheirality), with that count.
/// `x1`, `x2` are homogeneous points with positive z (or bearing vectors).
pub fn pose_from_essential(
    e: &Matrix3<f64>,
    x1: &[Vector3<f64>],
    x2: &[Vector3<f64>],
) -> Result<(Rigid3, usize), EssentialError> {
    if x1.len() != x2.len() {
        return Err(EssentialError::LengthMismatch {
            x1: x1.len(),
            x2: x2.len(),
        });
    }
    let poses = decompose_essential(e)?;
    let (pose, count) = poses
        .iter()
        .map(|p| (*p, count_in_front(p, x1, x2)))
        .fold((poses[0], 0), |best, c| if c.1 > best.1 { c } else { best });
    if count == 0 {
        return Err(EssentialError::NoPointInFront);
    }
    Ok((pose, count))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::geometry::essential_from_pose;
    use crate::engine::solvers::test_support::random_relative_problem;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn decomposition_contains_the_truth_and_cheirality_selects_it() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..100 {
            let p = random_relative_problem(&mut rng, 30, 0.0);
            let e = essential_from_pose(&p.cam2_from_cam1);
            let truth_t = p.cam2_from_cam1.translation.normalize();
            let poses = decompose_essential(&(e * -3.0)).unwrap();
            assert!(
                poses
                    .iter()
                    .any(|q| q.rotation.angle_to(&p.cam2_from_cam1.rotation) < 1e-9
                        && (q.translation - truth_t).norm() < 1e-9)
            );
            let (pose, count) = pose_from_essential(&e, &p.x1, &p.x2).unwrap();
            assert_eq!(count, 30);
            assert!(pose.rotation.angle_to(&p.cam2_from_cam1.rotation) < 1e-9);
            assert!((pose.translation - truth_t).norm() < 1e-9);
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::test_runner::Config {
            rng_seed: proptest::test_runner::RngSeed::Fixed(1),
            ..proptest::test_runner::Config::default()
        })]
        #[test]
        fn decomposition_round_trip(aa in proptest::array::uniform3(-3.0f64..3.0), t in proptest::array::uniform3(-10.0f64..10.0)) {
            let t = Vector3::from(t);
            proptest::prop_assume!(t.norm() > 1e-3);
            let pose = Rigid3::new(nalgebra::UnitQuaternion::from_scaled_axis(Vector3::from(aa)), t);
            let poses = decompose_essential(&essential_from_pose(&pose)).unwrap();
            let unit = t.normalize();
            proptest::prop_assert!(poses.iter().any(|q| q.rotation.angle_to(&pose.rotation) < 1e-7
                && (q.translation - unit).norm() < 1e-7));
        }
    }

    #[test]
    fn closest_essential_is_essential_and_keeps_an_essential_matrix() {
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let p = random_relative_problem(&mut rng, 5, 0.0);
        let e = essential_from_pose(&p.cam2_from_cam1);
        let c = closest_essential(&(e * 5.0));
        let en = e / e.norm();
        assert!((c - en).norm().min((c + en).norm()) < 1e-12);
        let m = Matrix3::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0);
        let s = closest_essential(&m).singular_values();
        assert!((s[0] - s[1]).abs() < 1e-12 && s[2].abs() < 1e-12);
    }

    #[test]
    fn non_essential_matrices_are_refused() {
        assert!(decompose_essential(&Matrix3::zeros()).is_err());
        assert!(decompose_essential(&Matrix3::identity()).is_err());
        let rank1 = Vector3::new(1.0, 2.0, 3.0) * Vector3::new(0.0, 1.0, 1.0).transpose();
        assert!(matches!(
            decompose_essential(&rank1),
            Err(EssentialError::NotEssential { .. })
        ));
        let unequal = Matrix3::from_diagonal(&Vector3::new(1.0, 0.5, 0.0));
        assert!(decompose_essential(&unequal).is_err());
    }
}
