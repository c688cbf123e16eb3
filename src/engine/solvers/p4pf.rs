//! P4Pf: pose and focal length from four points, principal point known
//! (square pixels, zero skew).
//!
//! Formulation (the "compact" one of Larsson et al., ICCV 2017, and of
//! Kukelova et al., CVPR 2016; written from the formulation, not their code).
//! Write the camera as `P = diag(1, 1, w)·[R t]` up to scale, `w = 1/f`, on
//! image points centred on the principal point. Each point gives one equation
//! in the first two rows only, `v·(P1·X) − u·(P2·X) = 0`: their eight entries
//! lie in a 4-dimensional null space `P1, P2 = N c`, `c = (x, y, z, 1)`. The
//! remaining equation per point, `u·(P3·X) = P1·X`, fixes the third row
//! linearly, `P3 = D c`. What is left are four quadrics in `(x, y, z)`: rows
//! one and two orthogonal and of equal norm, row three orthogonal to both.
//! Multiplying them by `{1, x, y, z}` gives 16 equations in the 20 monomials
//! of degree ≤ 3 whose solution space has dimension 4, spanned by the monomial
//! vectors of the solutions; eliminating the 16 others leaves the 4×4 action
//! matrix of `x` on the basis `{1, x, y, z}`, whose real eigenvectors are the
//! solutions.

use nalgebra::{Matrix3, Matrix4, Point3, Rotation3, SMatrix, Vector2, Vector3, Vector4};

use super::PoseFocal;
use super::poly::real_quartic_roots;
use crate::engine::cmp::not_above;
use crate::engine::geometry::Rigid3;

/// Monomials of degree ≤ 3 in (x, y, z) as exponent triples; the last four
/// are the basis `1, x, y, z`, the other 16 are eliminated.
const MONOMIALS: [[u8; 3]; 20] = [
    [3, 0, 0],
    [2, 1, 0],
    [2, 0, 1],
    [1, 2, 0],
    [1, 1, 1],
    [1, 0, 2],
    [0, 3, 0],
    [0, 2, 1],
    [0, 1, 2],
    [0, 0, 3],
    [2, 0, 0],
    [1, 1, 0],
    [1, 0, 1],
    [0, 2, 0],
    [0, 1, 1],
    [0, 0, 2],
    [0, 0, 0],
    [1, 0, 0],
    [0, 1, 0],
    [0, 0, 1],
];

const fn monomial_index(e: [u8; 3]) -> usize {
    let mut k = 0;
    while k < MONOMIALS.len() {
        let m = MONOMIALS[k];
        if m[0] == e[0] && m[1] == e[1] && m[2] == e[2] {
            return k;
        }
        k += 1;
    }
    panic!("degree ≤ 3")
}

/// Column of the product of `c_i c_j` (with `c = (x, y, z, 1)`) and the
/// shift monomial `{1, x, y, z}[shift]`, for `i ≤ j`.
const TEMPLATE_COLUMN: [[[usize; 4]; 4]; 4] = {
    let mut t = [[[0usize; 4]; 4]; 4];
    let mut shift = 0;
    while shift < 4 {
        let mut i = 0;
        while i < 4 {
            let mut j = i;
            while j < 4 {
                let mut e = [0u8; 3];
                if shift > 0 {
                    e[shift - 1] += 1;
                }
                if i < 3 {
                    e[i] += 1;
                }
                if j < 3 {
                    e[j] += 1;
                }
                t[shift][i][j] = monomial_index(e);
                j += 1;
            }
            i += 1;
        }
        shift += 1;
    }
    t
};

