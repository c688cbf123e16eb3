//! Tests of `io::import` on small generated scenes.

use super::*;
use crate::engine::geometry::{Intrinsics, Rigid3};
use nalgebra::{Point3, UnitQuaternion};

/// A 40 × 40 wall in the plane y = 0 (x, z in [−20, 20]).
fn wall() -> Mesh {
    Mesh::new(
        vec![
            Point3::new(-20.0, 0.0, -20.0),
            Point3::new(20.0, 0.0, -20.0),
            Point3::new(20.0, 0.0, 20.0),
            Point3::new(-20.0, 0.0, 20.0),
        ],
        vec![[0, 1, 2], [0, 2, 3]],
    )
    .unwrap()
}

fn intrinsics() -> Intrinsics {
    Intrinsics::centred(64, 48, 60.0)
}

/// Cameras 10 units in front of the wall, looking at it.
fn cameras(n: usize) -> Vec<Camera> {
    (0..n)
        .map(|i| {
            let eye = Point3::new(-3.0 + 2.0 * i as f64, -10.0, 1.0 + 0.5 * i as f64);
            Camera::look_at(intrinsics(), eye, Point3::new(0.0, 0.0, 1.0), Vector3::z())
        })
        .collect()
}

fn write_png(path: &Path, w: u32, h: u32) {
    if let Some(p) = path.parent() {
        std::fs::create_dir_all(p).unwrap();
    }
    image::RgbImage::from_pixel(w, h, image::Rgb([100, 150, 200]))
        .save(path)
        .unwrap();
}

struct Scene {
    root: tempfile::TempDir,
    photos: Vec<CalibratedPhoto>,
}

impl Scene {
    fn new(n: usize) -> Self {
        let root = tempfile::tempdir().unwrap();
        let photos: Vec<CalibratedPhoto> = cameras(n)
            .into_iter()
            .enumerate()
            .map(|(i, camera)| CalibratedPhoto {
                name: format!("sub/{i:03}.png"),
                camera,
            })
            .collect();
        for p in &photos {
            write_png(&root.path().join("photos").join(&p.name), 64, 48);
        }
        Self { root, photos }
    }

    fn path(&self, rel: &str) -> PathBuf {
        self.root.path().join(rel)
    }

    fn colmap_source(&self) -> ImportSource {
        colmap::write_colmap_text(&self.path("model"), &self.photos).unwrap();
        ImportSource {
            format: ImportFormat::Colmap,
            cameras: self.path("model"),
            images: self.path("photos"),
            list: None,
            intrinsic: None,
        }
    }
}

fn import_source(src: &ImportSource, out: &Path, options: &ImportOptions) -> Result<ImportReport> {
    let source = read_source(src)?;
    import_with_mesh(src, source, &wall(), out, options)
}

fn assert_same_cameras(a: &[Camera], b: &[Camera], tol: f64) {
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        let (kx, ky) = (&x.intrinsics, &y.intrinsics);
        assert_eq!((kx.width, kx.height), (ky.width, ky.height));
        for (u, v) in [(kx.fx, ky.fx), (kx.fy, ky.fy), (kx.cx, ky.cx), (kx.cy, ky.cy)] {
            assert!((u - v).abs() <= tol * u.abs().max(1.0), "{u} vs {v}");
        }
        assert!((x.cam_from_world.rotation_matrix() - y.cam_from_world.rotation_matrix()).norm() <= tol);
        assert!((x.cam_from_world.translation - y.cam_from_world.translation).norm() <= tol);
    }
}

