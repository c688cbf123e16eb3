//! Synthetic sites: a procedurally built place, photos of it rendered by ray
//! casting with their exact cameras, query photos with their ground truth,
//! and negative photos of a different site.
//!
//! Pure computation (the io layer's `io::synth` writes the result as a
//! location folder). Deterministic: all randomness comes from the RNG passed
//! to [`generate`]; each photo draws from its own ChaCha stream seeded from
//! it, and pixels are computed independently, so rayon's scheduling cannot
//! change a byte.
//!
//! - [`scene`]: geometry and materials ([`build_scene`], [`SiteOptions`]).
//! - [`texture`]: the procedural albedo, a function of the 3D point.
//! - [`views`]: camera placement ([`ViewOptions`]).
//! - [`render`]: shading, film and noise ([`RenderOptions`]).

pub mod render;
pub mod scene;
pub mod texture;
pub mod views;

use image::RgbImage;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

pub use render::{Antialias, RenderOptions, render};
pub use scene::{Facade, Layout, Scene, SiteOptions, build_scene};
pub use views::{Jitter, Tour, ViewOptions, Viewpoint, camera_at, sample_camera};

use crate::engine::geometry::Camera;
use crate::engine::mesh::{RayCaster, RayCasterOptions};
use crate::engine::options::{self as opt, Checked};

/// Options of [`generate`]. The default makes a test-sized location: 32
/// support photos, 6 queries and 4 negatives of 640 × 480 pixels on a site of
/// about 150,000 triangles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SynthOptions {
    pub site: SiteOptions,
    /// Number of support photos (default 32: along the walk, each then
    /// overlaps two or three others on either side), queries (6) and
    /// negatives (4).
    pub support: usize,
    pub queries: usize,
    pub negatives: usize,
    pub views: ViewOptions,
    pub render: RenderOptions,
    pub caster: RayCasterOptions,
    /// Queries as cameras write them (their true cameras moved with the
    /// pixels, [`crate::engine::variant`]).
    pub real_queries: RealQueries,
}

/// Which queries of a synthetic site keep a lens distortion or are cropped
/// off-centre, as photos straight from a camera or an editor are.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RealQueries {
    /// Every this-many-th query (the last of each run: queries `n−1`,
    /// `2n−1`, …) gets the radial distortion `lens_k1` (0: none).
    pub lens_every: usize,
    pub lens_k1: f64,
    /// Every this-many-th query is cropped off-centre to `crop_share` of
    /// each side (0: none); a query may get both.
    pub crop_every: usize,
    pub crop_share: f64,
}

impl RealQueries {
    /// No lens, no crop: every query as rendered.
    pub const NONE: Self = Self {
        lens_every: 0,
        lens_k1: 0.0,
        crop_every: 0,
        crop_share: 1.0,
    };

    /// The variants of query `i`.
    pub fn of(&self, i: usize) -> (Option<f64>, Option<f64>) {
        let hit = |every: usize| every > 0 && i % every == every - 1;
        (
            hit(self.lens_every).then_some(self.lens_k1),
            hit(self.crop_every).then_some(self.crop_share),
        )
    }
}

impl Default for RealQueries {
    /// The mix `gail synth --lens-every 3 --crop-every 4` asks for: every third query with a barrel distortion of `k1 = −0.12` (a phone's
    /// wide lens, uncorrected), every fourth cropped to 80 % off-centre.
    fn default() -> Self {
        Self {
            lens_every: 3,
            lens_k1: -0.12,
            crop_every: 4,
            crop_share: 0.8,
        }
    }
}

impl Default for SynthOptions {
    fn default() -> Self {
        Self {
            site: SiteOptions::default(),
            support: 32,
            queries: 6,
            negatives: 4,
            views: ViewOptions::default(),
            render: RenderOptions::default(),
            caster: RayCasterOptions::default(),
            real_queries: RealQueries::NONE,
        }
    }
}

impl RealQueries {
    /// Refuses a NaN or infinite `lens_k1` and a crop share outside (0, 1].
    pub fn check(&self) -> Checked {
        opt::finite("lens_k1", self.lens_k1)?;
        opt::probability("crop_share", self.crop_share)
    }
}

impl SynthOptions {
    /// Checks the site, the views, the rendering, the caster and the real
    /// queries.
    pub fn check(&self) -> Checked {
        opt::nested("site", self.site.check())?;
        opt::nested("views", self.views.check())?;
        opt::nested("render", self.render.check())?;
        opt::nested("caster", self.caster.check())?;
        opt::nested("real_queries", self.real_queries.check())
    }
}

