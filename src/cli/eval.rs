//! `gail eval --location DIR [--negatives DIR] [--repeat N] [--json FILE]
//! [--known-intrinsics]`: leave-one-out re-localization of every support photo
//! (it is excluded from retrieval, so neither its features nor its camera
//! take part), the location's `queries/` when it has them, and photos of other
//! places that must be rejected. Prints a table in the style of the paper's
//! Table 1 and writes the JSON report (`engine::pipeline::eval::EvalReport`).

use std::path::{Path, PathBuf};

use anyhow::Context;

use crate::engine::deadline::{NoDeadline, Stopwatch};
use crate::engine::geometry::Camera;
use crate::engine::pipeline::eval::{CaseKind, EvalCase, EvalReport, summarize};
use crate::engine::pipeline::{Env, PipelineOptions, Scope, Sites, SupportRef, localize};
use crate::engine::variant::PhotoVariant;
use crate::io::clock::WallStopwatch;
use crate::io::image::{PhotoOptions, decode_photo};
use crate::io::location::Location;

use super::localize::MethodArg;
use crate::engine::calibrate::PointSource;
use crate::engine::calibrate::joint::JointOptions;

#[derive(Debug, clap::Args)]
#[command(after_help = "\
Examples:
  gail eval --location site --json report.json
  gail eval --location site --variant distort:-0.05 --variant jpeg:70
  gail eval --location site --fit-accuracy")]
pub struct EvalArgs {
    /// The location to evaluate.
    #[arg(long)]
    pub location: PathBuf,
    /// A folder of photos of other places (images, or a location folder):
    /// every one must be rejected. The location's own `negatives/` are used too.
    #[arg(long = "negatives")]
    pub negatives: Vec<PathBuf>,
    /// Localize every photo this many times (with different seeds).
    #[arg(long, default_value_t = 1)]
    pub repeat: u32,
    /// Write the JSON report here.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Use each photo's true intrinsics instead of the 7-parameter camera.
    #[arg(long)]
    pub known_intrinsics: bool,
    /// Measure the location's own scale of its stated accuracies, so that
    /// 68 % of its accepted photos are within them, and write it into its
    /// location.json (`accuracy`; with --known-intrinsics, its
    /// `known_intrinsics` part); the service and `gail localize` state
    /// accuracies with it from the next load. Needs at least 6 accepted photos.
    #[arg(long)]
    pub fit_accuracy: bool,
    /// Self-training, measured: localize the location's queries in order
    /// twice, first as they are, then promoting each accepted one into the
    /// support set (in memory, as the service's promote does) before the
    /// next; report both. The location's own photos are not evaluated.
    #[arg(long)]
    pub self_train: bool,
    #[arg(long, value_enum)]
    pub method: Option<MethodArg>,
    /// Evaluate at most this many support photos (spread evenly).
    #[arg(long)]
    pub limit: Option<usize>,
    /// Accepted photos whose position error exceeds this share of the camera's
    /// distance to the scene count as wrongly accepted.
    #[arg(long, default_value_t = 0.05)]
    pub tolerance: f64,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Where the calibration's 3D points come from (default: triangulated).
    #[arg(long, value_enum)]
    pub points: Option<PointsArg>,
    /// Pin the calibration's focal length to the reconstruction's when they
    /// differ by at most this share and the mesh leaves it loose (default
    /// 0.1; 0 turns it off, so that the validation checks the focal too).
    #[arg(long)]
    pub reconstruction_focal_gap: Option<f64>,
    /// Refine the calibrated camera and its points against the fixed support
    /// cameras when the adjustment ends at most this RMS, pixels (default 1;
    /// 0 turns the refinement off).
    #[arg(long)]
    pub support_refinement_max_rms: Option<f64>,
    /// The query camera's lens model, in the calibration and the local SfM
    /// (default: opencv, the tangential terms tried last in the calibration).
    #[arg(long, value_enum)]
    pub lens: Option<super::localize::LensArg>,
    /// The calibration's principal point policy (default: auto).
    #[arg(long, value_enum)]
    pub principal_point: Option<PrincipalPointArg>,
    /// The calibration keeps a lens only where it lowers the RMS over the
    /// pinhole's inliers by this share (default 0.25; a negative share: always).
    #[arg(long)]
    pub radial_min_gain: Option<f64>,
    /// The local SfM keeps the query's freed principal point only where it
    /// ends at least this share of the longer side from the centre.
    #[arg(long)]
    pub sfm_principal_point_min_offset: Option<f64>,
    /// … and at least this many standard deviations from it (0: no test).
    #[arg(long)]
    pub sfm_principal_point_min_z: Option<f64>,
    /// The local SfM keeps the query's lens only where it lowers the query's
    /// RMS by this share (default 0.5).
    #[arg(long)]
    pub sfm_radial_min_gain: Option<f64>,
    /// The calibration tries the reconstruction's lens when the
    /// reconstruction's lens gain reaches this share (default 0.3; 0: off).
    #[arg(long)]
    pub borrow_lens_min_gain: Option<f64>,
    /// Refuse a pinhole the model check refuses at once, without refitting
    /// it with a lens first.
    #[arg(long)]
    pub no_lens_refit: bool,
    /// The model check also refuses a ring of residuals at least 0.25 of
    /// the RMS and this many standard errors (default 5; 0: the share
    /// alone judges).
    #[arg(long)]
    pub bias_max_z: Option<f64>,
    /// Refit a refused pinhole with a lens even where the support cameras
    /// do not agree with their own matches.
    #[arg(long)]
    pub lens_refit_without_joint: bool,
    /// The calibration's prior deviation of the query lens's `k2` (default
    /// 0.25; 0: `k2` held at zero, `k1` alone).
    #[arg(long)]
    pub radial_k2_sigma: Option<f64>,
    /// Transform every evaluated photo, and its true camera with it, as a
    /// camera or a phone would have sent it: `distort:K1` (radial, on
    /// normalised coordinates), `crop:SHARE` (off-centre), `small:PX`,
    /// `portrait` (pixels turned, EXIF orientation set), `jpeg:Q`.
    /// Repeatable; applied in order.
    #[arg(long = "variant")]
    pub variants: Vec<PhotoVariant>,
}

