//! Closed-form similarity between corresponding point sets (Umeyama 1991; the
//! same least-squares optimum as Horn 1987, by SVD instead of quaternions).
//!
//! Finds `a_from_b` minimising `Σ |a_i − (s·R·b_i + t)|²` with `R` a proper
//! rotation: when the best orthogonal fit is a reflection, the sign of the
//! weakest axis is flipped (Umeyama's correction), never returned as a mirror.

use nalgebra::{Matrix3, Point3, UnitQuaternion, Vector3};

use crate::engine::cmp::not_above;
use crate::engine::geometry::Sim3;

/// Why no similarity was computed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SimilarityError {
    /// The two point sets differ in length.
    #[error("{a} points in frame a but {b} in frame b")]
    LengthMismatch {
        /// Points in frame a.
        a: usize,
        /// Points in frame b.
        b: usize,
    },
    /// Fewer than three correspondences.
    #[error("{have} correspondences, at least 3 needed")]
    TooFewPoints {
        /// Correspondences given.
        have: usize,
    },
    /// The points do not fix a rotation.
    #[error("degenerate configuration: the points are coincident or collinear")]
    Degenerate,
    /// A fixed scale that is not a positive number.
    #[error("invalid fixed scale {scale}")]
    InvalidScale {
        /// The scale asked for.
        scale: f64,
    },
}

struct Moments {
    mean_a: Vector3<f64>,
    mean_b: Vector3<f64>,
    var_b: f64,
    rotation: Matrix3<f64>,
    /// `tr(D S)`: the scale numerator.
    trace: f64,
}

fn moments(a: &[Point3<f64>], b: &[Point3<f64>]) -> Result<Moments, SimilarityError> {
    if a.len() != b.len() {
        return Err(SimilarityError::LengthMismatch {
            a: a.len(),
            b: b.len(),
        });
    }
    if a.len() < 3 {
        return Err(SimilarityError::TooFewPoints { have: a.len() });
    }
    let n = a.len() as f64;
    let mean_a = a.iter().map(|p| p.coords).sum::<Vector3<f64>>() / n;
    let mean_b = b.iter().map(|p| p.coords).sum::<Vector3<f64>>() / n;
    let mut cov = Matrix3::zeros();
    let mut var_b = 0.0;
    let mut var_a = 0.0;
    for (pa, pb) in a.iter().zip(b) {
        let da = pa.coords - mean_a;
        let db = pb.coords - mean_b;
        cov += da * db.transpose();
        var_b += db.norm_squared();
        var_a += da.norm_squared();
    }
    cov /= n;
    var_b /= n;
    var_a /= n;
    let tiny = 1e-12 * (1.0 + mean_b.norm_squared());
    if not_above(var_b, tiny) || not_above(var_a, 1e-12 * (1.0 + mean_a.norm_squared())) {
        return Err(SimilarityError::Degenerate);
    }
    let svd = cov.svd(true, true);
    let d = svd.singular_values;
    // Rank < 2: collinear points leave the rotation about their line free.
    if not_above(d[1], 1e-9 * d[0]) {
        return Err(SimilarityError::Degenerate);
    }
    let (u, v_t) = (svd.u.unwrap(), svd.v_t.unwrap());
    let mut s = Vector3::new(1.0, 1.0, 1.0);
    if u.determinant() * v_t.determinant() < 0.0 {
        s.z = -1.0;
    }
    let rotation = u * Matrix3::from_diagonal(&s) * v_t;
    let trace = d.dot(&s);
    Ok(Moments {
        mean_a,
        mean_b,
        var_b,
        rotation,
        trace,
    })
}

fn to_sim3(m: &Moments, scale: f64) -> Sim3 {
    let rotation = UnitQuaternion::from_matrix_eps(&m.rotation, 1e-12, 100, UnitQuaternion::identity());
    let translation = m.mean_a - rotation * m.mean_b * scale;
    Sim3::new(scale, rotation, translation)
}

/// The least-squares similarity `a_from_b` mapping `b[i]` onto `a[i]` (N ≥ 3,
/// not collinear).
pub fn similarity_from_points(a: &[Point3<f64>], b: &[Point3<f64>]) -> Result<Sim3, SimilarityError> {
    let m = moments(a, b)?;
    let scale = m.trace / m.var_b;
    if not_above(scale, 0.0) || !scale.is_finite() {
        return Err(SimilarityError::Degenerate);
    }
    Ok(to_sim3(&m, scale))
}

/// The least-squares rotation and translation for a known `scale`
/// (`x_a = scale·R·x_b + t`).
pub fn similarity_with_scale(
    a: &[Point3<f64>],
    b: &[Point3<f64>],
    scale: f64,
) -> Result<Sim3, SimilarityError> {
    if not_above(scale, 0.0) || !scale.is_finite() {
        return Err(SimilarityError::InvalidScale { scale });
    }
    let m = moments(a, b)?;
    Ok(to_sim3(&m, scale))
}

