//! Validation on a synthetic plaza: support cameras with exact calibrations,
//! their "SfM" copies in a frame γ related to σ by a random similarity.

use super::*;
use crate::engine::geometry::Rigid3;
use crate::engine::synth::views::{ViewOptions, sample_camera};
use crate::engine::synth::{Scene, SiteOptions, build_scene};
use nalgebra::{UnitQuaternion, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::sync::OnceLock;

struct Site {
    scene: Scene,
    caster: RayCaster,
    /// Exact calibrations (σ) of 12 support photos, varied heights.
    support: Vec<Camera>,
    /// The query's true camera (σ).
    query: Camera,
}

/// Built once: the plaza, its ray caster and the cameras.
fn site() -> &'static Site {
    static SITE: OnceLock<Site> = OnceLock::new();
    SITE.get_or_init(|| {
        let mut rng = ChaCha8Rng::seed_from_u64(71);
        let scene = build_scene(
            &SiteOptions {
                triangles: 20_000,
                ..Default::default()
            },
            &mut rng,
        );
        let caster = RayCaster::new(&scene.mesh, &Default::default());
        let views = ViewOptions {
            width: 320,
            height: 240,
            high_share: 0.4,
            attempts: 20,
            ..Default::default()
        };
        let support = (0..12)
            .map(|i| sample_camera(&scene, &caster, &views, Some(i as f64 * 0.5), &mut rng))
            .collect();
        let query = sample_camera(&scene, &caster, &views, Some(1.2), &mut rng);
        Site {
            scene,
            caster,
            support,
            query,
        }
    })
}

/// A similarity γ_from_σ far from the identity (SfM frames are arbitrary).
fn gamma_from_sigma() -> Sim3 {
    Sim3::new(
        0.13,
        UnitQuaternion::from_euler_angles(0.7, -0.4, 2.1),
        Vector3::new(3.0, -1.0, 0.5),
    )
}

fn in_gamma(camera: &Camera, gamma_from_sigma: &Sim3) -> Camera {
    Camera::new(
        camera.intrinsics,
        gamma_from_sigma.transform_cam_from(&camera.cam_from_world),
    )
}

/// Perturb a camera: centre moved by `shift` (world units), turned by
/// `angle` radians about `axis` of the camera frame (x right: tilt, y down:
/// pan, z forward: roll).
fn perturbed(camera: &Camera, shift: Vector3<f64>, axis: Vector3<f64>, angle: f64) -> Camera {
    let rotation =
        UnitQuaternion::from_scaled_axis(axis.normalize() * angle) * camera.cam_from_world.rotation;
    let centre = camera.position() + shift;
    Camera::new(
        camera.intrinsics,
        Rigid3::new(rotation, -(rotation * centre.coords)),
    )
}

/// `(B_i, S_i)` pairs; B_i with centre noise of `noise` σ units and small
/// rotation noise, seeded.
fn pairs(support: &[Camera], g: &Sim3, noise: f64, seed: u64) -> Vec<(Camera, Camera)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    support
        .iter()
        .map(|s| {
            let mut v = || Vector3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), 0.3);
            let noisy = perturbed(s, v() * noise, v(), 0.003);
            (in_gamma(&noisy, g), *s)
        })
        .collect()
}

#[test]
fn true_camera_under_a_random_similarity_passes() {
    let site = site();
    let g = gamma_from_sigma();
    for noise in [0.0, 0.1] {
        let support = pairs(&site.support, &g, noise, 5);
        let b_x = in_gamma(&site.query, &g);
        let v = validate(
            &support,
            &b_x,
            &site.query,
            &site.caster,
            &ValidateOptions::default(),
            &mut ChaCha8Rng::seed_from_u64(1),
        )
        .unwrap();
        assert!(v.metrics.passed, "noise {noise}: {:?}", v.metrics);
        assert_eq!(v.centre_inliers, 12);
        let truth = g.inverse();
        assert!((v.sigma_from_gamma.scale / truth.scale - 1.0).abs() < 0.01 + noise * 0.05);
        assert!(v.sigma_from_gamma.rotation.angle_to(&truth.rotation) < 0.01 + noise * 0.05);
        assert!(v.centre_rms <= noise * 1.2 + 1e-9, "{}", v.centre_rms);
        assert!(v.rotation_rms_deg < 1.0, "{}", v.rotation_rms_deg);
        assert!(v.position_gap < 1e-6 + noise, "{}", v.position_gap);
        assert_eq!(v.centre_residuals.len(), 12);
        let (w, h) = (v.calibrated_map.width(), v.calibrated_map.height());
        assert_eq!((w, h), (64, 48));
        assert!(v.calibrated_map.foreground_count() > w as usize * h as usize / 3);
        if noise == 0.0 {
            assert!(
                v.metrics.e_xor < 0.005 && v.metrics.e_ssd < 1e-6,
                "{:?}",
                v.metrics
            );
        } else {
            assert!(
                v.metrics.e_xor < 0.05 && v.metrics.e_ssd < 0.01,
                "{:?}",
                v.metrics
            );
        }
    }
}

