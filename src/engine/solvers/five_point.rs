//! The five-point relative pose solver: every essential matrix consistent
//! with five correspondences (up to ten).
//!
//! Method (Nistér 2004, with the constraint formulation of Stewénius et al.):
//! 1. the five epipolar constraints `x2ᵀ E x1 = 0` leave a four-dimensional
//!    null space, `E = x·X + y·Y + z·Z + W` (orthonormal basis by Householder QR);
//! 2. `det E = 0` and `2 E Eᵀ E − tr(E Eᵀ) E = 0` give ten cubics in (x, y, z),
//!    twenty monomials; Gauss–Jordan elimination on the first ten columns;
//! 3. three differences of eliminated rows give a 3×3 matrix `B(z)` linear in
//!    x, y whose determinant is a degree-ten polynomial in z;
//! 4. its real roots (Sturm sequences, then bisection/Newton) give z, the null
//!    vector of `B(z)` gives x and y.
//!
//! Input are homogeneous image points (normalised coordinates `(x, y, 1)` or
//! bearing vectors; any positive scale). The essential matrix maps camera 1 to
//! an epipolar line of camera 2, `E = [t]× R` with `x_in_cam2 = R·x_in_cam1 + t`.

use nalgebra::{Matrix3, Vector3};

use super::sturm;

use crate::engine::cmp::not_above;

/// Why the five-point solver gave nothing.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FivePointError {
    #[error("the five-point solver needs exactly 5 correspondences, got {x1} and {x2}")]
    WrongCount { x1: usize, x2: usize },
    #[error("degenerate configuration: the epipolar constraints are not independent")]
    Degenerate,
}

/// Monomials of degree ≤ 3 in (x, y, z), in Nistér's order: the first ten are
/// eliminated, the last ten (`x z², x z, x, y z², y z, y, z³, z², z, 1`) remain.
const MONOMIALS: [(u8, u8, u8); 20] = [
    (3, 0, 0),
    (0, 3, 0),
    (2, 1, 0),
    (1, 2, 0),
    (2, 0, 1),
    (2, 0, 0),
    (0, 2, 1),
    (0, 2, 0),
    (1, 1, 1),
    (1, 1, 0),
    (1, 0, 2),
    (1, 0, 1),
    (1, 0, 0),
    (0, 1, 2),
    (0, 1, 1),
    (0, 1, 0),
    (0, 0, 3),
    (0, 0, 2),
    (0, 0, 1),
    (0, 0, 0),
];

const NONE: usize = usize::MAX;

const fn monomial_index(m: (u8, u8, u8)) -> usize {
    let mut i = 0;
    while i < 20 {
        let e = MONOMIALS[i];
        if e.0 == m.0 && e.1 == m.1 && e.2 == m.2 {
            return i;
        }
        i += 1;
    }
    NONE
}

/// The degree-1 monomials x, y, z, 1 (coefficient order of a linear form).
const LINEAR: [(u8, u8, u8); 4] = [(1, 0, 0), (0, 1, 0), (0, 0, 1), (0, 0, 0)];

/// `PRODUCT[i][j]`: index of monomial i times linear monomial j (NONE above degree 3).
const PRODUCT: [[usize; 4]; 20] = {
    let mut t = [[NONE; 4]; 20];
    let mut i = 0;
    while i < 20 {
        let a = MONOMIALS[i];
        let mut j = 0;
        while j < 4 {
            let b = LINEAR[j];
            if a.0 + a.1 + a.2 + b.0 + b.1 + b.2 <= 3 {
                t[i][j] = monomial_index((a.0 + b.0, a.1 + b.1, a.2 + b.2));
            }
            j += 1;
        }
        i += 1;
    }
    t
};

/// Where each linear monomial sits among the twenty.
const LINEAR_INDEX: [usize; 4] = [12, 15, 18, 19];

/// Indices of the monomials of degree ≤ 2 (those a linear form can multiply).
const QUADRATIC: [usize; 10] = [5, 7, 9, 11, 12, 14, 15, 17, 18, 19];

type Linear = [f64; 4];
type Cubic = [f64; 20];

fn mul_linear(a: &Linear, b: &Linear) -> Cubic {
    let mut out = [0.0; 20];
    for (i, &ai) in a.iter().enumerate() {
        if ai == 0.0 {
            continue;
        }
        let row = &PRODUCT[LINEAR_INDEX[i]];
        for (j, &bj) in b.iter().enumerate() {
            out[row[j]] += ai * bj;
        }
    }
    out
}

