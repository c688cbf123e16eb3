//! The whole pipeline on a generated site, through the io layer as `gail
//! localize` runs it: queries accepted near their true cameras, photos of
//! another site rejected, and every rejection stage reachable.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use gail::engine::deadline::{NoDeadline, NoStopwatch, PollBudget};
use gail::engine::geometry::Camera;
use gail::engine::pipeline::{Env, Localization, PipelineOptions, Scope, Sites, localize};
use gail::engine::result::{FocalSource, Frame, RejectionCode, Stage, Units};
use gail::engine::synth::{SynthOptions, generate};
use gail::io::image::{PhotoOptions, load_photo};
use gail::io::location::Location;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

struct Fixture {
    _dir: tempfile::TempDir,
    location: PathBuf,
    sites: Sites,
}

/// One generated site for every test of this module (generation and
/// indexing are the slow part).
fn fixture() -> &'static Fixture {
    static FIXTURE: OnceLock<Fixture> = OnceLock::new();
    FIXTURE.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        // The default site (`gail synth --seed 5`): 32 support photos at
        // 640×480 on 150k triangles; smaller sites register too few photos
        // in the local SfM (issue 7's note).
        // Its queries as rendered: the lens and crop variants have their own tests.
        let options = SynthOptions {
            real_queries: gail::engine::synth::RealQueries::NONE,
            ..SynthOptions::default()
        };
        let site = generate(&options, &mut ChaCha8Rng::seed_from_u64(5));
        let location =
            gail::io::synth::write_synthetic_location(&site, "plaza", &dir.path().join("plaza"), false)
                .unwrap();
        let sites =
            gail::io::sites::open_sites(std::slice::from_ref(&location), &Default::default(), &|_, _| {})
                .unwrap();
        Fixture {
            _dir: dir,
            location,
            sites,
        }
    })
}

fn run(path: &Path, options: &PipelineOptions, scope: &Scope) -> (Localization, f64) {
    run_on(&fixture().sites, path, options, scope)
}

fn run_on(sites: &Sites, path: &Path, options: &PipelineOptions, scope: &Scope) -> (Localization, f64) {
    let photo = load_photo(path, &PhotoOptions::default()).unwrap();
    let query = photo.as_query(None, None);
    let env = Env {
        deadline: &NoDeadline,
        stopwatch: &NoStopwatch,
        progress: &|_| {},
    };
    let l = localize(&query, sites, scope, options, 7, &env).unwrap();
    (l, photo.scale)
}

fn queries() -> Vec<(PathBuf, Camera)> {
    Location::open(&fixture().location)
        .unwrap()
        .queries()
        .unwrap()
        .into_iter()
        .map(|q| (q.path, q.truth))
        .collect()
}

#[test]
fn queries_are_accepted_near_their_true_cameras() {
    let options = PipelineOptions::default();
    let mut accepted = 0;
    let mut accepted_query_2 = false;
    let queries = queries();
    for (i, (path, truth)) in queries.iter().enumerate() {
        let (l, _) = run(path, &options, &Scope::default());
        let r = &l.result;
        eprintln!("{}: {:?} {:?} {:?}", path.display(), r.status, r.stage, r.reason);
        if !r.is_accepted() {
            continue;
        }
        accepted += 1;
        accepted_query_2 |= i == 2;
        assert_eq!(r.location.as_deref(), Some("plaza"));
        let camera = gail::engine::pipeline::camera_from_result(r.camera.as_ref().unwrap());
        let e = camera.error_to(truth);
        let distance = (truth.position() - fixture().sites.sites[0].caster.mesh().bounds().centre()).norm();
        assert!(
            e.position < 0.01 * distance,
            "{}: {} m off at {distance} m",
            path.display(),
            e.position
        );
        assert!(e.rotation_deg < 0.5, "{}: {}°", path.display(), e.rotation_deg);
        let v = r.validation.as_ref().unwrap();
        assert!(v.passed && v.e_xor <= 0.15 && v.e_ssd <= 0.05);
        // The generated site is metric and local; the stated accuracy is a
        // sane radius (a few per cent of the distance at most) in metres too.
        assert_eq!((r.units, r.frame), (Some(Units::M), Some(Frame::Local)));
        let q = r.quality.as_ref().expect("an accepted result states its quality");
        assert!(
            q.position_accuracy > 0.0 && q.position_accuracy < 0.05 * distance,
            "{q:?}"
        );
        assert_eq!(q.position_accuracy_m, Some(q.position_accuracy));
        assert!(
            q.rotation_accuracy_deg > 0.0 && q.rotation_accuracy_deg < 5.0,
            "{q:?}"
        );
        assert!(q.focal_accuracy_pct.is_some_and(|f| f > 0.0), "{q:?}");
        assert!(q.inliers > 0 && q.inliers <= q.correspondences && q.inlier_rms_px > 0.0);
        assert_eq!((q.max_e_xor, q.max_e_ssd), (0.15, 0.05));
        // No intrinsics given: the focal is the calibration's or the
        // reconstruction's, and the result says which.
        let source = r.camera.as_ref().unwrap().focal_source;
        assert!(
            matches!(
                source,
                Some(FocalSource::Calibration | FocalSource::Reconstruction)
            ),
            "{source:?}"
        );
    }
    // Issue 7: the support photos along the walk overlap, and the local SfM
    // grows around the query; the browser E2E localizes query 2.
    assert!(
        accepted + 1 >= queries.len(),
        "only {accepted} of {} queries accepted",
        queries.len()
    );
    assert!(accepted_query_2, "query 2 (the browser E2E's) rejected");
}

