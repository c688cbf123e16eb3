//! P3P: the pose of a calibrated camera from three bearings and three world
//! points, up to four solutions.
//!
//! Method (after Persson & Nordberg, "Lambda Twist", ECCV 2018; written from
//! the paper's idea, not its code). With depths `Λ = (λ1, λ2, λ3)` the points
//! in the camera are `λi yi`, and the triangle sides give three quadrics
//! `Λᵀ Mij Λ = aij`. Two homogeneous combinations `D1 = a23 M12 − a12 M23`,
//! `D2 = a23 M13 − a13 M23` vanish on the solution, so does `D0 = D1 + γ D2`
//! for any γ; choosing γ with `det D0 = 0` (a cubic) makes `D0` a degenerate
//! conic, a pair of planes through its null vector. On each plane the second
//! homogeneous quadric leaves two directions, and the sum of the three side
//! equations (a positive definite form) gives the scale. Each depth triple is
//! polished by Gauss–Newton on the side equations, then `R`, `t` follow from
//! the two triangles in closed form.

use nalgebra::{Matrix2, Matrix3, Point3, Vector3};

use super::poly::{cubic_roots, quadratic_roots};
use crate::engine::cmp::not_above;
use crate::engine::geometry::Rigid3;

/// Poses `cam_from_world` with `bearings[i] ∝ R·points[i] + t` and every
/// point in front of the camera, appended to `out` (at most four). Bearings
/// need not be unit. Collinear world points or repeated bearings give none.
pub fn p3p(bearings: &[Vector3<f64>; 3], points: &[Point3<f64>; 3], out: &mut Vec<Rigid3>) -> usize {
    let (poses, n) = p3p_fixed(bearings, points);
    out.extend_from_slice(&poses[..n]);
    n
}

/// [`p3p`] without allocation: the poses and their number.
pub fn p3p_fixed(bearings: &[Vector3<f64>; 3], points: &[Point3<f64>; 3]) -> ([Rigid3; 4], usize) {
    let mut out = [Rigid3::identity(); 4];
    let (mats, n) = p3p_matrices(bearings, points);
    let x_mean = (points[0].coords + points[1].coords + points[2].coords) / 3.0;
    for (o, (r, t)) in out.iter_mut().zip(&mats[..n]) {
        let rotation = super::quaternion_from_matrix(r);
        // Same image of the centroid under the (re-orthonormalised) rotation.
        *o = Rigid3::new(rotation, t + r * x_mean - rotation * x_mean);
    }
    (out, n)
}

/// A pose as its rotation matrix and translation.
pub(crate) type PoseMatrices = (Matrix3<f64>, Vector3<f64>);

/// The solutions as rotation matrices (orthonormal to rounding: the
/// polished depths make the triangles congruent) and translations, for
/// callers that score many points and want no quaternion round trip.
pub(crate) fn p3p_matrices(
    bearings: &[Vector3<f64>; 3],
    points: &[Point3<f64>; 3],
) -> ([PoseMatrices; 4], usize) {
    let mut out = [(Matrix3::identity(), Vector3::zeros()); 4];
    let mut count = 0;
    let mut depths = [[0.0; 3]; 4];
    let y = bearings.map(|b| b.normalize());
    let n = p3p_depths(&y, points, &mut depths);
    let dx1 = points[0] - points[1];
    let dx2 = points[0] - points[2];
    let x3 = dx1.cross(&dx2);
    let xm = Matrix3::from_columns(&[dx1, dx2, x3]);
    let Some(xm_inv) = xm.try_inverse() else {
        return (out, 0);
    };
    let x_mean = (points[0].coords + points[1].coords + points[2].coords) / 3.0;
    for l in &depths[..n] {
        let p = [y[0] * l[0], y[1] * l[1], y[2] * l[2]];
        let dy1 = p[0] - p[1];
        let dy2 = p[0] - p[2];
        let ym = Matrix3::from_columns(&[dy1, dy2, dy1.cross(&dy2)]);
        let r = ym * xm_inv;
        let t = (p[0] + p[1] + p[2]) / 3.0 - r * x_mean;
        if !t.iter().all(|v| v.is_finite()) || !r.iter().all(|v| v.is_finite()) {
            continue;
        }
        out[count] = (r, t);
        count += 1;
    }
    (out, count)
}

