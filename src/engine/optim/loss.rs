//! Robust losses on squared residuals, for IRLS / loss-weighted normal
//! equations: the cost of a residual `r` is `ρ(s)` with `s = r²`, and its
//! weight in the normal equations is `ρ'(s)` (Triggs et al.'s first-order
//! correction; exact for the trivial loss).

use crate::engine::options::{self as opt, Checked};
use serde::{Deserialize, Serialize};

/// A robust loss. `scale` is in the residual's unit (pixels for
/// reprojection errors): residuals below it count about quadratically.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum RobustLoss {
    /// Plain least squares, `ρ(s) = s`.
    #[default]
    Trivial,
    /// `ρ(s) = s` for `s ≤ c²`, `2c√s − c²` beyond.
    Huber {
        /// `c`, in the residuals' unit (pixels for reprojection errors).
        scale: f64,
    },
    /// `ρ(s) = c² ln(1 + s/c²)`.
    Cauchy {
        /// `c`, in the residuals' unit (pixels for reprojection errors).
        scale: f64,
    },
}

impl RobustLoss {
    /// `(ρ(s), ρ'(s))` of a squared residual `s ≥ 0`.
    #[inline]
    pub fn evaluate(&self, s: f64) -> (f64, f64) {
        match *self {
            RobustLoss::Trivial => (s, 1.0),
            RobustLoss::Huber { scale } => {
                let c2 = scale * scale;
                if s <= c2 {
                    (s, 1.0)
                } else {
                    let r = s.sqrt();
                    (2.0 * scale * r - c2, scale / r)
                }
            }
            RobustLoss::Cauchy { scale } => {
                let c2 = scale * scale;
                let q = 1.0 + s / c2;
                (c2 * q.ln(), 1.0 / q)
            }
        }
    }

    /// `ρ(s)` of a squared residual `s ≥ 0`.
    #[inline]
    pub fn cost(&self, s: f64) -> f64 {
        self.evaluate(s).0
    }

    /// `ρ'(s)`: the weight of a squared residual `s ≥ 0` in the normal
    /// equations (1 for least squares, below 1 beyond the scale).
    #[inline]
    pub fn weight(&self, s: f64) -> f64 {
        self.evaluate(s).1
    }
}

impl RobustLoss {
    /// Refuses a Huber or Cauchy scale that is not a positive number (the
    /// loss divides by it).
    pub fn check(&self) -> Checked {
        self.check_scale(false)
    }

    /// [`Self::check`], a zero scale allowed where the caller replaces it
    /// (`RelativePoseOptions::refine_options`: zero is the RANSAC threshold).
    pub(crate) fn check_scale(&self, zero_allowed: bool) -> Checked {
        match *self {
            RobustLoss::Trivial => Ok(()),
            RobustLoss::Huber { scale } | RobustLoss::Cauchy { scale } if zero_allowed => {
                opt::non_negative("scale", scale)
            }
            RobustLoss::Huber { scale } | RobustLoss::Cauchy { scale } => opt::positive("scale", scale),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivatives_match_finite_differences() {
        for loss in [
            RobustLoss::Trivial,
            RobustLoss::Huber { scale: 2.0 },
            RobustLoss::Cauchy { scale: 2.0 },
        ] {
            for s in [0.01, 1.0, 3.9, 4.1, 10.0, 1000.0] {
                let h = 1e-6 * s;
                let fd = (loss.cost(s + h) - loss.cost(s - h)) / (2.0 * h);
                assert!((fd - loss.weight(s)).abs() < 1e-5, "{loss:?} at {s}");
            }
            // Small residuals count like least squares.
            assert!((loss.cost(1e-6) - 1e-6).abs() < 1e-9);
        }
        // Robust losses grow slower than squares.
        assert!(RobustLoss::Huber { scale: 1.0 }.cost(100.0) < 100.0);
        assert!(RobustLoss::Cauchy { scale: 1.0 }.cost(100.0) < RobustLoss::Huber { scale: 1.0 }.cost(100.0));
    }
}
