//! `gail index --location DIR [--force]`: build or refresh a location's
//! derived data in `DIR/.gail-cache/` (support features lifted onto the
//! mesh, support–support matches, retrieval vocabulary and index) with a
//! progress bar, then say what was done and how long it took.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::Context;

use super::progress::Progress;
use crate::engine::mesh::RayCaster;
use crate::engine::support::SupportStage;
use crate::io::location::Location;
use crate::io::retrieval_cache::index_path;
use crate::io::support_cache::{IndexOptions, load_or_build_support, support_path};

#[derive(Debug, clap::Args)]
#[command(after_help = "\
Examples:
  gail index --location site           build, or refresh what is stale
  gail index --location site --force   rebuild everything")]
pub struct IndexArgs {
    /// The location folder (location.json, mesh, images).
    #[arg(long)]
    pub location: PathBuf,
    /// Rebuild even if the cache is fresh.
    #[arg(long)]
    pub force: bool,
}

fn secs(d: Duration) -> String {
    format!("{:.2} s", d.as_secs_f64())
}

pub fn run(args: IndexArgs) -> anyhow::Result<()> {
    let start = Instant::now();
    let location =
        Location::open(&args.location).with_context(|| format!("opening {}", args.location.display()))?;
    let caster = RayCaster::new(&location.mesh, &Default::default());
    let opened = start.elapsed();
    println!(
        "{}: {} support photos, mesh of {} triangles (opened and indexed for ray casting in {})",
        location.name(),
        location.meta.photos.len(),
        location.mesh.num_triangles(),
        secs(opened)
    );
    let bar = Progress::new("features");
    let progress = |stage, done, total| {
        let label = match stage {
            SupportStage::Features => "features",
            SupportStage::Vocabulary => "neighbours",
            SupportStage::Pairs => "pairs",
        };
        bar.set_stage(label, done, total)
    };
    let options = IndexOptions::default();
    let result = load_or_build_support(&location.dir, &location, &caster, &options, args.force, &progress);
    bar.finish();
    let (set, index, report) = result.with_context(|| format!("indexing {}", args.location.display()))?;
    for why in &report.stale_reasons {
        println!("rebuilt because {why}");
    }
    if report.loaded {
        println!("cache is fresh: nothing to do (read in {})", secs(report.load));
    } else {
        if report.extracted {
            println!(
                "features: {} photos, {} features ({:.0} a photo), {} lifted onto the mesh ({:.1} %) in {}",
                report.photos,
                report.features,
                report.features as f64 / report.photos.max(1) as f64,
                report.lifted,
                100.0 * report.lifted as f64 / report.features.max(1) as f64,
                secs(report.features_time)
            );
        }
        println!(
            "retrieval: vocabulary of {} words, {} photos indexed in {}",
            report.vocabulary_words,
            index.num_photos(),
            secs(report.vocabulary_time)
        );
        if report.extracted {
            let matches: usize = set.pairs.iter().map(|p| p.matches.len()).sum();
            println!(
                "pairs: {} kept, {} ratio-test matches, in {}",
                report.pairs,
                matches,
                secs(report.pairs_time)
            );
        }
        println!(
            "wrote {} and {} in {}",
            support_path(&location.dir).display(),
            index_path(&location.dir).display(),
            secs(report.write_time)
        );
    }
    println!(
        "support set {:.1} MB in memory; total {}",
        set.memory_bytes() as f64 / 1e6,
        secs(start.elapsed())
    );
    Ok(())
}
