//! Tracks of support features seen by known cameras, with mesh lifts that
//! carry a coarse mesh's error along their rays (fixed seeds).

use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::*;
use crate::engine::geometry::Intrinsics;

fn keypoint(p: Point2<f64>) -> Keypoint {
    Keypoint {
        x: p.x as f32,
        y: p.y as f32,
        scale: 2.0,
        orientation: 0.0,
        response: 1.0,
        octave: 0,
    }
}

/// `n` points on a bumpy wall about 4 m in front of four support cameras
/// (2 m baseline) and a query camera; keypoint `i` of every view is point
/// `i` with `noise_px` noise; each mesh lift is the point moved along its
/// support ray by up to ±`mesh_error` m.
struct Scene {
    truth: Vec<Point3<f64>>,
    cameras: Vec<Camera>,
    keypoints: Vec<Vec<Keypoint>>,
    lifts: Vec<Vec<Option<Point3<f64>>>>,
    query_keypoints: Vec<Keypoint>,
}

/// Four support cameras 4 m before the wall, 2 m of baseline, and the query
/// among them (also `calibrate::joint`'s tests' rig).
pub(crate) fn wall_rig() -> (Vec<Camera>, Camera) {
    let k = Intrinsics::centred(800, 600, 700.0);
    let camera_at = |x: f64| {
        Camera::look_at(
            k,
            Point3::new(x, -4.0, 1.5),
            Point3::new(0.0, 0.0, 1.5),
            Vector3::z(),
        )
    };
    let supports = [-1.0, -0.3, 0.4, 1.0].into_iter().map(camera_at).collect();
    (supports, camera_at(0.1))
}

/// The bumpy wall's point above `(x, z)`, `x` in −1.5..1.5, `z` in 0.5..2.5.
pub(crate) fn wall_point(x: f64, z: f64) -> Point3<f64> {
    Point3::new(x, 0.2 * (3.0 * x).sin() * (2.0 * z).cos(), z)
}

fn scene(seed: u64, n: usize, noise_px: f64, mesh_error: f64) -> Scene {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (cameras, query) = wall_rig();
    let truth: Vec<Point3<f64>> = (0..n)
        .map(|_| {
            let (x, z): (f64, f64) = (rng.random_range(-1.5..1.5), rng.random_range(0.5..2.5));
            wall_point(x, z)
        })
        .collect();
    let noisy = |c: &Camera, p: &Point3<f64>, rng: &mut ChaCha8Rng| {
        let u = c.project(p).unwrap();
        keypoint(Point2::new(
            u.x + rng.random_range(-noise_px..=noise_px),
            u.y + rng.random_range(-noise_px..=noise_px),
        ))
    };
    let keypoints: Vec<Vec<Keypoint>> = cameras
        .iter()
        .map(|c| truth.iter().map(|p| noisy(c, p, &mut rng)).collect())
        .collect();
    let lifts = cameras
        .iter()
        .map(|c| {
            truth
                .iter()
                .map(|p| {
                    let along = (p - c.position()).normalize();
                    Some(p + along * rng.random_range(-mesh_error..=mesh_error))
                })
                .collect()
        })
        .collect();
    let query_keypoints = truth.iter().map(|p| noisy(&query, p, &mut rng)).collect();
    Scene {
        truth,
        cameras,
        keypoints,
        lifts,
        query_keypoints,
    }
}

impl Scene {
    fn views(&self) -> Vec<SupportView<'_>> {
        (0..self.cameras.len())
            .map(|v| SupportView {
                camera: &self.cameras[v],
                keypoints: &self.keypoints[v],
                points_in_world: &self.lifts[v],
            })
            .collect()
    }
}

/// Identity matches `0..n` between every pair of views.
fn all_pairs(views: usize, ids: &[(u32, u32)]) -> Vec<ViewMatches<'_>> {
    let mut out = Vec::new();
    for a in 0..views {
        for b in a + 1..views {
            out.push(ViewMatches { a, b, matches: ids });
        }
    }
    out
}

fn tri() -> PointOptions {
    PointOptions {
        source: PointSource::Triangulated,
        ..PointOptions::default()
    }
}

fn errors(corr: &Correspondences, truth: &[Point3<f64>]) -> Vec<f64> {
    let mut e: Vec<f64> = corr
        .points
        .iter()
        .zip(&corr.query_features)
        .map(|(p, &q)| (p - truth[q]).norm())
        .collect();
    e.sort_by(f64::total_cmp);
    e
}

