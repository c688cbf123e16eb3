//! GAIL's own 8-wide BVH for ray casting: f32 boxes, 4-wide triangle blocks,
//! a binned-SAH build in parallel (rayon), and a traversal whose kernels are
//! written once and compiled for AVX2 + FMA and for the baseline target,
//! chosen at run time (as [`crate::engine::features::simd`] does).
//!
//! The BVH works in f32 on triangles already recentred by the caller; it
//! finds candidates that the caller re-intersects in f64. The f32 tests are
//! slightly conservative (boxes are widened by a few ulps, triangles accept
//! barycentrics down to −1e-5), so a ray through a shared edge or along a box
//! face still finds a triangle.
//!
//! Layout: a node holds the boxes of its (up to) eight children as six rows
//! of eight lanes (`lo x, hi x, lo y, hi y, lo z, hi z`) and eight child
//! references; a reference with the top bit set is a leaf (up to four blocks
//! of four triangles, in `blocks`), any other is a node index. Unused child
//! slots have an empty box (`lo = +∞`, `hi = −∞`) that no ray meets.

use rayon::prelude::*;

use crate::engine::features::simd::Level;

const LEAF: u32 = 1 << 31;
/// Widest leaf, in triangles (up to four blocks).
const MAX_LEAF: usize = 16;
/// Ranges larger than this are built in parallel.
const PARALLEL_BUILD: usize = 16 * 1024;
/// Ranges larger than this are binned in parallel.
const PARALLEL_BINNING: usize = 128 * 1024;
/// Past this depth of binary splits, ranges split at the median (bounds the depth).
const MEDIAN_DEPTH: u32 = 48;
/// Traversal stack: at most seven entries per level pushed, levels bounded by
/// `MEDIAN_DEPTH + 32`.
const STACK: usize = 7 * (MEDIAN_DEPTH as usize + 34) + 8;
/// Slack on box exits and on the pruning distance (a few f32 ulps).
const ROBUST: f32 = 1.0 + 4.0 * f32::EPSILON;
/// Barycentric slack of the f32 triangle test.
const BARY_EPS: f32 = 1e-5;

/// A node: boxes of eight children (rows `lo x, hi x, lo y, hi y, lo z, hi z`).
#[derive(Clone, Copy, Debug)]
#[repr(C, align(32))]
pub(crate) struct Node8 {
    bounds: [[f32; 8]; 6],
    child: [u32; 8],
}

impl Node8 {
    fn empty() -> Self {
        let mut bounds = [[0.0; 8]; 6];
        for axis in 0..3 {
            bounds[2 * axis] = [f32::INFINITY; 8];
            bounds[2 * axis + 1] = [f32::NEG_INFINITY; 8];
        }
        Self {
            bounds,
            child: [0; 8],
        }
    }
}

/// Four triangles as `v0`, `e1 = v1 − v0`, `e2 = v2 − v0`, each `[x, y, z]` of
/// four lanes. Unused lanes are degenerate (zero edges: never hit) with id
/// `u32::MAX`.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(16))]
pub(crate) struct TriBlock4 {
    v0: [[f32; 4]; 3],
    e1: [[f32; 4]; 3],
    e2: [[f32; 4]; 3],
    id: [u32; 4],
}

/// The BVH over a triangle soup (f32).
#[derive(Clone, Debug, Default)]
pub(crate) struct Bvh8 {
    nodes: Vec<Node8>,
    blocks: Vec<TriBlock4>,
    /// Reference of the root (a node or a leaf); meaningless when empty.
    root: u32,
}

/// A ray prepared for traversal: recentred f32 origin, direction, inverse
/// direction (tiny components clamped so that no box test makes a NaN), and
/// which bound row is the near one per axis.
#[derive(Clone, Copy, Debug)]
pub(crate) struct RayF32 {
    o: [f32; 3],
    d: [f32; 3],
    inv: [f32; 3],
    near: [usize; 3],
}

impl RayF32 {
    pub fn new(o: [f32; 3], d: [f32; 3]) -> Self {
        let mut inv = [0.0; 3];
        let mut near = [0; 3];
        for a in 0..3 {
            // `+ 0.0` turns −0.0 into +0.0, whose sign then agrees with its inverse.
            let c = d[a] + 0.0;
            let c = if c.abs() < 1e-18 {
                if c < 0.0 { -1e-18 } else { 1e-18 }
            } else {
                c
            };
            inv[a] = 1.0 / c;
            near[a] = if inv[a] >= 0.0 { 2 * a } else { 2 * a + 1 };
        }
        Self { o, d, inv, near }
    }
}

// ----------------------------------------------------------------------------
// Kernels

/// The two tests traversal needs, per instruction set.
trait Kernels {
    type Ray: Copy;
    fn prepare(r: &RayF32) -> Self::Ray;
    /// Bit mask of the children whose box the ray enters before `best`, and
    /// their entry distances.
    fn node(n: &Node8, r: &Self::Ray, best: f32, t_near: &mut [f32; 8]) -> u32;
    /// Distances to the four triangles, `+∞` for a miss or beyond `best`.
    fn block(b: &TriBlock4, r: &Self::Ray, best: f32) -> [f32; 4];
    /// Hint that `bytes` from `p` will be read soon.
    #[inline(always)]
    fn prefetch(_p: *const u8, _bytes: usize) {}
}

struct Scalar;

impl Kernels for Scalar {
    type Ray = RayF32;

    #[inline(always)]
    fn prepare(r: &RayF32) -> RayF32 {
        *r
    }

