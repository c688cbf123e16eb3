//! Generated problems with known answers, shared by the tests of the
//! relative-pose, triangulation, Tsai and refinement code.

use nalgebra::{Point2, Point3, UnitQuaternion, Vector2, Vector3};
use rand::Rng;

use crate::engine::geometry::{Camera, Intrinsics, Rigid3};

/// A standard normal sample (Box–Muller).
pub fn gaussian<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    let u: f64 = rng.random_range(1e-300..1.0);
    let v: f64 = rng.random();
    (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
}

pub fn random_rotation<R: Rng + ?Sized>(rng: &mut R, max_angle: f64) -> UnitQuaternion<f64> {
    let axis = Vector3::new(gaussian(rng), gaussian(rng), gaussian(rng)).normalize();
    UnitQuaternion::from_scaled_axis(axis * rng.random_range(0.0..max_angle))
}

pub struct RelativeProblem {
    pub cam2_from_cam1: Rigid3,
    #[allow(dead_code)]
    pub points_in_cam1: Vec<Point3<f64>>,
    /// Normalised image coordinates `(x, y, 1)`, with noise.
    pub x1: Vec<Vector3<f64>>,
    pub x2: Vec<Vector3<f64>>,
}

/// Two cameras 0.3–1 apart, up to 0.4 rad of relative rotation, points 2–8
/// in front of both; Gaussian noise of `sigma` on the normalised coordinates.
pub fn random_relative_problem<R: Rng + ?Sized>(rng: &mut R, n: usize, sigma: f64) -> RelativeProblem {
    let rotation = random_rotation(rng, 0.4);
    let dir = Vector3::new(gaussian(rng), gaussian(rng), gaussian(rng)).normalize();
    let centre2 = dir * rng.random_range(0.3..1.0);
    let cam2_from_cam1 = Rigid3::new(rotation, -(rotation * centre2));
    let mut points_in_cam1 = Vec::with_capacity(n);
    let (mut x1, mut x2) = (Vec::with_capacity(n), Vec::with_capacity(n));
    while points_in_cam1.len() < n {
        let z = rng.random_range(2.0..8.0);
        let p = Point3::new(
            rng.random_range(-0.6..0.6) * z,
            rng.random_range(-0.5..0.5) * z,
            z,
        );
        let q = cam2_from_cam1.transform_point(&p);
        if q.z < 0.5 {
            continue;
        }
        points_in_cam1.push(p);
        x1.push(Vector3::new(
            p.x / p.z + sigma * gaussian(rng),
            p.y / p.z + sigma * gaussian(rng),
            1.0,
        ));
        x2.push(Vector3::new(
            q.x / q.z + sigma * gaussian(rng),
            q.y / q.z + sigma * gaussian(rng),
            1.0,
        ));
    }
    RelativeProblem {
        cam2_from_cam1,
        points_in_cam1,
        x1,
        x2,
    }
}

/// A 1600 × 1200 camera (focal 800–2500 px, principal point at the centre)
/// looking at `n` points it sees in a box 15 in front of it, flat (`y = 0`)
/// when `planar`; pixels with uniform noise of ±`noise`. Tsai's test scene.
pub fn tsai_scene<R: Rng + ?Sized>(
    rng: &mut R,
    n: usize,
    noise: f64,
    planar: bool,
) -> (Camera, Vec<Point2<f64>>, Vec<Point3<f64>>) {
    let k = Intrinsics::centred(1600, 1200, rng.random_range(800.0..2500.0));
    let cam = Camera::look_at(
        k,
        Point3::new(rng.random_range(-5.0..5.0), -15.0, rng.random_range(0.0..5.0)),
        Point3::new(0.0, 0.0, 1.0),
        Vector3::z(),
    );
    let mut px = Vec::new();
    let mut pts = Vec::new();
    while pts.len() < n {
        let y = if planar { 0.0 } else { rng.random_range(-4.0..4.0) };
        let p = Point3::new(rng.random_range(-4.0..4.0), y, rng.random_range(-2.0..4.0));
        if let Some(u) = cam.project(&p).filter(|u| k.contains(u)) {
            px.push(u + Vector2::new(rng.random_range(-noise..=noise), rng.random_range(-noise..=noise)));
            pts.push(p);
        }
    }
    (cam, px, pts)
}

/// Pixels of a `width × height` image centred on the image centre.
pub fn centred_on_image(pixels: &[Point2<f64>], width: u32, height: u32) -> Vec<Vector2<f64>> {
    let centre = Vector2::new(width as f64 / 2.0, height as f64 / 2.0);
    pixels.iter().map(|p| p.coords - centre).collect()
}