#[test]
fn colmap_import_writes_a_loadable_location() {
    let scene = Scene::new(3);
    let out = scene.path("loc");
    let report = import_source(&scene.colmap_source(), &out, &ImportOptions::default()).unwrap();
    assert_eq!(report.photos.len(), 3);
    assert_eq!(report.name, "loc");
    assert!(report.warnings.is_empty(), "{:?}", report.warnings);
    assert!(report.photos.iter().all(|p| p.coverage > 0.99), "{report}");
    assert_eq!(report.linked + report.copied, 3);
    let meta = read_location_file(&out).unwrap();
    assert_eq!(meta.units, "sfm");
    assert_eq!(meta.mesh, MESH_FILE);
    assert!(out.join(MESH_FILE).is_file());
    assert_eq!(meta.photos[1].image, "images/sub/001.png");
    assert!(out.join("images/sub/001.png").is_file());
    let got: Vec<Camera> = meta.cameras().collect();
    let want: Vec<Camera> = scene.photos.iter().map(|p| p.camera).collect();
    assert_same_cameras(&got, &want, 1e-12);
    // No staging folder left beside it.
    let leftovers: Vec<_> = std::fs::read_dir(scene.root.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains("partial"))
        .collect();
    assert!(leftovers.is_empty());
    let summary = report.to_string();
    assert!(
        summary.contains("3 photos from colmap") && summary.contains("coverage"),
        "{summary}"
    );
}

#[test]
fn resized_photos_scale_the_intrinsics_other_sizes_fail() {
    let scene = Scene::new(3);
    let src = scene.colmap_source();
    write_png(&scene.path("photos/sub/000.png"), 32, 24); // half size
    write_png(&scene.path("photos/sub/001.png"), 128, 96); // double
    let out = scene.path("loc");
    let report = import_source(&src, &out, &ImportOptions::default()).unwrap();
    assert_eq!(report.photos[0].resized_by, Some(0.5));
    assert_eq!(report.photos[1].resized_by, Some(2.0));
    assert_eq!(report.photos[2].resized_by, None);
    let k0 = report.photos[0].camera.intrinsics;
    assert_eq!(
        (k0.width, k0.height, k0.fx, k0.cx, k0.cy),
        (32, 24, 30.0, 16.0, 12.0)
    );
    assert_eq!(report.photos[1].camera.intrinsics.fx, 120.0);
    // Coverage is unchanged by the resize: the camera sees the same view.
    assert!(report.photos[0].coverage > 0.99);

    write_png(&scene.path("photos/sub/000.png"), 50, 40);
    std::fs::remove_file(scene.path("photos/sub/002.png")).unwrap();
    let err = import_source(&src, &scene.path("loc2"), &ImportOptions::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("2 problems"), "{err}");
    assert!(
        err.contains("000.png") && err.contains("50×40") && err.contains("64×48"),
        "{err}"
    );
    assert!(err.contains("002.png") && err.contains("not found"), "{err}");
    assert!(!scene.path("loc2").exists());
}

#[test]
fn coverage_of_a_half_covered_view() {
    // The wall's edge x = 20 through the middle of the view.
    let caster = RayCaster::new(&wall(), &RayCasterOptions::default());
    let c = Camera::look_at(
        intrinsics(),
        Point3::new(20.0, -10.0, 0.0),
        Point3::new(20.0, 0.0, 0.0),
        Vector3::z(),
    );
    let cov = view_coverage(&caster, &c, 64);
    assert!((cov - 0.5).abs() < 0.02, "{cov}");
}

#[test]
fn resize_factors() {
    assert_eq!(resize_factor((2832, 2128), (2832, 2128)), Some(1.0));
    assert_eq!(resize_factor((2832, 2128), (1416, 1064)), Some(0.5));
    assert_eq!(resize_factor((2832, 2128), (944, 709)), Some(1.0 / 3.0));
    assert_eq!(resize_factor((2832, 2128), (944, 710)), Some(1.0 / 3.0));
    assert_eq!(resize_factor((640, 480), (1280, 960)), Some(2.0));
    assert_eq!(resize_factor((640, 480), (480, 640)), None);
    assert_eq!(resize_factor((640, 480), (1280, 480)), None);
    assert_eq!(resize_factor((640, 480), (600, 450)), None);
}

