//! SIFT (Lowe 2004): Gaussian scale space, difference-of-Gaussians extrema
//! refined to sub-pixel and sub-scale accuracy, contrast and edge tests,
//! dominant orientations, and 4×4×8 gradient-histogram descriptors stored as
//! `u8` (OpenCV's quantisation: `min(255, round(512 v))` of the unit vector).
//!
//! Coordinates: [`Keypoint::x`]/[`Keypoint::y`] are in the project's pixel
//! convention, origin at the top-left *corner* of the top-left pixel (its
//! centre is `(0.5, 0.5)`). Internally each octave `o` samples the input at
//! centres `x = 2^o i + 0.5`: the next octave keeps every second pixel, and
//! the up-sampled octave (`o = -1`) interpolates half-way between pixels.
//!
//! Orientation: [`Keypoint::orientation`] is the angle of the dominant
//! gradient, `atan2(dy, dx)` with y pointing down (so a positive angle turns
//! from +x towards +y, clockwise on screen), in `(-π, π]`.

use super::GrayImage;
use super::simd::{self, Level};
use crate::engine::options::{self as opt, Checked};

/// Options of [`extract_sift`]; the defaults are Lowe's and OpenCV's unless
/// stated.
#[derive(Clone, Debug, PartialEq)]
pub struct SiftOptions {
    /// Keep at most this many keypoints, those of highest response
    /// (0 = all). Default 8,000.
    pub max_features: usize,
    /// Scales sampled per octave (`s`). Default 3.
    pub octave_layers: usize,
    /// Blur of the first level of every octave, in that octave's pixels. Default 1.6.
    pub sigma: f32,
    /// Blur assumed already present in the input. Default 0.5.
    pub input_blur: f32,
    /// Minimum |DoG| at the refined extremum, times `octave_layers`, for
    /// images in `[0, 1]` (OpenCV's convention; Lowe's and OpenCV's value is
    /// 0.04). Default 0.02: without the up-sampled octave it keeps enough
    /// features, and on the sceaux photos at 1600 px it gives as many
    /// epipolar-verified matches as 0.04 with up-sampling, at 0.4× the time
    /// (`bench/features`).
    pub contrast_threshold: f32,
    /// Maximum ratio of principal curvatures (edge rejection). Default 10.
    pub edge_threshold: f32,
    /// Start with an octave up-sampled 2× (more, smaller features; about
    /// 4× the work of the first octave), as Lowe, OpenCV, VLFeat and COLMAP
    /// do. Default false: measured on the sceaux photos at 1600 px, the
    /// native first octave with `contrast_threshold` 0.02 matched as well
    /// at 0.4× the time (see `bench/features`).
    pub upsample_first_octave: bool,
    /// Stop adding octaves when the shorter side would fall below this. Default 16.
    pub min_octave_side: usize,
    /// Extra orientations for histogram peaks above this fraction of the
    /// highest. Default 0.8.
    pub orientation_peak_ratio: f32,
    /// At most this many orientations (keypoints) per extremum. Default 4.
    pub max_orientations: usize,
    /// RootSIFT (Arandjelović & Zisserman 2012): L1-normalise, then square
    /// root, before quantisation; Euclidean distances then compare like the
    /// Hellinger kernel. Default false.
    pub root_sift: bool,
    /// Use all threads of the current rayon pool (for the service; the
    /// result is identical). Default false.
    pub parallel: bool,
}

impl Default for SiftOptions {
    fn default() -> Self {
        Self {
            max_features: 8000,
            octave_layers: 3,
            sigma: 1.6,
            input_blur: 0.5,
            contrast_threshold: 0.02,
            edge_threshold: 10.0,
            upsample_first_octave: false,
            min_octave_side: 16,
            orientation_peak_ratio: 0.8,
            max_orientations: 4,
            root_sift: false,
            parallel: false,
        }
    }
}

impl SiftOptions {
    /// Refuses a blur that is not a positive number (the Gaussian divides
    /// by it), a negative input blur or contrast threshold, an edge ratio
    /// that is not positive, and a peak ratio outside [0, 1] (above 1 no
    /// orientation, so no keypoint, is ever kept).
    pub fn check(&self) -> Checked {
        opt::positive("sigma", self.sigma.into())?;
        opt::non_negative("input_blur", self.input_blur.into())?;
        opt::non_negative("contrast_threshold", self.contrast_threshold.into())?;
        opt::positive("edge_threshold", self.edge_threshold.into())?;
        opt::share("orientation_peak_ratio", self.orientation_peak_ratio.into())
    }
}

/// A SIFT keypoint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Keypoint {
    /// Position, pixel-corner origin (see the module documentation): x
    /// to the right…
    pub x: f32,
    /// … and y down, pixels.
    pub y: f32,
    /// Gaussian scale σ of the detection, in input pixels.
    pub scale: f32,
    /// Dominant gradient angle, radians, `atan2(dy, dx)` with y down.
    pub orientation: f32,
    /// |DoG| at the refined extremum (input in `[0, 1]`): the ranking key.
    pub response: f32,
    /// Octave of detection (−1 for the up-sampled one).
    pub octave: i32,
}

/// Length of a SIFT descriptor.
pub const DESCRIPTOR_LEN: usize = 128;

/// Keypoints and their descriptors, index for index, by decreasing response.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Features {
    /// Where each feature is, by decreasing response.
    pub keypoints: Vec<Keypoint>,
    /// Each keypoint's descriptor (quantised as the module says).
    pub descriptors: Vec<[u8; DESCRIPTOR_LEN]>,
}

impl Features {
    /// Number of features.
    pub fn len(&self) -> usize {
        self.keypoints.len()
    }

    /// No feature.
    pub fn is_empty(&self) -> bool {
        self.keypoints.is_empty()
    }
}

