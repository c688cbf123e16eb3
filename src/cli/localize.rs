//! `gail localize --location DIR [--location DIR …] PHOTO…`: one JSON object
//! per photo on stdout (README.md, "The result JSON"), in the order given.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::Context;

use crate::engine::calibrate::CalibrationMethod;
use crate::engine::deadline::NoDeadline;
use crate::engine::pipeline::{Env, PipelineOptions, PositionHint, Scope, Sites, localize};
use crate::engine::render::OverlayOptions;
use crate::io::clock::WallStopwatch;
use crate::io::image::{PhotoOptions, load_photo};

#[derive(Debug, clap::Args)]
#[command(after_help = "\
Examples:
  gail localize --location site photo.jpg
  gail localize --location sites/a --location sites/b --overlay out/ IMG_*.HEIC
  gail localize --location site --near 48.7687,2.2906,50 photo.jpg")]
pub struct LocalizeArgs {
    /// A location folder (repeat for several; every one votes).
    #[arg(long = "location", required = true)]
    pub locations: Vec<PathBuf>,
    /// Photos to localize.
    #[arg(required = true)]
    pub photos: Vec<PathBuf>,
    /// Search only this location (by name).
    #[arg(long)]
    pub only: Option<String>,
    /// Known focal length in pixels of the original photo.
    #[arg(long)]
    pub focal_px: Option<f64>,
    /// Calibration method.
    #[arg(long, value_enum)]
    pub method: Option<MethodArg>,
    /// Write `NAME.overlay.png` for each accepted photo into this folder.
    #[arg(long)]
    pub overlay: Option<PathBuf>,
    /// Where the photos were taken, `LAT,LON,RADIUS_M` (degrees, metres):
    /// only geo-referenced locations within the radius are searched, and a
    /// camera found farther away is refused. Without it, a photo's EXIF GPS
    /// narrows the geo-referenced locations the same way.
    #[arg(long, value_parser = parse_near)]
    pub near: Option<PositionHint>,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

/// `LAT,LON,RADIUS_M` → a checked [`PositionHint`].
fn parse_near(text: &str) -> Result<PositionHint, String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let [lat, lon, radius] = parts[..] else {
        return Err(format!("expected LAT,LON,RADIUS_M (three numbers), got {text:?}"));
    };
    let number = |what: &str, v: &str| {
        v.parse::<f64>()
            .map_err(|_| format!("the {what} {v:?} is not a number (LAT,LON,RADIUS_M)"))
    };
    PositionHint::new(
        number("latitude", lat)?,
        number("longitude", lon)?,
        number("radius", radius)?,
    )
}

#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum MethodArg {
    /// The paper's: Tsai calibration in RANSAC, scored on the mesh.
    Paper,
    /// P4Pf in LO-RANSAC, then non-linear refinement.
    Improved,
}

impl From<MethodArg> for CalibrationMethod {
    fn from(m: MethodArg) -> Self {
        match m {
            MethodArg::Paper => CalibrationMethod::Paper,
            MethodArg::Improved => CalibrationMethod::Improved,
        }
    }
}

/// The query camera's lens model.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum LensArg {
    /// No distortion (the paper's 7-parameter camera).
    Pinhole,
    /// Radial k1 (COLMAP's SIMPLE_RADIAL).
    SimpleRadial,
    /// Radial k1 and k2 (COLMAP's RADIAL).
    Radial,
    /// Radial k1, k2 and tangential p1, p2 (COLMAP's OPENCV) in the
    /// calibration, the tangential terms tried last (the default); the
    /// local SfM stays radial.
    Opencv,
}

impl LensArg {
    pub fn apply(self, options: &mut PipelineOptions) {
        use crate::engine::optim::RadialMode;
        let default = crate::engine::calibrate::default_radial();
        // The default's priors (`opencv` is the default model itself).
        let (sigma_k1, sigma_tangential) = match default {
            RadialMode::Prior {
                sigma_k1,
                sigma_tangential,
                ..
            } => (sigma_k1, sigma_tangential.unwrap_or(0.01)),
            RadialMode::Fixed => (0.25, 0.01),
        };
        options.calibration.radial = match self {
            LensArg::Pinhole => RadialMode::Fixed,
            LensArg::SimpleRadial => RadialMode::Prior {
                sigma_k1,
                sigma_k2: None,
                sigma_tangential: None,
            },
            LensArg::Radial => RadialMode::Prior {
                sigma_k1,
                sigma_k2: Some(sigma_k1),
                sigma_tangential: None,
            },
            LensArg::Opencv => RadialMode::Prior {
                sigma_k1,
                sigma_k2: Some(sigma_k1),
                sigma_tangential: Some(sigma_tangential),
            },
        };
        options.sfm.query_radial = !matches!(self, LensArg::Pinhole);
    }
}

