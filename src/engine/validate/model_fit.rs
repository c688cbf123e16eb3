//! Does the calibrated camera's model explain its own inliers?
//!
//! E_XOR and E_SSD compare two cameras; an error both share passes them.
//! A camera model that cannot represent the photo is such an error: a
//! pinhole fitted to a photo with its lens distortion kept bends the focal
//! length and the pose the same way in the calibration and in the local
//! SfM, and their range maps then agree (sceaux as the camera wrote it: 7
//! wrong cameras of 8 accepted). What such a fit cannot hide is the shape
//! of its residuals: a radial distortion the model lacks leaves residuals
//! pointing along the radius, of one sign in a ring of the image and of the
//! other sign, or none, in the next. [`radial_bias`] measures that: the
//! mean radial component of the inliers' residuals in rings of equal
//! radius steps about the principal point; a model that fits leaves every
//! ring's mean at the keypoints' noise over its count.

use nalgebra::{Point2, Point3};

use crate::engine::geometry::Camera;
use crate::engine::options::{self as opt, Checked};

/// Options of [`radial_bias`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RadialBiasOptions {
    /// Rings from the principal point to the farthest corner (default 5).
    pub rings: usize,
    /// Rings with fewer inliers than this are not judged (default 30).
    pub min_per_ring: usize,
    /// A ring's mean radial residual beyond this share of the inliers' RMS
    /// residual is a model that does not fit (default 0.4). Relative, as the
    /// residuals' scale is the site's: sceaux's inliers fit to about 1 px,
    /// fountain's (poses from RGB-D odometry) to 2–5 px. Measured by `gail
    /// eval`: the calibrations of the plain photos reach 0.09 (sceaux) and
    /// 0.37 (fountain: two good cameras at 0.35 and 0.37 that 0.3 refused);
    /// sceaux with `distort:-0.05` fitted by a pinhole 0.39–0.71.
    pub max_bias_share: f64,
    /// A ring whose mean is at least `significant_share` of the RMS (default
    /// 0.25) and at least `max_bias_z` of its own standard error (the RMS
    /// over √count; default 5) is also a model that does not fit (`None`:
    /// the share alone judges). The share alone is blind to a lens that a
    /// pinhole's focal length half absorbs: measured by `gail eval`, sceaux
    /// photos 6 and 7 at `distort:-0.05` left rings at 0.39 and 0.40 of the
    /// RMS over 595 and 535 inliers (9.5 and 9.3 standard errors; focal
    /// lengths 3.6 and 2.5 % long, 3.9 and 2.9 % of the distance off), and
    /// fountain photo 412 at `distort:-0.05` one at 0.37 over 195 (5.2
    /// standard errors; accepted 15.8 % off), while every plain photo of
    /// both scenes stayed under 2.8 standard errors, and fountain's noisy
    /// plain rings (to 0.37 of the RMS) are small counts.
    pub significance: Option<RingSignificance>,
}

/// See [`RadialBiasOptions::significance`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RingSignificance {
    /// A ring's mean radial residual as a share of the inliers' RMS at
    /// which it may be significant (default 0.25).
    pub significant_share: f64,
    /// … and the standard errors of its mean (RMS over √count) it must
    /// reach to be (default 5).
    pub max_bias_z: f64,
}

impl Default for RingSignificance {
    fn default() -> Self {
        Self {
            significant_share: 0.25,
            max_bias_z: 5.0,
        }
    }
}

impl Default for RadialBiasOptions {
    fn default() -> Self {
        Self {
            rings: 5,
            min_per_ring: 30,
            max_bias_share: 0.4,
            significance: Some(RingSignificance::default()),
        }
    }
}

impl RingSignificance {
    /// Refuses a negative or NaN share or number of standard errors.
    pub fn check(&self) -> Checked {
        opt::non_negative("significant_share", self.significant_share)?;
        opt::non_negative("max_bias_z", self.max_bias_z)
    }
}

impl RadialBiasOptions {
    /// Refuses a share that is not a positive number and checks the
    /// significance test.
    pub fn check(&self) -> Checked {
        opt::positive("max_bias_share", self.max_bias_share)?;
        if let Some(s) = &self.significance {
            opt::nested("significance", s.check())?;
        }
        Ok(())
    }
}

/// The radial structure of a camera's residuals over its inliers.
#[derive(Clone, Debug, PartialEq)]
pub struct RadialBias {
    /// Per ring, innermost first: the mean of `(projection − pixel) · r̂`
    /// (pixels, positive outwards) and the inliers in it.
    pub rings: Vec<(f64, usize)>,
    /// The largest `|mean|` over rings with enough inliers (0 if none has).
    pub worst_px: f64,
    /// The ring it is in (0 innermost).
    pub worst_ring: usize,
    /// RMS residual over the inliers, pixels.
    pub rms_px: f64,
}

