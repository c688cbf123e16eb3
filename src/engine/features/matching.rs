//! Exact nearest-neighbour matching of quantised (u8) SIFT descriptors.
//!
//! Squared Euclidean distances are computed as a matrix product,
//! `‖q − t‖² = ‖q‖² + ‖t‖² − 2 q·t`, in exact integer arithmetic, so the
//! fast paths return exactly what the naive loop ([`nearest_two_naive`])
//! does, ties included (the lowest train index wins).
//!
//! - AVX-512 VNNI: `vpdpbusd` multiplies unsigned by signed bytes, so train
//!   bytes are stored as `t − 128` and `q·t = q·(t − 128) + 128 Σq`; a
//!   6-query × 64-train register tile, top-two kept per lane.
//! - AVX2: `vpmaddwd` on 16-bit lanes (exact; `vpmaddubsw` would saturate).
//! - Scalar fallback.
//!
//! On top: Lowe's ratio test, the mutual (cross) check, and guided matching
//! restricted to pairs within a Sampson distance of a fundamental matrix.

use nalgebra::Matrix3;

use super::simd::{self, Level};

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

/// A match: indices into the query and train sets, and the squared distance
/// between the quantised descriptors.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Match {
    pub query: u32,
    pub train: u32,
    pub distance_sq: u32,
}

/// The nearest and second-nearest train descriptor of a query.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NearestTwo {
    /// Index of the nearest (lowest index among equals); `u32::MAX` if none.
    pub best: u32,
    pub d1_sq: u32,
    /// Second smallest squared distance (may equal `d1_sq`); `u32::MAX` if
    /// there is only one train descriptor.
    pub d2_sq: u32,
}

/// Matches `query` against `train`.
pub fn match_descriptors(query: &[Descriptor], train: &[Descriptor], options: &MatchOptions) -> Vec<Match> {
    match_descriptors_at(simd::level(), query, train, options)
}

pub(crate) fn match_descriptors_at(
    lvl: Level,
    query: &[Descriptor],
    train: &[Descriptor],
    options: &MatchOptions,
) -> Vec<Match> {
    let nn = nearest_two_at(lvl, query, train, options.parallel);
    let reverse = options
        .mutual
        .then(|| nearest_two_at(lvl, train, query, options.parallel));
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
    nearest_two_at(simd::level(), query, train, false)
}

