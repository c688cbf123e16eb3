//! Helper of `bench/rays`: generates the test meshes and rays, and times our
//! ray casting, depth maps, PLY loading and BVH building. The Embree side is
//! `bench/rays_embree.py`; the script `bench/rays` runs both on the same files.
//!
//! Subcommands (all output on stdout as one JSON object per line):
//! - `gen DIR` — `DIR/terrain_1M.ply`, `DIR/terrain_4M.ply` (binary PLY, float
//!   vertices) and `DIR/rays.bin` (primary rays of four cameras, in 8×8 tiles:
//!   u32 count, then per ray origin xyz and direction xyz as f32 LE).
//! - `cast MESH RAYS REPEAT DISTS THREADS…` — best time to cast all rays with
//!   each thread count; writes hit distances (f32, +inf for misses) to DISTS.
//! - `misc MESH` — PLY load, BVH build, 160×120 depth map on one core.

use std::time::Instant;

use gail::engine::geometry::{Camera, Intrinsics, Ray};
use gail::engine::mesh::raycast::BuildQuality;
use gail::engine::mesh::{DepthKind, DepthMapOptions, Mesh, RayCaster, RayCasterOptions, render_depth};
use gail::io::ply::{PlyPrecision, write_ply};
use nalgebra::{Point2, Point3, Vector3};

fn height(x: f64, y: f64) -> f64 {
    // Multi-scale relief: hills, ridges, bumps, and block-like steps.
    let h = 8.0 * (x * 0.05).sin() * (y * 0.04).cos()
        + 3.0 * (x * 0.23 + y * 0.17).sin()
        + 0.8 * (x * 1.3).sin() * (y * 1.1).sin()
        + 0.2 * (x * 5.1 + 0.3 * y).cos();
    let block = ((x * 0.08).floor() + (y * 0.08).floor()) as i64;
    h + if block.rem_euclid(3) == 0 { 4.0 } else { 0.0 }
}

/// A 100 × 100 heightfield of `2 n²` triangles.
fn terrain(n: u32) -> Mesh {
    let size = 100.0;
    let mut p = Vec::with_capacity(((n + 1) * (n + 1)) as usize);
    for j in 0..=n {
        for i in 0..=n {
            let (x, y) = (size * i as f64 / n as f64, size * j as f64 / n as f64);
            p.push(Point3::new(x, y, height(x, y)));
        }
    }
    let mut t = Vec::with_capacity((2 * n * n) as usize);
    for j in 0..n {
        for i in 0..n {
            let k = j * (n + 1) + i;
            t.push([k, k + 1, k + n + 2]);
            t.push([k, k + n + 2, k + n + 1]);
        }
    }
    Mesh::new(p, t).unwrap()
}

fn cameras() -> Vec<Camera> {
    let k = Intrinsics::centred(512, 384, 450.0);
    let up = Vector3::z();
    vec![
        Camera::look_at(
            k,
            Point3::new(-20.0, -20.0, 40.0),
            Point3::new(50.0, 50.0, 0.0),
            up,
        ),
        Camera::look_at(
            k,
            Point3::new(50.0, 50.0, 60.0),
            Point3::new(50.0, 55.0, 0.0),
            Vector3::y(),
        ),
        Camera::look_at(
            k,
            Point3::new(120.0, 30.0, 20.0),
            Point3::new(40.0, 60.0, 0.0),
            up,
        ),
        Camera::look_at(k, Point3::new(30.0, 40.0, 14.0), Point3::new(70.0, 70.0, 2.0), up),
    ]
}

/// Primary rays of a camera in 8×8 tiles (scanline order inside a tile).
fn primary_rays(camera: &Camera, out: &mut Vec<Ray>) {
    let (w, h) = (camera.intrinsics.width, camera.intrinsics.height);
    for ty in (0..h).step_by(8) {
        for tx in (0..w).step_by(8) {
            for y in ty..(ty + 8).min(h) {
                for x in tx..(tx + 8).min(w) {
                    out.push(
                        camera
                            .ray_in_world(&Point2::new(x as f64 + 0.5, y as f64 + 0.5))
                            .unwrap(),
                    );
                }
            }
        }
    }
}

