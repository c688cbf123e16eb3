//! Our side of `bench/features`: photo intake, SIFT timing and 8000×8000
//! matching timing, one core. Writes the working-size grey images (PGM, the
//! exact pixels both sides get), our keypoints and descriptors, and a JSON
//! summary into `--out`.
//!
//! `--kernels auto,avx2` (the default) times the matcher with each kernel
//! side by side (`MatchKernel::parse` names; a kernel the CPU lacks falls
//! back, and the summary says which ran), checks that all give the same
//! matches, and records the CPU's vector extensions.
//!
//! `cargo run --release --example bench_features -- --data DIR --out DIR`

use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use gail::engine::features::{
    GrayImage, MatchKernel, MatchOptions, SiftOptions, SiftScratch, extract_sift_with, match_descriptors_with,
};
use gail::io::image::{PhotoOptions, load_photo};

struct Args {
    data: PathBuf,
    out: PathBuf,
    max_side: u32,
    features: usize,
    repeat: usize,
    upsample: bool,
    contrast: f32,
    tag: String,
    skip_match: bool,
    kernels: Vec<MatchKernel>,
}

fn parse() -> Result<Args> {
    let mut a = Args {
        data: PathBuf::from("../shared/data/sceaux"),
        out: PathBuf::from("bench/out/features"),
        max_side: 1600,
        features: 8000,
        repeat: 3,
        upsample: SiftOptions::default().upsample_first_octave,
        contrast: SiftOptions::default().contrast_threshold,
        tag: "ours".into(),
        skip_match: false,
        kernels: vec![MatchKernel::Auto, MatchKernel::Avx2],
    };
    let mut it = std::env::args().skip(1);
    while let Some(k) = it.next() {
        let mut v = || it.next().context("missing value");
        match k.as_str() {
            "--data" => a.data = v()?.into(),
            "--out" => a.out = v()?.into(),
            "--max-side" => a.max_side = v()?.parse()?,
            "--features" => a.features = v()?.parse()?,
            "--repeat" => a.repeat = v()?.parse()?,
            "--contrast" => a.contrast = v()?.parse()?,
            "--tag" => a.tag = v()?,
            "--no-upsample" => a.upsample = false,
            "--upsample" => a.upsample = true,
            "--skip-match" => a.skip_match = true,
            "--kernels" => {
                a.kernels = v()?
                    .split(',')
                    .map(|k| MatchKernel::parse(k).with_context(|| format!("unknown kernel {k}")))
                    .collect::<Result<_>>()?
            }
            other => bail!("unknown argument {other}"),
        }
    }
    Ok(a)
}

/// CPU time of the calling thread, ms: on a shared, loaded machine it is
/// far steadier than wall time (both are reported).
fn thread_cpu_ms() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: a valid pointer to a timespec.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 * 1e3 + ts.tv_nsec as f64 * 1e-6
}

