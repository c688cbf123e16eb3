//! Our side of `bench/pose`: generates the benchmark problems (written to
//! `OUT/problems.jsonl` for the peers), runs our robust estimators on them
//! (`OUT/ours.jsonl`) and times the minimal solvers alone
//! (`OUT/ours_minimal.json`). Single thread. Usage: `bench_pose [OUT]`.

use std::io::Write;
use std::time::Instant;

use gail::engine::deadline::NoDeadline;
use gail::engine::estimators::{
    AbsolutePoseOptions, estimate_absolute_pose, estimate_absolute_pose_unknown_focal,
};
use gail::engine::geometry::{Camera, Intrinsics};
use gail::engine::ransac::RansacOptions;
use gail::engine::solvers::{dlt, p3p, p4pf, tsai_linear};
use nalgebra::{Point2, Point3, Vector2, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

const WIDTH: u32 = 1600;
const HEIGHT: u32 = 1200;
/// Problems per configuration: more for the cheap small ones, where the
/// medians are noisier.
fn problems_per_config(n: usize) -> usize {
    if n <= 100 { 60 } else { 20 }
}

/// The RANSAC settings both sides use (the peers are given the same).
pub const MAX_ERROR_PX: f64 = 4.0;
pub const CONFIDENCE: f64 = 0.9999;
pub const MIN_ITERATIONS: usize = 100;
pub const MAX_ITERATIONS: usize = 10_000;

#[derive(Serialize)]
struct Problem {
    id: usize,
    known_focal: bool,
    n: usize,
    outlier_ratio: f64,
    width: u32,
    height: u32,
    focal: f64,
    /// `cam_from_world`, rotation row-major.
    rotation: [f64; 9],
    translation: [f64; 3],
    points2d: Vec<[f64; 2]>,
    points3d: Vec<[f64; 3]>,
    settings: Settings,
}

#[derive(Serialize, Clone, Copy)]
struct Settings {
    max_error_px: f64,
    confidence: f64,
    min_iterations: usize,
    max_iterations: usize,
}

#[derive(Serialize)]
struct Result {
    id: usize,
    ok: bool,
    rotation: [f64; 9],
    translation: [f64; 3],
    focal: f64,
    seconds: f64,
    cpu_seconds: f64,
    iterations: usize,
    inliers: usize,
}

/// CPU time of the calling thread, in seconds: the machine is shared, so
/// wall-clock times include waiting for a core.
fn cpu_seconds() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes into the timespec we pass.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    // Box–Muller.
    let u1: f64 = rng.random_range(f64::EPSILON..1.0);
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

fn make_problem(
    id: usize,
    known_focal: bool,
    n: usize,
    outlier_ratio: f64,
    rng: &mut ChaCha8Rng,
) -> (Problem, Camera) {
    let focal = rng.random_range(0.6..2.0) * WIDTH as f64;
    let k = Intrinsics::centred(WIDTH, HEIGHT, focal);
    let angle = rng.random_range(0.0..std::f64::consts::TAU);
    let eye = Point3::new(
        30.0 * angle.cos(),
        30.0 * angle.sin(),
        rng.random_range(1.0..10.0),
    );
    let target = Point3::new(
        rng.random_range(-3.0..3.0),
        rng.random_range(-3.0..3.0),
        rng.random_range(0.0..4.0),
    );
    let cam = Camera::look_at(k, eye, target, Vector3::z());
    let mut points2d = Vec::with_capacity(n);
    let mut points3d = Vec::with_capacity(n);
    for _ in 0..n {
        let u = Point2::new(
            rng.random_range(0.0..WIDTH as f64),
            rng.random_range(0.0..HEIGHT as f64),
        );
        let p = cam.unproject(&u, rng.random_range(15.0..45.0)).expect("pinhole");
        let obs = if rng.random::<f64>() < outlier_ratio {
            Point2::new(
                rng.random_range(0.0..WIDTH as f64),
                rng.random_range(0.0..HEIGHT as f64),
            )
        } else {
            u + Vector2::new(gaussian(rng), gaussian(rng))
        };
        points2d.push([obs.x, obs.y]);
        points3d.push([p.x, p.y, p.z]);
    }
    let r = cam.cam_from_world.rotation_matrix();
    let problem = Problem {
        id,
        known_focal,
        n,
        outlier_ratio,
        width: WIDTH,
        height: HEIGHT,
        focal,
        rotation: std::array::from_fn(|i| r[(i / 3, i % 3)]),
        translation: cam.cam_from_world.translation.into(),
        points2d,
        points3d,
        settings: Settings {
            max_error_px: MAX_ERROR_PX,
            confidence: CONFIDENCE,
            min_iterations: MIN_ITERATIONS,
            max_iterations: MAX_ITERATIONS,
        },
    };
    (problem, cam)
}

fn run_ours(p: &Problem, cam: &Camera) -> Result {
    let px: Vec<Point2<f64>> = p.points2d.iter().map(|a| Point2::new(a[0], a[1])).collect();
    let pts: Vec<Point3<f64>> = p.points3d.iter().map(|a| Point3::new(a[0], a[1], a[2])).collect();
    let opts = AbsolutePoseOptions {
        ransac: RansacOptions {
            max_error: MAX_ERROR_PX,
            confidence: CONFIDENCE,
            min_iterations: MIN_ITERATIONS,
            max_iterations: MAX_ITERATIONS,
            ..RansacOptions::default()
        },
        ..AbsolutePoseOptions::default()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(1000 + p.id as u64);
    let start = Instant::now();
    let cpu_start = cpu_seconds();
    let r = if p.known_focal {
        estimate_absolute_pose(&px, &pts, &cam.intrinsics, &opts, &mut rng, &NoDeadline)
    } else {
        estimate_absolute_pose_unknown_focal(&px, &pts, p.width, p.height, &opts, &mut rng, &NoDeadline)
    };
    let cpu = cpu_seconds() - cpu_start;
    let seconds = start.elapsed().as_secs_f64();
    match r {
        Ok(r) => {
            let rot = r.camera.cam_from_world.rotation_matrix();
            Result {
                id: p.id,
                ok: true,
                rotation: std::array::from_fn(|i| rot[(i / 3, i % 3)]),
                translation: r.camera.cam_from_world.translation.into(),
                focal: r.camera.intrinsics.fx,
                seconds,
                cpu_seconds: cpu,
                iterations: r.ransac_iterations,
                inliers: r.inliers.len(),
            }
        }
        Err(_) => Result {
            id: p.id,
            ok: false,
            rotation: [0.0; 9],
            translation: [0.0; 3],
            focal: 0.0,
            seconds,
            cpu_seconds: cpu,
            iterations: 0,
            inliers: 0,
        },
    }
}

/// Mean CPU microseconds per call of the minimal solvers on random instances.
fn time_minimal() -> serde_json::Value {
    let mut rng = ChaCha8Rng::seed_from_u64(77);
    let k = Intrinsics::centred(WIDTH, HEIGHT, 1500.0);
    let cam = Camera::look_at(k, Point3::new(20.0, 5.0, 3.0), Point3::origin(), Vector3::z());
    let m = 2000;
    let mut px = Vec::new();
    let mut pts = Vec::new();
    for _ in 0..m * 4 {
        let u = Point2::new(
            rng.random_range(0.0..WIDTH as f64),
            rng.random_range(0.0..HEIGHT as f64),
        );
        pts.push(cam.unproject(&u, rng.random_range(10.0..40.0)).unwrap());
        px.push(u + Vector2::new(gaussian(&mut rng) * 0.5, gaussian(&mut rng) * 0.5));
    }
    let bearings: Vec<Vector3<f64>> = px
        .iter()
        .map(|u| k.ray_dir_in_cam(u).unwrap().into_inner())
        .collect();
    let centred: Vec<Vector2<f64>> = px.iter().map(|u| u.coords - Vector2::new(800.0, 600.0)).collect();
    let reps = 20;
    let mut out = Vec::with_capacity(8);
    let start = cpu_seconds();
    let mut count = 0usize;
    for _ in 0..reps {
        for i in 0..m {
            let j = 3 * i;
            out.clear();
            count += p3p(
                &[bearings[j], bearings[j + 1], bearings[j + 2]],
                &[pts[j], pts[j + 1], pts[j + 2]],
                &mut out,
            );
        }
    }
    let p3p_us = (cpu_seconds() - start) * 1e6 / (reps * m) as f64;
    let p3p_sols = count as f64 / (reps * m) as f64;
    let mut out = Vec::with_capacity(8);
    let start = cpu_seconds();
    let mut count = 0usize;
    for _ in 0..reps / 4 {
        for i in 0..m {
            let j = 4 * i;
            out.clear();
            count += p4pf(
                &[centred[j], centred[j + 1], centred[j + 2], centred[j + 3]],
                &[pts[j], pts[j + 1], pts[j + 2], pts[j + 3]],
                &mut out,
            );
        }
    }
    let p4pf_us = (cpu_seconds() - start) * 1e6 / ((reps / 4) * m) as f64;
    let p4pf_sols = count as f64 / ((reps / 4) * m) as f64;
    let start = cpu_seconds();
    let dlt_reps = 2000;
    for i in 0..dlt_reps {
        let j = (i * 7) % (m * 4 - 100);
        std::hint::black_box(dlt(&px[j..j + 100], &pts[j..j + 100]).ok());
    }
    let dlt_us = (cpu_seconds() - start) * 1e6 / dlt_reps as f64;
    let start = cpu_seconds();
    for i in 0..dlt_reps {
        let j = (i * 7) % (m * 4 - 20);
        std::hint::black_box(tsai_linear(&centred[j..j + 20], &pts[j..j + 20]).ok());
    }
    let tsai_us = (cpu_seconds() - start) * 1e6 / dlt_reps as f64;
    serde_json::json!({
        "p3p_us": p3p_us, "p3p_solutions": p3p_sols,
        "p4pf_us": p4pf_us, "p4pf_solutions": p4pf_sols,
        "dlt100_us": dlt_us, "tsai_linear20_us": tsai_us,
    })
}

fn main() -> anyhow::Result<()> {
    let out_dir = std::env::args().nth(1).unwrap_or_else(|| "bench/out".into());
    if out_dir == "--profile" {
        // One configuration run repeatedly, for a profiler.
        let known = std::env::args().nth(2).as_deref() == Some("known");
        let n: usize = std::env::args()
            .nth(3)
            .and_then(|v| v.parse().ok())
            .unwrap_or(2000);
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut total = 0.0;
        for id in 0..10 {
            let (p, cam) = make_problem(id, known, n, 0.8, &mut rng);
            let r = run_ours(&p, &cam);
            total += r.cpu_seconds;
            println!(
                "{} iterations {} cpu {:.2} ms",
                id,
                r.iterations,
                r.cpu_seconds * 1e3
            );
        }
        println!("total {:.1} ms", total * 1e3);
        return Ok(());
    }
    if out_dir == "--minimal" {
        println!("{}", time_minimal());
        return Ok(());
    }
    std::fs::create_dir_all(&out_dir)?;
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    let mut problems = std::io::BufWriter::new(std::fs::File::create(format!("{out_dir}/problems.jsonl"))?);
    let mut ours = std::io::BufWriter::new(std::fs::File::create(format!("{out_dir}/ours.jsonl"))?);
    let mut id = 0;
    for known_focal in [true, false] {
        for n in [100, 2000] {
            for outlier_ratio in [0.0, 0.5, 0.8] {
                for _ in 0..problems_per_config(n) {
                    let (p, cam) = make_problem(id, known_focal, n, outlier_ratio, &mut rng);
                    let r = run_ours(&p, &cam);
                    serde_json::to_writer(&mut problems, &p)?;
                    writeln!(problems)?;
                    serde_json::to_writer(&mut ours, &r)?;
                    writeln!(ours)?;
                    id += 1;
                }
            }
        }
    }
    problems.flush()?;
    ours.flush()?;
    let minimal = time_minimal();
    std::fs::write(
        format!("{out_dir}/ours_minimal.json"),
        serde_json::to_string_pretty(&minimal)?,
    )?;
    eprintln!("bench_pose: {id} problems, minimal solvers {minimal}");
    Ok(())
}
