//! Synthetic-scene tests of verification and reconstruction.

use nalgebra::Point3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::synthetic::{SyntheticSfm, SyntheticSfmOptions, generate};
use super::*;
use crate::engine::deadline::{NoDeadline, PollBudget};
use crate::engine::geometry::Sim3;
use crate::engine::solvers::similarity::similarity_from_points;

fn small(seed: u64, options: SyntheticSfmOptions) -> SyntheticSfm {
    generate(&options, &mut ChaCha8Rng::seed_from_u64(seed))
}

/// A 12-view problem (11 calibrated + query), 1,500 keypoints per view.
fn options() -> SyntheticSfmOptions {
    SyntheticSfmOptions {
        num_views: 12,
        num_points: 3_000,
        keypoints_per_view: 1_500,
        outlier_ratio: 0.25,
        ..SyntheticSfmOptions::default()
    }
}

fn verify_all(s: &SyntheticSfm, seed: u64) -> Vec<VerifiedPair> {
    let views = s.views();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    s.pairs
        .iter()
        .filter_map(|p| {
            verify_pair(
                &views[p.a],
                &views[p.b],
                p,
                &VerifyOptions::default(),
                &mut rng,
                &NoDeadline,
            )
        })
        .collect()
}

/// `truth_from_gamma` by least squares over the registered support centres.
fn align(s: &SyntheticSfm, r: &Reconstruction) -> Sim3 {
    let (mut truth, mut gamma) = (Vec::new(), Vec::new());
    for v in 0..s.cameras.len() {
        if v == s.query {
            continue;
        }
        if let Some(c) = &r.cameras[v] {
            truth.push(s.cameras[v].position());
            gamma.push(c.position());
        }
    }
    similarity_from_points(&truth, &gamma).expect("non-degenerate centres")
}

struct QueryError {
    position_rel: f64,
    rotation_deg: f64,
    focal_rel: f64,
    worst_support_rel: f64,
}

fn query_error(s: &SyntheticSfm, r: &Reconstruction) -> QueryError {
    let sim = align(s, r);
    let q = r.cameras[s.query].expect("query registered");
    let truth = &s.cameras[s.query];
    let pos: Point3<f64> = sim.transform_point(&q.position());
    let cam_from_truth = sim.transform_cam_from(&q.cam_from_world);
    let worst_support_rel = (0..s.cameras.len())
        .filter(|&v| v != s.query)
        .filter_map(|v| {
            let c = r.cameras[v]?;
            Some((sim.transform_point(&c.position()) - s.cameras[v].position()).norm() / s.scene_size)
        })
        .fold(0.0, f64::max);
    QueryError {
        position_rel: (pos - truth.position()).norm() / s.scene_size,
        rotation_deg: cam_from_truth
            .rotation
            .angle_to(&truth.cam_from_world.rotation)
            .to_degrees(),
        focal_rel: (q.intrinsics.fx / truth.intrinsics.fx - 1.0).abs(),
        worst_support_rel,
    }
}

fn check_accurate(s: &SyntheticSfm, r: &Reconstruction) {
    assert_eq!(r.num_registered(), s.cameras.len(), "all views registered");
    assert!(!r.stopped_by_deadline);
    let e = query_error(s, r);
    eprintln!(
        "query: position {:.5} of the scene, rotation {:.3}°, focal {:.5}; worst support {:.5}; {} points, rms {:.3} px",
        e.position_rel,
        e.rotation_deg,
        e.focal_rel,
        e.worst_support_rel,
        r.points_in_gamma.len(),
        r.reprojection_rms_px
    );
    assert!(
        e.position_rel < 0.005,
        "query position error {:.5} of the scene",
        e.position_rel
    );
    assert!(
        e.rotation_deg < 0.3,
        "query rotation error {:.3}°",
        e.rotation_deg
    );
    assert!(e.focal_rel < 0.01, "query focal error {:.4}", e.focal_rel);
    assert!(
        e.worst_support_rel < 0.005,
        "support error {:.5}",
        e.worst_support_rel
    );
    assert!(r.reprojection_rms_px < 1.0, "rms {}", r.reprojection_rms_px);
    assert!(
        r.points_in_gamma.len() > 1000,
        "{} points",
        r.points_in_gamma.len()
    );
    assert_eq!(r.points_in_gamma.len(), r.tracks.len());
    // Observations name true correspondences: nearly every track images one point.
    let pure = r
        .tracks
        .iter()
        .filter(|t| {
            let p = s.point_of[t[0].0][t[0].1 as usize];
            p.is_some() && t.iter().all(|&(v, k)| s.point_of[v][k as usize] == p)
        })
        .count();
    assert!(
        pure as f64 > 0.98 * r.tracks.len() as f64,
        "{pure} of {} tracks pure",
        r.tracks.len()
    );
}

