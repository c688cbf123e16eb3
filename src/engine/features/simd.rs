//! Run-time selected SIMD for the hot loops of feature extraction.
//!
//! The kernels are written once as plain loops (`#[inline(always)]`) and
//! compiled three times: for AVX-512, for AVX2+FMA and for the baseline
//! target; [`level`] picks one at run time with `is_x86_feature_detected!`.
//! Every dispatching function takes the [`Level`] explicitly so that tests
//! can compare the scalar fallback with the vector paths.

use std::sync::OnceLock;

/// An instruction-set level.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Level {
    Scalar,
    Avx2,
    Avx512,
}

/// The best level this CPU supports (detected once).
pub fn level() -> Level {
    static LEVEL: OnceLock<Level> = OnceLock::new();
    *LEVEL.get_or_init(detect)
}

fn detect() -> Level {
    #[cfg(target_arch = "x86_64")]
    {
        if is_x86_feature_detected!("avx512f")
            && is_x86_feature_detected!("avx512bw")
            && is_x86_feature_detected!("avx512vl")
            && is_x86_feature_detected!("avx2")
            && is_x86_feature_detected!("fma")
        {
            return Level::Avx512;
        }
        if is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma") {
            return Level::Avx2;
        }
    }
    Level::Scalar
}

/// Defines `pub fn $name(level, args…)` that runs `$imp(args…)` compiled for
/// the requested level (falling back to a lower one the CPU supports).
macro_rules! multiversion {
    ($vis:vis fn $name:ident($($a:ident: $t:ty),* $(,)?) $(-> $r:ty)? => $imp:path) => {
        #[allow(clippy::too_many_arguments)]
        $vis fn $name(level: $crate::engine::features::simd::Level, $($a: $t),*) $(-> $r)? {
            #[cfg(target_arch = "x86_64")]
            {
                use $crate::engine::features::simd::{Level, level as best};
                #[target_feature(enable = "avx512f,avx512bw,avx512vl,avx2,fma")]
                #[allow(clippy::too_many_arguments)]
                unsafe fn v512($($a: $t),*) $(-> $r)? { $imp($($a),*) }
                #[target_feature(enable = "avx2,fma")]
                #[allow(clippy::too_many_arguments)]
                unsafe fn v256($($a: $t),*) $(-> $r)? { $imp($($a),*) }
                let l = level.min(best());
                // SAFETY: the features were detected at run time (`best`).
                if l == Level::Avx512 {
                    return unsafe { v512($($a),*) };
                }
                if l == Level::Avx2 {
                    return unsafe { v256($($a),*) };
                }
            }
            let _ = level;
            $imp($($a),*)
        }
    };
}
pub(crate) use multiversion;

// ----------------------------------------------------------------------------
// Kernels

/// Reflect-101 index (`-1 → 1`, `n → n - 2`), as OpenCV's default border.
#[inline(always)]
pub fn reflect101(i: isize, n: usize) -> usize {
    let n = n as isize;
    if n == 1 {
        return 0;
    }
    let mut i = i;
    loop {
        if i < 0 {
            i = -i;
        } else if i >= n {
            i = 2 * n - 2 - i;
        } else {
            return i as usize;
        }
    }
}

