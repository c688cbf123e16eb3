//! One RANSAC driver for every estimator: MSAC scoring, local optimisation on
//! the inliers (LO-RANSAC), adaptive stopping by confidence, iteration bounds,
//! a deadline and a seeded RNG, all passed in.
//!
//! An estimator says how big a minimal sample is, which models a sample gives,
//! and how far each datum is from a model; optionally how to refit a model on
//! many inliers (the local optimisation) and which samples are degenerate.

use rand::Rng;

use super::deadline::Deadline;
use crate::engine::options::{self as opt, Checked};

/// A model family fitted by RANSAC. Data are indexed `0..num_data()`.
pub trait Estimator {
    /// What a sample is solved for (a pose, a similarity, a fundamental
    /// matrix); cloned when it becomes the best so far.
    type Model: Clone;

    /// Size of a minimal sample.
    fn sample_size(&self) -> usize;

    /// Number of data (correspondences); indices run `0..num_data()`.
    fn num_data(&self) -> usize;

    /// Candidate models from a minimal sample (append to `models`; zero or more).
    fn estimate(&self, sample: &[usize], models: &mut Vec<Self::Model>);

    /// Squared residual of datum `i` under `model` (same unit as `max_error²`).
    fn residual_sq(&self, model: &Self::Model, i: usize) -> f64;

    /// Squared residuals of data `start..start + out.len()`, for scoring. The
    /// default calls [`residual_sq`](Self::residual_sq); an estimator can
    /// override it with a loop the compiler vectorises.
    fn residuals_sq(&self, model: &Self::Model, start: usize, out: &mut [f64]) {
        for (k, r) in out.iter_mut().enumerate() {
            *r = self.residual_sq(model, start + k);
        }
    }

    /// A better model from many inliers (least squares, non-minimal solver).
    /// `None` keeps the current model. Used by local optimisation.
    fn refine(&self, _model: &Self::Model, _inliers: &[usize]) -> Option<Self::Model> {
        None
    }

    /// Reject a sample before solving (e.g. repeated or collinear points).
    fn is_sample_valid(&self, _sample: &[usize]) -> bool {
        true
    }
}

/// Options of [`ransac`]. Defaults suit pixel residuals.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RansacOptions {
    /// Inlier threshold on the residual (not squared).
    pub max_error: f64,
    /// Stop once the chance of having missed an all-inlier sample is below `1 − confidence`.
    pub confidence: f64,
    /// Samples drawn at least, whatever the adaptive stopping says.
    pub min_iterations: usize,
    /// Samples drawn at most (the larger of the two bounds wins).
    pub max_iterations: usize,
    /// Refit on the inliers whenever a new best model appears.
    pub local_optimization: bool,
    /// Refit rounds per local optimisation.
    pub lo_iterations: usize,
    /// Fewer inliers than this is a failure.
    pub min_inliers: usize,
}

impl Default for RansacOptions {
    fn default() -> Self {
        Self {
            max_error: 4.0,
            confidence: 0.9999,
            min_iterations: 20,
            max_iterations: 10_000,
            local_optimization: true,
            lo_iterations: 4,
            min_inliers: 0,
        }
    }
}

impl RansacOptions {
    /// Refuses a threshold that is not a positive number, a confidence
    /// outside (0, 1], no iteration, or fewer iterations at most than at
    /// least.
    pub fn check(&self) -> Checked {
        opt::positive("max_error", self.max_error)?;
        opt::probability("confidence", self.confidence)?;
        opt::count_at_least("max_iterations", self.max_iterations, 1)?;
        opt::ordered_counts(
            "min_iterations",
            self.min_iterations,
            "max_iterations",
            self.max_iterations,
        )
    }
}

/// What RANSAC found.
#[derive(Clone, Debug)]
pub struct RansacReport<M> {
    /// The best model (lowest MSAC score), after local optimisation.
    pub model: M,
    /// Indices of the data within `max_error` of `model`, ascending.
    pub inliers: Vec<usize>,
    /// Samples drawn.
    pub iterations: usize,
    /// MSAC cost: Σ min(r², max_error²); lower is better.
    pub score: f64,
    /// True when the deadline stopped the search before it converged.
    pub stopped_by_deadline: bool,
}