#[test]
fn reconstructs_an_arc_and_the_unknown_focal_query() {
    let s = small(1, options());
    let pairs = verify_all(&s, 2);
    assert!(pairs.len() > 30, "{} verified pairs", pairs.len());
    let r = reconstruct(
        &s.views(),
        &pairs,
        &SfmOptions::default(),
        &mut ChaCha8Rng::seed_from_u64(3),
        &NoDeadline,
    )
    .unwrap();
    check_accurate(&s, &r);
    // Deterministic for a seed.
    let again = reconstruct(
        &s.views(),
        &pairs,
        &SfmOptions::default(),
        &mut ChaCha8Rng::seed_from_u64(3),
        &NoDeadline,
    )
    .unwrap();
    assert_eq!(r, again);
}

#[test]
fn star_pairs_distortion_and_a_focal_prior() {
    // Only query–support pairs: support views connect through the query's
    // keypoints; supports with barrel distortion; a prior 10 % off.
    let s = small(
        4,
        SyntheticSfmOptions {
            star: true,
            support_k1: -0.08,
            query_focal_prior_ratio: Some(1.1),
            ..options()
        },
    );
    let pairs = verify_all(&s, 5);
    assert_eq!(pairs.len(), s.cameras.len() - 1);
    let r = reconstruct(
        &s.views(),
        &pairs,
        &SfmOptions::default(),
        &mut ChaCha8Rng::seed_from_u64(6),
        &NoDeadline,
    )
    .unwrap();
    check_accurate(&s, &r);
    // Calibrated views come back with the intrinsics they were given.
    for v in 0..s.cameras.len() {
        if let Some(k) = s.intrinsics[v] {
            assert_eq!(r.cameras[v].unwrap().intrinsics, k);
        }
    }
}

#[test]
fn verification_keeps_true_matches_and_rejects_random_ones() {
    let s = small(7, options());
    let views = s.views();
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let o = VerifyOptions::default();
    // A calibrated pair (essential) and a pair with the query (fundamental).
    let calibrated = s
        .pairs
        .iter()
        .find(|p| p.b != s.query && p.matches.len() > 400)
        .unwrap();
    let with_query = s
        .pairs
        .iter()
        .find(|p| p.b == s.query && p.matches.len() > 400)
        .unwrap();
    for pair in [calibrated, with_query] {
        let v = verify_pair(&views[pair.a], &views[pair.b], pair, &o, &mut rng, &NoDeadline).unwrap();
        let truth = s.true_matches(pair);
        let kept_true = s.true_matches(&ViewPair {
            a: pair.a,
            b: pair.b,
            matches: v.inliers.clone(),
        });
        assert!(kept_true as f64 > 0.95 * truth as f64, "{kept_true} of {truth}");
        assert!(kept_true as f64 > 0.97 * v.inliers.len() as f64);
        assert_eq!(v.b_from_a.is_some(), pair.b != s.query);
        if let Some(pose) = v.b_from_a {
            let t = s.cameras[pair.b].cam_from_world.rotation
                * s.cameras[pair.a].cam_from_world.rotation.inverse();
            let err = pose.rotation.angle_to(&t).to_degrees();
            assert!(err < 0.2, "relative rotation {err}° off");
            assert!(v.median_triangulation_angle_deg.unwrap() > 1.0);
        }
        // The same keypoints, matched at random.
        let random = ViewPair {
            a: pair.a,
            b: pair.b,
            matches: (0..pair.matches.len())
                .map(|_| {
                    (
                        rng.random_range(0..views[pair.a].keypoints.len() as u32),
                        rng.random_range(0..views[pair.b].keypoints.len() as u32),
                    )
                })
                .collect(),
        };
        assert!(verify_pair(&views[pair.a], &views[pair.b], &random, &o, &mut rng, &NoDeadline).is_none());
        // Too few matches.
        let few = ViewPair {
            matches: pair.matches[..10].to_vec(),
            ..pair.clone()
        };
        assert!(verify_pair(&views[pair.a], &views[pair.b], &few, &o, &mut rng, &NoDeadline).is_none());
    }
}

#[test]
fn the_deadline_interrupts() {
    let s = small(9, options());
    let pairs = verify_all(&s, 10);
    let run = |polls: u64| {
        reconstruct(
            &s.views(),
            &pairs,
            &SfmOptions::default(),
            &mut ChaCha8Rng::seed_from_u64(11),
            &PollBudget::new(polls),
        )
    };
    assert_eq!(run(0), Err(SfmError::Interrupted));
    // A budget that lets the initial pair through but not much more.
    let mut partial = None;
    for polls in (1..200).map(|i| i * 10) {
        match run(polls) {
            Err(SfmError::Interrupted) => continue,
            Ok(r) if r.stopped_by_deadline => {
                partial = Some(r);
                break;
            }
            other => panic!("budget {polls}: {:?}", other.map(|r| r.num_registered())),
        }
    }
    let r = partial.expect("some budget stops after the initial pair");
    assert!(r.num_registered() >= 2 && r.num_registered() < s.cameras.len());
}