    #[inline(always)]
    fn node(n: &Node8, r: &RayF32, best: f32, t_near: &mut [f32; 8]) -> u32 {
        let mut mask = 0;
        for (i, t_near) in t_near.iter_mut().enumerate() {
            let mut lo = 0.0f32;
            let mut hi = best;
            for a in 0..3 {
                let near = (n.bounds[r.near[a]][i] - r.o[a]) * r.inv[a];
                let far = (n.bounds[r.near[a] ^ 1][i] - r.o[a]) * r.inv[a];
                lo = lo.max(near);
                hi = hi.min(far);
            }
            *t_near = lo;
            if lo <= hi * ROBUST {
                mask |= 1 << i;
            }
        }
        mask
    }

    #[inline(always)]
    fn block(b: &TriBlock4, r: &RayF32, best: f32) -> [f32; 4] {
        let mut out = [f32::INFINITY; 4];
        let [dx, dy, dz] = r.d;
        for (l, out) in out.iter_mut().enumerate() {
            let (e1x, e1y, e1z) = (b.e1[0][l], b.e1[1][l], b.e1[2][l]);
            let (e2x, e2y, e2z) = (b.e2[0][l], b.e2[1][l], b.e2[2][l]);
            let px = dy * e2z - dz * e2y;
            let py = dz * e2x - dx * e2z;
            let pz = dx * e2y - dy * e2x;
            let det = e1x * px + e1y * py + e1z * pz;
            let inv = 1.0 / det;
            let sx = r.o[0] - b.v0[0][l];
            let sy = r.o[1] - b.v0[1][l];
            let sz = r.o[2] - b.v0[2][l];
            let u = (sx * px + sy * py + sz * pz) * inv;
            let qx = sy * e1z - sz * e1y;
            let qy = sz * e1x - sx * e1z;
            let qz = sx * e1y - sy * e1x;
            let v = (dx * qx + dy * qy + dz * qz) * inv;
            let t = (e2x * qx + e2y * qy + e2z * qz) * inv;
            // NaN (degenerate lanes) fails every comparison.
            if u >= -BARY_EPS && v >= -BARY_EPS && u + v <= 1.0 + BARY_EPS && t >= 0.0 && t < best {
                *out = t;
            }
        }
        out
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use std::arch::x86_64::*;

    use super::{BARY_EPS, Kernels, Node8, ROBUST, RayF32, TriBlock4};

    pub struct Avx2;

    #[derive(Clone, Copy)]
    pub struct Ray8 {
        /// `o · inv` per axis, moved by its rounding error (four ulps, of
        /// which one is the bound): a slab's near distance is then one FMA,
        /// `b · inv − oinv_near`, never farther than the exact `(b − o) · inv`,
        /// and its far distance `b · inv − oinv_far` never nearer.
        oinv_near: [__m256; 3],
        oinv_far: [__m256; 3],
        inv: [__m256; 3],
        near: [usize; 3],
        o4: [__m128; 3],
        d4: [__m128; 3],
    }

    impl Kernels for Avx2 {
        type Ray = Ray8;

        #[inline(always)]
        fn prepare(r: &RayF32) -> Ray8 {
            // SAFETY (all intrinsics in this impl): only called from functions
            // compiled with `avx2,fma`, entered after run-time detection.
            unsafe {
                Ray8 {
                    oinv_near: [0, 1, 2].map(|a| {
                        let p = r.o[a] * r.inv[a];
                        _mm256_set1_ps(p + p.abs() * (4.0 * f32::EPSILON))
                    }),
                    oinv_far: [0, 1, 2].map(|a| {
                        let p = r.o[a] * r.inv[a];
                        _mm256_set1_ps(p - p.abs() * (4.0 * f32::EPSILON))
                    }),
                    inv: r.inv.map(|v| _mm256_set1_ps(v)),
                    near: r.near,
                    o4: r.o.map(|v| _mm_set1_ps(v)),
                    d4: r.d.map(|v| _mm_set1_ps(v)),
                }
            }
        }

        #[inline(always)]
        fn node(n: &Node8, r: &Ray8, best: f32, t_near: &mut [f32; 8]) -> u32 {
            unsafe {
                let b = |row: usize| _mm256_load_ps(n.bounds[row].as_ptr());
                let near = |a: usize| _mm256_fmsub_ps(b(r.near[a]), r.inv[a], r.oinv_near[a]);
                let far = |a: usize| _mm256_fmsub_ps(b(r.near[a] ^ 1), r.inv[a], r.oinv_far[a]);
                let (nx, ny, nz) = (near(0), near(1), near(2));
                let (fx, fy, fz) = (far(0), far(1), far(2));
                let lo = _mm256_max_ps(_mm256_max_ps(nx, ny), _mm256_max_ps(nz, _mm256_setzero_ps()));
                let hi = _mm256_min_ps(_mm256_min_ps(fx, fy), _mm256_min_ps(fz, _mm256_set1_ps(best)));
                let hi = _mm256_mul_ps(hi, _mm256_set1_ps(ROBUST));
                _mm256_storeu_ps(t_near.as_mut_ptr(), lo);
                _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(lo, hi)) as u32
            }
        }

        #[inline(always)]
        fn block(b: &TriBlock4, r: &Ray8, best: f32) -> [f32; 4] {
            unsafe {
                let ld = |v: &[f32; 4]| _mm_load_ps(v.as_ptr());
                let [dx, dy, dz] = r.d4;
                let (e1x, e1y, e1z) = (ld(&b.e1[0]), ld(&b.e1[1]), ld(&b.e1[2]));
                let (e2x, e2y, e2z) = (ld(&b.e2[0]), ld(&b.e2[1]), ld(&b.e2[2]));
                let px = _mm_fmsub_ps(dy, e2z, _mm_mul_ps(dz, e2y));
                let py = _mm_fmsub_ps(dz, e2x, _mm_mul_ps(dx, e2z));
                let pz = _mm_fmsub_ps(dx, e2y, _mm_mul_ps(dy, e2x));
                let det = _mm_fmadd_ps(e1x, px, _mm_fmadd_ps(e1y, py, _mm_mul_ps(e1z, pz)));
                let inv = _mm_div_ps(_mm_set1_ps(1.0), det);
                let sx = _mm_sub_ps(r.o4[0], ld(&b.v0[0]));
                let sy = _mm_sub_ps(r.o4[1], ld(&b.v0[1]));
                let sz = _mm_sub_ps(r.o4[2], ld(&b.v0[2]));
                let u = _mm_mul_ps(
                    _mm_fmadd_ps(sx, px, _mm_fmadd_ps(sy, py, _mm_mul_ps(sz, pz))),
                    inv,
                );
                let qx = _mm_fmsub_ps(sy, e1z, _mm_mul_ps(sz, e1y));
                let qy = _mm_fmsub_ps(sz, e1x, _mm_mul_ps(sx, e1z));
                let qz = _mm_fmsub_ps(sx, e1y, _mm_mul_ps(sy, e1x));
                let v = _mm_mul_ps(
                    _mm_fmadd_ps(dx, qx, _mm_fmadd_ps(dy, qy, _mm_mul_ps(dz, qz))),
                    inv,
                );
                let t = _mm_mul_ps(
                    _mm_fmadd_ps(e2x, qx, _mm_fmadd_ps(e2y, qy, _mm_mul_ps(e2z, qz))),
                    inv,
                );
                let eps = _mm_set1_ps(-BARY_EPS);
                let ok = _mm_and_ps(
                    _mm_and_ps(_mm_cmp_ps::<_CMP_GE_OQ>(u, eps), _mm_cmp_ps::<_CMP_GE_OQ>(v, eps)),
                    _mm_and_ps(
                        _mm_cmp_ps::<_CMP_LE_OQ>(_mm_add_ps(u, v), _mm_set1_ps(1.0 + BARY_EPS)),
                        _mm_and_ps(
                            _mm_cmp_ps::<_CMP_GE_OQ>(t, _mm_setzero_ps()),
                            _mm_cmp_ps::<_CMP_LT_OQ>(t, _mm_set1_ps(best)),
                        ),
                    ),
                );
                let t = _mm_blendv_ps(_mm_set1_ps(f32::INFINITY), t, ok);
                let mut out = [0.0f32; 4];
                _mm_storeu_ps(out.as_mut_ptr(), t);
                out
            }
        }

        #[inline(always)]
        fn prefetch(p: *const u8, bytes: usize) {
            let mut o = 0;
            while o < bytes {
                // SAFETY: a prefetch never faults, whatever the address.
                unsafe { _mm_prefetch::<_MM_HINT_T0>(p.wrapping_add(o) as *const i8) };
                o += 64;
            }
        }
    }
}