impl<M> RansacReport<M> {
    /// The inliers' share of `num_data` (0 when there are no data).
    pub fn inlier_ratio(&self, num_data: usize) -> f64 {
        if num_data == 0 {
            0.0
        } else {
            self.inliers.len() as f64 / num_data as f64
        }
    }
}

/// Why RANSAC found nothing.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RansacError {
    /// Fewer data than a minimal sample (or an estimator of sample size 0).
    #[error("{have} data, but a minimal sample needs {need}")]
    TooFewData {
        /// Data given.
        have: usize,
        /// The estimator's minimal sample size.
        need: usize,
    },
    /// No sample gave a model with enough inliers.
    #[error("no model found with at least {min_inliers} inliers after {iterations} iterations")]
    NoModel {
        /// Samples drawn.
        iterations: usize,
        /// The inliers a model needed (`RansacOptions::min_inliers`, at least 1).
        min_inliers: usize,
    },
}

/// MSAC score and inlier count of a model.
fn score<E: Estimator>(est: &E, model: &E::Model, threshold_sq: f64) -> (f64, usize) {
    let mut cost = 0.0;
    let mut count = 0;
    for i in 0..est.num_data() {
        let r = est.residual_sq(model, i);
        if r < threshold_sq {
            cost += r;
            count += 1;
        } else {
            cost += threshold_sq;
        }
    }
    (cost, count)
}

/// [`score`], or `None` once the cost reaches `bound` (checked every few
/// data, so the residuals of a block are independent of the test).
fn score_bounded<E: Estimator>(
    est: &E,
    model: &E::Model,
    threshold_sq: f64,
    bound: f64,
) -> Option<(f64, usize)> {
    const BLOCK: usize = 32;
    let n = est.num_data();
    let mut cost = 0.0;
    let mut count = 0;
    let mut start = 0;
    let mut buf = [0.0f64; BLOCK];
    while start < n {
        let end = (start + BLOCK).min(n);
        let out = &mut buf[..end - start];
        est.residuals_sq(model, start, out);
        let mut block = 0.0;
        for &r in out.iter() {
            // NaN and infinite residuals count as outliers.
            count += usize::from(r < threshold_sq);
            block += r.min(threshold_sq);
        }
        cost += block;
        if cost >= bound {
            return None;
        }
        start = end;
    }
    Some((cost, count))
}

fn inliers_of<E: Estimator>(est: &E, model: &E::Model, threshold_sq: f64) -> Vec<usize> {
    (0..est.num_data())
        .filter(|&i| est.residual_sq(model, i) < threshold_sq)
        .collect()
}

/// Iterations needed to draw an all-inlier sample with probability `confidence`.
pub fn required_iterations(inlier_ratio: f64, sample_size: usize, confidence: f64) -> usize {
    let p_good = inlier_ratio.clamp(0.0, 1.0).powi(sample_size as i32);
    if p_good >= 1.0 {
        return 1;
    }
    if p_good <= 0.0 {
        return usize::MAX;
    }
    let n = (1.0 - confidence).ln() / (1.0 - p_good).ln();
    if n.is_finite() {
        n.ceil().max(1.0) as usize
    } else {
        usize::MAX
    }
}