#[test]
fn photos_of_another_site_are_rejected() {
    let negatives = Location::open(&fixture().location).unwrap().negatives().unwrap();
    assert!(!negatives.is_empty());
    for path in negatives {
        let (l, _) = run(&path, &PipelineOptions::default(), &Scope::default());
        assert!(!l.result.is_accepted(), "{} accepted", path.display());
        assert!(l.result.stage.is_some() && l.result.reason.is_some());
    }
}

#[test]
fn the_same_seed_gives_the_same_result() {
    let (path, _) = &queries()[0];
    let (a, _) = run(path, &PipelineOptions::default(), &Scope::default());
    let (b, _) = run(path, &PipelineOptions::default(), &Scope::default());
    assert_eq!(a.result, b.result);
}

#[test]
fn every_rejection_stage_is_reachable() {
    let Some(sceaux) = sceaux() else { return };
    let path = &sceaux.photos[0];
    let scope = Scope {
        site: None,
        exclude: vec![
            sceaux
                .sites
                .photo_id(gail::engine::pipeline::SupportRef { site: 0, photo: 0 })
                .unwrap(),
        ],
    };
    // Retrieval: a blank photo has no features.
    let dir = tempfile::tempdir().unwrap();
    let blank = dir.path().join("blank.png");
    image::GrayImage::from_pixel(320, 240, image::Luma([128u8]))
        .save(&blank)
        .unwrap();
    let (l, _) = run_on(&sceaux.sites, &blank, &PipelineOptions::default(), &scope);
    assert_eq!(l.result.stage, Some(Stage::Retrieval), "{:?}", l.result.reason);
    assert_eq!(l.result.code, Some(RejectionCode::TooFewFeatures));
    // Before a location is chosen the result names no frame.
    assert_eq!((l.result.units, l.result.frame), (None, None));

    // Reconstruction: more registered support photos demanded than selected.
    let options = PipelineOptions {
        min_registered_support: 1000,
        ..PipelineOptions::default()
    };
    let (l, _) = run_on(&sceaux.sites, path, &options, &scope);
    assert_eq!(
        l.result.stage,
        Some(Stage::Reconstruction),
        "{:?}",
        l.result.reason
    );
    assert_eq!(l.result.code, Some(RejectionCode::TooFewRegisteredSupport));
    // sceaux is in SfM units, not geo-referenced.
    assert_eq!(
        (l.result.units, l.result.frame),
        (Some(Units::Sfm), Some(Frame::Local))
    );

    // Calibration: more correspondences demanded than there are.
    let mut options = PipelineOptions::default();
    options.calibration.min_correspondences = 1_000_000;
    let (l, _) = run_on(&sceaux.sites, path, &options, &scope);
    assert_eq!(l.result.stage, Some(Stage::Calibration), "{:?}", l.result.reason);
    assert_eq!(l.result.code, Some(RejectionCode::NoCamera));

    // Validation: thresholds no real pair of range maps meets.
    let mut options = PipelineOptions::default();
    options.validation.thresholds.max_e_xor = -1.0;
    let (l, _) = run_on(&sceaux.sites, path, &options, &scope);
    assert_eq!(l.result.stage, Some(Stage::Validation), "{:?}", l.result.reason);
    let v = l
        .result
        .validation
        .as_ref()
        .expect("the figures come with a rejection");
    assert!(v.e_xor >= 0.0 && !v.passed);
    assert_eq!(l.result.code, Some(RejectionCode::RangeMapsDisagree));

    // The maps agree, the two cameras may not differ at all.
    let mut options = PipelineOptions::default();
    options.validation.agreement = Some(gail::engine::validate::PoseAgreement {
        max_rotation_deg: -1.0,
        max_position_ratio: -1.0,
    });
    let (l, _) = run_on(&sceaux.sites, path, &options, &scope);
    assert_eq!(
        l.result.code,
        Some(RejectionCode::CamerasDisagree),
        "{:?}",
        l.result.reason
    );
}