impl RadialBias {
    /// `worst_px / rms_px` (0 without residuals).
    pub fn share(&self) -> f64 {
        if self.rms_px > 0.0 {
            self.worst_px / self.rms_px
        } else {
            0.0
        }
    }

    /// Whether the worst ring stays within `options.max_bias_share` of the
    /// RMS, and no judged ring is both large and significant
    /// ([`RadialBiasOptions::significance`]).
    pub fn fits(&self, options: &RadialBiasOptions) -> bool {
        self.share() <= options.max_bias_share && self.significant_ring(options).is_none()
    }

    /// The structure that fails [`Self::fits`], in words: the significant ring where
    /// one is, else the worst ring against `max_bias_share`.
    pub fn misfit(&self, options: &RadialBiasOptions) -> String {
        match (
            self.share() <= options.max_bias_share,
            self.significant_ring(options),
        ) {
            (true, Some((ring, z))) => format!(
                "{:+.2} px mean along the radius in ring {} of {} over {} inliers, {:.0} % of their {:.2} px RMS and {:.1} standard errors, at most {:.1} beyond {:.0} %",
                self.rings[ring].0,
                ring + 1,
                self.rings.len(),
                self.rings[ring].1,
                100.0 * self.rings[ring].0.abs() / self.rms_px,
                self.rms_px,
                z,
                options.significance.map_or(f64::INFINITY, |s| s.max_bias_z),
                options.significance.map_or(0.0, |s| 100.0 * s.significant_share),
            ),
            _ => format!(
                "{:+.2} px mean along the radius in ring {} of {}, {:.0} % of their {:.2} px RMS, at most {:.0} %",
                self.rings[self.worst_ring].0,
                self.worst_ring + 1,
                self.rings.len(),
                100.0 * self.share(),
                self.rms_px,
                100.0 * options.max_bias_share
            ),
        }
    }

    /// The first judged ring (enough inliers) whose mean is at least
    /// `significant_share` of the RMS and `max_bias_z` standard errors, with
    /// its z (`|mean|·√count / RMS`).
    pub fn significant_ring(&self, options: &RadialBiasOptions) -> Option<(usize, f64)> {
        let s = options.significance?;
        if self.rms_px <= 0.0 {
            return None;
        }
        self.rings.iter().enumerate().find_map(|(i, &(mean, n))| {
            let share = mean.abs() / self.rms_px;
            let z = share * (n as f64).sqrt();
            (n >= options.min_per_ring && share >= s.significant_share && z >= s.max_bias_z).then_some((i, z))
        })
    }
}