#[test]
fn noisy_estimates_of_the_true_camera_pass() {
    // Both estimates a little off, as they are in practice: the SfM query
    // camera by 0.2 m and 0.5°, the calibrated one by 0.2 m and 0.5° the
    // other way, support centres by up to 0.1 m.
    let site = site();
    let g = gamma_from_sigma();
    let support = pairs(&site.support, &g, 0.1, 14);
    let q = &site.query;
    let d = Vector3::new(0.12, -0.1, 0.12);
    let b_x = in_gamma(
        &perturbed(q, d, Vector3::new(1.0, 2.0, 0.5), 0.5f64.to_radians()),
        &g,
    );
    let c_x = perturbed(q, -d, Vector3::new(-1.0, 0.5, 1.0), 0.5f64.to_radians());
    let v = validate(
        &support,
        &b_x,
        &c_x,
        &site.caster,
        &ValidateOptions::default(),
        &mut ChaCha8Rng::seed_from_u64(15),
    )
    .unwrap();
    assert!(v.metrics.passed, "{:?}", v.metrics);
    assert!(
        v.rotation_gap_deg > 0.5 && v.rotation_gap_deg < 1.5,
        "{}",
        v.rotation_gap_deg
    );
}

#[test]
fn wrong_calibrations_fail() {
    // What the paper's check catches with its thresholds, on a view the mesh
    // fills ("full": E_XOR stays 0, E_SSD decides) and on one with sky
    // above the buildings. Measured E_SSD on the full view: 2 m sideways
    // 0.053, 4 m forward 0.090, 5° tilt 0.062, 40° pan 0.080; on the sky
    // view E_XOR: 5° tilt 0.17, 40° pan 0.17, 40° roll 0.22. It lets through
    // a pan of 20° (full: E_SSD 0.023; sky: E_XOR 0.072) or a 20° roll.
    // (Figures with 96-px maps.)
    let site = site();
    let g = gamma_from_sigma();
    let support = pairs(&site.support, &g, 0.05, 6);
    let o = ValidateOptions {
        map_width: 96,
        ..Default::default()
    };
    let sky = perturbed(&site.query, Vector3::zeros(), Vector3::x(), -25f64.to_radians());
    let deg = |d: f64| d.to_radians();
    let zero = Vector3::zeros();
    for (view, base) in [("full", &site.query), ("sky", &sky)] {
        let right = base.cam_from_world.rotation.inverse() * Vector3::x();
        let forward = base.view_dir_in_world();
        let mut wrong = vec![
            ("tilted 5° down", perturbed(base, zero, Vector3::x(), deg(5.0))),
            ("panned 40°", perturbed(base, zero, Vector3::y(), deg(40.0))),
            ("upside down", perturbed(base, zero, Vector3::z(), deg(180.0))),
            ("4 m forward", perturbed(base, forward * 4.0, Vector3::z(), 0.0)),
        ];
        if view == "full" {
            wrong.push(("2 m sideways", perturbed(base, right * 2.0, Vector3::z(), 0.0)));
        } else {
            wrong.push(("rolled 40°", perturbed(base, zero, Vector3::z(), deg(40.0))));
        }
        let b_x = in_gamma(base, &g);
        for (what, c_x) in wrong {
            let v = validate(
                &support,
                &b_x,
                &c_x,
                &site.caster,
                &o,
                &mut ChaCha8Rng::seed_from_u64(2),
            )
            .unwrap();
            assert!(!v.metrics.passed, "{view}, {what}: {:?}", v.metrics);
            assert_eq!(v.centre_inliers, 12, "{what}: the similarity is not to blame");
        }
    }
}

