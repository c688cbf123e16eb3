//! Sparse bundle adjustment (Schur complement) and the robust loss it shares
//! with the relative-pose refinement.

/// A robust loss `ρ(s)` of the squared residual norm `s` (cost `½ Σ ρ(sᵢ)`).
/// `scale` is the residual magnitude (not squared) where it starts to
/// down-weight, in the residual's unit (pixels for reprojection errors).
///
/// Minimal local definition until the project-wide loss of `optim::loss` is
/// merged; same meaning as Ceres' `HuberLoss(scale)` and `CauchyLoss(scale)`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum RobustLoss {
    #[default]
    Trivial,
    Huber {
        scale: f64,
    },
    Cauchy {
        scale: f64,
    },
}

impl RobustLoss {
    /// `(ρ(s), ρ'(s))`.
    pub fn evaluate(&self, s: f64) -> (f64, f64) {
        match *self {
            RobustLoss::Trivial => (s, 1.0),
            RobustLoss::Huber { scale } => {
                let b = scale * scale;
                if s <= b {
                    (s, 1.0)
                } else {
                    let r = s.sqrt();
                    (2.0 * scale * r - b, scale / r)
                }
            }
            RobustLoss::Cauchy { scale } => {
                let b = scale * scale;
                ((b * (s / b).ln_1p()), 1.0 / (1.0 + s / b))
            }
        }
    }
}

/// Why a Levenberg–Marquardt loop stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Termination {
    /// The relative cost decrease fell below `function_tolerance`.
    FunctionTolerance,
    /// The largest gradient component fell below `gradient_tolerance`.
    GradientTolerance,
    /// The step fell below `parameter_tolerance` relative to the parameters.
    ParameterTolerance,
    MaxIterations,
    /// The deadline expired; the best state so far is kept.
    Deadline,
    /// No step lowered the cost even with heavy damping.
    NoProgress,
    /// Nothing to optimise (no residuals or no free parameters).
    NothingToDo,
}
