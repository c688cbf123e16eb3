//! Ray casting onto a mesh through an obvhs compressed wide BVH (CWBVH).
//!
//! obvhs is f32. To keep a site in UTM coordinates as precise as one at the
//! origin, the BVH is built about the mesh centroid: rays are recentred in f64
//! before they are narrowed to f32, and the hit found in f32 is re-intersected
//! in f64 against the original triangle, so distances and points come back at
//! f64 precision.

use glam::Vec3A;
use nalgebra::{Point3, Vector3};
use obvhs::{
    BvhBuildParams,
    cwbvh::{CwBvh, builder::build_cwbvh_from_tris},
    ray::{Ray as BvhRay, RayHit},
    triangle::Triangle,
};
use rayon::prelude::*;

use super::Mesh;
use crate::engine::geometry::Ray;

/// How much effort goes into the BVH.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum BuildQuality {
    /// Quick to build, slower to traverse.
    Fast,
    /// The default: a balance for meshes cast many times.
    #[default]
    Medium,
    /// Slow to build (spatial splits), fastest traversal.
    Slow,
}

/// Options of [`RayCaster::new`].
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct RayCasterOptions {
    pub quality: BuildQuality,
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
    pub point_in_world: Point3<f64>,
}

/// A mesh indexed for ray casting. Keeps its own copy of the geometry.
pub struct RayCaster {
    bvh: CwBvh,
    /// Triangles in BVH primitive order, recentred on `centre`, f32.
    triangles: Vec<Triangle>,
    /// Original triangle index of each BVH primitive.
    triangle_ids: Vec<u32>,
    /// The mesh in f64 (for exact re-intersection).
    mesh: Mesh,
    centre: Point3<f64>,
}

impl std::fmt::Debug for RayCaster {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RayCaster")
            .field("triangles", &self.mesh.num_triangles())
            .field("centre", &self.centre)
            .finish()
    }
}

fn to_f32(v: Vector3<f64>) -> Vec3A {
    Vec3A::new(v.x as f32, v.y as f32, v.z as f32)
}

/// Möller–Trumbore in f32, slightly conservative at the edges (a ray through
/// the edge two triangles share must hit one of them); the f64
/// re-intersection then decides exactly. `f32::INFINITY` for a miss.
#[inline(always)]
fn intersect(tri: &Triangle, ray: &BvhRay) -> f32 {
    const EPS: f32 = 1e-5;
    let e1 = tri.v1 - tri.v0;
    let e2 = tri.v2 - tri.v0;
    let p = ray.direction.cross(e2);
    let det = e1.dot(p);
    if det == 0.0 {
        return f32::INFINITY;
    }
    let inv = 1.0 / det;
    let s = ray.origin - tri.v0;
    let u = s.dot(p) * inv;
    let q = s.cross(e1);
    let v = ray.direction.dot(q) * inv;
    let t = e2.dot(q) * inv;
    if u >= -EPS && v >= -EPS && u + v <= 1.0 + EPS && t >= ray.tmin && t <= ray.tmax {
        t
    } else {
        f32::INFINITY
    }
}