const IMG_BORDER: usize = 5;
const MAX_INTERP_STEPS: usize = 5;
const ORI_BINS: usize = 36;
const ORI_SIG_FCTR: f32 = 1.5;
const ORI_RADIUS: f32 = 3.0 * ORI_SIG_FCTR;
const DESCR_WIDTH: usize = 4;
const DESCR_BINS: usize = 8;
const DESCR_SCL_FCTR: f32 = 3.0;
const DESCR_MAG_THR: f32 = 0.2;
const DESCR_QUANT: f32 = 512.0;

/// Detects and describes SIFT features of `image` (values in `[0, 1]`).
pub fn extract_sift(image: &GrayImage, options: &SiftOptions) -> Features {
    extract_sift_at(simd::level(), image, options, &mut SiftScratch::new())
}

/// [`extract_sift`] reusing the buffers of `scratch` (the result is the
/// same). Keep one per worker thread when extracting from many photos: a
/// 1600-pixel photo with the up-sampled octave needs about 0.35 GB of
/// buffers, and faulting in fresh pages for every photo costs time.
pub fn extract_sift_with(scratch: &mut SiftScratch, image: &GrayImage, options: &SiftOptions) -> Features {
    extract_sift_at(simd::level(), image, options, scratch)
}

/// Reusable buffers for [`extract_sift_with`].
#[derive(Debug, Default)]
pub struct SiftScratch {
    pool: Vec<Vec<f32>>,
}

impl SiftScratch {
    /// No buffer yet: the first extraction allocates them.
    pub fn new() -> Self {
        Self::default()
    }

    /// Bytes held for reuse.
    pub fn bytes(&self) -> usize {
        self.pool.iter().map(|v| v.capacity() * 4).sum()
    }

    /// A buffer of length `n` with arbitrary (initialised) contents: every
    /// user overwrites all of it.
    fn take(&mut self, n: usize) -> Vec<f32> {
        let best = (0..self.pool.len())
            .filter(|&i| self.pool[i].capacity() >= n)
            .min_by_key(|&i| self.pool[i].capacity());
        match best {
            Some(i) => {
                let mut v = self.pool.swap_remove(i);
                if v.len() >= n {
                    v.truncate(n);
                } else {
                    v.resize(n, 0.0);
                }
                v
            }
            None => vec![0.0; n],
        }
    }

    fn give(&mut self, v: Vec<f32>) {
        if v.capacity() > 0 {
            self.pool.push(v);
        }
    }
}

/// [`extract_sift`] with an explicit SIMD level (tests compare them).
pub(crate) fn extract_sift_at(
    lvl: Level,
    image: &GrayImage,
    options: &SiftOptions,
    scratch: &mut SiftScratch,
) -> Features {
    let s = options.octave_layers.max(1);
    if image.width() < 2 * IMG_BORDER + 3 || image.height() < 2 * IMG_BORDER + 3 {
        return Features::default();
    }
    // Scale space and detection, octave by octave; each octave keeps only
    // the levels that carry keypoints (1..=s).
    let (octaves, mut candidates) = build_and_detect(lvl, image, options, scratch);
    // The cap on extrema: each extremum yields one or more keypoints with
    // its response, so the best N keypoints come from the best N extrema.
    sort_by_response(&mut candidates);
    if options.max_features > 0 {
        candidates.truncate(options.max_features);
    }
    // Orientations and descriptors, octave by octave, from gradient maps.
    let mut all: Vec<(usize, Keypoint, [u8; DESCRIPTOR_LEN])> = Vec::new();
    for (oi, oct) in octaves.iter().enumerate() {
        let mut mine: Vec<(usize, &Candidate)> = candidates
            .iter()
            .enumerate()
            .filter(|(_, c)| c.octave == oi)
            .collect();
        // Spatial order, so that neighbouring patches share cached rows of
        // the gradient maps (the output order is restored by rank below).
        mine.sort_by_key(|(_, c)| (c.layer, c.r / 16, c.c));
        if mine.is_empty() {
            continue;
        }
        let maps: Vec<Option<GradMap>> = (0..=s)
            .map(|layer| {
                (layer >= 1 && mine.iter().any(|(_, c)| c.layer == layer)).then(|| {
                    GradMap::compute(
                        lvl,
                        &oct.levels[layer - 1],
                        oct.w,
                        oct.h,
                        options.parallel,
                        scratch,
                    )
                })
            })
            .collect();
        let describe = |&(rank, c): &(usize, &Candidate)| {
            let map = maps[c.layer].as_ref().expect("map of a used layer");
            describe_candidate(lvl, map, oct.index, c, options)
                .into_iter()
                .map(move |(k, d)| (rank, k, d))
        };
        if options.parallel {
            use rayon::prelude::*;
            let v: Vec<Vec<_>> = mine.par_iter().map(|m| describe(m).collect()).collect();
            all.extend(v.into_iter().flatten());
        } else {
            all.extend(mine.iter().flat_map(describe));
        }
        for m in maps.into_iter().flatten() {
            scratch.give(m.mag);
            scratch.give(m.ang);
        }
    }
    for oct in octaves {
        oct.levels.into_iter().for_each(|l| scratch.give(l));
    }
    // By extremum rank (= decreasing response), orientations in peak order.
    all.sort_by_key(|a| a.0);
    if options.max_features > 0 {
        all.truncate(options.max_features);
    }
    let (keypoints, descriptors) = all.into_iter().map(|(_, k, d)| (k, d)).unzip();
    Features {
        keypoints,
        descriptors,
    }
}

fn sort_by_response(c: &mut [Candidate]) {
    c.sort_by(|a, b| {
        b.response
            .total_cmp(&a.response)
            .then(a.octave.cmp(&b.octave))
            .then(a.layer.cmp(&b.layer))
            .then(a.r.cmp(&b.r))
            .then(a.c.cmp(&b.c))
    });
}

// ----------------------------------------------------------------------------
// Scale space

