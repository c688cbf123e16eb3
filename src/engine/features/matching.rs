//! Exact nearest-neighbour matching of quantised (u8) SIFT descriptors.
//!
//! Squared Euclidean distances are computed as a matrix product,
//! `‖q − t‖² = ‖q‖² + ‖t‖² − 2 q·t`, in exact integer arithmetic, so the
//! fast paths return exactly what the naive loop ([`nearest_two_naive`])
//! does, ties included (the lowest train index wins).
//!
//! [`MatchKernel`] names the kernels; [`MatchKernel::Auto`] (what
//! [`match_descriptors`] uses) takes the best this CPU has:
//!
//! - AVX-512 VNNI: `vpdpbusd` multiplies unsigned by signed bytes, so train
//!   bytes are stored as `t − 128` and `q·t = q·(t − 128) + 128 Σq`; a
//!   6-query × 64-train register tile, top-two kept per lane.
//! - AVX2: `vpmaddubsw` on bytes where it cannot saturate (one side's
//!   added pairs of values sum to at most 255: almost every SIFT descriptor
//!   once opposite orientation bins are paired), `vpmaddwd` on 16-bit lanes
//!   for the other pairs.
//! - Scalar fallback.
//!
//! On top: Lowe's ratio test, the mutual (cross) check, and guided matching
//! restricted to pairs within a Sampson distance of a fundamental matrix.

use nalgebra::Matrix3;

use super::simd::{self, Level};
use crate::engine::options::{self as opt, Checked};

/// The kernel that finds the nearest two; all return the same result, bit for
/// bit. A kernel the CPU lacks falls back to the best one below it
/// ([`MatchKernel::resolve`]), so any value is safe to ask for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum MatchKernel {
    /// The plain loop.
    Scalar,
    /// AVX2: bytes (`vpmaddubsw`) where exact, else words (`vpmaddwd`).
    Avx2,
    /// AVX-512 VNNI (`vpdpbusd`).
    Avx512Vnni,
    /// The best available (the default).
    Auto,
}

impl MatchKernel {
    /// The kernel that actually runs when `self` is asked for on this CPU.
    pub fn resolve(self) -> MatchKernel {
        let avx2 = simd::level() >= Level::Avx2;
        #[cfg(target_arch = "x86_64")]
        let vnni = avx2 && vnni::available();
        #[cfg(not(target_arch = "x86_64"))]
        let vnni = false;
        let best = if vnni {
            MatchKernel::Avx512Vnni
        } else if avx2 {
            MatchKernel::Avx2
        } else {
            MatchKernel::Scalar
        };
        self.min(best)
    }

    /// Parses `auto`, `vnni`, `avx2` or `scalar`.
    pub fn parse(name: &str) -> Option<MatchKernel> {
        Some(match name {
            "auto" => MatchKernel::Auto,
            "vnni" => MatchKernel::Avx512Vnni,
            "avx2" => MatchKernel::Avx2,
            "scalar" => MatchKernel::Scalar,
            _ => return None,
        })
    }

    /// The name [`MatchKernel::parse`] reads.
    pub fn name(self) -> &'static str {
        match self {
            MatchKernel::Auto => "auto",
            MatchKernel::Avx512Vnni => "vnni",
            MatchKernel::Avx2 => "avx2",
            MatchKernel::Scalar => "scalar",
        }
    }
}

/// "No neighbour": what a query gets from an empty train set.
const NONE: NearestTwo = NearestTwo {
    best: u32::MAX,
    d1_sq: u32::MAX,
    d2_sq: u32::MAX,
};

/// A descriptor as extracted by [`super::sift`].
pub type Descriptor = [u8; 128];

/// Options of [`match_descriptors`].
#[derive(Clone, Debug, PartialEq)]
pub struct MatchOptions {
    /// Lowe's ratio: keep a match when `d1 < ratio · d2` (distances, not
    /// squared). `1.0` or more disables the test. Default 0.8.
    pub ratio: f32,
    /// Keep only pairs that are each other's nearest neighbour. Default false.
    pub mutual: bool,
    /// Use the rayon pool (identical result). Default false.
    pub parallel: bool,
}

impl Default for MatchOptions {
    fn default() -> Self {
        Self {
            ratio: 0.8,
            mutual: false,
            parallel: false,
        }
    }
}

impl MatchOptions {
    /// Refuses a ratio that is not a positive number (NaN would drop every
    /// match; 1 or more disables the test and is allowed).
    pub fn check(&self) -> Checked {
        opt::positive("ratio", self.ratio.into())
    }
}

/// A match: indices into the query and train sets, and the squared distance
/// between the quantised descriptors.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Match {
    /// Index into the query descriptors.
    pub query: u32,
    /// Index into the train descriptors.
    pub train: u32,
    /// Squared Euclidean distance between the two u8 descriptors.
    pub distance_sq: u32,
}

/// The nearest and second-nearest train descriptor of a query.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NearestTwo {
    /// Index of the nearest (lowest index among equals); `u32::MAX` if none.
    pub best: u32,
    /// Its squared distance; `u32::MAX` if none.
    pub d1_sq: u32,
    /// Second smallest squared distance (may equal `d1_sq`); `u32::MAX` if
    /// there is only one train descriptor.
    pub d2_sq: u32,
}

/// Matches `query` against `train`.
pub fn match_descriptors(query: &[Descriptor], train: &[Descriptor], options: &MatchOptions) -> Vec<Match> {
    match_descriptors_with(MatchKernel::Auto, query, train, options)
}

/// [`match_descriptors`] with a chosen kernel (benches and tests; the result
/// is the same whatever the kernel).
pub fn match_descriptors_with(
    kernel: MatchKernel,
    query: &[Descriptor],
    train: &[Descriptor],
    options: &MatchOptions,
) -> Vec<Match> {
    let nn = nearest_two_with(kernel, query, train, options.parallel);
    let reverse = options
        .mutual
        .then(|| nearest_two_with(kernel, train, query, options.parallel));
    let ratio2 = (options.ratio as f64) * (options.ratio as f64);
    nn.iter()
        .enumerate()
        .filter(|(_, n)| n.best != u32::MAX)
        .filter(|(_, n)| options.ratio >= 1.0 || (n.d1_sq as f64) < ratio2 * n.d2_sq as f64)
        .filter(|(qi, n)| {
            reverse
                .as_ref()
                .is_none_or(|r| r[n.best as usize].best == *qi as u32)
        })
        .map(|(qi, n)| Match {
            query: qi as u32,
            train: n.best,
            distance_sq: n.d1_sq,
        })
        .collect()
}

