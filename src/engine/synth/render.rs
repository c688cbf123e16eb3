//! Photos by ray casting: Lambertian shading from a fixed sun (with cast
//! shadows) plus sky ambient, per-photo exposure and white balance,
//! vignetting, tone curve, sensor noise, and anti-aliasing by supersampling
//! the pixels where the surface changes.

use image::RgbImage;
use nalgebra::{Point2, Vector3};
use rand::Rng;
use rayon::prelude::*;

use super::scene::Scene;
use super::texture::{albedo, sky};
use crate::engine::geometry::Camera;
use crate::engine::mesh::RayCaster;
use crate::engine::options::{self as opt, Checked};

/// Where to take more than one sample per pixel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Antialias {
    /// One sample at each pixel centre.
    None,
    /// 2×2 samples where neighbouring pixels see different surfaces (edges,
    /// shadow boundaries); texture is band-limited everywhere. The default.
    #[default]
    Adaptive,
    /// 2×2 samples in every pixel.
    Full,
}

/// Options of [`render`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderOptions {
    pub antialias: Antialias,
    /// Cast shadow rays towards the sun. Default true.
    pub shadows: bool,
    /// Exposure multiplier range, drawn log-uniformly per photo. Default 0.6–1.4.
    pub exposure: (f64, f64),
    /// Standard deviation of the sensor noise at mid grey, 8-bit levels. Default 2.0.
    pub noise: f64,
    /// Brightness lost in the image corners. Default 0.2.
    pub vignetting: f64,
    /// Sun irradiance and sky ambient (linear). Default 0.9 and 0.35.
    pub sun: f64,
    pub ambient: f64,
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self {
            antialias: Antialias::Adaptive,
            shadows: true,
            exposure: (0.6, 1.4),
            noise: 2.0,
            vignetting: 0.2,
            sun: 0.9,
            ambient: 0.35,
        }
    }
}

impl RenderOptions {
    /// Refuses an exposure range that is not positive (it is drawn
    /// log-uniformly) or not ordered, negative or NaN noise, light or
    /// ambient, and a vignetting outside [0, 1].
    pub fn check(&self) -> Checked {
        opt::positive("exposure.0", self.exposure.0)?;
        opt::ordered("exposure.0", self.exposure.0, "exposure.1", self.exposure.1)?;
        opt::non_negative("noise", self.noise)?;
        opt::share("vignetting", self.vignetting)?;
        opt::non_negative("sun", self.sun)?;
        opt::non_negative("ambient", self.ambient)
    }
}

/// What a sample saw, to find the pixels worth supersampling.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Sample {
    radiance: Vector3<f64>,
    /// Material index, `u32::MAX` for the sky.
    material: u32,
    normal: Vector3<f32>,
    depth: f32,
    lit: bool,
}

impl Sample {
    fn differs(&self, o: &Sample) -> bool {
        if self.material != o.material || self.lit != o.lit {
            return true;
        }
        if self.material == u32::MAX {
            return false;
        }
        self.normal.dot(&o.normal) < 0.95 || (self.depth - o.depth).abs() > 0.03 * self.depth.min(o.depth)
    }
}

/// A camera's rays, with the pose inverted once.
struct Rays {
    origin: nalgebra::Point3<f64>,
    world_from_cam: nalgebra::Matrix3<f64>,
    k: crate::engine::geometry::Intrinsics,
}

impl Rays {
    fn new(camera: &Camera) -> Self {
        Self {
            origin: camera.position(),
            world_from_cam: camera.cam_from_world.rotation_matrix().transpose(),
            k: camera.intrinsics,
        }
    }

    /// The ray through pixel coordinates `(x, y)` (no distortion).
    fn through(&self, x: f64, y: f64) -> crate::engine::geometry::Ray {
        let d = Vector3::new((x - self.k.cx) / self.k.fx, (y - self.k.cy) / self.k.fy, 1.0);
        crate::engine::geometry::Ray::new(self.origin, self.world_from_cam * d)
    }
}

