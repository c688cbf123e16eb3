//! Viewpoints: where the synthetic photographers stand and what they frame.

use std::f64::consts::TAU;

use nalgebra::{Point2, Point3, UnitQuaternion, Vector3};
use rand::Rng;

use super::render::coverage;
use super::scene::Scene;
use crate::engine::geometry::{Camera, Intrinsics, Ray, Rigid3};
use crate::engine::mesh::RayCaster;
use crate::engine::options::{self as opt, Checked};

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

impl ViewOptions {
    /// Refuses an empty image, focal lengths and distances that are not
    /// positive, ranges not ordered, heights that are NaN or infinite, a
    /// roll outside [0°, 180°] and shares outside [0, 1].
    pub fn check(&self) -> Checked {
        opt::count_at_least("width", self.width as usize, 1)?;
        opt::count_at_least("height", self.height as usize, 1)?;
        opt::positive("focal.0", self.focal.0)?;
        opt::ordered("focal.0", self.focal.0, "focal.1", self.focal.1)?;
        opt::share("high_share", self.high_share)?;
        for (name, (lo, hi)) in [("eye_height", self.eye_height), ("high_height", self.high_height)] {
            opt::finite(&format!("{name}.0"), lo)?;
            opt::finite(&format!("{name}.1"), hi)?;
            opt::ordered(&format!("{name}.0"), lo, &format!("{name}.1"), hi)?;
        }
        opt::positive("distance.0", self.distance.0)?;
        opt::ordered("distance.0", self.distance.0, "distance.1", self.distance.1)?;
        opt::in_closed("max_roll_deg", self.max_roll_deg, 0.0, 180.0)?;
        opt::share("min_hit_share", self.min_hit_share)?;
        opt::share("max_near_share", self.max_near_share)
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
        if !layout.is_free(&eye_xy, 0.8) && attempt + 1 < options.attempts {
            continue;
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

/// Where a photographer stands and what they frame, before the checks of
/// [`camera_at`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Viewpoint {
    /// Azimuth (radians, from the plaza centre) of the framed point.
    pub azimuth: f64,
    /// Height of the framed point, metres.
    pub target_height: f64,
    /// Angle (radians) between the viewing direction and that azimuth: the
    /// photographer stands to one side.
    pub offset: f64,
    /// Horizontal distance to the framed point, metres.
    pub distance: f64,
    /// Camera height, metres.
    pub height: f64,
    /// Focal length as a multiple of the image width.
    pub focal: f64,
}

/// Per-photo spread of a [`Viewpoint`] (uniform, ±): radians for angles,
/// metres for heights, relative for distance and focal length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jitter {
    pub azimuth: f64,
    pub target_height: f64,
    pub offset: f64,
    pub distance: f64,
    pub height: f64,
    pub focal: f64,
}

/// A photographers' walk around the plaza: viewpoint parameters as smooth
/// periodic functions of the position `s` in `[0, 1)` along it (three
/// harmonics of random phase each). Photos taken at nearby positions frame
/// overlapping parts of the site from similar directions, distances and
/// heights, as in a real collection dense enough to be reconstructed;
/// along the whole walk they still cover the ranges of [`ViewOptions`].
#[derive(Clone, Debug, PartialEq)]
pub struct Tour {
    /// Per parameter (offset, distance, target height, height, focal): three
    /// (amplitude, phase) pairs, amplitudes summing to 1.
    harmonics: [[(f64, f64); 3]; 5],
    /// The walk's height function exceeds this on `high_share` of it: there
    /// the camera is raised (a terrace, steps, a window).
    high_threshold: f64,
    options: ViewOptions,
}

impl Tour {
    pub fn random(options: &ViewOptions, rng: &mut impl Rng) -> Self {
        let mut harmonics = [[(0.0, 0.0); 3]; 5];
        for h in &mut harmonics {
            let mut sum = 0.0;
            for (k, slot) in h.iter_mut().enumerate() {
                let a = rng.random_range(0.5..1.0) / (k + 1) as f64;
                *slot = (a, rng.random_range(0.0..TAU));
                sum += a;
            }
            h.iter_mut().for_each(|(a, _)| *a /= sum);
        }
        let mut tour = Self {
            harmonics,
            high_threshold: f64::INFINITY,
            options: *options,
        };
        let share = options.high_share.clamp(0.0, 1.0);
        if share > 0.0 {
            let mut g: Vec<f64> = (0..512).map(|i| tour.wave(3, i as f64 / 512.0)).collect();
            g.sort_by(f64::total_cmp);
            let i = (((1.0 - share) * g.len() as f64) as usize).min(g.len() - 1);
            tour.high_threshold = g[i];
        }
        tour
    }

    /// Parameter `p`'s smooth periodic function at `s`, in `[-1, 1]`.
    fn wave(&self, p: usize, s: f64) -> f64 {
        self.harmonics[p]
            .iter()
            .enumerate()
            .map(|(k, &(a, phase))| a * (TAU * (k + 1) as f64 * s + phase).sin())
            .sum()
    }