#[test]
fn too_little_input_gives_the_right_error() {
    let s = small(12, options());
    let views = s.views();
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    // A handful of matches per pair: no initial pair.
    let few: Vec<VerifiedPair> = s
        .pairs
        .iter()
        .map(|p| VerifiedPair {
            a: p.a,
            b: p.b,
            inliers: p.matches[..12].to_vec(),
            b_from_a: None,
            median_triangulation_angle_deg: None,
        })
        .collect();
    assert!(matches!(
        reconstruct(&views, &few, &SfmOptions::default(), &mut rng, &NoDeadline),
        Err(SfmError::NoInitialPair { .. })
    ));
    // No pairs at all.
    assert!(matches!(
        reconstruct(&views, &[], &SfmOptions::default(), &mut rng, &NoDeadline),
        Err(SfmError::NoInitialPair { candidates: 0, .. })
    ));
    // One calibrated view.
    let two = [views[0], views[s.query]];
    assert_eq!(
        reconstruct(&two, &[], &SfmOptions::default(), &mut rng, &NoDeadline),
        Err(SfmError::TooFewViews {
            views: 2,
            calibrated: 1
        })
    );
    // A keypoint out of range.
    let bad = [VerifiedPair {
        a: 0,
        b: 1,
        inliers: vec![(0, 99_999)],
        b_from_a: None,
        median_triangulation_angle_deg: None,
    }];
    assert!(matches!(
        reconstruct(&views, &bad, &SfmOptions::default(), &mut rng, &NoDeadline),
        Err(SfmError::KeypointIndex { pair: 0, view: 1, .. })
    ));
}

#[test]
fn around_the_query_a_model_grows_where_it_is_seen() {
    // Two clusters of an arc that share nothing: A (views 0–5) strongly
    // connected, B (6–10) weakly (half its matches), and the query seen by
    // B only. The most connected pair lies in A, where the query cannot join.
    let s = small(12, options());
    let (in_a, in_b) = (|v: usize| v < 6, |v: usize| (6..s.query).contains(&v));
    let pairs: Vec<ViewPair> = s
        .pairs
        .iter()
        .filter_map(|p| {
            let query_b = (p.a == s.query && in_b(p.b)) || (p.b == s.query && in_b(p.a));
            if in_a(p.a) && in_a(p.b) {
                Some(p.clone())
            } else if (in_b(p.a) && in_b(p.b)) || query_b {
                Some(ViewPair {
                    matches: p.matches.iter().copied().step_by(2).collect(),
                    ..p.clone()
                })
            } else {
                None
            }
        })
        .collect();
    let views = s.views();
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let verified: Vec<VerifiedPair> = pairs
        .iter()
        .filter_map(|p| {
            verify_pair(
                &views[p.a],
                &views[p.b],
                p,
                &VerifyOptions::default(),
                &mut rng,
                &NoDeadline,
            )
        })
        .collect();
    let options = SfmOptions::default();
    let plain = reconstruct(
        &views,
        &verified,
        &options,
        &mut ChaCha8Rng::seed_from_u64(14),
        &NoDeadline,
    )
    .unwrap();
    assert!(
        plain.cameras[s.query].is_none(),
        "the test's premise: the plain reconstruction starts in A"
    );
    let r = reconstruct_around(
        &views,
        &verified,
        s.query,
        &options,
        &mut ChaCha8Rng::seed_from_u64(14),
        &NoDeadline,
    )
    .unwrap();
    assert!(r.cameras[s.query].is_some(), "the query is registered");
    let registered: Vec<usize> = (0..views.len()).filter(|&v| r.cameras[v].is_some()).collect();
    assert!(
        registered.iter().all(|&v| v == s.query || in_b(v)),
        "{registered:?}"
    );
    assert!(registered.len() >= 4, "{registered:?}");
    let e = query_error(&s, &r);
    assert!(
        e.position_rel < 0.01,
        "query position error {:.5}",
        e.position_rel
    );
    assert!(
        e.rotation_deg < 0.5,
        "query rotation error {:.3}°",
        e.rotation_deg
    );
    assert_eq!(
        reconstruct_around(&views, &verified, views.len(), &options, &mut rng, &NoDeadline),
        Err(SfmError::QueryIndex {
            query: views.len(),
            views: views.len()
        })
    );
}
