//! Photos as the world sends them, made from calibrated ones: lens
//! distortion put back, off-centre crops, small sizes, portrait frames and
//! rough JPEG. Each variant transforms the pixels and the true camera
//! together, so that an evaluation knows the truth of the photo it sends
//! (`gail eval --variant`, and `gail synth`'s distorted and cropped
//! queries). Pure computation on decoded pixels; the io layer encodes
//! (JPEG quality, the EXIF orientation tag).

use image::{Rgb, RgbImage};
use nalgebra::{Point2, Vector2};

use crate::engine::geometry::{Camera, Distortion};

/// One transformation of a photo and its camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PhotoVariant {
    /// Radial distortion `k1` on normalised coordinates (negative: barrel),
    /// added to the camera's lens (`distort:K1`).
    Distort { k1: f64 },
    /// An off-centre crop keeping this share of each side (`crop:SHARE`):
    /// the principal point moves off the centre.
    Crop { share: f64 },
    /// Downscaled so that the longer side is this many pixels (`small:PX`).
    Small { longer_side: u32 },
    /// Stored turned a quarter to the left with EXIF orientation 6, so that
    /// an upright reading gives the photo back (`portrait`); the camera is
    /// the same.
    Portrait,
    /// Re-encoded as JPEG at this quality (`jpeg:Q`).
    Jpeg { quality: u8 },
}

/// A variant that cannot be parsed, with what was wrong.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("variant {given:?}: {reason} (expected distort:K1, crop:SHARE, small:PX, portrait or jpeg:Q)")]
pub struct VariantParseError {
    pub given: String,
    pub reason: String,
}

impl std::str::FromStr for PhotoVariant {
    type Err = VariantParseError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let err = |reason: &str| VariantParseError {
            given: s.to_string(),
            reason: reason.to_string(),
        };
        let (kind, param) = match s.split_once(':') {
            Some((k, p)) => (k, Some(p)),
            None => (s, None),
        };
        let number = |p: Option<&str>| -> Result<f64, VariantParseError> {
            let p = p.ok_or_else(|| err("a parameter is needed after ':'"))?;
            p.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| err("the parameter is not a finite number"))
        };
        match kind {
            "distort" => {
                let k1 = number(param)?;
                if !(-0.5..=0.5).contains(&k1) {
                    return Err(err("k1 must be within −0.5 … 0.5"));
                }
                Ok(PhotoVariant::Distort { k1 })
            }
            "crop" => {
                let share = number(param)?;
                if !(share > 0.1 && share < 1.0) {
                    return Err(err("the share must be within 0.1 … 1 (exclusive)"));
                }
                Ok(PhotoVariant::Crop { share })
            }
            "small" => {
                let px = number(param)?;
                if !((64.0..=30_000.0).contains(&px) && px.fract() == 0.0) {
                    return Err(err(
                        "the longer side must be a whole number of pixels, 64 … 30000",
                    ));
                }
                Ok(PhotoVariant::Small {
                    longer_side: px as u32,
                })
            }
            "portrait" if param.is_none() => Ok(PhotoVariant::Portrait),
            "portrait" => Err(err("portrait takes no parameter")),
            "jpeg" => {
                let q = number(param)?;
                if !(1.0..=100.0).contains(&q) || q.fract() != 0.0 {
                    return Err(err("the quality must be a whole number 1 … 100"));
                }
                Ok(PhotoVariant::Jpeg { quality: q as u8 })
            }
            _ => Err(err("unknown kind")),
        }
    }
}

impl std::fmt::Display for PhotoVariant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PhotoVariant::Distort { k1 } => write!(f, "distort:{k1}"),
            PhotoVariant::Crop { share } => write!(f, "crop:{share}"),
            PhotoVariant::Small { longer_side } => write!(f, "small:{longer_side}"),
            PhotoVariant::Portrait => write!(f, "portrait"),
            PhotoVariant::Jpeg { quality } => write!(f, "jpeg:{quality}"),
        }
    }
}

/// The photo `image` of `camera` with the radial distortion `k1` added:
/// each output pixel shows what the input showed along the same ray
/// (bilinear; black where the input does not reach). The camera keeps its
/// pose, focal and principal point; its lens's `k1` grows by `k1`, and the
/// pixels are resampled through both lenses, so the photo is exact for the
/// new camera whatever lens it had.
pub fn distort(image: &RgbImage, camera: &Camera, k1: f64) -> (RgbImage, Camera) {
    let k = camera.intrinsics;
    let mut out_camera = *camera;
    out_camera.intrinsics.distortion = Distortion {
        k1: k.distortion.k1 + k1,
        ..k.distortion
    };
    let target = out_camera.intrinsics;
    let out = RgbImage::from_fn(image.width(), image.height(), |x, y| {
        let u = Point2::new(x as f64 + 0.5, y as f64 + 0.5);
        // The ray of the output pixel, then where the input camera saw it.
        let source = target
            .normalise(&u)
            .and_then(|n| k.project(&nalgebra::Point3::new(n.x, n.y, 1.0)));
        source.map_or(Rgb([0, 0, 0]), |s| bilinear(image, s))
    });
    (out, out_camera)
}

