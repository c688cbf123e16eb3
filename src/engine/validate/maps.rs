//! The comparison of two range maps of the mesh, one from the calibrated
//! camera C_X and one from the SfM camera B_X mapped into the mesh frame.
//! They are independent estimates; if they agree, the calibration is trusted.
//!
//! Both maps are normalised *together* to [0, 1] over their foreground (the
//! same affine map for both, so a depth offset shows), background is +∞:
//! - `E_XOR`: the share of all pixels that are background in exactly one map;
//! - `E_SSD`: the mean squared difference of normalised depths over the pixels
//!   that are foreground in both.
//!
//! Accept iff `E_XOR ≤ max_e_xor` and `E_SSD ≤ max_e_ssd` (paper: 0.15, 0.05).

use serde::{Deserialize, Serialize};

use crate::engine::options::{self as opt, Checked};

/// Thresholds of [`compare_range_maps`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ValidationOptions {
    /// Largest E_XOR accepted: the share of pixels background in exactly
    /// one map (paper: 0.15).
    pub max_e_xor: f64,
    /// Largest E_SSD accepted: the mean squared difference of the jointly
    /// normalised depths where both maps see the mesh (paper: 0.05).
    pub max_e_ssd: f64,
}

impl Default for ValidationOptions {
    fn default() -> Self {
        Self {
            max_e_xor: 0.15,
            max_e_ssd: 0.05,
        }
    }
}

impl ValidationOptions {
    /// Refuses thresholds outside (0, 1]: E_XOR is a share of the pixels
    /// and E_SSD a mean of squared differences of depths normalised to
    /// [0, 1], so a threshold of 1 already accepts every pair of maps.
    pub fn check(&self) -> Checked {
        opt::probability("max_e_xor", self.max_e_xor)?;
        opt::probability("max_e_ssd", self.max_e_ssd)
    }
}

/// The two figures and the verdict (the result JSON's `validation`, README.md).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ValidationMetrics {
    /// Share of all pixels that are background in exactly one map, in [0, 1].
    pub e_xor: f64,
    /// Mean squared difference of the normalised depths over the pixels
    /// foreground in both maps, in [0, 1].
    pub e_ssd: f64,
    /// Both within their thresholds.
    pub passed: bool,
}

/// Compare two range maps of equal size (row-major, background = +∞ or NaN),
/// of `f32` or `f64` values (`DepthMap::data` is `f64`).
///
/// # Panics
/// If the maps differ in length (a programming error, not a data error).
pub fn compare_range_maps<T: Copy + Into<f64>>(
    a: &[T],
    b: &[T],
    options: &ValidationOptions,
) -> ValidationMetrics {
    assert_eq!(a.len(), b.len(), "range maps of different sizes");
    let fg = |d: f64| d.is_finite();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for d in a.iter().chain(b).map(|&d| Into::<f64>::into(d)) {
        if fg(d) {
            lo = lo.min(d);
            hi = hi.max(d);
        }
    }
    let span = hi - lo;
    let scale = if span > 0.0 { 1.0 / span } else { 0.0 };
    let (mut xor, mut both, mut ssd) = (0usize, 0usize, 0.0f64);
    for (da, db) in a
        .iter()
        .zip(b)
        .map(|(&da, &db)| (Into::<f64>::into(da), Into::<f64>::into(db)))
    {
        match (fg(da), fg(db)) {
            (true, true) => {
                both += 1;
                let diff = (da - db) * scale;
                ssd += diff * diff;
            }
            (false, false) => {}
            _ => xor += 1,
        }
    }
    let n = a.len().max(1) as f64;
    let e_xor = xor as f64 / n;
    // With no common foreground the maps cannot be compared: worst case.
    let e_ssd = if both > 0 { ssd / both as f64 } else { 1.0 };
    let passed = both > 0 && e_xor <= options.max_e_xor && e_ssd <= options.max_e_ssd;
    ValidationMetrics { e_xor, e_ssd, passed }
}

#[cfg(test)]
mod tests {
    use super::*;

    const INF: f32 = f32::INFINITY;

    #[test]
    fn identical_maps_pass_with_zero_error() {
        let a = [1.0, 2.0, INF, 4.0];
        let m = compare_range_maps(&a, &a, &Default::default());
        assert_eq!((m.e_xor, m.e_ssd, m.passed), (0.0, 0.0, true));
    }

    #[test]
    fn xor_counts_background_in_exactly_one() {
        // 10 pixels: 2 differ in coverage.
        let a = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, INF, INF];
        let b = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, INF, INF, INF, INF];
        let m = compare_range_maps(&a, &b, &Default::default());
        assert!((m.e_xor - 0.2).abs() < 1e-12);
        assert_eq!(m.e_ssd, 0.0);
        assert!(!m.passed, "0.2 > 0.15");
    }

    #[test]
    fn ssd_is_on_jointly_normalised_depths() {
        // Depths 2..4 → normalised 0..1; one pixel differs by 1 unit = 0.5.
        let a = [2.0, 3.0, 4.0, 3.0];
        let b = [2.0, 3.0, 4.0, 4.0];
        let m = compare_range_maps(&a, &b, &Default::default());
        assert!((m.e_ssd - 0.25 / 4.0).abs() < 1e-12, "{}", m.e_ssd);
        assert!(!m.passed, "0.0625 > 0.05");
        let loose = ValidationOptions {
            max_e_ssd: 0.1,
            ..Default::default()
        };
        assert!(compare_range_maps(&a, &b, &loose).passed);
    }

    #[test]
    fn f64_maps_with_shared_background_exact_figures() {
        // Pixels 3 (background in both) count in the denominator of E_XOR only;
        // 4 and 5 are background in one map each. Joint range 1..5 (span 4):
        // pixel 2 differs by 1 unit = 0.25 normalised.
        let inf = f64::INFINITY;
        let a = [1.0, 2.0, 3.0, inf, inf, 5.0];
        let b = [1.0, 2.0, 4.0, inf, 5.0, inf];
        let m = compare_range_maps(&a, &b, &Default::default());
        assert!((m.e_xor - 2.0 / 6.0).abs() < 1e-15, "{}", m.e_xor);
        assert!((m.e_ssd - 0.0625 / 3.0).abs() < 1e-15, "{}", m.e_ssd);
        assert!(!m.passed);
        // NaN is background too; a common offset shows through the joint
        // normalisation (it would vanish if each map were normalised alone).
        let a = [f64::NAN, 10.0, 11.0, 12.0];
        let b = [f64::NAN, 11.0, 12.0, 13.0];
        let m = compare_range_maps(&a, &b, &Default::default());
        assert_eq!(m.e_xor, 0.0);
        assert!((m.e_ssd - 1.0 / 9.0).abs() < 1e-15, "{}", m.e_ssd);
    }

    #[test]
    fn no_common_foreground_fails() {
        let a = [1.0, INF];
        let b = [INF, 1.0];
        let m = compare_range_maps(
            &a,
            &b,
            &ValidationOptions {
                max_e_xor: 1.0,
                max_e_ssd: 1.0,
            },
        );
        assert!(!m.passed);
        let empty = [INF, INF];
        assert!(!compare_range_maps(&empty, &empty, &Default::default()).passed);
    }
}