#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum PrincipalPointArg {
    /// At the image centre.
    Centre,
    /// Free with a prior at the centre.
    Prior,
    /// Free where the geometry pins it and the data ask for it.
    Auto,
}

#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum PointsArg {
    /// The support features' mesh lifts (the paper).
    Mesh,
    /// Triangulated support tracks where they reproject well, mesh lifts elsewhere.
    Triangulated,
    /// Mesh lifts, kept where a triangulated track agrees.
    Verified,
}

struct Positive {
    name: String,
    path: PathBuf,
    truth: Camera,
    /// A query of queries.json (not a support photo left out).
    query: bool,
    /// The support photos to leave out: itself, if it is one, or a query's `exclude`.
    exclude: Vec<SupportRef>,
}

/// The flags of `gail eval` that set a pipeline option, by the option's
/// path ([`OptionsError::field`](crate::engine::options::OptionsError::field)):
/// a refused option names its flag too.
const OPTION_FLAGS: &[(&str, &str)] = &[
    (
        "calibration.reconstruction_focal_gap",
        "--reconstruction-focal-gap",
    ),
    ("calibration.joint.max_rms_px", "--support-refinement-max-rms"),
    ("calibration.radial_min_gain", "--radial-min-gain"),
    ("calibration.radial.sigma_k2", "--radial-k2-sigma"),
    (
        "sfm.query_principal_point_min_offset",
        "--sfm-principal-point-min-offset",
    ),
    ("sfm.query_principal_point_min_z", "--sfm-principal-point-min-z"),
    ("sfm.query_radial_min_gain", "--sfm-radial-min-gain"),
    (
        "borrow_reconstruction_lens.min_reconstruction_gain",
        "--borrow-lens-min-gain",
    ),
    ("model_fit.significance.max_bias_z", "--bias-max-z"),
];

