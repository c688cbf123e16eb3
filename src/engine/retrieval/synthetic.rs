//! Seeded descriptor sets that model sites, for tests and benchmarks of
//! retrieval without images.
//!
//! A site is a ring of "3D points", each with its own SIFT-like descriptor
//! (a shared appearance prototype — corners, bricks, leaves recur across
//! sites — plus a point-specific part, clipped to bytes and scaled to the
//! usual SIFT norm of 512). A photo taken at position `c` on the ring sees the
//! points within `view / 2` of it, detects each with probability `detect`, and
//! observes each with per-byte Gaussian noise; it also holds `clutter`
//! descriptors of its own (people, cars, sky) that match nothing.

use rand::Rng;

use super::Descriptor;

/// Options of a synthetic site.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SiteModel {
    /// Points on the site. Default 20,000.
    pub points: usize,
    /// Share of the ring a photo sees. Default 0.08.
    pub view: f64,
    /// Chance that a visible point yields a descriptor. Default 0.7.
    pub detect: f64,
    /// Descriptors of a photo's own. Default 200.
    pub clutter: usize,
    /// Standard deviation of the observation noise, per byte. Default 7.
    pub noise: f64,
    /// Standard deviation of a point's own part around its prototype, per byte. Default 18.
    pub spread: f64,
}

impl Default for SiteModel {
    fn default() -> Self {
        Self {
            points: 20_000,
            view: 0.08,
            detect: 0.7,
            clutter: 200,
            noise: 7.0,
            spread: 18.0,
        }
    }
}

/// A standard normal sample (Box–Muller).
pub fn gauss<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    let u: f64 = rng.random::<f64>().max(1e-300);
    let v: f64 = rng.random();
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

/// Scale a non-negative vector to SIFT's byte form: norm 512, saturated at 255.
pub fn to_sift_bytes(v: &[f64; 128]) -> Descriptor {
    let n = v.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-9);
    std::array::from_fn(|i| (v[i] / n * 512.0).round().clamp(0.0, 255.0) as u8)
}

/// Appearance prototypes shared by all sites of a run.
pub fn prototypes<R: Rng + ?Sized>(count: usize, rng: &mut R) -> Vec<[f64; 128]> {
    (0..count)
        .map(|_| {
            // SIFT histograms are sparse-ish: a few strong bins.
            std::array::from_fn(|_| {
                let g = gauss(rng).abs() * 40.0;
                if rng.random::<f64>() < 0.35 {
                    g * 2.5
                } else {
                    g * 0.5
                }
            })
        })
        .collect()
}

/// A generated site: its points' positions on the ring and descriptors.
#[derive(Clone, Debug)]
pub struct Site {
    pub model: SiteModel,
    /// Position of each point on the ring, in [0, 1).
    pub positions: Vec<f64>,
    /// The noiseless descriptor of each point (as floats, before quantisation).
    pub appearance: Vec<[f64; 128]>,
}

impl Site {
    pub fn generate<R: Rng + ?Sized>(model: SiteModel, prototypes: &[[f64; 128]], rng: &mut R) -> Self {
        let positions = (0..model.points).map(|_| rng.random::<f64>()).collect();
        let appearance = (0..model.points)
            .map(|_| {
                let p = &prototypes[rng.random_range(0..prototypes.len())];
                std::array::from_fn(|i| (p[i] + gauss(rng) * model.spread).max(0.0))
            })
            .collect();
        Self {
            model,
            positions,
            appearance,
        }
    }

    /// Whether point `j` is seen from `centre`.
    pub fn sees(&self, centre: f64, j: usize) -> bool {
        let d = (self.positions[j] - centre).rem_euclid(1.0);
        d.min(1.0 - d) <= self.model.view / 2.0
    }

    /// The descriptors of a photo taken at `centre` (in [0, 1)), with the indices
    /// of the points they observe (`None` for clutter), in random order.
    pub fn photo<R: Rng + ?Sized>(&self, centre: f64, rng: &mut R) -> (Vec<Descriptor>, Vec<Option<usize>>) {
        let mut out: Vec<(Descriptor, Option<usize>)> = Vec::new();
        for j in 0..self.positions.len() {
            if self.sees(centre, j) && rng.random::<f64>() < self.model.detect {
                let a = &self.appearance[j];
                let v: [f64; 128] = std::array::from_fn(|i| (a[i] + gauss(rng) * self.model.noise).max(0.0));
                out.push((to_sift_bytes(&v), Some(j)));
            }
        }
        for _ in 0..self.model.clutter {
            let v: [f64; 128] = std::array::from_fn(|_| gauss(rng).abs() * 40.0);
            out.push((to_sift_bytes(&v), None));
        }
        // Shuffle so that order carries no information.
        for i in (1..out.len()).rev() {
            let j = rng.random_range(0..=i);
            out.swap(i, j);
        }
        out.into_iter().unzip()
    }
}
