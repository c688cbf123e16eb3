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

/// `count` points spread uniformly over the surface (by area).
fn surface_points(mesh: &Mesh, count: usize, rng: &mut impl Rng) -> Vec<Point3<f64>> {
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
            a + (b - a) * u + (c - a) * v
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
    // Until the PLY reader lands, the mesh read back is the one checked
    // byte for byte above; the cameras and photos do come from the files.
    let location = Location::open_with(&dir, |_| Ok(site.scene.mesh.clone())).unwrap();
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
    let points = surface_points(mesh, 20_000, &mut rng);
    let queries: Vec<Camera> = location.queries().unwrap().into_iter().map(|(_, c)| c).collect();
    assert_eq!(queries.len(), options.queries);
    for (k, camera) in location.cameras().iter().chain(&queries).enumerate() {
        let (mut in_view, mut visible, mut exact) = (0usize, 0usize, 0usize);
        for p in &points {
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
            if hit.distance > range - footprint {
                // Visible (or occluded by a surface within a pixel of it).
                visible += 1;
                let miss = (hit.point_in_world - p).norm();
                assert!(
                    miss <= footprint,
                    "camera {k}: hit {miss:.4} m from the point ({footprint:.4} m a pixel)"
                );
                if miss <= 0.01 * footprint {
                    exact += 1;
                }
            }
        }
        assert!(in_view > 300, "camera {k} sees only {in_view} of the points");
        assert!(
            visible >= 30,
            "camera {k}: only {visible} of {in_view} points in view are visible"
        );
        assert!(
            exact as f64 >= 0.9 * visible as f64,
            "camera {k}: only {exact} of {visible} visible points are hit within 1/100 pixel"
        );
        eprintln!("camera {k}: {exact} of {visible} visible points hit exactly ({in_view} in view)");
    }
}