/// Options of [`match_guided`].
#[derive(Clone, Debug, PartialEq)]
pub struct GuidedOptions {
    /// Ratio test among the epipolar-consistent candidates. Default 0.8.
    pub ratio: f32,
    /// Maximum Sampson distance, pixels. Default 2.
    pub max_sampson_px: f64,
    /// Mutual check (within the guided candidates). Default false.
    pub mutual: bool,
}

impl Default for GuidedOptions {
    fn default() -> Self {
        Self {
            ratio: 0.8,
            max_sampson_px: 2.0,
            mutual: false,
        }
    }
}

impl GuidedOptions {
    /// Refuses a ratio or a Sampson bound that is not a positive number.
    pub fn check(&self) -> Checked {
        opt::positive("ratio", self.ratio.into())?;
        opt::positive("max_sampson_px", self.max_sampson_px)
    }
}

/// Sampson distance (pixels) of a correspondence under `f` (`x_trainᵀ F x_query = 0`).
pub fn sampson_distance(f: &Matrix3<f64>, q: [f64; 2], t: [f64; 2]) -> f64 {
    let x1 = nalgebra::Vector3::new(q[0], q[1], 1.0);
    let x2 = nalgebra::Vector3::new(t[0], t[1], 1.0);
    let fx1 = f * x1;
    let ftx2 = f.transpose() * x2;
    let e = x2.dot(&fx1);
    let den = fx1.x * fx1.x + fx1.y * fx1.y + ftx2.x * ftx2.x + ftx2.y * ftx2.y;
    if den <= 0.0 {
        f64::INFINITY
    } else {
        (e * e / den).sqrt()
    }
}

/// Guided matching: for every query, the nearest train descriptor among the
/// train keypoints within `max_sampson_px` of the query's epipolar geometry
/// (`f` maps query points to lines in the train image:
/// `x_trainᵀ F x_query = 0`), with the ratio test among those candidates.
pub fn match_guided(
    query: &[Descriptor],
    query_points: &[[f64; 2]],
    train: &[Descriptor],
    train_points: &[[f64; 2]],
    f: &Matrix3<f64>,
    options: &GuidedOptions,
) -> Vec<Match> {
    assert_eq!(query.len(), query_points.len());
    assert_eq!(train.len(), train_points.len());
    let nn = guided_nearest_two(
        query,
        query_points,
        train,
        train_points,
        f,
        options.max_sampson_px,
    );
    let reverse = options.mutual.then(|| {
        guided_nearest_two(
            train,
            train_points,
            query,
            query_points,
            &f.transpose(),
            options.max_sampson_px,
        )
    });
    let ratio2 = (options.ratio as f64).powi(2);
    nn.iter()
        .enumerate()
        .filter(|(_, n)| n.best != u32::MAX)
        .filter(|(_, n)| options.ratio >= 1.0 || (n.d1_sq as f64) < ratio2 * n.d2_sq as f64)
        .filter(|(qi, n)| {
            reverse
                .as_ref()
                .is_none_or(|r| r[n.best as usize].best == *qi as u32)
        })
        .map(|(qi, n)| Match {
            query: qi as u32,
            train: n.best,
            distance_sq: n.d1_sq,
        })
        .collect()
}

fn guided_nearest_two(
    query: &[Descriptor],
    query_points: &[[f64; 2]],
    train: &[Descriptor],
    train_points: &[[f64; 2]],
    f: &Matrix3<f64>,
    max_px: f64,
) -> Vec<NearestTwo> {
    // Train points in structure-of-arrays form for a vectorisable scan.
    let tx: Vec<f64> = train_points.iter().map(|p| p[0]).collect();
    let ty: Vec<f64> = train_points.iter().map(|p| p[1]).collect();
    // Fᵀ x_train (its first two entries) depends on the train point only.
    let ma: Vec<f64> = train_points
        .iter()
        .map(|p| f[(0, 0)] * p[0] + f[(1, 0)] * p[1] + f[(2, 0)])
        .collect();
    let mb: Vec<f64> = train_points
        .iter()
        .map(|p| f[(0, 1)] * p[0] + f[(1, 1)] * p[1] + f[(2, 1)])
        .collect();
    let t2 = max_px * max_px;
    let mut candidates = Vec::new();
    query
        .iter()
        .zip(query_points)
        .map(|(qd, qp)| {
            let l = f * nalgebra::Vector3::new(qp[0], qp[1], 1.0);
            candidates.clear();
            let l2 = l.x * l.x + l.y * l.y;
            for j in 0..tx.len() {
                let e = l.x * tx[j] + l.y * ty[j] + l.z;
                let den = l2 + ma[j] * ma[j] + mb[j] * mb[j];
                if e * e <= t2 * den {
                    candidates.push(j);
                }
            }
            let mut n = NearestTwo {
                best: u32::MAX,
                d1_sq: u32::MAX,
                d2_sq: u32::MAX,
            };
            for &j in &candidates {
                let d = distance_sq(qd, &train[j]);
                push_top2(&mut n, j as u32, d);
            }
            n
        })
        .collect()
}

#[inline]
fn push_top2(n: &mut NearestTwo, j: u32, d: u32) {
    if d < n.d1_sq {
        n.d2_sq = n.d1_sq;
        n.d1_sq = d;
        n.best = j;
    } else if d < n.d2_sq {
        n.d2_sq = d;
    }
}

/// Squared Euclidean distance of two quantised descriptors.
#[inline]
pub fn distance_sq(a: &Descriptor, b: &Descriptor) -> u32 {
    a.iter()
        .zip(b)
        .map(|(&x, &y)| {
            let d = x as i32 - y as i32;
            (d * d) as u32
        })
        .sum()
}

/// The reference: for every query, the two nearest train descriptors by a
/// plain loop.
pub fn nearest_two_naive(query: &[Descriptor], train: &[Descriptor]) -> Vec<NearestTwo> {
    query
        .iter()
        .map(|q| {
            let mut n = NearestTwo {
                best: u32::MAX,
                d1_sq: u32::MAX,
                d2_sq: u32::MAX,
            };
            for (j, t) in train.iter().enumerate() {
                push_top2(&mut n, j as u32, distance_sq(q, t));
            }
            n
        })
        .collect()
}

/// For every query, the two nearest train descriptors (fast, exact).
pub fn nearest_two(query: &[Descriptor], train: &[Descriptor]) -> Vec<NearestTwo> {
    nearest_two_with(MatchKernel::Auto, query, train, false)
}

