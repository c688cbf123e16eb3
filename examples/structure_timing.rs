//! Timings of the relative-pose and structure code: the five-point solver,
//! five-point LO-RANSAC, and a bundle adjustment of 16 cameras × 3000 points.
//!
//!     cargo run --release --example structure_timing
//!
//! Prints wall time and this thread's CPU time (Linux `schedstat`), since the
//! machine it runs on is often shared.

use std::time::Instant;

use gail::engine::deadline::NoDeadline;
use gail::engine::estimators::relative_pose::{RelativePoseOptions, estimate_relative_pose};
use gail::engine::geometry::{Camera, Intrinsics, Rigid3};
use gail::engine::optim::bundle::{
    BundleCamera, BundleObservation, BundleOptions, ReducedSolver, bundle_adjust,
};
use gail::engine::ransac::RansacOptions;
use gail::engine::solvers::five_point::five_point_into;
use nalgebra::{Point2, Point3, UnitQuaternion, Vector2, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// CPU time of this thread in seconds (0 where `/proc` is unavailable).
fn cpu_seconds() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(0.0, |ns| ns * 1e-9)
}

/// Wall and CPU seconds of `f`.
fn timed<T>(f: impl FnOnce() -> T) -> (T, f64, f64) {
    let cpu = cpu_seconds();
    let start = Instant::now();
    let out = f();
    (out, start.elapsed().as_secs_f64(), cpu_seconds() - cpu)
}