/// Poses and focal lengths (pixels) with `centred[i] = f·(x/z, y/z)` of
/// `R·points[i] + t`, all four points in front, appended to `out`. `centred`
/// are pixel coordinates minus the principal point. Returns how many.
pub fn p4pf(centred: &[Vector2<f64>; 4], points: &[Point3<f64>; 4], out: &mut Vec<PoseFocal>) -> usize {
    let start = out.len();
    // Normalise both sides for conditioning.
    let mean = points.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / 4.0;
    let sw = (points
        .iter()
        .map(|p| (p.coords - mean).norm_squared())
        .sum::<f64>()
        / 4.0)
        .sqrt();
    let si = (centred.iter().map(|u| u.norm_squared()).sum::<f64>() / 4.0).sqrt();
    if not_above(sw, 0.0) || not_above(si, 0.0) || !sw.is_finite() || !si.is_finite() {
        return 0;
    }
    let xh: [Vector4<f64>; 4] = std::array::from_fn(|i| {
        let p = (points[i].coords - mean) / sw;
        Vector4::new(p.x, p.y, p.z, 1.0)
    });
    let uv: [Vector2<f64>; 4] = std::array::from_fn(|i| centred[i] / si);

    // Null space of the 4×8 system in (P1, P2).
    let mut a = SMatrix::<f64, 4, 8>::zeros();
    for i in 0..4 {
        for j in 0..4 {
            a[(i, j)] = -uv[i].y * xh[i][j];
            a[(i, 4 + j)] = uv[i].x * xh[i][j];
        }
    }
    let Some(null) = null_space_4x8(&a) else {
        return 0;
    };
    let n1 = null.fixed_view::<4, 4>(0, 0).into_owned();
    let n2 = null.fixed_view::<4, 4>(4, 0).into_owned();

    // Third row: for each point the better-conditioned of u·(P3·X) = P1·X
    // and v·(P3·X) = P2·X.
    let mut b = Matrix4::zeros();
    let mut c = Matrix4::zeros();
    for i in 0..4 {
        let (coef, rows) = if uv[i].x.abs() >= uv[i].y.abs() {
            (uv[i].x, &n1)
        } else {
            (uv[i].y, &n2)
        };
        b.set_row(i, &(xh[i] * coef).transpose());
        c.set_row(i, &(xh[i].transpose() * rows));
    }
    let Some(d) = b.lu().solve(&c) else {
        return 0;
    };

    // Rotation parts as 3×4 maps of c.
    let m1 = n1.fixed_view::<3, 4>(0, 0).into_owned();
    let m2 = n2.fixed_view::<3, 4>(0, 0).into_owned();
    let m3 = d.fixed_view::<3, 4>(0, 0).into_owned();
    let sym = |q: Matrix4<f64>| (q + q.transpose()) * 0.5;
    let quadrics = [
        sym(m1.transpose() * m2),
        m1.transpose() * m1 - m2.transpose() * m2,
        sym(m1.transpose() * m3),
        sym(m2.transpose() * m3),
    ];

    // The 16×20 template: quadric k times monomial {1, x, y, z}.
    let mut tmpl = [[0.0f64; 20]; 16];
    for (k, q) in quadrics.iter().enumerate() {
        for shift in 0..4 {
            let row = &mut tmpl[4 * k + shift];
            for i in 0..4 {
                for j in i..4 {
                    let coef = if i == j { q[(i, i)] } else { 2.0 * q[(i, j)] };
                    row[TEMPLATE_COLUMN[shift][i][j]] += coef;
                }
            }
        }
    }
    // Eliminate the 16 non-basis monomials (Gaussian elimination with
    // partial pivoting), then back-substitute only the rows of x², xy, xz:
    // monomial m = −Σ_b elim[m][b]·b over the basis b = (1, x, y, z).
    for col in 0..16 {
        let mut piv = col;
        for r in col + 1..16 {
            if tmpl[r][col].abs() > tmpl[piv][col].abs() {
                piv = r;
            }
        }
        if not_above(tmpl[piv][col].abs(), 1e-12) {
            return 0;
        }
        tmpl.swap(col, piv);
        let (head, tail) = tmpl.split_at_mut(col + 1);
        let pivot_row = &head[col];
        let inv = 1.0 / pivot_row[col];
        for row in tail.iter_mut() {
            let f = row[col] * inv;
            if f != 0.0 {
                for (r, p) in row[col..].iter_mut().zip(&pivot_row[col..]) {
                    *r -= f * p;
                }
            }
        }
    }
    // Back substitution for unknowns 15 down to 10 (x² is column 10).
    let mut sol = [[0.0f64; 4]; 16];
    for m in (10..16).rev() {
        for b in 0..4 {
            let mut v = tmpl[m][16 + b];
            for c in m + 1..16 {
                v -= tmpl[m][c] * sol[c][b];
            }
            sol[m][b] = v / tmpl[m][m];
        }
    }
    // The basis columns are ordered (1, x, y, z) = columns 16..20.
    let row_of = |m: usize| -> Vector4<f64> { -Vector4::new(sol[m][0], sol[m][1], sol[m][2], sol[m][3]) };
    let mut action = Matrix4::zeros();
    action[(0, 1)] = 1.0;
    action.set_row(1, &row_of(10).transpose());
    action.set_row(2, &row_of(11).transpose());
    action.set_row(3, &row_of(12).transpose());
    if !action.iter().all(|v| v.is_finite()) {
        return 0;
    }

    // Eigenvalues: real roots of the characteristic polynomial
    // (Faddeev–LeVerrier), much cheaper than a Schur decomposition here.
    let a1 = action;
    let c3 = -a1.trace();
    let a2 = a1 * (a1 + Matrix4::identity() * c3);
    let c2 = -a2.trace() / 2.0;
    let a3 = a1 * (a2 + Matrix4::identity() * c2);
    let c1 = -a3.trace() / 3.0;
    let a4 = a1 * (a3 + Matrix4::identity() * c1);
    let c0 = -a4.trace() / 4.0;
    let mut eigenvalues = Vec::with_capacity(4);
    real_quartic_roots(c3, c2, c1, c0, &mut eigenvalues);
    for lambda in eigenvalues {
        // Eigenvector (1, x, y, z) of the action of x: the first row gives
        // x = λ, rows 1–3 of (A − λI) e = 0 give (y, z) by least squares.
        let m = action - Matrix4::identity() * lambda;
        let mut ata = nalgebra::Matrix2::zeros();
        let mut atb = Vector2::zeros();
        for r in 1..4 {
            let row = Vector2::new(m[(r, 2)], m[(r, 3)]);
            ata += row * row.transpose();
            atb -= row * (m[(r, 0)] + m[(r, 1)] * lambda);
        }
        let Some(yz) = ata.try_inverse().map(|inv| inv * atb) else {
            continue;
        };
        let cvec = Vector4::new(lambda, yz.x, yz.y, 1.0);
        if let Some(pf) = extract(&n1, &n2, &d, &cvec, &xh, sw, si, &mean)
            && let Some(pf) = polish(pf, centred, points)
        {
            out.push(pf);
        }
    }
    out.len() - start
}

