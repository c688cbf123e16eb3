//! A query and four support cameras before a bumpy wall; the
//! correspondences' points carry a mesh's error along their support rays
//! (fixed seeds).

use nalgebra::{Point2, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::*;
use crate::engine::calibrate::points::tests::{wall_point, wall_rig};
use crate::engine::deadline::NoDeadline;
use crate::engine::optim::abs_pose::{AbsolutePoseRefineOptions, refine_absolute_pose};

struct Scene {
    query: Camera,
    supports: Vec<Camera>,
    corr: Correspondences,
}

/// `n` wall points seen by every camera with `noise_px` noise; each query
/// feature matched in two support photos, its point the first one's mesh
/// lift, moved along that ray by 0.2–1 × `mesh_error` m: a mesh that sits
/// behind the surface by an amount that varies across it (an error that
/// does not average out over the points, as a reconstruction's does not).
fn scene(seed: u64, n: usize, noise_px: f64, mesh_error: f64) -> Scene {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (supports, query) = wall_rig();
    let mut noisy = |c: &Camera, p: &Point3<f64>| {
        let u = c.project(p).unwrap();
        Point2::new(
            u.x + rng.random_range(-noise_px..=noise_px),
            u.y + rng.random_range(-noise_px..=noise_px),
        )
    };
    let mut corr = Correspondences::default();
    let mut points = ChaCha8Rng::seed_from_u64(seed + 1);
    for f in 0..n {
        let (x, z): (f64, f64) = (points.random_range(-1.5..1.5), points.random_range(0.5..2.5));
        let truth = wall_point(x, z);
        let (a, b) = (f % 4, (f + 1 + f % 3) % 4);
        let along = (truth - supports[a].position()).normalize();
        let lift = truth + along * mesh_error * (0.6 + 0.4 * (2.0 * x).sin());
        let pixel = noisy(&query, &truth);
        let seen = vec![(a, noisy(&supports[a], &truth)), (b, noisy(&supports[b], &truth))];
        corr.pixels.push(pixel);
        corr.points.push(lift);
        corr.query_features.push(f);
        corr.support_pixels.push(seen);
    }
    Scene {
        query,
        supports,
        corr,
    }
}

/// The query's camera from the correspondences' points held fixed (what
/// the calibration gives).
fn fixed_point_camera(s: &Scene) -> Camera {
    let options = AbsolutePoseRefineOptions::default();
    refine_absolute_pose(&s.query, &s.corr.pixels, &s.corr.points, None, &options)
        .unwrap()
        .camera
}

/// The refinement from `start` on every correspondence, default options.
fn refine(
    start: &Camera,
    corr: &Correspondences,
    supports: &[Camera],
    refine_focal: bool,
) -> Result<JointRefinement, JointError> {
    let supports: Vec<&Camera> = supports.iter().collect();
    let inliers: Vec<usize> = (0..corr.len()).collect();
    refine_with_support_rays(
        start,
        corr,
        &inliers,
        &supports,
        refine_focal,
        false,
        &JointOptions::default(),
        &NoDeadline,
    )
}

#[test]
fn freeing_the_points_removes_the_mesh_error_from_the_camera() {
    let s = scene(1, 400, 0.3, 0.1);
    let start = fixed_point_camera(&s);
    let r = refine(&start, &s.corr, &s.supports, false).unwrap();
    let before = (start.position() - s.query.position()).norm();
    let after = (r.camera.position() - s.query.position()).norm();
    assert!(
        before > 0.02,
        "the mesh error must move the fixed-point camera: {before}"
    );
    // What is left is the keypoints' noise (without it: under 1 mm).
    assert!(
        after < before / 5.0 && after < 4e-3,
        "{before} → {after} {:?}",
        r.report
    );
    assert!(r.report.final_rms_px < 0.5, "{:?}", r.report);
    assert_eq!(r.report.num_points, 400);
    assert_eq!(r.camera.intrinsics, start.intrinsics);
}

#[test]
fn the_focal_length_moves_only_when_asked() {
    let s = scene(2, 400, 0.3, 0.0);
    let mut start = s.query;
    start.intrinsics.fx *= 1.03;
    start.intrinsics.fy *= 1.03;
    let run = |refine_focal| refine(&start, &s.corr, &s.supports, refine_focal);
    let free = run(true).unwrap();
    // A wall seen nearly head-on barely separates focal length from
    // distance; the 3 % must still mostly go.
    let error = free.camera.intrinsics.fx / s.query.intrinsics.fx - 1.0;
    assert!(error.abs() < 0.01, "focal {error}");
    // Held at 3 % off, the camera cannot fit: the residuals say so.
    match run(false) {
        Ok(r) => assert_eq!(r.camera.intrinsics.fx, start.intrinsics.fx),
        Err(e) => assert!(matches!(e, JointError::Inconsistent { .. }), "{e}"),
    }
}

#[test]
fn support_cameras_that_disagree_with_their_matches_are_not_trusted() {
    let s = scene(3, 400, 0.3, 0.02);
    // Each support camera 2 cm off, as a pose from elsewhere than the
    // adjustment of these photos would be.
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let moved: Vec<Camera> = s
        .supports
        .iter()
        .map(|c| {
            let mut c = *c;
            c.cam_from_world.translation += Vector3::new(
                rng.random_range(-0.02..0.02),
                rng.random_range(-0.02..0.02),
                rng.random_range(-0.02..0.02),
            );
            c
        })
        .collect();
    let start = fixed_point_camera(&s);
    let e = refine(&start, &s.corr, &moved, false).unwrap_err();
    assert!(
        matches!(e, JointError::Inconsistent { rms_px, .. } if rms_px > 1.0),
        "{e}"
    );
}

#[test]
fn without_support_observations_or_inliers_nothing_is_refined() {
    let mut s = scene(5, 50, 0.3, 0.0);
    let supports: Vec<&Camera> = s.supports.iter().collect();
    let options = JointOptions::default();
    assert_eq!(
        refine_with_support_rays(
            &s.query,
            &s.corr,
            &[],
            &supports,
            false,
            false,
            &options,
            &NoDeadline
        ),
        Err(JointError::NoInliers)
    );
    s.corr.support_pixels.clear();
    assert_eq!(
        refine(&s.query, &s.corr, &s.supports, false),
        Err(JointError::NoSupportObservations)
    );
}

#[test]
fn a_feature_seen_in_several_correspondences_is_one_point() {
    let mut s = scene(6, 100, 0.3, 0.0);
    // Each correspondence again, as a duplicate lift from another photo.
    for i in 0..100 {
        let (p, q, f, v) = (
            s.corr.pixels[i],
            s.corr.points[i],
            s.corr.query_features[i],
            s.corr.support_pixels[i].clone(),
        );
        s.corr.pixels.push(p);
        s.corr.points.push(q);
        s.corr.query_features.push(f);
        s.corr.support_pixels.push(v);
    }
    let r = refine(&s.query, &s.corr, &s.supports, false).unwrap();
    assert_eq!(r.report.num_points, 100);
    // One query observation and two support observations per point.
    assert_eq!(r.report.num_observations, 300);
}
