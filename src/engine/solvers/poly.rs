//! Real roots of low-degree polynomials, for the minimal solvers.

/// Real roots of `a x² + b x + c`, appended to `out`; handles `a = 0`.
/// A slightly negative discriminant (within rounding of the coefficients)
/// counts as a double root.
pub fn real_quadratic_roots(a: f64, b: f64, c: f64, out: &mut Vec<f64>) {
    let (r, n) = quadratic_roots(a, b, c);
    out.extend_from_slice(&r[..n]);
}

/// [`real_quadratic_roots`] without allocation: the roots and their number.
pub fn quadratic_roots(a: f64, b: f64, c: f64) -> ([f64; 2], usize) {
    let scale = a.abs().max(b.abs()).max(c.abs());
    if scale == 0.0 || !scale.is_finite() {
        return ([0.0; 2], 0);
    }
    if a.abs() <= 1e-14 * scale {
        if b.abs() > 1e-14 * scale {
            return ([-c / b, 0.0], 1);
        }
        return ([0.0; 2], 0);
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        if disc > -1e-12 * b.mul_add(b, (4.0 * a * c).abs()) {
            return ([-b / (2.0 * a), 0.0], 1);
        }
        return ([0.0; 2], 0);
    }
    // Numerically stable pair: q = -(b + sign(b) √disc) / 2.
    let q = -0.5 * (b + b.signum() * disc.sqrt());
    ([q / a, if q != 0.0 { c / q } else { 0.0 }], 2)
}

/// Real roots of `c3 x³ + c2 x² + c1 x + c0` (falls back to the quadratic
/// when `c3` vanishes), polished by two Newton steps.
pub fn real_cubic_roots(c3: f64, c2: f64, c1: f64, c0: f64, out: &mut Vec<f64>) {
    let (r, n) = cubic_roots(c3, c2, c1, c0);
    out.extend_from_slice(&r[..n]);
}

/// [`real_cubic_roots`] without allocation: the roots and their number.
pub fn cubic_roots(c3: f64, c2: f64, c1: f64, c0: f64) -> ([f64; 3], usize) {
    let mut roots = [0.0; 3];
    let scale = c3.abs().max(c2.abs()).max(c1.abs()).max(c0.abs());
    if scale == 0.0 || !scale.is_finite() {
        return (roots, 0);
    }
    if c3.abs() <= 1e-12 * scale {
        let (q, n) = quadratic_roots(c2, c1, c0);
        roots[..2].copy_from_slice(&q);
        return (roots, n);
    }
    let (a, b, c) = (c2 / c3, c1 / c3, c0 / c3);
    // Depressed cubic t³ + p t + q with x = t − a/3.
    let shift = a / 3.0;
    let p = b - a * a / 3.0;
    let q = 2.0 * a * a * a / 27.0 - a * b / 3.0 + c;
    let disc = (q / 2.0).powi(2) + (p / 3.0).powi(3);
    let n = if disc > 0.0 {
        let s = disc.sqrt();
        let u = (-q / 2.0 + s).cbrt();
        let v = (-q / 2.0 - s).cbrt();
        roots[0] = u + v - shift;
        1
    } else if p == 0.0 {
        roots[0] = -shift;
        1
    } else {
        // Three real roots (trigonometric form).
        let m = 2.0 * (-p / 3.0).sqrt();
        let arg = (3.0 * q / (p * m)).clamp(-1.0, 1.0);
        let theta = arg.acos() / 3.0;
        for (k, r) in roots.iter_mut().enumerate() {
            *r = m * (theta - 2.0 * std::f64::consts::PI * k as f64 / 3.0).cos() - shift;
        }
        3
    };
    for x in &mut roots[..n] {
        for _ in 0..2 {
            let f = ((*x + a) * *x + b) * *x + c;
            let df = (3.0 * *x + 2.0 * a) * *x + b;
            if df.abs() > 1e-300 {
                *x -= f / df;
            }
        }
    }
    (roots, n)
}

