//! Real roots of low-degree polynomials, for the minimal solvers.

/// Real roots of `a x² + b x + c`, appended to `out`; handles `a = 0`.
/// A slightly negative discriminant (within rounding of the coefficients)
/// counts as a double root.
pub fn real_quadratic_roots(a: f64, b: f64, c: f64, out: &mut Vec<f64>) {
    let scale = a.abs().max(b.abs()).max(c.abs());
    if scale == 0.0 || !scale.is_finite() {
        return;
    }
    if a.abs() <= 1e-14 * scale {
        if b.abs() > 1e-14 * scale {
            out.push(-c / b);
        }
        return;
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        if disc > -1e-12 * b.mul_add(b, (4.0 * a * c).abs()) {
            out.push(-b / (2.0 * a));
        }
        return;
    }
    // Numerically stable pair: q = -(b + sign(b) √disc) / 2.
    let q = -0.5 * (b + b.signum() * disc.sqrt());
    out.push(q / a);
    if q != 0.0 {
        out.push(c / q);
    } else {
        out.push(0.0);
    }
}

/// Real roots of `c3 x³ + c2 x² + c1 x + c0` (falls back to the quadratic
/// when `c3` vanishes), polished by two Newton steps.
pub fn real_cubic_roots(c3: f64, c2: f64, c1: f64, c0: f64, out: &mut Vec<f64>) {
    let scale = c3.abs().max(c2.abs()).max(c1.abs()).max(c0.abs());
    if scale == 0.0 || !scale.is_finite() {
        return;
    }
    if c3.abs() <= 1e-12 * scale {
        real_quadratic_roots(c2, c1, c0, out);
        return;
    }
    let start = out.len();
    let (a, b, c) = (c2 / c3, c1 / c3, c0 / c3);
    // Depressed cubic t³ + p t + q with x = t − a/3.
    let shift = a / 3.0;
    let p = b - a * a / 3.0;
    let q = 2.0 * a * a * a / 27.0 - a * b / 3.0 + c;
    let disc = (q / 2.0).powi(2) + (p / 3.0).powi(3);
    if disc > 0.0 {
        let s = disc.sqrt();
        let u = (-q / 2.0 + s).cbrt();
        let v = (-q / 2.0 - s).cbrt();
        out.push(u + v - shift);
    } else if p == 0.0 {
        out.push(-shift);
    } else {
        // Three real roots (trigonometric form).
        let m = 2.0 * (-p / 3.0).sqrt();
        let arg = (3.0 * q / (p * m)).clamp(-1.0, 1.0);
        let theta = arg.acos() / 3.0;
        for k in 0..3 {
            out.push(m * (theta - 2.0 * std::f64::consts::PI * k as f64 / 3.0).cos() - shift);
        }
    }
    for x in &mut out[start..] {
        for _ in 0..2 {
            let f = ((*x + a) * *x + b) * *x + c;
            let df = (3.0 * *x + 2.0 * a) * *x + b;
            if df.abs() > 1e-300 {
                *x -= f / df;
            }
        }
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
}
