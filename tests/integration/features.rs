//! Features end to end: SIFT keypoints are repeatable under rotation and
//! scaling, descriptors match across those transforms, and the real photos
//! of ../shared/data/sceaux go through intake and extraction.
//!
//! Repeatability required (keypoints of the original, mapped by the known
//! transform, that have a keypoint of the transformed image within 1.5 px
//! (of the transformed image) and within 25 % in scale, over the original
//! keypoints whose image lies well inside the transformed one at a scale
//! at least 1.25 times the finest detectable one, i.e. that can be
//! detected there), with the default options and with the up-sampled
//! first octave:
//! - 90° rotation (exact resampling): ≥ 80 %;
//! - 30° rotation (bilinear resampling): ≥ 60 %;
//! - scaling by 0.7 (area averaging): ≥ 60 %.

use crate::data::shared_data;
use gail::engine::features::{GrayImage, MatchOptions, SiftOptions, extract_sift, match_descriptors};
use gail::io::image::{PhotoOptions, load_photo};

/// A 2-D similarity `p' = s R(θ) (p − c) + c'` in pixel-corner coordinates.
#[derive(Clone, Copy)]
struct Sim {
    s: f64,
    theta: f64,
    c: (f64, f64),
    c2: (f64, f64),
}

impl Sim {
    fn apply(&self, x: f64, y: f64) -> (f64, f64) {
        let (dx, dy) = (x - self.c.0, y - self.c.1);
        let (sn, cs) = self.theta.sin_cos();
        (
            self.s * (cs * dx - sn * dy) + self.c2.0,
            self.s * (sn * dx + cs * dy) + self.c2.1,
        )
    }

    fn inverse(&self, x: f64, y: f64) -> (f64, f64) {
        let (dx, dy) = ((x - self.c2.0) / self.s, (y - self.c2.1) / self.s);
        let (sn, cs) = (-self.theta).sin_cos();
        (cs * dx - sn * dy + self.c.0, sn * dx + cs * dy + self.c.1)
    }
}

/// Bilinear warp of `img` by `t` onto a `w × h` canvas (outside: mean grey).
fn warp(img: &GrayImage, t: &Sim, w: usize, h: usize) -> GrayImage {
    let mean = img.data().iter().sum::<f32>() / img.data().len() as f32;
    GrayImage::from_fn(w, h, |x, y| {
        let (sx, sy) = t.inverse(x as f64 + 0.5, y as f64 + 0.5);
        // Pixel-centre coordinates of the source.
        let (fx, fy) = (sx - 0.5, sy - 0.5);
        if fx < 0.0 || fy < 0.0 || fx > (img.width() - 1) as f64 || fy > (img.height() - 1) as f64 {
            return mean;
        }
        let (x0, y0) = (fx.floor() as usize, fy.floor() as usize);
        let (x1, y1) = ((x0 + 1).min(img.width() - 1), (y0 + 1).min(img.height() - 1));
        let (ax, ay) = ((fx - x0 as f64) as f32, (fy - y0 as f64) as f32);
        let top = img.get(x0, y0) * (1.0 - ax) + img.get(x1, y0) * ax;
        let bot = img.get(x0, y1) * (1.0 - ax) + img.get(x1, y1) * ax;
        top * (1.0 - ay) + bot * ay
    })
}

/// Repeatability and the share of descriptor matches that are correct.
fn repeatability(a: &GrayImage, b: &GrayImage, t: &Sim, options: &SiftOptions) -> (f64, f64, usize) {
    let fa = extract_sift(a, options);
    let fb = extract_sift(b, options);
    let margin = 12.0;
    let inside = |x: f64, y: f64| {
        x > margin && y > margin && x < b.width() as f64 - margin && y < b.height() as f64 - margin
    };
    let mut considered = 0;
    let mut repeated = 0;
    for ka in &fa.keypoints {
        let (x, y) = t.apply(ka.x as f64, ka.y as f64);
        let s = ka.scale as f64 * t.s;
        // Only keypoints that can exist in the transformed image: inside it
        // and not below the finest detectable scale (σ = 1.6 px, or 0.8 px
        // with the up-sampled octave), with a 25 % margin.
        let finest = options.sigma as f64 * if options.upsample_first_octave { 0.5 } else { 1.0 };
        if !inside(x, y) || s < 1.25 * finest {
            continue;
        }
        considered += 1;
        if fb.keypoints.iter().any(|kb| {
            let d = ((kb.x as f64 - x).powi(2) + (kb.y as f64 - y).powi(2)).sqrt();
            d < 1.5 && (kb.scale as f64 / s - 1.0).abs() < 0.25
        }) {
            repeated += 1;
        }
    }
    let m = match_descriptors(&fa.descriptors, &fb.descriptors, &MatchOptions::default());
    let correct = m
        .iter()
        .filter(|m| {
            let ka = fa.keypoints[m.query as usize];
            let kb = fb.keypoints[m.train as usize];
            let (x, y) = t.apply(ka.x as f64, ka.y as f64);
            ((kb.x as f64 - x).powi(2) + (kb.y as f64 - y).powi(2)).sqrt() < 3.0
        })
        .count();
    (
        repeated as f64 / considered.max(1) as f64,
        correct as f64 / m.len().max(1) as f64,
        considered,
    )
}