/// Run RANSAC. Deterministic for a given RNG state.
pub fn ransac<E: Estimator, R: Rng + ?Sized>(
    est: &E,
    options: &RansacOptions,
    rng: &mut R,
    deadline: &dyn Deadline,
) -> Result<RansacReport<E::Model>, RansacError> {
    let n = est.num_data();
    let s = est.sample_size();
    if n < s || s == 0 {
        return Err(RansacError::TooFewData { have: n, need: s });
    }
    let threshold_sq = options.max_error * options.max_error;
    let mut best: Option<(E::Model, f64, usize)> = None;
    let mut models = Vec::new();
    let mut sample = vec![0usize; s];
    let mut needed = options.max_iterations;
    let mut iterations = 0;
    let mut stopped_by_deadline = false;

    while iterations < options.max_iterations.max(options.min_iterations)
        && (iterations < options.min_iterations || iterations < needed)
    {
        if deadline.expired() {
            stopped_by_deadline = true;
            break;
        }
        iterations += 1;
        draw_sample(rng, n, &mut sample);
        if !est.is_sample_valid(&sample) {
            continue;
        }
        models.clear();
        est.estimate(&sample, &mut models);
        for model in models.drain(..) {
            // Stop scoring as soon as the partial cost reaches the best one:
            // the cost only grows, so this rejects exactly the same models.
            let bound = best.as_ref().map_or(f64::INFINITY, |b| b.1);
            let Some((cost, count)) = score_bounded(est, &model, threshold_sq, bound) else {
                continue;
            };
            let mut cand = (model, cost, count);
            if options.local_optimization && count > s {
                cand = local_optimize(est, cand, threshold_sq, options.lo_iterations);
            }
            needed = required_iterations(cand.2 as f64 / n as f64, s, options.confidence);
            best = Some(cand);
        }
    }

    match best {
        Some((model, score, count)) if count >= options.min_inliers.max(1) => {
            let inliers = inliers_of(est, &model, threshold_sq);
            Ok(RansacReport {
                model,
                inliers,
                iterations,
                score,
                stopped_by_deadline,
            })
        }
        _ => Err(RansacError::NoModel {
            iterations,
            min_inliers: options.min_inliers.max(1),
        }),
    }
}

/// Refit on inliers while that lowers the cost.
fn local_optimize<E: Estimator>(
    est: &E,
    mut best: (E::Model, f64, usize),
    threshold_sq: f64,
    rounds: usize,
) -> (E::Model, f64, usize) {
    for _ in 0..rounds {
        let inliers = inliers_of(est, &best.0, threshold_sq);
        let Some(refined) = est.refine(&best.0, &inliers) else {
            break;
        };
        let (cost, count) = score(est, &refined, threshold_sq);
        if cost < best.1 {
            best = (refined, cost, count);
        } else {
            break;
        }
    }
    best
}

