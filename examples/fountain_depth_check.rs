//! Whose camera is off on fountain: ours or the ground truth's? The fountain
//! poses are RGB-D registrations, so each photo has a sensor depth map
//! (16-bit mm, registered to the colour camera). A camera that sees the mesh
//! where the photo was taken renders a mesh z-depth equal to the sensor's.
//!
//! For every photo (or those named), localized leave-one-out as `gail eval`
//! does, this prints the median signed and absolute difference between the
//! mesh z-depth and the sensor depth, through the ground-truth camera and
//! through our calibrated camera, and fits a third camera to the sensor depth
//! alone (pose only, the location's intrinsics; Gauss–Newton on the
//! projective depth residual, robust weights, started from the truth): the
//! distance of the truth and of ours to that depth-fitted camera says which
//! one the sensor supports.
//!
//! Usage (after `gail import` and `gail index` of fountain):
//!
//!     cargo run --profile iter --example fountain_depth_check -- \
//!         LOCATION_DIR SENSOR_DEPTH_DIR [--known-intrinsics] [--mesh-points|--triangulated] [--sfm-focal-gap=G|off] [--seed=N] [INDEX…]
//!
//! `--mesh-points` / `--triangulated`: the correspondences' points are mesh
//! lifts (the default) / triangulated support tracks; `--sfm-focal-gap=G|off`
//! sets `CalibrationOptions::reconstruction_focal_gap`; `--min-angle=DEG`
//! the tracks' smallest triangulation angle; `--seed=N` the pipeline's seed.

use std::path::{Path, PathBuf};

use anyhow::Context;
use gail::engine::deadline::{NoDeadline, Stopwatch};
use gail::engine::geometry::{Camera, Rigid3};
use gail::engine::mesh::RayCaster;
use gail::engine::pipeline::{Env, PipelineOptions, Scope, SupportRef, localize};
use gail::io::clock::WallStopwatch;
use gail::io::image::{PhotoOptions, load_photo};
use gail::io::location::Location;
use nalgebra::{Point2, UnitQuaternion, Vector3};

/// A sensor depth map in metres (`None`: no data).
struct SensorDepth {
    width: u32,
    height: u32,
    metres: Vec<Option<f64>>,
}

fn read_depth(path: &Path) -> anyhow::Result<SensorDepth> {
    let img = image::open(path)
        .with_context(|| format!("reading {}", path.display()))?
        .to_luma16();
    let (width, height) = img.dimensions();
    let metres = img
        .pixels()
        .map(|p| (p.0[0] > 0).then(|| p.0[0] as f64 / 1000.0))
        .collect();
    Ok(SensorDepth {
        width,
        height,
        metres,
    })
}

/// Mesh z-depth through `camera` at pixel centres `pixels` (`None`: no hit).
fn mesh_depths(caster: &RayCaster, camera: &Camera, pixels: &[Point2<f64>]) -> Vec<Option<f64>> {
    pixels
        .iter()
        .map(|u| {
            let ray = camera.ray_in_world(u)?;
            let hit = caster.closest_hit(&ray, f64::INFINITY)?;
            Some(camera.depth_of(&hit.point_in_world))
        })
        .collect()
}

fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Median signed and absolute (mesh − sensor) depth over the pixels where
/// both exist, and the share of sensor pixels where the mesh is missing.
fn agreement(caster: &RayCaster, camera: &Camera, pixels: &[Point2<f64>], sensor: &[f64]) -> (f64, f64) {
    let depths = mesh_depths(caster, camera, pixels);
    let mut signed: Vec<f64> = depths
        .iter()
        .zip(sensor)
        .filter_map(|(m, s)| m.map(|m| m - s))
        .collect();
    let mut abs: Vec<f64> = signed.iter().map(|d| d.abs()).collect();
    (median(&mut signed), median(&mut abs))
}

/// `camera` moved by a small rotation `w` (axis-angle, camera frame) and
/// translation `t` (camera frame): `cam_from_world' = (exp(w), t) ∘ cam_from_world`.
fn perturbed(camera: &Camera, d: &[f64; 6]) -> Camera {
    let dr = UnitQuaternion::from_scaled_axis(Vector3::new(d[0], d[1], d[2]));
    let delta = Rigid3::new(dr, Vector3::new(d[3], d[4], d[5]));
    let p = &camera.cam_from_world;
    let pose = Rigid3::new(
        delta.rotation * p.rotation,
        delta.rotation * p.translation + delta.translation,
    );
    Camera::new(camera.intrinsics, pose)
}