#[test]
fn triangulated_points_beat_a_coarse_mesh_and_duplicates_become_one() {
    let s = scene(1, 300, 0.5, 0.03);
    let ids: Vec<(u32, u32)> = (0..300).map(|i| (i, i)).collect();
    // The query matches every feature in views 0 and 1, the first hundred in view 2 too.
    let q2: Vec<(u32, u32)> = ids[..100].to_vec();
    let query_matches: Vec<&[(u32, u32)]> = vec![&ids, &ids, &q2, &[]];
    let pairs = all_pairs(4, &ids);
    let views = s.views();
    let (mesh, mesh_stats) = correspondences_from_matches(
        &s.query_keypoints,
        &views,
        &query_matches,
        &pairs,
        &PointOptions {
            source: PointSource::Mesh,
            ..PointOptions::default()
        },
    );
    let (tri, stats) =
        correspondences_from_matches(&s.query_keypoints, &views, &query_matches, &pairs, &tri());
    // Mesh mode: every match, duplicates kept, in match order.
    assert_eq!(mesh.len(), 700);
    assert_eq!(mesh_stats.lifted, 700);
    assert_eq!(&mesh.query_features[..3], &[0, 1, 2]);
    // Triangulated: one correspondence per query feature and track.
    assert_eq!(tri.len() + stats.dropped, 300, "{stats:?}");
    assert_eq!(stats.merged, 400);
    assert!(stats.triangulated >= 290, "{stats:?}");
    let mut features = tri.query_features.clone();
    features.sort_unstable();
    features.dedup();
    assert_eq!(features.len(), tri.len());
    let (em, et) = (errors(&mesh, &s.truth), errors(&tri, &s.truth));
    let (mm, mt) = (em[em.len() / 2], et[et.len() / 2]);
    // Four views over 2 m at 4 m, 0.5 px: a few millimetres against the mesh's 1.5 cm.
    assert!(
        mt < 0.4 * mm && mt < 0.008,
        "median error: triangulated {mt}, mesh {mm}"
    );
    // The pixels are the query's.
    for (u, &q) in tri.pixels.iter().zip(&tri.query_features) {
        let k = &s.query_keypoints[q];
        assert_eq!(*u, Point2::new(k.x as f64, k.y as f64));
    }
    // Each point records the support observations it was made from: a mesh
    // lift its one support keypoint, a track every view it kept.
    assert_eq!(mesh.support_pixels.len(), mesh.len());
    for (i, seen) in mesh.support_pixels.iter().enumerate() {
        let v = if i < 300 {
            0
        } else if i < 600 {
            1
        } else {
            2
        };
        let k = &s.keypoints[v][mesh.query_features[i]];
        assert_eq!(
            seen,
            &vec![(v, Point2::new(k.x as f64, k.y as f64))],
            "correspondence {i}"
        );
    }
    assert_eq!(tri.support_pixels.len(), tri.len());
    let tracked = tri.support_pixels.iter().filter(|seen| seen.len() >= 2).count();
    let lifted = tri.support_pixels.iter().filter(|seen| seen.len() == 1).count();
    assert_eq!((tracked, lifted), (stats.triangulated, stats.lifted), "{stats:?}");
}

#[test]
fn a_wrong_view_is_dropped_and_a_point_off_the_mesh_drops_the_correspondence() {
    let mut s = scene(2, 50, 0.3, 0.01);
    // Keypoint 0 of view 3 is 40 px off: a wrong match in the track.
    s.keypoints[3][0].x += 40.0;
    // Every lift of point 1 is 30 % of the range off (a mesh hole behind it).
    for v in 0..4 {
        let c = s.cameras[v].position();
        let p = s.truth[1];
        s.lifts[v][1] = Some(p + (p - c) * 0.3);
    }
    // Point 2 is not on the mesh at all (no lift): its track still counts.
    for v in 0..4 {
        s.lifts[v][2] = None;
    }
    let ids: Vec<(u32, u32)> = (0..50).map(|i| (i, i)).collect();
    let query_matches: Vec<&[(u32, u32)]> = vec![&ids, &[], &[], &[]];
    let pairs = all_pairs(4, &ids);
    let views = s.views();
    let (corr, stats) =
        correspondences_from_matches(&s.query_keypoints, &views, &query_matches, &pairs, &tri());
    let missing: Vec<usize> = (0..50).filter(|f| !corr.query_features.contains(f)).collect();
    assert_eq!(stats.dropped, 1, "{stats:?} {missing:?}");
    assert!(!corr.query_features.contains(&1));
    // The wrong view is not among the observations of point 0.
    let i = corr.query_features.iter().position(|&q| q == 0).unwrap();
    let views: Vec<usize> = corr.support_pixels[i].iter().map(|o| o.0).collect();
    assert_eq!(views, vec![0, 1, 2]);
    for f in [0usize, 2] {
        let i = corr.query_features.iter().position(|&q| q == f).unwrap();
        assert!((corr.points[i] - s.truth[f]).norm() < 0.01, "feature {f}");
    }
    assert_eq!(stats.triangulated, 49);
}

