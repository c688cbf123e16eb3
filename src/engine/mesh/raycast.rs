//! Ray casting onto a mesh through GAIL's own 8-wide BVH ([`super::bvh`]).
//!
//! The BVH is f32. To keep a site in UTM coordinates as precise as one at the
//! origin, it is built about the mesh centroid: rays are recentred in f64
//! before they are narrowed to f32, and the hit found in f32 is re-intersected
//! in f64 against the original triangle, so distances and points come back at
//! f64 precision.

use nalgebra::{Point3, Vector3};
use rayon::prelude::*;

use super::Mesh;
use super::bvh::{BuildParams, Bvh8, RayF32};
use crate::engine::features::simd::Level;
use crate::engine::geometry::Ray;
use crate::engine::options::Checked;

/// How much effort goes into the BVH.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum BuildQuality {
    /// SAH over 8 bins: the quickest build.
    Fast,
    /// The default: SAH over 16 bins.
    #[default]
    Medium,
    /// SAH over 32 bins: the slowest build (on the bench terrains it casts no
    /// faster than 16; meshes of very uneven triangles may gain).
    Slow,
}

/// Options of [`RayCaster::new`].
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct RayCasterOptions {
    /// How hard the BVH build searches for good splits (default 16 SAH bins).
    pub quality: BuildQuality,
}

impl RayCasterOptions {
    /// Every [`BuildQuality`] builds: nothing to refuse (here for the
    /// rule that every options struct has its check).
    pub fn check(&self) -> Checked {
        Ok(())
    }
}

/// Where a ray met the mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Distance along the (unit) ray direction.
    pub distance: f64,
    /// Index of the triangle in the mesh.
    pub triangle: u32,
    /// Barycentric weights `(u, v)` of the triangle's second and third corners:
    /// `point = (1 − u − v)·a + u·b + v·c`.
    pub barycentric: [f64; 2],
    /// The hit point, in the mesh's frame (re-intersected in f64).
    pub point_in_world: Point3<f64>,
}

/// A mesh indexed for ray casting. Keeps its own copy of the geometry.
pub struct RayCaster {
    /// The BVH over the triangles recentred on `centre`, in f32.
    bvh: Bvh8,
    /// The mesh in f64 (for exact re-intersection).
    mesh: Mesh,
    centre: Point3<f64>,
    /// Instruction set of the traversal (the best this CPU has).
    level: Level,
}

impl std::fmt::Debug for RayCaster {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RayCaster")
            .field("triangles", &self.mesh.num_triangles())
            .field("centre", &self.centre)
            .field("level", &self.level)
            .finish()
    }
}

fn to_f32(v: Vector3<f64>) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

impl RayCaster {
    /// Builds the BVH of `mesh` (in parallel on the rayon pool) and keeps a
    /// copy of the mesh for the f64 re-intersections.
    pub fn new(mesh: &Mesh, options: &RayCasterOptions) -> Self {
        let centre = mesh.bounds().centre();
        let centre = if centre.coords.iter().all(|c| c.is_finite()) {
            centre
        } else {
            Point3::origin()
        };
        let local: Vec<[[f32; 3]; 3]> = (0..mesh.num_triangles())
            .into_par_iter()
            .with_min_len(4096)
            .map(|i| {
                let [a, b, c] = mesh.triangle(i);
                // No ray meets a triangle of zero area exactly (f64 says
                // so): leave it out rather than let f32 find it by rounding.
                if (b - a).cross(&(c - a)) == Vector3::zeros() {
                    return [[f32::NAN; 3]; 3];
                }
                [a, b, c].map(|p| to_f32(p - centre))
            })
            .collect();
        let bins = match options.quality {
            BuildQuality::Fast => 8,
            BuildQuality::Medium => 16,
            BuildQuality::Slow => 32,
        };
        let bvh = Bvh8::build(
            &local,
            &BuildParams {
                bins,
                ..Default::default()
            },
        );
        Self {
            bvh,
            mesh: mesh.clone(),
            centre,
            level: super::bvh::best_level(),
        }
    }