impl SynthOptions {
    /// A small location for unit and integration tests (a second or two):
    /// 6 support photos, 2 queries, 2 negatives of 192 × 144 on 40,000 triangles.
    pub fn tiny() -> Self {
        Self {
            site: SiteOptions {
                triangles: 40_000,
                ..Default::default()
            },
            support: 6,
            queries: 2,
            negatives: 2,
            views: ViewOptions {
                width: 192,
                height: 144,
                ..Default::default()
            },
            real_queries: RealQueries::NONE,
            ..Default::default()
        }
    }
}

/// A rendered photo and the exact camera that took it.
#[derive(Clone, Debug, PartialEq)]
pub struct SynthPhoto {
    /// Short stable name ("0000", "0001", …), unique within its set.
    pub name: String,
    pub camera: Camera,
    pub image: RgbImage,
}

/// A generated location.
#[derive(Clone, Debug)]
pub struct SyntheticLocation {
    pub scene: Scene,
    /// Support photos along a walk around the plaza, so neighbours overlap.
    pub support: Vec<SynthPhoto>,
    /// Query photos from other viewpoints; their cameras are the ground truth.
    pub queries: Vec<SynthPhoto>,
    /// The other site the negatives show (`None` when there are none).
    pub negative_scene: Option<Scene>,
    /// Photos of the other site: no camera on `scene` explains them.
    pub negatives: Vec<SynthPhoto>,
}

/// How the viewpoints of a set of photos are chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Coverage<'a> {
    /// Evenly spaced along a photographers' walk, each spread by the
    /// jitter: neighbouring photos overlap (the support photos).
    Along(&'a Tour, Jitter),
    /// At random positions along the walk, spread by the jitter, with any
    /// focal length of the range: photos taken where others were (queries).
    Near(&'a Tour, Jitter),
    /// Uniformly at random ([`sample_camera`]).
    Random,
}

/// The support photos' spread about their place on the walk: a few degrees,
/// a few per cent.
pub const SUPPORT_JITTER: Jitter = Jitter {
    azimuth: 0.03,
    target_height: 0.4,
    offset: 0.06,
    distance: 0.06,
    height: 0.1,
    focal: 0.05,
};

/// The queries' spread: twice the supports'; their focal length is drawn
/// anew.
pub const QUERY_JITTER: Jitter = Jitter {
    azimuth: 0.06,
    target_height: 0.8,
    offset: 0.12,
    distance: 0.12,
    height: 0.1,
    focal: 0.0,
};

/// Photos of `scene`: photo `i` samples its camera and renders from the ChaCha
/// stream `i` of `seed`, so any photo can be regenerated on its own.
pub fn photos(
    scene: &Scene,
    caster: &RayCaster,
    options: &SynthOptions,
    count: usize,
    coverage: Coverage,
    seed: u64,
) -> Vec<SynthPhoto> {
    (0..count)
        .map(|i| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            rng.set_stream(i as u64);
            let camera = match coverage {
                Coverage::Along(tour, jitter) => {
                    let s = (i as f64 + 0.5 + rng.random_range(-0.25..0.25)) / count as f64;
                    camera_at(scene, caster, &options.views, &tour.at(s), &jitter, &mut rng)
                }
                Coverage::Near(tour, jitter) => {
                    let s = rng.random_range(0.0..1.0);
                    let (lo, hi) = options.views.focal;
                    let viewpoint = Viewpoint {
                        focal: if hi > lo { rng.random_range(lo..hi) } else { lo },
                        ..tour.at(s)
                    };
                    camera_at(scene, caster, &options.views, &viewpoint, &jitter, &mut rng)
                }
                Coverage::Random => sample_camera(scene, caster, &options.views, None, &mut rng),
            };
            let image = render(scene, caster, &camera, &options.render, &mut rng);
            SynthPhoto {
                name: format!("{i:04}"),
                camera,
                image,
            }
        })
        .collect()
}