/// An off-centre crop keeping `share` of each side: offset three quarters
/// of the spare width and a quarter of the spare height, so the principal
/// point lands well off the new centre.
pub fn crop(image: &RgbImage, camera: &Camera, share: f64) -> (RgbImage, Camera) {
    let (w, h) = (image.width(), image.height());
    let cw = ((w as f64 * share).round() as u32).clamp(1, w);
    let ch = ((h as f64 * share).round() as u32).clamp(1, h);
    let x0 = ((w - cw) as f64 * 0.75).round() as u32;
    let y0 = ((h - ch) as f64 * 0.25).round() as u32;
    let out = image::imageops::crop_imm(image, x0, y0, cw, ch).to_image();
    let mut c = *camera;
    let s = image_scale(camera, w);
    c.intrinsics.width = (camera.intrinsics.width as f64 * cw as f64 / w as f64).round() as u32;
    c.intrinsics.height = (camera.intrinsics.height as f64 * ch as f64 / h as f64).round() as u32;
    c.intrinsics.cx -= x0 as f64 * s;
    c.intrinsics.cy -= y0 as f64 * s;
    (out, c)
}

/// Downscaled so that the longer side is `longer_side` (never enlarged);
/// the camera scaled to match.
pub fn downscale(image: &RgbImage, camera: &Camera, longer_side: u32) -> (RgbImage, Camera) {
    let (w, h) = (image.width(), image.height());
    let factor = longer_side as f64 / w.max(h) as f64;
    if factor >= 1.0 {
        return (image.clone(), *camera);
    }
    let (nw, nh) = (
        ((w as f64 * factor).round() as u32).max(1),
        ((h as f64 * factor).round() as u32).max(1),
    );
    let out = image::imageops::resize(image, nw, nh, image::imageops::FilterType::Triangle);
    let scale = nw as f64 / camera.intrinsics.width as f64;
    (out, camera.scaled(scale))
}

/// The pixels stored for an upright photo under EXIF orientation 6 (the
/// reader turns them a quarter to the right).
pub fn portrait_storage(image: &RgbImage) -> RgbImage {
    image::imageops::rotate270(image)
}

/// Camera pixels per image pixel (1 when the camera is of this image).
fn image_scale(camera: &Camera, image_width: u32) -> f64 {
    camera.intrinsics.width as f64 / image_width.max(1) as f64
}

