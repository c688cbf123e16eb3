//! Univariate polynomials for the minimal solvers: coefficients in ascending
//! order (`p[i]` multiplies `x^i`), and their real roots by Sturm sequences.

pub fn eval(p: &[f64], x: f64) -> f64 {
    p.iter().rev().fold(0.0, |acc, &c| acc * x + c)
}

/// Value and derivative at `x`.
fn eval_with_derivative(p: &[f64], x: f64) -> (f64, f64) {
    let mut v = 0.0;
    let mut d = 0.0;
    for &c in p.iter().rev() {
        d = d * x + v;
        v = v * x + c;
    }
    (v, d)
}

pub fn mul(a: &[f64], b: &[f64]) -> Vec<f64> {
    if a.is_empty() || b.is_empty() {
        return Vec::new();
    }
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, &ai) in a.iter().enumerate() {
        for (j, &bj) in b.iter().enumerate() {
            out[i + j] += ai * bj;
        }
    }
    out
}

pub fn add(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; a.len().max(b.len())];
    for (i, &v) in a.iter().enumerate() {
        out[i] += v;
    }
    for (i, &v) in b.iter().enumerate() {
        out[i] += v;
    }
    out
}

pub fn sub(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; a.len().max(b.len())];
    for (i, &v) in a.iter().enumerate() {
        out[i] += v;
    }
    for (i, &v) in b.iter().enumerate() {
        out[i] -= v;
    }
    out
}

fn max_abs(p: &[f64]) -> f64 {
    p.iter().fold(0.0f64, |m, &c| m.max(c.abs()))
}

/// Drop leading (highest-degree) coefficients that are negligible against the rest.
fn trimmed(p: &[f64], rel: f64) -> &[f64] {
    let m = max_abs(p);
    let mut n = p.len();
    while n > 0 && p[n - 1].abs() <= rel * m {
        n -= 1;
    }
    &p[..n]
}

/// Largest degree [`real_roots`] handles (the chain lives on the stack).
pub const MAX_DEGREE: usize = 16;
const W: usize = MAX_DEGREE + 1;

/// A Sturm chain: member k has coefficients `c[k][..len[k]]`.
struct Chain {
    c: [[f64; W]; W],
    len: [usize; W],
    count: usize,
}

impl Chain {
    fn member(&self, k: usize) -> &[f64] {
        &self.c[k][..self.len[k]]
    }

    fn sign_changes(&self, x: f64) -> usize {
        let mut changes = 0;
        let mut last = 0.0f64;
        for k in 0..self.count {
            let v = eval(self.member(k), x);
            if v != 0.0 {
                if last != 0.0 && (v > 0.0) != (last > 0.0) {
                    changes += 1;
                }
                last = v;
            }
        }
        changes
    }
}

pub fn real_roots(p: &[f64]) -> Vec<f64> {
    let p = trimmed(p, 1e-14);
    if p.len() < 2 {
        return Vec::new();
    }
    // Balance the coefficients by substituting x = s·w, s = |c₀/cₙ|^(1/n),
    // so the Sturm chain is computed on a well-scaled polynomial.
    let n = p.len() - 1;
    let s = if p[0] != 0.0 {
        (p[0] / p[n]).abs().powf(1.0 / n as f64)
    } else {
        1.0
    };
    let s = if s.is_finite() && s > 0.0 { s } else { 1.0 };
    let mut scaled: Vec<f64> = p.iter().enumerate().map(|(i, c)| c * s.powi(i as i32)).collect();
    let m = max_abs(&scaled);
    scaled.iter_mut().for_each(|c| *c /= m);
    let mut roots = real_roots_balanced(&scaled);
    for r in roots.iter_mut() {
        *r *= s;
        // Polish on the original polynomial.
        for _ in 0..2 {
            let (v, d) = eval_with_derivative(p, *r);
            if d != 0.0 && v != 0.0 {
                let next = *r - v / d;
                if next.is_finite() {
                    *r = next;
                }
            }
        }
    }
    // Keep only values that are roots to working precision.
    roots.retain(|&r| {
        let magnitude: f64 = p
            .iter()
            .enumerate()
            .map(|(i, c)| (c * r.powi(i as i32)).abs())
            .sum();
        eval(p, r).abs() <= 1e-9 * magnitude
    });
    roots
}

