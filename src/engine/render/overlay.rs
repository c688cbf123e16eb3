//! The mesh seen from a found camera, laid over the photo: how a user checks
//! a localization at a glance (buildings' outlines on the photo's).
//!
//! The mesh is ray cast from the camera on a grid of at most
//! `max_samples` pixels (a 1600×1200 photo is sampled at about a third of
//! its resolution by default), shaded with a head light (Lambert on the
//! triangle normal, two-sided: scanned meshes are not consistently wound),
//! blended with the photo at `opacity`, and its edges drawn over it:
//! silhouettes (mesh beside background), depth discontinuities (a jump in
//! inverse depth between neighbours that a plane would not make: on a plane
//! `1/z` is affine in the pixel coordinates, so its second difference is
//! zero however grazing the view) and creases (neighbouring normals more than
//! `crease_deg` apart). Each grid sample covers a block of output pixels
//! (nearest sample): edges are as thick as one sample.

use image::{Rgb, RgbImage};
use nalgebra::{Point2, Vector3};
use rayon::prelude::*;

use crate::engine::geometry::{Camera, Ray};
use crate::engine::mesh::RayCaster;
use crate::engine::mesh::depth::intrinsics_for_size;
use crate::engine::options::{self as opt, Checked};

/// Options of [`render_overlay`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OverlayOptions {
    /// Weight of the shaded mesh over the photo where the mesh is seen, 0–1.
    /// Default 0.5.
    pub opacity: f64,
    /// Colour of fully lit mesh. Default `[150, 200, 255]` (light blue: it
    /// stands out on stone and foliage alike).
    pub mesh_colour: [u8; 3],
    /// Share of the light that reaches surfaces facing away from the camera.
    /// Default 0.3.
    pub ambient: f64,
    /// Draw silhouettes, depth discontinuities and creases. Default true.
    pub edges: bool,
    /// Default `[255, 230, 0]` (yellow).
    pub edge_colour: [u8; 3],
    /// A depth discontinuity: the second difference of inverse depth across
    /// a sample exceeds this fraction of its inverse depth. Default 0.03.
    pub depth_edge: f64,
    /// A crease: neighbouring normals more than this apart, degrees. Default 40.
    pub crease_deg: f64,
    /// Ray cast at most this many samples; the photo's pixels share them.
    /// Default 200,000 (about 0.1 s on one core on a 150k-triangle site).
    pub max_samples: usize,
    /// Rows in parallel (rayon). Default true.
    pub parallel: bool,
}

impl Default for OverlayOptions {
    fn default() -> Self {
        Self {
            opacity: 0.5,
            mesh_colour: [150, 200, 255],
            ambient: 0.3,
            edges: true,
            edge_colour: [255, 230, 0],
            depth_edge: 0.03,
            crease_deg: 40.0,
            max_samples: 200_000,
            parallel: true,
        }
    }
}

impl OverlayOptions {
    /// Refuses an opacity or ambient share outside [0, 1], a negative or
    /// NaN depth edge, a crease angle outside [0°, 180°] and no sample.
    pub fn check(&self) -> Checked {
        opt::share("opacity", self.opacity)?;
        opt::share("ambient", self.ambient)?;
        opt::non_negative("depth_edge", self.depth_edge)?;
        opt::in_closed("crease_deg", self.crease_deg, 0.0, 180.0)?;
        opt::count_at_least("max_samples", self.max_samples, 1)
    }
}

/// Why no overlay was drawn.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RenderError {
    /// The camera is for an image of another shape than the photo (its
    /// intrinsics are scaled to the photo's size, which must keep the aspect
    /// within 1 %).
    #[error(
        "camera for a {camera_width}×{camera_height} image cannot be drawn on a {photo_width}×{photo_height} photo"
    )]
    SizeMismatch {
        camera_width: u32,
        camera_height: u32,
        photo_width: u32,
        photo_height: u32,
    },
}

/// What one grid sample saw.
#[derive(Clone, Copy, Debug, Default)]
struct Sample {
    hit: bool,
    /// Head-light shade, 0–1.
    shade: f32,
    /// Inverse camera z-depth.
    inv_z: f32,
    /// Unit normal turned towards the camera.
    normal: [f32; 3],
}

/// The shaded mesh and its edges on a `width × height` grid.
struct Shading {
    width: usize,
    height: usize,
    samples: Vec<Sample>,
    edges: Vec<bool>,
}

fn grid_size(width: u32, height: u32, max_samples: usize) -> (u32, u32) {
    let pixels = width as f64 * height as f64;
    let s = (max_samples.max(1) as f64 / pixels).sqrt().min(1.0);
    let gw = ((width as f64 * s).round() as u32).clamp(1, width);
    let gh = ((height as f64 * s).round() as u32).clamp(1, height);
    (gw, gh)
}