impl RayCaster {
    pub fn new(mesh: &Mesh, options: &RayCasterOptions) -> Self {
        let centre = mesh.bounds().centre();
        let centre = if centre.coords.iter().all(|c| c.is_finite()) {
            centre
        } else {
            Point3::origin()
        };
        let local: Vec<Triangle> = (0..mesh.num_triangles())
            .map(|i| {
                let [a, b, c] = mesh.triangle(i);
                Triangle {
                    v0: to_f32(a - centre),
                    v1: to_f32(b - centre),
                    v2: to_f32(c - centre),
                }
            })
            .collect();
        let params = match options.quality {
            BuildQuality::Fast => BvhBuildParams::fast_build(),
            BuildQuality::Medium => BvhBuildParams::medium_build(),
            BuildQuality::Slow => BvhBuildParams::slow_build(),
        };
        let (bvh, triangles, triangle_ids) = if local.is_empty() {
            (CwBvh::default(), Vec::new(), Vec::new())
        } else {
            let bvh = build_cwbvh_from_tris(&local, params, &mut Default::default());
            let triangle_ids = bvh.primitive_indices.clone();
            let triangles = triangle_ids.iter().map(|&i| local[i as usize]).collect();
            (bvh, triangles, triangle_ids)
        };
        Self {
            bvh,
            triangles,
            triangle_ids,
            mesh: mesh.clone(),
            centre,
        }
    }

    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }

    fn local_ray(&self, ray: &Ray, t_max: f64) -> BvhRay {
        let origin = to_f32(ray.origin - self.centre);
        // `+ 0.0` turns −0.0 into +0.0: obvhs inverts −0.0 to −1/ε but reads
        // its sign as positive in the slab test, and then misses every box.
        let dir = to_f32(ray.dir.into_inner()) + Vec3A::ZERO;
        // f32 traversal may place the hit a hair beyond t_max; exact f64
        // re-intersection decides, so give the traversal a little slack.
        let t_max = if t_max.is_finite() {
            (t_max * (1.0 + 1e-5)) as f32
        } else {
            f32::INFINITY
        };
        BvhRay::new(origin, dir, 0.0, t_max)
    }

    /// The first surface along `ray` within distance `t_max` (`f64::INFINITY` for none).
    pub fn closest_hit(&self, ray: &Ray, t_max: f64) -> Option<Hit> {
        if self.triangles.is_empty() {
            return None;
        }
        let bvh_ray = self.local_ray(ray, t_max);
        let mut hit = RayHit::none();
        if !self
            .bvh
            .ray_traverse(bvh_ray, &mut hit, |r, id| intersect(&self.triangles[id], r))
        {
            return None;
        }
        let triangle = self.triangle_ids[hit.primitive_id as usize];
        let found = self.exact_hit(ray, triangle).or_else(|| {
            // Grazing hit that f64 calls a miss by a rounding error: trust f32's
            // distance but report the point on the ray.
            let distance = hit.t as f64;
            Some(Hit {
                distance,
                triangle,
                barycentric: [0.0, 0.0],
                point_in_world: ray.at(distance),
            })
        })?;
        (found.distance <= t_max).then_some(found)
    }

    /// Whether anything lies along `ray` within `t_max` (occlusion test).
    pub fn any_hit(&self, ray: &Ray, t_max: f64) -> bool {
        if self.triangles.is_empty() {
            return false;
        }
        let bvh_ray = self.local_ray(ray, t_max);
        let tmax = t_max.min(f64::MAX);
        !self.bvh.ray_traverse_miss(bvh_ray, |r, id| {
            let t = intersect(&self.triangles[id], r);
            // Confirm near the bound in f64 so `t_max` is honoured exactly.
            if t.is_finite() && (t as f64) > tmax * (1.0 - 1e-5) {
                match self.exact_hit(ray, self.triangle_ids[id]) {
                    Some(h) if h.distance <= tmax => t,
                    _ => f32::INFINITY,
                }
            } else {
                t
            }
        })
    }

    /// Closest hits of many rays, in parallel (rayon).
    pub fn closest_hits(&self, rays: &[Ray], t_max: f64) -> Vec<Option<Hit>> {
        rays.par_iter()
            .with_min_len(256)
            .map(|r| self.closest_hit(r, t_max))
            .collect()
    }

    /// Distances to the closest hits of many rays, on the calling thread.
    /// Meant for coherent rays (a camera's pixels in order), as depth maps cast.
    pub fn closest_distances(&self, rays: &[Ray], t_max: f64) -> Vec<Option<f64>> {
        rays.iter()
            .map(|r| self.closest_hit(r, t_max).map(|h| h.distance))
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