    /// The viewpoint at position `s` of the walk.
    pub fn at(&self, s: f64) -> Viewpoint {
        let o = &self.options;
        let mid = |(a, b): (f64, f64), g: f64| 0.5 * (a + b) + 0.5 * (b - a) * g;
        let g_height = self.wave(3, s);
        let height = if g_height > self.high_threshold {
            let t =
                ((g_height - self.high_threshold) / (1.0 - self.high_threshold).max(1e-9)).clamp(0.0, 1.0);
            o.high_height.0 + t * (o.high_height.1 - o.high_height.0)
        } else {
            mid(o.eye_height, g_height)
        };
        Viewpoint {
            azimuth: TAU * s,
            target_height: mid((1.0, 8.0), self.wave(2, s)),
            offset: 0.7 * self.wave(0, s),
            distance: mid(o.distance, self.wave(1, s)),
            height,
            focal: mid(o.focal, self.wave(4, s)),
        }
    }
}

/// A camera at `viewpoint` spread by `jitter`, checked like
/// [`sample_camera`]'s; a view that fails is drawn again with a wider spread,
/// closer and less oblique, and after `attempts` the best seen is kept.
pub fn camera_at(
    scene: &Scene,
    caster: &RayCaster,
    options: &ViewOptions,
    viewpoint: &Viewpoint,
    jitter: &Jitter,
    rng: &mut impl Rng,
) -> Camera {
    let layout = &scene.layout;
    let centre = nalgebra::center(&layout.plaza_min, &layout.plaza_max);
    let attempts = options.attempts.max(1);
    let mut best: Option<(f64, Camera)> = None;
    for attempt in 0..attempts {
        let t = attempt as f64 / attempts as f64;
        let spread = 1.0 + 3.0 * t;
        let mut j = |amount: f64| amount * spread * rng.random_range(-1.0..1.0);
        let theta = viewpoint.azimuth + j(jitter.azimuth);
        let target_height = (viewpoint.target_height + j(jitter.target_height)).max(0.5);
        let offset = (viewpoint.offset + j(jitter.offset)) * (1.0 - 0.5 * t);
        let dist = (viewpoint.distance * (1.0 + j(jitter.distance)) * (1.0 - 0.5 * t)).max(4.0);
        let z = (viewpoint.height + j(jitter.height)).max(0.5);
        let (f_lo, f_hi) = (
            options.focal.0.min(options.focal.1),
            options.focal.0.max(options.focal.1),
        );
        let focal = options.width as f64 * (viewpoint.focal * (1.0 + j(jitter.focal))).clamp(f_lo, f_hi);
        let roll = rng.random_range(-1.0..1.0) * options.max_roll_deg.to_radians();
        let from = Point3::new(centre.x, centre.y, target_height);
        let look = Vector3::new(theta.cos(), theta.sin(), 0.0);
        let target = caster
            .closest_hit(&Ray::new(from, look), f64::INFINITY)
            .map(|h| h.point_in_world)
            .unwrap_or(from + look * 30.0);
        let phi = theta + offset;
        let eye_xy = Point2::new(target.x - phi.cos() * dist, target.y - phi.sin() * dist);
        if !layout.is_free(&eye_xy, 0.8) && attempt + 1 < attempts {
            continue;
        }
        let eye = Point3::new(eye_xy.x, eye_xy.y, z);
        let intrinsics = Intrinsics::centred(options.width, options.height, focal);
        let camera = rolled(Camera::look_at(intrinsics, eye, target, Vector3::z()), roll);
        let (hit, near) = coverage(caster, &camera, (16, 12), 3.0);
        let free = layout.is_free(&eye_xy, 0.8);
        if free && hit >= options.min_hit_share && near <= options.max_near_share {
            return camera;
        }
        let score = hit - 2.0 * near - if free { 0.0 } else { 10.0 };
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

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn the_walk_is_smooth_periodic_and_covers_the_ranges() {
        let options = ViewOptions::default();
        let tour = Tour::random(&options, &mut ChaCha8Rng::seed_from_u64(3));
        let steps = 512;
        let at: Vec<Viewpoint> = (0..=steps).map(|i| tour.at(i as f64 / steps as f64)).collect();
        // Periodic: the walk closes on itself.
        let (first, last) = (at[0], at[steps]);
        assert!((first.offset - last.offset).abs() < 1e-9);
        assert!((first.distance - last.distance).abs() < 1e-9);
        // Smooth: a 32nd of the walk changes each parameter by a fraction of
        // its range (apart from stepping up to a raised spot).
        let stride = steps / 32;
        for w in at.windows(stride + 1) {
            let (a, b) = (w[0], w[stride]);
            assert!(
                (a.offset - b.offset).abs() < 0.5 * 1.4,
                "offset {} → {}",
                a.offset,
                b.offset
            );
            assert!((a.distance - b.distance).abs() < 0.5 * 20.0);
            assert!((a.focal - b.focal).abs() < 0.5 * 0.8);
        }
        // Within the ranges, and the raised share about as asked.
        for v in &at {
            assert!(v.offset.abs() <= 0.7 + 1e-9);
            assert!((options.distance.0 - 1e-9..=options.distance.1 + 1e-9).contains(&v.distance));
            assert!((options.focal.0 - 1e-9..=options.focal.1 + 1e-9).contains(&v.focal));
        }
        let high = at.iter().filter(|v| v.height >= options.high_height.0).count() as f64 / at.len() as f64;
        assert!((high - options.high_share).abs() < 0.05, "raised share {high}");
        // Another seed, another walk.
        let other = Tour::random(&options, &mut ChaCha8Rng::seed_from_u64(4));
        assert_ne!(other.at(0.3), tour.at(0.3));
    }
}