#[test]
fn an_expired_deadline_interrupts() {
    let (path, _) = &queries()[0];
    let photo = load_photo(path, &PhotoOptions::default()).unwrap();
    let query = photo.as_query(None, None);
    let deadline = PollBudget::new(0);
    let env = Env {
        deadline: &deadline,
        stopwatch: &NoStopwatch,
        progress: &|_| {},
    };
    let r = localize(
        &query,
        &fixture().sites,
        &Scope::default(),
        &PipelineOptions::default(),
        7,
        &env,
    );
    assert!(r.is_err());
}

struct Sceaux {
    _dir: tempfile::TempDir,
    sites: Sites,
    photos: Vec<PathBuf>,
    cameras: Vec<Camera>,
}

/// ../shared/data/sceaux imported as a location (by the real `gail import`).
fn sceaux() -> Option<&'static Sceaux> {
    static SCEAUX: OnceLock<Option<Sceaux>> = OnceLock::new();
    SCEAUX
        .get_or_init(|| {
            let data = crate::data::shared_data("sceaux")?;
            let dir = tempfile::tempdir().unwrap();
            let out = dir.path().join("sceaux");
            let status = std::process::Command::new(env!("CARGO_BIN_EXE_gail"))
                .args(["import", "--format", "colmap", "--copy", "--name", "sceaux"])
                .arg("--cameras")
                .arg(data.join("colmap"))
                .arg("--images")
                .arg(data.join("images"))
                .arg("--mesh")
                .arg(data.join("mesh.ply"))
                .arg("--out")
                .arg(&out)
                .status()
                .unwrap();
            assert!(status.success());
            let sites =
                gail::io::sites::open_sites(std::slice::from_ref(&out), &Default::default(), &|_, _| {})
                    .unwrap();
            let location = Location::open(&out).unwrap();
            let photos = (0..location.meta.photos.len())
                .map(|i| location.photo_path(i))
                .collect();
            Some(Sceaux {
                _dir: dir,
                sites,
                photos,
                cameras: location.cameras(),
            })
        })
        .as_ref()
}

/// Leave-one-out on sceaux: every photo accepted, within the goals
/// (median ≤ 0.05 units and 0.5°, measured 0.005 and 0.08°), none wrong.
#[test]
fn sceaux_photos_are_relocalized_leave_one_out() {
    let Some(s) = sceaux() else { return };
    let mut errors = Vec::new();
    let mut rotations = Vec::new();
    for (i, path) in s.photos.iter().enumerate() {
        let exclude = vec![
            s.sites
                .photo_id(gail::engine::pipeline::SupportRef { site: 0, photo: i })
                .unwrap(),
        ];
        let (l, _) = run_on(
            &s.sites,
            path,
            &PipelineOptions::default(),
            &Scope { site: None, exclude },
        );
        let r = &l.result;
        eprintln!("sceaux {i}: {:?} {:?} {}", r.status, r.reason, l.trace.summary());
        if !r.is_accepted() {
            continue;
        }
        // Sceaux's support cameras come from one bundle adjustment of these
        // photos: they agree with their matches, so the refinement on them runs.
        assert!(
            matches!(l.trace.joint, Some(Ok(r)) if r.final_rms_px < 0.8),
            "photo {i}: {:?}",
            l.trace.joint
        );
        let camera = gail::engine::pipeline::camera_from_result(r.camera.as_ref().unwrap());
        let e = camera.error_to(&s.cameras[i]);
        // Cameras stand 7–9 units from the façade: 5 % is 0.35.
        assert!(e.position < 0.35, "photo {i} accepted {} units off", e.position);
        errors.push(e.position);
        rotations.push(e.rotation_deg);
    }
    assert!(errors.len() >= 9, "only {} of 10 accepted", errors.len());
    errors.sort_by(f64::total_cmp);
    rotations.sort_by(f64::total_cmp);
    assert!(
        errors[errors.len() / 2] < 0.02,
        "median {}",
        errors[errors.len() / 2]
    );
    assert!(
        rotations[rotations.len() / 2] < 0.3,
        "median {}°",
        rotations[rotations.len() / 2]
    );
}

