//! Levenberg–Marquardt refinement of a relative pose `cam2_from_cam1` with the
//! translation on the unit sphere (5 degrees of freedom), minimising a robust
//! loss of the Sampson distances.
//!
//! Parameterisation: `R ← exp([ω]×)·R`, `t ← normalise(t + β₁b₁ + β₂b₂)` with
//! `b₁, b₂` an orthonormal basis of the tangent plane at `t`. Residuals are
//! signed Sampson distances on the normalised image planes times
//! `focal_scale`, so loss scales are in pixels. Jacobians are analytic.

use nalgebra::{Matrix3, SMatrix, SVector, UnitQuaternion, Vector3};

use super::bundle::Termination;
use super::loss::RobustLoss;
use crate::engine::cmp::not_above;
use crate::engine::geometry::{Rigid3, essential_from_pose, skew};
use crate::engine::options::{self as opt, Checked};

/// Options of [`refine_relative_pose`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RelativePoseRefineOptions {
    /// Levenberg–Marquardt iterations at most.
    pub max_iterations: usize,
    /// On the Sampson residuals in pixels (after `focal_scale`).
    pub loss: RobustLoss,
    /// Multiplies the normalised Sampson residuals (the focal length in pixels).
    pub focal_scale: f64,
    /// Stop when an accepted step lowers the cost by less than this share of it.
    pub function_tolerance: f64,
    /// Stop when the largest gradient component is below this.
    pub gradient_tolerance: f64,
    /// Stop when the step (rotation and translation direction) is below this.
    pub parameter_tolerance: f64,
}

impl Default for RelativePoseRefineOptions {
    fn default() -> Self {
        Self {
            max_iterations: 25,
            loss: RobustLoss::Cauchy { scale: 1.0 },
            focal_scale: 1.0,
            function_tolerance: 1e-10,
            gradient_tolerance: 1e-12,
            parameter_tolerance: 1e-10,
        }
    }
}

impl RelativePoseRefineOptions {
    /// Refuses a loss scale or focal scale that is not a positive number and
    /// tolerances that are negative or NaN.
    pub fn check(&self) -> Checked {
        self.check_loss(false)
    }

    /// [`Self::check`], a zero loss scale allowed where the caller replaces
    /// it ([`crate::engine::estimators::relative_pose::RelativePoseOptions`]).
    pub(crate) fn check_loss(&self, zero_scale_allowed: bool) -> Checked {
        opt::nested("loss", self.loss.check_scale(zero_scale_allowed))?;
        opt::positive("focal_scale", self.focal_scale)?;
        opt::non_negative("function_tolerance", self.function_tolerance)?;
        opt::non_negative("gradient_tolerance", self.gradient_tolerance)?;
        opt::non_negative("parameter_tolerance", self.parameter_tolerance)
    }
}

/// What the refinement did. Costs are `½ Σ ρ(rᵢ²)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RelativePoseRefineReport {
    /// The cost at the initial pose.
    pub initial_cost: f64,
    /// The cost at the refined pose (never above `initial_cost`).
    pub final_cost: f64,
    /// Iterations run.
    pub iterations: usize,
    /// Why it stopped.
    pub termination: Termination,
}

/// Signed Sampson residual of `E` and its derivative with respect to the
/// entries of `E` (row-major).
fn sampson_and_gradient(e: &Matrix3<f64>, x1: &Vector3<f64>, x2: &Vector3<f64>) -> (f64, [f64; 9]) {
    let a = e * x1;
    let b = e.transpose() * x2;
    let c = x2.dot(&a);
    let d2 = a.x * a.x + a.y * a.y + b.x * b.x + b.y * b.y;
    if not_above(d2, 0.0) {
        return (0.0, [0.0; 9]);
    }
    let d = d2.sqrt();
    let r = c / d;
    let mut g = [0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            let dc = x2[i] * x1[j];
            let mut dd2 = 0.0;
            if i < 2 {
                dd2 += 2.0 * a[i] * x1[j];
            }
            if j < 2 {
                dd2 += 2.0 * b[j] * x2[i];
            }
            g[3 * i + j] = dc / d - c / (2.0 * d2 * d) * dd2;
        }
    }
    (r, g)
}