    /// The same caster with traversal forced down to `level` (tests compare
    /// the scalar fallback with the SIMD path).
    #[cfg(test)]
    fn with_level(mut self, level: Level) -> Self {
        self.level = level;
        self
    }

    /// The mesh it casts onto.
    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }

    fn local_ray(&self, ray: &Ray, t_max: f64) -> (RayF32, f32) {
        let origin = to_f32(ray.origin - self.centre);
        let dir = to_f32(ray.dir.into_inner());
        // f32 traversal may place the hit a hair beyond t_max; exact f64
        // re-intersection decides, so give the traversal a little slack.
        let t_max = if t_max.is_finite() {
            (t_max * (1.0 + 1e-5)) as f32
        } else {
            f32::INFINITY
        };
        (RayF32::new(origin, dir), t_max)
    }

    /// The first surface along `ray` within distance `t_max` (`f64::INFINITY` for none).
    pub fn closest_hit(&self, ray: &Ray, t_max: f64) -> Option<Hit> {
        if self.bvh.is_empty() {
            return None;
        }
        let (local, t_max_f32) = self.local_ray(ray, t_max);
        let found = self.bvh.closest(self.level, &local, t_max_f32)?;
        self.refine(ray, found, t_max)
    }

    /// The f64 hit of the triangle the f32 traversal found at `t`.
    #[inline]
    fn refine(&self, ray: &Ray, (t, triangle): (f32, u32), t_max: f64) -> Option<Hit> {
        let found = self.exact_hit(ray, triangle).unwrap_or_else(|| {
            // Grazing hit that f64 calls a miss by a rounding error: trust f32's
            // distance but report the point on the ray.
            let distance = t as f64;
            Hit {
                distance,
                triangle,
                barycentric: [0.0, 0.0],
                point_in_world: ray.at(distance),
            }
        });
        (found.distance <= t_max).then_some(found)
    }

    /// Whether anything lies along `ray` within `t_max` (occlusion test).
    pub fn any_hit(&self, ray: &Ray, t_max: f64) -> bool {
        if self.bvh.is_empty() {
            return false;
        }
        let (local, t_max_f32) = self.local_ray(ray, t_max);
        let tmax = t_max.min(f64::MAX);
        self.bvh.any(self.level, &local, t_max_f32, &mut |t, id| {
            // Confirm near the bound in f64 so `t_max` is honoured exactly.
            if (t as f64) > tmax * (1.0 - 1e-5) {
                matches!(self.exact_hit(ray, id), Some(h) if h.distance <= tmax)
            } else {
                true
            }
        })
    }

    /// Closest hits of many rays, in parallel (rayon). Each thread traverses
    /// a run of rays in f32 first and re-intersects them in f64 after, so the
    /// f64 mesh is fetched for many rays at once (the fetches overlap).
    pub fn closest_hits(&self, rays: &[Ray], t_max: f64) -> Vec<Option<Hit>> {
        if self.bvh.is_empty() {
            return vec![None; rays.len()];
        }
        const RUN: usize = 64;
        let mut out = vec![None; rays.len()];
        out.par_chunks_mut(RUN)
            .zip(rays.par_chunks(RUN))
            .with_min_len(4)
            .for_each(|(out, rays)| {
                let mut local = [RayF32::new([0.0; 3], [0.0, 0.0, 1.0]); RUN];
                let mut t_max_f32 = f32::INFINITY;
                for (l, r) in local.iter_mut().zip(rays) {
                    (*l, t_max_f32) = self.local_ray(r, t_max);
                }
                let mut found = Vec::with_capacity(RUN);
                self.bvh
                    .closest_many(self.level, &local[..rays.len()], t_max_f32, &mut found);
                for ((o, r), f) in out.iter_mut().zip(rays).zip(found) {
                    *o = f.and_then(|f| self.refine(r, f, t_max));
                }
            });
        out
    }

    /// Distances to the closest hits of many rays, on the calling thread, as
    /// depth maps need them: from the f32 traversal alone (no f64
    /// re-intersection, which would fetch the f64 mesh), so the relative
    /// error is about 1e-6 of the distance; rays are recentred first, so this
    /// holds wherever the site is.
    pub fn closest_distances(&self, rays: &[Ray], t_max: f64) -> Vec<Option<f64>> {
        if self.bvh.is_empty() {
            return vec![None; rays.len()];
        }
        let mut t_max_f32 = f32::INFINITY;
        let local: Vec<RayF32> = rays
            .iter()
            .map(|r| {
                let (l, t) = self.local_ray(r, t_max);
                t_max_f32 = t;
                l
            })
            .collect();
        let mut hits = Vec::with_capacity(rays.len());
        self.bvh.closest_many(self.level, &local, t_max_f32, &mut hits);
        hits.into_iter()
            .map(|h| {
                let t = h?.0 as f64;
                (t <= t_max).then_some(t)
            })
            .collect()
    }

    /// Möller–Trumbore in f64 against the original triangle (recentred too,
    /// so precision does not depend on where the site is).
    fn exact_hit(&self, ray: &Ray, triangle: u32) -> Option<Hit> {
        let [a, b, c] = self.mesh.triangle(triangle as usize);
        let (a, b, c) = (a - self.centre, b - self.centre, c - self.centre);
        let origin = ray.origin - self.centre;
        let dir = ray.dir.into_inner();
        let e1 = b - a;
        let e2 = c - a;
        let p = dir.cross(&e2);
        let det = e1.dot(&p);
        let scale = e1.norm() * e2.norm();
        if det.abs() <= 1e-14 * scale {
            return None;
        }
        let inv = 1.0 / det;
        let s = origin - a;
        let u = s.dot(&p) * inv;
        let q = s.cross(&e1);
        let v = dir.dot(&q) * inv;
        let t = e2.dot(&q) * inv;
        const EPS: f64 = 1e-9;
        if u < -EPS || v < -EPS || u + v > 1.0 + EPS || t < 0.0 {
            return None;
        }
        Some(Hit {
            distance: t,
            triangle,
            barycentric: [u, v],
            point_in_world: ray.at(t),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A unit-spaced grid of `n × n` quads in the plane z = 0, offset by `at`.
    fn grid(n: u32, at: Vector3<f64>) -> Mesh {
        let mut p = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                p.push(Point3::new(i as f64, j as f64, 0.0) + at);
            }
        }
        let mut t = Vec::new();
        for j in 0..n {
            for i in 0..n {
                let k = j * (n + 1) + i;
                t.push([k, k + 1, k + n + 2]);
                t.push([k, k + n + 2, k + n + 1]);
            }
        }
        Mesh::new(p, t).unwrap()
    }

    /// Brute-force closest hit over every triangle, f64.
    fn brute(caster: &RayCaster, ray: &Ray) -> Option<f64> {
        (0..caster.mesh.num_triangles() as u32)
            .filter_map(|i| caster.exact_hit(ray, i))
            .map(|h| h.distance)
            .min_by(f64::total_cmp)
    }

    #[test]
    fn hits_a_plane_where_it_should() {
        let caster = RayCaster::new(&grid(10, Vector3::zeros()), &Default::default());
        let ray = Ray::new(Point3::new(3.25, 4.5, 7.0), -Vector3::z());
        let hit = caster.closest_hit(&ray, f64::INFINITY).unwrap();
        assert!((hit.distance - 7.0).abs() < 1e-12);
        assert!((hit.point_in_world - Point3::new(3.25, 4.5, 0.0)).norm() < 1e-12);
        // Barycentrics reproduce the point.
        let [a, b, c] = caster.mesh.triangle(hit.triangle as usize);
        let [u, v] = hit.barycentric;
        let p = a.coords * (1.0 - u - v) + b.coords * u + c.coords * v;
        assert!((p - hit.point_in_world.coords).norm() < 1e-12);
        assert!(caster.closest_hit(&ray, 6.9).is_none());
        assert!(caster.any_hit(&ray, 7.1));
        assert!(!caster.any_hit(&ray, 6.9));
        let away = Ray::new(Point3::new(3.25, 4.5, 7.0), Vector3::z());
        assert!(caster.closest_hit(&away, f64::INFINITY).is_none());
        assert!(!caster.any_hit(&away, f64::INFINITY));
    }

    #[test]
    fn empty_mesh_never_hits() {
        let caster = RayCaster::new(&Mesh::default(), &Default::default());
        let ray = Ray::new(Point3::origin(), Vector3::z());
        assert!(caster.closest_hit(&ray, f64::INFINITY).is_none());
        assert!(!caster.any_hit(&ray, f64::INFINITY));
    }

    #[test]
    fn far_from_the_origin_casts_as_precisely_as_at_it() {
        // A site at UTM-like coordinates: 500 km east, 5000 km north. f32
        // carries ~0.5 m there; recentring keeps millimetres exact.
        let utm = Vector3::new(500_000.0, 5_000_000.0, 120.0);
        let near = RayCaster::new(&grid(20, Vector3::zeros()), &Default::default());
        let far = RayCaster::new(&grid(20, utm), &Default::default());
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for _ in 0..500 {
            let target = Vector3::new(rng.random_range(0.5..19.5), rng.random_range(0.5..19.5), 0.0);
            let origin = Vector3::new(rng.random_range(-5.0..25.0), rng.random_range(-5.0..25.0), 30.0);
            let r_near = Ray::new(Point3::from(origin), target - origin);
            let r_far = Ray::new(Point3::from(origin + utm), target - origin);
            let a = near.closest_hit(&r_near, f64::INFINITY).unwrap();
            let b = far.closest_hit(&r_far, f64::INFINITY).unwrap();
            assert!(
                (a.distance - b.distance).abs() < 1e-6,
                "{} vs {}",
                a.distance,
                b.distance
            );
            assert!((b.point_in_world - (Point3::from(target) + utm)).norm() < 1e-6);
        }
    }

    #[test]
    fn batch_matches_single() {
        let caster = RayCaster::new(&grid(8, Vector3::zeros()), &Default::default());
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let rays: Vec<Ray> = (0..2000)
            .map(|_| {
                let o = Point3::new(rng.random_range(-2.0..10.0), rng.random_range(-2.0..10.0), 5.0);
                Ray::new(
                    o,
                    Vector3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), -1.0),
                )
            })
            .collect();
        let batch = caster.closest_hits(&rays, f64::INFINITY);
        for (r, h) in rays.iter().zip(&batch) {
            assert_eq!(*h, caster.closest_hit(r, f64::INFINITY));
        }
        assert!(batch.iter().any(|h| h.is_some()) && batch.iter().any(|h| h.is_none()));
    }

    /// Triangles of a random soup around the origin (a few degenerate ones:
    /// collinear, repeated corners).
    fn soup(rng: &mut ChaCha8Rng, n: u32, at: Vector3<f64>) -> Mesh {
        let mut p = Vec::new();
        let mut t = Vec::new();
        let mut r = |a: f64| rng.random_range(-a..a);
        for i in 0..n {
            let c = Vector3::new(r(5.0), r(5.0), r(5.0));
            let corners = [0, 1, 2].map(|_| c + Vector3::new(r(1.0), r(1.0), r(1.0)));
            let corners = match i % 10 {
                // Collinear corners (along x, so exactly collinear in f64).
                7 => [
                    corners[0],
                    corners[0] + Vector3::x() * 0.7,
                    corners[0] + Vector3::x() * 1.9,
                ],
                // A repeated corner.
                8 => [corners[0], corners[1], corners[1]],
                _ => corners,
            };
            for q in corners {
                p.push(Point3::from(q + at));
            }
            t.push([3 * i, 3 * i + 1, 3 * i + 2]);
        }
        Mesh::new(p, t).unwrap()
    }

    fn random_ray(rng: &mut ChaCha8Rng, at: Vector3<f64>) -> Ray {
        let o = Point3::new(
            rng.random_range(-8.0..8.0),
            rng.random_range(-8.0..8.0),
            rng.random_range(-8.0..8.0),
        );
        let mut d = Vector3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        // Axis-parallel directions now and then (zero components, either sign).
        if rng.random_bool(0.15) {
            d[rng.random_range(0..3)] = if rng.random_bool(0.5) { 0.0 } else { -0.0 };
        }
        Ray::new(o + at, d)
    }

    /// Our closest distance and brute force's agree (hit or miss, and distance).
    fn assert_agrees(caster: &RayCaster, ray: &Ray) -> Result<(), TestCaseError> {
        let truth = brute(caster, ray);
        for level in [Level::Scalar, caster.level] {
            let c = RayCaster {
                level,
                ..clone_caster(caster)
            };
            let ours = c.closest_hit(ray, f64::INFINITY).map(|h| h.distance);
            match (ours, truth) {
                (Some(a), Some(b)) => prop_assert!((a - b).abs() < 1e-4 * (1.0 + b), "{level:?}: {a} vs {b}"),
                (None, None) => {}
                (a, b) => prop_assert!(false, "{level:?}: ours {a:?} truth {b:?}"),
            }
            prop_assert_eq!(c.any_hit(ray, f64::INFINITY), truth.is_some());
            if let Some(b) = truth {
                prop_assert!(c.any_hit(ray, b * (1.0 + 1e-9) + 1e-9));
                let d = c.closest_distances(std::slice::from_ref(ray), f64::INFINITY)[0].unwrap();
                prop_assert!((d - b).abs() < 1e-4 * (1.0 + b), "{d} vs {b}");
            }
        }
        Ok(())
    }

    fn clone_caster(c: &RayCaster) -> RayCaster {
        RayCaster {
            bvh: c.bvh.clone(),
            mesh: c.mesh.clone(),
            centre: c.centre,
            level: c.level,
        }
    }

    #[test]
    fn scalar_fallback_matches_simd() {
        let mut rng = ChaCha8Rng::seed_from_u64(21);
        let caster = RayCaster::new(&soup(&mut rng, 2000, Vector3::zeros()), &Default::default());
        let scalar = clone_caster(&caster).with_level(Level::Scalar);
        for _ in 0..3000 {
            let ray = random_ray(&mut rng, Vector3::zeros());
            let (a, b) = (
                caster.closest_hit(&ray, f64::INFINITY),
                scalar.closest_hit(&ray, f64::INFINITY),
            );
            match (a, b) {
                (Some(a), Some(b)) => assert!((a.distance - b.distance).abs() < 1e-9 * (1.0 + a.distance)),
                (None, None) => {}
                (a, b) => panic!("simd {a:?} scalar {b:?}"),
            }
        }
    }

    #[test]
    fn rays_through_vertices_and_along_edges_hit_a_closed_grid() {
        // Aimed exactly at grid vertices and edge midpoints (shared by two or
        // six triangles), straight down and oblique: every one must hit, at
        // brute force's distance.
        let caster = RayCaster::new(&grid(16, Vector3::zeros()), &Default::default());
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        for level in [Level::Scalar, caster.level] {
            let c = clone_caster(&caster).with_level(level);
            for i in 1..16 {
                for j in 1..16 {
                    for target in [
                        Point3::new(i as f64, j as f64, 0.0),
                        Point3::new(i as f64 + 0.5, j as f64, 0.0),
                        Point3::new(i as f64, j as f64 + 0.5, 0.0),
                        Point3::new(i as f64 + 0.5, j as f64 + 0.5, 0.0),
                    ] {
                        let from = [
                            target + Vector3::new(0.0, 0.0, 3.0),
                            target
                                + Vector3::new(rng.random_range(-4.0..4.0), rng.random_range(-4.0..4.0), 5.0),
                        ];
                        for o in from {
                            let ray = Ray::new(o, target - o);
                            let hit = c
                                .closest_hit(&ray, f64::INFINITY)
                                .expect("a grid vertex or edge is hit");
                            assert!((hit.point_in_world - target).norm() < 1e-9, "{level:?}");
                            assert!(c.any_hit(&ray, f64::INFINITY));
                        }
                    }
                }
            }
            // In the plane of the grid, along an edge line: no triangle faces the ray.
            let along = Ray::new(Point3::new(-1.0, 3.0, 0.0), Vector3::x());
            assert_eq!(
                c.closest_hit(&along, f64::INFINITY).map(|h| h.distance),
                brute(&c, &along)
            );
        }
    }

    #[test]
    fn degenerate_triangles_are_never_hit() {
        // A mesh of only degenerate triangles (collinear, repeated corners).
        let p = vec![
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(2.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
        ];
        let mesh = Mesh::new(p, vec![[0, 1, 2], [0, 3, 3], [1, 1, 1]]).unwrap();
        let caster = RayCaster::new(&mesh, &Default::default());
        for o in [
            Point3::new(1.0, 0.0, 1.0),
            Point3::new(0.0, 0.5, 1.0),
            Point3::new(0.5, 0.0, 1.0),
        ] {
            let ray = Ray::new(o, -Vector3::z());
            assert!(caster.closest_hit(&ray, f64::INFINITY).is_none());
            assert!(!caster.any_hit(&ray, f64::INFINITY));
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]
        #[test]
        fn agrees_with_brute_force_with_degenerates(seed in 0u64..1000, n in 1u32..400) {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let caster = RayCaster::new(&soup(&mut rng, n, Vector3::zeros()), &Default::default());
            for _ in 0..40 {
                let ray = random_ray(&mut rng, Vector3::zeros());
                assert_agrees(&caster, &ray)?;
            }
        }

        #[test]
        fn agrees_with_brute_force_far_from_the_origin(seed in 0u64..1000, e in -6.5f64..6.5, n in -6.5f64..6.5) {
            // Anywhere on Earth in UTM-like coordinates (up to ~3e6 m).
            let at = Vector3::new(e.signum() * 10f64.powf(e.abs()), n.signum() * 10f64.powf(n.abs()), 250.0);
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let caster = RayCaster::new(&soup(&mut rng, 200, at), &Default::default());
            for _ in 0..40 {
                let ray = random_ray(&mut rng, at);
                assert_agrees(&caster, &ray)?;
            }
        }

        #[test]
        fn empty_and_tiny_meshes(seed in 0u64..1000, n in 0u32..6) {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mesh = if n == 0 { Mesh::default() } else { soup(&mut rng, n, Vector3::zeros()) };
            let caster = RayCaster::new(&mesh, &Default::default());
            for _ in 0..40 {
                let ray = random_ray(&mut rng, Vector3::zeros());
                assert_agrees(&caster, &ray)?;
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn agrees_with_brute_force(seed in 0u64..1000) {
            // Random triangle soup: the BVH finds the same nearest surface.
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mut p = Vec::new();
            let mut t = Vec::new();
            for i in 0..60u32 {
                let c = Vector3::new(rng.random_range(-5.0..5.0), rng.random_range(-5.0..5.0), rng.random_range(-5.0..5.0));
                for _ in 0..3 {
                    p.push(Point3::from(c + Vector3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0))));
                }
                t.push([3 * i, 3 * i + 1, 3 * i + 2]);
            }
            let caster = RayCaster::new(&Mesh::new(p, t).unwrap(), &Default::default());
            for _ in 0..50 {
                let o = Point3::new(rng.random_range(-8.0..8.0), rng.random_range(-8.0..8.0), rng.random_range(-8.0..8.0));
                let ray = Ray::new(o, Vector3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)));
                let ours = caster.closest_hit(&ray, f64::INFINITY).map(|h| h.distance);
                let truth = brute(&caster, &ray);
                match (ours, truth) {
                    (Some(a), Some(b)) => prop_assert!((a - b).abs() < 1e-4 * (1.0 + b), "{a} vs {b}"),
                    (None, None) => {}
                    // Only grazing edge hits may differ between f32 and f64.
                    (a, b) => prop_assert!(false, "ours {a:?} truth {b:?}"),
                }
            }
        }
    }
}