/// The sceaux photos as the Kodak Z612 wrote them (`originals/`: lens
/// distortion kept, k1 ≈ −0.25 and k2 ≈ 0.33 as the calibration finds it),
/// each localized with its undistorted twin left out (the twin's pose is
/// the truth): issue 17's failure was 8 of 10 accepted, 7 of them 8–14 %
/// of their distance off. Now the lens is modelled in both branches, and a
/// pinhole that ignores it is refused by the validation's model check.
#[test]
fn sceaux_photos_as_the_camera_wrote_them_are_localized_and_a_pinhole_is_refused() {
    let Some(s) = sceaux() else { return };
    let Some(originals) = crate::data::shared_data("sceaux/originals") else {
        return;
    };
    let mut pinhole = PipelineOptions::default();
    pinhole.calibration.radial = gail::engine::optim::RadialMode::Fixed;
    pinhole.sfm.query_radial = false;
    let (mut errors, mut refused_pinholes) = (Vec::new(), 0);
    for i in 0..s.photos.len() {
        let path = originals.join(format!("100_71{i:02}.JPG"));
        let exclude = vec![
            s.sites
                .photo_id(gail::engine::pipeline::SupportRef { site: 0, photo: i })
                .unwrap(),
        ];
        let scope = Scope { site: None, exclude };
        let (l, _) = run_on(&s.sites, &path, &PipelineOptions::default(), &scope);
        let r = &l.result;
        eprintln!(
            "original {i}: {:?} {:?} {}",
            r.status,
            r.reason,
            l.trace.summary()
        );
        if r.is_accepted() {
            let c = r.camera.as_ref().unwrap();
            let m = c.intrinsics.as_ref().expect("the whole model is reported");
            assert!(m.k1 < -0.1, "original {i}: the lens was not found: {m:?}");
            assert_eq!(
                m.distortion_source,
                gail::engine::result::ParameterSource::Calibration
            );
            let e = gail::engine::pipeline::camera_from_result(c).error_to(&s.cameras[i]);
            // 1 % of the 7–9 units to the façade (the wrong ones: 8–14 %).
            assert!(
                e.position < 0.08,
                "original {i} accepted {} units off",
                e.position
            );
            errors.push(e.position);
        }
        let (p, _) = run_on(&s.sites, &path, &pinhole, &scope);
        if !p.result.is_accepted() {
            refused_pinholes += 1;
        } else {
            let c = gail::engine::pipeline::camera_from_result(p.result.camera.as_ref().unwrap());
            let e = c.error_to(&s.cameras[i]);
            assert!(
                e.position < 0.35,
                "original {i}: a pinhole accepted {} units off",
                e.position
            );
        }
    }
    assert!(errors.len() >= 9, "only {} of 10 accepted", errors.len());
    errors.sort_by(f64::total_cmp);
    assert!(
        errors[errors.len() / 2] < 0.035,
        "median {}",
        errors[errors.len() / 2]
    );
    assert!(
        refused_pinholes >= 9,
        "a pinhole camera was refused for only {refused_pinholes} of 10"
    );
}