/// [`nearest_two`] with a chosen kernel, on the rayon pool if `parallel`.
pub fn nearest_two_with(
    kernel: MatchKernel,
    query: &[Descriptor],
    train: &[Descriptor],
    parallel: bool,
) -> Vec<NearestTwo> {
    if query.is_empty() {
        return Vec::new();
    }
    if train.is_empty() {
        return vec![NONE; query.len()];
    }
    #[cfg(target_arch = "x86_64")]
    match kernel.resolve() {
        MatchKernel::Avx512Vnni => return vnni::nearest_two(query, train, parallel),
        MatchKernel::Avx2 => return avx2::nearest_two(query, train, parallel),
        _ => {}
    }
    let _ = kernel;
    if parallel {
        use rayon::prelude::*;
        query
            .par_chunks(64)
            .flat_map_iter(|q| nearest_two_naive(q, train))
            .collect()
    } else {
        nearest_two_naive(query, train)
    }
}

/// The top two of the union of two train sets from the top two of each;
/// ties go to the lowest index, as in the naive loop.
#[cfg(target_arch = "x86_64")]
fn merge_top2(a: NearestTwo, b: NearestTwo) -> NearestTwo {
    let (w, l) = if (b.d1_sq, b.best) < (a.d1_sq, a.best) {
        (b, a)
    } else {
        (a, b)
    };
    NearestTwo {
        best: w.best,
        d1_sq: w.d1_sq,
        d2_sq: w.d2_sq.min(l.d1_sq),
    }
}

/// Combines per-lane top-two states (lane `l` saw train indices in
/// increasing order) into the global top two; ties go to the lowest index.
#[cfg(target_arch = "x86_64")]
fn reduce_lanes(b1: &[i32], b2: &[i32], idx: &[i32], offset: i64) -> NearestTwo {
    let mut w = 0usize;
    for l in 1..b1.len() {
        if b1[l] < b1[w] || (b1[l] == b1[w] && idx[l] < idx[w]) {
            w = l;
        }
    }
    let mut second = b2[w];
    for (l, &b) in b1.iter().enumerate() {
        if l != w {
            second = second.min(b);
        }
    }
    let d = |s: i32| -> u32 {
        if s >= SENTINEL {
            u32::MAX
        } else {
            (s as i64 + offset) as u32
        }
    };
    NearestTwo {
        best: if b1[w] >= SENTINEL {
            u32::MAX
        } else {
            idx[w] as u32
        },
        d1_sq: d(b1[w]),
        d2_sq: d(second),
    }
}

/// Score of padding lanes and "nothing yet"; far above any real score
/// (`‖t‖² − 2 q·t` lies within ±17 M).
#[cfg(target_arch = "x86_64")]
const SENTINEL: i32 = 1 << 30;

#[cfg(target_arch = "x86_64")]
mod vnni {
    //! AVX-512 VNNI kernel.
    use super::{Descriptor, NearestTwo, SENTINEL, reduce_lanes};
    use std::arch::x86_64::*;

    pub fn available() -> bool {
        is_x86_feature_detected!("avx512f")
            && is_x86_feature_detected!("avx512bw")
            && is_x86_feature_detected!("avx512vnni")
    }

    const LANES: usize = 16;
    const NV: usize = 4; // vectors of trains per tile
    const TILE_T: usize = LANES * NV;
    const MR: usize = 6; // queries per tile
    const GROUPS: usize = 32; // 4-byte groups in 128 bytes
    /// Trains per chunk (1 MB of packed descriptors: fits L2).
    const CHUNK: usize = 8192;

    struct Packed {
        /// For each block of 16 trains, 32 groups × 64 bytes.
        data: Vec<i8>,
        /// ‖t‖² per train; padding lanes get `SENTINEL`.
        norms: Vec<i32>,
        n_blocks: usize,
    }

    fn pack(train: &[Descriptor]) -> Packed {
        let n_blocks = train.len().div_ceil(TILE_T) * NV;
        let mut data = vec![0i8; n_blocks * GROUPS * 64];
        let mut norms = vec![SENTINEL; n_blocks * LANES];
        for (j, t) in train.iter().enumerate() {
            let (b, lane) = (j / LANES, j % LANES);
            for g in 0..GROUPS {
                for k in 0..4 {
                    data[(b * GROUPS + g) * 64 + lane * 4 + k] = (t[4 * g + k] as i32 - 128) as i8;
                }
            }
            norms[j] = t.iter().map(|&v| (v as i32) * (v as i32)).sum();
        }
        Packed {
            data,
            norms,
            n_blocks,
        }
    }

    pub fn nearest_two(query: &[Descriptor], train: &[Descriptor], parallel: bool) -> Vec<NearestTwo> {
        let packed = pack(train);
        let run = |qs: &[Descriptor]| -> Vec<NearestTwo> {
            // SAFETY: `available()` was checked by the caller.
            unsafe { nearest_two_chunked(qs, &packed) }
        };
        if parallel {
            use rayon::prelude::*;
            query.par_chunks(MR * 64).flat_map_iter(run).collect()
        } else {
            run(query)
        }
    }

    #[target_feature(enable = "avx512f,avx512bw,avx512vnni")]
    unsafe fn nearest_two_chunked(query: &[Descriptor], p: &Packed) -> Vec<NearestTwo> {
        let nq = query.len();
        let nq_pad = nq.div_ceil(MR) * MR;
        // Per-query lane states: best, second, index of best.
        let mut b1 = vec![SENTINEL; nq_pad * LANES];
        let mut b2 = vec![SENTINEL; nq_pad * LANES];
        let mut ix = vec![0i32; nq_pad * LANES];
        let mut qbuf = vec![0u8; nq_pad * 128];
        for (i, q) in query.iter().enumerate() {
            qbuf[i * 128..(i + 1) * 128].copy_from_slice(q);
        }
        let tiles_total = p.n_blocks / NV;
        let chunk_tiles = CHUNK / TILE_T;
        let mut t0 = 0;
        while t0 < tiles_total {
            let t1 = (t0 + chunk_tiles).min(tiles_total);
            for qt in (0..nq_pad).step_by(MR) {
                unsafe {
                    tile_row(
                        &qbuf[qt * 128..(qt + MR) * 128],
                        p,
                        t0,
                        t1,
                        &mut b1[qt * LANES..],
                        &mut b2[qt * LANES..],
                        &mut ix[qt * LANES..],
                    )
                };
            }
            t0 = t1;
        }
        (0..nq)
            .map(|i| {
                let q = &query[i];
                let n2: i64 = q.iter().map(|&v| (v as i64) * (v as i64)).sum();
                let s: i64 = q.iter().map(|&v| v as i64).sum();
                let r = i * LANES..(i + 1) * LANES;
                reduce_lanes(&b1[r.clone()], &b2[r.clone()], &ix[r], n2 - 256 * s)
            })
            .collect()
    }

