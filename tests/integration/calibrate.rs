//! The direct calibration path on a generated site: SIFT on support and query
//! photos, matching, support features lifted onto the mesh through their
//! cameras, P4Pf LO-RANSAC with unknown focal. Each query's camera comes out
//! close to its true one: this ties features, ray casting and the solvers
//! together under the project's one convention.

use gail::engine::calibrate::{Correspondences, lift_matches};
use gail::engine::deadline::NoDeadline;
use gail::engine::estimators::{AbsolutePoseOptions, estimate_absolute_pose_unknown_focal};
use gail::engine::features::{GrayImage, MatchOptions, SiftOptions, extract_sift, match_descriptors};
use gail::engine::mesh::RayCaster;
use gail::engine::synth::{SynthOptions, SynthPhoto, generate};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn grey(photo: &SynthPhoto) -> GrayImage {
    let img = &photo.image;
    GrayImage::from_fn(img.width() as usize, img.height() as usize, |x, y| {
        let p = img.get_pixel(x as u32, y as u32).0;
        (0.299 * p[0] as f32 + 0.587 * p[1] as f32 + 0.114 * p[2] as f32) / 255.0
    })
}

#[test]
fn queries_of_a_synthetic_site_are_localized_near_their_true_cameras() {
    let mut options = SynthOptions {
        support: 10,
        queries: 3,
        negatives: 0,
        ..SynthOptions::tiny()
    };
    options.site.triangles = 60_000;
    options.views.width = 400;
    options.views.height = 300;
    let site = generate(&options, &mut ChaCha8Rng::seed_from_u64(3));
    let caster = RayCaster::new(&site.scene.mesh, &Default::default());
    let sift = SiftOptions::default();
    let support: Vec<_> = site
        .support
        .iter()
        .map(|p| (p.camera, extract_sift(&grey(p), &sift)))
        .collect();
    let centre = site.scene.mesh.bounds().centre();
    let mut localized = 0;
    for query in &site.queries {
        let features = extract_sift(&grey(query), &sift);
        let mut corr = Correspondences::default();
        for (camera, f) in &support {
            let matches = match_descriptors(&features.descriptors, &f.descriptors, &MatchOptions::default());
            lift_matches(
                &caster,
                camera,
                &f.keypoints,
                &features.keypoints,
                &matches,
                &mut corr,
            );
        }
        let k = &query.camera.intrinsics;
        let report = estimate_absolute_pose_unknown_focal(
            &corr.pixels,
            &corr.points,
            k.width,
            k.height,
            &AbsolutePoseOptions::default(),
            &mut ChaCha8Rng::seed_from_u64(1),
            &NoDeadline,
        );
        let Ok(report) = report else {
            eprintln!(
                "query {}: no camera from {} correspondences",
                query.name,
                corr.len()
            );
            continue;
        };
        let distance = (query.camera.position() - centre).norm();
        let err = report.camera.error_to(&query.camera);
        let (position_error, focal_error) = (err.position / distance, err.focal_rel);
        eprintln!(
            "query {}: {} correspondences, {} inliers, position error {:.3} % of the distance, focal {:.3} %",
            query.name,
            corr.len(),
            report.inliers.len(),
            100.0 * position_error,
            100.0 * focal_error
        );
        if position_error < 0.02 && focal_error < 0.03 {
            localized += 1;
        }
    }
    assert!(
        localized >= 2,
        "only {localized} of {} queries within 2 % of their distance",
        site.queries.len()
    );
}
