//! `gail synth`: generate a synthetic location.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::engine::synth::{Antialias, SynthOptions, generate};
use crate::io::synth::write_synthetic_location;

/// Generate a synthetic location: a procedural site, support photos with
/// their exact cameras, `queries/` with their true cameras and `negatives/`
/// (photos of another site). The same seed writes the same bytes.
#[derive(Debug, clap::Args)]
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
    let mut options = SynthOptions {
        support: args.photos,
        queries: args.queries,
        negatives: args.negatives,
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