#[test]
fn cameras_that_miss_the_mesh_are_named() {
    let mut scene = Scene::new(3);
    // Camera 2 turns its back to the wall.
    let eye = Point3::new(0.0, -10.0, 1.0);
    scene.photos[2].camera = Camera::look_at(intrinsics(), eye, Point3::new(0.0, -20.0, 1.0), Vector3::z());
    let report = import_source(
        &scene.colmap_source(),
        &scene.path("loc"),
        &ImportOptions::default(),
    )
    .unwrap();
    assert_eq!(report.warnings.len(), 1);
    let w = &report.warnings[0];
    assert!(
        w.contains("1 of 3") && w.contains("sub/002.png (0.0 %)") && !w.contains("001"),
        "{w}"
    );
    assert!(report.to_string().contains("1 warnings"));
}

#[test]
fn a_failed_write_leaves_nothing() {
    let scene = Scene::new(2);
    let src = scene.colmap_source();
    let source = read_source(&src).unwrap();
    // The photo disappears between the checks and the copy.
    std::fs::remove_file(scene.path("photos/sub/001.png")).unwrap();
    let out = scene.path("loc");
    let err = import_with_mesh(&src, source, &wall(), &out, &ImportOptions::default()).unwrap_err();
    assert!(err.to_string().contains("001.png"), "{err}");
    assert!(!out.exists());
    let names: Vec<String> = std::fs::read_dir(scene.root.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.contains("partial")), "{names:?}");

    // An existing location is kept unless overwrite is asked for.
    write_png(&scene.path("photos/sub/001.png"), 64, 48);
    import_source(&src, &out, &ImportOptions::default()).unwrap();
    let again = import_source(&src, &out, &ImportOptions::default()).unwrap_err();
    assert!(again.to_string().contains("not empty"), "{again}");
    let options = ImportOptions {
        overwrite: true,
        name: Some("renamed".into()),
        ..Default::default()
    };
    import_source(&src, &out, &options).unwrap();
    assert_eq!(read_location_file(&out).unwrap().name, "renamed");
}

#[test]
fn a_similarity_brings_the_cameras_onto_the_mesh() {
    let mut scene = Scene::new(3);
    let mesh_from_cams = Sim3::new(
        2.5,
        UnitQuaternion::from_scaled_axis(Vector3::new(0.3, -0.2, 1.1)),
        Vector3::new(4.0, -1.0, 0.5),
    );
    let truth: Vec<Camera> = scene.photos.iter().map(|p| p.camera).collect();
    let cams_from_mesh = mesh_from_cams.inverse();
    for p in &mut scene.photos {
        p.camera.cam_from_world = cams_from_mesh.transform_cam_from(&p.camera.cam_from_world);
    }
    let src = scene.colmap_source();
    // Without the transform the cameras miss the wall (or see it askew).
    let m = mesh_from_cams.to_matrix4();
    let text: String = (0..4)
        .map(|r| {
            format!(
                "{:?} {:?} {:?} {:?}\n",
                m[(r, 0)],
                m[(r, 1)],
                m[(r, 2)],
                m[(r, 3)]
            )
        })
        .collect();
    std::fs::write(scene.path("align.txt"), format!("# mesh_from_cameras\n{text}")).unwrap();
    let transform = read_similarity(&scene.path("align.txt")).unwrap();
    assert!((transform.scale - 2.5).abs() < 1e-12);
    let options = ImportOptions {
        transform: Some(transform),
        ..Default::default()
    };
    let report = import_source(&src, &scene.path("loc"), &options).unwrap();
    let got: Vec<Camera> = report.photos.iter().map(|p| p.camera).collect();
    assert_same_cameras(&got, &truth, 1e-9);
    assert!(report.transformed);

    // Bad matrices.
    std::fs::write(scene.path("bad.txt"), "1 0 0 0\n0 1 0 0\n0 0 -1 0\n0 0 0 1\n").unwrap();
    assert!(
        read_similarity(&scene.path("bad.txt"))
            .unwrap_err()
            .to_string()
            .contains("not a similarity")
    );
    std::fs::write(scene.path("bad.txt"), "1 0 0 0\n0 1 0 0\n0 0 1\n").unwrap();
    assert!(
        read_similarity(&scene.path("bad.txt"))
            .unwrap_err()
            .to_string()
            .contains("11 numbers")
    );
    std::fs::write(scene.path("bad.txt"), "1 0 0 0\n0 one 0 0\n0 0 1 0\n").unwrap();
    let e = read_similarity(&scene.path("bad.txt")).unwrap_err().to_string();
    assert!(e.contains("bad.txt: line 2") && e.contains("\"one\""), "{e}");
    // 3×4 with commas is fine.
    std::fs::write(scene.path("ok.txt"), "[1, 0, 0, 5]\n[0, 1, 0, 0]\n[0, 0, 1, 0]\n").unwrap();
    assert_eq!(read_similarity(&scene.path("ok.txt")).unwrap().translation.x, 5.0);
}

