//! Depth and range maps: a mesh rendered from a camera by ray casting.
//!
//! The validation stage compares low-resolution range maps of the mesh seen
//! from two cameras; depth checks against RGB-D sensors need camera z-depth.
//! Pixel `(x, y)` samples the ray through its centre `(x + 0.5, y + 0.5)`
//! (COLMAP's pixel-corner origin) of the camera's intrinsics scaled to the
//! map's size. Pixels that see no surface hold `+∞` (background). Values
//! come from the f32 traversal about the mesh centre: relative error about
//! 1e-6, wherever the site lies.

use nalgebra::{Point2, Vector3};
use rayon::prelude::*;

use super::RayCaster;
use crate::engine::geometry::{Camera, Intrinsics, Ray};
use crate::engine::options::{self as opt, Checked};

/// What a depth map stores per pixel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum DepthKind {
    /// Distance along the camera's optical axis (camera z), as depth sensors give.
    #[default]
    ZDepth,
    /// Euclidean distance from the camera centre along the pixel's ray.
    Range,
}

/// Options of [`render_depth`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DepthMapOptions {
    /// Width of the map, pixels (the camera's intrinsics are scaled to it).
    pub width: u32,
    /// Height of the map, pixels.
    pub height: u32,
    /// Camera z or range along the ray.
    pub kind: DepthKind,
    /// Surfaces farther than this range are background.
    pub max_range: f64,
    /// Render rows in parallel (rayon); off renders on the calling thread.
    pub parallel: bool,
}

impl DepthMapOptions {
    /// A `width × height` map of `kind`, unbounded range, on the calling thread.
    pub fn new(width: u32, height: u32, kind: DepthKind) -> Self {
        Self {
            width,
            height,
            kind,
            max_range: f64::INFINITY,
            parallel: false,
        }
    }
}

impl DepthMapOptions {
    /// Refuses an empty map and a range bound that is not positive.
    pub fn check(&self) -> Checked {
        opt::count_at_least("width", self.width as usize, 1)?;
        opt::count_at_least("height", self.height as usize, 1)?;
        opt::positive_or_infinite("max_range", self.max_range)
    }
}

/// A `width × height` image of depths, row-major, `+∞` where there is no surface.
#[derive(Clone, Debug, PartialEq)]
pub struct DepthMap {
    width: u32,
    height: u32,
    data: Vec<f64>,
}

impl DepthMap {
    /// A map from row-major data; `None` if `data.len() != width * height`.
    pub fn new(width: u32, height: u32, data: Vec<f64>) -> Option<Self> {
        (data.len() == width as usize * height as usize).then_some(Self { width, height, data })
    }

    /// A map of background only.
    pub fn background(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            data: vec![f64::INFINITY; width as usize * height as usize],
        }
    }

    /// Width, pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height, pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Row-major values.
    pub fn data(&self) -> &[f64] {
        &self.data
    }

    /// Row-major values, to change in place.
    pub fn data_mut(&mut self) -> &mut [f64] {
        &mut self.data
    }

    /// Row-major values, without a copy.
    pub fn into_data(self) -> Vec<f64> {
        self.data
    }

    /// Value at pixel `(x, y)` (x right, y down). Panics outside the map.
    pub fn get(&self, x: u32, y: u32) -> f64 {
        assert!(
            x < self.width && y < self.height,
            "pixel ({x}, {y}) outside the map"
        );
        self.data[y as usize * self.width as usize + x as usize]
    }

    /// Whether pixel `(x, y)` sees no surface.
    pub fn is_background(&self, x: u32, y: u32) -> bool {
        self.get(x, y) == f64::INFINITY
    }

    /// Number of pixels that see a surface.
    pub fn foreground_count(&self) -> usize {
        self.data.iter().filter(|d| d.is_finite()).count()
    }

    /// Smallest and largest foreground value, `None` if all background.
    pub fn foreground_range(&self) -> Option<(f64, f64)> {
        self.data
            .iter()
            .filter(|d| d.is_finite())
            .fold(None, |acc, &d| match acc {
                None => Some((d, d)),
                Some((lo, hi)) => Some((lo.min(d), hi.max(d))),
            })
    }
}

/// The camera's intrinsics scaled to a `width × height` image (per axis:
/// pixel-corner origin makes it a multiplication).
pub fn intrinsics_for_size(k: &Intrinsics, width: u32, height: u32) -> Intrinsics {
    let sx = width as f64 / k.width.max(1) as f64;
    let sy = height as f64 / k.height.max(1) as f64;
    Intrinsics {
        width,
        height,
        fx: k.fx * sx,
        fy: k.fy * sy,
        cx: k.cx * sx,
        cy: k.cy * sy,
        distortion: k.distortion,
    }
}