// ----------------------------------------------------------------------------
// Traversal

/// The instruction set traversal uses on this CPU (AVX-512 machines use the AVX2 kernels).
pub(crate) fn best_level() -> Level {
    crate::engine::features::simd::level()
}

impl Bvh8 {
    pub fn is_empty(&self) -> bool {
        self.blocks.is_empty()
    }

    /// Closest triangle the ray meets at `t < t_max` (f32): `(t, triangle id)`.
    #[inline]
    pub fn closest(&self, level: Level, ray: &RayF32, t_max: f32) -> Option<(f32, u32)> {
        if self.is_empty() {
            return None;
        }
        #[cfg(target_arch = "x86_64")]
        if level >= Level::Avx2 && best_level() >= Level::Avx2 {
            // SAFETY: AVX2 and FMA were detected at run time.
            return unsafe { self.closest_avx2(ray, t_max) };
        }
        let _ = level;
        self.closest_impl::<Scalar>(ray, t_max)
    }

    /// Whether the ray meets a triangle at `t < t_max` that `accept(t, id)`
    /// confirms (called for every candidate until one is accepted).
    #[inline]
    pub fn any(
        &self,
        level: Level,
        ray: &RayF32,
        t_max: f32,
        accept: &mut dyn FnMut(f32, u32) -> bool,
    ) -> bool {
        if self.is_empty() {
            return false;
        }
        #[cfg(target_arch = "x86_64")]
        if level >= Level::Avx2 && best_level() >= Level::Avx2 {
            // SAFETY: AVX2 and FMA were detected at run time.
            return unsafe { self.any_avx2(ray, t_max, accept) };
        }
        let _ = level;
        self.any_impl::<Scalar>(ray, t_max, accept)
    }