pub(crate) fn nearest_two_at(
    lvl: Level,
    query: &[Descriptor],
    train: &[Descriptor],
    parallel: bool,
) -> Vec<NearestTwo> {
    if query.is_empty() {
        return Vec::new();
    }
    if train.is_empty() {
        return vec![
            NearestTwo {
                best: u32::MAX,
                d1_sq: u32::MAX,
                d2_sq: u32::MAX,
            };
            query.len()
        ];
    }
    #[cfg(target_arch = "x86_64")]
    {
        if lvl >= Level::Avx512 && vnni::available() {
            return vnni::nearest_two(query, train, parallel);
        }
        if lvl >= Level::Avx2 {
            return avx2::nearest_two(query, train, parallel);
        }
    }
    let _ = lvl;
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
    for l in 0..b1.len() {
        if l != w {
            second = second.min(b1[l]);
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
    //! AVX2 kernel: 16-bit products with `vpmaddwd`, exact.
    use super::{Descriptor, NearestTwo, SENTINEL, reduce_lanes};
    use std::arch::x86_64::*;

    const LANES: usize = 8;
    const NV: usize = 2;
    const TILE_T: usize = LANES * NV;
    const MR: usize = 4;
    const PAIRS: usize = 64;
    const CHUNK: usize = 4096;

    struct Packed {
        data: Vec<i16>,
        norms: Vec<i32>,
        n_blocks: usize,
    }

    fn pack(train: &[Descriptor]) -> Packed {
        let n_blocks = train.len().div_ceil(TILE_T) * NV;
        let mut data = vec![0i16; n_blocks * PAIRS * 16];
        let mut norms = vec![SENTINEL; n_blocks * LANES];
        for (j, t) in train.iter().enumerate() {
            let (b, lane) = (j / LANES, j % LANES);
            for g in 0..PAIRS {
                for k in 0..2 {
                    data[(b * PAIRS + g) * 16 + lane * 2 + k] = t[2 * g + k] as i16;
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
            // SAFETY: the caller checked AVX2 (level ≥ Avx2).
            unsafe { nearest_two_chunked(qs, &packed) }
        };
        if parallel {
            use rayon::prelude::*;
            query.par_chunks(MR * 64).flat_map_iter(run).collect()
        } else {
            run(query)
        }
    }

    #[target_feature(enable = "avx2")]
    unsafe fn nearest_two_chunked(query: &[Descriptor], p: &Packed) -> Vec<NearestTwo> {
        let nq = query.len();
        let nq_pad = nq.div_ceil(MR) * MR;
        let mut b1 = vec![SENTINEL; nq_pad * LANES];
        let mut b2 = vec![SENTINEL; nq_pad * LANES];
        let mut ix = vec![0i32; nq_pad * LANES];
        let mut qbuf = vec![0i16; nq_pad * 128];
        for (i, q) in query.iter().enumerate() {
            for k in 0..128 {
                qbuf[i * 128 + k] = q[k] as i16;
            }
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
                let n2: i64 = query[i].iter().map(|&v| (v as i64) * (v as i64)).sum();
                let r = i * LANES..(i + 1) * LANES;
                reduce_lanes(&b1[r.clone()], &b2[r.clone()], &ix[r], n2)
            })
            .collect()
    }

    #[target_feature(enable = "avx2")]
    unsafe fn tile_row(
        q: &[i16],
        p: &Packed,
        t0: usize,
        t1: usize,
        b1: &mut [i32],
        b2: &mut [i32],
        ix: &mut [i32],
    ) {
        unsafe {
            let mut s1 = [_mm256_setzero_si256(); MR];
            let mut s2 = [_mm256_setzero_si256(); MR];
            let mut si = [_mm256_setzero_si256(); MR];
            for m in 0..MR {
                s1[m] = _mm256_loadu_si256(b1.as_ptr().add(m * LANES) as *const _);
                s2[m] = _mm256_loadu_si256(b2.as_ptr().add(m * LANES) as *const _);
                si[m] = _mm256_loadu_si256(ix.as_ptr().add(m * LANES) as *const _);
            }
            let lane_ids = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
            let qp = q.as_ptr() as *const i32;
            for t in t0..t1 {
                let mut acc = [[_mm256_setzero_si256(); NV]; MR];
                let base = p.data.as_ptr().add(t * NV * PAIRS * 16);
                for g in 0..PAIRS {
                    let mut b = [_mm256_setzero_si256(); NV];
                    for (v, bv) in b.iter_mut().enumerate() {
                        *bv = _mm256_loadu_si256(base.add((v * PAIRS + g) * 16) as *const _);
                    }
                    for m in 0..MR {
                        let a = _mm256_set1_epi32(std::ptr::read_unaligned(qp.add(m * 64 + g)));
                        for v in 0..NV {
                            acc[m][v] = _mm256_add_epi32(acc[m][v], _mm256_madd_epi16(a, b[v]));
                        }
                    }
                }
                for v in 0..NV {
                    let j0 = ((t * NV + v) * LANES) as i32;
                    let norms = _mm256_loadu_si256(p.norms.as_ptr().add((t * NV + v) * LANES) as *const _);
                    let jv = _mm256_add_epi32(lane_ids, _mm256_set1_epi32(j0));
                    for m in 0..MR {
                        let sc = _mm256_sub_epi32(norms, _mm256_slli_epi32::<1>(acc[m][v]));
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
        for lvl in [Level::Scalar, Level::Avx2, Level::Avx512] {
            assert_eq!(nearest_two_at(lvl, &q, &t, false), naive, "{lvl:?}");
            assert_eq!(nearest_two_at(lvl, &q, &t, true), naive, "{lvl:?} parallel");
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
        for lvl in [Level::Avx2, Level::Avx512] {
            assert_eq!(nearest_two_at(lvl, &q, &t, false), naive, "{lvl:?}");
        }
    }

    #[test]
    fn extreme_values_are_exact() {
        let q = vec![[255u8; 128], [0u8; 128]];
        let t = vec![[0u8; 128], [255u8; 128], [128u8; 128]];
        for lvl in [Level::Scalar, Level::Avx2, Level::Avx512] {
            let r = nearest_two_at(lvl, &q, &t, false);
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