/// Load the locations with a progress line on stderr.
pub fn open_sites(dirs: &[PathBuf]) -> anyhow::Result<Sites> {
    let progress = super::progress::Progress::new("indexing support photos");
    let sites = crate::io::sites::open_sites(dirs, &Default::default(), &|done, total| {
        progress.set(done, total)
    })
    .context("loading the locations")?;
    progress.finish();
    Ok(sites)
}

pub fn run(args: LocalizeArgs) -> anyhow::Result<()> {
    // The options first: a bad one is refused before any photo is indexed.
    let mut options = PipelineOptions::default();
    if let Some(m) = args.method {
        options.calibration.method = m.into();
    }
    options.check().context("the pipeline's options")?;
    let sites = open_sites(&args.locations)?;
    let scope_site = match &args.only {
        Some(name) => Some(
            sites
                .find(name)
                .with_context(|| format!("--only {name:?}: no such location among those loaded"))?,
        ),
        None => None,
    };
    let mut failures = 0;
    let stdout = std::io::stdout();
    for path in &args.photos {
        let line = match localize_one(
            &sites,
            path,
            scope_site,
            args.focal_px,
            args.near,
            &options,
            args.seed,
        ) {
            Ok((mut value, photo, result)) => {
                if let (Some(dir), true) = (&args.overlay, result.is_accepted()) {
                    match write_overlay(&sites, dir, path, &photo, &result) {
                        Ok(p) => value["overlay"] = p.display().to_string().into(),
                        Err(e) => value["overlay_error"] = format!("{e:#}").into(),
                    }
                }
                value
            }
            Err(e) => {
                failures += 1;
                serde_json::json!({ "photo": path.display().to_string(), "error": format!("{e:#}") })
            }
        };
        let mut out = stdout.lock();
        writeln!(out, "{line}")?;
        out.flush()?;
    }
    anyhow::ensure!(failures == 0, "{failures} photo(s) could not be read");
    Ok(())
}

fn localize_one(
    sites: &Sites,
    path: &Path,
    site: Option<usize>,
    focal_px: Option<f64>,
    near: Option<PositionHint>,
    options: &PipelineOptions,
    seed: u64,
) -> anyhow::Result<(
    serde_json::Value,
    PathBuf,
    crate::engine::result::LocalizationResult,
)> {
    let photo =
        load_photo(path, &PhotoOptions::default()).with_context(|| format!("reading {}", path.display()))?;
    let mut query = photo.as_query(focal_px, None);
    query.hint = near;
    let stopwatch = WallStopwatch::start();
    let env = Env {
        deadline: &NoDeadline,
        stopwatch: &stopwatch,
        progress: &|_| {},
    };
    let scope = Scope {
        site,
        exclude: Vec::new(),
    };
    let localization =
        localize(&query, sites, &scope, options, seed, &env).map_err(|e| anyhow::anyhow!("{e}"))?;
    let mut value = serde_json::to_value(&localization.result)?;
    value["photo"] = path.display().to_string().into();
    Ok((value, path.to_path_buf(), localization.result))
}

fn write_overlay(
    sites: &Sites,
    dir: &Path,
    path: &Path,
    _photo: &Path,
    result: &crate::engine::result::LocalizationResult,
) -> anyhow::Result<PathBuf> {
    let site = result
        .location
        .as_deref()
        .and_then(|n| sites.find(n))
        .context("the result names no loaded location")?;
    let camera = result.camera.as_ref().context("no camera")?;
    let (rgb, _) = crate::io::image::load_rgb(path, &PhotoOptions::default())
        .with_context(|| format!("reading {}", path.display()))?;
    // The camera at the original size: the renderer scales it to the photo's.
    let camera = crate::engine::pipeline::camera_from_result(camera);
    let image = crate::engine::render::render_overlay(
        &rgb,
        &camera,
        &sites.sites[site].caster,
        &OverlayOptions::default(),
    )?;
    let png = crate::io::image::encode_png(&image)?;
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "photo".into());
    let out = dir.join(format!("{stem}.overlay.png"));
    std::fs::write(&out, png).with_context(|| format!("writing {}", out.display()))?;
    Ok(out)
}