    /// Closest hits of many rays on the calling thread, one per ray.
    pub fn closest_many(&self, level: Level, rays: &[RayF32], t_max: f32, out: &mut Vec<Option<(f32, u32)>>) {
        out.clear();
        if self.is_empty() {
            out.resize(rays.len(), None);
            return;
        }
        #[cfg(target_arch = "x86_64")]
        if level >= Level::Avx2 && best_level() >= Level::Avx2 {
            // SAFETY: AVX2 and FMA were detected at run time.
            unsafe { self.closest_many_avx2(rays, t_max, out) };
            return;
        }
        let _ = level;
        out.extend(rays.iter().map(|r| self.closest_impl::<Scalar>(r, t_max)));
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn closest_avx2(&self, ray: &RayF32, t_max: f32) -> Option<(f32, u32)> {
        self.closest_impl::<avx2::Avx2>(ray, t_max)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn closest_many_avx2(&self, rays: &[RayF32], t_max: f32, out: &mut Vec<Option<(f32, u32)>>) {
        out.extend(rays.iter().map(|r| self.closest_impl::<avx2::Avx2>(r, t_max)));
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn any_avx2(&self, ray: &RayF32, t_max: f32, accept: &mut dyn FnMut(f32, u32) -> bool) -> bool {
        self.any_impl::<avx2::Avx2>(ray, t_max, accept)
    }

    #[inline(always)]
    fn closest_impl<K: Kernels>(&self, ray: &RayF32, t_max: f32) -> Option<(f32, u32)> {
        let r = K::prepare(ray);
        let mut best = t_max;
        let mut best_id = u32::MAX;
        // Entries: entry distance's bits (t ≥ 0, so they order as the
        // distances do) above the child reference.
        let mut stack = [std::mem::MaybeUninit::<u64>::uninit(); STACK];
        let mut sp = 0usize;
        let mut cur = self.root;
        let mut t_near = [0f32; 8];
        'traverse: loop {
            if cur & LEAF == 0 {
                let node = &self.nodes[cur as usize];
                let mut mask = K::node(node, &r, best, &mut t_near);
                if mask != 0 {
                    let first = mask.trailing_zeros() as usize;
                    mask &= mask - 1;
                    if mask == 0 {
                        cur = node.child[first];
                        continue 'traverse;
                    }
                    // Several children to visit: start fetching them all.
                    let mut m = mask | (1 << first);
                    while m != 0 {
                        let c = node.child[m.trailing_zeros() as usize];
                        m &= m - 1;
                        self.prefetch::<K>(c);
                    }
                    // Push every hit child, farthest deepest, then take the nearest.
                    let base = sp;
                    let mut push = |i: usize| {
                        let e = ((t_near[i].to_bits() as u64) << 32) | node.child[i] as u64;
                        let mut j = sp;
                        // SAFETY: entries below `sp` were written.
                        while j > base && unsafe { stack[j - 1].assume_init() } < e {
                            stack[j] = stack[j - 1];
                            j -= 1;
                        }
                        stack[j].write(e);
                        sp += 1;
                    };
                    push(first);
                    while mask != 0 {
                        let i = mask.trailing_zeros() as usize;
                        mask &= mask - 1;
                        push(i);
                    }
                    sp -= 1;
                    // SAFETY: just written.
                    cur = unsafe { stack[sp].assume_init() } as u32;
                    continue 'traverse;
                }
            } else {
                let first = ((cur & !LEAF) >> 2) as usize;
                let count = (cur & 3) as usize + 1;
                for b in &self.blocks[first..first + count] {
                    let t = K::block(b, &r, best);
                    for (l, &t) in t.iter().enumerate() {
                        if t < best {
                            best = t;
                            best_id = b.id[l];
                        }
                    }
                }
            }
            // Pop the nearest entry that may still hold something nearer than `best`.
            loop {
                if sp == 0 {
                    break 'traverse;
                }
                sp -= 1;
                // SAFETY: entries below `sp` were written.
                let e = unsafe { stack[sp].assume_init() };
                if f32::from_bits((e >> 32) as u32) <= best * ROBUST {
                    cur = e as u32;
                    continue 'traverse;
                }
            }
        }
        (best_id != u32::MAX).then_some((best, best_id))
    }

    /// Prefetch the node or the leaf blocks `c` refers to.
    #[inline(always)]
    fn prefetch<K: Kernels>(&self, c: u32) {
        if c & LEAF == 0 {
            K::prefetch(
                self.nodes.as_ptr().wrapping_add(c as usize) as *const u8,
                size_of::<Node8>(),
            );
        } else {
            let first = ((c & !LEAF) >> 2) as usize;
            let count = (c & 3) as usize + 1;
            K::prefetch(
                self.blocks.as_ptr().wrapping_add(first) as *const u8,
                count * size_of::<TriBlock4>(),
            );
        }
    }

    #[inline(always)]
    fn any_impl<K: Kernels>(
        &self,
        ray: &RayF32,
        t_max: f32,
        accept: &mut dyn FnMut(f32, u32) -> bool,
    ) -> bool {
        let r = K::prepare(ray);
        let mut stack = [std::mem::MaybeUninit::<u32>::uninit(); STACK];
        let mut sp = 0usize;
        let mut cur = self.root;
        let mut t_near = [0f32; 8];
        loop {
            if cur & LEAF == 0 {
                let node = &self.nodes[cur as usize];
                let mut mask = K::node(node, &r, t_max, &mut t_near);
                while mask != 0 {
                    let i = mask.trailing_zeros() as usize;
                    mask &= mask - 1;
                    stack[sp].write(node.child[i]);
                    sp += 1;
                }
            } else {
                let first = ((cur & !LEAF) >> 2) as usize;
                let count = (cur & 3) as usize + 1;
                for b in &self.blocks[first..first + count] {
                    let t = K::block(b, &r, t_max);
                    for (l, &t) in t.iter().enumerate() {
                        if t < t_max && accept(t, b.id[l]) {
                            return true;
                        }
                    }
                }
            }
            if sp == 0 {
                return false;
            }
            sp -= 1;
            // SAFETY: entries below `sp` were written.
            cur = unsafe { stack[sp].assume_init() };
        }
    }

    /// Nodes, blocks and filled triangle lanes.
    #[cfg(test)]
    pub fn stats(&self) -> (usize, usize, usize) {
        let lanes = self
            .blocks
            .iter()
            .map(|b| b.id.iter().filter(|&&i| i != u32::MAX).count())
            .sum();
        (self.nodes.len(), self.blocks.len(), lanes)
    }
}

// ----------------------------------------------------------------------------
// Build

/// Bins of the SAH.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct BuildParams {
    pub bins: usize,
    /// Ranges of at most this many triangles become leaves (1 to 16).
    pub leaf: usize,
}

impl Default for BuildParams {
    fn default() -> Self {
        Self { bins: 16, leaf: 8 }
    }
}

const MAX_BINS: usize = 32;

/// `min`/`max` without NaN handling (one instruction each; the build
/// leaves out triangles with non-finite corners).
#[inline(always)]
fn fmin(a: f32, b: f32) -> f32 {
    if a < b { a } else { b }
}

#[inline(always)]
fn fmax(a: f32, b: f32) -> f32 {
    if a > b { a } else { b }
}

/// A box; lane 3 is unused (garbage).
#[derive(Clone, Copy, Debug)]
#[repr(C, align(16))]
struct Bounds {
    lo: [f32; 4],
    hi: [f32; 4],
}

impl Bounds {
    const EMPTY: Self = Self {
        lo: [f32::INFINITY; 4],
        hi: [f32::NEG_INFINITY; 4],
    };