/// `a · b` for `a` of degree ≤ 2.
fn mul_quadratic_linear(a: &Cubic, b: &Linear, out: &mut Cubic) {
    for &i in &QUADRATIC {
        let ai = a[i];
        if ai == 0.0 {
            continue;
        }
        let row = &PRODUCT[i];
        for (j, &bj) in b.iter().enumerate() {
            out[row[j]] += ai * bj;
        }
    }
}

fn add(a: &Cubic, b: &Cubic, sa: f64, sb: f64) -> Cubic {
    let mut out = [0.0; 20];
    for k in 0..20 {
        out[k] = sa * a[k] + sb * b[k];
    }
    out
}

/// Orthonormal basis of the null space of five constraint rows (length 9),
/// by Householder QR of the 9×5 matrix whose columns are the rows.
/// `None` when the rows are (numerically) dependent.
fn null_space(rows: &[[f64; 9]; 5]) -> Option<[[f64; 9]; 4]> {
    // m[c][r]: column c (constraint c), entry r.
    let mut m = *rows;
    let mut vs = [[0.0f64; 9]; 5];
    let scale = rows.iter().flatten().fold(0.0f64, |a, &b| a.max(b.abs()));
    if not_above(scale, 0.0) || !scale.is_finite() {
        return None;
    }
    for k in 0..5 {
        let norm = (k..9).map(|r| m[k][r] * m[k][r]).sum::<f64>().sqrt();
        if norm <= 1e-10 * scale {
            return None;
        }
        let alpha = if m[k][k] > 0.0 { -norm } else { norm };
        let mut v = [0.0; 9];
        v[k..9].copy_from_slice(&m[k][k..9]);
        v[k] -= alpha;
        let vnorm = (k..9).map(|r| v[r] * v[r]).sum::<f64>().sqrt();
        if vnorm == 0.0 {
            return None;
        }
        for x in &mut v[k..9] {
            *x /= vnorm;
        }
        for col in m.iter_mut().skip(k) {
            let d: f64 = (k..9).map(|r| v[r] * col[r]).sum();
            for r in k..9 {
                col[r] -= 2.0 * d * v[r];
            }
        }
        vs[k] = v;
    }
    // Q = H0 H1 … H4; the null space is spanned by Q e5 … Q e8.
    let mut out = [[0.0; 9]; 4];
    for (c, basis) in out.iter_mut().enumerate() {
        let mut e = [0.0; 9];
        e[5 + c] = 1.0;
        for k in (0..5).rev() {
            let v = &vs[k];
            let d: f64 = (k..9).map(|r| v[r] * e[r]).sum();
            for r in k..9 {
                e[r] -= 2.0 * d * v[r];
            }
        }
        *basis = e;
    }
    Some(out)
}