/// Real roots of the monic quartic `x⁴ + c3 x³ + c2 x² + c1 x + c0`,
/// appended to `out` ascending: the critical points (roots of the derivative
/// cubic) split the line into monotone pieces, and each sign change is
/// bracketed and solved by safeguarded Newton.
pub fn real_quartic_roots(c3: f64, c2: f64, c1: f64, c0: f64, out: &mut Vec<f64>) {
    if ![c3, c2, c1, c0].iter().all(|v| v.is_finite()) {
        return;
    }
    let p = |x: f64| (((x + c3) * x + c2) * x + c1) * x + c0;
    let dp = |x: f64| ((4.0 * x + 3.0 * c3) * x + 2.0 * c2) * x + c1;
    // Fujiwara's bound on the roots (much tighter than Cauchy's when the
    // coefficients are large), slightly widened.
    let bound = 2.0
        * c3.abs()
            .max(c2.abs().sqrt())
            .max(c1.abs().cbrt())
            .max((0.5 * c0.abs()).sqrt().sqrt())
        * 1.0001
        + 1e-300;
    let (mut crit, nc) = cubic_roots(4.0, 3.0 * c3, 2.0 * c2, c1);
    let crit = &mut crit[..nc];
    crit.sort_by(f64::total_cmp);
    let mut knots = [0.0; 5];
    let mut nk = 0;
    knots[nk] = -bound;
    nk += 1;
    for &c in crit.iter() {
        if c.is_finite() && c.abs() < bound {
            knots[nk] = c;
            nk += 1;
        }
    }
    knots[nk] = bound;
    nk += 1;
    for w in 0..nk - 1 {
        let (mut lo, mut hi) = (knots[w], knots[w + 1]);
        let (plo, phi) = (p(lo), p(hi));
        if plo == 0.0 {
            if w == 0 || out.last().is_none_or(|&r| r != lo) {
                out.push(lo);
            }
            continue;
        }
        if plo.signum() == phi.signum() {
            // A double root at a critical point touches zero without a sign change.
            if w + 1 < nk - 1 && phi.abs() <= 1e-12 * (1.0 + bound).powi(4) {
                out.push(hi);
            }
            continue;
        }
        let rising = phi > plo;
        let mut x = 0.5 * (lo + hi);
        for _ in 0..100 {
            let fx = p(x);
            if fx == 0.0 {
                break;
            }
            if (fx > 0.0) == rising {
                hi = x;
            } else {
                lo = x;
            }
            let d = dp(x);
            let mut next = if d != 0.0 { x - fx / d } else { f64::NAN };
            if !(next > lo && next < hi) {
                next = 0.5 * (lo + hi);
            }
            if (next - x).abs() <= 1e-13 * (1.0 + x.abs()) {
                x = next;
                break;
            }
            x = next;
        }
        out.push(x);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quadratic_roots() {
        let mut r = Vec::new();
        real_quadratic_roots(1.0, -3.0, 2.0, &mut r);
        r.sort_by(f64::total_cmp);
        assert!((r[0] - 1.0).abs() < 1e-12 && (r[1] - 2.0).abs() < 1e-12, "{r:?}");
        r.clear();
        real_quadratic_roots(1.0, 0.0, 1.0, &mut r);
        assert!(r.is_empty());
        r.clear();
        real_quadratic_roots(0.0, 2.0, -4.0, &mut r);
        assert_eq!(r, vec![2.0]);
        r.clear();
        real_quadratic_roots(1.0, 0.0, -4.0, &mut r);
        r.sort_by(f64::total_cmp);
        assert!((r[0] + 2.0).abs() < 1e-12 && (r[1] - 2.0).abs() < 1e-12, "{r:?}");
    }

    #[test]
    fn cubic_roots() {
        let mut r = Vec::new();
        // (x-1)(x-2)(x+3) = x³ - 7x + 6
        real_cubic_roots(2.0, 0.0, -14.0, 12.0, &mut r);
        r.sort_by(f64::total_cmp);
        assert_eq!(r.len(), 3);
        for (x, e) in r.iter().zip([-3.0, 1.0, 2.0]) {
            assert!((x - e).abs() < 1e-10, "{r:?}");
        }
        r.clear();
        // x³ + x + 1: one real root near -0.6823
        real_cubic_roots(1.0, 0.0, 1.0, 1.0, &mut r);
        assert_eq!(r.len(), 1);
        assert!((r[0] + 0.682_327_803_828_019_3).abs() < 1e-12);
    }

    #[test]
    fn quartic_roots() {
        let mut r = Vec::new();
        // (x-1)(x+2)(x-3)(x+0.5) = x⁴ - 1.5x³ - 6x² + 3.5x + 3
        real_quartic_roots(-1.5, -6.0, 3.5, 3.0, &mut r);
        assert_eq!(r.len(), 4, "{r:?}");
        for (x, e) in r.iter().zip([-2.0, -0.5, 1.0, 3.0]) {
            assert!((x - e).abs() < 1e-10, "{r:?}");
        }
        r.clear();
        // x⁴ + 1: none.
        real_quartic_roots(0.0, 0.0, 0.0, 1.0, &mut r);
        assert!(r.is_empty());
        r.clear();
        // (x² + 1)(x - 2)(x + 1) = x⁴ - x³ - x² - x - 2
        real_quartic_roots(-1.0, -1.0, -1.0, -2.0, &mut r);
        assert_eq!(r.len(), 2, "{r:?}");
        assert!((r[0] + 1.0).abs() < 1e-10 && (r[1] - 2.0).abs() < 1e-10);
    }
}
