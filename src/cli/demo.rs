//! `gail demo --location DIR`: what the project can do today, end to end on a
//! location with known query cameras (as `gail synth` writes): SIFT on every
//! photo, matching of each query against every support photo, the matched
//! support features lifted onto the mesh by ray casting, and a robust camera
//! with unknown focal length (P4Pf in LO-RANSAC) — the direct calibration
//! path, without the retrieval, SfM and validation stages the full pipeline
//! (`gail localize`, `gail eval`) adds. Prints each query's error against its true camera.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::engine::calibrate::{Correspondences, lift_matches};
use crate::engine::deadline::NoDeadline;
use crate::engine::estimators::{AbsolutePoseOptions, estimate_absolute_pose_unknown_focal};
use crate::engine::features::{
    Features, MatchOptions, SiftOptions, SiftScratch, extract_sift_with, match_descriptors,
};
use crate::engine::mesh::RayCaster;
use crate::io::image::{PhotoOptions, load_photo};
use crate::io::location::Location;

#[derive(Debug, clap::Args)]
#[command(after_help = "\
Examples:
  gail synth --out site && gail demo --location site")]
pub struct DemoArgs {
    /// A location with `queries/` (for example from `gail synth`).
    #[arg(long)]
    pub location: PathBuf,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

pub fn run(args: DemoArgs) -> anyhow::Result<()> {
    let start = Instant::now();
    let location =
        Location::open(&args.location).with_context(|| format!("opening {}", args.location.display()))?;
    let queries = location.queries()?;
    anyhow::ensure!(
        !queries.is_empty(),
        "{} has no queries/ with true cameras",
        args.location.display()
    );
    let caster = RayCaster::new(&location.mesh, &Default::default());
    println!(
        "{}: {} support photos, {} queries, mesh of {} triangles (loaded and indexed in {:.2} s)",
        location.name(),
        location.meta.photos.len(),
        queries.len(),
        location.mesh.num_triangles(),
        start.elapsed().as_secs_f64()
    );

    let photo_options = PhotoOptions::default();
    let sift = SiftOptions::default();
    let mut scratch = SiftScratch::default();
    let t = Instant::now();
    let mut support = Vec::new();
    for (i, camera) in location.cameras().into_iter().enumerate() {
        let path = location.photo_path(i);
        let photo =
            load_photo(&path, &photo_options).with_context(|| format!("reading {}", path.display()))?;
        let features: Features = extract_sift_with(&mut scratch, &photo.image, &sift);
        support.push((camera.scaled(photo.scale), features));
    }
    let features_total: usize = support.iter().map(|(_, f)| f.keypoints.len()).sum();
    println!(
        "SIFT on the support photos: {} features in {:.2} s",
        features_total,
        t.elapsed().as_secs_f64()
    );

    let match_options = MatchOptions::default();
    let pose_options = AbsolutePoseOptions::default();
    println!("query            matches  2D-3D  inliers  position error  rotation  focal error  time");
    let mut errors = Vec::new();
    for q in &queries {
        let (path, truth) = (&q.path, &q.truth);
        let t = Instant::now();
        let photo =
            load_photo(path, &photo_options).with_context(|| format!("reading {}", path.display()))?;
        let truth = truth.scaled(photo.scale);
        let query = extract_sift_with(&mut scratch, &photo.image, &sift);
        let mut corr = Correspondences::default();
        let mut matched = 0;
        for (camera, features) in &support {
            let matches = match_descriptors(&query.descriptors, &features.descriptors, &match_options);
            matched += matches.len();
            lift_matches(
                &caster,
                camera,
                &features.keypoints,
                &query.keypoints,
                &matches,
                &mut corr,
            );
        }
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let k = &truth.intrinsics;
        let mut rng = ChaCha8Rng::seed_from_u64(args.seed);
        match estimate_absolute_pose_unknown_focal(
            &corr.pixels,
            &corr.points,
            k.width,
            k.height,
            &pose_options,
            &mut rng,
            &NoDeadline,
        ) {
            Ok(report) => {
                let err = report.camera.error_to(&truth);
                let (pos, rot, focal) = (err.position, err.rotation_deg, 100.0 * err.focal_rel);
                let distance = (truth.position().coords - location.mesh.bounds().centre().coords).norm();
                errors.push(pos / distance);
                println!(
                    "{name:<16} {matched:>7}  {:>5}  {:>7}  {:>8.3} m ({:.2} %)  {rot:>6.2}°  {focal:>9.2} %  {:.2} s",
                    corr.len(),
                    report.inliers.len(),
                    pos,
                    100.0 * pos / distance,
                    t.elapsed().as_secs_f64()
                );
            }
            Err(e) => println!("{name:<16} {matched:>7}  {:>5}  no camera: {e}", corr.len()),
        }
    }
    errors.sort_by(f64::total_cmp);
    if let Some(median) = errors.get(errors.len() / 2) {
        println!(
            "{} of {} queries localized; median position error {:.2} % of the distance to the site; total {:.1} s",
            errors.len(),
            queries.len(),
            100.0 * median,
            start.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