/// What is kept of an octave after detection.
struct Octave {
    /// Octave index relative to the input: −1 up-sampled, 0 native, …
    index: i32,
    w: usize,
    h: usize,
    /// Gaussian levels `1..=s` (level `i` has σ·2^(i/s) in this octave's pixels).
    levels: Vec<Vec<f32>>,
}

/// The difference-of-Gaussian stack of one octave, `dog[i] = g[i+1] − g[i]`.
struct Dogs<'a> {
    w: usize,
    h: usize,
    dog: &'a [Vec<f32>],
}

/// Half of a normalised Gaussian kernel (centre tap first), radius ⌈3σ⌉
/// (the tail beyond holds 0.27 % of the mass; OpenCV and VLFeat use 4σ,
/// which costs a third more taps for no measurable gain in matches).
fn gaussian_half(sigma: f32) -> Vec<f32> {
    let r = ((3.0 * sigma).ceil() as usize).max(1);
    let mut k: Vec<f32> = (0..=r)
        .map(|i| (-((i * i) as f32) / (2.0 * sigma * sigma)).exp())
        .collect();
    let total: f32 = k[0] + 2.0 * k[1..].iter().sum::<f32>();
    k.iter_mut().for_each(|v| *v /= total);
    k
}

/// Blurs `src`; with `with_dog`, also returns `blurred − src` (computed
/// while the row is in cache).
#[allow(clippy::too_many_arguments)]
fn blur(
    lvl: Level,
    src: &[f32],
    w: usize,
    h: usize,
    sigma: f32,
    parallel: bool,
    with_dog: bool,
    scratch: &mut SiftScratch,
) -> (Vec<f32>, Vec<f32>) {
    let half = gaussian_half(sigma);
    let r = half.len() - 1;
    let mut dst = scratch.take(w * h);
    let mut dog = if with_dog { scratch.take(w * h) } else { Vec::new() };
    if parallel && h >= 256 {
        use rayon::prelude::*;
        let band = 128usize;
        let run = |(bi, out): (usize, &mut [f32]), d: &mut [f32]| {
            let y0 = bi * band;
            let y1 = (y0 + band).min(h);
            let mut tmp = vec![0.0f32; w + 2 * r];
            simd::blur_rows(lvl, src, w, h, &half, y0, y1, out, d, &mut tmp);
        };
        if with_dog {
            dst.par_chunks_mut(band * w)
                .enumerate()
                .zip(dog.par_chunks_mut(band * w))
                .for_each(|(a, d)| run(a, d));
        } else {
            dst.par_chunks_mut(band * w)
                .enumerate()
                .for_each(|a| run(a, &mut []));
        }
    } else {
        let mut tmp = vec![0.0f32; w + 2 * r];
        simd::blur_rows(lvl, src, w, h, &half, 0, h, &mut dst, &mut dog, &mut tmp);
    }
    (dst, dog)
}

/// 2× up-sampling that keeps every input sample (output `2i` = input `i`) and
/// interpolates linearly half-way between; the last column/row repeats.
fn upsample2(src: &[f32], w: usize, h: usize, scratch: &mut SiftScratch) -> (Vec<f32>, usize, usize) {
    let (nw, nh) = (2 * w, 2 * h);
    let mut rows = scratch.take(nw * h);
    for y in 0..h {
        let s = &src[y * w..(y + 1) * w];
        let d = &mut rows[y * nw..(y + 1) * nw];
        for x in 0..w {
            let a = s[x];
            let b = s[(x + 1).min(w - 1)];
            d[2 * x] = a;
            d[2 * x + 1] = 0.5 * (a + b);
        }
    }
    let mut out = scratch.take(nw * nh);
    for y in 0..h {
        let a = &rows[y * nw..(y + 1) * nw];
        let b = &rows[(y + 1).min(h - 1) * nw..((y + 1).min(h - 1) + 1) * nw];
        out[2 * y * nw..(2 * y + 1) * nw].copy_from_slice(a);
        for ((o, p), q) in out[(2 * y + 1) * nw..(2 * y + 2) * nw].iter_mut().zip(a).zip(b) {
            *o = 0.5 * (p + q);
        }
    }
    scratch.give(rows);
    (out, nw, nh)
}

/// Every second pixel (output `i` = input `2i`).
fn downsample2(src: &[f32], w: usize, h: usize) -> (Vec<f32>, usize, usize) {
    let (nw, nh) = (w.div_ceil(2), h.div_ceil(2));
    let mut out = Vec::with_capacity(nw * nh);
    for y in 0..nh {
        let row = &src[2 * y * w..(2 * y + 1) * w];
        out.extend(row.iter().step_by(2));
    }
    (out, nw, nh)
}

fn build_and_detect(
    lvl: Level,
    image: &GrayImage,
    o: &SiftOptions,
    scratch: &mut SiftScratch,
) -> (Vec<Octave>, Vec<Candidate>) {
    let s = o.octave_layers.max(1);
    let (mut base, mut w, mut h, first) = if o.upsample_first_octave {
        let (b, w, h) = upsample2(image.data(), image.width(), image.height(), scratch);
        (b, w, h, -1)
    } else {
        (image.data().to_vec(), image.width(), image.height(), 0)
    };
    let input_blur = if o.upsample_first_octave {
        2.0 * o.input_blur
    } else {
        o.input_blur
    };
    let d0 = (o.sigma * o.sigma - input_blur * input_blur).max(0.01).sqrt();
    let blurred = blur(lvl, &base, w, h, d0, o.parallel, false, scratch).0;
    scratch.give(std::mem::replace(&mut base, blurred));
    // Incremental blurs between consecutive levels.
    let k = 2f32.powf(1.0 / s as f32);
    let increments: Vec<f32> = (1..s + 3)
        .map(|i| {
            let prev = o.sigma * k.powi(i as i32 - 1);
            let cur = prev * k;
            (cur * cur - prev * prev).sqrt()
        })
        .collect();
    let mut octaves = Vec::new();
    let mut candidates = Vec::new();
    let mut index = first;
    loop {
        let mut gauss = Vec::with_capacity(s + 3);
        let mut dog = Vec::with_capacity(s + 2);
        gauss.push(base);
        for inc in &increments {
            let (next, d) = blur(lvl, gauss.last().unwrap(), w, h, *inc, o.parallel, true, scratch);
            gauss.push(next);
            dog.push(d);
        }
        let oi = octaves.len();
        detect_octave(lvl, &Dogs { w, h, dog: &dog }, oi, s, o, &mut candidates);
        dog.into_iter().for_each(|d| scratch.give(d));
        let (nb, nw, nh) = downsample2(&gauss[s], w, h);
        octaves.push(Octave {
            index,
            w,
            h,
            levels: gauss.drain(1..=s).collect(),
        });
        gauss.into_iter().for_each(|g| scratch.give(g));
        if nw.min(nh) < o.min_octave_side.max(2 * IMG_BORDER + 3) {
            break;
        }
        base = nb;
        w = nw;
        h = nh;
        index += 1;
    }
    (octaves, candidates)
}