fn real_roots_balanced(p: &[f64]) -> Vec<f64> {
    let p = trimmed(p, 1e-14);
    if p.len() < 2 || p.len() > W {
        return Vec::new();
    }
    let n = p.len() - 1;
    let lead = p[n];
    let mut chain = Chain {
        c: [[0.0; W]; W],
        len: [0; W],
        count: 2,
    };
    for (k, &c) in p.iter().enumerate() {
        chain.c[0][k] = c / lead;
    }
    chain.len[0] = n + 1;
    let monic = chain.c[0];
    // Fujiwara's bound on the root moduli: 2·max |c_{n−k}|^{1/k} (the last
    // term halved), much tighter than Cauchy's when coefficients vary.
    let bound =
        2.0 * (1..=n).fold(0.0f64, |m, k| {
            let c = monic[n - k].abs() * if k == n { 0.5 } else { 1.0 };
            m.max(c.powf(1.0 / k as f64))
        }) * (1.0 + 1e-12)
            + 1e-300;
    if !bound.is_finite() {
        return Vec::new();
    }
    for (i, &c) in monic.iter().enumerate().take(n + 1).skip(1) {
        chain.c[1][i - 1] = c * i as f64;
    }
    chain.len[1] = n;
    // Negated remainders, each rescaled to unit max coefficient (positive
    // scaling keeps the signs).
    while chain.count < W {
        let k = chain.count;
        let (lb, la) = (chain.len[k - 1], chain.len[k - 2]);
        if lb < 2 {
            break;
        }
        let b = chain.c[k - 1];
        let mut r = chain.c[k - 2];
        let mut lr = la;
        let db = lb - 1;
        while lr > db {
            let dr = lr - 1;
            let f = r[dr] / b[db];
            for i in 0..=db {
                r[dr - db + i] -= f * b[i];
            }
            lr -= 1;
        }
        while lr > 0 && r[lr - 1] == 0.0 {
            lr -= 1;
        }
        let scale = max_abs(&chain.c[k - 2][..la]).max(max_abs(&b[..lb]));
        let m = max_abs(&r[..lr]);
        if lr == 0 || m <= 1e-13 * scale {
            break;
        }
        for v in r[..lr].iter_mut() {
            *v = -*v / m;
        }
        chain.c[k] = r;
        chain.len[k] = lr;
        chain.count += 1;
    }

    let mut roots = Vec::with_capacity(n);
    let mut stack = [(0.0, 0.0, 0usize, 0usize); 64];
    let mut top = 1;
    stack[0] = (
        -bound,
        bound,
        chain.sign_changes(-bound),
        chain.sign_changes(bound),
    );
    while top > 0 {
        top -= 1;
        let (a, b, va, vb) = stack[top];
        let count = va.saturating_sub(vb);
        if count == 0 {
            continue;
        }
        if count == 1 {
            roots.push(refine_root(&monic[..=n], &chain, a, b));
            continue;
        }
        let mid = 0.5 * (a + b);
        if b - a <= 1e-14 * (1.0 + a.abs().max(b.abs())) || top + 2 > stack.len() {
            roots.push(mid);
            continue;
        }
        let vm = chain.sign_changes(mid);
        stack[top] = (a, mid, va, vm);
        stack[top + 1] = (mid, b, vm, vb);
        top += 2;
    }
    roots.sort_by(|a, b| a.partial_cmp(b).unwrap());
    roots
}

/// The single root of `p` in `(a, b]`: safeguarded Newton on a sign bracket,
/// falling back to Sturm bisection if the ends do not bracket it.
fn refine_root(p: &[f64], chain: &Chain, mut a: f64, mut b: f64) -> f64 {
    let mut fa = eval(p, a);
    let fb = eval(p, b);
    if fb == 0.0 {
        return b;
    }
    if fa * fb > 0.0 {
        // A root of even multiplicity or a rounding quirk: bisect by counts.
        let vb = chain.sign_changes(b);
        for _ in 0..200 {
            let mid = 0.5 * (a + b);
            if chain.sign_changes(mid) > vb {
                a = mid;
            } else {
                b = mid;
            }
            if b - a <= 1e-15 * (1.0 + b.abs()) {
                break;
            }
        }
        return 0.5 * (a + b);
    }
    let mut x = 0.5 * (a + b);
    for _ in 0..100 {
        let (fx, dfx) = eval_with_derivative(p, x);
        if fx == 0.0 {
            return x;
        }
        if (fx > 0.0) == (fa > 0.0) {
            a = x;
            fa = fx;
        } else {
            b = x;
        }
        let newton = x - fx / dfx;
        let next = if newton > a.min(b) && newton < a.max(b) && dfx != 0.0 {
            newton
        } else {
            0.5 * (a + b)
        };
        if (next - x).abs() <= 1e-14 * x.abs() + 1e-300 || (b - a).abs() <= 1e-14 * x.abs() {
            return next;
        }
        x = next;
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roots_of_known_polynomials() {
        // (x − 1)(x + 2)(x − 3.5)(x² + 1)
        let mut p = vec![1.0];
        for f in [[-1.0, 1.0], [2.0, 1.0], [-3.5, 1.0]] {
            p = mul(&p, &f);
        }
        p = mul(&p, &[1.0, 0.0, 1.0]);
        let r = real_roots(&p);
        assert_eq!(r.len(), 3, "{r:?}");
        for (got, want) in r.iter().zip([-2.0, 1.0, 3.5]) {
            assert!((got - want).abs() < 1e-12, "{got} {want}");
        }
        assert!(real_roots(&[1.0, 0.0, 1.0]).is_empty());
        assert!(real_roots(&[0.0, 0.0]).is_empty());
        assert_eq!(real_roots(&[2.0, 4.0]), vec![-0.5]);
    }

    #[test]
    fn ten_close_roots() {
        let mut p = vec![1.0];
        for k in 0..10 {
            p = mul(&p, &[-(k as f64) * 0.1 - 0.05, 1.0]);
        }
        let r = real_roots(&p);
        assert_eq!(r.len(), 10);
        for (k, got) in r.iter().enumerate() {
            assert!((got - (k as f64 * 0.1 + 0.05)).abs() < 1e-9);
        }
    }
}