fn tangent_basis(t: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let axis = if t.x.abs() <= t.y.abs() && t.x.abs() <= t.z.abs() {
        Vector3::x()
    } else if t.y.abs() <= t.z.abs() {
        Vector3::y()
    } else {
        Vector3::z()
    };
    let b1 = t.cross(&axis).normalize();
    let b2 = t.cross(&b1);
    (b1, b2)
}

fn cost(pose: &Rigid3, x1: &[Vector3<f64>], x2: &[Vector3<f64>], o: &RelativePoseRefineOptions) -> f64 {
    let e = essential_from_pose(pose);
    x1.iter()
        .zip(x2)
        .map(|(a, b)| {
            let (r, _) = sampson_and_gradient(&e, a, b);
            let r = r * o.focal_scale;
            o.loss.evaluate(r * r).0
        })
        .sum::<f64>()
        * 0.5
}

fn apply(pose: &Rigid3, delta: &SVector<f64, 5>) -> Rigid3 {
    let t = pose.translation.normalize();
    let (b1, b2) = tangent_basis(&t);
    let rotation =
        UnitQuaternion::from_scaled_axis(Vector3::new(delta[0], delta[1], delta[2])) * pose.rotation;
    let translation = (t + b1 * delta[3] + b2 * delta[4]).normalize();
    Rigid3::new(rotation, translation)
}