/// The scale of frame a relative to frame b from the diagonals of the
/// axis-aligned bounding boxes of two point sets (the paper's initial guess for
/// aligning camera centres). `None` when either box is a point.
pub fn scale_from_bounding_boxes(a: &[Point3<f64>], b: &[Point3<f64>]) -> Option<f64> {
    let diagonal = |ps: &[Point3<f64>]| {
        let first = ps.first()?;
        let (lo, hi) = ps.iter().fold((first.coords, first.coords), |(lo, hi), p| {
            (lo.inf(&p.coords), hi.sup(&p.coords))
        });
        Some((hi - lo).norm())
    };
    let (da, db) = (diagonal(a)?, diagonal(b)?);
    let s = da / db;
    (db > 0.0 && da > 0.0 && s.is_finite()).then_some(s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn arb_sim3() -> impl Strategy<Value = Sim3> {
        (
            prop::array::uniform3(-3.0f64..3.0),
            prop::array::uniform3(-100.0f64..100.0),
            -3.0f64..3.0,
        )
            .prop_map(|(aa, t, log_s)| {
                Sim3::new(
                    log_s.exp(),
                    UnitQuaternion::from_scaled_axis(Vector3::from(aa)),
                    Vector3::from(t),
                )
            })
    }

    fn arb_points() -> impl Strategy<Value = Vec<Point3<f64>>> {
        prop::collection::vec(prop::array::uniform3(-10.0f64..10.0), 4..30)
            .prop_map(|v| v.into_iter().map(Point3::from).collect())
    }

    fn non_degenerate(ps: &[Point3<f64>]) -> bool {
        // Spread in at least two directions.
        let n = ps.len() as f64;
        let mean = ps.iter().map(|p| p.coords).sum::<Vector3<f64>>() / n;
        let cov = ps.iter().fold(Matrix3::zeros(), |c, p| {
            c + (p.coords - mean) * (p.coords - mean).transpose()
        });
        let e = cov.symmetric_eigen().eigenvalues;
        let mut e: Vec<f64> = e.iter().copied().collect();
        e.sort_by(|a, b| b.partial_cmp(a).unwrap());
        e[1] > 1e-2 * e[0] && e[0] > 1.0
    }

    proptest! {
        #![proptest_config(proptest::test_runner::Config {
            rng_seed: proptest::test_runner::RngSeed::Fixed(3),
            ..proptest::test_runner::Config::default()
        })]
        #[test]
        fn recovers_a_transformed_point_set(sim in arb_sim3(), b in arb_points()) {
            prop_assume!(non_degenerate(&b));
            let a: Vec<Point3<f64>> = b.iter().map(|p| sim.transform_point(p)).collect();
            let est = similarity_from_points(&a, &b).unwrap();
            prop_assert!((est.scale - sim.scale).abs() < 1e-8 * sim.scale);
            prop_assert!(est.rotation.angle_to(&sim.rotation) < 1e-8);
            prop_assert!((est.translation - sim.translation).norm() < 1e-6 * (1.0 + sim.translation.norm()));
            let fixed = similarity_with_scale(&a, &b, sim.scale).unwrap();
            prop_assert!(fixed.rotation.angle_to(&sim.rotation) < 1e-8);
        }
    }

    #[test]
    fn planar_points_and_reflections() {
        // Coplanar points are fine (rank 2), and a mirrored target gives the
        // best proper rotation, not a mirror.
        let b: Vec<Point3<f64>> = [(0.0, 0.0), (1.0, 0.0), (0.0, 2.0), (3.0, 1.0)]
            .iter()
            .map(|&(x, y)| Point3::new(x, y, 0.0))
            .collect();
        let sim = Sim3::new(
            2.0,
            UnitQuaternion::from_euler_angles(0.3, -0.2, 1.0),
            Vector3::new(1.0, 2.0, 3.0),
        );
        let a: Vec<_> = b.iter().map(|p| sim.transform_point(p)).collect();
        let est = similarity_from_points(&a, &b).unwrap();
        assert!(est.rotation.angle_to(&sim.rotation) < 1e-9 && (est.scale - 2.0).abs() < 1e-9);
        let cube: Vec<Point3<f64>> = (0..8)
            .map(|i| {
                Point3::new(
                    (i & 1) as f64,
                    ((i >> 1) & 1) as f64 * 2.0,
                    ((i >> 2) & 1) as f64 * 3.0,
                )
            })
            .collect();
        let mirrored: Vec<_> = cube.iter().map(|p| Point3::new(-p.x, p.y, p.z)).collect();
        let est = similarity_from_points(&mirrored, &cube).unwrap();
        let r = est.rotation.to_rotation_matrix().into_inner();
        assert!((r.determinant() - 1.0).abs() < 1e-9);
    }

    #[test]
    fn degenerate_inputs_are_errors() {
        let p = |x: f64| Point3::new(x, 2.0 * x, -x);
        let line: Vec<_> = (0..5).map(|i| p(i as f64)).collect();
        assert_eq!(
            similarity_from_points(&line, &line),
            Err(SimilarityError::Degenerate)
        );
        let same = vec![Point3::new(1.0, 2.0, 3.0); 4];
        assert_eq!(
            similarity_from_points(&same, &same),
            Err(SimilarityError::Degenerate)
        );
        assert_eq!(
            similarity_from_points(&line[..2], &line[..2]),
            Err(SimilarityError::TooFewPoints { have: 2 })
        );
        assert!(matches!(
            similarity_from_points(&line, &line[..3]),
            Err(SimilarityError::LengthMismatch { .. })
        ));
        assert!(matches!(
            similarity_with_scale(&line, &line, 0.0),
            Err(SimilarityError::InvalidScale { .. })
        ));
    }

    #[test]
    fn bounding_box_scale() {
        let b = vec![Point3::new(0.0, 0.0, 0.0), Point3::new(1.0, 1.0, 1.0)];
        let a = vec![Point3::new(5.0, 5.0, 5.0), Point3::new(8.0, 8.0, 8.0)];
        assert!((scale_from_bounding_boxes(&a, &b).unwrap() - 3.0).abs() < 1e-12);
        assert_eq!(scale_from_bounding_boxes(&a, &b[..1]), None);
    }
}