/// Queries of the generated site with barrel distortion put back
/// (`distort:-0.15`): localized with their lens, within 1 % of their
/// distance, none wrong; and the same photos through a pipeline whose
/// query camera is a pinhole are refused, never accepted far off.
#[test]
fn synthetic_queries_with_lens_distortion_are_localized_with_their_lens() {
    use gail::engine::variant::PhotoVariant;
    let distort: PhotoVariant = "distort:-0.15".parse().unwrap();
    let mut pinhole = PipelineOptions::default();
    pinhole.calibration.radial = gail::engine::optim::RadialMode::Fixed;
    pinhole.sfm.query_radial = false;
    let dir = tempfile::tempdir().unwrap();
    let (mut accepted, mut pinholes_accepted) = (0, 0);
    let queries = queries();
    for (i, (path, truth)) in queries.iter().enumerate() {
        let bytes = std::fs::read(path).unwrap();
        let (bytes, truth) = gail::io::variant::apply_variants(&bytes, truth, &[distort]).unwrap();
        let file = dir.path().join(format!("{i}.jpg"));
        std::fs::write(&file, bytes).unwrap();
        let distance = (truth.position() - fixture().sites.sites[0].caster.mesh().bounds().centre()).norm();
        for (options, lens) in [(PipelineOptions::default(), true), (pinhole.clone(), false)] {
            let (l, _) = run(&file, &options, &Scope::default());
            let r = &l.result;
            eprintln!(
                "distorted query {i} (lens {lens}): {:?} {:?} {}",
                r.status,
                r.reason,
                l.trace.summary()
            );
            if !r.is_accepted() {
                continue;
            }
            let c = gail::engine::pipeline::camera_from_result(r.camera.as_ref().unwrap());
            let e = c.error_to(&truth);
            if lens {
                assert!(
                    e.position < 0.01 * distance,
                    "query {i}: {} off at {distance}",
                    e.position
                );
                assert!(
                    (c.intrinsics.distortion.k1 + 0.15).abs() < 0.05,
                    "query {i}: {:?}",
                    c.intrinsics
                );
                accepted += 1;
            } else {
                assert!(
                    e.position < 0.05 * distance,
                    "query {i}: a pinhole {} off at {distance}",
                    e.position
                );
                pinholes_accepted += 1;
            }
        }
    }
    assert!(
        accepted + 2 >= queries.len(),
        "only {accepted} of {} accepted",
        queries.len()
    );
    assert!(
        pinholes_accepted < accepted,
        "pinholes {pinholes_accepted}, lens {accepted}"
    );
}

/// sceaux photos with a mild barrel lens put back (`distort:-0.05`), each
/// localized with itself left out: the calibration's lens test leaves the
/// lens out (its gain under 25 %), the model check refuses the pinhole,
/// and the lens refit (`PipelineOptions::lens_refit_on_model_failure`)
/// finds it; without the refit they are refused (`gail eval`: 3 of 10
/// accepted without it, 10 with it, none wrong).
#[test]
fn a_mild_lens_the_gain_test_leaves_out_is_refitted_after_the_model_check() {
    use gail::engine::variant::PhotoVariant;
    let Some(s) = sceaux() else { return };
    let distort: PhotoVariant = "distort:-0.05".parse().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let no_refit = PipelineOptions {
        lens_refit_on_model_failure: false,
        ..PipelineOptions::default()
    };
    let (mut refitted, mut refused_without) = (0, 0);
    // Photos 1–3: refused without the refit in `gail eval`.
    for i in 1..=3 {
        let bytes = std::fs::read(&s.photos[i]).unwrap();
        let (bytes, truth) = gail::io::variant::apply_variants(&bytes, &s.cameras[i], &[distort]).unwrap();
        let file = dir.path().join(format!("{i}.jpg"));
        std::fs::write(&file, bytes).unwrap();
        let exclude = vec![
            s.sites
                .photo_id(gail::engine::pipeline::SupportRef { site: 0, photo: i })
                .unwrap(),
        ];
        let scope = Scope { site: None, exclude };
        let (l, _) = run_on(&s.sites, &file, &PipelineOptions::default(), &scope);
        eprintln!(
            "sceaux {i} at distort:-0.05: {:?} {:?} {}",
            l.result.status,
            l.result.reason,
            l.trace.summary()
        );
        if l.result.is_accepted() {
            let c = gail::engine::pipeline::camera_from_result(l.result.camera.as_ref().unwrap());
            let e = c.error_to(&truth);
            // 1 % of the 7–9 units to the façade.
            assert!(e.position < 0.08, "photo {i}: {} units off", e.position);
            assert!(
                c.intrinsics.distortion.k1 < -0.02,
                "photo {i}: {:?}",
                c.intrinsics
            );
            if l.trace.lens_refit == Some(true) {
                refitted += 1;
            }
        }
        let (p, _) = run_on(&s.sites, &file, &no_refit, &scope);
        if !p.result.is_accepted() {
            refused_without += 1;
        }
    }
    assert!(refitted >= 2, "only {refitted} of 3 refitted and accepted");
    assert!(
        refused_without >= 2,
        "only {refused_without} of 3 refused without the refit"
    );
}

