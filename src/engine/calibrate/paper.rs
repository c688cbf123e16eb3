//! The paper's calibration: RANSAC whose candidates are scored on the mesh.
//!
//! Each candidate camera `C'_X` (Tsai's calibration of a sample of
//! correspondences with distinct query features, or P3P with known
//! intrinsics) is judged by casting every query feature's ray through it onto
//! the mesh and measuring, for each correspondence, the 3D distance between
//! the hit and the correspondence's mesh point. A ray that misses the mesh is
//! a *miss*; a candidate with `max_miss_ratio` or more misses is out; among
//! the others the lowest mean (truncated) distance wins.
//!
//! The robust threshold: an angle, written as `threshold_px` pixels at the
//! candidate's focal length and turned into a distance at each point's range
//! from the candidate's centre (`τ_i = threshold_px · range_i / f`). Why not a
//! fixed length: the scene's unit is arbitrary (SfM units, metres) and the
//! error of a lifted point grows with its range, so a length that suits the
//! near façade rejects the far one. Why not a multiple of the candidate's
//! median distance: it is lenient exactly to the bad candidates, whose median
//! is large.

use nalgebra::Point2;
use rand::Rng;

use crate::engine::deadline::Deadline;
use crate::engine::estimators::PoseModel;
use crate::engine::geometry::{Camera, Intrinsics};
use crate::engine::mesh::RayCaster;
use crate::engine::ransac::{Estimator, required_iterations};

use super::Correspondences;

/// What casting the query features through one candidate gave.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshScore {
    /// Mean over all correspondences of the hit-to-point distance in units
    /// of its threshold, truncated at 1 (misses and far hits count 1): lower
    /// is better. In units of the threshold because the threshold itself
    /// depends on the candidate: a plain mean of lengths would favour a
    /// candidate crowding the points, whose thresholds are all short.
    pub truncated_mean: f64,
    /// Correspondences whose ray missed the mesh.
    pub misses: usize,
    /// Correspondences whose hit lies beyond the threshold from their point.
    pub far: usize,
    /// Correspondences whose hit lies within the threshold, ascending.
    pub inliers: Vec<usize>,
    /// Mean distance over `inliers` (world units); 0 when there are none.
    pub mean_inlier_distance: f64,
}

/// Why [`MeshScorer::score_bounded`] stopped early.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ScoreCut {
    /// The summed distance reached the bound: it cannot beat the best.
    Bound,
    /// The misses reached the limit.
    Misses,
}

/// Casts the query features through candidate cameras onto the mesh.
pub struct MeshScorer<'a> {
    caster: &'a RayCaster,
    corr: &'a Correspondences,
    /// One pixel per distinct query feature: duplicates share their ray.
    feature_pixels: Vec<Point2<f64>>,
    /// The correspondences of feature `f`: `corr_of[corr_start[f]..corr_start[f + 1]]`.
    corr_start: Vec<usize>,
    corr_of: Vec<usize>,
    threshold_px: f64,
}

impl<'a> MeshScorer<'a> {
    /// A scorer of candidate cameras against `corr` on `caster`'s mesh, its
    /// robust threshold `threshold_px` pixels at a candidate's focal length
    /// (see the module documentation).
    pub fn new(caster: &'a RayCaster, corr: &'a Correspondences, threshold_px: f64) -> Self {
        let mut index = std::collections::HashMap::new();
        let mut feature_pixels = Vec::new();
        let feature_of: Vec<usize> = corr
            .query_features
            .iter()
            .zip(&corr.pixels)
            .map(|(&f, p)| {
                *index.entry(f).or_insert_with(|| {
                    feature_pixels.push(*p);
                    feature_pixels.len() - 1
                })
            })
            .collect();
        let mut corr_start = vec![0usize; feature_pixels.len() + 1];
        for &f in &feature_of {
            corr_start[f + 1] += 1;
        }
        for f in 0..feature_pixels.len() {
            corr_start[f + 1] += corr_start[f];
        }
        let mut next = corr_start.clone();
        let mut corr_of = vec![0usize; feature_of.len()];
        for (i, &f) in feature_of.iter().enumerate() {
            corr_of[next[f]] = i;
            next[f] += 1;
        }
        Self {
            caster,
            corr,
            feature_pixels,
            corr_start,
            corr_of,
            threshold_px,
        }
    }

    /// Number of distinct query features.
    pub fn num_features(&self) -> usize {
        self.feature_pixels.len()
    }