// ----------------------------------------------------------------------------
// Detection

#[derive(Clone, Copy, Debug)]
struct Candidate {
    octave: usize,
    layer: usize,
    r: usize,
    c: usize,
    /// Refined position in the octave's pixel-centre coordinates, and scale
    /// in the octave's pixels.
    xo: f32,
    yo: f32,
    sigma_o: f32,
    response: f32,
}

fn detect_octave(lvl: Level, d: &Dogs, oi: usize, s: usize, o: &SiftOptions, out: &mut Vec<Candidate>) {
    let (w, h) = (d.w, d.h);
    if w <= 2 * IMG_BORDER || h <= 2 * IMG_BORDER {
        return;
    }
    let threshold = 0.5 * o.contrast_threshold / s as f32;
    let start = out.len();
    let mut cols: Vec<u32> = Vec::new();
    for layer in 1..=s {
        let (prev, cur, next) = (&d.dog[layer - 1], &d.dog[layer], &d.dog[layer + 1]);
        for r in IMG_BORDER..h - IMG_BORDER {
            let row = &cur[r * w..(r + 1) * w];
            cols.clear();
            simd::above_threshold(lvl, &row[..w - IMG_BORDER], IMG_BORDER, threshold, &mut cols);
            for &c in &cols {
                let c = c as usize;
                let v = row[c];
                if !is_extremum(prev, cur, next, w, r * w + c, v) {
                    continue;
                }
                if let Some(cand) = refine(d, oi, s, layer, r, c, o) {
                    out.push(cand);
                }
            }
        }
    }
    // Neighbouring samples of one extremum (a plateau, or an extremum half
    // way between samples) refine to the same point: keep one.
    let mut seen = std::collections::HashSet::new();
    let mut k = start;
    for i in start..out.len() {
        let c = out[i];
        let key = (
            (c.xo * 4.0).round() as i64,
            (c.yo * 4.0).round() as i64,
            (c.sigma_o.log2() * 8.0).round() as i64,
        );
        if seen.insert(key) {
            out[k] = c;
            k += 1;
        }
    }
    out.truncate(k);
}

#[inline]
fn is_extremum(prev: &[f32], cur: &[f32], next: &[f32], w: usize, i: usize, v: f32) -> bool {
    let offs = [
        i - w - 1,
        i - w,
        i - w + 1,
        i - 1,
        i + 1,
        i + w - 1,
        i + w,
        i + w + 1,
    ];
    if v > 0.0 {
        offs.iter().all(|&j| v >= cur[j])
            && v >= prev[i]
            && v >= next[i]
            && offs.iter().all(|&j| v >= prev[j] && v >= next[j])
    } else {
        offs.iter().all(|&j| v <= cur[j])
            && v <= prev[i]
            && v <= next[i]
            && offs.iter().all(|&j| v <= prev[j] && v <= next[j])
    }
}

/// Quadratic refinement of a DoG extremum (Brown & Lowe), contrast and edge
/// tests.
fn refine(
    d: &Dogs,
    oi: usize,
    s: usize,
    layer0: usize,
    r0: usize,
    c0: usize,
    o: &SiftOptions,
) -> Option<Candidate> {
    let (w, h) = (d.w, d.h);
    let (mut layer, mut r, mut c) = (layer0 as isize, r0 as isize, c0 as isize);
    let mut offset = [0.0f32; 3];
    let mut converged = false;
    let mut grad = [0.0f32; 3];
    for _ in 0..MAX_INTERP_STEPS {
        let (g, hess) = derivatives(d, layer as usize, r as usize, c as usize);
        grad = g;
        let x = solve3(&hess, &g)?;
        offset = [-x[0], -x[1], -x[2]]; // (dc, dr, dlayer)
        if offset.iter().any(|v| v.abs() > 1e6 || v.is_nan()) {
            return None;
        }
        // Move to the neighbour only past 0.6 (as VLFeat): an extremum half
        // way between two samples must not oscillate between them.
        let step = |v: f32| -> isize {
            if v > 0.6 {
                v.round().max(1.0) as isize
            } else if v < -0.6 {
                v.round().min(-1.0) as isize
            } else {
                0
            }
        };
        let (sc, sr, sl) = (step(offset[0]), step(offset[1]), step(offset[2]));
        if sc == 0 && sr == 0 && sl == 0 {
            converged = true;
            break;
        }
        c += sc;
        r += sr;
        layer += sl;
        if layer < 1
            || layer > s as isize
            || c < IMG_BORDER as isize
            || c >= (w - IMG_BORDER) as isize
            || r < IMG_BORDER as isize
            || r >= (h - IMG_BORDER) as isize
        {
            return None;
        }
    }
    if !converged {
        return None;
    }
    let (lu, ru, cu) = (layer as usize, r as usize, c as usize);
    let dl = &d.dog[lu];
    let v = dl[ru * w + cu];
    let contrast = v + 0.5 * (grad[0] * offset[0] + grad[1] * offset[1] + grad[2] * offset[2]);
    if contrast.abs() * (s as f32) < o.contrast_threshold {
        return None;
    }
    // Edge test on the 2×2 spatial Hessian.
    let i = ru * w + cu;
    let dxx = dl[i + 1] + dl[i - 1] - 2.0 * v;
    let dyy = dl[i + w] + dl[i - w] - 2.0 * v;
    let dxy = (dl[i + w + 1] - dl[i + w - 1] - dl[i - w + 1] + dl[i - w - 1]) * 0.25;
    let tr = dxx + dyy;
    let det = dxx * dyy - dxy * dxy;
    let e = o.edge_threshold;
    if det <= 0.0 || tr * tr * e >= (e + 1.0) * (e + 1.0) * det {
        return None;
    }
    let sigma_o = o.sigma * 2f32.powf((layer as f32 + offset[2]) / s as f32);
    Some(Candidate {
        octave: oi,
        layer: lu,
        r: ru,
        c: cu,
        xo: c as f32 + offset[0],
        yo: r as f32 + offset[1],
        sigma_o,
        response: contrast.abs(),
    })
}