#[test]
fn pose_agreement_catches_what_the_maps_miss() {
    let site = site();
    let g = gamma_from_sigma();
    let support = pairs(&site.support, &g, 0.05, 12);
    let b_x = in_gamma(&site.query, &g);
    let strict = ValidateOptions {
        agreement: Some(PoseAgreement {
            max_rotation_deg: 5.0,
            max_position_ratio: 0.04,
        }),
        ..Default::default()
    };
    let run = |c: &Camera, o: &ValidateOptions| {
        validate(
            &support,
            &b_x,
            c,
            &site.caster,
            o,
            &mut ChaCha8Rng::seed_from_u64(13),
        )
        .unwrap()
    };
    let truth = run(&site.query, &strict);
    assert!(truth.metrics.passed, "{truth:?}");
    assert!(truth.rotation_gap_deg < 1.0 && truth.position_gap < 0.02 * truth.scene_depth);
    assert!(
        truth.scene_depth > 3.0 && truth.scene_depth < 60.0,
        "{}",
        truth.scene_depth
    );
    let right = site.query.cam_from_world.rotation.inverse() * Vector3::x();
    for (what, c_x) in [
        (
            "panned 10°",
            perturbed(&site.query, Vector3::zeros(), Vector3::y(), 10f64.to_radians()),
        ),
        (
            "rolled 10°",
            perturbed(&site.query, Vector3::zeros(), Vector3::z(), 10f64.to_radians()),
        ),
        (
            "1 m sideways",
            perturbed(&site.query, right * 1.0, Vector3::z(), 0.0),
        ),
    ] {
        let loose = run(&c_x, &ValidateOptions::default());
        assert!(
            loose.metrics.passed,
            "{what}: the maps alone pass it: {:?}",
            loose.metrics
        );
        let v = run(&c_x, &strict);
        assert!(!v.metrics.passed, "{what}: {v:?}");
    }
}

#[test]
fn photo_with_sky_passes() {
    // Looking up at the buildings: much of the view is sky, which both
    // cameras see as background.
    let site = site();
    let q = &site.query;
    let up = perturbed(q, Vector3::zeros(), Vector3::x(), -25f64.to_radians());
    let g = gamma_from_sigma();
    let support = pairs(&site.support, &g, 0.05, 7);
    let v = validate(
        &support,
        &in_gamma(&up, &g),
        &up,
        &site.caster,
        &ValidateOptions::default(),
        &mut ChaCha8Rng::seed_from_u64(3),
    )
    .unwrap();
    let n = (v.calibrated_map.width() * v.calibrated_map.height()) as usize;
    let sky = n - v.calibrated_map.foreground_count();
    assert!(sky > n / 5, "sky {sky} of {n}");
    assert!(v.metrics.passed, "{:?}", v.metrics);
}

#[test]
fn mirrored_and_degenerate_centres_are_errors() {
    let site = site();
    let g = gamma_from_sigma();
    let o = ValidateOptions::default();
    let b_x = in_gamma(&site.query, &g);
    // A mirror image of the support centres (x → −x), cameras at 1.5–12 m.
    let mut support = pairs(&site.support, &g, 0.0, 8);
    let heights: Vec<f64> = site.support.iter().map(|c| c.position().z).collect();
    assert!(heights.iter().cloned().fold(0.0, f64::max) > 3.0, "{heights:?}");
    for (b, s) in support.iter_mut() {
        let p = s.position();
        let mirrored = Point3::new(-p.x, p.y, p.z);
        let r = s.cam_from_world.rotation;
        *b = in_gamma(
            &Camera::new(s.intrinsics, Rigid3::new(r, -(r * mirrored.coords))),
            &g,
        );
    }
    let r = validate(
        &support,
        &b_x,
        &site.query,
        &site.caster,
        &o,
        &mut ChaCha8Rng::seed_from_u64(4),
    );
    assert!(
        matches!(
            r,
            Err(ValidationError::TooFewInliers { .. } | ValidationError::RotationMismatch { .. })
        ),
        "{r:?}"
    );

    // Centres that fit but orientations that do not: what the mirror image
    // of cameras standing on one plane looks like (the mirror in that plane
    // leaves the centres in place). Here every SfM camera looks the other way.
    let turned: Vec<(Camera, Camera)> = site
        .support
        .iter()
        .map(|s| {
            let r = s.cam_from_world.rotation
                * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI);
            let c = s.position();
            (
                in_gamma(&Camera::new(s.intrinsics, Rigid3::new(r, -(r * c.coords))), &g),
                *s,
            )
        })
        .collect();
    let r = validate(
        &turned,
        &b_x,
        &site.query,
        &site.caster,
        &o,
        &mut ChaCha8Rng::seed_from_u64(4),
    );
    assert!(
        matches!(r, Err(ValidationError::RotationMismatch { .. })),
        "{r:?}"
    );

    // Collinear and coincident centres: no similarity.
    let on_a_line: Vec<(Camera, Camera)> = (0..6)
        .map(|i| {
            let c = Camera::look_at(
                site.query.intrinsics,
                Point3::new(i as f64 * 2.0 - 5.0, -3.0, 1.6),
                Point3::new(0.0, 10.0, 2.0),
                Vector3::z(),
            );
            (in_gamma(&c, &g), c)
        })
        .collect();
    let r = validate(
        &on_a_line,
        &b_x,
        &site.query,
        &site.caster,
        &o,
        &mut ChaCha8Rng::seed_from_u64(4),
    );
    assert!(
        matches!(r, Err(ValidationError::NoSimilarity { cameras: 6, .. })),
        "{r:?}"
    );
    let one_spot: Vec<(Camera, Camera)> = vec![on_a_line[0]; 5];
    let r = validate(
        &one_spot,
        &b_x,
        &site.query,
        &site.caster,
        &o,
        &mut ChaCha8Rng::seed_from_u64(4),
    );
    assert!(matches!(r, Err(ValidationError::NoSimilarity { .. })), "{r:?}");
}