    /// Score `camera` (no distortion). Rays are cast in parallel; the result
    /// does not depend on the thread count.
    pub fn score(&self, camera: &Camera) -> MeshScore {
        // Unbounded, it can only stop on a pixel without a ray, which a
        // camera without distortion never has: all missed, then.
        self.score_bounded(camera, f64::INFINITY, usize::MAX)
            .unwrap_or_else(|_| MeshScore {
                truncated_mean: 1.0,
                misses: self.corr.len(),
                far: 0,
                inliers: Vec::new(),
                mean_inlier_distance: 0.0,
            })
    }

    /// [`score`](Self::score), or why it stopped as soon as the candidate
    /// cannot win or stay: its summed (normalised, truncated) distance reaches
    /// `bound_sum`, or its misses reach `max_misses`. Both only grow as
    /// features are cast, so this rejects exactly the candidates the full
    /// score would, and most candidates are rejected after a chunk or two.
    pub fn score_bounded(
        &self,
        camera: &Camera,
        bound_sum: f64,
        max_misses: usize,
    ) -> Result<MeshScore, ScoreCut> {
        /// Features cast per parallel batch.
        const CHUNK: usize = 512;
        let centre = camera.position();
        let focal = camera.intrinsics.fx.max(1e-12);
        let (mut total, mut inlier_total) = (0.0, 0.0);
        let (mut misses, mut far) = (0, 0);
        let mut inliers = Vec::new();
        let mut rays = Vec::with_capacity(CHUNK);
        for start in (0..self.feature_pixels.len()).step_by(CHUNK) {
            let end = (start + CHUNK).min(self.feature_pixels.len());
            rays.clear();
            // Every pixel gives a ray for a camera without distortion.
            rays.extend(
                self.feature_pixels[start..end]
                    .iter()
                    .filter_map(|p| camera.ray_in_world(p)),
            );
            if rays.len() != end - start {
                return Err(ScoreCut::Misses);
            }
            let hits = self.caster.closest_hits(&rays, f64::INFINITY);
            for (f, hit) in (start..end).zip(&hits) {
                for &i in &self.corr_of[self.corr_start[f]..self.corr_start[f + 1]] {
                    let point = &self.corr.points[i];
                    let tau = self.threshold_px * (point - centre).norm() / focal;
                    match hit {
                        None => {
                            misses += 1;
                            total += 1.0;
                        }
                        Some(hit) => {
                            let d = (hit.point_in_world - point).norm();
                            if d <= tau {
                                inliers.push(i);
                                inlier_total += d;
                                total += d / tau;
                            } else {
                                far += 1;
                                total += 1.0;
                            }
                        }
                    }
                }
            }
            if misses >= max_misses {
                return Err(ScoreCut::Misses);
            }
            if total >= bound_sum {
                return Err(ScoreCut::Bound);
            }
        }
        inliers.sort_unstable();
        let n = self.corr.len().max(1) as f64;
        Ok(MeshScore {
            truncated_mean: total / n,
            misses,
            far,
            mean_inlier_distance: if inliers.is_empty() {
                0.0
            } else {
                inlier_total / inliers.len() as f64
            },
            inliers,
        })
    }
}

/// Settings of [`mesh_ransac`] (from `PaperOptions`).
#[derive(Clone, Copy, Debug)]
pub(super) struct MeshRansacSettings {
    pub min_iterations: usize,
    pub max_iterations: usize,
    pub confidence: f64,
    pub max_miss_ratio: f64,
    pub far_counts_as_miss: bool,
    pub local_optimization: bool,
    /// Fewer mesh inliers than this is no camera.
    pub min_inliers: usize,
}

pub(super) struct MeshRansacResult {
    pub camera: Camera,
    pub score: MeshScore,
    pub iterations: usize,
    pub stopped_by_deadline: bool,
}

/// Why [`mesh_ransac`] found nothing.
pub(super) struct MeshRansacFailure {
    pub iterations: usize,
    pub candidates: usize,
    pub rejected_by_misses: usize,
    pub stopped_by_deadline: bool,
}

