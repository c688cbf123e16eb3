//! `gail import` on the two real scenes of ../shared/data (see its README):
//! sceaux (COLMAP text on a photogrammetric mesh) and fountain (Open3D
//! trajectory on an RGB-D mesh, with the sensor's depth images as an
//! independent check of the conventions).
//!
//! Without the data these tests print a notice and pass, except under CI
//! (`CI=true`), where missing data is a failure.

use std::path::{Path, PathBuf};
use std::process::Command;

use gail::engine::geometry::Camera;
use gail::engine::mesh::{DepthKind, DepthMapOptions, RayCaster, RayCasterOptions, render_depth};
use gail::io::import::{
    ImportFormat, ImportOptions, ImportReport, ImportRequest, ImportSource, export_bundler, export_colmap,
    import,
};
use gail::io::location::read_location_file;

use crate::data::shared_data;

/// `../shared/data/<scene>` if it is there; `None` (with a notice) if not;
/// a panic under CI.
fn scene(name: &str) -> Option<PathBuf> {
    shared_data(name)
}

fn sceaux_request(data: &Path, out: &Path) -> ImportRequest {
    ImportRequest {
        source: ImportSource {
            format: ImportFormat::Colmap,
            cameras: data.join("colmap"),
            images: data.join("images"),
            list: None,
            intrinsic: None,
        },
        mesh: data.join("mesh.ply"),
        out: out.to_path_buf(),
        options: ImportOptions::default(),
    }
}

fn fountain_request(data: &Path, out: &Path) -> ImportRequest {
    ImportRequest {
        source: ImportSource {
            format: ImportFormat::Open3d,
            cameras: data.join("scene/key.log"),
            images: data.join("image"),
            list: None,
            intrinsic: Some(data.join("intrinsic.json")),
        },
        mesh: data.join("scene/fountain_uv_bin.ply"),
        out: out.to_path_buf(),
        options: ImportOptions::default(),
    }
}

fn cameras(report: &ImportReport) -> Vec<Camera> {
    report.photos.iter().map(|p| p.camera).collect()
}

fn assert_same_cameras(a: &[Camera], b: &[Camera], tol: f64) {
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        let (kx, ky) = (&x.intrinsics, &y.intrinsics);
        assert_eq!((kx.width, kx.height), (ky.width, ky.height));
        for (u, v) in [(kx.fx, ky.fx), (kx.fy, ky.fy), (kx.cx, ky.cx), (kx.cy, ky.cy)] {
            assert!((u - v).abs() <= tol * u.abs().max(1.0), "{u} vs {v}");
        }
        let dr = (x.cam_from_world.rotation_matrix() - y.cam_from_world.rotation_matrix()).norm();
        let dt = (x.cam_from_world.translation - y.cam_from_world.translation).norm();
        assert!(dr <= tol && dt <= tol, "rotation {dr:e}, translation {dt:e}");
    }
}

