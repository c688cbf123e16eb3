//! The fountain's mesh rendered as z-depth through its RGB-D poses agrees
//! with the sensor's depth frames (real data from ../shared/data; skipped
//! with a notice when absent, a failure when absent under CI=true).

use std::path::{Path, PathBuf};

use gail::engine::geometry::{Camera, Intrinsics, Rigid3};
use gail::engine::mesh::{DepthKind, DepthMapOptions, RayCaster, render_depth};
use nalgebra::Matrix4;

fn shared_data(relative: &str) -> Option<PathBuf> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data")
        .join(relative);
    if path.exists() {
        return Some(path);
    }
    if std::env::var("CI").as_deref() == Ok("true") {
        panic!(
            "{} is missing, and CI=true requires the shared data",
            path.display()
        );
    }
    eprintln!("notice: {} is absent; skipping", path.display());
    None
}

/// The `index`-th world_from_cam of an Open3D trajectory log.
fn pose(log: &str, index: usize) -> Matrix4<f64> {
    let lines: Vec<&str> = log.lines().filter(|l| !l.trim().is_empty()).collect();
    let rows: Vec<f64> = lines[5 * index + 1..5 * index + 5]
        .iter()
        .flat_map(|l| l.split_whitespace().map(|w| w.parse::<f64>().unwrap()))
        .collect();
    Matrix4::from_row_slice(&rows)
}

#[test]
fn rendered_z_depth_matches_the_sensor() {
    let (Some(mesh), Some(log), Some(depth_dir)) = (
        shared_data("fountain/scene/fountain_uv_bin.ply"),
        shared_data("fountain/scene/key.log"),
        shared_data("fountain/depth"),
    ) else {
        return;
    };
    let mesh = gail::io::read_mesh(&mesh).unwrap();
    let caster = RayCaster::new(&mesh, &Default::default());
    let log = std::fs::read_to_string(log).unwrap();
    let mut frames: Vec<PathBuf> = std::fs::read_dir(depth_dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    frames.sort();
    // Open3D intrinsics: principal point at pixel centres, so +0.5 in ours.
    let k = Intrinsics {
        width: 640,
        height: 480,
        fx: 525.0,
        fy: 525.0,
        cx: 320.0,
        cy: 240.0,
        distortion: Default::default(),
    };
    for index in [0, 16, 32] {
        let cam_from_world = Rigid3::from_matrix4(&pose(&log, index)).inverse();
        let camera = Camera::new(k, cam_from_world);
        let map = render_depth(
            &caster,
            &camera,
            &DepthMapOptions::new(160, 120, DepthKind::ZDepth),
        );
        let sensor = image::open(&frames[index]).unwrap().into_luma16();
        let mut diffs = Vec::new();
        for y in 0..120 {
            for x in 0..160 {
                // Map pixel centre (x + 0.5) * 4 is the corner between sensor pixels 4x+1 and 4x+2.
                let mm = sensor.get_pixel(4 * x + 2, 4 * y + 2).0[0];
                let d = map.get(x, y);
                if mm > 0 && d.is_finite() {
                    diffs.push((d - mm as f64 / 1000.0).abs());
                }
            }
        }
        diffs.sort_by(f64::total_cmp);
        assert!(
            diffs.len() > 4000,
            "frame {index}: only {} pixels to compare",
            diffs.len()
        );
        let median = diffs[diffs.len() / 2];
        eprintln!(
            "frame {index}: median |rendered − sensor| {median:.4} m over {} px",
            diffs.len()
        );
        assert!(
            median < 0.05,
            "frame {index}: median |rendered − sensor| = {median:.4} m"
        );
    }
}