/// Position hints (issue 21) on the generated site placed on the Earth (its
/// origin at 43.7° N, 10.4° E, the frame's axes east, north, up): the right
/// hint keeps the query accepted; a hint 10 km away is refused before any
/// feature is extracted; a right hint too tight for the camera refuses the
/// camera found; a site without a geo reference is left out by a caller's
/// hint but not by the photo's own GPS.
#[test]
fn position_hints_narrow_the_search_and_check_the_camera() {
    use gail::engine::geometry::geo::{GeoFrame, GpsFix};
    use gail::engine::pipeline::PositionHint;
    let mut sites = fixture().sites.clone();
    let frame = GeoFrame {
        latitude_deg: 43.7,
        longitude_deg: 10.4,
        height_m: 0.0,
        enu_from_frame: nalgebra::UnitQuaternion::identity(),
        metres_per_unit: 1.0,
    };
    let mut site = (*sites.sites[0]).clone();
    site.geo = Some(frame);
    sites.sites[0] = std::sync::Arc::new(site);
    let (path, truth) = &queries()[2];
    let truth_geo = frame.geodetic_of(&truth.position());
    let photo = load_photo(path, &PhotoOptions::default()).unwrap();
    let env = Env {
        deadline: &NoDeadline,
        stopwatch: &NoStopwatch,
        progress: &|_| {},
    };
    let run_with = |sites: &Sites, hint: Option<PositionHint>, gps: Option<GpsFix>| {
        let mut query = photo.as_query(None, None);
        query.hint = hint;
        query.gps = gps;
        localize(
            &query,
            sites,
            &Scope::default(),
            &PipelineOptions::default(),
            7,
            &env,
        )
        .unwrap()
        .result
    };
    let right = PositionHint::new(truth_geo.latitude_deg, truth_geo.longitude_deg, 30.0).unwrap();
    let r = run_with(&sites, Some(right), None);
    assert!(r.is_accepted(), "{:?}", r.reason);
    assert_eq!(r.frame, Some(Frame::GeoReferenced));
    assert!(r.geopose.is_some());

    // 10 km north: no location near, refused at once.
    let far = PositionHint::new(truth_geo.latitude_deg + 0.09, truth_geo.longitude_deg, 500.0).unwrap();
    let t = std::time::Instant::now();
    let r = run_with(&sites, Some(far), None);
    let elapsed = t.elapsed();
    assert_eq!(r.code, Some(RejectionCode::NoLocationNearHint), "{:?}", r.reason);
    assert_eq!(r.stage, Some(Stage::Retrieval));
    assert!(elapsed.as_millis() < 100, "{elapsed:?}");

    // About 1 km east, with a radius 5 m short of the true camera that
    // still reaches the site's mesh: searched, and the camera found is
    // refused as too far from it.
    let east = gail::engine::geometry::geo::Geodetic::new(
        truth_geo.latitude_deg,
        truth_geo.longitude_deg + 0.0124,
        0.0,
    );
    let east_in_frame = frame.frame_point_of(&east);
    let to_camera = (truth.position() - east_in_frame).xy().norm();
    let beside = PositionHint::new(east.latitude_deg, east.longitude_deg, to_camera - 5.0).unwrap();
    assert!(sites.sites[0].distance_to_hint_m(&beside).unwrap() <= beside.radius_m);
    let r = run_with(&sites, Some(beside), None);
    assert_eq!(r.code, Some(RejectionCode::FarFromHint), "{:?}", r.reason);
    assert!(r.camera.is_none() && r.validation.is_some());

    // The same far position as the photo's own GPS: refused the same way;
    // on a site without a geo reference the GPS cannot rule it out, while a
    // caller's hint does.
    let gps = GpsFix {
        latitude_deg: far.latitude_deg,
        longitude_deg: far.longitude_deg,
        altitude_m: None,
        horizontal_error_m: Some(10.0),
    };
    let r = run_with(&sites, None, Some(gps));
    assert_eq!(r.code, Some(RejectionCode::NoLocationNearHint), "{:?}", r.reason);
    let plain = &fixture().sites;
    let r = run_with(plain, None, Some(gps));
    assert!(r.is_accepted(), "{:?}", r.reason);
    let r = run_with(plain, Some(right), None);
    assert_eq!(r.code, Some(RejectionCode::NoLocationNearHint), "{:?}", r.reason);
    // Bad hints are refused with words.
    assert!(
        PositionHint::new(91.0, 0.0, 10.0)
            .unwrap_err()
            .contains("latitude")
    );
    assert!(PositionHint::new(0.0, 0.0, -1.0).unwrap_err().contains("radius"));
}
