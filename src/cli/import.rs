//! `gail import` and `gail export`: thin shells over `io::import`.

use std::path::PathBuf;

use anyhow::{Context, bail};
use clap::{Args, ValueEnum};

use crate::engine::cmp::not_above;
use crate::io::import::{
    ImportFormat, ImportOptions, ImportRequest, ImportSource, check_geo_reference, export_bundler,
    export_colmap, import, read_geo_reference, read_similarity,
};
use crate::io::location::GeoReference;

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum FormatArg {
    Colmap,
    Bundler,
    Open3d,
}

impl From<FormatArg> for ImportFormat {
    fn from(f: FormatArg) -> Self {
        match f {
            FormatArg::Colmap => ImportFormat::Colmap,
            FormatArg::Bundler => ImportFormat::Bundler,
            FormatArg::Open3d => ImportFormat::Open3d,
        }
    }
}

/// Turn calibrated photos and a mesh into a location folder.
#[derive(Debug, Args)]
#[command(after_help = "\
Examples:
  gail import --format colmap --cameras sparse/0 --images images --mesh site.ply --out sites/square
  gail import --format bundler --cameras bundle.out --images photos --mesh site.obj --out sites/old \\
    --geo-origin 48.7687,2.2906,95")]
pub struct ImportArgs {
    /// The calibration's format.
    #[arg(long, value_enum)]
    pub format: FormatArg,
    /// COLMAP model folder (text or binary), Bundler bundle.out, or Open3D .log.
    #[arg(long, value_name = "PATH")]
    pub cameras: PathBuf,
    /// The folder the calibration's image names are relative to.
    #[arg(long, value_name = "DIR")]
    pub images: PathBuf,
    /// The site's mesh (PLY or OBJ), in the frame the cameras are in (after --transform).
    #[arg(long, value_name = "FILE")]
    pub mesh: PathBuf,
    /// The location folder to create.
    #[arg(long, value_name = "LOCATION_DIR")]
    pub out: PathBuf,
    /// The location's name (default: the output folder's name).
    #[arg(long)]
    pub name: Option<String>,
    /// A 4×4 similarity matrix (text, row-major) mapping the cameras' frame to the mesh's.
    #[arg(long, value_name = "FILE")]
    pub transform: Option<PathBuf>,
    /// Bundler list.txt (default: list.txt beside bundle.out).
    #[arg(long, value_name = "FILE")]
    pub list: Option<PathBuf>,
    /// Open3D PinholeCameraIntrinsic JSON (required with --format open3d).
    #[arg(long, value_name = "FILE")]
    pub intrinsic: Option<PathBuf>,
    /// The frame's unit, stored in location.json (default: m for open3d, sfm otherwise).
    #[arg(long)]
    pub units: Option<String>,
    /// Geo reference as JSON: {"latitude", "longitude", "height", optional
    /// "enu_from_frame_wxyz", "metres_per_unit"}.
    #[arg(long, value_name = "FILE", conflicts_with = "geo_origin")]
    pub geo: Option<PathBuf>,
    /// The frame origin's WGS84 latitude, longitude (degrees) and ellipsoidal height (m).
    #[arg(long, value_name = "LAT,LON,HEIGHT", allow_hyphen_values = true)]
    pub geo_origin: Option<String>,
    /// Rotation enu_from_frame as a quaternion (default 1,0,0,0: the axes are east, north, up).
    #[arg(
        long,
        value_name = "W,X,Y,Z",
        requires = "geo_origin",
        allow_hyphen_values = true
    )]
    pub geo_enu_from_frame: Option<String>,
    /// Metres per frame unit for the geo reference (default 1).
    #[arg(long, requires = "geo_origin")]
    pub metres_per_unit: Option<f64>,
    /// Replace LOCATION_DIR if it exists.
    #[arg(long)]
    pub overwrite: bool,
    /// Copy the photos instead of hard-linking them.
    #[arg(long)]
    pub copy: bool,
    /// Warn about cameras whose view the mesh fills less than this share of.
    #[arg(long, default_value_t = 0.02, value_name = "FRACTION")]
    pub min_coverage: f64,
}