fn check_transforms(img: &GrayImage, options: &SiftOptions, what: &str) {
    let (w, h) = (img.width() as f64, img.height() as f64);
    // 90° clockwise, exactly: corner coordinates (x, y) → (h − y, x).
    let rot90 = img.rotate90();
    let t90 = Sim {
        s: 1.0,
        theta: std::f64::consts::FRAC_PI_2,
        c: (0.0, 0.0),
        c2: (h, 0.0),
    };
    assert_eq!(t90.apply(0.0, 0.0), (h, 0.0));
    let (r, c, n) = repeatability(img, &rot90, &t90, options);
    eprintln!("{what}: 90°: repeatability {r:.3}, correct matches {c:.3} over {n} keypoints");
    assert!(r >= 0.8 && c >= 0.8, "90°: {r} {c}");
    // 30° about the centre.
    let t30 = Sim {
        s: 1.0,
        theta: 30f64.to_radians(),
        c: (w / 2.0, h / 2.0),
        c2: (w / 2.0, h / 2.0),
    };
    let rot30 = warp(img, &t30, img.width(), img.height());
    let (r, c, n) = repeatability(img, &rot30, &t30, options);
    eprintln!("{what}: 30°: repeatability {r:.3}, correct matches {c:.3} over {n} keypoints");
    assert!(r >= 0.6 && c >= 0.7, "30°: {r} {c}");
    // Scale 0.7 by area averaging: p → 0.7 p.
    let small = img.downscale(0.7);
    let ts = Sim {
        s: 0.7,
        theta: 0.0,
        c: (0.0, 0.0),
        c2: (0.0, 0.0),
    };
    let (r, c, n) = repeatability(img, &small, &ts, options);
    eprintln!("{what}: ×0.7: repeatability {r:.3}, correct matches {c:.3} over {n} keypoints");
    assert!(r >= 0.6 && c >= 0.7, "scale: {r} {c}");
}

#[test]
fn sift_is_repeatable_on_a_real_photo() {
    let Some(path) = shared_data("sceaux/images/00000.jpg") else {
        return;
    };
    let photo = load_photo(
        &path,
        &PhotoOptions {
            max_working_side: Some(480),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!((photo.width(), photo.height()), (480, 361));
    for upsample in [false, true] {
        let options = SiftOptions {
            max_features: 1500,
            upsample_first_octave: upsample,
            ..Default::default()
        };
        check_transforms(
            &photo.image,
            &options,
            &format!("sceaux 00000 at 480 px, up-sampled {upsample}"),
        );
    }
}

#[test]
fn sift_is_repeatable_on_a_synthetic_texture() {
    // Smooth random blobs (no data needed).
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(42);
    let (w, h) = (320usize, 240usize);
    let mut img = GrayImage::from_fn(w, h, |_, _| 0.5);
    for _ in 0..400 {
        let (bx, by) = (rng.random_range(0.0..w as f32), rng.random_range(0.0..h as f32));
        let (sx, sy) = (rng.random_range(1.5..5.0f32), rng.random_range(1.5..5.0f32));
        let a = rng.random_range(-0.4..0.4f32);
        let d = img.data_mut();
        for y in 0..h {
            for x in 0..w {
                let dx = (x as f32 + 0.5 - bx) / sx;
                let dy = (y as f32 + 0.5 - by) / sy;
                let e = dx * dx + dy * dy;
                if e < 20.0 {
                    d[y * w + x] += a * (-0.5 * e).exp();
                }
            }
        }
    }
    check_transforms(&img, &SiftOptions::default(), "synthetic");
}

#[test]
fn sceaux_photos_decode_with_a_focal_prior() {
    let Some(dir) = shared_data("sceaux/images") else {
        return;
    };
    let photo = load_photo(&dir.join("00003.jpg"), &PhotoOptions::default()).unwrap();
    assert_eq!((photo.original_width, photo.original_height), (2832, 2128));
    assert_eq!((photo.width(), photo.height()), (1600, 1202));
    assert!((photo.scale - 1600.0 / 2832.0).abs() < 1e-12);
    // The calibrated focal length is 2985.3 px at full size; EXIF gives a prior.
    if let Some(f) = photo.focal_prior {
        let full = f.focal_px / photo.scale;
        eprintln!(
            "EXIF focal prior {full:.1} px ({:?}), calibrated 2985.3 px",
            f.source
        );
        assert!((full / 2985.3 - 1.0).abs() < 0.25, "{full}");
    } else {
        eprintln!("no EXIF focal prior in 00003.jpg");
    }
}
