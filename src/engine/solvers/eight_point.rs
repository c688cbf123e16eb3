//! The fundamental matrix from pixel correspondences: Hartley's normalised
//! eight-point algorithm (rank 2 enforced) and the seven-point minimal solver;
//! and the linear essential matrix from normalised coordinates.
//!
//! Convention: `p2ᵀ F p1 = 0` for homogeneous pixels `p1` (image 1), `p2`
//! (image 2). Results have unit Frobenius norm.

use nalgebra::{Matrix3, Point2, SMatrix, Vector3};

use super::essential::closest_essential;
use super::sturm;

use crate::engine::cmp::not_above;

/// Why a linear epipolar solver gave nothing.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EightPointError {
    #[error("{p1} points in image 1 but {p2} in image 2")]
    LengthMismatch { p1: usize, p2: usize },
    #[error("{have} correspondences, at least {need} needed")]
    TooFewPoints { have: usize, need: usize },
    #[error("degenerate configuration (coincident, collinear or coplanar points)")]
    Degenerate,
}

/// Hartley's normalisation: centroid to the origin, mean distance √2.
fn normalising_transform(points: &[Point2<f64>]) -> Option<Matrix3<f64>> {
    let n = points.len() as f64;
    let c = points
        .iter()
        .fold(Vector3::zeros(), |a, p| a + Vector3::new(p.x, p.y, 0.0))
        / n;
    let mean = points
        .iter()
        .map(|p| ((p.x - c.x).powi(2) + (p.y - c.y).powi(2)).sqrt())
        .sum::<f64>()
        / n;
    if not_above(mean, 1e-12 * (1.0 + c.norm())) || !mean.is_finite() {
        return None;
    }
    let s = 2f64.sqrt() / mean;
    Some(Matrix3::new(s, 0.0, -s * c.x, 0.0, s, -s * c.y, 0.0, 0.0, 1.0))
}

/// `Σ aₖ aₖᵀ` with `aₖ = vec(x2ₖ x1ₖᵀ)` (row-major `F`), rows normalised.
fn normal_matrix(
    x1: impl Iterator<Item = Vector3<f64>>,
    x2: impl Iterator<Item = Vector3<f64>>,
) -> SMatrix<f64, 9, 9> {
    let mut ata = SMatrix::<f64, 9, 9>::zeros();
    for (a, b) in x1.zip(x2) {
        let mut row = SMatrix::<f64, 9, 1>::zeros();
        for i in 0..3 {
            for j in 0..3 {
                row[3 * i + j] = b[i] * a[j];
            }
        }
        let norm = row.norm();
        if norm > 0.0 {
            row /= norm;
            ata += row * row.transpose();
        }
    }
    ata
}

/// Eigenvectors of the `k` smallest eigenvalues (ascending) and all eigenvalues ascending.
fn smallest_eigenvectors(ata: &SMatrix<f64, 9, 9>, k: usize) -> (Vec<Matrix3<f64>>, [f64; 9]) {
    let eig = ata.symmetric_eigen();
    let mut order: Vec<usize> = (0..9).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[a].partial_cmp(&eig.eigenvalues[b]).unwrap());
    let mut values = [0.0; 9];
    for (i, &o) in order.iter().enumerate() {
        values[i] = eig.eigenvalues[o];
    }
    let vectors = order[..k]
        .iter()
        .map(|&o| {
            let v = eig.eigenvectors.column(o);
            Matrix3::new(v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8])
        })
        .collect();
    (vectors, values)
}

fn rank_two(f: &Matrix3<f64>) -> Matrix3<f64> {
    let mut svd = f.svd(true, true);
    svd.singular_values[2] = 0.0;
    svd.recompose().unwrap()
}

fn check_lengths(p1: usize, p2: usize, need: usize) -> Result<(), EightPointError> {
    if p1 != p2 {
        return Err(EightPointError::LengthMismatch { p1, p2 });
    }
    if p1 < need {
        return Err(EightPointError::TooFewPoints { have: p1, need });
    }
    Ok(())
}

fn lift(p: &Point2<f64>, t: &Matrix3<f64>) -> Vector3<f64> {
    t * Vector3::new(p.x, p.y, 1.0)
}

/// Hartley's normalised eight-point fundamental matrix from N ≥ 8 pixel
/// correspondences (least squares for N > 8), rank 2 enforced.
pub fn fundamental_eight_point(
    p1: &[Point2<f64>],
    p2: &[Point2<f64>],
) -> Result<Matrix3<f64>, EightPointError> {
    check_lengths(p1.len(), p2.len(), 8)?;
    let t1 = normalising_transform(p1).ok_or(EightPointError::Degenerate)?;
    let t2 = normalising_transform(p2).ok_or(EightPointError::Degenerate)?;
    let ata = normal_matrix(p1.iter().map(|p| lift(p, &t1)), p2.iter().map(|p| lift(p, &t2)));
    let (v, values) = smallest_eigenvectors(&ata, 1);
    // A second (near) null vector: the data do not determine F (e.g. a plane).
    if not_above(values[1], 1e-10 * values[8]) {
        return Err(EightPointError::Degenerate);
    }
    let f = t2.transpose() * rank_two(&v[0]) * t1;
    let norm = f.norm();
    if not_above(norm, 0.0) || !norm.is_finite() {
        return Err(EightPointError::Degenerate);
    }
    Ok(f / norm)
}