/// The pose whose mesh z-depth best matches the sensor's (robust
/// Gauss–Newton, numeric Jacobian), started from `start`.
fn fit_to_depth(caster: &RayCaster, start: &Camera, pixels: &[Point2<f64>], sensor: &[f64]) -> Camera {
    let residuals = |c: &Camera| -> Vec<Option<f64>> {
        mesh_depths(caster, c, pixels)
            .iter()
            .zip(sensor)
            .map(|(m, s)| m.map(|m| m - s))
            .collect()
    };
    let mut cam = *start;
    for _ in 0..25 {
        let r0 = residuals(&cam);
        // Robust scale from the current residuals: 2.5 × their MAD-ish median.
        let mut abs: Vec<f64> = r0.iter().flatten().map(|r| r.abs()).collect();
        let scale = (1.5 * median(&mut abs)).max(0.005);
        let h = 1e-4;
        let cols: Vec<Vec<Option<f64>>> = (0..6)
            .map(|k| {
                let mut d = [0.0; 6];
                d[k] = h;
                residuals(&perturbed(&cam, &d))
            })
            .collect();
        let mut jtj = nalgebra::Matrix6::<f64>::zeros();
        let mut jtr = nalgebra::Vector6::<f64>::zeros();
        for i in 0..pixels.len() {
            let Some(r) = r0[i] else { continue };
            if r.abs() > 4.0 * scale {
                continue;
            }
            let mut j = nalgebra::Vector6::zeros();
            let mut ok = true;
            for k in 0..6 {
                match cols[k][i] {
                    // A residual that jumps across a depth edge is no derivative.
                    Some(rk) if (rk - r).abs() < 0.01 => j[k] = (rk - r) / h,
                    _ => ok = false,
                }
            }
            if !ok {
                continue;
            }
            let w = if r.abs() < scale { 1.0 } else { scale / r.abs() };
            jtj += w * j * j.transpose();
            jtr += w * j * r;
        }
        jtj += nalgebra::Matrix6::identity() * 1e-6 * jtj.trace().max(1e-12);
        let Some(step) = jtj.cholesky().map(|c| c.solve(&(-jtr))) else {
            break;
        };
        cam = perturbed(&cam, &[step[0], step[1], step[2], step[3], step[4], step[5]]);
        if step.norm() < 1e-6 {
            break;
        }
    }
    cam
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let known = args.iter().any(|a| a == "--known-intrinsics");
    let rest: Vec<&String> = args.iter().filter(|a| !a.starts_with("--")).collect();
    anyhow::ensure!(
        rest.len() >= 2,
        "usage: fountain_depth_check LOCATION_DIR SENSOR_DEPTH_DIR [--known-intrinsics] [--mesh-points|--triangulated] [--sfm-focal-gap=G|off] [--min-angle=DEG] [--seed=N] [INDEX…]"
    );
    let dir = PathBuf::from(rest[0]);
    let depth_dir = PathBuf::from(rest[1]);
    let only: Vec<usize> = rest[2..].iter().filter_map(|s| s.parse().ok()).collect();

    let location = Location::open(&dir)?;
    let sites = gail::cli::localize::open_sites(std::slice::from_ref(&dir))?;
    let site = sites.find(location.name()).context("site not loaded")?;
    let caster = &sites.sites[site].caster;
    let cameras = location.cameras();
    // The i-th photo (sorted by name) pairs with the i-th depth frame.
    let mut depth_files: Vec<PathBuf> = std::fs::read_dir(&depth_dir)?
        .map(|e| e.map(|e| e.path()))
        .collect::<Result<_, _>>()?;
    depth_files.sort();
    let mut names: Vec<(String, usize)> = location
        .meta
        .photos
        .iter()
        .enumerate()
        .map(|(i, p)| (p.image.clone(), i))
        .collect();
    names.sort();
    anyhow::ensure!(names.len() == depth_files.len(), "photo and depth counts differ");
    let mut options = PipelineOptions::default();
    if let Some(g) = args.iter().find_map(|a| a.strip_prefix("--sfm-focal-gap=")) {
        options.calibration.reconstruction_focal_gap = if g == "off" { None } else { Some(g.parse()?) };
    }
    if let Some(a) = args.iter().find_map(|a| a.strip_prefix("--min-angle=")) {
        options.calibration.points.min_angle_deg = a.parse()?;
    }
    let seed: u64 = match args.iter().find_map(|a| a.strip_prefix("--seed=")) {
        Some(s) => s.parse()?,
        None => 1,
    };
    if args.iter().any(|a| a == "--mesh-points") {
        options.calibration.points.source = gail::engine::calibrate::PointSource::Mesh;
    }
    if args.iter().any(|a| a == "--triangulated") {
        options.calibration.points.source = gail::engine::calibrate::PointSource::Triangulated;
    }

    println!(
        "| # | photo | status | dist (m) | pos err (m) | focal err % | truth: signed / |med| (cm) | ours: signed / |med| (cm) | depth-fit: signed / |med| (cm) | truth→fit (cm) | ours→fit (cm) | SfM focal err % | mapped SfM pos err (m) | replaced free focal err % |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |");
    for (sorted, (name, i)) in names.iter().enumerate() {
        if !only.is_empty() && !only.contains(&sorted) {
            continue;
        }
        let truth = cameras[*i];
        let sensor = read_depth(&depth_files[sorted])?;
        anyhow::ensure!(
            sensor.width == truth.intrinsics.width && sensor.height == truth.intrinsics.height,
            "depth and camera sizes differ"
        );
        // Every 4th pixel with sensor data.
        let (mut pixels, mut values) = (Vec::new(), Vec::new());
        for y in (0..sensor.height).step_by(4) {
            for x in (0..sensor.width).step_by(4) {
                if let Some(d) = sensor.metres[(y * sensor.width + x) as usize] {
                    pixels.push(Point2::new(x as f64 + 0.5, y as f64 + 0.5));
                    values.push(d);
                }
            }
        }
        let (t_signed, t_abs) = agreement(caster, &truth, &pixels, &values);
        let fit = fit_to_depth(caster, &truth, &pixels, &values);
        let (f_signed, f_abs) = agreement(caster, &fit, &pixels, &values);

        let photo = load_photo(&location.photo_path(*i), &PhotoOptions::default())?;
        let support = sites.sites[site]
            .support
            .find(name)
            .map(|photo| SupportRef { site, photo });
        let exclude: Vec<_> = support.and_then(|s| sites.photo_id(s)).into_iter().collect();
        let intrinsics = known.then(|| truth.intrinsics.scaled(photo.scale));
        let query = photo.as_query(None, intrinsics);
        let stopwatch = WallStopwatch::start();
        let env = Env {
            deadline: &NoDeadline,
            stopwatch: &stopwatch,
            progress: &|_| {},
        };
        let scope = Scope { site: None, exclude };
        let loc =
            localize(&query, &sites, &scope, &options, seed, &env).map_err(|e| anyhow::anyhow!("{e}"))?;
        let _ = stopwatch.elapsed_ms();
        let status = format!("{:?}", loc.result.status).to_lowercase();
        // As `gail eval`: the distance to the mesh along the optical axis.
        let k = &truth.intrinsics;
        let dist = truth
            .ray_in_world(&Point2::new(k.cx, k.cy))
            .and_then(|r| caster.closest_hit(&r, f64::INFINITY))
            .map_or(f64::NAN, |h| h.distance);
        let ours = loc.trace.calibrated.map(|c| c.scaled(1.0 / photo.scale));
        let cols = match ours {
            Some(c) => {
                let e = c.error_to(&truth);
                let (o_signed, o_abs) = agreement(caster, &c, &pixels, &values);
                format!(
                    "{:.4} | {:.1} | {:+.2} / {:.2} | {:+.2} / {:.2} | {:+.2} / {:.2} | {:.2} | {:.2}",
                    e.position,
                    100.0 * e.focal_rel,
                    100.0 * t_signed,
                    100.0 * t_abs,
                    100.0 * o_signed,
                    100.0 * o_abs,
                    100.0 * f_signed,
                    100.0 * f_abs,
                    100.0 * (truth.position() - fit.position()).norm(),
                    100.0 * (c.position() - fit.position()).norm(),
                )
            }
            None => format!(
                "– | – | {:+.2} / {:.2} | – | {:+.2} / {:.2} | {:.2} | –",
                100.0 * t_signed,
                100.0 * t_abs,
                100.0 * f_signed,
                100.0 * f_abs,
                100.0 * (truth.position() - fit.position()).norm()
            ),
        };
        let sfm_focal = loc.trace.query_in_gamma.map_or("–".into(), |c| {
            format!(
                "{:.1}",
                100.0 * (c.intrinsics.fx / (truth.intrinsics.fx * photo.scale) - 1.0).abs()
            )
        });
        let mapped = loc.trace.validation.as_ref().map_or("–".into(), |v| {
            format!(
                "{:.4}",
                v.mapped_query.scaled(1.0 / photo.scale).error_to(&truth).position
            )
        });
        let replaced = loc
            .trace
            .calibration
            .as_ref()
            .and_then(|c| c.replaced_focal)
            .map_or("–".into(), |f| {
                format!(
                    "{:.1}",
                    100.0 * (f / (truth.intrinsics.fx * photo.scale) - 1.0).abs()
                )
            });
        println!(
            "| {sorted} | {name} | {status} | {dist:.2} | {cols} | {sfm_focal} | {mapped} | {replaced} |"
        );
    }
    Ok(())
}