/// Essential matrices (unit Frobenius norm) from exactly five correspondences,
/// appended to `out`; returns how many. Zero for a degenerate sample.
pub fn five_point_into(x1: &[Vector3<f64>], x2: &[Vector3<f64>], out: &mut Vec<Matrix3<f64>>) -> usize {
    if x1.len() != 5 || x2.len() != 5 {
        return 0;
    }
    let mut rows = [[0.0; 9]; 5];
    for k in 0..5 {
        let a = x1[k].normalize();
        let b = x2[k].normalize();
        for i in 0..3 {
            for j in 0..3 {
                rows[k][3 * i + j] = b[i] * a[j];
            }
        }
    }
    let Some(basis) = null_space(&rows) else {
        return 0;
    };
    // E as 3×3 linear forms in (x, y, z, 1).
    let mut e = [[[0.0; 4]; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            for (b, basis_vector) in basis.iter().enumerate() {
                e[i][j][b] = basis_vector[3 * i + j];
            }
        }
    }

    // Ten cubic constraints.
    let mut a = [[0.0f64; 20]; 10];
    // det E.
    let minor = |r1: usize, c1: usize, r2: usize, c2: usize| {
        add(
            &mul_linear(&e[r1][c1], &e[r2][c2]),
            &mul_linear(&e[r1][c2], &e[r2][c1]),
            1.0,
            -1.0,
        )
    };
    let m0 = minor(1, 1, 2, 2);
    let m1 = minor(1, 0, 2, 2);
    let m2 = minor(1, 0, 2, 1);
    let mut det = [0.0; 20];
    mul_quadratic_linear(&m0, &e[0][0], &mut det);
    let mut tmp = [0.0; 20];
    mul_quadratic_linear(&m1, &e[0][1], &mut tmp);
    det = add(&det, &tmp, 1.0, -1.0);
    let mut tmp = [0.0; 20];
    mul_quadratic_linear(&m2, &e[0][2], &mut tmp);
    a[0] = add(&det, &tmp, 1.0, 1.0);
    // N = 2 E Eᵀ − tr(E Eᵀ) I, then N E.
    let mut eet = [[[0.0; 20]; 3]; 3];
    for i in 0..3 {
        for j in i..3 {
            let mut s = [0.0; 20];
            for (eik, ejk) in e[i].iter().zip(&e[j]) {
                s = add(&s, &mul_linear(eik, ejk), 1.0, 1.0);
            }
            eet[i][j] = s;
            eet[j][i] = s;
        }
    }
    let trace = add(&add(&eet[0][0], &eet[1][1], 1.0, 1.0), &eet[2][2], 1.0, 1.0);
    let mut n = [[[0.0; 20]; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            n[i][j] = if i == j {
                add(&eet[i][j], &trace, 2.0, -1.0)
            } else {
                add(&eet[i][j], &eet[i][j], 1.0, 1.0)
            };
        }
    }
    for i in 0..3 {
        for j in 0..3 {
            let mut c = [0.0; 20];
            for k in 0..3 {
                mul_quadratic_linear(&n[i][k], &e[k][j], &mut c);
            }
            a[1 + 3 * i + j] = c;
        }
    }

    // Gauss–Jordan on the first ten columns, partial pivoting.
    let scale = a.iter().flatten().fold(0.0f64, |m, &v| m.max(v.abs()));
    if not_above(scale, 0.0) || !scale.is_finite() {
        return 0;
    }
    for col in 0..10 {
        let (piv, best) = (col..10)
            .map(|r| (r, a[r][col].abs()))
            .fold((col, -1.0), |acc, x| if x.1 > acc.1 { x } else { acc });
        if best <= 1e-13 * scale {
            return 0;
        }
        a.swap(col, piv);
        let inv = 1.0 / a[col][col];
        for v in a[col].iter_mut().skip(col) {
            *v *= inv;
        }
        let pivot_row = a[col];
        for (r, row) in a.iter_mut().enumerate() {
            if r == col {
                continue;
            }
            let f = row[col];
            if f == 0.0 {
                continue;
            }
            for c in col..20 {
                row[c] -= f * pivot_row[c];
            }
        }
    }

    // B(z): rows ⟨x²z⟩ − z⟨x²⟩, ⟨y²z⟩ − z⟨y²⟩, ⟨xyz⟩ − z⟨xy⟩ (ascending powers of z).
    let mut bx = [[0.0; 4]; 3];
    let mut by = [[0.0; 4]; 3];
    let mut bc = [[0.0; 5]; 3];
    for (k, &(r1, r2)) in [(4usize, 5usize), (6, 7), (8, 9)].iter().enumerate() {
        let (p, q) = (&a[r1], &a[r2]);
        bx[k] = [p[12], p[11] - q[12], p[10] - q[11], -q[10]];
        by[k] = [p[15], p[14] - q[15], p[13] - q[14], -q[13]];
        bc[k] = [p[19], p[18] - q[19], p[17] - q[18], p[16] - q[17], -q[16]];
    }
    // det B = bx0 (by1 bc2 − bc1 by2) − by0 (bx1 bc2 − bc1 bx2) + bc0 (bx1 by2 − by1 bx2).
    let cof0 = sturm::sub(&sturm::mul(&by[1], &bc[2]), &sturm::mul(&bc[1], &by[2]));
    let cof1 = sturm::sub(&sturm::mul(&bx[1], &bc[2]), &sturm::mul(&bc[1], &bx[2]));
    let cof2 = sturm::sub(&sturm::mul(&bx[1], &by[2]), &sturm::mul(&by[1], &bx[2]));
    let det_b = sturm::add(
        &sturm::sub(&sturm::mul(&bx[0], &cof0), &sturm::mul(&by[0], &cof1)),
        &sturm::mul(&bc[0], &cof2),
    );

    let before = out.len();
    for z in sturm::real_roots(&det_b) {
        let row = |k: usize| {
            Vector3::new(
                sturm::eval(&bx[k], z),
                sturm::eval(&by[k], z),
                sturm::eval(&bc[k], z),
            )
        };
        let (r0, r1, r2) = (row(0), row(1), row(2));
        let candidates = [r0.cross(&r1), r0.cross(&r2), r1.cross(&r2)];
        let v = candidates.iter().copied().fold(Vector3::zeros(), |best, c| {
            if c.norm_squared() > best.norm_squared() {
                c
            } else {
                best
            }
        });
        if v.z.abs() <= 1e-12 * v.norm() || !v.z.is_finite() {
            continue;
        }
        let (x, y) = (v.x / v.z, v.y / v.z);
        let mut em = Matrix3::zeros();
        for i in 0..3 {
            for j in 0..3 {
                let f = &e[i][j];
                em[(i, j)] = f[0] * x + f[1] * y + f[2] * z + f[3];
            }
        }
        let norm = em.norm();
        if norm > 0.0 && norm.is_finite() {
            out.push(em / norm);
        }
    }
    out.len() - before
}