/// The pipeline's options as the flags set them, checked
/// ([`PipelineOptions::check`]).
fn options_of(args: &EvalArgs) -> anyhow::Result<PipelineOptions> {
    let mut options = PipelineOptions::default();
    if let Some(m) = args.method {
        options.calibration.method = m.into();
    }
    if let Some(p) = args.points {
        options.calibration.points.source = match p {
            PointsArg::Mesh => PointSource::Mesh,
            PointsArg::Triangulated => PointSource::Triangulated,
            PointsArg::Verified => PointSource::Verified,
        };
    }
    if let Some(gap) = args.reconstruction_focal_gap {
        anyhow::ensure!(
            gap.is_finite() && gap >= 0.0,
            "--reconstruction-focal-gap must be a share ≥ 0, e.g. 0.1, or 0 for off (got {gap})"
        );
        options.calibration.reconstruction_focal_gap = (gap > 0.0).then_some(gap);
    }
    if let Some(max_rms_px) = args.support_refinement_max_rms {
        anyhow::ensure!(
            max_rms_px.is_finite() && max_rms_px >= 0.0,
            "--support-refinement-max-rms must be pixels ≥ 0, e.g. 1, or 0 for off (got {max_rms_px})"
        );
        options.calibration.joint = (max_rms_px > 0.0).then(|| JointOptions {
            max_rms_px,
            ..JointOptions::default()
        });
    }

    if let Some(lens) = args.lens {
        lens.apply(&mut options);
    }
    if let Some(pp) = args.principal_point {
        use crate::engine::calibrate::PrincipalPointPolicy;
        let default = crate::engine::calibrate::ImprovedOptions::default().principal_point;
        options.calibration.improved.principal_point = match (pp, default) {
            (PrincipalPointArg::Centre, _) => PrincipalPointPolicy::Centre,
            (PrincipalPointArg::Prior, PrincipalPointPolicy::Auto { sigma_ratio, .. }) => {
                PrincipalPointPolicy::Prior { sigma_ratio }
            }
            (PrincipalPointArg::Prior, _) => PrincipalPointPolicy::Prior { sigma_ratio: 0.05 },
            (PrincipalPointArg::Auto, d) => d,
        };
    }
    if let Some(share) = args.radial_min_gain {
        anyhow::ensure!(
            share.is_finite() && share <= 1.0,
            "--radial-min-gain must be a share ≤ 1, e.g. 0.25 (got {share})"
        );
        options.calibration.radial_min_gain = share;
    }
    if let Some(share) = args.sfm_principal_point_min_offset {
        anyhow::ensure!(
            share.is_finite() && share >= 0.0,
            "--sfm-principal-point-min-offset must be a share ≥ 0, e.g. 0.01 (got {share})"
        );
        options.sfm.query_principal_point_min_offset = share;
    }
    if let Some(z) = args.sfm_principal_point_min_z {
        anyhow::ensure!(
            z.is_finite() && z >= 0.0,
            "--sfm-principal-point-min-z must be ≥ 0, e.g. 3, or 0 for no test (got {z})"
        );
        options.sfm.query_principal_point_min_z = (z > 0.0).then_some(z);
    }
    if let Some(share) = args.sfm_radial_min_gain {
        anyhow::ensure!(
            share.is_finite() && share <= 1.0,
            "--sfm-radial-min-gain must be a share ≤ 1, e.g. 0.5 (got {share})"
        );
        options.sfm.query_radial_min_gain = share;
    }
    if let Some(share) = args.borrow_lens_min_gain {
        anyhow::ensure!(
            share.is_finite() && share >= 0.0,
            "--borrow-lens-min-gain must be a share ≥ 0, e.g. 0.3, or 0 for off (got {share})"
        );
        options.borrow_reconstruction_lens = (share > 0.0).then(|| crate::engine::pipeline::BorrowLens {
            min_reconstruction_gain: share,
            ..Default::default()
        });
    }
    if args.no_lens_refit {
        options.lens_refit_on_model_failure = false;
    }
    options.lens_refit_without_joint |= args.lens_refit_without_joint;
    if let Some(sigma) = args.radial_k2_sigma {
        anyhow::ensure!(
            sigma.is_finite() && sigma >= 0.0,
            "--radial-k2-sigma must be a deviation ≥ 0, e.g. 0.25, or 0 to hold k2 (got {sigma})"
        );
        if let crate::engine::optim::RadialMode::Prior { sigma_k2, .. } = &mut options.calibration.radial {
            *sigma_k2 = (sigma > 0.0).then_some(sigma);
        }
    }
    if let Some(z) = args.bias_max_z {
        anyhow::ensure!(
            z.is_finite() && z >= 0.0,
            "--bias-max-z must be a number of standard errors ≥ 0, e.g. 5, or 0 for off (got {z})"
        );
        if let Some(m) = options.model_fit.as_mut() {
            m.significance = (z > 0.0).then(|| crate::engine::validate::RingSignificance {
                max_bias_z: z,
                ..Default::default()
            });
        }
    }
    options.check().map_err(|e| {
        let flag = OPTION_FLAGS.iter().find(|(field, _)| *field == e.field);
        let what = flag.map_or("the pipeline's options", |(_, flag)| *flag);
        anyhow::Error::new(e).context(what)
    })?;
    Ok(options)
}