    #[inline(always)]
    fn grow(&mut self, lo: &[f32; 4], hi: &[f32; 4]) {
        for a in 0..4 {
            self.lo[a] = fmin(self.lo[a], lo[a]);
            self.hi[a] = fmax(self.hi[a], hi[a]);
        }
    }

    #[inline(always)]
    fn grow_point(&mut self, p: &[f32; 4]) {
        self.grow(p, p);
    }

    #[inline(always)]
    fn union(mut self, o: &Self) -> Self {
        self.grow(&o.lo, &o.hi);
        self
    }

    /// Half the surface area (0 for an empty box).
    #[inline(always)]
    fn half_area(&self) -> f32 {
        let e = |a: usize| fmax(self.hi[a] - self.lo[a], 0.0);
        let (x, y, z) = (e(0), e(1), e(2));
        x * y + y * z + z * x
    }
}

/// A primitive while building: its box, and its triangle's index in the
/// bits of `lo[3]`. Ranges of them are partitioned in place (moving the
/// boxes, not indices into them, keeps every pass sequential in memory).
#[derive(Clone, Copy, Debug)]
#[repr(C, align(32))]
struct Prim {
    lo: [f32; 4],
    hi: [f32; 4],
}

impl Prim {
    /// Twice the centroid (all centroid arithmetic is at this scale).
    #[inline(always)]
    fn c(&self) -> [f32; 4] {
        let (l, h) = (&self.lo, &self.hi);
        [l[0] + h[0], l[1] + h[1], l[2] + h[2], l[3] + h[3]]
    }

    fn id(&self) -> u32 {
        self.lo[3].to_bits()
    }
}

/// A contiguous range of primitives, its box and its (doubled) centroids' box.
#[derive(Clone, Copy, Debug)]
struct Range {
    start: usize,
    end: usize,
    bounds: Bounds,
    centroids: Bounds,
}

impl Range {
    fn len(&self) -> usize {
        self.end - self.start
    }
}

/// What the build reads: the triangles and the SAH bin count.
struct Builder<'a> {
    tris: &'a [[[f32; 3]; 3]],
    bins: usize,
    leaf: usize,
}

#[derive(Clone, Copy)]
struct Bin {
    bounds: Bounds,
    n: u32,
}

const EMPTY_BIN: Bin = Bin {
    bounds: Bounds::EMPTY,
    n: 0,
};

type Bins = [[Bin; MAX_BINS]; 3];

fn blocks_of(n: usize) -> f32 {
    n.div_ceil(4) as f32
}

fn range_of(p: &[Prim], start: usize, end: usize) -> Range {
    let (bounds, centroids) =
        p[start..end]
            .iter()
            .fold((Bounds::EMPTY, Bounds::EMPTY), |(mut b, mut c), q| {
                b.grow(&q.lo, &q.hi);
                c.grow_point(&q.c());
                (b, c)
            });
    Range {
        start,
        end,
        bounds,
        centroids,
    }
}