#[test]
fn geo_reference_is_stored_and_checked() {
    let scene = Scene::new(2);
    let path = scene.path("geo.json");
    // A frame whose x points north, y west, z up: enu_from_frame is +90° about up.
    let q = UnitQuaternion::from_scaled_axis(Vector3::z() * std::f64::consts::FRAC_PI_2);
    let wxyz = [q.w, q.i, q.j, q.k];
    std::fs::write(
        &path,
        format!(
            r#"{{"latitude": 48.7772, "longitude": 2.2903, "height": 90.5, "enu_from_frame_wxyz": {wxyz:?}, "metres_per_unit": 3.2}}"#
        ),
    )
    .unwrap();
    let geo = read_geo_reference(&path).unwrap();
    let options = ImportOptions {
        geo: Some(geo.clone()),
        units: Some("sfm".into()),
        ..Default::default()
    };
    import_source(&scene.colmap_source(), &scene.path("loc"), &options).unwrap();
    let meta = read_location_file(&scene.path("loc")).unwrap();
    assert_eq!(meta.geo, Some(geo));
    let up = meta.up.unwrap();
    assert!((Vector3::from(up) - Vector3::z()).norm() < 1e-12);

    std::fs::write(&path, r#"{"latitude": 148.0, "longitude": 2.0, "height": 0}"#).unwrap();
    assert!(
        read_geo_reference(&path)
            .unwrap_err()
            .to_string()
            .contains("latitude 148")
    );
    std::fs::write(&path, r#"{"latitude": 48.0, "height": 0}"#).unwrap();
    let e = read_geo_reference(&path).unwrap_err().to_string();
    assert!(e.contains("geo.json: line 1") && e.contains("longitude"), "{e}");
}

#[test]
fn colmap_round_trip_through_a_location() {
    let mut scene = Scene::new(3);
    // A real-looking camera: off-centre principal point, distortion.
    scene.photos[0].camera.intrinsics.cx = 33.25;
    scene.photos[1].camera.intrinsics.distortion.k1 = -0.02;
    scene.photos[2].camera.intrinsics.fy = 61.0;
    let loc = scene.path("loc");
    let first = import_source(&scene.colmap_source(), &loc, &ImportOptions::default()).unwrap();
    let exported = export_colmap(&loc, &scene.path("export")).unwrap();
    assert_eq!(exported.photos, 3);
    assert_eq!(exported.images_dir, loc.join(IMAGES_DIR));
    let src = ImportSource {
        format: ImportFormat::Colmap,
        cameras: scene.path("export"),
        images: exported.images_dir.clone(),
        list: None,
        intrinsic: None,
    };
    let second = import_source(&src, &scene.path("loc2"), &ImportOptions::default()).unwrap();
    let a: Vec<Camera> = first.photos.iter().map(|p| p.camera).collect();
    let b: Vec<Camera> = second.photos.iter().map(|p| p.camera).collect();
    assert_same_cameras(&a, &b, 1e-9);
    assert_eq!(
        read_location_file(&loc).unwrap().photos,
        read_location_file(&scene.path("loc2")).unwrap().photos
    );
}

#[test]
fn bundler_round_trip_through_a_location() {
    let scene = Scene::new(3);
    let loc = scene.path("loc");
    let first = import_source(&scene.colmap_source(), &loc, &ImportOptions::default()).unwrap();
    let exported = export_bundler(&loc, &scene.path("bundle")).unwrap();
    let src = ImportSource {
        format: ImportFormat::Bundler,
        cameras: scene.path("bundle/bundle.out"),
        images: exported.images_dir.clone(),
        list: None, // list.txt beside bundle.out
        intrinsic: None,
    };
    let second = import_source(&src, &scene.path("loc2"), &ImportOptions::default()).unwrap();
    assert_eq!(second.format, ImportFormat::Bundler);
    let a: Vec<Camera> = first.photos.iter().map(|p| p.camera).collect();
    let b: Vec<Camera> = second.photos.iter().map(|p| p.camera).collect();
    assert_same_cameras(&a, &b, 1e-9);
    assert_eq!(second.photos[2].image, "images/sub/002.png");

    // Bundler list paths that do not match the folder layout fall back to the file name.
    std::fs::write(
        scene.path("bundle/list.txt"),
        "/elsewhere/000.png\n../x/001.png\n002.png\n",
    )
    .unwrap();
    let flat = scene.path("flat");
    for i in 0..3 {
        write_png(&flat.join(format!("{i:03}.png")), 64, 48);
    }
    let src = ImportSource { images: flat, ..src };
    let third = import_source(&src, &scene.path("loc3"), &ImportOptions::default()).unwrap();
    assert_eq!(third.photos[0].image, "images/000.png");
    assert_same_cameras(
        &a,
        &third.photos.iter().map(|p| p.camera).collect::<Vec<_>>(),
        1e-9,
    );

    // A camera Bundler did not register is skipped and reported.
    let bundle = std::fs::read_to_string(scene.path("bundle/bundle.out")).unwrap();
    let mut lines: Vec<String> = bundle.lines().map(String::from).collect();
    for l in &mut lines[2..7] {
        *l = "0 0 0".into();
    }
    std::fs::write(scene.path("bundle/bundle.out"), lines.join("\n") + "\n").unwrap();
    let fourth = import_source(&src, &scene.path("loc4"), &ImportOptions::default()).unwrap();
    assert_eq!(fourth.photos.len(), 2);
    assert_eq!(fourth.uncalibrated, vec!["/elsewhere/000.png".to_string()]);
    assert!(fourth.to_string().contains("1 uncalibrated cameras skipped"));
}

#[test]
fn open3d_import_pairs_frames_with_sorted_photos() {
    let root = tempfile::tempdir().unwrap();
    let cams = cameras(3);
    // Open3D's principal point is ours minus half a pixel.
    open3d::write_open3d_intrinsic(&root.path().join("intrinsic.json"), &intrinsics()).unwrap();
    let json = std::fs::read_to_string(root.path().join("intrinsic.json")).unwrap();
    assert!(json.contains("31.5") && json.contains("23.5"), "{json}");
    let poses: Vec<Rigid3> = cams.iter().map(|c| c.cam_from_world).collect();
    open3d::write_open3d_log(&root.path().join("key.log"), &poses).unwrap();
    // File names whose sorted order is not their creation order.
    for name in ["b.jpg.png", "a.png", "c.png"] {
        write_png(&root.path().join("img").join(name), 64, 48);
    }
    std::fs::write(root.path().join("img/notes.txt"), "not an image").unwrap();
    let src = ImportSource {
        format: ImportFormat::Open3d,
        cameras: root.path().join("key.log"),
        images: root.path().join("img"),
        list: None,
        intrinsic: Some(root.path().join("intrinsic.json")),
    };
    let out = root.path().join("loc");
    let source = read_source(&src).unwrap();
    let names: Vec<&str> = source.photos.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["a.png", "b.jpg.png", "c.png"]);
    let report = import_with_mesh(&src, source, &wall(), &out, &ImportOptions::default()).unwrap();
    let got: Vec<Camera> = report.photos.iter().map(|p| p.camera).collect();
    assert_same_cameras(&got, &cams, 1e-9);
    assert_eq!(read_location_file(&out).unwrap().units, "m");

    // Counts must agree; the intrinsic is required.
    write_png(&root.path().join("img/d.png"), 64, 48);
    let e = read_source(&src).unwrap_err().to_string();
    assert!(e.contains("3 frames") && e.contains("4 images"), "{e}");
    let e = read_source(&ImportSource {
        intrinsic: None,
        ..src.clone()
    })
    .unwrap_err()
    .to_string();
    assert!(e.contains("--intrinsic"), "{e}");
}

#[test]
fn bad_image_names_and_empty_sources() {
    let root = tempfile::tempdir().unwrap();
    let model = root.path().join("model");
    std::fs::create_dir_all(&model).unwrap();
    std::fs::write(model.join("cameras.txt"), "1 SIMPLE_PINHOLE 64 48 60 32 24\n").unwrap();
    std::fs::write(model.join("images.txt"), "1 1 0 0 0 0 0 0 1 ../../etc/passwd\n\n").unwrap();
    let src = ImportSource {
        format: ImportFormat::Colmap,
        cameras: model.clone(),
        images: root.path().to_path_buf(),
        list: None,
        intrinsic: None,
    };
    let e = read_source(&src).unwrap_err().to_string();
    assert!(
        e.contains("images.txt") && e.contains("not a plain relative path"),
        "{e}"
    );
    std::fs::write(model.join("images.txt"), "# nothing\n").unwrap();
    assert!(
        read_source(&src)
            .unwrap_err()
            .to_string()
            .contains("no calibrated camera")
    );
    // A photo that is not an image.
    std::fs::write(model.join("images.txt"), "1 1 0 0 0 0 0 0 1 x.png\n\n").unwrap();
    std::fs::write(root.path().join("x.png"), "text").unwrap();
    let e = read_source(&src).unwrap_err().to_string();
    assert!(
        e.contains("x.png") && e.contains("cannot read the image size"),
        "{e}"
    );
}

mod never_panic {
    use super::*;
    use proptest::prelude::*;

    /// Valid files of every format, to be mutated.
    fn samples(dir: &Path) -> Vec<PathBuf> {
        let photos: Vec<CalibratedPhoto> = cameras(2)
            .into_iter()
            .enumerate()
            .map(|(i, camera)| CalibratedPhoto {
                name: format!("{i}.png"),
                camera,
            })
            .collect();
        colmap::write_colmap_text(&dir.join("t"), &photos).unwrap();
        colmap::write_colmap_binary(&dir.join("b"), &photos).unwrap();
        bundler::write_bundler(&dir.join("bundle.out"), &dir.join("list.txt"), &photos).unwrap();
        let poses: Vec<Rigid3> = photos.iter().map(|p| p.camera.cam_from_world).collect();
        open3d::write_open3d_log(&dir.join("key.log"), &poses).unwrap();
        open3d::write_open3d_intrinsic(&dir.join("intrinsic.json"), &intrinsics()).unwrap();
        [
            "t/cameras.txt",
            "t/images.txt",
            "b/cameras.bin",
            "b/images.bin",
            "bundle.out",
            "key.log",
            "intrinsic.json",
        ]
        .iter()
        .map(|f| dir.join(f))
        .collect()
    }

    fn read_all(dir: &Path) {
        let _ = colmap::read_colmap_text(&dir.join("t"));
        let _ = colmap::read_colmap_binary(&dir.join("b"));
        let _ = bundler::read_bundler(&dir.join("bundle.out"), &dir.join("list.txt"));
        let _ = open3d::read_open3d_log(&dir.join("key.log"));
        let _ = open3d::read_open3d_intrinsic(&dir.join("intrinsic.json"));
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]
        #[test]
        fn mutated_files_give_errors_not_panics(
            which in 0usize..7,
            edits in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>(), 0u8..3), 1..6),
        ) {
            let dir = tempfile::tempdir().unwrap();
            let files = samples(dir.path());
            let path = &files[which];
            let mut bytes = std::fs::read(path).unwrap();
            for (at, byte, op) in edits {
                if bytes.is_empty() {
                    break;
                }
                let i = at.index(bytes.len());
                match op {
                    0 => bytes[i] = byte,        // overwrite
                    1 => bytes.truncate(i),      // truncate
                    _ => bytes.insert(i, byte),  // insert
                }
            }
            std::fs::write(path, &bytes).unwrap();
            read_all(dir.path());
        }
    }
}