fn numbers<const N: usize>(flag: &str, text: &str) -> anyhow::Result<[f64; N]> {
    let v: Vec<f64> = text
        .split(',')
        .map(|t| t.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .with_context(|| format!("--{flag} {text:?}: expected {N} comma-separated numbers"))?;
    v.try_into()
        .map_err(|v: Vec<f64>| anyhow::anyhow!("--{flag} {text:?}: expected {N} numbers, found {}", v.len()))
}

fn geo_of(args: &ImportArgs) -> anyhow::Result<Option<GeoReference>> {
    if let Some(path) = &args.geo {
        return Ok(Some(read_geo_reference(path)?));
    }
    let Some(origin) = &args.geo_origin else {
        return Ok(None);
    };
    let [latitude, longitude, height] = numbers::<3>("geo-origin", origin)?;
    let enu_from_frame_wxyz = match &args.geo_enu_from_frame {
        Some(q) => {
            let q = numbers::<4>("geo-enu-from-frame", q)?;
            let n = q.iter().map(|x| x * x).sum::<f64>().sqrt();
            if not_above(n, 0.0) {
                bail!("--geo-enu-from-frame: a zero quaternion");
            }
            q.map(|x| x / n)
        }
        None => [1.0, 0.0, 0.0, 0.0],
    };
    let geo = GeoReference {
        latitude,
        longitude,
        height,
        enu_from_frame_wxyz,
        metres_per_unit: args.metres_per_unit.unwrap_or(1.0),
    };
    check_geo_reference(&geo).map_err(|m| anyhow::anyhow!("geo reference: {m}"))?;
    Ok(Some(geo))
}

pub fn run_import(args: ImportArgs) -> anyhow::Result<()> {
    let format = ImportFormat::from(args.format);
    if args.list.is_some() && format != ImportFormat::Bundler {
        bail!("--list is for --format bundler");
    }
    if args.intrinsic.is_some() && format != ImportFormat::Open3d {
        bail!("--intrinsic is for --format open3d");
    }
    let transform = args.transform.as_deref().map(read_similarity).transpose()?;
    let geo = geo_of(&args)?;
    let request = ImportRequest {
        source: ImportSource {
            format,
            cameras: args.cameras.clone(),
            images: args.images.clone(),
            list: args.list.clone(),
            intrinsic: args.intrinsic.clone(),
        },
        mesh: args.mesh.clone(),
        out: args.out.clone(),
        options: ImportOptions {
            name: args.name.clone(),
            units: args.units.clone(),
            transform,
            geo,
            overwrite: args.overwrite,
            copy_photos: args.copy,
            min_coverage: args.min_coverage,
            ..Default::default()
        },
    };
    let report = import(&request).context("import failed; nothing was written")?;
    print!("{report}");
    for w in &report.warnings {
        eprintln!("warning: {w}");
    }
    Ok(())
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ExportFormatArg {
    Colmap,
    Bundler,
}

/// Write a location's cameras back out as COLMAP text or Bundler.
#[derive(Debug, Args)]
#[command(after_help = "\
Examples:
  gail export --location sites/square --format colmap --out square-colmap")]
pub struct ExportArgs {
    /// The location folder to export.
    #[arg(long, value_name = "LOCATION_DIR")]
    pub location: PathBuf,
    #[arg(long, value_enum)]
    pub format: ExportFormatArg,
    /// The folder to write cameras.txt/images.txt/points3D.txt or bundle.out/list.txt into.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

pub fn run_export(args: ExportArgs) -> anyhow::Result<()> {
    let report = match args.format {
        ExportFormatArg::Colmap => export_colmap(&args.location, &args.out)?,
        ExportFormatArg::Bundler => export_bundler(&args.location, &args.out)?,
    };
    println!(
        "exported {} cameras to {} (image names relative to {})",
        report.photos,
        report
            .files
            .iter()
            .map(|f| f.display().to_string())
            .collect::<Vec<_>>()
            .join(", "),
        report.images_dir.display()
    );
    Ok(())
}