/// Gradient and Hessian of the DoG at a sample, in (x, y, layer) order.
fn derivatives(dg: &Dogs, layer: usize, r: usize, c: usize) -> ([f32; 3], [[f32; 3]; 3]) {
    let w = dg.w;
    let (p, d, n) = (&dg.dog[layer - 1], &dg.dog[layer], &dg.dog[layer + 1]);
    let i = r * w + c;
    let v2 = 2.0 * d[i];
    let dx = 0.5 * (d[i + 1] - d[i - 1]);
    let dy = 0.5 * (d[i + w] - d[i - w]);
    let ds = 0.5 * (n[i] - p[i]);
    let dxx = d[i + 1] + d[i - 1] - v2;
    let dyy = d[i + w] + d[i - w] - v2;
    let dss = n[i] + p[i] - v2;
    let dxy = 0.25 * (d[i + w + 1] - d[i + w - 1] - d[i - w + 1] + d[i - w - 1]);
    let dxs = 0.25 * (n[i + 1] - n[i - 1] - p[i + 1] + p[i - 1]);
    let dys = 0.25 * (n[i + w] - n[i - w] - p[i + w] + p[i - w]);
    ([dx, dy, ds], [[dxx, dxy, dxs], [dxy, dyy, dys], [dxs, dys, dss]])
}

