//! The figures of `gail eval` (the JSON report of README.md's `gail eval`, in the style of the paper's Table 1),
//! computed from per-photo outcomes. Pure arithmetic: the shell localizes,
//! times and writes.

use serde::Serialize;

use crate::engine::geometry::Camera;
use crate::engine::result::{LocalizationResult, Stage};

/// What a photo of the evaluation is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum CaseKind {
    /// A support photo localized with itself left out, or a query with a true camera.
    Positive,
    /// A photo of another place: must be rejected.
    Negative,
}

/// One localized photo.
#[derive(Clone, Debug)]
pub struct EvalCase {
    pub name: String,
    pub kind: CaseKind,
    pub result: LocalizationResult,
    /// The calibrated camera before validation (at the result's resolution).
    pub calibrated: Option<Camera>,
    /// The true camera (positives), at the result's resolution.
    pub truth: Option<Camera>,
    /// Distance from the true camera to the scene (along its optical axis), for the tolerance.
    pub scene_distance: Option<f64>,
    pub seconds: f64,
    /// What the pipeline saw (its trace's summary).
    pub detail: String,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct MeanMedian {
    pub mean: Option<f64>,
    pub median: Option<f64>,
}

impl MeanMedian {
    pub fn of(values: &[f64]) -> Self {
        if values.is_empty() {
            return Self::default();
        }
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let median = if n % 2 == 1 {
            v[n / 2]
        } else {
            0.5 * (v[n / 2 - 1] + v[n / 2])
        };
        Self {
            mean: Some(v.iter().sum::<f64>() / n as f64),
            median: Some(median),
        }
    }
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Negatives {
    pub count: usize,
    pub accepted: usize,
}

/// One photo's line of the report.
#[derive(Clone, Debug, Serialize)]
pub struct CaseReport {
    pub name: String,
    pub kind: CaseKind,
    pub status: String,
    pub stage: Option<Stage>,
    pub reason: Option<String>,
    pub position_error: Option<f64>,
    pub position_error_before_validation: Option<f64>,
    pub rotation_error_deg: Option<f64>,
    pub focal_error_pct: Option<f64>,
    /// The result's stated accuracies (`LocalizationResult::quality`).
    pub position_accuracy: Option<f64>,
    pub rotation_accuracy_deg: Option<f64>,
    pub e_xor: Option<f64>,
    pub e_ssd: Option<f64>,
    /// Accepted with an error over the tolerance (or an accepted negative).
    pub wrong: bool,
    /// The true camera's distance to the scene, the tolerance's reference.
    pub scene_distance: Option<f64>,
    pub seconds: f64,
    pub detail: String,
}

/// The evaluation report `gail eval --json` writes: these fields are its contract.
#[derive(Clone, Debug, Serialize)]
pub struct EvalReport {
    /// Positive photos.
    pub images: usize,
    pub registered_before_validation: f64,
    pub registered_after_validation: f64,
    /// Over accepted positives.
    pub position_error: MeanMedian,
    /// Over every positive that reached a calibrated camera (the paper's "before validation").
    pub position_error_before_validation: MeanMedian,
    pub rotation_error_deg: MeanMedian,
    pub focal_error_pct: MeanMedian,
    /// Accepted positives with a position error over `tolerance` × the scene
    /// distance, plus accepted negatives.
    pub wrongly_accepted: usize,
    /// The tolerance, as a fraction of the camera's distance to the scene.
    pub tolerance: f64,
    pub negatives: Negatives,
    /// The share of accepted positives whose true error lies within their
    /// stated accuracy (a well-stated 68 % accuracy holds for about 0.68).
    pub accuracy_coverage: AccuracyCoverage,
    /// Over the positives (the location's own photos).
    pub seconds_per_query: MeanMedian,
    /// Median milliseconds per stage over the positives.
    pub stage_ms_median: StageMs,
    /// Rejected positives by stage.
    pub rejected_at: StageCounts,
    pub cases: Vec<CaseReport>,
}

/// [`EvalReport::accuracy_coverage`]: `None` with no accepted positive
/// that states its accuracy.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct AccuracyCoverage {
    pub position: Option<f64>,
    pub rotation: Option<f64>,
    /// Accepted positives that state an accuracy.
    pub cases: usize,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct StageMs {
    pub retrieval: f64,
    pub reconstruction: f64,
    pub calibration: f64,
    pub validation: f64,
    pub total: f64,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct StageCounts {
    pub retrieval: usize,
    pub reconstruction: usize,
    pub calibration: usize,
    pub validation: usize,
}

/// Summarise `cases`; `tolerance` is the share of the scene distance beyond
/// which an accepted camera is wrong (issue 7: 0.05).
pub fn summarize(cases: &[EvalCase], tolerance: f64) -> EvalReport {
    let mut reports = Vec::with_capacity(cases.len());
    let (mut positives, mut before, mut after, mut wrong) = (0usize, 0usize, 0usize, 0usize);
    let mut negatives = Negatives::default();
    let (mut pos, mut pos_before, mut rot, mut focal, mut secs) = (vec![], vec![], vec![], vec![], vec![]);
    let mut rejected_at = StageCounts::default();
    let (mut stated, mut within_position, mut within_rotation) = (0usize, 0usize, 0usize);
    let mut stage = [vec![], vec![], vec![], vec![], vec![]];
    for case in cases {
        let accepted = case.result.is_accepted();
        let r = &case.result;
        // Times are the location's own photos': a negative is mostly turned
        // away at retrieval, and counting them made a median of 10 sceaux
        // photos among 33 fountain negatives read 0.08 s instead of 0.55 s.
        if case.kind == CaseKind::Positive {
            secs.push(case.seconds);
            let t = &r.timings_ms;
            for (i, v) in [
                t.retrieval,
                t.reconstruction,
                t.calibration,
                t.validation,
                t.total,
            ]
            .into_iter()
            .enumerate()
            {
                stage[i].push(v as f64);
            }
        }
        let mut report = CaseReport {
            name: case.name.clone(),
            kind: case.kind,
            status: r.status.as_str().into(),
            stage: r.stage,
            reason: r.reason.clone(),
            position_error: None,
            position_error_before_validation: None,
            rotation_error_deg: None,
            focal_error_pct: None,
            position_accuracy: r.quality.as_ref().map(|q| q.position_accuracy),
            rotation_accuracy_deg: r.quality.as_ref().map(|q| q.rotation_accuracy_deg),
            e_xor: r.validation.as_ref().map(|v| v.e_xor),
            e_ssd: r.validation.as_ref().map(|v| v.e_ssd),
            wrong: false,
            scene_distance: case.scene_distance,
            seconds: case.seconds,
            detail: case.detail.clone(),
        };
        match case.kind {
            CaseKind::Negative => {
                negatives.count += 1;
                if accepted {
                    negatives.accepted += 1;
                    wrong += 1;
                    report.wrong = true;
                }
            }
            CaseKind::Positive => {
                positives += 1;
                if case.calibrated.is_some() {
                    before += 1;
                }
                if accepted {
                    after += 1;
                } else if let Some(s) = r.stage {
                    match s {
                        Stage::Retrieval => rejected_at.retrieval += 1,
                        Stage::Reconstruction => rejected_at.reconstruction += 1,
                        Stage::Calibration => rejected_at.calibration += 1,
                        Stage::Validation => rejected_at.validation += 1,
                    }
                }
                if let (Some(c), Some(truth)) = (&case.calibrated, &case.truth) {
                    let e = c.error_to(truth);
                    report.position_error_before_validation = Some(e.position);
                    pos_before.push(e.position);
                    if accepted {
                        report.position_error = Some(e.position);
                        report.rotation_error_deg = Some(e.rotation_deg);
                        report.focal_error_pct = Some(100.0 * e.focal_rel.abs());
                        pos.push(e.position);
                        rot.push(e.rotation_deg);
                        focal.push(100.0 * e.focal_rel.abs());
                        if let Some(q) = &r.quality {
                            stated += 1;
                            within_position += usize::from(e.position <= q.position_accuracy);
                            within_rotation += usize::from(e.rotation_deg <= q.rotation_accuracy_deg);
                        }
                        let limit = tolerance * case.scene_distance.unwrap_or(f64::INFINITY);
                        if e.position > limit {
                            wrong += 1;
                            report.wrong = true;
                        }
                    }
                }
            }
        }
        reports.push(report);
    }
    let fraction = |n: usize| {
        if positives > 0 {
            n as f64 / positives as f64
        } else {
            0.0
        }
    };
    let median = |v: &Vec<f64>| MeanMedian::of(v).median.unwrap_or(0.0);
    EvalReport {
        images: positives,
        registered_before_validation: fraction(before),
        registered_after_validation: fraction(after),
        position_error: MeanMedian::of(&pos),
        position_error_before_validation: MeanMedian::of(&pos_before),
        rotation_error_deg: MeanMedian::of(&rot),
        focal_error_pct: MeanMedian::of(&focal),
        wrongly_accepted: wrong,
        tolerance,
        negatives,
        accuracy_coverage: AccuracyCoverage {
            position: (stated > 0).then(|| within_position as f64 / stated as f64),
            rotation: (stated > 0).then(|| within_rotation as f64 / stated as f64),
            cases: stated,
        },
        seconds_per_query: MeanMedian::of(&secs),
        stage_ms_median: StageMs {
            retrieval: median(&stage[0]),
            reconstruction: median(&stage[1]),
            calibration: median(&stage[2]),
            validation: median(&stage[3]),
            total: median(&stage[4]),
        },
        rejected_at,
        cases: reports,
    }
}

/// The share of accepted photos a stated accuracy should hold for: a 68 %
/// radius, as ARCore states its own.
pub const ACCURACY_COVERAGE_TARGET: f64 = 0.68;

/// What [`fit_accuracy_scale`] measured.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct AccuracyFit {
    /// The new scale: the current one times the fitted ratio.
    pub position: f64,
    pub rotation: f64,
    /// Accepted positives that state an accuracy (the fit's sample).
    pub cases: usize,
    /// The coverage of a scale fitted on half of the cases (alternate ones)
    /// and checked on the other half, both ways, averaged: what the fitted
    /// scale may be expected to hold for on photos it was not fitted on.
    pub cross_validated: AccuracyCoverage,
}

/// The smallest factor `s` such that at least `target` of `ratios` are
/// within `s` (`ratio ≤ s`); `None` for no ratio.
fn coverage_factor(ratios: &[f64], target: f64) -> Option<f64> {
    let mut r: Vec<f64> = ratios.iter().copied().filter(|x| x.is_finite()).collect();
    if r.is_empty() {
        return None;
    }
    r.sort_by(f64::total_cmp);
    let k = ((target * r.len() as f64).ceil() as usize).clamp(1, r.len());
    Some(r[k - 1])
}

fn share_within(ratios: &[f64], factor: f64) -> f64 {
    ratios.iter().filter(|&&x| x <= factor).count() as f64 / ratios.len() as f64
}

/// The location's accuracy scale that makes its stated accuracies hold for
/// [`ACCURACY_COVERAGE_TARGET`] of `report`'s accepted positives (each
/// true error over its stated accuracy, for position and rotation), given
/// the scale `current` the report was made with. `None` with fewer than
/// `min_cases` accepted positives stating one: too few to measure.
pub fn fit_accuracy_scale(
    report: &EvalReport,
    current: crate::engine::pipeline::AccuracyScale,
    min_cases: usize,
) -> Option<AccuracyFit> {
    let stated: Vec<(f64, f64)> = report
        .cases
        .iter()
        .filter(|c| c.kind == CaseKind::Positive && c.status == "accepted")
        .filter_map(|c| {
            let ratio = |e: Option<f64>, a: Option<f64>| match (e, a) {
                (Some(e), Some(a)) if a > 0.0 => Some(e / a),
                _ => None,
            };
            Some((
                ratio(c.position_error, c.position_accuracy)?,
                ratio(c.rotation_error_deg, c.rotation_accuracy_deg)?,
            ))
        })
        .collect();
    if stated.len() < min_cases.max(2) {
        return None;
    }
    let target = ACCURACY_COVERAGE_TARGET;
    let (position, rotation): (Vec<f64>, Vec<f64>) = stated.iter().copied().unzip();
    let fit_p = coverage_factor(&position, target)?;
    let fit_r = coverage_factor(&rotation, target)?;
    // Cross-validation on alternate cases.
    let half = |v: &[f64], odd: usize| -> Vec<f64> {
        v.iter()
            .enumerate()
            .filter(|(i, _)| i % 2 == odd)
            .map(|(_, x)| *x)
            .collect()
    };
    let held_out = |v: &[f64]| -> Option<f64> {
        let (even, odd) = (half(v, 0), half(v, 1));
        let a = share_within(&odd, coverage_factor(&even, target)?);
        let b = share_within(&even, coverage_factor(&odd, target)?);
        Some(0.5 * (a + b))
    };
    Some(AccuracyFit {
        position: current.position * fit_p,
        rotation: current.rotation * fit_r,
        cases: stated.len(),
        cross_validated: AccuracyCoverage {
            position: held_out(&position),
            rotation: held_out(&rotation),
            cases: stated.len(),
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::geometry::Intrinsics;
    use nalgebra::{Point3, Vector3};

    fn camera(x: f64, focal: f64) -> Camera {
        Camera::look_at(
            Intrinsics::centred(640, 480, focal),
            Point3::new(x, 0.0, 10.0),
            Point3::origin(),
            Vector3::y(),
        )
    }

    fn case(kind: CaseKind, accepted: bool, calibrated: Option<Camera>) -> EvalCase {
        let mut result = LocalizationResult::rejected(
            None,
            crate::engine::result::RejectionCode::RangeMapsDisagree,
            "no",
        );
        if accepted {
            result.status = crate::engine::result::Status::Accepted;
            result.stage = None;
            result.reason = None;
        }
        EvalCase {
            name: "p".into(),
            kind,
            result,
            calibrated,
            truth: Some(camera(0.0, 500.0)),
            scene_distance: Some(10.0),
            seconds: 1.0,
            detail: String::new(),
        }
    }

    #[test]
    fn counts_registrations_errors_and_wrong_acceptances() {
        let cases = vec![
            case(CaseKind::Positive, true, Some(camera(0.1, 505.0))),
            case(CaseKind::Positive, true, Some(camera(0.3, 500.0))),
            // Accepted 1 m off at 10 m: over the 5 % tolerance.
            case(CaseKind::Positive, true, Some(camera(1.0, 500.0))),
            case(CaseKind::Positive, false, Some(camera(2.0, 500.0))),
            case(CaseKind::Positive, false, None),
            case(CaseKind::Negative, false, None),
            case(CaseKind::Negative, true, Some(camera(0.0, 500.0))),
        ];
        let r = summarize(&cases, 0.05);
        assert_eq!(r.images, 5);
        assert!((r.registered_before_validation - 0.8).abs() < 1e-12);
        assert!((r.registered_after_validation - 0.6).abs() < 1e-12);
        assert_eq!(r.wrongly_accepted, 2);
        assert_eq!(
            r.negatives,
            Negatives {
                count: 2,
                accepted: 1
            }
        );
        assert!((r.position_error.median.unwrap() - 0.3).abs() < 1e-6);
        assert!((r.focal_error_pct.median.unwrap() - 0.0).abs() < 1e-9);
        assert_eq!(r.rejected_at.validation, 2);
        // Before validation: 0.1, 0.3, 1.0, 2.0.
        assert!((r.position_error_before_validation.median.unwrap() - 0.65).abs() < 1e-6);
        // No result stated an accuracy.
        assert_eq!(r.accuracy_coverage, AccuracyCoverage::default());
    }

    #[test]
    fn accuracy_coverage_counts_accepted_positives_within_their_stated_accuracy() {
        let with_quality = |mut c: EvalCase, position_accuracy: f64| {
            c.result.quality = Some(crate::engine::result::Quality {
                position_accuracy,
                position_accuracy_m: None,
                rotation_accuracy_deg: 3.0,
                focal_accuracy_pct: None,
                inliers: 10,
                correspondences: 12,
                inlier_rms_px: 1.0,
                max_e_xor: 0.15,
                max_e_ssd: 0.05,
            });
            c
        };
        let cases = vec![
            // 0.1 off, stated 0.2: within.
            with_quality(case(CaseKind::Positive, true, Some(camera(0.1, 500.0))), 0.2),
            // 0.3 off, stated 0.2: outside.
            with_quality(case(CaseKind::Positive, true, Some(camera(0.3, 500.0))), 0.2),
            // 0.5 off, stated 1: within.
            with_quality(case(CaseKind::Positive, true, Some(camera(0.5, 500.0))), 1.0),
            // Rejected and negatives do not count.
            with_quality(case(CaseKind::Positive, false, Some(camera(9.0, 500.0))), 0.1),
            with_quality(case(CaseKind::Negative, true, Some(camera(0.0, 500.0))), 0.1),
        ];
        let r = summarize(&cases, 0.05);
        assert_eq!(r.accuracy_coverage.cases, 3);
        assert!((r.accuracy_coverage.position.unwrap() - 2.0 / 3.0).abs() < 1e-12);
        // The cameras look at the origin from 0.1, 0.3 and 0.5 beside the
        // truth at 10: turned 0.6°, 1.7° and 2.9°, all within 3°.
        assert_eq!(r.accuracy_coverage.rotation, Some(1.0));
        assert_eq!(r.cases[1].position_accuracy, Some(0.2));
    }

    #[test]
    fn the_accuracy_scale_is_fitted_to_hold_for_68_percent() {
        let stated = |mut c: EvalCase| {
            c.result.quality = Some(crate::engine::result::Quality {
                position_accuracy: 1.0,
                position_accuracy_m: None,
                rotation_accuracy_deg: 3.0,
                focal_accuracy_pct: None,
                inliers: 10,
                correspondences: 12,
                inlier_rms_px: 1.0,
                max_e_xor: 0.15,
                max_e_ssd: 0.05,
            });
            c
        };
        // Errors 0.1, 0.2, …, 1.0, each stated as 1.
        let mut cases: Vec<EvalCase> = (1..=10)
            .map(|i| {
                stated(case(
                    CaseKind::Positive,
                    true,
                    Some(camera(0.1 * i as f64, 500.0)),
                ))
            })
            .collect();
        // Rejected photos and negatives are not the fit's.
        cases.push(stated(case(CaseKind::Positive, false, Some(camera(9.0, 500.0)))));
        cases.push(stated(case(CaseKind::Negative, true, Some(camera(5.0, 500.0)))));
        let report = summarize(&cases, 0.5);
        let current = crate::engine::pipeline::AccuracyScale {
            position: 2.0,
            rotation: 1.0,
        };
        let fit = fit_accuracy_scale(&report, current, 6).unwrap();
        assert_eq!(fit.cases, 10);
        // The 7th of 10 ratios (0.7) holds for 70 %, the least at or over
        // 68 %; on top of the scale the report was made with.
        assert!((fit.position - 1.4).abs() < 1e-9, "{fit:?}");
        // Each camera looks at the origin from x beside the truth at 10:
        // turned atan(x / 10); the 7th (0.7) over the 3° stated.
        let seventh = (0.07f64).atan().to_degrees() / 3.0;
        assert!((fit.rotation - seventh).abs() < 1e-6, "{fit:?}");
        // Fitted on 0.1, 0.3, … (0.7) it holds for 3 of 0.2, 0.4, …; fitted
        // on those (0.8), for 4 of the first: 0.7 on average.
        assert!(
            (fit.cross_validated.position.unwrap() - 0.7).abs() < 1e-9,
            "{fit:?}"
        );
        // Too few cases to measure.
        assert_eq!(fit_accuracy_scale(&report, current, 11), None);
        assert_eq!(coverage_factor(&[], 0.68), None);
    }

    #[test]
    fn mean_median_of_even_and_empty() {
        assert_eq!(MeanMedian::of(&[]), MeanMedian::default());
        let m = MeanMedian::of(&[4.0, 1.0, 3.0, 2.0]);
        assert_eq!(m.median, Some(2.5));
        assert_eq!(m.mean, Some(2.5));
    }
}