/// RANSAC over `est`'s candidates, scored on the mesh. `intrinsics_of` gives
/// a candidate's intrinsics (its focal at the centre, or the known ones);
/// `polish` may refit a candidate on its own sample (a robust fit) before it
/// is scored, `None` to keep it as the solver gave it.
#[allow(clippy::type_complexity)]
pub(super) fn mesh_ransac<E, R>(
    est: &E,
    scorer: &MeshScorer<'_>,
    intrinsics_of: &dyn Fn(&PoseModel) -> Intrinsics,
    polish: &dyn Fn(&PoseModel, &[usize]) -> Option<PoseModel>,
    settings: &MeshRansacSettings,
    rng: &mut R,
    deadline: &dyn Deadline,
) -> Result<MeshRansacResult, MeshRansacFailure>
where
    E: Estimator<Model = PoseModel>,
    R: Rng + ?Sized,
{
    let n = scorer.corr.len();
    let s = est.sample_size();
    let mut sample = vec![0usize; s];
    let mut models = Vec::new();
    let mut best: Option<(PoseModel, Camera, MeshScore)> = None;
    let (mut iterations, mut candidates, mut rejected) = (0, 0, 0);
    let mut needed = settings.max_iterations;
    let mut stopped_by_deadline = false;
    let max_misses = (settings.max_miss_ratio * n as f64).ceil() as usize;
    // "Fewer than 10 % misses": a share of exactly max_miss_ratio is out.
    let max_misses = max_misses.max(1);
    // `bound`: the best mean so far (a candidate must beat it to matter).
    let evaluate = |model: &PoseModel, bound: f64| -> Result<(Camera, MeshScore), bool> {
        let camera = Camera::new(intrinsics_of(model), model.cam_from_world());
        let ray_misses = if settings.far_counts_as_miss {
            usize::MAX
        } else {
            max_misses
        };
        let score = scorer
            .score_bounded(&camera, bound * n as f64, ray_misses)
            .map_err(|cut| cut == ScoreCut::Misses)?;
        let misses = score.misses + if settings.far_counts_as_miss { score.far } else { 0 };
        if misses < max_misses {
            Ok((camera, score))
        } else {
            Err(true)
        }
    };
    while iterations < settings.max_iterations
        && (iterations < settings.min_iterations || iterations < needed)
    {
        if deadline.expired() {
            stopped_by_deadline = true;
            break;
        }
        iterations += 1;
        if !draw_distinct_features(rng, &scorer.corr.query_features, &mut sample) {
            continue;
        }
        models.clear();
        est.estimate(&sample, &mut models);
        for model in models.drain(..) {
            candidates += 1;
            let model = polish(&model, &sample).unwrap_or(model);
            let bound = best.as_ref().map_or(f64::INFINITY, |b| b.2.truncated_mean);
            let (camera, score) = match evaluate(&model, bound) {
                Ok(found) => found,
                Err(by_misses) => {
                    // Cut short by the bound, it may have had too many
                    // misses too: this counts the certain ones.
                    rejected += usize::from(by_misses);
                    continue;
                }
            };
            if score.truncated_mean >= bound {
                continue;
            }
            let mut cand = (model, camera, score);
            if settings.local_optimization {
                // LO on the mesh inliers (Tsai's or P3P's non-linear stage on
                // many points), kept only if the mesh agrees better.
                for _ in 0..4 {
                    if cand.2.inliers.len() <= s {
                        break;
                    }
                    let Some(refined) = est.refine(&cand.0, &cand.2.inliers) else {
                        break;
                    };
                    match evaluate(&refined, cand.2.truncated_mean) {
                        Ok((c, sc)) if sc.truncated_mean < cand.2.truncated_mean => {
                            cand = (refined, c, sc);
                        }
                        _ => break,
                    }
                }
            }
            needed = required_iterations(cand.2.inliers.len() as f64 / n as f64, s, settings.confidence);
            best = Some(cand);
        }
    }
    match best {
        Some((_, camera, score)) if score.inliers.len() >= settings.min_inliers.max(1) => {
            Ok(MeshRansacResult {
                camera,
                score,
                iterations,
                stopped_by_deadline,
            })
        }
        _ => Err(MeshRansacFailure {
            iterations,
            candidates,
            rejected_by_misses: rejected,
            stopped_by_deadline,
        }),
    }
}

/// Fill `sample` with distinct correspondences of distinct query features
/// (the paper's rule: one feature's duplicates are alternatives, not
/// independent evidence). `false` if rejection sampling gave up.
fn draw_distinct_features<R: Rng + ?Sized>(rng: &mut R, features: &[usize], sample: &mut [usize]) -> bool {
    let n = features.len();
    let mut attempts = 0;
    let mut k = 0;
    while k < sample.len() {
        attempts += 1;
        if attempts > 100 * sample.len() + 100 {
            return false;
        }
        let i = rng.random_range(0..n);
        if sample[..k].iter().any(|&j| j == i || features[j] == features[i]) {
            continue;
        }
        sample[k] = i;
        k += 1;
    }
    true
}