fn trace(
    scene: &Scene,
    caster: &RayCaster,
    rays: &Rays,
    options: &RenderOptions,
    x: f64,
    y: f64,
    aa: f64,
) -> Sample {
    let ray = rays.through(x, y);
    let d = ray.dir.into_inner();
    let Some(hit) = caster.closest_hit(&ray, f64::INFINITY) else {
        return Sample {
            radiance: sky(&d, scene.sky_salt),
            material: u32::MAX,
            normal: Vector3::zeros(),
            depth: f32::INFINITY,
            lit: true,
        };
    };
    let t = hit.triangle as usize;
    let mut n = scene.normals[t];
    if n.dot(&d) > 0.0 {
        n = -n;
    }
    let cos_view = (-n.dot(&d)).max(0.2);
    let footprint = aa * hit.distance / (rays.k.fx * cos_view);
    let material = scene.triangle_material[t];
    let a = albedo(
        &scene.materials[material as usize],
        &hit.point_in_world,
        &n,
        footprint,
    );
    let l = scene.sun_dir;
    let mut diffuse = n.dot(&l).max(0.0);
    let mut lit = diffuse > 0.0;
    if lit && options.shadows {
        let origin = hit.point_in_world + n * (2e-3 + 1e-5 * hit.distance);
        let shadow = crate::engine::geometry::Ray {
            origin,
            dir: nalgebra::Unit::new_unchecked(l),
        };
        if caster.any_hit(&shadow, 1e3) {
            diffuse = 0.0;
            lit = false;
        }
    }
    let ambient = options.ambient * (0.75 + 0.25 * n.z);
    Sample {
        radiance: a * (options.sun * diffuse + ambient),
        material,
        normal: n.cast::<f32>(),
        depth: hit.distance as f32,
        lit,
    }
}

/// Per-photo appearance, drawn from the photo's RNG.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Look {
    pub exposure: f64,
    pub white_balance: [f64; 3],
}

impl Look {
    pub fn random(options: &RenderOptions, rng: &mut impl Rng) -> Self {
        let (a, b) = options.exposure;
        let exposure = if b > a {
            (rng.random_range(a.ln()..b.ln())).exp()
        } else {
            a
        };
        let mut wb = [1.0; 3];
        wb[0] = 1.0 + rng.random_range(-0.06..0.06);
        wb[2] = 1.0 + rng.random_range(-0.06..0.06);
        Self {
            exposure,
            white_balance: wb,
        }
    }
}