fn read_rays(path: &str) -> Vec<Ray> {
    let b = std::fs::read(path).unwrap();
    let n = u32::from_le_bytes(b[..4].try_into().unwrap()) as usize;
    let f = |i: usize| f32::from_le_bytes(b[4 + 4 * i..8 + 4 * i].try_into().unwrap()) as f64;
    (0..n)
        .map(|r| {
            let o = Point3::new(f(6 * r), f(6 * r + 1), f(6 * r + 2));
            let d = Vector3::new(f(6 * r + 3), f(6 * r + 4), f(6 * r + 5));
            Ray::new(o, d)
        })
        .collect()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    match args.get(1).map(String::as_str) {
        Some("gen") => {
            let dir = std::path::Path::new(&args[2]);
            std::fs::create_dir_all(dir).unwrap();
            for (name, n) in [("terrain_1M.ply", 708), ("terrain_4M.ply", 1415)] {
                let path = dir.join(name);
                if path.exists() {
                    continue;
                }
                let m = terrain(n);
                let mut w = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
                write_ply(&m, PlyPrecision::F32, &mut w).unwrap();
            }
            let mut rays = Vec::new();
            for c in cameras() {
                primary_rays(&c, &mut rays);
            }
            let mut b = Vec::with_capacity(4 + rays.len() * 24);
            b.extend_from_slice(&(rays.len() as u32).to_le_bytes());
            for r in &rays {
                for v in r.origin.coords.iter().chain(r.dir.iter()) {
                    b.extend_from_slice(&(*v as f32).to_le_bytes());
                }
            }
            std::fs::write(dir.join("rays.bin"), b).unwrap();
            println!("{{\"rays\": {}}}", rays.len());
        }
        Some("cast") => {
            // cast MESH RAYS REPEAT DISTS THREADS...
            let mesh = gail::io::read_mesh(args[2].as_ref()).unwrap();
            let rays = read_rays(&args[3]);
            let repeat: usize = args[4].parse().unwrap();
            let caster = RayCaster::new(&mesh, &Default::default());
            for threads in &args[6..] {
                let threads: usize = threads.parse().unwrap();
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap();
                let mut best = f64::INFINITY;
                let mut hits = Vec::new();
                for _ in 0..repeat {
                    let t = Instant::now();
                    hits = pool.install(|| caster.closest_hits(&rays, f64::INFINITY));
                    best = best.min(t.elapsed().as_secs_f64());
                }
                let mut b = Vec::with_capacity(hits.len() * 4);
                for h in &hits {
                    let d = h.map(|h| h.distance as f32).unwrap_or(f32::INFINITY);
                    b.extend_from_slice(&d.to_le_bytes());
                }
                std::fs::write(&args[5], b).unwrap();
                println!(
                    "{{\"rays\": {}, \"threads\": {threads}, \"seconds\": {best:.6}, \"mrays_per_s\": {:.4}, \"hits\": {}}}",
                    rays.len(),
                    rays.len() as f64 / best / 1e6,
                    hits.iter().filter(|h| h.is_some()).count()
                );
            }
        }
        Some("quality") => {
            // quality MESH RAYS: build time and one-core cast time per build quality.
            let mesh = gail::io::read_mesh(args[2].as_ref()).unwrap();
            let rays = read_rays(&args[3]);
            let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
            for (name, quality) in [
                ("fast", BuildQuality::Fast),
                ("medium", BuildQuality::Medium),
                ("slow", BuildQuality::Slow),
            ] {
                let t = Instant::now();
                let caster = RayCaster::new(&mesh, &RayCasterOptions { quality });
                let build = t.elapsed().as_secs_f64();
                let mut best = f64::INFINITY;
                for _ in 0..2 {
                    let t = Instant::now();
                    pool.install(|| caster.closest_hits(&rays, f64::INFINITY));
                    best = best.min(t.elapsed().as_secs_f64());
                }
                println!(
                    "{{\"quality\": \"{name}\", \"build_s\": {build:.3}, \"mrays_per_s\": {:.4}}}",
                    rays.len() as f64 / best / 1e6
                );
            }
        }
        Some("build") => {
            // build MESH N: N builds (for CPU time under /usr/bin/time).
            let mesh = gail::io::read_mesh(args[2].as_ref()).unwrap();
            for _ in 0..args[3].parse::<usize>().unwrap() {
                let t = Instant::now();
                let caster = RayCaster::new(&mesh, &Default::default());
                println!("{{\"build_s\": {:.4}}}", t.elapsed().as_secs_f64());
                drop(caster);
            }
        }
        Some("misc") => {
            let path = std::path::Path::new(&args[2]);
            let mut load = Vec::new();
            let mut mesh = Mesh::default();
            for _ in 0..3 {
                let t = Instant::now();
                mesh = gail::io::read_mesh(path).unwrap();
                load.push(t.elapsed().as_secs_f64());
            }
            let mut build = Vec::new();
            let mut caster = None;
            for _ in 0..2 {
                let t = Instant::now();
                caster = Some(RayCaster::new(&mesh, &Default::default()));
                build.push(t.elapsed().as_secs_f64());
            }
            let caster = caster.unwrap();
            let camera = cameras()[0];
            let options = DepthMapOptions::new(160, 120, DepthKind::Range);
            let mut depth = Vec::new();
            let mut fg = 0;
            let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
            pool.install(|| {
                for _ in 0..30 {
                    let t = Instant::now();
                    let map = render_depth(&caster, &camera, &options);
                    depth.push(t.elapsed().as_secs_f64());
                    fg = map.foreground_count();
                }
            });
            println!(
                "{{\"triangles\": {}, \"load_s\": {:.4}, \"build_s\": {:.4}, \"build_threads\": {}, \"depth_160x120_ms\": {:.3}, \"depth_foreground\": {fg}}}",
                mesh.num_triangles(),
                median(load),
                median(build),
                rayon::current_num_threads(),
                median(depth) * 1e3
            );
        }
        _ => {
            eprintln!("usage: bench_rays gen DIR | cast MESH RAYS REPEAT DISTS THREADS... | misc MESH");
            std::process::exit(2);
        }
    }
}
