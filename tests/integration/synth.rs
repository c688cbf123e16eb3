//! A synthetic site written to disk and read back: every support camera's
//! rays through known surface points land on the mesh where they should.

use gail::engine::geometry::Camera;
use gail::engine::mesh::{Mesh, RayCaster};
use gail::engine::synth::{SynthOptions, generate};
use gail::io::location::Location;
use gail::io::ply::{PlyPrecision, write_ply};
use gail::io::synth::write_synthetic_location;
use nalgebra::Point3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `count` points spread uniformly over the surface (by area), with their triangles.
fn surface_points(mesh: &Mesh, count: usize, rng: &mut impl Rng) -> Vec<(Point3<f64>, u32)> {
    let mut cumulative = Vec::with_capacity(mesh.num_triangles());
    let mut total = 0.0;
    for i in 0..mesh.num_triangles() {
        let [a, b, c] = mesh.triangle(i);
        total += (b - a).cross(&(c - a)).norm();
        cumulative.push(total);
    }
    (0..count)
        .map(|_| {
            let x = rng.random_range(0.0..total);
            let i = cumulative
                .partition_point(|&c| c < x)
                .min(mesh.num_triangles() - 1);
            let [a, b, c] = mesh.triangle(i);
            let (mut u, mut v): (f64, f64) = (rng.random(), rng.random());
            if u + v > 1.0 {
                (u, v) = (1.0 - u, 1.0 - v);
            }
            (a + (b - a) * u + (c - a) * v, i as u32)
        })
        .collect()
}

#[test]
fn written_site_reads_back_and_its_cameras_see_the_mesh_where_they_should() {
    let options = SynthOptions::tiny();
    let site = generate(&options, &mut ChaCha8Rng::seed_from_u64(21));
    let root = tempfile::tempdir().unwrap();
    let dir = write_synthetic_location(&site, "synth-21", &root.path().join("site"), false).unwrap();

    // The mesh file is exactly the site's mesh.
    let mut expected = Vec::new();
    write_ply(&site.scene.mesh, PlyPrecision::F64, &mut expected).unwrap();
    assert!(
        std::fs::read(dir.join("mesh.ply")).unwrap() == expected,
        "mesh.ply is not the site's mesh"
    );
    let location = Location::open(&dir).unwrap();
    assert_eq!(location.mesh, site.scene.mesh, "mesh.ply reads back exactly");
    assert_eq!(location.meta.units, "m");
    assert_eq!(location.meta.photos.len(), options.support);
    for (i, p) in location.meta.photos.iter().enumerate() {
        let img = image::open(location.photo_path(i)).unwrap();
        assert_eq!(
            (img.width(), img.height()),
            (p.camera.intrinsics.width, p.camera.intrinsics.height)
        );
    }

    let mesh = &location.mesh;
    let caster = RayCaster::new(mesh, &Default::default());
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let points = surface_points(mesh, 40_000, &mut rng);
    let queries: Vec<Camera> = location.queries().unwrap().into_iter().map(|q| q.truth).collect();
    assert_eq!(queries.len(), options.queries);
    for (k, camera) in location.cameras().iter().chain(&queries).enumerate() {
        let (mut in_view, mut near, mut visible) = (0usize, 0usize, 0usize);
        for (p, triangle) in &points {
            let Some(pixel) = camera.project(p) else { continue };
            if !camera.intrinsics.contains(&pixel) {
                continue;
            }
            in_view += 1;
            let ray = camera.ray_in_world(&pixel).unwrap();
            let range = (p - ray.origin).norm();
            // The size of one pixel at the point.
            let footprint = range / camera.intrinsics.fx;
            let Some(hit) = caster.closest_hit(&ray, f64::INFINITY) else {
                panic!("camera {k}: the ray through {pixel} misses the mesh, though it passes through {p}");
            };
            // Nothing passes through the surface: the ray stops at the point or before it.
            assert!(
                hit.distance < range + 0.01 * footprint,
                "camera {k}: the ray through {pixel} passes {p} and lands {:.4} m behind it ({footprint:.4} m a pixel)",
                hit.distance - range
            );
            let miss = (hit.point_in_world - p).norm();
            if hit.triangle == *triangle {
                // Seen: the ray lands on the point itself.
                visible += 1;
                assert!(
                    miss <= 0.01 * footprint,
                    "camera {k}: hit {miss:.5} m from the point ({footprint:.4} m a pixel)"
                );
            } else if miss <= footprint {
                // Another surface within a pixel of it (relief, a poster on a wall).
                near += 1;
            }
        }
        assert!(in_view > 300, "camera {k} sees only {in_view} of the points");
        assert!(
            visible >= 30,
            "camera {k}: only {visible} of {in_view} points in view are visible"
        );
        eprintln!("camera {k}: {visible} points hit exactly, {near} within a pixel, of {in_view} in view");
    }
}