pub fn run(args: EvalArgs) -> anyhow::Result<()> {
    // The options first: a bad flag is refused before any photo is indexed.
    let options = options_of(&args)?;
    let location =
        Location::open(&args.location).with_context(|| format!("opening {}", args.location.display()))?;
    let mut sites = super::localize::open_sites(std::slice::from_ref(&args.location))?;
    let site = sites.find(location.name()).context("the location did not load")?;
    let mut positives = Vec::new();
    let cameras = location.cameras();
    let n = cameras.len();
    let take: Vec<usize> = match args.limit {
        Some(l) if l < n => (0..l).map(|i| i * n / l).collect(),
        _ => (0..n).collect(),
    };
    for i in take {
        let name = location.meta.photos[i].image.clone();
        let exclude = support_refs(&sites, site, std::slice::from_ref(&name));
        positives.push(Positive {
            name,
            path: location.photo_path(i),
            truth: cameras[i],
            query: false,
            exclude,
        });
    }
    for q in location.queries()? {
        positives.push(Positive {
            name: q.path.display().to_string(),
            exclude: support_refs(&sites, site, &q.exclude),
            path: q.path,
            truth: q.truth,
            query: true,
        });
    }
    if args.self_train {
        anyhow::ensure!(
            !args.fit_accuracy && args.repeat == 1,
            "--self-train goes without --fit-accuracy and --repeat"
        );
        let queries: Vec<Positive> = positives.into_iter().filter(|p| p.query).collect();
        anyhow::ensure!(
            !queries.is_empty(),
            "--self-train needs queries: {} has no queries/queries.json",
            args.location.display()
        );
        return self_train(&args, &location, &mut sites, &queries, &options);
    }
    let mut negatives = location.negatives()?;
    for dir in &args.negatives {
        negatives.extend(negative_photos(dir)?);
    }

    let total = (positives.len() + negatives.len()) * args.repeat as usize;
    let progress = super::progress::Progress::new("localizing");
    let mut cases = Vec::with_capacity(total);
    let mut done = 0;
    for r in 0..args.repeat {
        let seed = args.seed.wrapping_add(r as u64);
        for p in &positives {
            let exclude: Vec<_> = p.exclude.iter().filter_map(|s| sites.photo_id(*s)).collect();
            let (case, _) = run_case(
                &sites,
                &p.path,
                &p.name,
                CaseKind::Positive,
                Some(&p.truth),
                exclude,
                args.known_intrinsics,
                &args.variants,
                &options,
                seed,
            )?;
            cases.push(case);
            done += 1;
            progress.set(done, total);
        }
        for path in &negatives {
            let name = path.display().to_string();
            let (case, _) = run_case(
                &sites,
                path,
                &name,
                CaseKind::Negative,
                None,
                Vec::new(),
                false,
                &args.variants,
                &options,
                seed,
            )?;
            cases.push(case);
            done += 1;
            progress.set(done, total);
        }
    }
    progress.finish();
    let report = summarize(&cases, args.tolerance);
    let variants: Vec<String> = args.variants.iter().map(|v| v.to_string()).collect();
    print_table(
        location.name(),
        &location.meta.units,
        &report,
        args.known_intrinsics,
        &variants,
    );
    if let Some(path) = &args.json {
        let json = serde_json::to_vec_pretty(&report)?;
        std::fs::write(path, json).with_context(|| format!("writing {}", path.display()))?;
        println!("report written to {}", path.display());
    }
    if args.fit_accuracy {
        let s = &sites.sites[site];
        let current = if args.known_intrinsics {
            s.accuracy_known_intrinsics
        } else {
            s.accuracy
        };
        fit_accuracy(&args.location, &report, current, args.known_intrinsics)?;
    }
    Ok(())
}