/// Bilinear sample at pixel-corner coordinates `p` (COLMAP convention);
/// black outside the image.
fn bilinear(image: &RgbImage, p: Point2<f64>) -> Rgb<u8> {
    let (w, h) = (image.width() as f64, image.height() as f64);
    if !(p.x >= 0.0 && p.y >= 0.0 && p.x < w && p.y < h) {
        return Rgb([0, 0, 0]);
    }
    let q = Vector2::new(p.x - 0.5, p.y - 0.5);
    let (x0, y0) = (q.x.floor(), q.y.floor());
    let (fx, fy) = (q.x - x0, q.y - y0);
    let at = |x: f64, y: f64| {
        let xi = x.clamp(0.0, w - 1.0) as u32;
        let yi = y.clamp(0.0, h - 1.0) as u32;
        image.get_pixel(xi, yi).0
    };
    let (a, b, c, d) = (
        at(x0, y0),
        at(x0 + 1.0, y0),
        at(x0, y0 + 1.0),
        at(x0 + 1.0, y0 + 1.0),
    );
    let mut out = [0u8; 3];
    for i in 0..3 {
        let top = a[i] as f64 * (1.0 - fx) + b[i] as f64 * fx;
        let bottom = c[i] as f64 * (1.0 - fx) + d[i] as f64 * fx;
        out[i] = (top * (1.0 - fy) + bottom * fy).round().clamp(0.0, 255.0) as u8;
    }
    Rgb(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::geometry::Intrinsics;
    use nalgebra::{Point3, Vector3};

    fn camera(w: u32, h: u32) -> Camera {
        let mut k = Intrinsics::centred(w, h, 0.9 * w as f64);
        k.cx += 7.0;
        Camera::look_at(
            k,
            Point3::new(0.0, -10.0, 1.0),
            Point3::new(0.0, 0.0, 1.0),
            Vector3::z(),
        )
    }

    /// A photo whose pixel at a world point's projection has a colour that
    /// is a function of the ray: a checkerboard on the plane y = 0.
    fn scene_photo(camera: &Camera) -> RgbImage {
        let k = camera.intrinsics;
        RgbImage::from_fn(k.width, k.height, |x, y| {
            let ray = camera
                .ray_in_world(&Point2::new(x as f64 + 0.5, y as f64 + 0.5))
                .unwrap();
            let t = -ray.origin.y / ray.dir.y;
            let p = ray.origin + ray.dir.into_inner() * t;
            let v = (((p.x * 2.0).floor() + (p.z * 2.0).floor()) as i64).rem_euclid(2) as u8;
            Rgb([200 * v + 20, 100, 50])
        })
    }

    #[test]
    fn variants_parse_and_print_back_and_bad_ones_say_why() {
        for s in ["distort:-0.12", "crop:0.7", "small:1024", "portrait", "jpeg:40"] {
            let v: PhotoVariant = s.parse().unwrap();
            assert_eq!(v.to_string(), s);
        }
        for (s, why) in [
            ("distort", "parameter is needed"),
            ("distort:x", "finite number"),
            ("distort:0.9", "−0.5"),
            ("crop:1.5", "share"),
            ("small:10.5", "whole number"),
            ("jpeg:0", "quality"),
            ("portrait:3", "no parameter"),
            ("blur:2", "unknown kind"),
        ] {
            let e = s.parse::<PhotoVariant>().unwrap_err().to_string();
            assert!(e.contains(why) && e.contains(s), "{s}: {e}");
        }
    }

    #[test]
    fn a_distorted_photo_shows_each_ray_where_its_camera_projects_it() {
        let cam = camera(320, 240);
        let photo = scene_photo(&cam);
        let (out, dcam) = distort(&photo, &cam, -0.15);
        assert_eq!(dcam.intrinsics.distortion.k1, -0.15);
        assert_eq!(dcam.cam_from_world, cam.cam_from_world);
        // What the distorted camera sees at each pixel is what the scene shows there.
        let truth = scene_photo(&dcam);
        let (mut same, mut total) = (0, 0);
        for (a, b) in out.pixels().zip(truth.pixels()) {
            if a.0 == [0, 0, 0] {
                continue;
            }
            total += 1;
            same += usize::from((a.0[0] as i32 - b.0[0] as i32).abs() < 60);
        }
        assert!(total > 300 * 200, "{total}");
        // Pixels on the checkers' edges are mixed by the bilinear sampling
        // (about 5 %); a wrong mapping (the lens inverted) matches about half.
        assert!(same as f64 > 0.9 * total as f64, "{same} of {total}");
        // Barrel distortion shows more at the corners than the input had: black there.
        assert_eq!(out.get_pixel(0, 0).0, [0, 0, 0]);
    }

    #[test]
    fn a_crop_moves_the_principal_point_and_keeps_the_rays() {
        let cam = camera(400, 300);
        let photo = scene_photo(&cam);
        let (out, ccam) = crop(&photo, &cam, 0.7);
        assert_eq!((out.width(), out.height()), (280, 210));
        assert_eq!((ccam.intrinsics.width, ccam.intrinsics.height), (280, 210));
        assert_eq!(ccam.intrinsics.cx, cam.intrinsics.cx - 90.0);
        assert_eq!(ccam.intrinsics.cy, cam.intrinsics.cy - 23.0);
        assert_eq!(out, scene_photo(&ccam));
        // A camera of a larger image than the pixels (a working copy): scaled offsets.
        let big = Camera::new(cam.intrinsics.scaled(2.0), cam.cam_from_world);
        let (_, bcam) = crop(&photo, &big, 0.7);
        assert_eq!(bcam.intrinsics.cx, big.intrinsics.cx - 180.0);
        assert_eq!(bcam.intrinsics.width, 560);
    }

    #[test]
    fn small_scales_the_camera_and_portrait_storage_turns_left() {
        let cam = camera(400, 300);
        let photo = scene_photo(&cam);
        let (out, scam) = downscale(&photo, &cam, 200);
        assert_eq!((out.width(), out.height()), (200, 150));
        assert_eq!(scam.intrinsics.width, 200);
        assert!((scam.intrinsics.fx - cam.intrinsics.fx / 2.0).abs() < 1e-9);
        assert_eq!(downscale(&photo, &cam, 800).1, cam);
        let stored = portrait_storage(&photo);
        assert_eq!((stored.width(), stored.height()), (300, 400));
        assert_eq!(image::imageops::rotate90(&stored), photo);
    }
}