/// Positive depth triples along unit bearings `y`; returns how many were
/// written.
fn p3p_depths(y: &[Vector3<f64>; 3], points: &[Point3<f64>; 3], depths: &mut [[f64; 3]; 4]) -> usize {
    if y.iter().any(|v| !v.iter().all(|c| c.is_finite())) {
        return 0;
    }
    let b12 = y[0].dot(&y[1]);
    let b13 = y[0].dot(&y[2]);
    let b23 = y[1].dot(&y[2]);
    let a12 = (points[0] - points[1]).norm_squared();
    let a13 = (points[0] - points[2]).norm_squared();
    let a23 = (points[1] - points[2]).norm_squared();
    let amax = a12.max(a13).max(a23);
    // Collinear or repeated world points: the triangle has no area.
    let area2 = (points[1] - points[0])
        .cross(&(points[2] - points[0]))
        .norm_squared();
    if not_above(area2, 1e-20 * amax * amax) {
        return 0;
    }
    // Normalise lengths for conditioning (depths scale back at the end).
    let (a12, a13, a23) = (a12 / amax, a13 / amax, a23 / amax);
    let m12 = Matrix3::new(1.0, -b12, 0.0, -b12, 1.0, 0.0, 0.0, 0.0, 0.0);
    let m13 = Matrix3::new(1.0, 0.0, -b13, 0.0, 0.0, 0.0, -b13, 0.0, 1.0);
    let m23 = Matrix3::new(0.0, 0.0, 0.0, 0.0, 1.0, -b23, 0.0, -b23, 1.0);
    let d1 = m12 * a23 - m23 * a12;
    let d2 = m13 * a23 - m23 * a13;
    let msum = m12 + m13 + m23;
    let asum = a12 + a13 + a23;

    // det(D1 + γ D2) = c0 + c1 γ + c2 γ² + c3 γ³.
    let c0 = d1.determinant();
    let c3 = d2.determinant();
    let mixed = |a: &Matrix3<f64>, b: &Matrix3<f64>| {
        // Σ_i det(a with column i taken from b).
        let mut s = 0.0;
        for i in 0..3 {
            let mut m = *a;
            m.set_column(i, &b.column(i));
            s += m.determinant();
        }
        s
    };
    let c1 = mixed(&d1, &d2);
    let c2 = mixed(&d2, &d1);
    // Take the first root (largest first) whose degenerate conic is clearly
    // a pair of planes; failing that, the one closest to being one.
    let (mut roots, nroots) = cubic_roots(c3, c2, c1, c0);
    roots[..nroots].sort_by(|a, b| b.total_cmp(a));
    // A root's score, its degenerate conic `d0`, its null vector `n` and basis `u`, `v`.
    type Candidate = (f64, Matrix3<f64>, Vector3<f64>, Vector3<f64>, Vector3<f64>);
    let mut best: Option<Candidate> = None;
    for &g in &roots[..nroots] {
        let d0 = d1 + d2 * g;
        let Some((n, u, v)) = null_and_basis(&d0) else {
            continue;
        };
        let q = plane_form(&d0, &u, &v);
        let score = -q.determinant() / d0.norm_squared().max(1e-300);
        if best.as_ref().is_none_or(|b| score > b.0) {
            best = Some((score, d0, n, u, v));
        }
        if score > 1e-6 {
            break;
        }
    }
    let Some((score, d0, n, u, v)) = best else {
        return 0;
    };
    // Directions w in span(u, v) with wᵀ D0 w = 0: the two planes span(n, w).
    let mut plane_dirs = [Vector3::zeros(); 2];
    let mut nplanes = 0;
    if score >= -1e-12 {
        let q = plane_form(&d0, &u, &v);
        let (dirs, nd) = quadratic_directions(q[(0, 0)], q[(0, 1)], q[(1, 1)]);
        for &(a, b) in &dirs[..nd] {
            plane_dirs[nplanes] = u * a + v * b;
            nplanes += 1;
        }
    }
    // The second homogeneous quadric restricted to each plane: use whichever
    // of D1, D2 is larger there (they are proportional on the solutions).
    let mut count = 0;
    let mut push = |lam: Vector3<f64>, count: &mut usize| {
        if *count >= 4 {
            return;
        }
        let mut lam = lam;
        if !polish_depths(&mut lam, [b12, b13, b23], [a12, a13, a23]) {
            return;
        }
        if lam.iter().any(|&l| not_above(l, 0.0)) {
            return;
        }
        // Skip duplicates (a double root seen from both planes).
        for d in depths.iter().take(*count) {
            if (Vector3::from(*d) - lam).norm() < 1e-9 * lam.norm() {
                return;
            }
        }
        depths[*count] = [lam[0], lam[1], lam[2]];
        *count += 1;
    };
    for w in &plane_dirs[..nplanes] {
        let g1 = plane_form(&d1, &n, w);
        let g2 = plane_form(&d2, &n, w);
        let g = if g1.norm_squared() >= g2.norm_squared() {
            g1
        } else {
            g2
        };
        let (dirs, nd) = quadratic_directions(g[(0, 0)], g[(0, 1)], g[(1, 1)]);
        for &(a, b) in &dirs[..nd] {
            let dir = n * a + w * b;
            let s = dir.dot(&(msum * dir));
            if not_above(s, 0.0) {
                continue;
            }
            let mut lam = dir * (asum / s).sqrt();
            if lam.sum() < 0.0 {
                lam = -lam;
            }
            push(lam, &mut count);
        }
    }
    let scale = amax.sqrt();
    for d in depths.iter_mut().take(count) {
        for v in d.iter_mut() {
            *v *= scale;
        }
    }
    count
}