/// `--fit-accuracy`: the scale measured on `report`, written into the
/// location's `location.json`.
fn fit_accuracy(
    dir: &Path,
    report: &crate::engine::pipeline::eval::EvalReport,
    current: crate::engine::pipeline::AccuracyScale,
    known_intrinsics: bool,
) -> anyhow::Result<()> {
    use crate::engine::pipeline::eval::fit_accuracy_scale;
    const MIN_CASES: usize = 6;
    let fit = fit_accuracy_scale(report, current, MIN_CASES).with_context(|| {
        format!(
            "--fit-accuracy needs at least {MIN_CASES} accepted photos that state an accuracy ({} did)",
            report.accuracy_coverage.cases
        )
    })?;
    let scale = crate::engine::pipeline::AccuracyScale::new(fit.position, fit.rotation)
        .map_err(|e| anyhow::anyhow!("the fitted scale is out of range: {e}"))?;
    let mut meta = crate::io::location::read_location_file(dir)?;
    let mut accuracy = meta.accuracy.unwrap_or(crate::io::location::AccuracyJson {
        position_factor: 1.0,
        rotation_factor: 1.0,
        cases: 0,
        known_intrinsics: None,
    });
    if known_intrinsics {
        accuracy.known_intrinsics = Some(crate::io::location::AccuracyFactors {
            position_factor: scale.position,
            rotation_factor: scale.rotation,
            cases: fit.cases,
        });
    } else {
        (accuracy.position_factor, accuracy.rotation_factor, accuracy.cases) =
            (scale.position, scale.rotation, fit.cases);
    }
    meta.accuracy = Some(accuracy);
    crate::io::location::write_location_file(dir, &meta)?;
    let share = |v: Option<f64>| v.map_or("–".to_string(), |v| format!("{:.0} %", 100.0 * v));
    println!(
        "accuracy scale{} fitted on {} accepted photos: position {:.3} (was {:.3}), rotation {:.3} (was {:.3}); \
         held-out coverage (fitted on half, checked on the other): position {}, rotation {}; written to {}",
        if known_intrinsics {
            " (known intrinsics)"
        } else {
            ""
        },
        fit.cases,
        scale.position,
        current.position,
        scale.rotation,
        current.rotation,
        share(fit.cross_validated.position),
        share(fit.cross_validated.rotation),
        dir.join(crate::io::location::META_FILE).display()
    );
    Ok(())
}

/// `--self-train`: the queries in order without, then with, each accepted
/// one promoted into the support set before the next.
fn self_train(
    args: &EvalArgs,
    location: &Location,
    sites: &mut Sites,
    queries: &[Positive],
    options: &PipelineOptions,
) -> anyhow::Result<()> {
    let mut reports = Vec::with_capacity(2);
    let mut promoted = 0usize;
    for promote in [false, true] {
        let progress = super::progress::Progress::new(if promote {
            "localizing, self-training"
        } else {
            "localizing"
        });
        let mut cases = Vec::with_capacity(queries.len());
        for (i, p) in queries.iter().enumerate() {
            let exclude: Vec<_> = p.exclude.iter().filter_map(|s| sites.photo_id(*s)).collect();
            let (case, bytes) = run_case(
                sites,
                &p.path,
                &p.name,
                CaseKind::Positive,
                Some(&p.truth),
                exclude,
                args.known_intrinsics,
                &args.variants,
                options,
                args.seed,
            )?;
            if promote && case.result.is_accepted() {
                promote_in_memory(sites, &case.result, &bytes, format!("self-train/{i:04}"))
                    .with_context(|| format!("promoting {}", p.name))?;
                promoted += 1;
            }
            cases.push(case);
            progress.set(i + 1, queries.len());
        }
        progress.finish();
        reports.push(summarize(&cases, args.tolerance));
    }
    let variants: Vec<String> = args.variants.iter().map(|v| v.to_string()).collect();
    print_table(
        location.name(),
        &location.meta.units,
        &reports[1],
        args.known_intrinsics,
        &variants,
    );
    let (without, with) = (&reports[0], &reports[1]);
    let median = |m: Option<f64>| m.map_or("–".to_string(), |m| format!("{m:.4}"));
    println!(
        "self-training over {} queries in order: registered {:.1} % without, {:.1} % with ({} promoted); wrongly accepted {} without, {} with; median position error {} without, {} with",
        queries.len(),
        100.0 * without.registered_after_validation,
        100.0 * with.registered_after_validation,
        promoted,
        without.wrongly_accepted,
        with.wrongly_accepted,
        median(without.position_error.median),
        median(with.position_error.median),
    );
    if let Some(path) = &args.json {
        let json = serde_json::to_vec_pretty(&serde_json::json!({
            "self_training": { "queries": queries.len(), "promoted": promoted },
            "without": without,
            "with": with,
        }))?;
        std::fs::write(path, json).with_context(|| format!("writing {}", path.display()))?;
        println!("report written to {}", path.display());
    }
    Ok(())
}