/// `sample.len()` distinct indices in `0..n`, uniformly (partial rejection sampling;
/// samples are small).
fn draw_sample<R: Rng + ?Sized>(rng: &mut R, n: usize, sample: &mut [usize]) {
    for k in 0..sample.len() {
        loop {
            let i = rng.random_range(0..n);
            if !sample[..k].contains(&i) {
                sample[k] = i;
                break;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::deadline::{NoDeadline, PollBudget};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// Fit y = a x + b to 2-D points.
    struct Line<'a>(&'a [(f64, f64)]);

    impl Estimator for Line<'_> {
        type Model = (f64, f64);
        fn sample_size(&self) -> usize {
            2
        }
        fn num_data(&self) -> usize {
            self.0.len()
        }
        fn estimate(&self, s: &[usize], models: &mut Vec<(f64, f64)>) {
            let (p, q) = (self.0[s[0]], self.0[s[1]]);
            if (q.0 - p.0).abs() > 1e-12 {
                let a = (q.1 - p.1) / (q.0 - p.0);
                models.push((a, p.1 - a * p.0));
            }
        }
        fn residual_sq(&self, m: &(f64, f64), i: usize) -> f64 {
            let (x, y) = self.0[i];
            (m.0 * x + m.1 - y).powi(2)
        }
        fn refine(&self, _m: &(f64, f64), inl: &[usize]) -> Option<(f64, f64)> {
            let n = inl.len() as f64;
            let (sx, sy) = inl
                .iter()
                .fold((0.0, 0.0), |a, &i| (a.0 + self.0[i].0, a.1 + self.0[i].1));
            let (mx, my) = (sx / n, sy / n);
            let (mut sxy, mut sxx) = (0.0, 0.0);
            for &i in inl {
                let (x, y) = self.0[i];
                sxy += (x - mx) * (y - my);
                sxx += (x - mx) * (x - mx);
            }
            (sxx > 0.0).then(|| (sxy / sxx, my - sxy / sxx * mx))
        }
    }

    fn line_data(n: usize, outlier_ratio: f64, seed: u64) -> Vec<(f64, f64)> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|_| {
                let x: f64 = rng.random_range(-10.0..10.0);
                if rng.random::<f64>() < outlier_ratio {
                    (x, rng.random_range(-50.0..50.0))
                } else {
                    (x, 2.0 * x - 1.0 + rng.random_range(-0.1..0.1))
                }
            })
            .collect()
    }

    #[test]
    fn recovers_a_line_at_80_percent_outliers() {
        let data = line_data(500, 0.8, 1);
        let opts = RansacOptions {
            max_error: 0.3,
            ..Default::default()
        };
        let rep = ransac(
            &Line(&data),
            &opts,
            &mut ChaCha8Rng::seed_from_u64(7),
            &NoDeadline,
        )
        .unwrap();
        assert!(
            (rep.model.0 - 2.0).abs() < 0.02 && (rep.model.1 + 1.0).abs() < 0.05,
            "{:?}",
            rep.model
        );
        assert!(rep.inliers.len() > 70, "{} inliers", rep.inliers.len());
        assert!(!rep.stopped_by_deadline);
    }

    #[test]
    fn deterministic_for_a_seed() {
        let data = line_data(200, 0.5, 2);
        let opts = RansacOptions {
            max_error: 0.3,
            ..Default::default()
        };
        let a = ransac(
            &Line(&data),
            &opts,
            &mut ChaCha8Rng::seed_from_u64(3),
            &NoDeadline,
        )
        .unwrap();
        let b = ransac(
            &Line(&data),
            &opts,
            &mut ChaCha8Rng::seed_from_u64(3),
            &NoDeadline,
        )
        .unwrap();
        assert_eq!(a.model, b.model);
        assert_eq!(a.iterations, b.iterations);
    }

    #[test]
    fn adaptive_stopping_and_bounds() {
        let clean = line_data(100, 0.0, 3);
        let opts = RansacOptions {
            max_error: 0.3,
            min_iterations: 5,
            ..Default::default()
        };
        let rep = ransac(
            &Line(&clean),
            &opts,
            &mut ChaCha8Rng::seed_from_u64(1),
            &NoDeadline,
        )
        .unwrap();
        assert!(
            rep.iterations <= 10,
            "clean data should stop early, took {}",
            rep.iterations
        );
        let noisy = line_data(100, 0.9, 4);
        let opts = RansacOptions {
            max_error: 0.3,
            max_iterations: 50,
            min_iterations: 50,
            ..Default::default()
        };
        let rep = ransac(
            &Line(&noisy),
            &opts,
            &mut ChaCha8Rng::seed_from_u64(1),
            &NoDeadline,
        )
        .unwrap();
        assert_eq!(rep.iterations, 50);
    }

    #[test]
    fn deadline_stops_the_search() {
        let data = line_data(100, 0.9, 5);
        let opts = RansacOptions {
            max_error: 0.3,
            min_iterations: 1000,
            ..Default::default()
        };
        let rep = ransac(
            &Line(&data),
            &opts,
            &mut ChaCha8Rng::seed_from_u64(1),
            &PollBudget::new(10),
        )
        .unwrap();
        assert_eq!(rep.iterations, 10);
        assert!(rep.stopped_by_deadline);
    }

    #[test]
    fn too_few_data_and_min_inliers_are_errors() {
        let data = [(0.0, 0.0)];
        let err = ransac(
            &Line(&data),
            &RansacOptions::default(),
            &mut ChaCha8Rng::seed_from_u64(1),
            &NoDeadline,
        );
        assert_eq!(err.unwrap_err(), RansacError::TooFewData { have: 1, need: 2 });
        let data = line_data(20, 0.0, 6);
        let opts = RansacOptions {
            max_error: 0.3,
            min_inliers: 50,
            ..Default::default()
        };
        assert!(matches!(
            ransac(
                &Line(&data),
                &opts,
                &mut ChaCha8Rng::seed_from_u64(1),
                &NoDeadline
            ),
            Err(RansacError::NoModel { .. })
        ));
    }

    #[test]
    fn required_iterations_formula() {
        assert_eq!(required_iterations(1.0, 3, 0.99), 1);
        assert_eq!(required_iterations(0.0, 3, 0.99), usize::MAX);
        // 50 % inliers, 2-point samples, 99 %: log(0.01)/log(0.75) = 16.008…
        assert_eq!(required_iterations(0.5, 2, 0.99), 17);
    }
}