/// Render the photo `camera` takes of `scene` (`caster` built on its mesh).
/// The look and the noise come from `rng`; the result depends on nothing
/// else (not on the number of threads).
pub fn render(
    scene: &Scene,
    caster: &RayCaster,
    camera: &Camera,
    options: &RenderOptions,
    rng: &mut impl Rng,
) -> RgbImage {
    let (w, h) = (
        camera.intrinsics.width as usize,
        camera.intrinsics.height as usize,
    );
    let look = Look::random(options, rng);
    assert!(
        camera.intrinsics.distortion.is_zero(),
        "synthetic cameras are undistorted pinholes"
    );
    let rays = Rays::new(camera);
    let rays = &rays;
    let full = options.antialias == Antialias::Full;
    // 2×2 samples on a rotated grid.
    const GRID: [(f64, f64); 4] = [(0.375, 0.125), (0.875, 0.375), (0.625, 0.875), (0.125, 0.625)];
    let subsample = |x: usize, y: usize| -> Vector3<f64> {
        let mut sum = Vector3::zeros();
        for (dx, dy) in GRID {
            sum += trace(scene, caster, rays, options, x as f64 + dx, y as f64 + dy, 0.5).radiance;
        }
        sum * 0.25
    };
    // Edge pixels: the centre sample plus three on a circle around it.
    const RING: [(f64, f64); 3] = [(0.5, 0.15), (0.197, 0.675), (0.803, 0.675)];
    let refine = |x: usize, y: usize, centre: Vector3<f64>| -> Vector3<f64> {
        let mut sum = centre;
        for (dx, dy) in RING {
            sum += trace(scene, caster, rays, options, x as f64 + dx, y as f64 + dy, 0.5).radiance;
        }
        sum * 0.25
    };
    let mut radiance: Vec<Vector3<f64>>;
    if full {
        radiance = (0..w * h)
            .into_par_iter()
            .with_min_len(256)
            .map(|i| subsample(i % w, i / w))
            .collect();
    } else {
        let samples: Vec<Sample> = (0..w * h)
            .into_par_iter()
            .with_min_len(256)
            .map(|i| {
                trace(
                    scene,
                    caster,
                    rays,
                    options,
                    (i % w) as f64 + 0.5,
                    (i / w) as f64 + 0.5,
                    1.0,
                )
            })
            .collect();
        radiance = samples.iter().map(|s| s.radiance).collect();
        if options.antialias == Antialias::Adaptive {
            let edge = |i: usize| {
                let (x, y) = (i % w, i / w);
                let s = &samples[i];
                (x > 0 && s.differs(&samples[i - 1]))
                    || (x + 1 < w && s.differs(&samples[i + 1]))
                    || (y > 0 && s.differs(&samples[i - w]))
                    || (y + 1 < h && s.differs(&samples[i + w]))
            };
            let edges: Vec<usize> = (0..w * h).filter(|&i| edge(i)).collect();
            let refined: Vec<Vector3<f64>> = edges
                .par_iter()
                .with_min_len(64)
                .map(|&i| refine(i % w, i / w, samples[i].radiance))
                .collect();
            for (&i, r) in edges.iter().zip(refined) {
                radiance[i] = r;
            }
        }
    }
    // Film: exposure, white balance, vignetting, tone curve, gamma, noise.
    let (cx, cy) = (w as f64 / 2.0, h as f64 / 2.0);
    let r2max = cx * cx + cy * cy;
    // Tone curve and gamma, tabulated on the toned value.
    const LUT: usize = 1024;
    let gamma: Vec<f64> = (0..=LUT)
        .map(|i| 255.0 * (i as f64 / LUT as f64).powf(1.0 / 2.2))
        .collect();
    let mut img = RgbImage::new(w as u32, h as u32);
    for (i, px) in img.pixels_mut().enumerate() {
        let (x, y) = ((i % w) as f64 + 0.5, (i / w) as f64 + 0.5);
        let r2 = ((x - cx).powi(2) + (y - cy).powi(2)) / r2max;
        let gain = look.exposure * (1.0 - options.vignetting * r2);
        for (c, &r) in radiance[i].iter().enumerate() {
            let v = r * gain * look.white_balance[c];
            let toned = 1.0 - (-1.6 * v.max(0.0)).exp();
            let x = toned.clamp(0.0, 1.0) * LUT as f64;
            let k = (x as usize).min(LUT - 1);
            let level = gamma[k] + (gamma[k + 1] - gamma[k]) * (x - k as f64);
            let sigma = options.noise * (0.5 + level / 255.0);
            px.0[c] = (level + sigma * gaussian(rng)).round().clamp(0.0, 255.0) as u8;
        }
    }
    img
}

/// A standard normal deviate (Box–Muller).
fn gaussian(rng: &mut impl Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Share of the pixel-centre rays of `camera` (on a `grid.0 × grid.1` grid)
/// that hit the mesh, and the share that hit closer than `near` metres.
pub fn coverage(caster: &RayCaster, camera: &Camera, grid: (u32, u32), near: f64) -> (f64, f64) {
    let k = &camera.intrinsics;
    let mut hits = 0;
    let mut close = 0;
    for j in 0..grid.1 {
        for i in 0..grid.0 {
            let p = Point2::new(
                (i as f64 + 0.5) / grid.0 as f64 * k.width as f64,
                (j as f64 + 0.5) / grid.1 as f64 * k.height as f64,
            );
            if let Some(hit) = camera
                .ray_in_world(&p)
                .and_then(|r| caster.closest_hit(&r, f64::INFINITY))
            {
                hits += 1;
                if hit.distance < near {
                    close += 1;
                }
            }
        }
    }
    let n = (grid.0 * grid.1) as f64;
    (hits as f64 / n, close as f64 / n)
}