fn shade(caster: &RayCaster, camera: &Camera, width: u32, height: u32, options: &OverlayOptions) -> Shading {
    let k = intrinsics_for_size(&camera.intrinsics, width, height);
    let world_from_cam = camera.cam_from_world.rotation.inverse();
    let origin = camera.position();
    let mesh = caster.mesh();
    let ambient = options.ambient.clamp(0.0, 1.0);
    let render_row = |y: usize, row: &mut [Sample]| {
        for (x, out) in row.iter_mut().enumerate() {
            let Some(dir_in_cam) = k.ray_dir_in_cam(&Point2::new(x as f64 + 0.5, y as f64 + 0.5)) else {
                continue;
            };
            let dir = world_from_cam * dir_in_cam.into_inner();
            let ray = Ray {
                origin,
                dir: nalgebra::Unit::new_unchecked(dir),
            };
            let Some(hit) = caster.closest_hit(&ray, f64::INFINITY) else {
                continue;
            };
            let mut n: Vector3<f64> = mesh.triangle_normal(hit.triangle as usize);
            if n.dot(&dir) > 0.0 {
                n = -n;
            }
            let lambert = (-n.dot(&dir)).clamp(0.0, 1.0);
            let z = hit.distance * dir_in_cam.z;
            *out = Sample {
                hit: true,
                shade: (ambient + (1.0 - ambient) * lambert) as f32,
                inv_z: if z > 0.0 { (1.0 / z) as f32 } else { 0.0 },
                normal: [n.x as f32, n.y as f32, n.z as f32],
            };
        }
    };
    let (w, h) = (width as usize, height as usize);
    let mut samples = vec![Sample::default(); w * h];
    if options.parallel {
        samples
            .par_chunks_mut(w)
            .enumerate()
            .for_each(|(y, row)| render_row(y, row));
    } else {
        for (y, row) in samples.chunks_mut(w).enumerate() {
            render_row(y, row);
        }
    }
    let edges = if options.edges {
        find_edges(&samples, w, h, options)
    } else {
        vec![false; w * h]
    };
    Shading {
        width: w,
        height: h,
        samples,
        edges,
    }
}

/// Silhouettes, depth discontinuities and creases (module docs); each is
/// marked on the nearer side, one sample wide.
fn find_edges(s: &[Sample], w: usize, h: usize, options: &OverlayOptions) -> Vec<bool> {
    let cos_crease = options.crease_deg.to_radians().cos() as f32;
    let ratio = options.depth_edge as f32;
    let at = |x: usize, y: usize| &s[y * w + x];
    let dot = |a: &Sample, b: &Sample| {
        a.normal[0] * b.normal[0] + a.normal[1] * b.normal[1] + a.normal[2] * b.normal[2]
    };
    let mut edges = vec![false; w * h];
    for y in 0..h {
        for x in 0..w {
            let p = at(x, y);
            if !p.hit {
                continue;
            }
            let mut edge = false;
            // Each axis: the neighbours before and after, where they exist.
            for (before, after) in [
                ((x > 0).then(|| at(x - 1, y)), (x + 1 < w).then(|| at(x + 1, y))),
                ((y > 0).then(|| at(x, y - 1)), (y + 1 < h).then(|| at(x, y + 1))),
            ] {
                for q in [before, after].into_iter().flatten() {
                    // Silhouette: mesh beside background.
                    edge |= !q.hit;
                }
                if let (Some(o), Some(q)) = (before, after)
                    && o.hit
                    && q.hit
                {
                    // A jump a plane would not make, marked on the near side
                    // (the far side's sample is the smallest inverse depth).
                    let d2 = o.inv_z - 2.0 * p.inv_z + q.inv_z;
                    edge |= d2.abs() > ratio * p.inv_z && p.inv_z > o.inv_z.min(q.inv_z);
                }
                if let Some(q) = after
                    && q.hit
                {
                    edge |= dot(p, q) < cos_crease;
                }
            }
            edges[y * w + x] = edge;
        }
    }
    edges
}