/// An accepted photo added to its location's support set in memory, as the
/// service's promote adds it (decoded and described as support photos are).
fn promote_in_memory(
    sites: &mut Sites,
    result: &crate::engine::result::LocalizationResult,
    photo: &[u8],
    name: String,
) -> anyhow::Result<()> {
    let camera = crate::engine::pipeline::camera_from_result(result.camera.as_ref().context("no camera")?);
    let location = result
        .location
        .as_deref()
        .context("the result names no location")?;
    let site = sites.find(location).context("the location is not loaded")?;
    let load = crate::io::sites::SiteLoadOptions::default();
    let f = crate::io::sites::support_photo_features(photo, &camera, &load)?;
    let prepared = sites
        .prepare_photo(
            site,
            name,
            &camera,
            f.size,
            f.features,
            &load.index.support,
            &load.verify,
        )
        .context("the location is not loaded")?;
    sites.add_photo(prepared)?;
    Ok(())
}

/// The loaded support photos of `site` named (by their `location.json` image path).
fn support_refs(sites: &Sites, site: usize, names: &[String]) -> Vec<SupportRef> {
    let photos = &sites.sites[site].support.photos;
    names
        .iter()
        .filter_map(|n| photos.iter().position(|p| &p.name == n))
        .map(|photo| SupportRef { site, photo })
        .collect()
}

/// Images in `dir`: a location folder's support photos, or the images in it.
fn negative_photos(dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    if dir.join(crate::io::location::META_FILE).is_file() {
        let meta = crate::io::location::read_location_file(dir)?;
        return Ok(meta.photos.iter().map(|p| dir.join(&p.image)).collect());
    }
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).with_context(|| format!("reading {}", dir.display()))? {
        let path = entry?.path();
        let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
        if matches!(ext.as_deref(), Some("jpg" | "jpeg" | "png")) {
            out.push(path);
        }
    }
    out.sort();
    anyhow::ensure!(!out.is_empty(), "{}: no JPEG or PNG photos", dir.display());
    Ok(out)
}

#[allow(clippy::too_many_arguments)]
fn run_case(
    sites: &Sites,
    path: &Path,
    name: &str,
    kind: CaseKind,
    truth: Option<&Camera>,
    exclude: Vec<crate::engine::retrieval::PhotoId>,
    known_intrinsics: bool,
    variants: &[PhotoVariant],
    options: &PipelineOptions,
    seed: u64,
) -> anyhow::Result<(EvalCase, Vec<u8>)> {
    let mut bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    let mut truth = truth.copied();
    if !variants.is_empty() {
        // A negative has no camera: a stand-in of its size carries the pixels.
        let camera = match truth {
            Some(t) => t,
            None => {
                let (w, h, _) = crate::io::image::probe_dimensions(&bytes)
                    .with_context(|| format!("reading {}", path.display()))?;
                let k = crate::engine::geometry::Intrinsics::centred(w, h, w.max(h) as f64);
                Camera::new(k, Default::default())
            }
        };
        let (b, c) = crate::io::variant::apply_variants(&bytes, &camera, variants)
            .with_context(|| format!("making the variant of {}", path.display()))?;
        bytes = b;
        truth = truth.map(|_| c);
    }
    let truth = truth.as_ref();
    let stopwatch = WallStopwatch::start();
    let photo = decode_photo(&bytes, &PhotoOptions::default())
        .with_context(|| format!("reading {}", path.display()))?;
    let intrinsics = match (known_intrinsics, truth) {
        (true, Some(t)) => Some(t.intrinsics.scaled(photo.scale)),
        _ => None,
    };
    let query = photo.as_query(None, intrinsics);
    let env = Env {
        deadline: &NoDeadline,
        stopwatch: &stopwatch,
        progress: &|_| {},
    };
    let scope = Scope { site: None, exclude };
    let localization =
        localize(&query, sites, &scope, options, seed, &env).map_err(|e| anyhow::anyhow!("{e}"))?;
    let seconds = stopwatch.elapsed_ms() / 1e3;
    let detail = localization.trace.summary();
    let calibrated = localization.trace.calibrated.map(|c| c.scaled(1.0 / photo.scale));
    let scene_distance = truth.and_then(|t| {
        let site = localization.trace.site?;
        scene_distance(&sites.sites[site].caster, t)
    });
    Ok((
        EvalCase {
            name: name.to_owned(),
            kind,
            result: localization.result,
            calibrated,
            truth: truth.copied(),
            scene_distance,
            seconds,
            detail,
        },
        bytes,
    ))
}