/// Separable Gaussian blur of rows `y0..y1` of `src` (`w × h`) into `dst`
/// (which holds exactly those rows). `half` is the kernel from the centre
/// tap outwards. `tmp` must hold `w + 2 r` floats, where `r = half.len() - 1`.
/// Unless `dog` is empty, it receives `dst − src` for the same rows.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn blur_rows_impl(
    src: &[f32],
    w: usize,
    h: usize,
    half: &[f32],
    y0: usize,
    y1: usize,
    dst: &mut [f32],
    dog: &mut [f32],
    tmp: &mut [f32],
) {
    let r = half.len() - 1;
    let padded = &mut tmp[..w + 2 * r];
    for y in y0..y1 {
        // Vertical pass into the middle of `padded`.
        {
            let mid = &mut padded[r..r + w];
            let c = &src[y * w..(y + 1) * w];
            let w0 = half[0];
            for (m, s) in mid.iter_mut().zip(c) {
                *m = w0 * s;
            }
            for (k, &wk) in half.iter().enumerate().skip(1) {
                let a = reflect101(y as isize - k as isize, h);
                let b = reflect101(y as isize + k as isize, h);
                let ra = &src[a * w..(a + 1) * w];
                let rb = &src[b * w..(b + 1) * w];
                for ((m, p), q) in mid.iter_mut().zip(ra).zip(rb) {
                    *m += wk * (p + q);
                }
            }
        }
        // Reflect-101 borders of the row.
        for k in 1..=r {
            padded[r - k] = padded[r + reflect101(-(k as isize), w)];
            padded[r + w - 1 + k] = padded[r + reflect101((w - 1 + k) as isize, w)];
        }
        // Horizontal pass.
        let out = &mut dst[(y - y0) * w..(y - y0 + 1) * w];
        let w0 = half[0];
        for (o, s) in out.iter_mut().zip(&padded[r..r + w]) {
            *o = w0 * s;
        }
        for (k, &wk) in half.iter().enumerate().skip(1) {
            let left = &padded[r - k..r - k + w];
            let right = &padded[r + k..r + k + w];
            for ((o, p), q) in out.iter_mut().zip(left).zip(right) {
                *o += wk * (p + q);
            }
        }
        if !dog.is_empty() {
            let d = &mut dog[(y - y0) * w..(y - y0 + 1) * w];
            let c = &src[y * w..(y + 1) * w];
            for ((d, o), s) in d.iter_mut().zip(out.iter()).zip(c) {
                *d = o - s;
            }
        }
    }
}

multiversion!(pub fn blur_rows(src: &[f32], w: usize, h: usize, half: &[f32], y0: usize, y1: usize, dst: &mut [f32], dog: &mut [f32], tmp: &mut [f32]) => blur_rows_impl);

/// Pushes the indices `i ≥ start` of `row` with `|row[i]| > thr`
/// (blocks of 16 are tested at once; most fail).
#[inline(always)]
fn above_threshold_impl(row: &[f32], start: usize, thr: f32, out: &mut Vec<u32>) {
    let mut i = start;
    while i + 16 <= row.len() {
        let block = &row[i..i + 16];
        let m = block.iter().fold(0.0f32, |m, &v| m.max(v.abs()));
        if m > thr {
            for (k, &v) in block.iter().enumerate() {
                if v.abs() > thr {
                    out.push((i + k) as u32);
                }
            }
        }
        i += 16;
    }
    for (k, &v) in row[i..].iter().enumerate() {
        if v.abs() > thr {
            out.push((i + k) as u32);
        }
    }
}

multiversion!(pub fn above_threshold(row: &[f32], start: usize, thr: f32, out: &mut Vec<u32>) => above_threshold_impl);

/// `atan2(y, x)` in `(-π, π]`, absolute error below 2e-4 rad (branch free,
/// so that loops over it vectorise).
#[inline(always)]
pub fn fast_atan2(y: f32, x: f32) -> f32 {
    const P1: f32 = 0.999_787_8;
    const P3: f32 = -0.325_808_4;
    const P5: f32 = 0.155_578_65;
    const P7: f32 = -0.044_326_556;
    let ax = x.abs();
    let ay = y.abs();
    let mx = ax.max(ay);
    let mn = ax.min(ay);
    let t = mn / (mx + f32::MIN_POSITIVE);
    let t2 = t * t;
    let mut a = ((P7 * t2 + P5) * t2 + P3) * t2 * t + P1 * t;
    a = if ay > ax {
        std::f32::consts::FRAC_PI_2 - a
    } else {
        a
    };
    a = if x < 0.0 { std::f32::consts::PI - a } else { a };
    if y < 0.0 { -a } else { a }
}