/// The seven-point minimal solver: one or three fundamental matrices (rank 2
/// exactly) from seven pixel correspondences, appended to `out`; returns how many.
pub fn fundamental_seven_point_into(
    p1: &[Point2<f64>],
    p2: &[Point2<f64>],
    out: &mut Vec<Matrix3<f64>>,
) -> usize {
    if p1.len() != 7 || p2.len() != 7 {
        return 0;
    }
    let (Some(t1), Some(t2)) = (normalising_transform(p1), normalising_transform(p2)) else {
        return 0;
    };
    let ata = normal_matrix(p1.iter().map(|p| lift(p, &t1)), p2.iter().map(|p| lift(p, &t2)));
    let (v, values) = smallest_eigenvectors(&ata, 2);
    if not_above(values[2], 1e-10 * values[8]) {
        return 0;
    }
    let (f1, f2) = (v[0], v[1]);
    // det(f2 + a (f1 − f2)) = c0 + c1 a + c2 a² + c3 a³, by interpolation.
    let d = |a: f64| (f2 + (f1 - f2) * a).determinant();
    let (d0, d1, dm, d2) = (d(0.0), d(1.0), d(-1.0), d(2.0));
    let c0 = d0;
    let c2 = 0.5 * (d1 + dm) - c0;
    let c3 = ((d2 - c0 - 4.0 * c2) * 0.5 - 0.5 * (d1 - dm)) / 3.0;
    let c1 = 0.5 * (d1 - dm) - c3;
    let before = out.len();
    for a in sturm::real_roots(&[c0, c1, c2, c3]) {
        let f = t2.transpose() * (f2 + (f1 - f2) * a) * t1;
        let norm = f.norm();
        if norm > 0.0 && norm.is_finite() {
            out.push(f / norm);
        }
    }
    out.len() - before
}

/// The linear essential matrix from N ≥ 8 correspondences in homogeneous
/// normalised coordinates, projected onto the essential matrices.
pub fn essential_eight_point(
    x1: &[Vector3<f64>],
    x2: &[Vector3<f64>],
) -> Result<Matrix3<f64>, EightPointError> {
    check_lengths(x1.len(), x2.len(), 8)?;
    let ata = normal_matrix(x1.iter().copied(), x2.iter().copied());
    let (v, values) = smallest_eigenvectors(&ata, 1);
    if not_above(values[1], 1e-10 * values[8]) {
        return Err(EightPointError::Degenerate);
    }
    Ok(closest_essential(&v[0]))
}

/// `E = K₂ᵀ F K₁`, projected onto the essential matrices (unit norm): the
/// essential matrix of a fundamental matrix once the intrinsics are known.
pub fn essential_from_fundamental(f: &Matrix3<f64>, k1: &Matrix3<f64>, k2: &Matrix3<f64>) -> Matrix3<f64> {
    closest_essential(&(k2.transpose() * f * k1))
}

/// `F = K₂⁻ᵀ E K₁⁻¹` (unit norm); `None` for a singular `K`.
pub fn fundamental_from_essential(
    e: &Matrix3<f64>,
    k1: &Matrix3<f64>,
    k2: &Matrix3<f64>,
) -> Option<Matrix3<f64>> {
    let f = k2.try_inverse()?.transpose() * e * k1.try_inverse()?;
    let n = f.norm();
    (n > 0.0 && n.is_finite()).then(|| f / n)
}