/// Refine `cam2_from_cam1` on correspondences `x1`, `x2` (homogeneous
/// normalised coordinates `(x, y, 1)`). The result has `|t| = 1`.
pub fn refine_relative_pose(
    cam2_from_cam1: &Rigid3,
    x1: &[Vector3<f64>],
    x2: &[Vector3<f64>],
    options: &RelativePoseRefineOptions,
) -> (Rigid3, RelativePoseRefineReport) {
    let n = x1.len().min(x2.len());
    let (x1, x2) = (&x1[..n], &x2[..n]);
    let mut pose = Rigid3::new(cam2_from_cam1.rotation, cam2_from_cam1.translation.normalize());
    let mut current = cost(&pose, x1, x2, options);
    let mut report = RelativePoseRefineReport {
        initial_cost: current,
        final_cost: current,
        iterations: 0,
        termination: Termination::MaxIterations,
    };
    if n < 5 || !current.is_finite() {
        report.termination = Termination::NothingToDo;
        return (pose, report);
    }
    let mut lambda = -1.0;
    let fs = options.focal_scale;
    'outer: while report.iterations < options.max_iterations {
        report.iterations += 1;
        // Normal equations at the current pose.
        let r_mat = pose.rotation_matrix();
        let t = pose.translation;
        let (b1, b2) = tangent_basis(&t);
        let tx = skew(&t);
        let de: [Matrix3<f64>; 5] = [
            tx * skew(&Vector3::x()) * r_mat,
            tx * skew(&Vector3::y()) * r_mat,
            tx * skew(&Vector3::z()) * r_mat,
            skew(&b1) * r_mat,
            skew(&b2) * r_mat,
        ];
        let e = tx * r_mat;
        let mut h = SMatrix::<f64, 5, 5>::zeros();
        let mut g = SVector::<f64, 5>::zeros();
        for (a, b) in x1.iter().zip(x2) {
            let (r, dr) = sampson_and_gradient(&e, a, b);
            let r = r * fs;
            let mut j = SVector::<f64, 5>::zeros();
            for k in 0..5 {
                let m = &de[k];
                let mut s = 0.0;
                for i in 0..3 {
                    for c in 0..3 {
                        s += dr[3 * i + c] * m[(i, c)];
                    }
                }
                j[k] = s * fs;
            }
            let (_, w) = options.loss.evaluate(r * r);
            h += j * j.transpose() * w;
            g += j * (r * w);
        }
        if g.amax() < options.gradient_tolerance {
            report.termination = Termination::GradientTolerance;
            break;
        }
        if lambda < 0.0 {
            lambda = 1e-4 * (0..5).map(|i| h[(i, i)]).fold(0.0, f64::max).max(1e-12);
        }
        loop {
            let mut a = h;
            for i in 0..5 {
                a[(i, i)] += lambda * h[(i, i)].max(1e-12);
            }
            let Some(chol) = a.cholesky() else {
                lambda *= 10.0;
                if lambda > 1e16 {
                    report.termination = Termination::NoProgress;
                    break 'outer;
                }
                continue;
            };
            let delta = chol.solve(&-g);
            let candidate = apply(&pose, &delta);
            let new_cost = cost(&candidate, x1, x2, options);
            if new_cost < current {
                let decrease = current - new_cost;
                pose = candidate;
                current = new_cost;
                lambda = (lambda / 3.0).max(1e-15);
                if decrease < options.function_tolerance * new_cost.max(1e-300) {
                    report.termination = Termination::FunctionTolerance;
                    break 'outer;
                }
                if delta.norm() < options.parameter_tolerance {
                    report.termination = Termination::ParameterTolerance;
                    break 'outer;
                }
                break;
            }
            if delta.norm() < options.parameter_tolerance {
                report.termination = Termination::ParameterTolerance;
                break 'outer;
            }
            lambda *= 10.0;
            if lambda > 1e16 {
                report.termination = Termination::NoProgress;
                break 'outer;
            }
        }
    }
    report.final_cost = current;
    (pose, report)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::solvers::test_support::{random_relative_problem, random_rotation};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn sampson_gradient_matches_finite_differences() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let p = random_relative_problem(&mut rng, 3, 0.01);
        let e = essential_from_pose(&p.cam2_from_cam1);
        let (_, g) = sampson_and_gradient(&e, &p.x1[0], &p.x2[0]);
        for k in 0..9 {
            let mut ep = e;
            ep[(k / 3, k % 3)] += 1e-7;
            let mut em = e;
            em[(k / 3, k % 3)] -= 1e-7;
            let num = (sampson_and_gradient(&ep, &p.x1[0], &p.x2[0]).0
                - sampson_and_gradient(&em, &p.x1[0], &p.x2[0]).0)
                / 2e-7;
            assert!(
                (num - g[k]).abs() < 1e-6 * (1.0 + g[k].abs()),
                "{k}: {num} vs {}",
                g[k]
            );
        }
    }

    #[test]
    fn converges_from_a_perturbed_pose() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        for noise in [0.0, 0.5 / 800.0] {
            let p = random_relative_problem(&mut rng, 100, noise);
            let truth = Rigid3::new(
                p.cam2_from_cam1.rotation,
                p.cam2_from_cam1.translation.normalize(),
            );
            let start = Rigid3::new(
                random_rotation(&mut rng, 0.02) * truth.rotation,
                (truth.translation + Vector3::new(0.03, -0.02, 0.01)).normalize(),
            );
            let options = RelativePoseRefineOptions {
                focal_scale: 800.0,
                ..Default::default()
            };
            let (pose, report) = refine_relative_pose(&start, &p.x1, &p.x2, &options);
            assert!(report.final_cost < report.initial_cost);
            let tol = if noise == 0.0 { 1e-7 } else { 5e-3 };
            assert!(pose.rotation.angle_to(&truth.rotation) < tol, "{report:?}");
            assert!(
                (pose.translation - truth.translation).norm() < 4.0 * tol,
                "{report:?}"
            );
            assert!((pose.translation.norm() - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn robust_loss_resists_outliers() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut p = random_relative_problem(&mut rng, 100, 0.3 / 800.0);
        for k in 0..15 {
            p.x2[k].x += 0.05;
        }
        let truth = Rigid3::new(
            p.cam2_from_cam1.rotation,
            p.cam2_from_cam1.translation.normalize(),
        );
        let options = RelativePoseRefineOptions {
            focal_scale: 800.0,
            ..Default::default()
        };
        let (pose, _) = refine_relative_pose(&truth, &p.x1, &p.x2, &options);
        let plain = RelativePoseRefineOptions {
            loss: RobustLoss::Trivial,
            ..options
        };
        let (ls, _) = refine_relative_pose(&truth, &p.x1, &p.x2, &plain);
        assert!(pose.rotation.angle_to(&truth.rotation) < ls.rotation.angle_to(&truth.rotation));
        assert!(pose.rotation.angle_to(&truth.rotation) < 5e-3);
    }
}