/// The photo with the mesh seen from `camera` shaded over it at
/// `options.opacity` and the mesh's edges drawn (module docs). `camera` is
/// the found camera at the photo's resolution (another resolution of the same
/// aspect is scaled).
pub fn render_overlay(
    photo: &RgbImage,
    camera: &Camera,
    caster: &RayCaster,
    options: &OverlayOptions,
) -> Result<RgbImage, RenderError> {
    let (pw, ph) = photo.dimensions();
    let k = &camera.intrinsics;
    let mismatch = || RenderError::SizeMismatch {
        camera_width: k.width,
        camera_height: k.height,
        photo_width: pw,
        photo_height: ph,
    };
    if pw == 0 || ph == 0 {
        return if k.width == 0 || k.height == 0 {
            Ok(photo.clone())
        } else {
            Err(mismatch())
        };
    }
    if k.width == 0 || k.height == 0 {
        return Err(mismatch());
    }
    let photo_aspect = pw as f64 / ph as f64;
    let camera_aspect = k.width as f64 / k.height as f64;
    if (photo_aspect / camera_aspect - 1.0).abs() > 0.01 {
        return Err(mismatch());
    }
    let (gw, gh) = grid_size(pw, ph, options.max_samples);
    let shading = shade(caster, camera, gw, gh, options);
    let alpha = options.opacity.clamp(0.0, 1.0) as f32;
    let tint = options.mesh_colour.map(|c| c as f32);
    let edge = Rgb(options.edge_colour);
    let (sx, sy) = (
        shading.width as f64 / pw as f64,
        shading.height as f64 / ph as f64,
    );
    let compose_row = |y: usize, row: &mut [u8]| {
        let gy = (((y as f64 + 0.5) * sy) as usize).min(shading.height - 1);
        for (x, px) in row.chunks_exact_mut(3).enumerate() {
            let gx = (((x as f64 + 0.5) * sx) as usize).min(shading.width - 1);
            let i = gy * shading.width + gx;
            if shading.edges[i] {
                px.copy_from_slice(&edge.0);
                continue;
            }
            let s = &shading.samples[i];
            if !s.hit {
                continue;
            }
            for c in 0..3 {
                let mesh = tint[c] * s.shade;
                let v = (1.0 - alpha) * px[c] as f32 + alpha * mesh;
                px[c] = v.round().clamp(0.0, 255.0) as u8;
            }
        }
    };
    let mut out = photo.clone();
    let stride = pw as usize * 3;
    if options.parallel {
        out.par_chunks_mut(stride)
            .enumerate()
            .for_each(|(y, row)| compose_row(y, row));
    } else {
        for (y, row) in out.chunks_mut(stride).enumerate() {
            compose_row(y, row);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::geometry::Intrinsics;
    use crate::engine::mesh::Mesh;
    use nalgebra::Point3;

    /// A ground plane and a box standing on it, seen from the front.
    fn scene() -> (RayCaster, Camera) {
        let mut p = vec![
            Point3::new(-50.0, -50.0, 0.0),
            Point3::new(50.0, -50.0, 0.0),
            Point3::new(50.0, 50.0, 0.0),
            Point3::new(-50.0, 50.0, 0.0),
        ];
        let mut t = vec![[0, 1, 2], [0, 2, 3]];
        let (lo, hi) = (Point3::new(-2.0, 8.0, 0.0), Point3::new(2.0, 12.0, 3.0));
        for i in 0..8 {
            p.push(Point3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            ));
        }
        for f in [
            [0, 1, 3, 2],
            [4, 6, 7, 5],
            [0, 4, 5, 1],
            [2, 3, 7, 6],
            [0, 2, 6, 4],
            [1, 5, 7, 3],
        ] {
            let f = f.map(|v| v + 4);
            t.push([f[0], f[1], f[2]]);
            t.push([f[0], f[2], f[3]]);
        }
        let caster = RayCaster::new(&Mesh::new(p, t).unwrap(), &Default::default());
        let camera = Camera::look_at(
            Intrinsics::centred(320, 240, 260.0),
            Point3::new(3.0, -2.0, 2.5),
            Point3::new(0.0, 10.0, 1.5),
            Vector3::z(),
        );
        (caster, camera)
    }

    fn photo(w: u32, h: u32) -> RgbImage {
        RgbImage::from_fn(w, h, |x, y| Rgb([(x % 256) as u8, (y % 256) as u8, 40]))
    }

    #[test]
    fn mesh_pixels_change_sky_pixels_do_not_and_edges_are_drawn() {
        let (caster, camera) = scene();
        let img = photo(320, 240);
        let o = OverlayOptions {
            max_samples: usize::MAX,
            ..Default::default()
        };
        let out = render_overlay(&img, &camera, &caster, &o).unwrap();
        assert_eq!(out.dimensions(), (320, 240));
        let (mut changed, mut edges, mut same_sky, mut sky) = (0, 0, 0, 0);
        for y in 0..240 {
            for x in 0..320 {
                let ray = camera
                    .ray_in_world(&Point2::new(x as f64 + 0.5, y as f64 + 0.5))
                    .unwrap();
                let hit = caster.closest_hit(&ray, f64::INFINITY).is_some();
                let (a, b) = (img.get_pixel(x, y), out.get_pixel(x, y));
                if *b == Rgb(o.edge_colour) {
                    edges += 1;
                    assert!(hit, "an edge on background at ({x}, {y})");
                } else if hit {
                    changed += (a != b) as usize;
                    assert_ne!(a, b, "mesh pixel ({x}, {y}) unchanged");
                } else {
                    sky += 1;
                    same_sky += (a == b) as usize;
                }
            }
        }
        assert!(changed > 20_000, "{changed}");
        assert!(sky > 5_000 && same_sky == sky, "{same_sky} of {sky}");
        // The horizon (silhouette of the ground), the box's outline and its
        // vertical crease: a few hundred to a few thousand samples.
        assert!(edges > 300 && edges < 8_000, "{edges}");

        // The box's outline: its top front edge (above eye level, against the
        // sky) is drawn.
        let top = camera.project(&Point3::new(0.0, 8.0, 3.0)).unwrap();
        let near_top = (-2..=2)
            .flat_map(|dy| (-2..=2).map(move |dx| (dx, dy)))
            .any(|(dx, dy)| {
                let (x, y) = ((top.x as i64 + dx) as u32, (top.y as i64 + dy) as u32);
                *out.get_pixel(x, y) == Rgb(o.edge_colour)
            });
        assert!(near_top, "no edge near {top}");
        // Without edges nothing is drawn in the edge colour.
        let plain = render_overlay(&img, &camera, &caster, &OverlayOptions { edges: false, ..o }).unwrap();
        assert!(plain.pixels().all(|p| *p != Rgb(o.edge_colour)));
    }

    #[test]
    fn planes_have_no_edges_however_grazing() {
        // Only a ground plane, seen almost edge on: no depth edges on it,
        // only the horizon (its far side's silhouette).
        let ground = Mesh::new(
            vec![
                Point3::new(-50.0, -50.0, 0.0),
                Point3::new(50.0, -50.0, 0.0),
                Point3::new(50.0, 50.0, 0.0),
                Point3::new(-50.0, 50.0, 0.0),
            ],
            vec![[0, 1, 2], [0, 2, 3]],
        )
        .unwrap();
        let caster = RayCaster::new(&ground, &Default::default());
        let camera = Camera::look_at(
            Intrinsics::centred(320, 240, 260.0),
            Point3::new(0.0, -45.0, 0.3),
            Point3::new(0.0, 0.0, 0.0),
            Vector3::z(),
        );
        let s = shade(&caster, &camera, 320, 240, &OverlayOptions::default());
        let hits = s.samples.iter().filter(|p| p.hit).count();
        assert!(hits > 320 * 100, "{hits}");
        for y in 0..240usize {
            for x in 0..320usize {
                let near_horizon = (y.saturating_sub(1)..=(y + 1).min(239))
                    .any(|yy| (0..320).any(|xx| !s.samples[yy * 320 + xx].hit));
                assert!(!s.edges[y * 320 + x] || near_horizon, "edge at ({x}, {y})");
            }
        }
        assert!(s.edges.iter().filter(|&&e| e).count() >= 320);
    }

    #[test]
    fn reduced_resolution_and_sizes() {
        let (caster, camera) = scene();
        assert_eq!(grid_size(1600, 1200, 200_000), (516, 387));
        assert_eq!(grid_size(100, 50, 1_000_000), (100, 50));
        // The camera at half the photo's resolution is scaled up to it.
        let img = photo(640, 480);
        let small = OverlayOptions {
            max_samples: 10_000,
            ..Default::default()
        };
        let out = render_overlay(&img, &camera, &caster, &small).unwrap();
        assert_eq!(out.dimensions(), (640, 480));
        let full = render_overlay(&img, &camera.scaled(2.0), &caster, &small).unwrap();
        assert_eq!(out, full);
        assert!(out.pixels().zip(img.pixels()).filter(|(a, b)| a != b).count() > 50_000);
        // Serial and parallel agree.
        let serial = render_overlay(
            &img,
            &camera,
            &caster,
            &OverlayOptions {
                parallel: false,
                ..small
            },
        )
        .unwrap();
        assert_eq!(out, serial);
        // Another aspect is refused.
        let r = render_overlay(&photo(640, 360), &camera, &caster, &small);
        assert!(
            matches!(
                r,
                Err(RenderError::SizeMismatch {
                    photo_height: 360,
                    ..
                })
            ),
            "{r:?}"
        );
        let r = render_overlay(&RgbImage::new(0, 0), &camera, &caster, &small);
        assert!(
            matches!(r, Err(RenderError::SizeMismatch { photo_width: 0, .. })),
            "{r:?}"
        );
    }
}