/// The camera of one solution, in the caller's units; `None` if it is not
/// a proper camera with every point in front.
#[allow(clippy::too_many_arguments)]
fn extract(
    n1: &Matrix4<f64>,
    n2: &Matrix4<f64>,
    d: &Matrix4<f64>,
    c: &Vector4<f64>,
    xh: &[Vector4<f64>; 4],
    sw: f64,
    si: f64,
    mean: &Vector3<f64>,
) -> Option<PoseFocal> {
    let (mut p1, mut p2, mut p3) = (n1 * c, n2 * c, d * c);
    let (a1, a2, a3) = (p1.xyz(), p2.xyz(), p3.xyz());
    let (l1, l2) = (a1.norm(), a2.norm());
    if not_above(l1, 0.0) || not_above(l2, 0.0) {
        return None;
    }
    // The system is overdetermined by one, so with noise no eigenvector
    // satisfies all four constraints; the polish below settles them.
    let s = 0.5 * (l1 + l2);
    if a3.dot(&a1.cross(&a2)) < 0.0 {
        p1 = -p1;
        p2 = -p2;
        p3 = -p3;
    }
    let r1 = p1.xyz() / l1;
    let r2 = p2.xyz() / l2;
    let e = r1.dot(&r2);
    let r1o = (r1 - r2 * (0.5 * e)).normalize();
    let r2o = (r2 - r1 * (0.5 * e)).normalize();
    let r3 = r1o.cross(&r2o);
    let w = p3.xyz().dot(&r3) / s;
    if not_above(w, 0.0) || !w.is_finite() {
        return None;
    }
    let t = Vector3::new(p1[3] / s, p2[3] / s, p3[3] / (w * s));
    let r = nalgebra::Matrix3::from_rows(&[r1o.transpose(), r2o.transpose(), r3.transpose()]);
    for x in xh {
        if r3.dot(&x.xyz()) + t.z <= 0.0 {
            return None;
        }
    }
    let rotation = super::quaternion_from_matrix(&r);
    let translation = t * sw - rotation * mean;
    let focal = si / w;
    if !translation.iter().all(|v| v.is_finite()) || !focal.is_finite() {
        return None;
    }
    Some(PoseFocal {
        cam_from_world: Rigid3::new(rotation, translation),
        focal,
    })
}

/// Gauss–Newton on the eight reprojection residuals of the four points
/// (seven unknowns): with noisy points the algebraic solution is only close,
/// and this makes it the least-squares camera of the sample. Fixed size, no
/// allocation: it runs for every hypothesis.
/// Gauss–Newton steps per solution (two reach the least-squares camera of
/// the sample closely, which RANSAC's sample-consistency test relies on).
const POLISH_ITERATIONS: usize = 2;

