//! Photo intake timing: the same 12 MP photo (4032 × 3024, a phone's
//! sensor) as JPEG and as HEIC, decoded by `decode_photo` (the service's
//! path: decode, grey, downscale to the working size) side by side in one
//! run, alternating, with the wall and thread-CPU times, and the peak
//! resident memory each decode adds (VmHWM, reset between decodes).
//!
//! The photo is procedural (fixed seed): smooth shading, edges and
//! fine-grained texture at several scales, so that neither codec gets an
//! easy flat image. JPEG quality 90 (the image crate), HEIC quality 90 by
//! default (x265 through libheif, preset "medium").
//!
//! `cargo run --release --example bench_intake -- [--repeat N] [--heic-quality Q] [--out FILE.json]`

use std::time::Instant;

use anyhow::{Context, Result};
use gail::io::heif::{HeifEncoding, encode_heif};
use gail::io::image::{PhotoOptions, decode_photo};
use rand::{Rng, SeedableRng};

const W: u32 = 4032;
const H: u32 = 3024;

fn process_cpu_seconds() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: a valid clock id and a valid out-pointer.
    unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// Peak resident set (kB) since the last [`reset_peak`].
fn peak_rss_kb() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .unwrap_or(0)
}

fn rss_kb() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .unwrap_or(0)
}

/// Linux: writing 5 to clear_refs resets the peak resident set to the current one.
fn reset_peak() {
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}

fn photo() -> image::RgbImage {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(23);
    // A coarse random grid, bilinearly interpolated, per octave.
    let octaves: Vec<(u32, Vec<f32>)> = [8u32, 32, 128, 512]
        .iter()
        .map(|&cells| {
            let n = ((cells + 1) * (cells + 1)) as usize;
            (cells, (0..n).map(|_| rng.random::<f32>()).collect())
        })
        .collect();
    let noise: Vec<u8> = (0..(W * H) as usize).map(|_| rng.random_range(0..24u8)).collect();
    image::RgbImage::from_fn(W, H, |x, y| {
        let mut v = 0.0f32;
        let mut amp = 0.5f32;
        for (cells, grid) in &octaves {
            let fx = x as f32 / W as f32 * *cells as f32;
            let fy = y as f32 / H as f32 * *cells as f32;
            let (ix, iy) = (fx as u32, fy as u32);
            let (tx, ty) = (fx - ix as f32, fy - iy as f32);
            let at = |i: u32, j: u32| grid[(j.min(*cells) * (cells + 1) + i.min(*cells)) as usize];
            let top = at(ix, iy) * (1.0 - tx) + at(ix + 1, iy) * tx;
            let bottom = at(ix, iy + 1) * (1.0 - tx) + at(ix + 1, iy + 1) * tx;
            v += amp * (top * (1.0 - ty) + bottom * ty);
            amp *= 0.5;
        }
        // Hard edges: a few "windows" on a facade.
        let edge = if (x / 180 + y / 140) % 3 == 0 && x % 180 > 30 && y % 140 > 25 {
            0.25
        } else {
            0.0
        };
        let g = ((v + edge) * 200.0) as u32 + noise[(y * W + x) as usize] as u32;
        let g = g.min(255) as u8;
        image::Rgb([g, g.saturating_sub(20), (g as u32 * 3 / 4) as u8])
    })
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let flag = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let repeat: usize = flag("--repeat").map(|r| r.parse()).transpose()?.unwrap_or(5);
    let out = flag("--out");
    let quality: u8 = flag("--heic-quality")
        .map(|q| q.parse())
        .transpose()?
        .unwrap_or(90);

    let rgb = photo();
    let mut jpeg = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut jpeg, 90)
        .encode_image(&rgb)
        .context("JPEG encoding")?;
    let started = Instant::now();
    let heic = encode_heif(
        &rgb,
        &HeifEncoding {
            quality,
            preset: Some("medium".into()),
            ..Default::default()
        },
    )?;
    eprintln!(
        "encoded: JPEG {} bytes, HEIC {} bytes ({:.1} s for x265)",
        jpeg.len(),
        heic.len(),
        started.elapsed().as_secs_f64()
    );
    drop(rgb);

    let options = PhotoOptions::default();
    let budget_bytes = options.max_pixels.saturating_mul(16);
    let mut results: Vec<(&str, Vec<f64>, Vec<f64>, u64)> =
        vec![("jpeg", vec![], vec![], 0), ("heic", vec![], vec![], 0)];
    // One warm-up each (libheif's plugins, page faults of the first buffers).
    for bytes in [&jpeg, &heic] {
        decode_photo(bytes, &options)?;
    }
    for _ in 0..repeat {
        for (name, wall, cpu, peak) in results.iter_mut() {
            let bytes = if *name == "jpeg" { &jpeg } else { &heic };
            reset_peak();
            let base = rss_kb();
            let (t0, c0) = (Instant::now(), process_cpu_seconds());
            let photo = decode_photo(bytes, &options)?;
            wall.push(t0.elapsed().as_secs_f64());
            cpu.push(process_cpu_seconds() - c0);
            *peak = (*peak).max(peak_rss_kb().saturating_sub(base));
            assert_eq!((photo.original_width, photo.original_height), (W, H));
        }
    }
    // The decoders alone (no grey conversion, no downscale): the image
    // crate's JPEG decoder to RGB, libheif to RGB and to its luma plane.
    let mut raw: Vec<(&str, Vec<f64>)> =
        vec![("jpeg_rgb", vec![]), ("heic_rgb", vec![]), ("heic_luma", vec![])];
    for _ in 0..repeat {
        for (name, times) in raw.iter_mut() {
            let t0 = Instant::now();
            match *name {
                "jpeg_rgb" => {
                    drop(image::load_from_memory_with_format(&jpeg, image::ImageFormat::Jpeg)?.to_rgb8())
                }
                "heic_rgb" => drop(gail::io::heif::HeifFile::read(&heic)?.decode_primary()?),
                _ => drop(gail::io::heif::HeifFile::read(&heic)?.decode_luma()?),
            }
            times.push(t0.elapsed().as_secs_f64());
        }
    }
    let median = |v: &[f64]| {
        let mut v = v.to_vec();
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let (jw, jc, hw, hc) = (
        median(&results[0].1),
        median(&results[0].2),
        median(&results[1].1),
        median(&results[1].2),
    );
    let summary = serde_json::json!({
        "width": W, "height": H, "repeat": repeat, "heic_quality": quality,
        "jpeg_bytes": jpeg.len(), "heic_bytes": heic.len(),
        "jpeg_wall_s": jw, "jpeg_cpu_s": jc, "heic_wall_s": hw, "heic_cpu_s": hc,
        "ratio_wall": hw / jw, "ratio_cpu": hc / jc,
        "jpeg_peak_extra_mib": results[0].3 as f64 / 1024.0,
        "heic_peak_extra_mib": results[1].3 as f64 / 1024.0,
        "decoder_budget_mib": budget_bytes as f64 / (1024.0 * 1024.0),
        "decoder_only_wall_s": {
            "jpeg_rgb": median(&raw[0].1), "heic_rgb": median(&raw[1].1), "heic_luma": median(&raw[2].1),
        },
    });
    println!("{}", serde_json::to_string_pretty(&summary)?);
    if let Some(path) = out {
        std::fs::write(&path, serde_json::to_string_pretty(&summary)?).with_context(|| path.clone())?;
    }
    Ok(())
}
