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
}

impl Default for RadialBiasOptions {
    fn default() -> Self {
        Self {
            rings: 5,
            min_per_ring: 30,
            max_bias_share: 0.4,
        }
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

    /// Whether the worst ring stays within `options.max_bias_share` of the RMS.
    pub fn fits(&self, options: &RadialBiasOptions) -> bool {
        self.share() <= options.max_bias_share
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
}