/// Render the mesh in `caster` from `camera` into a depth or range map.
pub fn render_depth(caster: &RayCaster, camera: &Camera, options: &DepthMapOptions) -> DepthMap {
    let (w, h) = (options.width, options.height);
    let k = intrinsics_for_size(&camera.intrinsics, w, h);
    let world_from_cam = camera.cam_from_world.rotation.inverse();
    let origin = camera.position();
    // Per pixel: unit direction in the camera frame (None: distortion not invertible).
    let dir_in_cam = |x: u32, y: u32| -> Option<Vector3<f64>> {
        k.ray_dir_in_cam(&Point2::new(x as f64 + 0.5, y as f64 + 0.5))
            .map(|d| d.into_inner())
    };
    // Rows are rendered in bands of `TILE`, and a band's rays cast in
    // `TILE × TILE` tiles: neighbouring rays visit the same BVH nodes and
    // leaves, which then stay in cache.
    const TILE: usize = 8;
    let w = w as usize;
    let render_band = |y0: usize, band: &mut [f64]| {
        let rows = band.len() / w;
        let mut order = Vec::with_capacity(band.len());
        for tx in (0..w).step_by(TILE) {
            for y in 0..rows {
                for x in tx..(tx + TILE).min(w) {
                    order.push(y * w + x);
                }
            }
        }
        let dirs: Vec<Option<Vector3<f64>>> = order
            .iter()
            .map(|&i| dir_in_cam((i % w) as u32, (y0 + i / w) as u32))
            .collect();
        let rays: Vec<Ray> = dirs
            .iter()
            .map(|d| Ray {
                origin,
                dir: nalgebra::Unit::new_unchecked(world_from_cam * d.unwrap_or(Vector3::z())),
            })
            .collect();
        let hits = caster.closest_distances(&rays, options.max_range);
        for ((&i, hit), d) in order.iter().zip(hits).zip(&dirs) {
            band[i] = match (hit, d) {
                (Some(t), Some(d)) => match options.kind {
                    DepthKind::Range => t,
                    DepthKind::ZDepth => t * d.z,
                },
                _ => f64::INFINITY,
            };
        }
    };
    let mut map = DepthMap::background(w as u32, h);
    if w == 0 || h == 0 {
        return map;
    }
    if options.parallel {
        map.data
            .par_chunks_mut(w * TILE)
            .enumerate()
            .for_each(|(b, band)| render_band(b * TILE, band));
    } else {
        for (b, band) in map.data.chunks_mut(w * TILE).enumerate() {
            render_band(b * TILE, band);
        }
    }
    map
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::geometry::Rigid3;
    use crate::engine::mesh::Mesh;
    use nalgebra::Point3;

    fn quad(corners: [Point3<f64>; 4]) -> Mesh {
        Mesh::new(corners.to_vec(), vec![[0, 1, 2], [0, 2, 3]]).unwrap()
    }

    /// An axis-aligned box as 12 triangles.
    fn cube(min: Point3<f64>, max: Point3<f64>) -> Mesh {
        let mut p = Vec::new();
        for i in 0..8 {
            p.push(Point3::new(
                if i & 1 == 0 { min.x } else { max.x },
                if i & 2 == 0 { min.y } else { max.y },
                if i & 4 == 0 { min.z } else { max.z },
            ));
        }
        let faces = [
            [0, 1, 3, 2],
            [4, 6, 7, 5],
            [0, 4, 5, 1],
            [2, 3, 7, 6],
            [0, 2, 6, 4],
            [1, 5, 7, 3],
        ];
        let mut t = Vec::new();
        for f in faces {
            t.push([f[0], f[1], f[2]]);
            t.push([f[0], f[2], f[3]]);
        }
        Mesh::new(p, t).unwrap()
    }

    #[test]
    fn plane_at_known_distance() {
        // A large plane z = 5 seen by a camera at the origin looking down +z.
        let s = 100.0;
        let mesh = quad([
            Point3::new(-s, -s, 5.0),
            Point3::new(s, -s, 5.0),
            Point3::new(s, s, 5.0),
            Point3::new(-s, s, 5.0),
        ]);
        let caster = RayCaster::new(&mesh, &Default::default());
        let camera = Camera::new(Intrinsics::centred(640, 480, 500.0), Rigid3::identity());
        let z = render_depth(&caster, &camera, &DepthMapOptions::new(64, 48, DepthKind::ZDepth));
        assert_eq!((z.width(), z.height()), (64, 48));
        for (i, d) in z.data().iter().enumerate() {
            assert!((d - 5.0).abs() < 1e-5, "pixel {i}: {d}");
        }
        let r = render_depth(&caster, &camera, &DepthMapOptions::new(64, 48, DepthKind::Range));
        // Pixel (0, 0): centre (0.5, 0.5) of the 64×48 image, focal 50.
        let (nx, ny): (f64, f64) = ((0.5 - 32.0) / 50.0, (0.5 - 24.0) / 50.0);
        let expect = 5.0 * (1.0 + nx * nx + ny * ny).sqrt();
        assert!((r.get(0, 0) - expect).abs() < 1e-5, "{} vs {expect}", r.get(0, 0));
        // Range limit makes it background.
        let mut o = DepthMapOptions::new(8, 6, DepthKind::Range);
        o.max_range = 4.0;
        assert_eq!(render_depth(&caster, &camera, &o).foreground_count(), 0);
    }

    #[test]
    fn far_from_the_origin_as_precise() {
        let utm = Vector3::new(500_000.0, 5_000_000.0, 120.0);
        let s = 50.0;
        let mesh = quad([
            Point3::new(-s, -s, 5.0) + utm,
            Point3::new(s, -s, 5.0) + utm,
            Point3::new(s, s, 5.0) + utm,
            Point3::new(-s, s, 5.0) + utm,
        ]);
        let caster = RayCaster::new(&mesh, &Default::default());
        let camera = Camera::look_at(
            Intrinsics::centred(64, 48, 50.0),
            Point3::from(utm),
            Point3::from(utm + Vector3::new(0.0, 0.0, 1.0)),
            Vector3::y(),
        );
        let z = render_depth(&caster, &camera, &DepthMapOptions::new(32, 24, DepthKind::ZDepth));
        assert!(
            z.data().iter().all(|d| (d - 5.0).abs() < 1e-5),
            "{:?}",
            z.foreground_range()
        );
    }

    #[test]
    fn box_matches_brute_force() {
        let mesh = cube(Point3::new(-1.0, -0.5, -0.7), Point3::new(1.2, 0.8, 0.9));
        let caster = RayCaster::new(&mesh, &Default::default());
        let camera = Camera::look_at(
            Intrinsics::centred(320, 240, 300.0),
            Point3::new(3.0, -2.5, 4.0),
            Point3::new(0.1, 0.1, 0.0),
            Vector3::z(),
        );
        for kind in [DepthKind::ZDepth, DepthKind::Range] {
            for parallel in [false, true] {
                let mut o = DepthMapOptions::new(80, 60, kind);
                o.parallel = parallel;
                let map = render_depth(&caster, &camera, &o);
                let k = intrinsics_for_size(&camera.intrinsics, 80, 60);
                let small = Camera::new(k, camera.cam_from_world);
                let mut fg = 0;
                for y in 0..60 {
                    for x in 0..80 {
                        let ray = small
                            .ray_in_world(&Point2::new(x as f64 + 0.5, y as f64 + 0.5))
                            .unwrap();
                        // Brute force: every triangle, f64 Möller–Trumbore.
                        let t = (0..mesh.num_triangles())
                            .filter_map(|i| moller(&mesh.triangle(i), &ray))
                            .min_by(f64::total_cmp);
                        let want = t.map(|t| match kind {
                            DepthKind::Range => t,
                            DepthKind::ZDepth => small.depth_of(&ray.at(t)),
                        });
                        let got = map.get(x, y);
                        match want {
                            Some(w) => {
                                fg += 1;
                                assert!((got - w).abs() < 1e-5 * w, "({x},{y}) {got} vs {w}");
                            }
                            None => assert!(map.is_background(x, y), "({x},{y}) {got}"),
                        }
                    }
                }
                assert!(fg > 500 && fg < 4000, "{fg}");
                assert_eq!(map.foreground_count(), fg);
            }
        }
    }

    #[test]
    fn rotated_camera_and_empty_map() {
        // A camera looking down world −x at the wall x = −3, 4 away.
        let mesh = quad([
            Point3::new(-3.0, -10.0, -10.0),
            Point3::new(-3.0, 10.0, -10.0),
            Point3::new(-3.0, 10.0, 10.0),
            Point3::new(-3.0, -10.0, 10.0),
        ]);
        let caster = RayCaster::new(&mesh, &Default::default());
        let camera = Camera::look_at(
            Intrinsics::centred(100, 100, 80.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(-1.0, 0.0, 0.0),
            Vector3::z(),
        );
        let map = render_depth(&caster, &camera, &DepthMapOptions::new(10, 10, DepthKind::ZDepth));
        assert!(map.data().iter().all(|d| (d - 4.0).abs() < 1e-5));
        let (lo, hi) = map.foreground_range().unwrap();
        assert!((lo - 4.0).abs() < 1e-5 && (hi - 4.0).abs() < 1e-5);
        let away = Camera::look_at(
            camera.intrinsics,
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(5.0, 0.0, 0.0),
            Vector3::z(),
        );
        let map = render_depth(&caster, &away, &DepthMapOptions::new(10, 10, DepthKind::Range));
        assert_eq!(map.foreground_count(), 0);
        assert_eq!(map.foreground_range(), None);
        assert_eq!(
            render_depth(&caster, &camera, &DepthMapOptions::new(0, 5, DepthKind::Range))
                .data()
                .len(),
            0
        );
        assert!(DepthMap::new(2, 2, vec![0.0; 3]).is_none());
    }

    fn moller(tri: &[Point3<f64>; 3], ray: &Ray) -> Option<f64> {
        let [a, b, c] = *tri;
        let (e1, e2) = (b - a, c - a);
        let d = ray.dir.into_inner();
        let p = d.cross(&e2);
        let det = e1.dot(&p);
        if det.abs() < 1e-15 {
            return None;
        }
        let s = ray.origin - a;
        let u = s.dot(&p) / det;
        let q = s.cross(&e1);
        let v = d.dot(&q) / det;
        let t = e2.dot(&q) / det;
        (u >= 0.0 && v >= 0.0 && u + v <= 1.0 && t > 0.0).then_some(t)
    }
}