    /// One row of `MR` queries against train tiles `t0..t1`.
    // `m` and `v` are the register tile's row and column: `acc[m][v]`, the
    // query at `m·32`, the norms at `(t·NV + v)·LANES`. Kept as index loops
    // (this kernel needs AVX-512 VNNI to be tested, which CI's machine lacks).
    #[allow(clippy::needless_range_loop)]
    #[target_feature(enable = "avx512f,avx512bw,avx512vnni")]
    unsafe fn tile_row(
        q: &[u8],
        p: &Packed,
        t0: usize,
        t1: usize,
        b1: &mut [i32],
        b2: &mut [i32],
        ix: &mut [i32],
    ) {
        unsafe {
            let mut s1 = [_mm512_setzero_si512(); MR];
            let mut s2 = [_mm512_setzero_si512(); MR];
            let mut si = [_mm512_setzero_si512(); MR];
            for m in 0..MR {
                s1[m] = _mm512_loadu_si512(b1.as_ptr().add(m * LANES) as *const _);
                s2[m] = _mm512_loadu_si512(b2.as_ptr().add(m * LANES) as *const _);
                si[m] = _mm512_loadu_si512(ix.as_ptr().add(m * LANES) as *const _);
            }
            let lane_ids = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
            let qp = q.as_ptr() as *const i32;
            for t in t0..t1 {
                let mut acc = [[_mm512_setzero_si512(); NV]; MR];
                let base = p.data.as_ptr().add(t * NV * GROUPS * 64);
                for g in 0..GROUPS {
                    let mut b = [_mm512_setzero_si512(); NV];
                    for (v, bv) in b.iter_mut().enumerate() {
                        *bv = _mm512_loadu_si512(base.add((v * GROUPS + g) * 64) as *const _);
                    }
                    for m in 0..MR {
                        let a = _mm512_set1_epi32(std::ptr::read_unaligned(qp.add(m * 32 + g)));
                        for v in 0..NV {
                            acc[m][v] = _mm512_dpbusd_epi32(acc[m][v], a, b[v]);
                        }
                    }
                }
                for v in 0..NV {
                    let j0 = ((t * NV + v) * LANES) as i32;
                    let norms = _mm512_loadu_si512(p.norms.as_ptr().add((t * NV + v) * LANES) as *const _);
                    let jv = _mm512_add_epi32(lane_ids, _mm512_set1_epi32(j0));
                    for m in 0..MR {
                        let sc = _mm512_sub_epi32(norms, _mm512_slli_epi32::<1>(acc[m][v]));
                        let lt = _mm512_cmplt_epi32_mask(sc, s1[m]);
                        s2[m] = _mm512_min_epi32(s2[m], _mm512_max_epi32(s1[m], sc));
                        s1[m] = _mm512_min_epi32(s1[m], sc);
                        si[m] = _mm512_mask_blend_epi32(lt, si[m], jv);
                    }
                }
            }
            for m in 0..MR {
                _mm512_storeu_si512(b1.as_mut_ptr().add(m * LANES) as *mut _, s1[m]);
                _mm512_storeu_si512(b2.as_mut_ptr().add(m * LANES) as *mut _, s2[m]);
                _mm512_storeu_si512(ix.as_mut_ptr().add(m * LANES) as *mut _, si[m]);
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    //! AVX2 kernels, all exact.
    //!
    //! `vpmaddubsw` multiplies unsigned by signed bytes and adds adjacent
    //! products into i16, saturating. With the signed side stored as
    //! `s − 128`, a pair sum `u₀(s₀ − 128) + u₁(s₁ − 128)` stays within i16
    //! whenever `u₀ + u₁ ≤ 255` (|sum| ≤ 255·128 = 32640), whatever `s`. The
    //! kernels pair each orientation bin of a SIFT cell with the opposite
    //! one ([`ORDER`]): those are seldom both large, so almost every
    //! descriptor is *pair-safe* (every such pair sums to at most 255: 99 %
    //! on sceaux, where 65 % of descriptors hold a value above 127).
    //!
    //! - `QUERY_U8`: a pair-safe query (u8) against every train (`t − 128`):
    //!   `q·t = q·(t − 128) + 128 Σq`.
    //! - `TRAIN_U8`: the other queries (`q − 128`) against pair-safe trains
    //!   (u8): `q·t = t·(q − 128) + 128 Σt`, folded into the stored norm.
    //! - `WORDS`: `vpmaddwd` on u16 for pairs of which neither is pair-safe.
    //!
    //! Bytes cost three instructions per 32 products (`vpmaddubsw`,
    //! `vpmaddwd` by ones, `vpaddd`), words two per 16. The three share one
    //! layout: trains in blocks of 8 lanes, each step a 32-byte vector with 4
    //! bytes or 2 words of every lane; a register tile of `MR` queries × `NV`
    //! vectors; trains in chunks of [`CHUNK_BYTES`] (L2) against every query,
    //! the lanes' top two kept in memory between chunks. A query's top twos
    //! over disjoint train sets merge ([`merge_top2`]).
    use super::{Descriptor, NONE, NearestTwo, SENTINEL, merge_top2, reduce_lanes};
    use std::arch::x86_64::*;

    const LANES: usize = 8;
    /// Packed train bytes per chunk (fits L2 with the queries streaming by).
    const CHUNK_BYTES: usize = 256 << 10;
    /// Register tiles (accumulators: `MR·NV` of the 16 ymm registers).
    const BYTES_MR: usize = 6;
    const BYTES_NV: usize = 2;
    const WORDS_MR: usize = 4;
    const WORDS_NV: usize = 3;

    /// Kernels (const generic `MODE`).
    const QUERY_U8: u8 = 0;
    const TRAIN_U8: u8 = 1;
    const WORDS: u8 = 2;

    /// The order in which the kernels read a descriptor's dimensions:
    /// `vpmaddubsw` adds bytes 0 + 1 and 2 + 3 of each 4-byte group, which
    /// hold orientation bins `o` and `o + 4` of one cell (SIFT's layout:
    /// `cell · 8 + bin`).
    const ORDER: [usize; 128] = {
        let mut order = [0usize; 128];
        let mut i = 0;
        while i < 32 {
            let (cell, o) = (i / 2, (i % 2) * 2);
            let base = cell * 8 + o;
            order[4 * i] = base;
            order[4 * i + 1] = base + 4;
            order[4 * i + 2] = base + 1;
            order[4 * i + 3] = base + 5;
            i += 1;
        }
        order
    };

    /// Every pair the byte kernels add sums to at most 255: exact as the
    /// unsigned side against any signed one.
    pub(super) fn is_pair_safe(d: &Descriptor) -> bool {
        ORDER
            .chunks_exact(2)
            .all(|p| d[p[0]] as u32 + d[p[1]] as u32 <= 255)
    }

    const fn steps(mode: u8) -> usize {
        if mode == WORDS { 64 } else { 32 }
    }

    /// Writes a descriptor as a kernel reads it, in [`ORDER`], value `k` at
    /// `at(k)`: as u8 (`shift` 0) or as `v − 128` (`shift` 128); the words
    /// kernel's u16 are the low bytes of a zeroed buffer.
    fn write_lanes(d: &Descriptor, shift: u8, out: &mut [u8], at: impl Fn(usize) -> usize) {
        for (k, &dim) in ORDER.iter().enumerate() {
            out[at(k)] = d[dim].wrapping_sub(shift);
        }
    }

    /// Trains packed for one kernel; `ids` are the trains' indices in the
    /// caller's set (increasing, so that each lane sees them in order).
    struct Packed {
        data: Vec<u8>,
        /// The stored norm per slot; padding slots get `SENTINEL`.
        norms: Vec<i32>,
        ids: Vec<i32>,
        n_blocks: usize,
    }

    fn pack<const MODE: u8>(train: &[Descriptor], ids: &[u32], nv: usize) -> Packed {
        let steps = steps(MODE);
        let per = 128 / steps;
        let n_blocks = ids.len().div_ceil(LANES * nv) * nv;
        let mut data = vec![0u8; n_blocks * steps * 32];
        let mut norms = vec![SENTINEL; n_blocks * LANES];
        let mut slot_ids = vec![i32::MAX; n_blocks * LANES];
        let shift = if MODE == QUERY_U8 { 128 } else { 0 };
        for (j, &id) in ids.iter().enumerate() {
            let t = &train[id as usize];
            let (b, lane) = (j / LANES, j % LANES);
            // Bytes: 4 per lane and step; words: 2 little-endian u16.
            write_lanes(t, shift, &mut data, |k| {
                (b * steps + k / per) * 32 + lane * 4 + (k % per) * (4 / per)
            });
            let n2: i32 = t.iter().map(|&v| (v as i32) * (v as i32)).sum();
            let sum: i32 = t.iter().map(|&v| v as i32).sum();
            norms[j] = if MODE == TRAIN_U8 { n2 - 256 * sum } else { n2 };
            slot_ids[j] = id as i32;
        }
        Packed {
            data,
            norms,
            ids: slot_ids,
            n_blocks,
        }
    }

    /// For every query, the two nearest trains of `train` (AVX2 checked by the
    /// caller).
    pub fn nearest_two(query: &[Descriptor], train: &[Descriptor], parallel: bool) -> Vec<NearestTwo> {
        let (safe_q, other_q): (Vec<u32>, Vec<u32>) =
            (0..query.len() as u32).partition(|&i| is_pair_safe(&query[i as usize]));
        let mut out = vec![NONE; query.len()];
        let mut scatter = |ids: &[u32], found: Vec<NearestTwo>| {
            for (&i, n) in ids.iter().zip(found) {
                out[i as usize] = n;
            }
        };
        if !safe_q.is_empty() {
            let all: Vec<u32> = (0..train.len() as u32).collect();
            let p = pack::<QUERY_U8>(train, &all, BYTES_NV);
            scatter(
                &safe_q,
                run::<BYTES_MR, BYTES_NV, QUERY_U8>(query, &safe_q, &p, parallel),
            );
        }
        if !other_q.is_empty() {
            let (safe_t, other_t): (Vec<u32>, Vec<u32>) =
                (0..train.len() as u32).partition(|&j| is_pair_safe(&train[j as usize]));
            let mut found = vec![NONE; other_q.len()];
            if !safe_t.is_empty() {
                let p = pack::<TRAIN_U8>(train, &safe_t, BYTES_NV);
                found = run::<BYTES_MR, BYTES_NV, TRAIN_U8>(query, &other_q, &p, parallel);
            }
            if !other_t.is_empty() {
                let p = pack::<WORDS>(train, &other_t, WORDS_NV);
                let rest = run::<WORDS_MR, WORDS_NV, WORDS>(query, &other_q, &p, parallel);
                for (n, r) in found.iter_mut().zip(rest) {
                    *n = merge_top2(*n, r);
                }
            }
            scatter(&other_q, found);
        }
        out
    }

    /// The queries `ids` of `query` against `p`.
    fn run<const MR: usize, const NV: usize, const MODE: u8>(
        query: &[Descriptor],
        ids: &[u32],
        p: &Packed,
        parallel: bool,
    ) -> Vec<NearestTwo> {
        // SAFETY: the caller checked AVX2.
        let one = |ids: &[u32]| unsafe { nearest_two_chunked::<MR, NV, MODE>(query, ids, p) };
        if parallel {
            use rayon::prelude::*;
            ids.par_chunks(MR * 64).flat_map_iter(one).collect()
        } else {
            one(ids)
        }
    }

    #[target_feature(enable = "avx2")]
    unsafe fn nearest_two_chunked<const MR: usize, const NV: usize, const MODE: u8>(
        query: &[Descriptor],
        ids: &[u32],
        p: &Packed,
    ) -> Vec<NearestTwo> {
        let steps = steps(MODE);
        let stride = steps * 4;
        let nq = ids.len();
        let nq_pad = nq.div_ceil(MR) * MR;
        let mut b1 = vec![SENTINEL; nq_pad * LANES];
        let mut b2 = vec![SENTINEL; nq_pad * LANES];
        let mut ix = vec![0i32; nq_pad * LANES];
        // Queries as the kernel broadcasts them.
        let mut qbuf = vec![0u8; nq_pad * stride];
        let shift = if MODE == TRAIN_U8 { 128 } else { 0 };
        for (i, &id) in ids.iter().enumerate() {
            write_lanes(&query[id as usize], shift, &mut qbuf, |k| {
                i * stride + k * (stride / 128)
            });
        }
        let tiles_total = p.n_blocks / NV;
        let chunk_tiles = (CHUNK_BYTES / (NV * steps * 32)).max(1);
        let mut t0 = 0;
        while t0 < tiles_total {
            let t1 = (t0 + chunk_tiles).min(tiles_total);
            for qt in (0..nq_pad).step_by(MR) {
                let lanes = qt * LANES..(qt + MR) * LANES;
                unsafe {
                    tile_row::<MR, NV, MODE>(
                        &qbuf[qt * stride..(qt + MR) * stride],
                        p,
                        t0,
                        t1,
                        &mut b1[lanes.clone()],
                        &mut b2[lanes.clone()],
                        &mut ix[lanes],
                    )
                };
            }
            t0 = t1;
        }
        ids.iter()
            .enumerate()
            .map(|(i, &id)| {
                let q = &query[id as usize];
                let n2: i64 = q.iter().map(|&v| (v as i64) * (v as i64)).sum();
                // QUERY_U8 scored `‖t‖² − 2 q·(t − 128)`: less 256 Σq.
                let shift: i64 = if MODE == QUERY_U8 {
                    256 * q.iter().map(|&v| v as i64).sum::<i64>()
                } else {
                    0
                };
                let r = i * LANES..(i + 1) * LANES;
                reduce_lanes(&b1[r.clone()], &b2[r.clone()], &ix[r], n2 - shift)
            })
            .collect()
    }

    /// One row of `MR` queries against train tiles `t0..t1`.
    #[target_feature(enable = "avx2")]
    unsafe fn tile_row<const MR: usize, const NV: usize, const MODE: u8>(
        q: &[u8],
        p: &Packed,
        t0: usize,
        t1: usize,
        b1: &mut [i32],
        b2: &mut [i32],
        ix: &mut [i32],
    ) {
        let steps = steps(MODE);
        let stride = steps * 4;
        assert!(q.len() >= MR * stride && b1.len() >= MR * LANES && b2.len() >= MR * LANES);
        assert!(ix.len() >= MR * LANES && t1 * NV <= p.n_blocks);
        // SAFETY: the bounds were checked above; AVX2 by the caller.
        unsafe {
            let mut s1 = [_mm256_setzero_si256(); MR];
            let mut s2 = [_mm256_setzero_si256(); MR];
            let mut si = [_mm256_setzero_si256(); MR];
            for m in 0..MR {
                s1[m] = _mm256_loadu_si256(b1.as_ptr().add(m * LANES) as *const _);
                s2[m] = _mm256_loadu_si256(b2.as_ptr().add(m * LANES) as *const _);
                si[m] = _mm256_loadu_si256(ix.as_ptr().add(m * LANES) as *const _);
            }
            let ones = _mm256_set1_epi16(1);
            let qp = q.as_ptr();
            for t in t0..t1 {
                let mut acc = [[_mm256_setzero_si256(); NV]; MR];
                let base = p.data.as_ptr().add(t * NV * steps * 32);
                for g in 0..steps {
                    let mut b = [_mm256_setzero_si256(); NV];
                    for (v, bv) in b.iter_mut().enumerate() {
                        *bv = _mm256_loadu_si256(base.add((v * steps + g) * 32) as *const _);
                    }
                    for (m, acc_m) in acc.iter_mut().enumerate() {
                        let a = _mm256_set1_epi32(std::ptr::read_unaligned(
                            qp.add(m * stride + 4 * g) as *const i32
                        ));
                        for (acc_mv, &bv) in acc_m.iter_mut().zip(&b) {
                            let prod = match MODE {
                                QUERY_U8 => _mm256_madd_epi16(_mm256_maddubs_epi16(a, bv), ones),
                                TRAIN_U8 => _mm256_madd_epi16(_mm256_maddubs_epi16(bv, a), ones),
                                _ => _mm256_madd_epi16(a, bv),
                            };
                            *acc_mv = _mm256_add_epi32(*acc_mv, prod);
                        }
                    }
                }
                // Scores `norm − 2 acc`. Once the lanes hold a few trains,
                // most tiles beat no lane's second best: then nothing changes
                // (s1 ≤ s2 ≤ score), so the update is skipped.
                let mut sc = [[_mm256_setzero_si256(); NV]; MR];
                let mut beats = _mm256_setzero_si256();
                for v in 0..NV {
                    let norms = _mm256_loadu_si256(p.norms.as_ptr().add((t * NV + v) * LANES) as *const _);
                    for m in 0..MR {
                        sc[m][v] = _mm256_sub_epi32(norms, _mm256_slli_epi32::<1>(acc[m][v]));
                        beats = _mm256_or_si256(beats, _mm256_cmpgt_epi32(s2[m], sc[m][v]));
                    }
                }
                if _mm256_testz_si256(beats, beats) != 0 {
                    continue;
                }
                for v in 0..NV {
                    let jv = _mm256_loadu_si256(p.ids.as_ptr().add((t * NV + v) * LANES) as *const _);
                    for m in 0..MR {
                        let sc = sc[m][v];
                        let lt = _mm256_cmpgt_epi32(s1[m], sc);
                        s2[m] = _mm256_min_epi32(s2[m], _mm256_max_epi32(s1[m], sc));
                        s1[m] = _mm256_min_epi32(s1[m], sc);
                        si[m] = _mm256_blendv_epi8(si[m], jv, lt);
                    }
                }
            }
            for m in 0..MR {
                _mm256_storeu_si256(b1.as_mut_ptr().add(m * LANES) as *mut _, s1[m]);
                _mm256_storeu_si256(b2.as_mut_ptr().add(m * LANES) as *mut _, s2[m]);
                _mm256_storeu_si256(ix.as_mut_ptr().add(m * LANES) as *mut _, si[m]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Every kernel (those this CPU lacks fall back, so the list is safe).
    const KERNELS: [MatchKernel; 4] = [
        MatchKernel::Scalar,
        MatchKernel::Avx2,
        MatchKernel::Avx512Vnni,
        MatchKernel::Auto,
    ];

    /// Descriptors whose every value is at most `max` (all pair-safe for the
    /// AVX2 byte kernels when `max ≤ 127`, few when 255), drawn like SIFT's.
    fn bounded_descriptors(n: usize, max: u8, seed: u64) -> Vec<Descriptor> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|_| {
                let mut d = [0u8; 128];
                for v in d.iter_mut() {
                    *v = match rng.random_range(0..10) {
                        0 => max,
                        1..=3 => rng.random_range(0..=max),
                        _ => rng.random_range(0..=max.min(40)),
                    };
                }
                d
            })
            .collect()
    }

    fn random_descriptors(n: usize, seed: u64) -> Vec<Descriptor> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|_| {
                let mut d = [0u8; 128];
                // SIFT-like: mostly small values, some large, some 255.
                for v in d.iter_mut() {
                    *v = match rng.random_range(0..10) {
                        0 => 255,
                        1..=3 => rng.random_range(0..=255),
                        _ => rng.random_range(0..40),
                    };
                }
                d
            })
            .collect()
    }

    #[test]
    fn fast_matcher_equals_naive() {
        // Sizes that are not multiples of the tiles; duplicates for ties.
        let mut q = random_descriptors(203, 1);
        let mut t = random_descriptors(517, 2);
        t[100] = t[7];
        q[5] = t[7];
        t[300] = q[9];
        t[301] = q[9];
        let naive = nearest_two_naive(&q, &t);
        for k in KERNELS {
            assert_eq!(nearest_two_with(k, &q, &t, false), naive, "{k:?}");
            assert_eq!(nearest_two_with(k, &q, &t, true), naive, "{k:?} parallel");
        }
        assert_eq!(naive[5].best, 7);
        assert_eq!(naive[5].d1_sq, 0);
        assert_eq!(naive[5].d2_sq, 0);
        assert_eq!(naive[9].best, 300);
    }

    #[test]
    fn fast_matcher_equals_naive_across_chunks() {
        // More trains than one chunk of the kernels (8192).
        let q = random_descriptors(13, 3);
        let t = random_descriptors(9000, 4);
        let naive = nearest_two_naive(&q, &t);
        for k in KERNELS {
            assert_eq!(nearest_two_with(k, &q, &t, false), naive, "{k:?}");
        }
    }

    #[test]
    fn extreme_values_are_exact() {
        let q = vec![[255u8; 128], [0u8; 128]];
        let t = vec![[0u8; 128], [255u8; 128], [128u8; 128]];
        for k in KERNELS {
            let r = nearest_two_with(k, &q, &t, false);
            assert_eq!(
                r[0],
                NearestTwo {
                    best: 1,
                    d1_sq: 0,
                    d2_sq: 127 * 127 * 128
                }
            );
            assert_eq!(
                r[1],
                NearestTwo {
                    best: 0,
                    d1_sq: 0,
                    d2_sq: 128 * 128 * 128
                }
            );
        }
        let one = nearest_two(&q, &t[..1]);
        assert_eq!(one[0].d2_sq, u32::MAX);
        assert!(nearest_two(&q, &[]).iter().all(|n| n.best == u32::MAX));
    }

    #[test]
    fn ratio_and_mutual() {
        let q = random_descriptors(100, 5);
        let t = random_descriptors(120, 6);
        let naive = nearest_two_naive(&q, &t);
        let m = match_descriptors(&q, &t, &MatchOptions::default());
        let expected: Vec<u32> = (0..100u32)
            .filter(|&i| {
                let n = naive[i as usize];
                (n.d1_sq as f64).sqrt() < 0.8 * (n.d2_sq as f64).sqrt()
            })
            .collect();
        assert_eq!(m.iter().map(|m| m.query).collect::<Vec<_>>(), expected);
        let mutual = match_descriptors(
            &q,
            &t,
            &MatchOptions {
                ratio: 1.0,
                mutual: true,
                parallel: false,
            },
        );
        let back = nearest_two_naive(&t, &q);
        for mm in &mutual {
            assert_eq!(back[mm.train as usize].best, mm.query);
        }
        let n_mutual = (0..100)
            .filter(|&i| back[naive[i].best as usize].best == i as u32)
            .count();
        assert_eq!(mutual.len(), n_mutual);
    }

    #[test]
    fn kernels_resolve_to_what_the_cpu_has() {
        assert_eq!(MatchKernel::Scalar.resolve(), MatchKernel::Scalar);
        assert_ne!(MatchKernel::Auto.resolve(), MatchKernel::Auto);
        assert!(MatchKernel::Avx2.resolve() <= MatchKernel::Avx2);
        assert_eq!(MatchKernel::Auto.resolve(), MatchKernel::Avx512Vnni.resolve());
        for k in KERNELS {
            assert_eq!(MatchKernel::parse(k.name()), Some(k));
        }
        assert_eq!(MatchKernel::parse("sse"), None);
    }

    /// Whether the AVX2 byte kernels take `d` as their unsigned side.
    fn pair_safe(d: &Descriptor) -> bool {
        #[cfg(target_arch = "x86_64")]
        return avx2::is_pair_safe(d);
        #[cfg(not(target_arch = "x86_64"))]
        true
    }

    #[test]
    fn pair_safe_and_unsafe_descriptors_mixed_equal_naive() {
        // The AVX2 kernel splits both sets: pair-safe queries take bytes
        // against every train; the others take bytes against pair-safe
        // trains and words against the rest. Every mix, sizes off the tiles,
        // indices interleaved.
        let safe_q = bounded_descriptors(151, 127, 11);
        let unsafe_q = bounded_descriptors(37, 255, 12);
        let safe_t = bounded_descriptors(413, 127, 13);
        let unsafe_t = bounded_descriptors(59, 255, 14);
        assert!(safe_q.iter().chain(&safe_t).all(pair_safe));
        #[cfg(target_arch = "x86_64")]
        assert!(unsafe_q.iter().chain(&unsafe_t).filter(|d| !pair_safe(d)).count() > 80);
        let mut q: Vec<Descriptor> = safe_q.iter().chain(&unsafe_q).copied().collect();
        let mut t: Vec<Descriptor> = safe_t.iter().chain(&unsafe_t).copied().collect();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(15);
        for i in (1..q.len()).rev() {
            q.swap(i, rng.random_range(0..=i));
        }
        for i in (1..t.len()).rev() {
            t.swap(i, rng.random_range(0..=i));
        }
        // Some queries near a train, so that the ratio test and the mutual
        // check keep matches; a few of them lifted past 127.
        for i in 0..40 {
            let mut d = t[7 * i];
            d[i] = d[i].saturating_add(if i % 4 == 0 { 150 } else { 3 });
            q[3 * i] = d;
        }
        for (qs, ts, what) in [
            (&q, &t, "mixed × mixed"),
            (&safe_q, &t, "safe × mixed"),
            (&unsafe_q, &t, "unsafe × mixed"),
            (&q, &safe_t, "mixed × safe"),
            (&q, &unsafe_t, "mixed × unsafe"),
            (&unsafe_q, &unsafe_t, "unsafe × unsafe"),
        ] {
            let naive = nearest_two_naive(qs, ts);
            for k in KERNELS {
                assert_eq!(nearest_two_with(k, qs, ts, false), naive, "{what} {k:?}");
                assert_eq!(nearest_two_with(k, qs, ts, true), naive, "{what} {k:?} parallel");
            }
        }
        let options = MatchOptions {
            ratio: 0.9,
            mutual: true,
            parallel: false,
        };
        let reference = match_descriptors_with(MatchKernel::Scalar, &q, &t, &options);
        assert!(!reference.is_empty());
        for k in KERNELS {
            assert_eq!(match_descriptors_with(k, &q, &t, &options), reference, "{k:?}");
        }
    }

    #[test]
    fn byte_kernel_bounds_are_exact() {
        // Opposite orientation bins (o, o + 4 of a cell) are the pairs the
        // byte kernels add: sums of exactly 255 are the largest they take as
        // the unsigned side (255 · −128 = −32640 against a zero train), 256
        // the smallest they leave to the others.
        let with = |lo: u8, hi: u8| {
            let mut d = [0u8; 128];
            for (k, v) in d.iter_mut().enumerate() {
                *v = if k % 8 < 4 { lo } else { hi };
            }
            d
        };
        let mut q = vec![
            with(255, 0),
            with(128, 127),
            with(0, 255),
            with(128, 128),
            [0; 128],
            [255; 128],
        ];
        let mut t = q.clone();
        t.push(with(1, 254));
        for i in 0..128 {
            // One unsafe pair anywhere, the rest at the bound.
            let mut d = with(200, 55);
            d[i] = 255;
            q.push(d);
            d[(i + 64) % 128] = 0;
            t.push(d);
        }
        assert!(pair_safe(&with(255, 0)) && pair_safe(&with(128, 127)));
        #[cfg(target_arch = "x86_64")]
        assert!(!pair_safe(&with(128, 128)) && !pair_safe(&q[10]));
        for k in KERNELS {
            assert_eq!(
                nearest_two_with(k, &q, &t, false),
                nearest_two_naive(&q, &t),
                "{k:?}"
            );
            assert_eq!(
                nearest_two_with(k, &t, &q, false),
                nearest_two_naive(&t, &q),
                "{k:?}"
            );
        }
    }

    #[test]
    fn ties_across_kernels_go_to_the_lowest_index() {
        // Two trains at the same distance from a query, one pair-safe and one
        // not, so that different kernels score them; whichever has the lower
        // index must win, and d2 equals d1. Query `zero` (safe) and `x`
        // (unsafe: bins 0 and 4 of cell 0 at 200).
        let put = |pairs: &[(usize, u8)]| {
            let mut d = [0u8; 128];
            for &(k, v) in pairs {
                d[k] = v;
            }
            d
        };
        let zero = [0u8; 128];
        let x = put(&[(0, 200), (4, 200)]);
        let cases = [
            // 33 800 from zero: 130 in bins 0 and 4 (unsafe) or 0 and 1 (safe).
            (
                zero,
                put(&[(0, 130), (4, 130)]),
                put(&[(0, 130), (1, 130)]),
                33_800,
            ),
            // 21 025 from x: bin 4 down to 55 (safe) or bin 2 up to 145 (unsafe).
            (
                x,
                put(&[(0, 200), (4, 200), (2, 145)]),
                put(&[(0, 200), (4, 55)]),
                21_025,
            ),
        ];
        for (query, unsafe_t, safe_t, d) in cases {
            #[cfg(target_arch = "x86_64")]
            assert!(!pair_safe(&unsafe_t) && pair_safe(&safe_t));
            let far = [90u8; 128];
            for order in [
                [unsafe_t, safe_t, far],
                [safe_t, unsafe_t, far],
                [far, safe_t, unsafe_t],
            ] {
                let mut t: Vec<Descriptor> = order.to_vec();
                // More equidistant copies, past tile and chunk boundaries.
                for i in 0..700 {
                    t.push(if i % 3 == 0 { unsafe_t } else { safe_t });
                }
                let q = vec![query, [3u8; 128], query];
                let naive = nearest_two_naive(&q, &t);
                assert_eq!((naive[0].d1_sq, naive[0].d2_sq), (d, d));
                for k in KERNELS {
                    assert_eq!(nearest_two_with(k, &q, &t, false), naive, "{k:?}");
                    assert_eq!(nearest_two_with(k, &q, &t, true), naive, "{k:?} parallel");
                }
            }
        }
    }

    #[test]
    fn random_sets_of_every_shape_equal_naive() {
        // Sizes from 1 upwards around the tiles (6 × 16, 4 × 24, 6 × 64), with
        // the value bound drawn per set: all pair-safe, few, or a mix.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
        for case in 0..40u64 {
            let nq = rng.random_range(1..140);
            let nt = rng.random_range(1..300);
            let max_q = [127u8, 128, 255, 60][case as usize % 4];
            let max_t = [127u8, 255, 127, 200][(case as usize / 4) % 4];
            let q = bounded_descriptors(nq, max_q, 100 + case);
            let mut t = bounded_descriptors(nt, max_t, 200 + case);
            if nt > 3 {
                // Duplicates: exact ties between trains.
                t[nt - 1] = t[1];
                t[nt / 2] = t[1];
            }
            let naive = nearest_two_naive(&q, &t);
            for k in KERNELS {
                assert_eq!(nearest_two_with(k, &q, &t, false), naive, "case {case} {k:?}");
            }
        }
    }

    #[test]
    fn guided_matching_respects_the_epipolar_constraint() {
        // A pure horizontal translation: epipolar lines are rows (F = [e]×, e = (1,0,0)).
        let f = Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0);
        let t = random_descriptors(50, 8);
        let t_pts: Vec<[f64; 2]> = (0..50).map(|i| [10.0 * i as f64, 3.0 * i as f64]).collect();
        // Query i copies train i, at the same row; query 0 sits on row 1000, where no train is.
        let q: Vec<Descriptor> = t.clone();
        let mut q_pts: Vec<[f64; 2]> = (0..50).map(|i| [7.0 + i as f64, 3.0 * i as f64 + 0.5]).collect();
        q_pts[0] = [0.0, 1000.0];
        let m = match_guided(&q, &q_pts, &t, &t_pts, &f, &GuidedOptions::default());
        // Query 0's twin is on row 0, out of reach; every other query matches its twin.
        assert!(m.iter().all(|m| m.query == m.train));
        assert!(!m.iter().any(|m| m.query == 0));
        assert_eq!(m.len(), 49);
        assert!(sampson_distance(&f, [0.0, 1.0], [5.0, 1.0]) < 1e-12);
        assert!((sampson_distance(&f, [0.0, 0.0], [5.0, 2.0]) - 2.0f64.sqrt()).abs() < 1e-9);
    }
}