#[test]
fn too_few_cameras_and_non_finite_poses_are_errors() {
    let site = site();
    let g = gamma_from_sigma();
    let support = pairs(&site.support, &g, 0.0, 9);
    let b_x = in_gamma(&site.query, &g);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let o = ValidateOptions::default();
    let r = validate(&support[..2], &b_x, &site.query, &site.caster, &o, &mut rng);
    assert_eq!(
        r.unwrap_err(),
        ValidationError::TooFewCameras { have: 2, need: 3 }
    );
    let five = ValidateOptions { min_cameras: 5, ..o };
    let r = validate(&support[..4], &b_x, &site.query, &site.caster, &five, &mut rng);
    assert_eq!(
        r.unwrap_err(),
        ValidationError::TooFewCameras { have: 4, need: 5 }
    );
    assert!(validate(&support[..5], &b_x, &site.query, &site.caster, &five, &mut rng).is_ok());
    let mut bad = b_x;
    bad.cam_from_world.translation.x = f64::NAN;
    let r = validate(&support, &bad, &site.query, &site.caster, &o, &mut rng);
    assert_eq!(r.unwrap_err(), ValidationError::NonFinite);
}

#[test]
fn a_minority_of_bad_sfm_cameras_is_tolerated() {
    // Three of twelve support cameras badly registered by the SfM: they are
    // outliers of the similarity, and the verdict is unchanged.
    let site = site();
    let g = gamma_from_sigma();
    let mut support = pairs(&site.support, &g, 0.02, 10);
    for (i, (b, s)) in support.iter_mut().enumerate().take(3) {
        *b = in_gamma(
            &perturbed(s, Vector3::new(8.0, -5.0 + i as f64, 2.0), Vector3::z(), 0.5),
            &g,
        );
    }
    let v = validate(
        &support,
        &in_gamma(&site.query, &g),
        &site.query,
        &site.caster,
        &ValidateOptions::default(),
        &mut ChaCha8Rng::seed_from_u64(11),
    )
    .unwrap();
    assert_eq!(v.centre_inliers, 9);
    assert!(
        v.centre_residuals[..3].iter().all(|&r| r > 5.0),
        "{:?}",
        v.centre_residuals
    );
    assert!(v.metrics.passed, "{:?}", v.metrics);
    let _ = &site.scene;
}

#[test]
fn principal_points_the_branches_disagree_on_are_refused() {
    // The true camera in both frames, but the reconstruction's principal
    // point moved: the range maps would pass (same pose), the model check
    // refuses beyond 4 % of the image and only then.
    let site = site();
    let g = gamma_from_sigma();
    let support = pairs(&site.support, &g, 0.0, 5);
    let size = site.query.intrinsics.width.max(site.query.intrinsics.height) as f64;
    let run = |share: f64, options: &ValidateOptions| {
        let mut b_x = in_gamma(&site.query, &g);
        b_x.intrinsics.cx += share * size;
        validate(
            &support,
            &b_x,
            &site.query,
            &site.caster,
            options,
            &mut ChaCha8Rng::seed_from_u64(1),
        )
    };
    let o = ValidateOptions::default();
    assert!(run(0.03, &o).is_ok());
    match run(0.05, &o) {
        Err(e @ ValidationError::PrincipalPointDisagreement { .. }) => {
            let words = e.to_string();
            assert!(
                words.contains("5.0 % of the image apart (at most 4.0 %)"),
                "{words}"
            );
        }
        other => panic!("{other:?}"),
    }
    let mut nan = in_gamma(&site.query, &g);
    nan.intrinsics.cy = f64::NAN;
    assert!(matches!(
        validate(
            &support,
            &nan,
            &site.query,
            &site.caster,
            &o,
            &mut ChaCha8Rng::seed_from_u64(1)
        ),
        Err(ValidationError::PrincipalPointDisagreement { .. })
    ));
    let off = ValidateOptions {
        max_principal_point_gap: None,
        ..o
    };
    assert!(run(0.05, &off).is_ok());
}