/// The mean radial residual per ring of `camera` over `pixels[i] ↔
/// points[i]`, `i` in `inliers` (pixels and camera at one resolution).
pub fn radial_bias(
    camera: &Camera,
    pixels: &[Point2<f64>],
    points: &[Point3<f64>],
    inliers: &[usize],
    options: &RadialBiasOptions,
) -> RadialBias {
    let k = &camera.intrinsics;
    let centre = Point2::new(k.cx, k.cy);
    let corners = [
        (0.0, 0.0),
        (k.width as f64, 0.0),
        (0.0, k.height as f64),
        (k.width as f64, k.height as f64),
    ];
    let r_max = corners
        .iter()
        .map(|&(x, y)| (Point2::new(x, y) - centre).norm())
        .fold(0.0, f64::max)
        .max(1.0);
    let rings = options.rings.max(1);
    let mut sum = vec![0.0; rings];
    let mut count = vec![0usize; rings];
    let (mut sq, mut all) = (0.0, 0usize);
    for &i in inliers {
        let (Some(u), Some(x)) = (pixels.get(i), points.get(i)) else {
            continue;
        };
        let Some(p) = camera.project(x) else {
            continue;
        };
        let radius = u - centre;
        let r = radius.norm();
        if r < 1e-9 {
            continue;
        }
        let ring = ((r / r_max * rings as f64) as usize).min(rings - 1);
        sum[ring] += (p - u).dot(&radius) / r;
        count[ring] += 1;
        sq += (p - u).norm_squared();
        all += 1;
    }
    let rings: Vec<(f64, usize)> = sum
        .iter()
        .zip(&count)
        .map(|(&s, &n)| (if n > 0 { s / n as f64 } else { 0.0 }, n))
        .collect();
    let (worst_ring, worst_px) = rings
        .iter()
        .enumerate()
        .filter(|(_, (_, n))| *n >= options.min_per_ring)
        .map(|(i, (m, _))| (i, m.abs()))
        .fold((0, 0.0), |best, c| if c.1 > best.1 { c } else { best });
    RadialBias {
        rings,
        worst_px,
        worst_ring,
        rms_px: if all > 0 { (sq / all as f64).sqrt() } else { 0.0 },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::geometry::Intrinsics;
    use nalgebra::Vector3;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Points seen by `truth` over the whole image at 0.5 px noise.
    fn seen(truth: &Camera, n: usize, seed: u64) -> (Vec<Point2<f64>>, Vec<Point3<f64>>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let k = truth.intrinsics;
        let (mut px, mut pts) = (Vec::new(), Vec::new());
        while px.len() < n {
            let u = Point2::new(
                rng.random_range(0.0..k.width as f64),
                rng.random_range(0.0..k.height as f64),
            );
            let Some(x) = truth.unproject(&u, rng.random_range(8.0..20.0)) else {
                continue;
            };
            px.push(u + nalgebra::Vector2::new(rng.random_range(-0.5..0.5), rng.random_range(-0.5..0.5)));
            pts.push(x);
        }
        (px, pts)
    }

    fn camera(k1: f64) -> Camera {
        let mut k = Intrinsics::centred(1600, 1200, 1400.0);
        k.distortion.k1 = k1;
        Camera::look_at(
            k,
            Point3::new(0.0, -15.0, 2.0),
            Point3::new(0.0, 0.0, 2.0),
            Vector3::z(),
        )
    }

    #[test]
    fn a_model_that_fits_leaves_no_radial_bias_and_one_without_the_lens_does() {
        let options = RadialBiasOptions::default();
        let truth = camera(-0.1);
        let (px, pts) = seen(&truth, 2000, 1);
        let all: Vec<usize> = (0..px.len()).collect();
        let fitted = radial_bias(&truth, &px, &pts, &all, &options);
        assert!(fitted.fits(&options), "{fitted:?}");
        assert!(fitted.worst_px < 0.1 && fitted.share() < 0.3, "{fitted:?}");
        // The same camera without its lens: residuals grow outwards.
        let pinhole = camera(0.0);
        let bias = radial_bias(&pinhole, &px, &pts, &all, &options);
        assert!(!bias.fits(&options), "{bias:?}");
        assert_eq!(bias.worst_ring, options.rings - 1, "{bias:?}");
        // Barrel distortion pulls pixels inwards: the pinhole projects outside them.
        assert!(bias.rings[options.rings - 1].0 > 0.0, "{bias:?}");
        // Rings with too few inliers are not judged.
        let few = radial_bias(&pinhole, &px, &pts, &all[..20], &options);
        assert_eq!(few.worst_px, 0.0);
    }

    fn bias(rings: Vec<(f64, usize)>) -> RadialBias {
        let (worst_ring, worst_px) = rings
            .iter()
            .enumerate()
            .filter(|(_, (_, n))| *n >= 30)
            .map(|(i, (m, _))| (i, m.abs()))
            .fold((0, 0.0), |b, c| if c.1 > b.1 { c } else { b });
        RadialBias {
            rings,
            worst_px,
            worst_ring,
            rms_px: 1.0,
        }
    }

    #[test]
    fn a_large_ring_over_many_inliers_is_refused_below_the_share() {
        let options = RadialBiasOptions::default();
        // 0.35 of the RMS, under the 0.4 share, over 400 inliers: 7 standard errors.
        let many = bias(vec![(-0.1, 500), (0.0, 500), (0.1, 500), (0.35, 400), (0.0, 5)]);
        assert!(many.share() <= options.max_bias_share);
        assert_eq!(many.significant_ring(&options).map(|(r, _)| r), Some(3));
        assert!(!many.fits(&options));
        // Without the significance rule the share alone passes it.
        let share_only = RadialBiasOptions {
            significance: None,
            ..options
        };
        assert!(many.fits(&share_only));
        // The same mean over 100 inliers is 3.5 standard errors: noise.
        let few = bias(vec![(-0.1, 500), (0.0, 500), (0.1, 500), (0.35, 100), (0.0, 5)]);
        assert!(few.fits(&options), "{few:?}");
        // A small mean is not judged however many inliers carry it.
        let small = bias(vec![(0.2, 5000), (0.0, 500), (0.0, 500), (-0.2, 5000), (0.0, 5)]);
        assert!(small.fits(&options), "{small:?}");
        // Rings under `min_per_ring` are not judged at all.
        let thin = bias(vec![(0.0, 500), (0.0, 500), (0.0, 500), (0.0, 500), (0.39, 29)]);
        assert_eq!(thin.significant_ring(&options), None);
    }
}