/// Null vector of a (near) rank-2 symmetric matrix and an orthonormal basis
/// of its orthogonal complement.
fn null_and_basis(m: &Matrix3<f64>) -> Option<(Vector3<f64>, Vector3<f64>, Vector3<f64>)> {
    let r = [m.row(0).transpose(), m.row(1).transpose(), m.row(2).transpose()];
    let c = [r[0].cross(&r[1]), r[0].cross(&r[2]), r[1].cross(&r[2])];
    let n = *c
        .iter()
        .max_by(|a, b| a.norm_squared().total_cmp(&b.norm_squared()))?;
    let nn = n.norm();
    if not_above(nn, 0.0) || !nn.is_finite() {
        return None;
    }
    let n = n / nn;
    let helper = if n.x.abs() < 0.6 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let u = n.cross(&helper).normalize();
    let v = n.cross(&u);
    Some((n, u, v))
}

/// The 2×2 form `[a b]ᵀ M [a b]` on the plane spanned by `a`, `b`.
fn plane_form(m: &Matrix3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> Matrix2<f64> {
    let ma = m * a;
    let mb = m * b;
    let ab = a.dot(&mb);
    Matrix2::new(a.dot(&ma), ab, ab, b.dot(&mb))
}

/// Directions `(a, b)` with `q11 a² + 2 q12 a b + q22 b² = 0`.
fn quadratic_directions(q11: f64, q12: f64, q22: f64) -> ([(f64, f64); 2], usize) {
    let flip = q11.abs() < q22.abs();
    let (roots, n) = if flip {
        quadratic_roots(q22, 2.0 * q12, q11)
    } else {
        quadratic_roots(q11, 2.0 * q12, q22)
    };
    let dir = |r: f64| if flip { (1.0, r) } else { (r, 1.0) };
    ([dir(roots[0]), dir(roots[1])], n)
}

/// Gauss–Newton on `λi² + λj² − 2 bij λi λj = aij`; false if it diverges.
fn polish_depths(lam: &mut Vector3<f64>, b: [f64; 3], a: [f64; 3]) -> bool {
    let [b12, b13, b23] = b;
    let [a12, a13, a23] = a;
    let residual = |l: &Vector3<f64>| {
        Vector3::new(
            l[0] * l[0] + l[1] * l[1] - 2.0 * b12 * l[0] * l[1] - a12,
            l[0] * l[0] + l[2] * l[2] - 2.0 * b13 * l[0] * l[2] - a13,
            l[1] * l[1] + l[2] * l[2] - 2.0 * b23 * l[1] * l[2] - a23,
        )
    };
    let mut r = residual(lam);
    for _ in 0..5 {
        if r.norm_squared() < 1e-26 {
            break;
        }
        let l = *lam;
        let j = Matrix3::new(
            2.0 * (l[0] - b12 * l[1]),
            2.0 * (l[1] - b12 * l[0]),
            0.0,
            2.0 * (l[0] - b13 * l[2]),
            0.0,
            2.0 * (l[2] - b13 * l[0]),
            0.0,
            2.0 * (l[1] - b23 * l[2]),
            2.0 * (l[2] - b23 * l[1]),
        );
        let Some(jinv) = j.try_inverse() else {
            break;
        };
        let step = jinv * r;
        let next = l - step;
        let rn = residual(&next);
        if rn.norm_squared() < r.norm_squared() {
            *lam = next;
            r = rn;
        } else {
            break;
        }
    }
    // Accept only triples that satisfy the side equations (lengths are
    // normalised so that the longest side is 1).
    r.iter().all(|v| v.is_finite()) && r.amax() < 1e-6
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::UnitQuaternion;
    use proptest::prelude::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn random_problem(rng: &mut ChaCha8Rng) -> (Rigid3, [Vector3<f64>; 3], [Point3<f64>; 3]) {
        let pose = Rigid3::new(
            UnitQuaternion::from_scaled_axis(Vector3::new(
                rng.random_range(-3.0..3.0),
                rng.random_range(-3.0..3.0),
                rng.random_range(-3.0..3.0),
            )),
            Vector3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            ),
        );
        let inv = pose.inverse();
        let mut b = [Vector3::zeros(); 3];
        let mut p = [Point3::origin(); 3];
        for i in 0..3 {
            let cam = Point3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(2.0..8.0),
            );
            b[i] = cam.coords;
            p[i] = inv.transform_point(&cam);
        }
        (pose, b, p)
    }

    fn closest_error(sols: &[Rigid3], truth: &Rigid3) -> (f64, f64) {
        sols.iter()
            .map(|s| {
                (
                    s.rotation_angle_to(truth),
                    (s.translation - truth.translation).norm(),
                )
            })
            .min_by(|a, b| (a.0 + a.1).total_cmp(&(b.0 + b.1)))
            .unwrap_or((f64::INFINITY, f64::INFINITY))
    }

    #[test]
    fn recovers_random_poses() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut worst: f64 = 0.0;
        for _ in 0..2000 {
            let (pose, b, p) = random_problem(&mut rng);
            let mut sols = Vec::new();
            let n = p3p(&b, &p, &mut sols);
            assert!((1..=4).contains(&n));
            let (dr, dt) = closest_error(&sols, &pose);
            worst = worst.max(dr).max(dt);
            // Every solution reprojects the three points exactly.
            for s in &sols {
                for i in 0..3 {
                    let c = s.transform_point(&p[i]);
                    assert!(c.z > 0.0);
                    assert!((c.coords.normalize() - b[i].normalize()).norm() < 1e-6);
                }
            }
        }
        assert!(worst < 1e-6, "worst error {worst}");
    }

    #[test]
    fn noisy_bearings_give_a_nearby_pose() {
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        for _ in 0..200 {
            let (pose, mut b, p) = random_problem(&mut rng);
            for v in &mut b {
                *v = v.normalize()
                    + Vector3::new(rng.random_range(-1e-4..1e-4), rng.random_range(-1e-4..1e-4), 0.0);
            }
            let mut sols = Vec::new();
            p3p(&b, &p, &mut sols);
            let (dr, _) = closest_error(&sols, &pose);
            // Three-point poses amplify noise; most stay close.
            assert!(dr < 0.2, "rotation error {dr}");
        }
    }

    #[test]
    fn collinear_points_give_nothing() {
        let b = [
            Vector3::new(0.0, 0.0, 1.0),
            Vector3::new(0.1, 0.0, 1.0),
            Vector3::new(0.2, 0.0, 1.0),
        ];
        let p = [
            Point3::new(0.0, 0.0, 5.0),
            Point3::new(1.0, 0.0, 5.0),
            Point3::new(2.0, 0.0, 5.0),
        ];
        let mut sols = Vec::new();
        assert_eq!(p3p(&b, &p, &mut sols), 0);
        let p = [
            Point3::new(0.0, 0.0, 5.0),
            Point3::new(0.0, 0.0, 5.0),
            Point3::new(2.0, 0.0, 5.0),
        ];
        assert_eq!(p3p(&b, &p, &mut sols), 0);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]
        #[test]
        fn prop_exact_solution_is_found(seed in 0u64..u64::MAX) {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let (pose, b, p) = random_problem(&mut rng);
            let mut sols = Vec::new();
            p3p(&b, &p, &mut sols);
            let (dr, dt) = closest_error(&sols, &pose);
            prop_assert!(dr < 1e-5 && dt < 1e-5, "dr {} dt {}", dr, dt);
        }
    }
}