fn polish(pf: PoseFocal, centred: &[Vector2<f64>; 4], points: &[Point3<f64>; 4]) -> Option<PoseFocal> {
    let mut r = pf.cam_from_world.rotation_matrix();
    let mut t = pf.cam_from_world.translation;
    let mut f = pf.focal;
    let cost_of = |r: &Matrix3<f64>, t: &Vector3<f64>, f: f64| -> f64 {
        let mut c = 0.0;
        for (u, x) in centred.iter().zip(points) {
            let xc = r * x.coords + t;
            if not_above(xc.z, 0.0) {
                return f64::INFINITY;
            }
            c += (Vector2::new(f * xc.x / xc.z, f * xc.y / xc.z) - u).norm_squared();
        }
        c
    };
    let mut cost = cost_of(&r, &t, f);
    if !cost.is_finite() {
        return None;
    }
    for _ in 0..POLISH_ITERATIONS {
        let mut a = SMatrix::<f64, 7, 7>::zeros();
        let mut g = SMatrix::<f64, 7, 1>::zeros();
        for (u, x) in centred.iter().zip(points) {
            let rx = r * x.coords;
            let xc = rx + t;
            let iz = 1.0 / xc.z;
            let (xn, yn) = (xc.x * iz, xc.y * iz);
            let res = [f * xn - u.x, f * yn - u.y];
            let du = Vector3::new(f * iz, 0.0, -f * xn * iz);
            let dv = Vector3::new(0.0, f * iz, -f * yn * iz);
            for (k, d) in [du, dv].iter().enumerate() {
                let dw = rx.cross(d);
                let j = SMatrix::<f64, 7, 1>::from_column_slice(&[
                    dw.x,
                    dw.y,
                    dw.z,
                    d.x,
                    d.y,
                    d.z,
                    if k == 0 { xn } else { yn },
                ]);
                a += j * j.transpose();
                g += j * res[k];
            }
        }
        if g.amax() < 1e-12 * (1.0 + f) {
            break;
        }
        for i in 0..7 {
            a[(i, i)] *= 1.0 + 1e-9;
        }
        let Some(ch) = a.cholesky() else {
            break;
        };
        let step = -ch.solve(&g);
        let rn = Rotation3::new(Vector3::new(step[0], step[1], step[2])).into_inner() * r;
        let tn = t + Vector3::new(step[3], step[4], step[5]);
        let fnew = f + step[6];
        let cn = if fnew > 0.0 {
            cost_of(&rn, &tn, fnew)
        } else {
            f64::INFINITY
        };
        if cn < cost {
            (r, t, f, cost) = (rn, tn, fnew, cn);
        } else {
            break;
        }
    }
    let rotation = super::quaternion_from_matrix(&r);
    (f > 0.0 && f.is_finite()).then(|| PoseFocal {
        cam_from_world: Rigid3::new(rotation, t),
        focal: f,
    })
}