#[test]
fn sceaux_colmap_imports_and_sees_the_facade() {
    let Some(data) = scene("sceaux") else { return };
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("sceaux");
    let report = import(&sceaux_request(&data, &out)).unwrap();
    println!("{report}");
    assert_eq!(report.photos.len(), 10);
    assert_eq!(report.mesh_triangles, 174_899);
    assert!(report.warnings.is_empty(), "{:?}", report.warnings);
    for p in &report.photos {
        let k = p.camera.intrinsics;
        assert_eq!((k.width, k.height), (2832, 2128));
        println!(
            "sceaux {}: mesh covers {:.1} % of the view",
            p.image,
            100.0 * p.coverage
        );
        // The data README measures 54–69 %.
        assert!(
            p.coverage > 0.45 && p.coverage < 0.80,
            "{}: {}",
            p.image,
            p.coverage
        );
    }
    let meta = read_location_file(&out).unwrap();
    assert_eq!(meta.photos.len(), 10);
    assert!(meta.photos.iter().all(|p| out.join(&p.image).is_file()));
    let mesh = gail::io::read_mesh(&out.join(&meta.mesh)).unwrap();
    assert_eq!(mesh.num_triangles(), 174_899);

    // Round trip: export to COLMAP text, import again: the same cameras.
    let exported = export_colmap(&out, &tmp.path().join("colmap")).unwrap();
    let mut again = sceaux_request(&data, &tmp.path().join("again"));
    again.source.cameras = tmp.path().join("colmap");
    again.source.images = exported.images_dir;
    let second = import(&again).unwrap();
    assert_same_cameras(&cameras(&report), &cameras(&second), 1e-9);
    // The same model in COLMAP's binary encoding imports the same cameras.
    let (_, _, photos) = gail::io::import::location_photos(&out).unwrap();
    gail::io::colmap::write_colmap_binary(&tmp.path().join("binary"), &photos).unwrap();
    let mut binary = sceaux_request(&data, &tmp.path().join("from-binary"));
    binary.source.cameras = tmp.path().join("binary");
    assert_same_cameras(&cameras(&report), &cameras(&import(&binary).unwrap()), 1e-9);
    // Bundler cannot hold sceaux's off-centre principal point: a clear error.
    let err = export_bundler(&out, &tmp.path().join("bundler"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("principal point"), "{err}");
}

/// Mesh depth (camera z) at every pixel centre, through the depth-map module;
/// `+∞` where the ray misses.
fn rendered_depth(caster: &RayCaster, camera: &Camera) -> Vec<f64> {
    let k = camera.intrinsics;
    let options = DepthMapOptions {
        parallel: true,
        ..DepthMapOptions::new(k.width, k.height, DepthKind::ZDepth)
    };
    render_depth(caster, camera, &options).into_data()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

#[test]
fn fountain_open3d_agrees_with_the_depth_sensor() {
    let Some(data) = scene("fountain") else { return };
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("fountain");
    let report = import(&fountain_request(&data, &out)).unwrap();
    println!("{report}");
    assert_eq!(report.photos.len(), 33);
    let k = report.photos[0].camera.intrinsics;
    // 525 px focal, Open3D's (319.5, 239.5) is our (320, 240).
    assert_eq!(
        (k.width, k.height, k.fx, k.fy, k.cx, k.cy),
        (640, 480, 525.0, 525.0, 320.0, 240.0)
    );
    let meta = read_location_file(&out).unwrap();
    assert_eq!(meta.units, "m");

    // Its principal point is the image centre: Bundler holds it, and a Bundler
    // round trip gives the same cameras.
    let exported = export_bundler(&out, &tmp.path().join("bundler")).unwrap();
    let mut again = fountain_request(&data, &tmp.path().join("again"));
    again.source = ImportSource {
        format: ImportFormat::Bundler,
        cameras: tmp.path().join("bundler/bundle.out"),
        images: exported.images_dir,
        list: None,
        intrinsic: None,
    };
    assert_same_cameras(&cameras(&report), &cameras(&import(&again).unwrap()), 1e-9);

    let mesh = gail::io::read_mesh(&out.join(&meta.mesh)).unwrap();
    let caster = RayCaster::new(&mesh, &RayCasterOptions::default());
    let mut depths: Vec<PathBuf> = std::fs::read_dir(data.join("depth"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    depths.sort();
    assert_eq!(depths.len(), 33);
    let mut worst = 0.0f64;
    let mut medians = Vec::new();
    for (p, depth_path) in report.photos.iter().zip(&depths) {
        let sensor = image::open(depth_path).unwrap().into_luma16();
        assert_eq!(sensor.dimensions(), (640, 480));
        let rendered = rendered_depth(&caster, &p.camera);
        let diffs: Vec<f64> = sensor
            .pixels()
            .zip(&rendered)
            .filter(|(s, r)| s.0[0] > 0 && r.is_finite())
            .map(|(s, r)| (s.0[0] as f64 / 1000.0 - r).abs())
            .collect();
        let share = diffs.len() as f64 / rendered.len() as f64;
        assert!(
            share > 0.1,
            "{}: only {:.1} % of pixels have both depths",
            p.image,
            100.0 * share
        );
        let m = median(diffs);
        println!(
            "fountain {}: median |Δz| {:.2} cm over {:.0} % of the pixels",
            p.image,
            100.0 * m,
            100.0 * share
        );
        worst = worst.max(m);
        medians.push(m);
        // Conventions wrong by a transpose, a flip or an axis would put this
        // at tens of centimetres; a few frames' poses are off by a few cm
        // along the view (the RGB-D registration), so the bound per frame is loose.
        assert!(m < 0.05, "{}: median |Δz| {:.2} cm", p.image, 100.0 * m);
    }
    let over_2_5 = medians.iter().filter(|&&m| m >= 0.025).count();
    let typical = median(medians);
    println!(
        "fountain: median of the per-frame medians {:.2} cm, worst {:.2} cm, {over_2_5} of 33 frames at 2.5 cm or more",
        100.0 * typical,
        100.0 * worst
    );
    // The data README measures 1.1 cm.
    assert!(typical < 0.015, "typical median |Δz| {:.2} cm", 100.0 * typical);
    assert!(
        over_2_5 <= 3,
        "{over_2_5} frames have a median |Δz| of 2.5 cm or more"
    );
}

#[test]
fn fountain_with_a_wrong_convention_would_disagree() {
    // The depth check can tell conventions apart: the same poses read as
    // cam_from_world (the transpose of what the .log holds) miss badly.
    let Some(data) = scene("fountain") else { return };
    let frames = gail::io::open3d::read_open3d_log(&data.join("scene/key.log")).unwrap();
    let k = gail::io::open3d::read_open3d_intrinsic(&data.join("intrinsic.json")).unwrap();
    let mesh = gail::io::read_mesh(&data.join("scene/fountain_uv_bin.ply")).unwrap();
    let caster = RayCaster::new(&mesh, &RayCasterOptions::default());
    let wrong = Camera::new(k, frames[0].cam_from_world.inverse());
    let rendered = rendered_depth(&caster, &wrong);
    let mut depths: Vec<PathBuf> = std::fs::read_dir(data.join("depth"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    depths.sort();
    let sensor = image::open(&depths[0]).unwrap().into_luma16();
    let diffs: Vec<f64> = sensor
        .pixels()
        .zip(&rendered)
        .filter(|(s, r)| s.0[0] > 0 && r.is_finite())
        .map(|(s, r)| (s.0[0] as f64 / 1000.0 - r).abs())
        .collect();
    let n = diffs.len();
    let m = if n > 0 { median(diffs) } else { f64::INFINITY };
    println!(
        "fountain, poses transposed: {n} pixels with both depths, median |Δz| {:.1} cm",
        100.0 * m
    );
    assert!(n < 1000 || m > 0.1, "{n} pixels, median {m}");
}

#[test]
fn cli_imports_and_a_failed_import_leaves_nothing() {
    let Some(data) = scene("sceaux") else { return };
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("loc");
    let gail = env!("CARGO_BIN_EXE_gail");
    let run = |args: &[&str]| Command::new(gail).args(args).output().unwrap();
    let d = |rel: &str| data.join(rel).to_string_lossy().into_owned();
    let o = run(&[
        "import",
        "--format",
        "colmap",
        "--cameras",
        &d("colmap"),
        "--images",
        &d("images"),
        "--mesh",
        &d("mesh.ply"),
        "--out",
        out.to_str().unwrap(),
        "--name",
        "Château de Sceaux",
        "--geo-origin",
        "48.7772,2.2995,95",
        "--copy",
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        stdout.contains("10 photos from colmap") && stdout.contains("10 copied"),
        "{stdout}"
    );
    let meta = read_location_file(&out).unwrap();
    assert_eq!(meta.name, "Château de Sceaux");
    assert_eq!(meta.geo.unwrap().latitude, 48.7772);

    // A photo folder without the photos: an error naming them, nothing written.
    std::fs::create_dir(tmp.path().join("empty")).unwrap();
    let bad = tmp.path().join("bad");
    let o = run(&[
        "import",
        "--format",
        "colmap",
        "--cameras",
        &d("colmap"),
        "--images",
        tmp.path().join("empty").to_str().unwrap(),
        "--mesh",
        &d("mesh.ply"),
        "--out",
        bad.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        stderr.contains("10 problems") && stderr.contains("00009.jpg"),
        "{stderr}"
    );
    assert!(!bad.exists());
    assert_eq!(
        std::fs::read_dir(tmp.path()).unwrap().count(),
        2,
        "only loc and empty"
    );

    // Export, then the exported model imports again.
    let o = run(&[
        "export",
        "--location",
        out.to_str().unwrap(),
        "--format",
        "colmap",
        "--out",
        tmp.path().join("model").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(tmp.path().join("model/images.txt").is_file());
}
