//! `gail synth`: generate a synthetic location.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::engine::synth::{Antialias, RealQueries, SynthOptions, generate};
use crate::io::synth::write_synthetic_location;

/// Generate a synthetic location: a procedural site, support photos with
/// their exact cameras, `queries/` with their true cameras and `negatives/`
/// (photos of another site). The same seed writes the same bytes.
#[derive(Debug, clap::Args)]
#[command(after_help = "\
Examples:
  gail synth --out site
  gail synth --out big --seed 7 --photos 64 --triangles 1000000 --lens-every 3 --crop-every 4")]
pub struct SynthArgs {
    /// The location folder to write.
    #[arg(long)]
    pub out: PathBuf,
    /// Seed of the site, cameras and noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Number of support photos.
    #[arg(long, default_value_t = 32)]
    pub photos: usize,
    /// Number of query photos.
    #[arg(long, default_value_t = 6)]
    pub queries: usize,
    /// Number of negative photos (of another site).
    #[arg(long, default_value_t = 4)]
    pub negatives: usize,
    /// Image width, pixels.
    #[arg(long, default_value_t = 640)]
    pub width: u32,
    /// Image height, pixels.
    #[arg(long, default_value_t = 480)]
    pub height: u32,
    /// Approximate number of mesh triangles (surfaces are subdivided to meet it).
    #[arg(long, default_value_t = 150_000)]
    pub triangles: usize,
    /// Anti-aliasing: none, adaptive (2×2 at edges) or full (2×2 everywhere).
    #[arg(long, default_value = "adaptive", value_parser = ["none", "adaptive", "full"])]
    pub antialias: String,
    /// Render without cast shadows (faster).
    #[arg(long)]
    pub no_shadows: bool,
    /// Every N-th query keeps a lens distortion, as a camera writes it (0:
    /// none, the default; 3 with `--crop-every 4` is `RealQueries::default()`).
    #[arg(long, default_value_t = 0)]
    pub lens_every: usize,
    /// … of this radial coefficient k1 (negative: barrel).
    #[arg(long, default_value_t = RealQueries::default().lens_k1, allow_hyphen_values = true)]
    pub lens_k1: f64,
    /// Every N-th query is cropped off-centre, as an editor crops (0: none, the default).
    #[arg(long, default_value_t = 0)]
    pub crop_every: usize,
    /// … keeping this share of each side.
    #[arg(long, default_value_t = RealQueries::default().crop_share)]
    pub crop_share: f64,
    /// Replace OUT if it exists.
    #[arg(long)]
    pub overwrite: bool,
}

pub fn run(args: SynthArgs) -> anyhow::Result<()> {
    anyhow::ensure!(
        args.width >= 16 && args.height >= 16,
        "images must be at least 16 × 16 pixels"
    );
    anyhow::ensure!(args.photos >= 1, "a location needs at least one support photo");
    anyhow::ensure!(
        args.lens_k1.is_finite() && args.lens_k1.abs() <= 0.5,
        "--lens-k1 {} is not a lens (|k1| ≤ 0.5)",
        args.lens_k1
    );
    anyhow::ensure!(
        args.crop_share > 0.2 && args.crop_share <= 1.0,
        "--crop-share {} must be in (0.2, 1]",
        args.crop_share
    );
    let mut options = SynthOptions {
        support: args.photos,
        queries: args.queries,
        negatives: args.negatives,
        real_queries: RealQueries {
            lens_every: args.lens_every,
            lens_k1: args.lens_k1,
            crop_every: args.crop_every,
            crop_share: args.crop_share,
        },
        ..Default::default()
    };
    options.site.triangles = args.triangles;
    options.views.width = args.width;
    options.views.height = args.height;
    options.render.shadows = !args.no_shadows;
    options.render.antialias = match args.antialias.as_str() {
        "none" => Antialias::None,
        "full" => Antialias::Full,
        _ => Antialias::Adaptive,
    };
    options.check().context("the synthetic site's options")?;
    let start = Instant::now();
    let loc = generate(&options, &mut ChaCha8Rng::seed_from_u64(args.seed));
    let generated = start.elapsed();
    let name = format!("synth-{}", args.seed);
    let dir = write_synthetic_location(&loc, &name, &args.out, args.overwrite)
        .with_context(|| format!("writing the location to {}", args.out.display()))?;
    let total = start.elapsed();
    println!(
        "{name}: {} support photos, {} queries, {} negatives of {}x{}; mesh {} triangles, {} vertices",
        loc.support.len(),
        loc.queries.len(),
        loc.negatives.len(),
        args.width,
        args.height,
        loc.scene.mesh.num_triangles(),
        loc.scene.mesh.num_vertices()
    );
    println!(
        "wrote {} in {:.2} s (generate {:.2} s, write {:.2} s)",
        dir.display(),
        total.as_secs_f64(),
        generated.as_secs_f64(),
        (total - generated).as_secs_f64()
    );
    Ok(())
}