/// Squared Sampson distance of a correspondence to the epipolar geometry `f`
/// (first-order geometric error, in the units of the points: pixels for `F`
/// and pixels, normalised units for `E` and normalised points).
pub fn sampson_error_sq(f: &Matrix3<f64>, x1: &Vector3<f64>, x2: &Vector3<f64>) -> f64 {
    let fx1 = f * x1;
    let ftx2 = f.transpose() * x2;
    let c = x2.dot(&fx1);
    let d = fx1.x * fx1.x + fx1.y * fx1.y + ftx2.x * ftx2.x + ftx2.y * ftx2.y;
    if d > 0.0 { c * c / d } else { f64::INFINITY }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::geometry::essential_from_pose;
    use crate::engine::solvers::test_support::random_relative_problem;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// Pixels of a relative problem for K = [f 0 cx; 0 f cy; 0 0 1] and its F.
    fn pixel_problem(
        seed: u64,
        n: usize,
        sigma_px: f64,
    ) -> (Vec<Point2<f64>>, Vec<Point2<f64>>, Matrix3<f64>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let f = 800.0;
        let p = random_relative_problem(&mut rng, n, sigma_px / f);
        let k = Matrix3::new(f, 0.0, 640.0, 0.0, f, 480.0, 0.0, 0.0, 1.0);
        let to_px = |x: &Vector3<f64>| {
            let q = k * x;
            Point2::new(q.x / q.z, q.y / q.z)
        };
        let ki = k.try_inverse().unwrap();
        let fm = ki.transpose() * essential_from_pose(&p.cam2_from_cam1) * ki;
        (
            p.x1.iter().map(to_px).collect(),
            p.x2.iter().map(to_px).collect(),
            fm / fm.norm(),
        )
    }

    fn same_up_to_sign(a: &Matrix3<f64>, b: &Matrix3<f64>) -> f64 {
        (a - b).norm().min((a + b).norm())
    }

    fn h(p: &Point2<f64>) -> Vector3<f64> {
        Vector3::new(p.x, p.y, 1.0)
    }

    #[test]
    fn eight_point_is_exact_without_noise_and_rank_two() {
        for seed in 0..20 {
            let (p1, p2, truth) = pixel_problem(seed, 8 + seed as usize * 3, 0.0);
            let f = fundamental_eight_point(&p1, &p2).unwrap();
            assert!(
                same_up_to_sign(&f, &truth) < 1e-7,
                "{}",
                same_up_to_sign(&f, &truth)
            );
            assert!(f.determinant().abs() < 1e-12);
        }
    }

    #[test]
    fn eight_point_with_noise_has_pixel_level_sampson_error() {
        let (p1, p2, _) = pixel_problem(42, 200, 1.0);
        let f = fundamental_eight_point(&p1, &p2).unwrap();
        let rms = (p1
            .iter()
            .zip(&p2)
            .map(|(a, b)| sampson_error_sq(&f, &h(a), &h(b)))
            .sum::<f64>()
            / 200.0)
            .sqrt();
        // Sampson distance of 1-px isotropic noise is about 1/√2 · √2 = 1 px or less.
        assert!(rms < 1.2, "rms Sampson {rms}");
    }

    #[test]
    fn essential_and_fundamental_convert() {
        let mut rng = ChaCha8Rng::seed_from_u64(77);
        let p = random_relative_problem(&mut rng, 5, 0.0);
        let e = essential_from_pose(&p.cam2_from_cam1);
        let k1 = Matrix3::new(800.0, 0.0, 640.0, 0.0, 800.0, 480.0, 0.0, 0.0, 1.0);
        let k2 = Matrix3::new(1200.0, 0.0, 500.0, 0.0, 1200.0, 400.0, 0.0, 0.0, 1.0);
        let f = fundamental_from_essential(&e, &k1, &k2).unwrap();
        let back = essential_from_fundamental(&f, &k1, &k2);
        assert!(same_up_to_sign(&back, &(e / e.norm())) < 1e-9);
    }

    #[test]
    fn seven_point_finds_the_truth() {
        for seed in 0..30 {
            let (p1, p2, truth) = pixel_problem(100 + seed, 7, 0.0);
            let mut out = Vec::new();
            let n = fundamental_seven_point_into(&p1, &p2, &mut out);
            assert!(n == 1 || n == 3, "{n}");
            let best = out
                .iter()
                .map(|f| same_up_to_sign(f, &truth))
                .fold(f64::INFINITY, f64::min);
            assert!(best < 1e-6, "{best}");
        }
    }

    #[test]
    fn essential_eight_point_recovers_e() {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let p = random_relative_problem(&mut rng, 20, 0.0);
        let e = essential_eight_point(&p.x1, &p.x2).unwrap();
        let truth = essential_from_pose(&p.cam2_from_cam1);
        assert!(same_up_to_sign(&e, &(truth / truth.norm())) < 1e-8);
    }

    #[test]
    fn degenerate_inputs_are_errors() {
        let (p1, p2, _) = pixel_problem(1, 10, 0.0);
        assert_eq!(
            fundamental_eight_point(&p1[..7], &p2[..7]),
            Err(EightPointError::TooFewPoints { have: 7, need: 8 })
        );
        assert!(matches!(
            fundamental_eight_point(&p1, &p2[..9]),
            Err(EightPointError::LengthMismatch { .. })
        ));
        let same = vec![Point2::new(3.0, 4.0); 10];
        assert_eq!(
            fundamental_eight_point(&same, &same),
            Err(EightPointError::Degenerate)
        );
        // A plane seen by two cameras: F is not determined (a homography is).
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let rel = random_relative_problem(&mut rng, 1, 0.0).cam2_from_cam1;
        let (mut q1, mut q2) = (Vec::new(), Vec::new());
        for i in 0..30 {
            let x = (i % 6) as f64 * 0.3 - 0.7;
            let y = (i / 6) as f64 * 0.25 - 0.5;
            let p = nalgebra::Point3::new(x * 4.0, y * 4.0, 4.0 + 0.3 * x);
            let q = rel.transform_point(&p);
            q1.push(Point2::new(800.0 * p.x / p.z + 640.0, 800.0 * p.y / p.z + 480.0));
            q2.push(Point2::new(800.0 * q.x / q.z + 640.0, 800.0 * q.y / q.z + 480.0));
        }
        assert_eq!(
            fundamental_eight_point(&q1, &q2),
            Err(EightPointError::Degenerate)
        );
    }
}