impl Builder<'_> {
    /// Bin scale per axis (0 where the centroids do not spread).
    fn scales(&self, r: &Range) -> [f32; 3] {
        [0, 1, 2].map(|a| {
            let e = r.centroids.hi[a] - r.centroids.lo[a];
            let s = self.bins as f32 * (1.0 - 1e-6) / e;
            if e > 0.0 && s.is_finite() { s } else { 0.0 }
        })
    }

    #[inline(always)]
    fn bin_of(&self, c: f32, lo: f32, scale: f32) -> usize {
        // Clamped first (NaN to 0 too), so the conversion is exact.
        let x = fmin(fmax((c - lo) * scale, 0.0), (self.bins - 1) as f32);
        // SAFETY: `x` is finite and in `0..bins`.
        unsafe { x.to_int_unchecked::<u32>() as usize }
    }

    fn bin_prims(&self, p: &[Prim], r: &Range, scale: &[f32; 3]) -> Box<Bins> {
        let mut bins = Box::new([[EMPTY_BIN; MAX_BINS]; 3]);
        let lo = r.centroids.lo;
        for q in p {
            let c = q.c();
            let k = [
                self.bin_of(c[0], lo[0], scale[0]),
                self.bin_of(c[1], lo[1], scale[1]),
                self.bin_of(c[2], lo[2], scale[2]),
            ];
            for a in 0..3 {
                let b = &mut bins[a][k[a]];
                b.bounds.grow(&q.lo, &q.hi);
                b.n += 1;
            }
        }
        bins
    }

    /// The SAH split of `r`: `(axis, last bin on the left, scales)`, or
    /// `None` if no split separates the centroids.
    fn best_split(&self, p: &[Prim], r: &Range) -> Option<(usize, usize, [f32; 3])> {
        let scale = self.scales(r);
        if scale == [0.0; 3] {
            return None;
        }
        let p = &p[r.start..r.end];
        let bins = if p.len() > PARALLEL_BINNING {
            p.par_chunks(32 * 1024)
                .map(|c| self.bin_prims(c, r, &scale))
                .reduce(
                    || Box::new([[EMPTY_BIN; MAX_BINS]; 3]),
                    |mut a, b| {
                        for (x, y) in a.iter_mut().flatten().zip(b.iter().flatten()) {
                            x.bounds = x.bounds.union(&y.bounds);
                            x.n += y.n;
                        }
                        a
                    },
                )
        } else {
            self.bin_prims(p, r, &scale)
        };
        let nb = self.bins;
        let mut best: Option<(f32, usize, usize)> = None;
        for a in 0..3 {
            if scale[a] == 0.0 {
                continue;
            }
            let bins = &bins[a];
            // Right-to-left areas and counts.
            let mut right_cost = [0.0f32; MAX_BINS];
            let mut acc = Bounds::EMPTY;
            let mut n = 0;
            for i in (1..nb).rev() {
                acc = acc.union(&bins[i].bounds);
                n += bins[i].n as usize;
                right_cost[i] = if n == 0 {
                    f32::INFINITY
                } else {
                    acc.half_area() * blocks_of(n)
                };
            }
            let mut acc = Bounds::EMPTY;
            let mut n = 0;
            for i in 0..nb - 1 {
                acc = acc.union(&bins[i].bounds);
                n += bins[i].n as usize;
                if n == 0 {
                    continue;
                }
                let cost = acc.half_area() * blocks_of(n) + right_cost[i + 1];
                if cost.is_finite() && best.is_none_or(|(c, _, _)| cost < c) {
                    best = Some((cost, a, i));
                }
            }
        }
        best.map(|(_, a, i)| (a, i, scale))
    }

    /// Split `r` in two non-empty ranges, in place in `p`.
    fn split(&self, p: &mut [Prim], r: &Range, depth: u32) -> (Range, Range) {
        let split = if depth < MEDIAN_DEPTH {
            self.best_split(p, r)
        } else {
            None
        };
        let Some((axis, last, scale)) = split else {
            let mid = r.start + r.len() / 2;
            if depth >= MEDIAN_DEPTH {
                // The median along the widest centroid axis keeps the depth logarithmic.
                let e = [0, 1, 2].map(|a| r.centroids.hi[a] - r.centroids.lo[a]);
                let a = (0..3).max_by(|&x, &y| e[x].total_cmp(&e[y])).unwrap_or(0);
                p[r.start..r.end].select_nth_unstable_by(mid - r.start, |x, y| x.c()[a].total_cmp(&y.c()[a]));
            }
            return (range_of(p, r.start, mid), range_of(p, mid, r.end));
        };
        let s = &mut p[r.start..r.end];
        let (lo_c, sc) = (r.centroids.lo[axis], scale[axis]);
        let (mut lb, mut lc, mut rb, mut rc) = (Bounds::EMPTY, Bounds::EMPTY, Bounds::EMPTY, Bounds::EMPTY);
        let (mut i, mut j) = (0, s.len());
        while i < j {
            let q = s[i];
            let c = q.c();
            if self.bin_of(c[axis], lo_c, sc) <= last {
                lb.grow(&q.lo, &q.hi);
                lc.grow_point(&c);
                i += 1;
            } else {
                j -= 1;
                s.swap(i, j);
                rb.grow(&q.lo, &q.hi);
                rc.grow_point(&c);
            }
        }
        let mid = r.start + i;
        (
            Range {
                start: r.start,
                end: mid,
                bounds: lb,
                centroids: lc,
            },
            Range {
                start: mid,
                end: r.end,
                bounds: rb,
                centroids: rc,
            },
        )
    }

    /// Up to eight children of an inner range: split the one of largest area
    /// until there are eight or all are leaves. Children in order, and the
    /// deepest binary depth reached.
    fn children(&self, p: &mut [Prim], r: &Range, depth: u32) -> (Vec<Range>, u32) {
        let mut kids = vec![(*r, depth)];
        while kids.len() < 8 {
            let Some(k) = (0..kids.len())
                .filter(|&k| kids[k].0.len() > self.leaf)
                .max_by(|&x, &y| {
                    kids[x]
                        .0
                        .bounds
                        .half_area()
                        .total_cmp(&kids[y].0.bounds.half_area())
                })
            else {
                break;
            };
            let (range, d) = kids[k];
            let (a, b) = self.split(p, &range, d);
            kids[k] = (a, d + 1);
            kids.insert(k + 1, (b, d + 1));
        }
        let depth = kids.iter().map(|k| k.1).max().unwrap_or(depth);
        (kids.into_iter().map(|k| k.0).collect(), depth)
    }

    fn make_leaf(&self, p: &[Prim], blocks: &mut Vec<TriBlock4>) -> u32 {
        let first = blocks.len();
        for chunk in p.chunks(4) {
            let mut b = TriBlock4 {
                v0: [[0.0; 4]; 3],
                e1: [[0.0; 4]; 3],
                e2: [[0.0; 4]; 3],
                id: [u32::MAX; 4],
            };
            for (l, q) in chunk.iter().enumerate() {
                let [v0, v1, v2] = self.tris[q.id() as usize];
                for a in 0..3 {
                    b.v0[a][l] = v0[a];
                    b.e1[a][l] = v1[a] - v0[a];
                    b.e2[a][l] = v2[a] - v0[a];
                }
                b.id[l] = q.id();
            }
            blocks.push(b);
        }
        let count = blocks.len() - first;
        debug_assert!((1..=4).contains(&count));
        LEAF | ((first as u32) << 2) | (count as u32 - 1)
    }

    /// Sequential build of `r` into `nodes` and `blocks`; returns its reference.
    fn build_seq(
        &self,
        p: &mut [Prim],
        r: &Range,
        depth: u32,
        nodes: &mut Vec<Node8>,
        blocks: &mut Vec<TriBlock4>,
    ) -> u32 {
        if r.len() <= self.leaf {
            return self.make_leaf(&p[r.start..r.end], blocks);
        }
        let at = nodes.len();
        nodes.push(Node8::empty());
        self.fill(p, r, depth, at, nodes, blocks);
        at as u32
    }

    /// Builds the inner range `r` into the node at `at`. Its inner children
    /// get adjacent slots, and its leaves adjacent blocks, so that what one
    /// ray visits next is near in memory.
    fn fill(
        &self,
        p: &mut [Prim],
        r: &Range,
        depth: u32,
        at: usize,
        nodes: &mut Vec<Node8>,
        blocks: &mut Vec<TriBlock4>,
    ) {
        let (kids, depth) = self.children(p, r, depth);
        let mut node = Node8::empty();
        let mut slot = nodes.len();
        let inner: Vec<(Range, usize)> = kids
            .iter()
            .enumerate()
            .filter_map(|(k, kid)| {
                set_box(&mut node, k, &kid.bounds);
                if kid.len() <= self.leaf {
                    node.child[k] = self.make_leaf(&p[kid.start..kid.end], blocks);
                    None
                } else {
                    node.child[k] = slot as u32;
                    slot += 1;
                    Some((*kid, slot - 1))
                }
            })
            .collect();
        nodes.resize(slot, Node8::empty());
        nodes[at] = node;
        for (kid, slot) in inner {
            self.fill(p, &kid, depth + 1, slot, nodes, blocks);
        }
    }

    /// Build of all of `p` (which `r` covers, from 0), in parallel while large.
    fn build_par(&self, p: &mut [Prim], r: &Range, depth: u32) -> Bvh8 {
        if r.len() <= PARALLEL_BUILD.max(self.leaf) {
            let mut bvh = Bvh8::default();
            bvh.root = self.build_seq(p, r, depth, &mut bvh.nodes, &mut bvh.blocks);
            return bvh;
        }
        let (kids, depth) = self.children(p, r, depth);
        // Disjoint slices, one per child (children are contiguous, in order, from 0).
        let mut parts = Vec::with_capacity(kids.len());
        let mut rest = p;
        let mut offset = 0;
        for kid in &kids {
            let (part, tail) = rest.split_at_mut(kid.end - offset);
            offset = kid.end;
            rest = tail;
            let local = Range {
                start: 0,
                end: kid.len(),
                ..*kid
            };
            parts.push((part, local));
        }
        let subs: Vec<Bvh8> = parts
            .into_par_iter()
            .map(|(part, local)| self.build_par(part, &local, depth + 1))
            .collect();
        let mut out = Bvh8 {
            nodes: Vec::with_capacity(1 + subs.iter().map(|s| s.nodes.len()).sum::<usize>()),
            blocks: Vec::with_capacity(subs.iter().map(|s| s.blocks.len()).sum()),
            root: 0,
        };
        out.nodes.push(Node8::empty());
        let mut node = Node8::empty();
        for (k, (kid, sub)) in kids.iter().zip(subs).enumerate() {
            set_box(&mut node, k, &kid.bounds);
            let (node_off, block_off) = (out.nodes.len() as u32, out.blocks.len() as u32);
            let shift = |c: u32| {
                if c & LEAF != 0 {
                    LEAF | ((((c & !LEAF) >> 2) + block_off) << 2) | (c & 3)
                } else {
                    c + node_off
                }
            };
            out.nodes.extend(sub.nodes.iter().map(|n| {
                let mut n = *n;
                for (i, c) in n.child.iter_mut().enumerate() {
                    if n.bounds[0][i] <= n.bounds[1][i] {
                        *c = shift(*c);
                    }
                }
                n
            }));
            out.blocks.extend_from_slice(&sub.blocks);
            node.child[k] = shift(sub.root);
        }
        out.nodes[0] = node;
        out
    }
}

