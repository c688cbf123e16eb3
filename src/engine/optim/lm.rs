//! A small dense Levenberg–Marquardt for problems of a few dozen parameters.
//!
//! The problem assembles its own (loss-weighted) normal equations, which
//! keeps this driver independent of how residuals are stored and lets
//! manifold parameters (rotations) define their own update.

use crate::engine::options::{self as opt, Checked};
use nalgebra::{DMatrix, DVector};

/// A least-squares problem: `min Σ ρ(‖r_i(p)‖²)` over parameters `p`.
pub trait LeastSquaresProblem {
    /// The parameters `p` (a pose, a camera and points…), updated by
    /// [`Self::apply_step`] on their tangent space.
    type Params: Clone;

    /// Dimension of the update (tangent space).
    fn num_params(&self) -> usize;

    /// The total (robust) cost at `p`.
    fn cost(&self, params: &Self::Params) -> f64;

    /// Fill `JᵀWJ` and `JᵀWr` (sized `num_params`, zeroed by the caller) at
    /// `p` and return the cost there. The step solves `(JᵀWJ + D) δ = −JᵀWr`.
    fn normal_equations(&self, params: &Self::Params, jtj: &mut DMatrix<f64>, jtr: &mut DVector<f64>) -> f64;

    /// `p ⊞ δ`.
    fn apply_step(&self, params: &Self::Params, step: &DVector<f64>) -> Self::Params;
}

/// Options of [`levenberg_marquardt`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LmOptions {
    /// Accepted steps at most.
    pub max_iterations: usize,
    /// Initial damping, relative to the diagonal of `JᵀWJ`.
    pub initial_lambda: f64,
    /// Stop when the relative cost decrease of an accepted step is below this.
    pub cost_tolerance: f64,
    /// Stop when `‖JᵀWr‖∞` is below this.
    pub gradient_tolerance: f64,
    /// Stop when `‖δ‖` is below this times `(1 + ‖p‖)`-ish (absolute here).
    pub step_tolerance: f64,
}

impl Default for LmOptions {
    fn default() -> Self {
        Self {
            max_iterations: 50,
            initial_lambda: 1e-3,
            cost_tolerance: 1e-10,
            gradient_tolerance: 1e-10,
            step_tolerance: 1e-12,
        }
    }
}

impl LmOptions {
    /// Refuses an initial damping that is not positive (it only grows by
    /// multiplication) and tolerances that are negative or NaN.
    pub fn check(&self) -> Checked {
        opt::positive("initial_lambda", self.initial_lambda)?;
        opt::non_negative("cost_tolerance", self.cost_tolerance)?;
        opt::non_negative("gradient_tolerance", self.gradient_tolerance)?;
        opt::non_negative("step_tolerance", self.step_tolerance)
    }
}

/// Why the optimisation stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LmTermination {
    /// An accepted step lowered the cost by less than `cost_tolerance`.
    CostConverged,
    /// `‖JᵀWr‖∞` fell below `gradient_tolerance`.
    GradientConverged,
    /// The step fell below `step_tolerance`.
    StepConverged,
    /// `max_iterations` steps were taken.
    MaxIterations,
    /// The damping grew without finding a decrease (at a minimum, or stuck).
    DampingExhausted,
}

/// What [`levenberg_marquardt`] did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LmSummary {
    /// `Σ ρ(‖r_i‖²)` at the initial parameters.
    pub initial_cost: f64,
    /// … at the returned parameters (never above `initial_cost`).
    pub final_cost: f64,
    /// Normal-equation evaluations (accepted steps + 1).
    pub iterations: usize,
    /// Why it stopped.
    pub termination: LmTermination,
}

/// Minimise from `initial`; the result never has a higher cost than `initial`.
pub fn levenberg_marquardt<P: LeastSquaresProblem>(
    problem: &P,
    initial: P::Params,
    options: &LmOptions,
) -> (P::Params, LmSummary) {
    let n = problem.num_params();
    let mut jtj = DMatrix::zeros(n, n);
    let mut jtr = DVector::zeros(n);
    let mut params = initial;
    let mut cost = problem.normal_equations(&params, &mut jtj, &mut jtr);
    let initial_cost = cost;
    let mut lambda = options.initial_lambda;
    let mut iterations = 1;
    let mut termination = LmTermination::MaxIterations;
    let mut rejections = 0;
    while iterations <= options.max_iterations {
        if jtr.amax() < options.gradient_tolerance {
            termination = LmTermination::GradientConverged;
            break;
        }
        let mut a = jtj.clone();
        for i in 0..n {
            a[(i, i)] += lambda * (jtj[(i, i)] + 1e-12 * (1.0 + jtj[(i, i)]));
        }
        let step = match a.cholesky() {
            Some(ch) => -ch.solve(&jtr),
            None => {
                lambda *= 10.0;
                rejections += 1;
                if rejections > 20 {
                    termination = LmTermination::DampingExhausted;
                    break;
                }
                continue;
            }
        };
        if step.norm() < options.step_tolerance {
            termination = LmTermination::StepConverged;
            break;
        }
        let candidate = problem.apply_step(&params, &step);
        let new_cost = problem.cost(&candidate);
        if new_cost.is_finite() && new_cost < cost {
            let decrease = (cost - new_cost) / cost.max(1e-300);
            params = candidate;
            lambda = (lambda * 0.1).max(1e-12);
            rejections = 0;
            jtj.fill(0.0);
            jtr.fill(0.0);
            cost = problem.normal_equations(&params, &mut jtj, &mut jtr);
            iterations += 1;
            if decrease < options.cost_tolerance {
                termination = LmTermination::CostConverged;
                break;
            }
        } else {
            lambda *= 10.0;
            rejections += 1;
            if rejections > 20 {
                termination = LmTermination::DampingExhausted;
                break;
            }
        }
    }
    (
        params,
        LmSummary {
            initial_cost,
            final_cost: cost,
            iterations,
            termination,
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rosenbrock as least squares: r = (10 (y − x²), 1 − x).
    struct Rosenbrock;

    impl LeastSquaresProblem for Rosenbrock {
        type Params = [f64; 2];
        fn num_params(&self) -> usize {
            2
        }
        fn cost(&self, p: &[f64; 2]) -> f64 {
            (10.0 * (p[1] - p[0] * p[0])).powi(2) + (1.0 - p[0]).powi(2)
        }
        fn normal_equations(&self, p: &[f64; 2], jtj: &mut DMatrix<f64>, jtr: &mut DVector<f64>) -> f64 {
            let r = [10.0 * (p[1] - p[0] * p[0]), 1.0 - p[0]];
            let j = [[-20.0 * p[0], 10.0], [-1.0, 0.0]];
            for k in 0..2 {
                for a in 0..2 {
                    jtr[a] += j[k][a] * r[k];
                    for b in 0..2 {
                        jtj[(a, b)] += j[k][a] * j[k][b];
                    }
                }
            }
            self.cost(p)
        }
        fn apply_step(&self, p: &[f64; 2], s: &DVector<f64>) -> [f64; 2] {
            [p[0] + s[0], p[1] + s[1]]
        }
    }

    #[test]
    fn minimises_rosenbrock() {
        let opts = LmOptions {
            max_iterations: 200,
            ..Default::default()
        };
        let (p, summary) = levenberg_marquardt(&Rosenbrock, [-1.2, 1.0], &opts);
        assert!(
            (p[0] - 1.0).abs() < 1e-6 && (p[1] - 1.0).abs() < 1e-6,
            "{p:?} {summary:?}"
        );
        assert!(summary.final_cost < 1e-12 && summary.final_cost <= summary.initial_cost);
    }
}