/// Essential matrices from exactly five correspondences (homogeneous points
/// or bearing vectors). An empty answer is [`FivePointError::Degenerate`].
pub fn five_point(x1: &[Vector3<f64>], x2: &[Vector3<f64>]) -> Result<Vec<Matrix3<f64>>, FivePointError> {
    if x1.len() != 5 || x2.len() != 5 {
        return Err(FivePointError::WrongCount {
            x1: x1.len(),
            x2: x2.len(),
        });
    }
    let mut out = Vec::with_capacity(10);
    five_point_into(x1, x2, &mut out);
    if out.is_empty() {
        Err(FivePointError::Degenerate)
    } else {
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::geometry::essential_from_pose;
    use crate::engine::solvers::test_support::{RelativeProblem, random_relative_problem};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn best_match(candidates: &[Matrix3<f64>], truth: &Matrix3<f64>) -> f64 {
        let t = truth / truth.norm();
        candidates
            .iter()
            .map(|e| (e - t).norm().min((e + t).norm()))
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn recovers_the_true_essential_matrix() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for _ in 0..200 {
            let RelativeProblem {
                cam2_from_cam1,
                x1,
                x2,
                ..
            } = random_relative_problem(&mut rng, 5, 0.0);
            let truth = essential_from_pose(&cam2_from_cam1);
            let sols = five_point(&x1, &x2).unwrap();
            assert!(sols.len() <= 10);
            assert!(best_match(&sols, &truth) < 1e-5, "{}", best_match(&sols, &truth));
            for e in &sols {
                // Every solution satisfies the five constraints and is essential.
                for k in 0..5 {
                    assert!((x2[k].normalize().transpose() * e * x1[k].normalize())[0].abs() < 1e-8);
                }
                let svd = e.svd(false, false);
                let s = svd.singular_values;
                let mut s: Vec<f64> = s.iter().copied().collect();
                s.sort_by(|a, b| b.partial_cmp(a).unwrap());
                assert!((s[0] - s[1]).abs() < 1e-3 && s[2] < 1e-3, "{s:?}");
            }
        }
    }

    #[test]
    fn success_rate_on_many_problems() {
        // Measured on 20 000 problems: 99.5 % within 1e-6 of the truth,
        // 99.985 % within 1e-2 (the rest are ill-conditioned roots).
        let mut rng = ChaCha8Rng::seed_from_u64(99);
        let (mut precise, mut found) = (0, 0);
        let n = 4000;
        for _ in 0..n {
            let p = random_relative_problem(&mut rng, 5, 0.0);
            let truth = essential_from_pose(&p.cam2_from_cam1);
            let b = five_point(&p.x1, &p.x2).map_or(f64::INFINITY, |s| best_match(&s, &truth));
            precise += usize::from(b < 1e-6);
            found += usize::from(b < 1e-2);
        }
        assert!(precise as f64 >= 0.99 * n as f64, "{precise}/{n}");
        assert!(found as f64 >= 0.998 * n as f64, "{found}/{n}");
    }

    #[test]
    fn noisy_points_give_a_close_answer() {
        // 0.5 px of noise at f = 1000 px on five points: the minimal solution is
        // only as good as the five points allow, so check the median.
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        let mut errors = Vec::new();
        for _ in 0..100 {
            let p = random_relative_problem(&mut rng, 5, 0.5 / 1000.0);
            let truth = essential_from_pose(&p.cam2_from_cam1);
            let sols = five_point(&p.x1, &p.x2).unwrap();
            errors.push(best_match(&sols, &truth));
        }
        errors.sort_by(|a, b| a.partial_cmp(b).unwrap());
        assert!(errors[50] < 0.1, "median {}", errors[50]);
    }

    #[test]
    fn degenerate_samples_are_refused() {
        let x = vec![Vector3::new(0.1, 0.2, 1.0); 5];
        assert_eq!(five_point(&x, &x), Err(FivePointError::Degenerate));
        assert!(matches!(
            five_point(&x[..4], &x[..4]),
            Err(FivePointError::WrongCount { .. })
        ));
    }
}