fn set_box(node: &mut Node8, k: usize, b: &Bounds) {
    for a in 0..3 {
        node.bounds[2 * a][k] = b.lo[a];
        node.bounds[2 * a + 1][k] = b.hi[a];
    }
}

impl Bvh8 {
    /// Build over `tris` (corners in f32); triangles with a non-finite corner
    /// are left out (no ray can meet them).
    pub fn build(tris: &[[[f32; 3]; 3]], params: &BuildParams) -> Self {
        let mut p: Vec<Prim> = tris
            .par_iter()
            .enumerate()
            .with_min_len(4096)
            .filter(|(_, t)| t.iter().flatten().all(|v| v.is_finite()))
            .map(|(i, t)| {
                let lo = [0, 1, 2].map(|a| t[0][a].min(t[1][a]).min(t[2][a]));
                let hi = [0, 1, 2].map(|a| t[0][a].max(t[1][a]).max(t[2][a]));
                Prim {
                    lo: [lo[0], lo[1], lo[2], f32::from_bits(i as u32)],
                    hi: [hi[0], hi[1], hi[2], 0.0],
                }
            })
            .collect();
        if p.is_empty() {
            return Self::default();
        }
        let builder = Builder {
            tris,
            bins: params.bins.clamp(2, MAX_BINS),
            leaf: params.leaf.clamp(1, MAX_LEAF),
        };
        let r = range_of(&p, 0, p.len());
        builder.build_par(&mut p, &r, 0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn soup(n: usize, seed: u64) -> Vec<[[f32; 3]; 3]> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|_| {
                let c: [f32; 3] = [0, 1, 2].map(|_| rng.random_range(-10.0..10.0));
                [0, 1, 2].map(|_| [0, 1, 2].map(|a| c[a] + rng.random_range(-1.0..1.0)))
            })
            .collect()
    }

    fn brute(tris: &[[[f32; 3]; 3]], r: &RayF32) -> Option<f32> {
        tris.iter()
            .enumerate()
            .filter_map(|(i, t)| {
                let mut b = TriBlock4 {
                    v0: [[0.0; 4]; 3],
                    e1: [[0.0; 4]; 3],
                    e2: [[0.0; 4]; 3],
                    id: [u32::MAX; 4],
                };
                for (a, ((v0, e1), e2)) in b.v0.iter_mut().zip(&mut b.e1).zip(&mut b.e2).enumerate() {
                    v0[0] = t[0][a];
                    e1[0] = t[1][a] - t[0][a];
                    e2[0] = t[2][a] - t[0][a];
                }
                b.id[0] = i as u32;
                let t = Scalar::block(&b, r, f32::INFINITY)[0];
                t.is_finite().then_some(t)
            })
            .min_by(f32::total_cmp)
    }