/// The distance from the camera to the mesh along its optical axis (or to
/// the mesh's centre when the axis misses it).
fn scene_distance(caster: &crate::engine::mesh::RayCaster, camera: &Camera) -> Option<f64> {
    let k = &camera.intrinsics;
    let centre = nalgebra::Point2::new(k.cx, k.cy);
    let ray = camera.ray_in_world(&centre)?;
    caster
        .closest_hit(&ray, f64::INFINITY)
        .map(|h| h.distance)
        .or_else(|| Some((caster.mesh().bounds().centre() - camera.position()).norm()))
}

fn fmt(v: Option<f64>, digits: usize) -> String {
    v.map(|x| format!("{x:.digits$}")).unwrap_or_else(|| "–".into())
}

fn print_table(name: &str, units: &str, r: &EvalReport, known: bool, variants: &[String]) {
    let unit = if units == "m" { "m" } else { "units" };
    println!();
    println!(
        "{name}: {} photos, {} camera{}",
        r.images,
        if known {
            "known intrinsics"
        } else {
            "unknown intrinsics"
        },
        if variants.is_empty() {
            String::new()
        } else {
            format!(", variant {}", variants.join(" then "))
        }
    );
    println!(
        "| registered before validation | registered after validation | position error mean / median ({unit}) | before validation mean / median | rotation mean / median (°) | focal error median (%) | wrongly accepted | negatives accepted | s/photo median (positives) |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- | --- | --- |");
    println!(
        "| {:.1} % | {:.1} % | {} / {} | {} / {} | {} / {} | {} | {} | {} of {} | {} |",
        100.0 * r.registered_before_validation,
        100.0 * r.registered_after_validation,
        fmt(r.position_error.mean, 4),
        fmt(r.position_error.median, 4),
        fmt(r.position_error_before_validation.mean, 4),
        fmt(r.position_error_before_validation.median, 4),
        fmt(r.rotation_error_deg.mean, 3),
        fmt(r.rotation_error_deg.median, 3),
        fmt(r.focal_error_pct.median, 2),
        r.wrongly_accepted,
        r.negatives.accepted,
        r.negatives.count,
        fmt(r.seconds_per_query.median, 3),
    );
    let s = &r.stage_ms_median;
    println!(
        "median ms per stage (positives): retrieval {:.0}, reconstruction {:.0}, calibration {:.0}, validation {:.0}, total {:.0}",
        s.retrieval, s.reconstruction, s.calibration, s.validation, s.total
    );
    let j = &r.rejected_at;
    println!(
        "positives rejected at: retrieval {}, reconstruction {}, calibration {}, validation {}",
        j.retrieval, j.reconstruction, j.calibration, j.validation
    );
    let c = &r.accuracy_coverage;
    let share = |v: Option<f64>| v.map_or("–".to_string(), |v| format!("{:.0} %", 100.0 * v));
    println!(
        "accuracy coverage (accepted within their stated 68 % accuracy, of {}): position {}, rotation {}",
        c.cases,
        share(c.position),
        share(c.rotation)
    );
}