/// Gradient magnitude and angle (`atan2(dy, dx)`, y down) along a row
/// segment: `mid` holds the row from one pixel left of the segment to one
/// pixel right of it (`n + 2` values), `up`/`down` the rows above and below
/// (the `n` values of the segment).
#[inline(always)]
fn gradient_row_impl(up: &[f32], mid: &[f32], down: &[f32], mag: &mut [f32], ang: &mut [f32]) {
    let n = mag.len();
    let (up, down) = (&up[..n], &down[..n]);
    let (left, right) = (&mid[..n], &mid[2..n + 2]);
    let ang = &mut ang[..n];
    for i in 0..n {
        let dx = right[i] - left[i];
        let dy = down[i] - up[i];
        mag[i] = (dx * dx + dy * dy).sqrt();
        ang[i] = fast_atan2(dy, dx);
    }
}

multiversion!(pub fn gradient_row(up: &[f32], mid: &[f32], down: &[f32], mag: &mut [f32], ang: &mut [f32]) => gradient_row_impl);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_atan2_is_accurate() {
        for i in 0..3600 {
            let t = i as f32 * 0.1f32.to_radians() - std::f32::consts::PI + 1e-4;
            for r in [1e-3f32, 1.0, 300.0] {
                let (y, x) = (r * t.sin(), r * t.cos());
                let e = fast_atan2(y, x) - y.atan2(x);
                assert!(e.abs() < 2e-4, "t {t} r {r} e {e}");
            }
        }
        assert_eq!(fast_atan2(0.0, 0.0), 0.0);
    }

    #[test]
    fn blur_levels_agree() {
        let (w, h) = (37, 23);
        let src: Vec<f32> = (0..w * h).map(|i| ((i * 7919) % 101) as f32 / 100.0).collect();
        let half = [0.4f32, 0.2, 0.08, 0.02];
        let mut tmp = vec![0.0; w + 8];
        let mut reference = vec![0.0; w * h];
        blur_rows(
            Level::Scalar,
            &src,
            w,
            h,
            &half,
            0,
            h,
            &mut reference,
            &mut [],
            &mut tmp,
        );
        for l in [Level::Avx2, Level::Avx512] {
            let mut out = vec![0.0; w * h];
            let mut dog = vec![0.0; w * h];
            blur_rows(l, &src, w, h, &half, 0, h, &mut out, &mut dog, &mut tmp);
            for ((d, o), s) in dog.iter().zip(&out).zip(&src) {
                assert!((d - (o - s)).abs() < 1e-6);
            }
            for (a, b) in out.iter().zip(&reference) {
                assert!((a - b).abs() < 1e-5);
            }
        }
        // Bands give the same rows.
        let mut band = vec![0.0; w * 5];
        blur_rows(
            Level::Scalar,
            &src,
            w,
            h,
            &half,
            7,
            12,
            &mut band,
            &mut [],
            &mut tmp,
        );
        assert_eq!(&band[..], &reference[7 * w..12 * w]);
        // Direct 2-D evaluation at a corner pixel (reflect-101 borders).
        let (x, y) = (0usize, 1usize);
        let mut direct = 0.0f32;
        for dy in -3isize..=3 {
            for dx in -3isize..=3 {
                let wy = half[dy.unsigned_abs()];
                let wx = half[dx.unsigned_abs()];
                let sx = reflect101(x as isize + dx, w);
                let sy = reflect101(y as isize + dy, h);
                direct += wx * wy * src[sy * w + sx];
            }
        }
        assert!((direct - reference[y * w + x]).abs() < 1e-5);
    }

    #[test]
    fn reflect101_matches_opencv() {
        assert_eq!(reflect101(-1, 5), 1);
        assert_eq!(reflect101(-2, 5), 2);
        assert_eq!(reflect101(5, 5), 3);
        assert_eq!(reflect101(6, 5), 2);
        assert_eq!(reflect101(-7, 3), 1);
    }
}