    /// Every triangle sits in exactly one leaf lane; boxes contain their subtrees.
    fn check_structure(bvh: &Bvh8, n: usize) {
        let mut seen = vec![false; n];
        let mut stack = vec![(bvh.root, None::<Bounds>)];
        while let Some((c, parent)) = stack.pop() {
            if c & LEAF != 0 {
                let first = ((c & !LEAF) >> 2) as usize;
                for b in &bvh.blocks[first..first + (c & 3) as usize + 1] {
                    for l in 0..4 {
                        if b.id[l] == u32::MAX {
                            continue;
                        }
                        assert!(!seen[b.id[l] as usize]);
                        seen[b.id[l] as usize] = true;
                        if let Some(p) = parent {
                            for a in 0..3 {
                                let v = b.v0[a][l];
                                assert!(p.lo[a] <= v && v <= p.hi[a]);
                            }
                        }
                    }
                }
            } else {
                let node = &bvh.nodes[c as usize];
                for i in 0..8 {
                    if node.bounds[0][i] <= node.bounds[1][i] {
                        let b = Bounds {
                            lo: [node.bounds[0][i], node.bounds[2][i], node.bounds[4][i], 0.0],
                            hi: [node.bounds[1][i], node.bounds[3][i], node.bounds[5][i], 0.0],
                        };
                        if let Some(p) = parent {
                            for a in 0..3 {
                                assert!(p.lo[a] <= b.lo[a] && b.hi[a] <= p.hi[a]);
                            }
                        }
                        stack.push((node.child[i], Some(b)));
                    }
                }
            }
        }
        assert!(seen.iter().all(|&s| s), "every triangle is in the tree");
    }

    #[test]
    fn structure_is_sound_small_and_parallel() {
        for n in [1, 3, 4, 5, 17, 100, 40_000] {
            let tris = soup(n, n as u64);
            let bvh = Bvh8::build(&tris, &BuildParams::default());
            check_structure(&bvh, n);
            assert_eq!(bvh.stats().2, n);
        }
    }

    #[test]
    fn identical_triangles_build_a_shallow_tree() {
        // All centroids coincide: no SAH split exists, the median splits.
        let tris = vec![[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]; 5000];
        let bvh = Bvh8::build(&tris, &BuildParams::default());
        check_structure(&bvh, tris.len());
        let r = RayF32::new([0.25, 0.25, 1.0], [0.0, 0.0, -1.0]);
        for level in [Level::Scalar, best_level()] {
            let (t, _) = bvh.closest(level, &r, f32::INFINITY).unwrap();
            assert!((t - 1.0).abs() < 1e-6);
        }
    }

    #[test]
    fn exponential_spacing_stays_within_the_stack() {
        // Each triangle 7 % farther than the last: SAH splits one off at
        // a time until the median takes over.
        let tris: Vec<_> = (0..200)
            .map(|i| {
                let x = 1.07f32.powi(i);
                [[x, 0.0, 0.0], [x, 1.0, 0.0], [x, 0.0, 1.0]]
            })
            .collect();
        let bvh = Bvh8::build(&tris, &BuildParams::default());
        check_structure(&bvh, tris.len());
        let r = RayF32::new([-1.0, 0.2, 0.2], [1.0, 0.0, 0.0]);
        for level in [Level::Scalar, best_level()] {
            let (t, id) = bvh.closest(level, &r, f32::INFINITY).unwrap();
            assert_eq!(id, 0);
            assert!((t - 2.0).abs() < 1e-5);
        }
    }

    #[test]
    fn scalar_and_simd_agree_with_brute_force() {
        let tris = soup(3000, 7);
        let bvh = Bvh8::build(&tris, &BuildParams { bins: 8, leaf: 4 });
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..2000 {
            let o = [0, 1, 2].map(|_| rng.random_range(-15.0f32..15.0));
            let mut d = [0, 1, 2].map(|_| rng.random_range(-1.0f32..1.0));
            // Some axis-aligned directions, with signed zeros.
            if rng.random_bool(0.2) {
                d[rng.random_range(0..3)] = if rng.random_bool(0.5) { 0.0 } else { -0.0 };
            }
            let r = RayF32::new(o, d);
            let truth = brute(&tris, &r);
            for level in [Level::Scalar, best_level()] {
                let ours = bvh.closest(level, &r, f32::INFINITY).map(|h| h.0);
                match (ours, truth) {
                    (Some(a), Some(b)) => assert!((a - b).abs() <= 1e-4 * (1.0 + b), "{a} vs {b}"),
                    (None, None) => {}
                    (a, b) => panic!("{level:?}: ours {a:?} truth {b:?}"),
                }
                let any = bvh.any(level, &r, f32::INFINITY, &mut |_, _| true);
                assert_eq!(any, truth.is_some());
                if let Some(b) = truth {
                    assert!(
                        !bvh.any(level, &r, b * 0.999, &mut |_, _| true)
                            || brute_within(&tris, &r, b * 0.999)
                    );
                }
            }
        }
    }

    fn brute_within(tris: &[[[f32; 3]; 3]], r: &RayF32, t: f32) -> bool {
        brute(tris, r).is_some_and(|b| b < t)
    }

    #[test]
    fn empty_and_non_finite_input() {
        let bvh = Bvh8::build(&[], &BuildParams::default());
        assert!(bvh.is_empty());
        let r = RayF32::new([0.0; 3], [0.0, 0.0, 1.0]);
        assert!(bvh.closest(best_level(), &r, f32::INFINITY).is_none());
        let nan = vec![[[f32::NAN, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]];
        assert!(Bvh8::build(&nan, &BuildParams::default()).is_empty());
    }
}