/// The vector extensions the matcher's kernels care about.
fn isa() -> String {
    #[cfg(target_arch = "x86_64")]
    {
        let mut have = Vec::new();
        if is_x86_feature_detected!("avx2") {
            have.push("avx2");
        }
        if is_x86_feature_detected!("avx512bw") {
            have.push("avx512bw");
        }
        if is_x86_feature_detected!("avx512vnni") {
            have.push("avx512vnni");
        }
        if have.is_empty() {
            "x86_64".into()
        } else {
            have.join("+")
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        std::env::consts::ARCH.into()
    }
}

fn write_pgm(path: &std::path::Path, img: &GrayImage) -> Result<()> {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    write!(f, "P5\n{} {}\n255\n", img.width(), img.height())?;
    f.write_all(&img.to_u8())?;
    Ok(())
}

fn main() -> Result<()> {
    let args = parse()?;
    std::fs::create_dir_all(&args.out)?;
    let mut names: Vec<PathBuf> = std::fs::read_dir(args.data.join("images"))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("jpg")))
        .collect();
    names.sort();
    let opts = SiftOptions {
        max_features: args.features,
        upsample_first_octave: args.upsample,
        contrast_threshold: args.contrast,
        ..Default::default()
    };
    let photo_opts = PhotoOptions {
        max_working_side: Some(args.max_side),
        ..Default::default()
    };
    let mut photos = Vec::new();
    // One scratch for all photos, as a service worker would keep.
    let mut scratch = SiftScratch::new();
    let mut all_desc = Vec::new();
    for path in &names {
        let stem = path.file_stem().unwrap().to_string_lossy().to_string();
        let t = Instant::now();
        let photo = load_photo(path, &photo_opts)?;
        let decode_ms = t.elapsed().as_secs_f64() * 1e3;
        // Both sides get the same 8-bit pixels.
        let pgm = args.out.join(format!("{stem}.pgm"));
        write_pgm(&pgm, &photo.image)?;
        let img =
            GrayImage::from_u8(photo.image.width(), photo.image.height(), &photo.image.to_u8()).unwrap();
        let mut times = Vec::new();
        let mut cpu = Vec::new();
        let mut feats = None;
        for _ in 0..args.repeat.max(1) {
            let t = Instant::now();
            let c = thread_cpu_ms();
            let f = extract_sift_with(&mut scratch, &img, &opts);
            cpu.push(thread_cpu_ms() - c);
            times.push(t.elapsed().as_secs_f64() * 1e3);
            feats = Some(f);
        }
        let f = feats.unwrap();
        let best = times.iter().cloned().fold(f64::INFINITY, f64::min);
        let best_cpu = cpu.iter().cloned().fold(f64::INFINITY, f64::min);
        let mut kp = Vec::with_capacity(f.len() * 20);
        for k in &f.keypoints {
            for v in [k.x, k.y, k.scale, k.orientation, k.response] {
                kp.extend_from_slice(&v.to_le_bytes());
            }
        }
        std::fs::write(args.out.join(format!("{stem}.{}.kps", args.tag)), kp)?;
        let desc: Vec<u8> = f.descriptors.iter().flatten().copied().collect();
        std::fs::write(args.out.join(format!("{stem}.{}.desc", args.tag)), &desc)?;
        eprintln!(
            "{stem}: {}x{} (scale {:.4}), decode {decode_ms:.0} ms, {} features, SIFT {best:.1} ms wall, {best_cpu:.1} ms CPU (runs {:?})",
            img.width(),
            img.height(),
            photo.scale,
            f.len(),
            times.iter().map(|t| t.round()).collect::<Vec<_>>()
        );
        photos.push(serde_json::json!({
            "name": stem, "width": img.width(), "height": img.height(), "scale": photo.scale,
            "focal_prior_px": photo.focal_prior.map(|f| f.focal_px),
            "features": f.len(), "time_ms": best, "cpu_ms": best_cpu, "decode_ms": decode_ms,
        }));
        all_desc.push(f.descriptors);
    }
    let mut summary =
        serde_json::json!({ "tag": args.tag, "photos": photos, "options": format!("{opts:?}") });
    if !args.skip_match {
        // 8000 × 8000: query from the even photos, train from the odd ones.
        let mut q = Vec::new();
        let mut t = Vec::new();
        for (i, d) in all_desc.iter().enumerate() {
            if i % 2 == 0 {
                q.extend_from_slice(d)
            } else {
                t.extend_from_slice(d)
            }
        }
        q.truncate(8000);
        t.truncate(8000);
        let mo = MatchOptions::default();
        let mut runs = Vec::new();
        let mut reference = None;
        for &kernel in &args.kernels {
            let mut times = Vec::new();
            let mut cpu = Vec::new();
            let mut matches = Vec::new();
            for _ in 0..5 {
                let s = Instant::now();
                let c = thread_cpu_ms();
                matches = match_descriptors_with(kernel, &q, &t, &mo);
                cpu.push(thread_cpu_ms() - c);
                times.push(s.elapsed().as_secs_f64() * 1e3);
            }
            let best = times.iter().cloned().fold(f64::INFINITY, f64::min);
            let best_cpu = cpu.iter().cloned().fold(f64::INFINITY, f64::min);
            let ran = kernel.resolve();
            eprintln!(
                "match {}x{} with {} (ran {}): {} ratio-test matches, {best:.1} ms wall, {best_cpu:.1} ms CPU (CPU runs {:?})",
                q.len(),
                t.len(),
                kernel.name(),
                ran.name(),
                matches.len(),
                cpu.iter().map(|t| t.round()).collect::<Vec<_>>()
            );
            match &reference {
                None => reference = Some(matches.clone()),
                Some(r) if *r != matches => bail!(
                    "kernel {} disagrees with {}",
                    kernel.name(),
                    args.kernels[0].name()
                ),
                Some(_) => {}
            }
            runs.push(serde_json::json!({
                "kernel": kernel.name(), "ran": ran.name(), "matches": matches.len(),
                "time_ms": best, "cpu_ms": best_cpu,
            }));
        }
        if let Some(first) = runs.first().cloned() {
            summary["match"] = serde_json::json!({
                "queries": q.len(), "trains": t.len(), "matches": first["matches"],
                "time_ms": first["time_ms"], "cpu_ms": first["cpu_ms"], "kernels": runs,
                "isa": isa(),
            });
        }
        let qd: Vec<u8> = q.iter().flatten().copied().collect();
        let td: Vec<u8> = t.iter().flatten().copied().collect();
        std::fs::write(args.out.join("match_query.desc"), qd)?;
        std::fs::write(args.out.join("match_train.desc"), td)?;
    }
    std::fs::write(
        args.out.join(format!("{}.json", args.tag)),
        serde_json::to_string_pretty(&summary)?,
    )?;
    Ok(())
}