/// Generate a location: the site, its support photos and queries, and
/// negatives of another site built from the same RNG.
pub fn generate(options: &SynthOptions, rng: &mut impl Rng) -> SyntheticLocation {
    let site_seed: u64 = rng.random();
    let support_seed: u64 = rng.random();
    let query_seed: u64 = rng.random();
    let negative_site_seed: u64 = rng.random();
    let negative_seed: u64 = rng.random();
    let tour_seed: u64 = rng.random();
    let scene = build_scene(&options.site, &mut ChaCha8Rng::seed_from_u64(site_seed));
    let caster = RayCaster::new(&scene.mesh, &options.caster);
    // Support photos and queries along one walk: a collection dense enough to
    // be reconstructed, and queries taken where its photographers stood.
    let tour = Tour::random(&options.views, &mut ChaCha8Rng::seed_from_u64(tour_seed));
    let support = photos(
        &scene,
        &caster,
        options,
        options.support,
        Coverage::Along(&tour, SUPPORT_JITTER),
        support_seed,
    );
    let queries = photos(
        &scene,
        &caster,
        options,
        options.queries,
        Coverage::Near(&tour, QUERY_JITTER),
        query_seed,
    )
    .into_iter()
    .enumerate()
    .map(|(i, mut photo)| {
        let (lens, crop) = options.real_queries.of(i);
        if let Some(k1) = lens {
            (photo.image, photo.camera) = crate::engine::variant::distort(&photo.image, &photo.camera, k1);
        }
        if let Some(share) = crop {
            (photo.image, photo.camera) = crate::engine::variant::crop(&photo.image, &photo.camera, share);
        }
        photo
    })
    .collect();
    drop(caster);
    let (negative_scene, negatives) = if options.negatives > 0 {
        let other = build_scene(&options.site, &mut ChaCha8Rng::seed_from_u64(negative_site_seed));
        let caster = RayCaster::new(&other.mesh, &options.caster);
        let negatives = photos(
            &other,
            &caster,
            options,
            options.negatives,
            Coverage::Random,
            negative_seed,
        );
        (Some(other), negatives)
    } else {
        (None, Vec::new())
    };
    SyntheticLocation {
        scene,
        support,
        queries,
        negative_scene,
        negatives,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Point2, Vector3};

    fn digest(bytes: impl IntoIterator<Item = u8>) -> u64 {
        // FNV-1a: enough to compare outputs.
        bytes.into_iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
            (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
        })
    }

    fn location_digest(loc: &SyntheticLocation) -> u64 {
        let mesh = loc
            .scene
            .mesh
            .positions()
            .iter()
            .flat_map(|p| p.coords.iter().flat_map(|c| c.to_le_bytes()).collect::<Vec<_>>())
            .chain(
                loc.scene
                    .mesh
                    .triangles()
                    .iter()
                    .flat_map(|t| t.iter().flat_map(|i| i.to_le_bytes())),
            );
        let photos = loc
            .support
            .iter()
            .chain(&loc.queries)
            .chain(&loc.negatives)
            .flat_map(|p| p.image.as_raw().iter().copied());
        digest(mesh.chain(photos))
    }

    fn tiny(seed: u64) -> SyntheticLocation {
        generate(&SynthOptions::tiny(), &mut ChaCha8Rng::seed_from_u64(seed))
    }

    #[test]
    fn real_queries_keep_a_lens_or_an_off_centre_crop_with_their_true_cameras() {
        let mix = RealQueries::default();
        assert_eq!(mix.of(0), (None, None));
        assert_eq!(mix.of(2), (Some(-0.12), None));
        assert_eq!(mix.of(3), (None, Some(0.8)));
        assert_eq!(mix.of(11), (Some(-0.12), Some(0.8)));
        assert_eq!(RealQueries::NONE.of(11), (None, None));
        let options = SynthOptions {
            queries: 4,
            real_queries: mix,
            ..SynthOptions::tiny()
        };
        let site = generate(&options, &mut ChaCha8Rng::seed_from_u64(4));
        let plain = generate(
            &SynthOptions {
                real_queries: RealQueries::NONE,
                ..options
            },
            &mut ChaCha8Rng::seed_from_u64(4),
        );
        let (q, p) = (&site.queries, &plain.queries);
        assert_eq!(q[0], p[0]);
        assert_eq!(q[2].camera.intrinsics.distortion.k1, -0.12);
        assert_eq!(q[2].camera.cam_from_world, p[2].camera.cam_from_world);
        assert_ne!(q[2].image, p[2].image);
        let k = &q[3].camera.intrinsics;
        assert_eq!((q[3].image.width(), q[3].image.height()), (k.width, k.height));
        assert!(k.width < p[3].camera.intrinsics.width);
        assert!((k.cx - k.width as f64 / 2.0).abs() > 0.05 * k.width as f64);
    }

    #[test]
    fn same_seed_same_bytes_other_seed_other_site() {
        let a = tiny(1);
        let b = tiny(1);
        assert_eq!(location_digest(&a), location_digest(&b));
        for (p, q) in a.support.iter().zip(&b.support) {
            assert_eq!(p.camera, q.camera);
        }
        // The same on a single thread: scheduling does not matter.
        let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let c = pool.install(|| tiny(1));
        assert_eq!(location_digest(&a), location_digest(&c));
        let d = tiny(2);
        assert_ne!(location_digest(&a), location_digest(&d));
        assert_ne!(
            a.scene.mesh.bounds(),
            a.negative_scene.as_ref().unwrap().mesh.bounds()
        );
        assert_eq!(a.support.len(), 6);
        assert_eq!(a.queries.len(), 2);
        assert_eq!(a.negatives.len(), 2);
    }

    #[test]
    fn every_support_camera_sees_mostly_the_site() {
        let loc = tiny(4);
        let caster = RayCaster::new(&loc.scene.mesh, &Default::default());
        for p in loc.support.iter().chain(&loc.queries) {
            let (hit, _) = render::coverage(&caster, &p.camera, (48, 36), 1.5);
            assert!(
                hit > 0.7,
                "photo {} sees the site in {hit:.2} of its pixels",
                p.name
            );
            let f = p.camera.intrinsics.fx / p.camera.intrinsics.width as f64;
            assert!((0.7..=1.5).contains(&f), "focal {f}");
            // Standing in the open plaza, upright.
            let c = p.camera.position();
            assert!(loc.scene.layout.is_free(&Point2::new(c.x, c.y), 0.5));
            let up_in_cam = p.camera.cam_from_world.transform_vector(&Vector3::z());
            assert!(-up_in_cam.y > 0.5, "camera {} is not upright", p.name);
        }
    }

    #[test]
    fn photos_have_contrast_and_differ_in_exposure() {
        let loc = tiny(5);
        let mut means = Vec::new();
        for p in &loc.support {
            let luma: Vec<f64> = p
                .image
                .pixels()
                .map(|px| px.0.iter().map(|&c| c as f64).sum::<f64>() / 3.0)
                .collect();
            let mean = luma.iter().sum::<f64>() / luma.len() as f64;
            let var = luma.iter().map(|l| (l - mean).powi(2)).sum::<f64>() / luma.len() as f64;
            assert!(var.sqrt() > 15.0, "photo {} is flat: sd {}", p.name, var.sqrt());
            assert!((30.0..230.0).contains(&mean), "photo {} mean {mean}", p.name);
            // Local contrast: mean absolute difference of horizontal neighbours.
            let w = p.image.width() as usize;
            let grad = luma
                .windows(2)
                .enumerate()
                .filter(|(i, _)| (i + 1) % w != 0)
                .map(|(_, d)| (d[1] - d[0]).abs())
                .sum::<f64>()
                / luma.len() as f64;
            assert!(grad > 3.0, "photo {} lacks detail: {grad}", p.name);
            means.push(mean);
        }
        let spread =
            means.iter().cloned().fold(f64::MIN, f64::max) - means.iter().cloned().fold(f64::MAX, f64::min);
        assert!(spread > 8.0, "exposures barely differ: {means:?}");
    }

    #[test]
    fn texture_is_not_periodic() {
        // Albedo along a facade line: no shift in 1–20 m reproduces it.
        let loc = tiny(6);
        let scene = &loc.scene;
        let m = scene
            .materials
            .iter()
            .find(|m| {
                matches!(
                    m.kind,
                    texture::MaterialKind::Stone | texture::MaterialKind::Plaster
                )
            })
            .unwrap();
        let n = Vector3::y();
        let step = 0.02;
        let signal: Vec<f64> = (0..3000)
            .map(|i| {
                let p = nalgebra::Point3::new(i as f64 * step, 0.0, 2.3);
                texture::albedo(m, &p, &n, step).sum()
            })
            .collect();
        let mean = signal.iter().sum::<f64>() / signal.len() as f64;
        let centred: Vec<f64> = signal.iter().map(|s| s - mean).collect();
        let energy: f64 = centred[..1500].iter().map(|x| x * x).sum();
        assert!(energy / 1500.0 > 1e-3, "texture too flat");
        for shift in (50..1000).step_by(7) {
            let corr: f64 = (0..1500).map(|i| centred[i] * centred[i + shift]).sum::<f64>() / energy;
            assert!(
                corr < 0.8,
                "period-like correlation {corr:.2} at {:.2} m",
                shift as f64 * step
            );
        }
    }
}
