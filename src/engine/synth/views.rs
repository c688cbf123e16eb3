//! Viewpoints: where the synthetic photographers stand and what they frame.

use std::f64::consts::TAU;

use nalgebra::{Point2, Point3, UnitQuaternion, Vector3};
use rand::Rng;

use super::render::coverage;
use super::scene::Scene;
use crate::engine::geometry::{Camera, Intrinsics, Ray, Rigid3};
use crate::engine::mesh::RayCaster;

/// Options of [`sample_camera`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViewOptions {
    /// Image size, pixels. Default 640 × 480.
    pub width: u32,
    pub height: u32,
    /// Focal length range as a multiple of the image width. Default 0.7–1.5.
    pub focal: (f64, f64),
    /// Share of cameras above eye level. Default 0.25.
    pub high_share: f64,
    /// Camera height ranges at eye level and above it, metres. Default
    /// 1.5–1.8 and 3–12.
    pub eye_height: (f64, f64),
    pub high_height: (f64, f64),
    /// Distance from the framed point, metres. Default 8–28.
    pub distance: (f64, f64),
    /// Largest roll about the optical axis, degrees. Default 4.
    pub max_roll_deg: f64,
    /// A view is kept when at least this share of its rays hits the mesh
    /// (default 0.8) and at most `max_near_share` (default 0.1) hits closer
    /// than 3 m; after `attempts` (default 60) the best view seen is kept.
    pub min_hit_share: f64,
    pub max_near_share: f64,
    pub attempts: u32,
}

impl Default for ViewOptions {
    fn default() -> Self {
        Self {
            width: 640,
            height: 480,
            focal: (0.7, 1.5),
            high_share: 0.25,
            eye_height: (1.5, 1.8),
            high_height: (3.0, 12.0),
            distance: (8.0, 28.0),
            max_roll_deg: 4.0,
            min_hit_share: 0.8,
            max_near_share: 0.1,
            attempts: 60,
        }
    }
}

fn range(rng: &mut impl Rng, (a, b): (f64, f64)) -> f64 {
    if b > a { rng.random_range(a..b) } else { a }
}

/// A camera standing in the plaza and framing the site around azimuth
/// `azimuth` (radians, from the plaza centre; random if `None`), checked to
/// see mostly mesh.
pub fn sample_camera(
    scene: &Scene,
    caster: &RayCaster,
    options: &ViewOptions,
    azimuth: Option<f64>,
    rng: &mut impl Rng,
) -> Camera {
    let layout = &scene.layout;
    let centre = nalgebra::center(&layout.plaza_min, &layout.plaza_max);
    let mut best: Option<(f64, Camera)> = None;
    for attempt in 0..options.attempts.max(1) {
        let theta = match azimuth {
            Some(a) => a + rng.random_range(-0.12..0.12),
            None => rng.random_range(0.0..TAU),
        };
        let target_height = rng.random_range(1.0..8.0);
        let from = Point3::new(centre.x, centre.y, target_height);
        let look = Vector3::new(theta.cos(), theta.sin(), 0.0);
        let target = caster
            .closest_hit(&Ray::new(from, look), f64::INFINITY)
            .map(|h| h.point_in_world)
            .unwrap_or(from + look * 30.0);
        let phi = theta + rng.random_range(-0.7..0.7);
        let dist = range(rng, options.distance);
        let high = rng.random_bool(options.high_share.clamp(0.0, 1.0));
        let z = range(
            rng,
            if high {
                options.high_height
            } else {
                options.eye_height
            },
        );
        let eye_xy = Point2::new(target.x - phi.cos() * dist, target.y - phi.sin() * dist);
        let focal = options.width as f64 * range(rng, options.focal);
        let roll = rng.random_range(-1.0..1.0) * options.max_roll_deg.to_radians();
        // Keep the tested margin at least the camera's own clearance.
        if !layout.is_free(&eye_xy, 0.8) {
            if attempt + 1 < options.attempts {
                continue;
            }
        }
        let eye = Point3::new(eye_xy.x, eye_xy.y, z + 0.05 * rng.random_range(-1.0..1.0));
        let intrinsics = Intrinsics::centred(options.width, options.height, focal);
        let camera = rolled(Camera::look_at(intrinsics, eye, target, Vector3::z()), roll);
        let (hit, near) = coverage(caster, &camera, (16, 12), 3.0);
        let good =
            layout.is_free(&eye_xy, 0.8) && hit >= options.min_hit_share && near <= options.max_near_share;
        if good {
            return camera;
        }
        let score = hit - 2.0 * near - if layout.is_free(&eye_xy, 0.8) { 0.0 } else { 10.0 };
        if best.as_ref().is_none_or(|(s, _)| score > *s) {
            best = Some((score, camera));
        }
    }
    best.expect("at least one attempt").1
}

/// The camera turned by `roll` radians about its optical axis.
fn rolled(camera: Camera, roll: f64) -> Camera {
    let r = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), roll) * camera.cam_from_world.rotation;
    let eye = camera.position();
    Camera::new(camera.intrinsics, Rigid3::new(r, -(r * eye.coords)))
}