fn gaussian(rng: &mut impl Rng) -> f64 {
    let u: f64 = rng.random_range(1e-300..1.0);
    let v: f64 = rng.random();
    (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
}

fn random_pose(rng: &mut impl Rng) -> Rigid3 {
    let axis = Vector3::new(gaussian(rng), gaussian(rng), gaussian(rng)).normalize();
    let rotation = UnitQuaternion::from_scaled_axis(axis * rng.random_range(0.0..0.4));
    let centre =
        Vector3::new(gaussian(rng), gaussian(rng), gaussian(rng)).normalize() * rng.random_range(0.3..1.0);
    Rigid3::new(rotation, -(rotation * centre))
}

/// `n` correspondences (normalised coordinates) of random points in front of both cameras.
fn correspondences(rng: &mut impl Rng, pose: &Rigid3, n: usize) -> (Vec<Vector3<f64>>, Vec<Vector3<f64>>) {
    let (mut a, mut b) = (Vec::new(), Vec::new());
    while a.len() < n {
        let z = rng.random_range(2.0..8.0);
        let p = Point3::new(
            rng.random_range(-0.6..0.6) * z,
            rng.random_range(-0.5..0.5) * z,
            z,
        );
        let q = pose.transform_point(&p);
        if q.z > 0.5 {
            a.push(p.coords / p.z);
            b.push(q.coords / q.z);
        }
    }
    (a, b)
}

fn main() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);

    // Five-point solver alone.
    let problems: Vec<_> = (0..20_000)
        .map(|_| {
            let pose = random_pose(&mut rng);
            correspondences(&mut rng, &pose, 5)
        })
        .collect();
    let mut out = Vec::with_capacity(10);
    let (solutions, wall, cpu) = timed(|| {
        let mut solutions = 0;
        for (a, b) in &problems {
            out.clear();
            solutions += five_point_into(a, b, &mut out);
        }
        solutions
    });
    let per = problems.len() as f64 / 1e6;
    println!(
        "five-point: {:.2} µs per solve wall, {:.2} µs CPU ({} problems, {:.2} solutions on average)",
        wall / per,
        cpu / per,
        problems.len(),
        solutions as f64 / problems.len() as f64
    );

    // Five-point LO-RANSAC with refinement.
    let f = 1000.0;
    for (n, outliers) in [(500usize, 0.5f64), (2000, 0.5), (500, 0.8)] {
        let pose = random_pose(&mut rng);
        let (a, b) = correspondences(&mut rng, &pose, n);
        let mut x1: Vec<Vector2<f64>> = a
            .iter()
            .map(|v| v.xy() + Vector2::new(gaussian(&mut rng), gaussian(&mut rng)) / f)
            .collect();
        let mut x2: Vec<Vector2<f64>> = b
            .iter()
            .map(|v| v.xy() + Vector2::new(gaussian(&mut rng), gaussian(&mut rng)) / f)
            .collect();
        for k in 0..(n as f64 * outliers) as usize {
            x1[k] = Vector2::new(rng.random_range(-0.6..0.6), rng.random_range(-0.5..0.5));
            x2[k] = Vector2::new(rng.random_range(-0.6..0.6), rng.random_range(-0.5..0.5));
        }
        let options = RelativePoseOptions {
            ransac: RansacOptions {
                max_error: 2.0,
                max_iterations: 100_000,
                confidence: 0.999,
                ..Default::default()
            },
            ..Default::default()
        };
        let runs = 5;
        let (last, wall, cpu) = timed(|| {
            let mut last = None;
            for seed in 0..runs {
                last = Some(
                    estimate_relative_pose(
                        &x1,
                        &x2,
                        f,
                        &options,
                        &mut ChaCha8Rng::seed_from_u64(seed),
                        &NoDeadline,
                    )
                    .unwrap(),
                );
            }
            last
        });
        let rel = last.unwrap();
        println!(
            "relative pose LO-RANSAC: {n} matches, {:.0} % outliers: {:.1} ms wall, {:.1} ms CPU, {} iterations, {} inliers, rotation error {:.3}°",
            outliers * 100.0,
            wall * 1e3 / runs as f64,
            cpu * 1e3 / runs as f64,
            rel.ransac_iterations,
            rel.inliers.len(),
            rel.cam2_from_cam1.rotation.angle_to(&pose.rotation).to_degrees()
        );
    }

    // Bundle adjustment: 16 cameras × 3000 points, 0.5 px noise, perturbed start.
    let k = Intrinsics::centred(1600, 1200, 1400.0);
    let n_cams = 16;
    let cameras: Vec<Camera> = (0..n_cams)
        .map(|i| {
            let a = -1.2 + 2.4 * i as f64 / (n_cams - 1) as f64;
            let eye = Point3::new(20.0 * a.sin(), -20.0 * a.cos(), 1.0 + 0.5 * (i % 4) as f64);
            Camera::look_at(k, eye, Point3::new(0.0, 0.0, 0.5), Vector3::z())
        })
        .collect();
    let points: Vec<Point3<f64>> = (0..3000)
        .map(|_| {
            Point3::new(
                rng.random_range(-5.0..5.0),
                rng.random_range(-5.0..5.0),
                rng.random_range(-1.0..3.0),
            )
        })
        .collect();
    // Every point in every camera (dense reduced system), and a typical SfM
    // visibility: each point in a window of 5 consecutive cameras.
    let mut all = Vec::new();
    let mut windowed = Vec::new();
    for (p, x) in points.iter().enumerate() {
        let first = p % (n_cams - 4);
        for (c, cam) in cameras.iter().enumerate() {
            if let Some(px) = cam.project(x).filter(|px| cam.intrinsics.contains(px)) {
                let o = BundleObservation {
                    camera: c,
                    point: p,
                    pixel: Point2::new(px.x + 0.5 * gaussian(&mut rng), px.y + 0.5 * gaussian(&mut rng)),
                };
                all.push(o);
                if c >= first && c < first + 5 {
                    windowed.push(o);
                }
            }
        }
    }
    for (observations, solver) in [
        (&all, ReducedSolver::DenseCholesky),
        (&all, ReducedSolver::ConjugateGradient),
        (&windowed, ReducedSolver::DenseCholesky),
    ] {
        let mut prng = ChaCha8Rng::seed_from_u64(2);
        let mut bc: Vec<BundleCamera> = cameras
            .iter()
            .map(|c| {
                let mut c = *c;
                let axis =
                    Vector3::new(gaussian(&mut prng), gaussian(&mut prng), gaussian(&mut prng)).normalize();
                c.cam_from_world.rotation =
                    UnitQuaternion::from_scaled_axis(axis * 0.01) * c.cam_from_world.rotation;
                c.cam_from_world.translation +=
                    Vector3::new(gaussian(&mut prng), gaussian(&mut prng), gaussian(&mut prng)) * 0.1;
                c.intrinsics.fx *= 1.02;
                c.intrinsics.fy *= 1.02;
                BundleCamera {
                    refine_focal: true,
                    refine_k1: true,
                    ..BundleCamera::free(c)
                }
            })
            .collect();
        let mut pts: Vec<Point3<f64>> = points
            .iter()
            .map(|p| p + Vector3::new(gaussian(&mut prng), gaussian(&mut prng), gaussian(&mut prng)) * 0.05)
            .collect();
        let (rep, wall, cpu) = timed(|| {
            bundle_adjust(
                &mut bc,
                &mut pts,
                observations,
                &BundleOptions {
                    solver,
                    ..Default::default()
                },
                &NoDeadline,
            )
            .unwrap()
        });
        println!(
            "bundle adjustment ({solver:?}): {n_cams} cameras (pose+focal+k1), {} points, {} observations: {:.1} ms wall, {:.1} ms CPU, {} iterations ({:.1} ms CPU each), rms {:.2} → {:.3} px, {:?}",
            pts.len(),
            observations.len(),
            wall * 1e3,
            cpu * 1e3,
            rep.iterations,
            cpu * 1e3 / rep.iterations.max(1) as f64,
            rep.initial_rms_px,
            rep.final_rms_px,
            rep.termination
        );
    }
}