/// Solves `a x = b` for a symmetric 3×3 `a` (Cramer); `None` if singular.
fn solve3(a: &[[f32; 3]; 3], b: &[f32; 3]) -> Option<[f32; 3]> {
    let a64 = a.map(|r| r.map(|v| v as f64));
    let b64 = b.map(|v| v as f64);
    let det = |m: &[[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(&a64);
    if d.abs() < 1e-30 || !d.is_finite() {
        return None;
    }
    let mut x = [0.0f32; 3];
    for (k, xk) in x.iter_mut().enumerate() {
        let mut m = a64;
        for row in 0..3 {
            m[row][k] = b64[row];
        }
        *xk = (det(&m) / d) as f32;
    }
    Some(x)
}

// ----------------------------------------------------------------------------
// Orientation and descriptor

/// Gradient magnitude and angle of a whole level; zero magnitude on the
/// one-pixel border (where a central difference does not exist).
struct GradMap {
    w: usize,
    h: usize,
    mag: Vec<f32>,
    ang: Vec<f32>,
}

impl GradMap {
    fn compute(
        lvl: Level,
        img: &[f32],
        w: usize,
        h: usize,
        parallel: bool,
        scratch: &mut SiftScratch,
    ) -> Self {
        let mut mag = scratch.take(w * h);
        let mut ang = scratch.take(w * h);
        let row = |y: usize, m: &mut [f32], a: &mut [f32]| {
            if y == 0 || y + 1 >= h || w < 3 {
                m.fill(0.0);
                a.fill(0.0);
                return;
            }
            m[0] = 0.0;
            a[0] = 0.0;
            m[w - 1] = 0.0;
            a[w - 1] = 0.0;
            let up = &img[(y - 1) * w + 1..y * w - 1];
            let mid = &img[y * w..(y + 1) * w];
            let down = &img[(y + 1) * w + 1..(y + 2) * w - 1];
            simd::gradient_row(lvl, up, mid, down, &mut m[1..w - 1], &mut a[1..w - 1]);
        };
        if parallel {
            use rayon::prelude::*;
            mag.par_chunks_mut(w)
                .zip(ang.par_chunks_mut(w))
                .enumerate()
                .for_each(|(y, (m, a))| row(y, m, a));
        } else {
            for (y, (m, a)) in mag.chunks_mut(w).zip(ang.chunks_mut(w)).enumerate() {
                row(y, m, a);
            }
        }
        GradMap { w, h, mag, ang }
    }
}

/// The square `c ± radius` clipped to the pixels with a gradient.
fn window(map: &GradMap, cx: isize, cy: isize, radius: isize) -> (isize, isize, isize, isize) {
    (
        (cx - radius).max(1),
        (cx + radius + 1).min(map.w as isize - 1),
        (cy - radius).max(1),
        (cy + radius + 1).min(map.h as isize - 1),
    )
}

simd::multiversion!(fn describe_candidate(map: &GradMap, octave_index: i32, c: &Candidate, o: &SiftOptions) -> Vec<(Keypoint, [u8; DESCRIPTOR_LEN])> => describe_impl);

#[inline(always)]
fn describe_impl(
    map: &GradMap,
    octave_index: i32,
    c: &Candidate,
    o: &SiftOptions,
) -> Vec<(Keypoint, [u8; DESCRIPTOR_LEN])> {
    let f = 2f32.powi(octave_index);
    let mut out = Vec::new();
    for theta in dominant_orientations(map, c, o) {
        let kp = Keypoint {
            x: c.xo * f + 0.5,
            y: c.yo * f + 0.5,
            scale: c.sigma_o * f,
            orientation: theta,
            response: c.response,
            octave: octave_index,
        };
        out.push((kp, descriptor(map, c, theta, o.root_sift)));
    }
    out
}

#[inline(always)]
fn dominant_orientations(map: &GradMap, c: &Candidate, o: &SiftOptions) -> Vec<f32> {
    let sigma = ORI_SIG_FCTR * c.sigma_o;
    let radius = (ORI_RADIUS * c.sigma_o).round() as isize;
    let (cx, cy) = (c.c as isize, c.r as isize);
    let (x0, x1, y0, y1) = window(map, cx, cy, radius);
    if x1 <= x0 || y1 <= y0 {
        return Vec::new();
    }
    let k = -1.0 / (2.0 * sigma * sigma);
    // Separable Gaussian weights about the refined position.
    let wx: Vec<f32> = (x0..x1)
        .map(|x| {
            let d = x as f32 - c.xo;
            (d * d * k).exp()
        })
        .collect();
    let mut hist = [0.0f32; ORI_BINS + 1];
    let scale = ORI_BINS as f32 / std::f32::consts::TAU;
    let w = map.w;
    for y in y0..y1 {
        let dy = y - cy;
        let dyf = y as f32 - c.yo;
        let wy = (dyf * dyf * k).exp();
        let row = y as usize * w;
        let mags = &map.mag[row + x0 as usize..row + x1 as usize];
        let angs = &map.ang[row + x0 as usize..row + x1 as usize];
        for i in 0..mags.len() {
            let dx = x0 + i as isize - cx;
            if dx * dx + dy * dy > radius * radius {
                continue;
            }
            let wgt = wx[i] * wy * mags[i];
            let mut b = angs[i] * scale;
            b = if b < 0.0 { b + ORI_BINS as f32 } else { b };
            let b0 = b.floor();
            let fr = b - b0;
            let i0 = (b0 as usize).min(ORI_BINS - 1);
            hist[i0] += wgt * (1.0 - fr);
            hist[i0 + 1] += wgt * fr;
        }
    }
    hist[0] += hist[ORI_BINS];
    // Smooth (circular [1 4 6 4 1] / 16) and find peaks.
    let n = ORI_BINS;
    let mut sm = [0.0f32; ORI_BINS];
    for i in 0..n {
        sm[i] = (hist[(i + n - 2) % n] + hist[(i + 2) % n]) * (1.0 / 16.0)
            + (hist[(i + n - 1) % n] + hist[(i + 1) % n]) * (4.0 / 16.0)
            + hist[i] * (6.0 / 16.0);
    }
    let max = sm.iter().cloned().fold(0.0f32, f32::max);
    if max <= 0.0 {
        return Vec::new();
    }
    let thr = o.orientation_peak_ratio * max;
    let mut peaks: Vec<(f32, f32)> = Vec::new();
    for i in 0..n {
        let l = sm[(i + n - 1) % n];
        let r = sm[(i + 1) % n];
        let v = sm[i];
        if v > l && v > r && v >= thr {
            let denom = l - 2.0 * v + r;
            let off = if denom != 0.0 { 0.5 * (l - r) / denom } else { 0.0 };
            // Bin b holds angles around b·(2π/n) (linear interpolation above).
            let mut a = (i as f32 + off) / scale;
            if a > std::f32::consts::PI {
                a -= std::f32::consts::TAU;
            } else if a <= -std::f32::consts::PI {
                a += std::f32::consts::TAU;
            }
            peaks.push((v, a));
        }
    }
    peaks.sort_by(|a, b| b.0.total_cmp(&a.0));
    peaks.truncate(o.max_orientations.max(1));
    peaks.into_iter().map(|p| p.1).collect()
}

#[inline(always)]
fn descriptor(map: &GradMap, c: &Candidate, theta: f32, root_sift: bool) -> [u8; DESCRIPTOR_LEN] {
    const D: usize = DESCR_WIDTH;
    const N: usize = DESCR_BINS;
    let (w, h) = (map.w, map.h);
    let hist_width = DESCR_SCL_FCTR * c.sigma_o;
    let radius_f = hist_width * std::f32::consts::SQRT_2 * (D as f32 + 1.0) * 0.5;
    let radius = (radius_f.round() as isize).min(((w * w + h * h) as f32).sqrt() as isize);
    let (cx, cy) = (c.xo.round() as isize, c.yo.round() as isize);
    let (x0, x1, y0, y1) = window(map, cx, cy, radius);
    let pw = (x1 - x0).max(0) as usize;
    let (sin_t, cos_t) = theta.sin_cos();
    let (cos_h, sin_h) = (cos_t / hist_width, sin_t / hist_width);
    // Gaussian weight σ = D/2 histogram widths, separable in image axes.
    let k = -1.0 / (0.5 * (D * D) as f32 * hist_width * hist_width);
    let wx: Vec<f32> = (x0..x1)
        .map(|x| {
            let d = x as f32 - c.xo;
            (d * d * k).exp()
        })
        .collect();
    let bins_per_rad = N as f32 / std::f32::consts::TAU;
    const HD: usize = D + 2;
    const HN: usize = N + 2;
    const HL: usize = HD * HD * HN;
    // Two histograms for alternate samples: neighbouring samples hit the
    // same bins, and one histogram would chain their updates in memory.
    let mut hist2 = [0.0f32; 2 * HL];
    let half = D as f32 / 2.0 - 0.5;
    // A sample counts when both rotated coordinates lie within ±L.
    let lim = (D as f32 / 2.0 + 0.5) * hist_width;
    let mut rb = vec![0.0f32; pw];
    let mut cb = vec![0.0f32; pw];
    let mut ob = vec![0.0f32; pw];
    let mut wt = vec![0.0f32; pw];
    let mut parity = 0usize;
    for y in y0..y1 {
        let dyf = y as f32 - c.yo;
        // Columns where |dx cos + dy sin| < L and |−dx sin + dy cos| < L.
        let (mut lo, mut hi) = (x0 as f32 - c.xo, (x1 - 1) as f32 - c.xo);
        for (a, b) in [(cos_t, dyf * sin_t), (-sin_t, dyf * cos_t)] {
            if a.abs() < 1e-6 {
                if b.abs() >= lim {
                    hi = lo - 1.0;
                }
            } else {
                let (p, q) = ((-lim - b) / a, (lim - b) / a);
                lo = lo.max(p.min(q));
                hi = hi.min(p.max(q));
            }
        }
        if hi < lo {
            continue;
        }
        let xa = ((lo + c.xo).ceil() as isize).max(x0);
        let xb = ((hi + c.xo).floor() as isize).min(x1 - 1);
        if xb < xa {
            continue;
        }
        let n = (xb - xa + 1) as usize;
        let wy = (dyf * dyf * k).exp();
        let row = y as usize * w;
        let mags = &map.mag[row + xa as usize..row + xb as usize + 1];
        let angs = &map.ang[row + xa as usize..row + xb as usize + 1];
        let wxs = &wx[(xa - x0) as usize..(xb - x0) as usize + 1];
        // Vectorisable preparation of the row's samples.
        let r_base = dyf * cos_h + half;
        let c_base = dyf * sin_h + half;
        let dx0 = xa as f32 - c.xo;
        let (rb, cb, ob, wt) = (&mut rb[..n], &mut cb[..n], &mut ob[..n], &mut wt[..n]);
        for i in 0..n {
            let dxf = dx0 + i as f32;
            // Clamped: rounding at the interval ends must not leave the grid.
            cb[i] = (dxf * cos_h + c_base).clamp(-0.999, D as f32 - 0.001);
            rb[i] = (-dxf * sin_h + r_base).clamp(-0.999, D as f32 - 0.001);
            let mut a = (angs[i] - theta) * bins_per_rad;
            a = if a < 0.0 { a + N as f32 } else { a };
            a = if a < 0.0 { a + N as f32 } else { a };
            a = if a >= N as f32 { a - N as f32 } else { a };
            ob[i] = a;
            wt[i] = mags[i] * wxs[i] * wy;
        }
        for i in 0..n {
            let (rbin, cbin, obin) = (rb[i], cb[i], ob[i]);
            let (r0, c0, o0) = (rbin.floor(), cbin.floor(), obin.floor());
            let (fr, fc, fo) = (rbin - r0, cbin - c0, obin - o0);
            let (r0, c0, o0) = (
                (r0 as isize + 1) as usize,
                (c0 as isize + 1) as usize,
                (o0 as usize).min(N - 1),
            );
            let v = wt[i];
            let v_r1 = v * fr;
            let v_r0 = v - v_r1;
            let v_rc11 = v_r1 * fc;
            let v_rc10 = v_r1 - v_rc11;
            let v_rc01 = v_r0 * fc;
            let v_rc00 = v_r0 - v_rc01;
            let idx = parity * HL + (r0 * HD + c0) * HN + o0;
            parity ^= 1;
            let hist = &mut hist2[idx..idx + HD * HN + HN + 2];
            let (v00b, v01b, v10b, v11b) = (v_rc00 * fo, v_rc01 * fo, v_rc10 * fo, v_rc11 * fo);
            hist[0] += v_rc00 - v00b;
            hist[1] += v00b;
            hist[HN] += v_rc01 - v01b;
            hist[HN + 1] += v01b;
            hist[HD * HN] += v_rc10 - v10b;
            hist[HD * HN + 1] += v10b;
            hist[HD * HN + HN] += v_rc11 - v11b;
            hist[HD * HN + HN + 1] += v11b;
        }
    }
    let mut hist = [0.0f32; HL];
    for (i, h) in hist.iter_mut().enumerate() {
        *h = hist2[i] + hist2[HL + i];
    }
    // Fold the orientation wrap-around and drop the spatial margins.
    let mut out = [0.0f32; DESCRIPTOR_LEN];
    for i in 0..D {
        for j in 0..D {
            let base = ((i + 1) * HD + (j + 1)) * HN;
            let mut bins = [0.0f32; N];
            bins.copy_from_slice(&hist[base..base + N]);
            bins[0] += hist[base + N];
            bins[1] += hist[base + N + 1];
            out[(i * D + j) * N..(i * D + j + 1) * N].copy_from_slice(&bins);
        }
    }
    normalise_and_quantise(&mut out, root_sift)
}

fn normalise_and_quantise(v: &mut [f32; DESCRIPTOR_LEN], root_sift: bool) -> [u8; DESCRIPTOR_LEN] {
    let norm = v.iter().map(|x| x * x).sum::<f32>().sqrt();
    let mut q = [0u8; DESCRIPTOR_LEN];
    if norm <= 0.0 {
        return q;
    }
    let thr = DESCR_MAG_THR * norm;
    v.iter_mut().for_each(|x| *x = x.min(thr));
    if root_sift {
        let l1: f32 = v.iter().sum();
        for (o, x) in q.iter_mut().zip(v.iter()) {
            *o = ((x / l1).sqrt() * DESCR_QUANT).round().min(255.0) as u8;
        }
    } else {
        let norm = v.iter().map(|x| x * x).sum::<f32>().sqrt().max(f32::MIN_POSITIVE);
        let f = DESCR_QUANT / norm;
        for (o, x) in q.iter_mut().zip(v.iter()) {
            *o = (x * f).round().min(255.0) as u8;
        }
    }
    q
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A smooth random texture: sums of Gaussian blobs (fixed seed).
    pub(crate) fn blobs(w: usize, h: usize, n: usize, seed: u64) -> GrayImage {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let blobs: Vec<(f32, f32, f32, f32)> = (0..n)
            .map(|_| {
                (
                    rng.random_range(0.0..w as f32),
                    rng.random_range(0.0..h as f32),
                    rng.random_range(1.5..6.0f32),
                    rng.random_range(-0.5..0.5f32),
                )
            })
            .collect();
        let mut img = GrayImage::from_fn(w, h, |_, _| 0.5);
        for &(bx, by, s, a) in &blobs {
            let r = (3.0 * s).ceil() as isize;
            for y in (by as isize - r).max(0)..(by as isize + r + 1).min(h as isize) {
                for x in (bx as isize - r).max(0)..(bx as isize + r + 1).min(w as isize) {
                    let dx = x as f32 + 0.5 - bx;
                    let dy = y as f32 + 0.5 - by;
                    img.data_mut()[y as usize * w + x as usize] +=
                        a * (-(dx * dx + dy * dy) / (2.0 * s * s)).exp();
                }
            }
        }
        img
    }

    #[test]
    fn blob_centre_in_pixel_corner_convention() {
        // One bright Gaussian blob centred on (40.5, 30.5), the centre of
        // pixel (40, 30), and another on (80.0, 31.0), a pixel corner.
        for (bx, by) in [(40.5f32, 30.5f32), (80.0, 31.0)] {
            // Elliptical (σ 3 × 2.4) so that it has a dominant orientation;
            // symmetric about its centre, so the extremum is at the centre.
            let img = GrayImage::from_fn(120, 64, |x, y| {
                let dx = (x as f32 + 0.5 - bx) / 3.0;
                let dy = (y as f32 + 0.5 - by) / 2.4;
                0.2 + 0.6 * (-(dx * dx + dy * dy) / 2.0).exp()
            });
            for up in [false, true] {
                let o = SiftOptions {
                    upsample_first_octave: up,
                    ..Default::default()
                };
                let f = extract_sift(&img, &o);
                assert!(!f.is_empty(), "no keypoint (up = {up})");
                let kp = f.keypoints[0];
                assert!(
                    (kp.x - bx).abs() < 0.1 && (kp.y - by).abs() < 0.1,
                    "blob at ({bx}, {by}), keypoint at ({}, {}) up = {up}",
                    kp.x,
                    kp.y
                );
                // A blob of σ = 3 is detected at σ ≈ 3 (DoG peak at ~σ·√2/… ±30 %).
                assert!(kp.scale > 2.0 && kp.scale < 5.0, "scale {}", kp.scale);
            }
        }
    }

    #[test]
    fn scalar_and_simd_agree() {
        let img = blobs(160, 120, 120, 7);
        let o = SiftOptions::default();
        let a = extract_sift_at(Level::Scalar, &img, &o, &mut SiftScratch::new());
        let b = extract_sift(&img, &o);
        assert!(a.len() > 20, "{}", a.len());
        // FMA and vector sums round differently: compare matched keypoints.
        let mut same = 0;
        for (ka, da) in a.keypoints.iter().zip(&a.descriptors) {
            if let Some((i, _)) = b.keypoints.iter().enumerate().find(|(_, kb)| {
                (kb.x - ka.x).abs() < 1e-2
                    && (kb.y - ka.y).abs() < 1e-2
                    && (kb.orientation - ka.orientation).abs() < 1e-3
            }) {
                let d: i32 = da
                    .iter()
                    .zip(&b.descriptors[i])
                    .map(|(&x, &y)| (x as i32 - y as i32).abs())
                    .max()
                    .unwrap();
                assert!(d <= 3, "descriptor differs by {d}");
                same += 1;
            }
        }
        assert!(same * 10 >= a.len() * 9, "{same} of {}", a.len());
    }

    #[test]
    fn parallel_is_identical() {
        let img = blobs(200, 150, 150, 3);
        let o = SiftOptions::default();
        let p = SiftOptions {
            parallel: true,
            ..Default::default()
        };
        assert_eq!(extract_sift(&img, &o), extract_sift(&img, &p));
        // Reused scratch buffers give the same result.
        let mut scratch = SiftScratch::new();
        let first = extract_sift_with(&mut scratch, &img, &o);
        assert!(scratch.bytes() > 0);
        let other = blobs(120, 90, 50, 9);
        let _ = extract_sift_with(&mut scratch, &other, &o);
        assert_eq!(extract_sift_with(&mut scratch, &img, &o), first);
    }

    #[test]
    fn cap_keeps_the_strongest() {
        let img = blobs(200, 150, 200, 11);
        let all = extract_sift(
            &img,
            &SiftOptions {
                max_features: 0,
                ..Default::default()
            },
        );
        let few = extract_sift(
            &img,
            &SiftOptions {
                max_features: 25,
                ..Default::default()
            },
        );
        assert_eq!(few.len(), 25);
        assert!(all.len() > 25);
        assert_eq!(&all.keypoints[..25], &few.keypoints[..]);
        assert!(all.keypoints.windows(2).all(|p| p[0].response >= p[1].response));
    }

    #[test]
    fn root_sift_is_unit_length() {
        let img = blobs(160, 120, 120, 5);
        let f = extract_sift(
            &img,
            &SiftOptions {
                root_sift: true,
                ..Default::default()
            },
        );
        assert!(!f.is_empty());
        for d in &f.descriptors {
            let n: f32 = d
                .iter()
                .map(|&v| (v as f32 / DESCR_QUANT).powi(2))
                .sum::<f32>()
                .sqrt();
            assert!((n - 1.0).abs() < 0.05, "{n}");
        }
    }

    #[test]
    fn tiny_and_flat_images_give_nothing() {
        assert!(extract_sift(&GrayImage::new(8, 8), &SiftOptions::default()).is_empty());
        assert!(extract_sift(&GrayImage::from_fn(64, 64, |_, _| 0.5), &SiftOptions::default()).is_empty());
    }
}