#[test]
fn untracked_or_ambiguous_or_narrow_features_keep_their_mesh_lift() {
    let s = scene(3, 40, 0.3, 0.02);
    let ids: Vec<(u32, u32)> = (0..40).map(|i| (i, i)).collect();
    // Views 1 and 2 only 0.7 m apart at 4 m: about 10°; demand 20°.
    let narrow = PointOptions {
        min_angle_deg: 20.0,
        ..tri()
    };
    let pair12 = [ViewMatches {
        a: 1,
        b: 2,
        matches: &ids,
    }];
    let query_matches: Vec<&[(u32, u32)]> = vec![&[], &ids, &[], &[]];
    let views = s.views();
    let (corr, stats) =
        correspondences_from_matches(&s.query_keypoints, &views, &query_matches, &pair12, &narrow);
    assert_eq!((stats.lifted, stats.triangulated), (40, 0));
    assert_eq!(
        corr.points,
        s.lifts[1].iter().map(|p| p.unwrap()).collect::<Vec<_>>()
    );
    // No support–support matches: no tracks.
    let (corr, stats) = correspondences_from_matches(&s.query_keypoints, &views, &query_matches, &[], &tri());
    assert_eq!((stats.lifted, corr.len()), (40, 40));
    // Keypoint 5 of view 1 matched to two keypoints of view 2: ambiguous.
    let mut extra = ids.clone();
    extra.push((5, 6));
    let pairs = [ViewMatches {
        a: 1,
        b: 2,
        matches: &extra,
    }];
    let (corr, stats) =
        correspondences_from_matches(&s.query_keypoints, &views, &query_matches, &pairs, &tri());
    assert_eq!(stats.lifted, 2, "{stats:?}");
    for f in [5usize, 6] {
        let i = corr.query_features.iter().position(|&q| q == f).unwrap();
        assert_eq!(corr.points[i], s.lifts[1][f].unwrap());
    }
    // Out-of-range keypoints are ignored, not a panic.
    let bad = [(0u32, 1000u32)];
    let query_matches: Vec<&[(u32, u32)]> = vec![&bad, &[], &[], &[]];
    let (corr, stats) =
        correspondences_from_matches(&s.query_keypoints, &views, &query_matches, &pairs, &tri());
    assert_eq!((corr.len(), stats.unlifted), (0, 1));
}

#[test]
fn verified_mode_keeps_mesh_lifts_that_the_tracks_confirm() {
    let mut s = scene(4, 60, 0.3, 0.01);
    // Point 3's lifts are 30 % off (a ray past a silhouette): dropped.
    for v in 0..4 {
        let c = s.cameras[v].position();
        let p = s.truth[3];
        s.lifts[v][3] = Some(p + (p - c) * 0.3);
    }
    let ids: Vec<(u32, u32)> = (0..60).map(|i| (i, i)).collect();
    let query_matches: Vec<&[(u32, u32)]> = vec![&ids, &ids, &[], &[]];
    let pairs = all_pairs(4, &ids);
    let views = s.views();
    let verified = PointOptions {
        source: PointSource::Verified,
        ..PointOptions::default()
    };
    let (corr, stats) =
        correspondences_from_matches(&s.query_keypoints, &views, &query_matches, &pairs, &verified);
    // Duplicates kept (two views), point 3 dropped in both.
    assert_eq!(stats.dropped, 2, "{stats:?}");
    assert_eq!(corr.len(), 118);
    assert_eq!(stats.triangulated, 118);
    assert!(!corr.query_features.contains(&3));
    // The points are the mesh lifts, query feature by query feature.
    assert_eq!(corr.points[0], s.lifts[0][0].unwrap());
    assert_eq!(corr.points[1], s.lifts[1][0].unwrap());
    assert_eq!(&corr.query_features[..3], &[0, 0, 1]);
}