/// A basis (8×4) of the null space of a rank-4 4×8 matrix, by Gauss–Jordan
/// elimination with full pivoting; `None` when the rank is below 4.
fn null_space_4x8(a: &SMatrix<f64, 4, 8>) -> Option<SMatrix<f64, 8, 4>> {
    let mut m = *a;
    let mut cols: [usize; 8] = std::array::from_fn(|i| i);
    let scale = m.amax();
    if not_above(scale, 0.0) {
        return None;
    }
    for k in 0..4 {
        // Full pivot over the remaining block.
        let (mut pi, mut pj, mut best) = (k, k, 0.0);
        for i in k..4 {
            for j in k..8 {
                let v = m[(i, cols[j])].abs();
                if v > best {
                    (pi, pj, best) = (i, j, v);
                }
            }
        }
        if best <= 1e-10 * scale {
            return None;
        }
        m.swap_rows(k, pi);
        cols.swap(k, pj);
        let pc = cols[k];
        let inv = 1.0 / m[(k, pc)];
        for j in 0..8 {
            m[(k, j)] *= inv;
        }
        for i in 0..4 {
            if i != k {
                let f = m[(i, pc)];
                if f != 0.0 {
                    for j in 0..8 {
                        m[(i, j)] -= f * m[(k, j)];
                    }
                }
            }
        }
    }
    let mut null = SMatrix::<f64, 8, 4>::zeros();
    for (q, &free) in cols[4..].iter().enumerate() {
        null[(free, q)] = 1.0;
        for k in 0..4 {
            null[(cols[k], q)] = -m[(k, free)];
        }
    }
    Some(null)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::UnitQuaternion;
    use proptest::prelude::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn random_problem(rng: &mut ChaCha8Rng) -> (Rigid3, f64, [Vector2<f64>; 4], [Point3<f64>; 4]) {
        let pose = Rigid3::new(
            UnitQuaternion::from_scaled_axis(Vector3::new(
                rng.random_range(-3.0..3.0),
                rng.random_range(-3.0..3.0),
                rng.random_range(-3.0..3.0),
            )),
            Vector3::new(
                rng.random_range(-2.0..2.0),
                rng.random_range(-2.0..2.0),
                rng.random_range(-2.0..2.0),
            ),
        );
        let f = rng.random_range(200.0..3000.0);
        let inv = pose.inverse();
        let mut u = [Vector2::zeros(); 4];
        let mut p = [Point3::origin(); 4];
        for i in 0..4 {
            let cam = Point3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-0.7..0.7),
                rng.random_range(2.0..6.0),
            );
            u[i] = Vector2::new(f * cam.x / cam.z, f * cam.y / cam.z);
            p[i] = inv.transform_point(&cam);
        }
        (pose, f, u, p)
    }

    fn closest(sols: &[PoseFocal], pose: &Rigid3, f: f64) -> (f64, f64, f64) {
        sols.iter()
            .map(|s| {
                (
                    s.cam_from_world.rotation_angle_to(pose),
                    (s.cam_from_world.translation - pose.translation).norm(),
                    (s.focal - f).abs() / f,
                )
            })
            .min_by(|a, b| (a.0 + a.1 + a.2).total_cmp(&(b.0 + b.1 + b.2)))
            .unwrap_or((f64::INFINITY, f64::INFINITY, f64::INFINITY))
    }

    #[test]
    fn recovers_random_cameras() {
        let mut rng = ChaCha8Rng::seed_from_u64(21);
        let mut failures = 0;
        let trials = 2000;
        for _ in 0..trials {
            let (pose, f, u, p) = random_problem(&mut rng);
            let mut sols = Vec::new();
            p4pf(&u, &p, &mut sols);
            let (dr, dt, df) = closest(&sols, &pose, f);
            if !(dr < 1e-5 && dt < 1e-5 && df < 1e-5) {
                failures += 1;
            }
        }
        // A minimal solver is allowed rare numerical failures; RANSAC draws again.
        assert!(failures * 100 < trials, "{failures} failures in {trials}");
    }

    #[test]
    fn noisy_points_give_a_nearby_camera() {
        let mut rng = ChaCha8Rng::seed_from_u64(22);
        let mut good = 0;
        for _ in 0..200 {
            let (pose, f, mut u, p) = random_problem(&mut rng);
            for v in &mut u {
                *v += Vector2::new(rng.random_range(-0.5..0.5), rng.random_range(-0.5..0.5));
            }
            let mut sols = Vec::new();
            p4pf(&u, &p, &mut sols);
            for s in &sols {
                // A proper rotation: nalgebra's matrix conversion alone leaves
                // a non-unit quaternion for nearly orthonormal input.
                assert!((s.cam_from_world.rotation.quaternion().norm() - 1.0).abs() < 1e-12);
            }
            let (dr, _, df) = closest(&sols, &pose, f);
            if dr < 0.05 && df < 0.1 {
                good += 1;
            }
        }
        assert!(good > 160, "{good} of 200 close");
    }

    #[test]
    fn degenerate_inputs_give_nothing() {
        let mut sols = Vec::new();
        let u = [Vector2::new(0.0, 0.0); 4];
        let p = [
            Point3::new(0.0, 0.0, 5.0),
            Point3::new(1.0, 0.0, 5.0),
            Point3::new(0.0, 1.0, 5.0),
            Point3::new(1.0, 1.0, 6.0),
        ];
        assert_eq!(p4pf(&u, &p, &mut sols), 0);
        let u = [
            Vector2::new(1.0, 0.0),
            Vector2::new(2.0, 0.0),
            Vector2::new(3.0, 0.0),
            Vector2::new(4.0, 0.0),
        ];
        let p = [Point3::new(0.0, 0.0, 5.0); 4];
        assert_eq!(p4pf(&u, &p, &mut sols), 0);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(128))]
        #[test]
        fn prop_solutions_reproject(seed in 0u64..u64::MAX) {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let (_, _, u, p) = random_problem(&mut rng);
            let mut sols = Vec::new();
            p4pf(&u, &p, &mut sols);
            for s in &sols {
                prop_assert!(s.focal > 0.0);
                for pi in &p[..4] {
                    let c = s.cam_from_world.transform_point(pi);
                    prop_assert!(c.z > 0.0);
                }
            }
        }
    }
}
