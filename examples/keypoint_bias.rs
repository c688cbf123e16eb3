//! Are our keypoints biased? Matched SIFT features of neighbouring photos of
//! a location, triangulated with the location's own cameras (its ground
//! truth) at the pipeline's working resolution, reproject with a residual
//! whose mean should be zero. A mean offset common to all keypoints (a
//! half-pixel convention slip, a per-octave shift) acts like a principal
//! point error and moves every calibrated camera the same way.
//!
//! Prints, per octave of the keypoint in the first photo, the inlier count,
//! the mean residual vector in both photos and the median residual.
//!
//! Usage (after `gail import` of a location):
//!
//!     cargo run --profile iter --example keypoint_bias -- LOCATION_DIR [MAX_SIDE]

use std::path::PathBuf;

use anyhow::Context;
use gail::engine::features::{MatchOptions, SiftOptions, extract_sift, match_descriptors};
use gail::engine::geometry::Camera;
use gail::io::image::{PhotoOptions, load_photo};
use gail::io::location::Location;
use nalgebra::{Point2, Vector2};

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let dir = PathBuf::from(
        args.first()
            .context("usage: keypoint_bias LOCATION_DIR [MAX_SIDE]")?,
    );
    let max_side: Option<u32> = args.get(1).map(|s| s.parse()).transpose()?;
    let location = Location::open(&dir)?;
    let sites = gail::cli::localize::open_sites(std::slice::from_ref(&dir))?;
    let site = sites.find(location.name()).context("site not loaded")?;
    let caster = &sites.sites[site].caster;
    let cameras = location.cameras();
    let mut popts = PhotoOptions::default();
    if let Some(m) = max_side {
        popts.max_working_side = Some(m);
    }
    let mut photos = Vec::new();
    for (i, camera) in cameras.iter().enumerate() {
        let photo = load_photo(&location.photo_path(i), &popts)?;
        let features = extract_sift(&photo.image, &SiftOptions::default());
        photos.push((camera.scaled(photo.scale), features));
    }
    // Per octave: count, sum of residuals in a and in b, residual norms.
    type OctaveStats = (usize, Vector2<f64>, Vector2<f64>, Vec<f64>);
    let mut stats: Vec<OctaveStats> = Vec::new();
    for i in 0..photos.len() {
        for j in (i + 1)..photos.len().min(i + 3) {
            let (ca, fa) = &photos[i];
            let (cb, fb) = &photos[j];
            let matches = match_descriptors(&fa.descriptors, &fb.descriptors, &MatchOptions::default());
            for m in matches {
                let ka = &fa.keypoints[m.query as usize];
                let kb = &fb.keypoints[m.train as usize];
                let (pa, pb) = (
                    Point2::new(ka.x as f64, ka.y as f64),
                    Point2::new(kb.x as f64, kb.y as f64),
                );
                // a's feature lifted onto the mesh, seen from b; and back.
                let lift = |c: &Camera, p: &Point2<f64>| {
                    c.ray_in_world(p)
                        .and_then(|r| caster.closest_hit(&r, f64::INFINITY))
                        .map(|h| h.point_in_world)
                };
                let (Some(xa), Some(xb)) = (lift(ca, &pa), lift(cb, &pb)) else {
                    continue;
                };
                let (Some(ub), Some(ua)) = (cb.project(&xa), ca.project(&xb)) else {
                    continue;
                };
                let (ra, rb) = (ua - pa, ub - pb);
                if ra.norm() > 3.0 || rb.norm() > 3.0 {
                    continue;
                }
                let o = ka.octave.max(0) as usize;
                if stats.len() <= o {
                    stats.resize(o + 1, (0, Vector2::zeros(), Vector2::zeros(), Vec::new()));
                }
                let s = &mut stats[o];
                s.0 += 1;
                s.1 += ra;
                s.2 += rb;
                s.3.push(ra.norm().max(rb.norm()));
            }
        }
    }
    println!("| octave | inliers | mean residual a (px) | mean residual b (px) | median |r| (px) |");
    println!("| --- | --- | --- | --- | --- |");
    for (o, (n, sa, sb, norms)) in stats.iter_mut().enumerate() {
        if *n == 0 {
            continue;
        }
        norms.sort_by(f64::total_cmp);
        let k = *n as f64;
        println!(
            "| {o} | {n} | ({:+.3}, {:+.3}) | ({:+.3}, {:+.3}) | {:.3} |",
            sa.x / k,
            sa.y / k,
            sb.x / k,
            sb.y / k,
            norms[norms.len() / 2]
        );
    }
    Ok(())
}
