//! Procedural surface texture: albedo as a function of the 3D surface point.
//!
//! Every view of a point sees the same albedo, so photos agree with each
//! other and with the mesh. Patterns are aperiodic: cell patterns (paving,
//! ashlar blocks, posters) draw each cell's colour from a hash of its index,
//! and noise is Perlin gradient noise on a hashed lattice, summed over octaves
//! whose lacunarity is not a power of two. Everything is band-limited by the
//! pixel footprint (the world size of a pixel at the point), so distant
//! surfaces do not alias: octaves finer than the footprint fade out and cell
//! patterns fade to their mean colour.

use nalgebra::{Point3, Vector3};

/// What a surface is made of; selects the texture function.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MaterialKind {
    /// Ground paving: stone slabs in running bond, stains and grit.
    Paving,
    /// Ashlar facade: stone blocks with weathering.
    Stone,
    /// Rendered facade: plaster with stains, cracks and drips.
    Plaster,
    /// Window glass: dark, with soft reflections.
    Glass,
    /// Light stone trim: ledges, cornices, window reveals.
    Trim,
    /// Flat roofs: gravel.
    Roof,
    /// Veined marble (columns, statues).
    Marble,
    /// Bronze with patina (statues).
    Bronze,
    /// Tree bark.
    Bark,
    /// Tree foliage.
    Foliage,
    /// Painted metal (poles, lamps).
    Metal,
    /// Fountain water.
    Water,
    /// Posters and signs: high-contrast multi-scale rectangles.
    Poster,
    /// Wood (benches).
    Wood,
}

/// A material: a texture function, its base colour and its private noise salt.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    pub kind: MaterialKind,
    /// Base linear RGB albedo.
    pub tint: [f64; 3],
    /// Decorrelates the noise of surfaces of the same kind.
    pub salt: u64,
}

#[inline]
fn mix64(mut h: u64) -> u64 {
    // splitmix64's finaliser.
    h ^= h >> 30;
    h = h.wrapping_mul(0xbf58_476d_1ce4_e5b9);
    h ^= h >> 27;
    h = h.wrapping_mul(0x94d0_49bb_1331_11eb);
    h ^ (h >> 31)
}

/// Hash of an integer lattice point.
#[inline]
pub(crate) fn hash3(x: i64, y: i64, z: i64, salt: u64) -> u64 {
    let h = mix64(salt ^ (x as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15));
    let h = mix64(h ^ (y as u64).wrapping_mul(0xc2b2_ae3d_27d4_eb4f));
    mix64(h ^ (z as u64).wrapping_mul(0x1656_67b1_9e37_79f9))
}

/// Uniform in [0, 1) from a hash.
#[inline]
pub(crate) fn unit(h: u64) -> f64 {
    (h >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

#[inline]
fn fade(t: f64) -> f64 {
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

#[inline]
fn grad(h: u64, x: f64, y: f64, z: f64) -> f64 {
    // Perlin's twelve edge gradients (plus four repeats).
    match h & 15 {
        0 => x + y,
        1 => -x + y,
        2 => x - y,
        3 => -x - y,
        4 => x + z,
        5 => -x + z,
        6 => x - z,
        7 => -x - z,
        8 => y + z,
        9 => -y + z,
        10 => y - z,
        11 => -y - z,
        12 => x + y,
        13 => -x + y,
        14 => -y + z,
        _ => -y - z,
    }
}

/// `x.floor()` as an integer, without a libm call on baseline x86-64.
#[inline]
fn floor_i(x: f64) -> i64 {
    let i = x as i64;
    if (i as f64) > x { i - 1 } else { i }
}

/// Perlin gradient noise in about [−1, 1], zero on the lattice.
pub fn perlin(p: Vector3<f64>, salt: u64) -> f64 {
    const KX: u64 = 0x9e37_79b9_7f4a_7c15;
    const KY: u64 = 0xc2b2_ae3d_27d4_eb4f;
    const KZ: u64 = 0x1656_67b1_9e37_79f9;
    const KF: u64 = 0xd6e8_feb8_6659_fd93;
    let (ix, iy, iz) = (floor_i(p.x), floor_i(p.y), floor_i(p.z));
    let (x, y, z) = (p.x - ix as f64, p.y - iy as f64, p.z - iz as f64);
    let (u, v, w) = (fade(x), fade(y), fade(z));
    // Full mixes along x and y; the z corner only needs a multiply: the
    // gradient index comes from the top bits.
    let hx = [
        mix64(salt ^ (ix as u64).wrapping_mul(KX)),
        mix64(salt ^ ((ix + 1) as u64).wrapping_mul(KX)),
    ];
    let (z0, z1) = ((iz as u64).wrapping_mul(KZ), ((iz + 1) as u64).wrapping_mul(KZ));
    let corner = |dx: usize, dy: i64, dz: i64| {
        let hxy = mix64(hx[dx] ^ ((iy + dy) as u64).wrapping_mul(KY));
        let h0 = (hxy ^ z0).wrapping_mul(KF) >> 60;
        let h1 = (hxy ^ z1).wrapping_mul(KF) >> 60;
        let (fx, fy) = (x - dx as f64, y - dy as f64);
        (
            grad(h0, fx, fy, z - dz as f64),
            grad(h1, fx, fy, z - dz as f64 - 1.0),
        )
    };
    let lerp = |a: f64, b: f64, t: f64| a + (b - a) * t;
    let (g000, g001) = corner(0, 0, 0);
    let (g100, g101) = corner(1, 0, 0);
    let (g010, g011) = corner(0, 1, 0);
    let (g110, g111) = corner(1, 1, 0);
    let x00 = lerp(g000, g100, u);
    let x10 = lerp(g010, g110, u);
    let x01 = lerp(g001, g101, u);
    let x11 = lerp(g011, g111, u);
    lerp(lerp(x00, x10, v), lerp(x01, x11, v), w)
}

/// Weight of a feature of spatial frequency `freq` (cycles per metre) seen
/// with pixel footprint `footprint` (metres): 1 well below Nyquist, 0 above.
#[inline]
pub fn band(freq: f64, footprint: f64) -> f64 {
    let x = freq * footprint;
    smoothstep(0.5, 0.2, x)
}

#[inline]
pub fn smoothstep(e0: f64, e1: f64, x: f64) -> f64 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Band-limited fractal sum of Perlin octaves starting at `freq` cycles/metre.
pub fn fbm(p: Vector3<f64>, freq: f64, octaves: u32, gain: f64, footprint: f64, salt: u64) -> f64 {
    let mut sum = 0.0;
    let mut amp = 1.0;
    let mut f = freq;
    for o in 0..octaves {
        let w = band(f, footprint);
        if w <= 0.0 {
            break;
        }
        // Offsets and the odd lacunarity keep octave lattices from aligning.
        let offset = Vector3::new(17.31, -9.73, 4.19) * o as f64;
        sum += amp * w * perlin(p * f + offset, salt.wrapping_add(o as u64 * 0x51));
        amp *= gain;
        f *= 2.03;
    }
    sum
}

/// Coordinates on the plane most facing `n` (triplanar selection), so that
/// walls get (horizontal, z) and the ground (x, y).
#[inline]
fn planar(p: &Point3<f64>, n: &Vector3<f64>) -> (f64, f64) {
    let a = n.abs();
    if a.z >= a.x && a.z >= a.y {
        (p.x, p.y)
    } else if a.x >= a.y {
        (p.y, p.z)
    } else {
        (p.x, p.z)
    }
}

/// A running-bond cell grid: cell index and distance (metres) to the
/// nearest joint.
#[inline]
fn bond(u: f64, v: f64, cw: f64, ch: f64) -> (i64, i64, f64) {
    let j = floor_i(v / ch) as f64;
    let shift = if (j as i64).rem_euclid(2) == 1 {
        0.5 * cw
    } else {
        0.0
    };
    let uu = u + shift;
    let i = floor_i(uu / cw) as f64;
    let du = (uu - i * cw).min((i + 1.0) * cw - uu);
    let dv = (v - j * ch).min((j + 1.0) * ch - v);
    (i as i64, j as i64, du.min(dv))
}

/// Coverage of a joint of width `width` at distance `d` from its centre line,
/// filtered by the footprint, and faded to its mean for cells under a pixel.
#[inline]
fn joint(d: f64, width: f64, cell: f64, footprint: f64) -> f64 {
    let fp = footprint.max(1e-6);
    let sharp = ((0.5 * width - d) / fp + 0.5).clamp(0.0, 1.0);
    let mean = (width / cell).min(1.0);
    let far = smoothstep(0.15 * cell, 0.6 * cell, fp);
    sharp + (mean - sharp) * far
}

fn lerp3(a: Vector3<f64>, b: Vector3<f64>, t: f64) -> Vector3<f64> {
    a + (b - a) * t
}

/// Per-cell colour jitter around 1 (three channels, correlated).
fn cell_jitter(h: u64, amount: f64, hue: f64) -> Vector3<f64> {
    let l = 1.0 + amount * (2.0 * unit(h) - 1.0);
    let r = hue * (2.0 * unit(mix64(h ^ 1)) - 1.0);
    let b = hue * (2.0 * unit(mix64(h ^ 2)) - 1.0);
    Vector3::new(l * (1.0 + r), l, l * (1.0 + b))
}

/// Fades a cell-pattern colour to `mean` when cells shrink under the footprint.
fn cell_fade(c: Vector3<f64>, mean: Vector3<f64>, cell: f64, footprint: f64) -> Vector3<f64> {
    lerp3(c, mean, smoothstep(0.3 * cell, 1.2 * cell, footprint))
}

/// Multiplicative grime: blotches with fairly sharp edges (light and dark)
/// at four scales from about 1 m down to 4 cm. Blob-like, high-contrast detail
/// is what scale-space feature detectors find.
fn grime(pv: Vector3<f64>, fp: f64, strength: f64, salt: u64) -> f64 {
    let mut f = 1.0;
    for (k, freq) in [1.1, 3.1, 8.3, 21.0].into_iter().enumerate() {
        let w = band(freq * 2.0, fp);
        if w <= 0.0 {
            break;
        }
        let n = perlin(
            pv * freq + Vector3::new(3.7, 1.9, -2.3) * k as f64,
            salt.wrapping_add(k as u64 * 0x9d),
        );
        let dark = smoothstep(0.22, 0.34, n);
        let bright = smoothstep(0.26, 0.38, -n);
        f *= 1.0 - strength * w * (0.45 * dark - 0.3 * bright);
    }
    f
}

/// Linear RGB albedo of material `m` at surface point `p` with unit normal `n`,
/// band-limited for a pixel footprint of `footprint` metres.
pub fn albedo(m: &Material, p: &Point3<f64>, n: &Vector3<f64>, footprint: f64) -> Vector3<f64> {
    let tint = Vector3::from(m.tint);
    let s = m.salt;
    let fp = footprint;
    let pv = p.coords;
    let (u, v) = planar(p, n);
    let c = match m.kind {
        MaterialKind::Paving => {
            let (cw, ch) = (0.8, 0.4);
            let (i, j, d) = bond(u, v, cw, ch);
            let h = hash3(i, j, 7, s);
            let mut slab = tint.component_mul(&cell_jitter(h, 0.28, 0.06));
            // Some slabs are of a different stone.
            if unit(mix64(h ^ 9)) < 0.12 {
                slab = slab.component_mul(&Vector3::new(0.55, 0.5, 0.48));
            }
            slab *= 1.0 + 0.25 * fbm(pv, 5.0, 4, 0.6, fp, s ^ 0x11);
            let slab = cell_fade(slab, tint, ch, fp);
            let mortar = joint(d, 0.018, ch, fp);
            let mut c = lerp3(slab, tint * 0.35, mortar);
            let stain = fbm(pv, 0.12, 3, 0.55, fp, s ^ 0x22);
            c *= 1.0 + 0.45 * stain;
            let spots = smoothstep(0.35, 0.6, fbm(pv, 1.1, 3, 0.5, fp, s ^ 0x33));
            c *= 1.0 - 0.45 * spots;
            c *= 1.0 + 0.22 * fbm(pv, 24.0, 3, 0.7, fp, s ^ 0x44);
            c * grime(pv, fp, 1.0, s ^ 0x45)
        }
        MaterialKind::Stone => {
            let (cw, ch) = (0.9, 0.42);
            let (i, j, d) = bond(u, v, cw, ch);
            let h = hash3(i, j, 11, s);
            let block = tint.component_mul(&cell_jitter(h, 0.3, 0.06))
                * (1.0 + 0.3 * fbm(pv, 2.5, 4, 0.6, fp, s ^ 0x55));
            let block = cell_fade(block, tint, ch, fp);
            let mut c = lerp3(block, tint * 0.45, joint(d, 0.02, ch, fp));
            // Vertical weathering streaks and grime near the ground.
            let streak = fbm(
                Vector3::new(u * 3.0, v * 0.25, 0.0),
                1.0,
                4,
                0.5,
                fp * 3.0,
                s ^ 0x66,
            );
            c *= 1.0 - 0.35 * smoothstep(0.0, 0.6, streak);
            c *= 1.0 + 0.15 * fbm(pv, 0.2, 2, 0.5, fp, s ^ 0x77);
            c *= 0.7 + 0.3 * smoothstep(0.0, 1.2, p.z);
            c * grime(pv, fp, 0.9, s ^ 0x78)
        }
        MaterialKind::Plaster => {
            let mut c = tint * (1.0 + 0.3 * fbm(pv, 0.25, 3, 0.55, fp, s ^ 0x88));
            c *= 1.0 + 0.2 * fbm(pv, 4.0, 4, 0.62, fp, s ^ 0x99);
            // Patches of repaired plaster: bright, irregular.
            let patch = smoothstep(0.25, 0.35, fbm(pv, 0.6, 3, 0.5, fp, s ^ 0xaa));
            c = lerp3(c, c.component_mul(&Vector3::new(1.2, 1.15, 1.05)), patch);
            // Cracks: thin dark lines along a noise contour.
            let crack_n = fbm(pv, 0.9, 3, 0.5, fp * 0.3, s ^ 0xbb);
            let width = 0.012;
            let crack = (1.0 - (crack_n.abs() / (width + fp))).clamp(0.0, 1.0) * (width / (width + fp));
            c *= 1.0 - 0.7 * crack;
            let drips = fbm(
                Vector3::new(u * 4.0, v * 0.3, 1.3),
                1.0,
                3,
                0.5,
                fp * 4.0,
                s ^ 0xcc,
            );
            c *= 1.0 - 0.3 * smoothstep(0.05, 0.5, drips);
            c *= 0.65 + 0.35 * smoothstep(0.0, 1.0, p.z);
            c * grime(pv, fp, 1.0, s ^ 0xcd)
        }
        MaterialKind::Glass => {
            let refl = fbm(
                pv + Vector3::new(0.0, 0.0, 0.3 * p.z),
                0.35,
                4,
                0.55,
                fp,
                s ^ 0xdd,
            );
            let h = hash3((u * 0.7).floor() as i64, (v * 0.33).floor() as i64, 3, s);
            let curtain = if unit(h) < 0.3 { 0.18 } else { 0.0 };
            tint * (1.0 + 0.6 * refl) + Vector3::repeat(curtain * (0.6 + 0.4 * unit(mix64(h))))
        }
        MaterialKind::Trim => {
            let mut c = tint * (1.0 + 0.25 * fbm(pv, 3.0, 6, 0.62, fp, s ^ 0xee));
            c *= 1.0 - 0.4 * smoothstep(0.2, 0.6, fbm(pv, 0.7, 3, 0.5, fp, s ^ 0xef));
            c * grime(pv, fp, 0.8, s ^ 0xe0)
        }
        MaterialKind::Roof => {
            tint * (1.0 + 0.35 * fbm(pv, 6.0, 5, 0.65, fp, s ^ 0xf0)) * grime(pv, fp, 1.0, s)
        }
        MaterialKind::Marble => {
            let t = fbm(pv, 0.9, 5, 0.55, fp, s ^ 0xf1);
            let vein_phase = 7.0 * (pv.x + 0.6 * pv.y + 0.3 * pv.z) + 9.0 * t;
            let vein = (1.0 - vein_phase.sin().abs()).powi(6) * band(1.5, fp);
            let c = tint * (1.0 + 0.12 * fbm(pv, 6.0, 4, 0.6, fp, s ^ 0xf2));
            c * (1.0 - 0.55 * vein)
        }
        MaterialKind::Bronze => {
            let patina = smoothstep(-0.1, 0.4, fbm(pv, 1.8, 5, 0.6, fp, s ^ 0xf3));
            let c = lerp3(tint, Vector3::new(0.16, 0.3, 0.22), patina);
            c * (1.0 + 0.3 * fbm(pv, 9.0, 3, 0.6, fp, s ^ 0xf4))
        }
        MaterialKind::Bark => {
            let q = Vector3::new(pv.x * 9.0, pv.y * 9.0, pv.z * 1.2);
            let r = fbm(q, 1.0, 5, 0.6, fp * 9.0, s ^ 0xf5);
            tint * (0.7 + 0.6 * smoothstep(-0.5, 0.5, r))
        }
        MaterialKind::Foliage => {
            let leaves = fbm(pv, 5.0, 4, 0.55, fp, s ^ 0xf6);
            let clumps = fbm(pv, 0.8, 3, 0.5, fp, s ^ 0xf7);
            let light = smoothstep(-0.25, 0.35, leaves + 0.5 * clumps);
            lerp3(
                tint * 0.35,
                tint.component_mul(&Vector3::new(1.3, 1.2, 0.8)),
                light,
            )
        }
        MaterialKind::Metal => {
            let rust = smoothstep(0.2, 0.5, fbm(pv, 3.0, 4, 0.6, fp, s ^ 0xf8));
            lerp3(tint, Vector3::new(0.35, 0.17, 0.08), rust)
        }
        MaterialKind::Water => {
            let ripple = fbm(pv, 2.0, 5, 0.6, fp, s ^ 0xf9);
            tint * (1.0 + 0.5 * ripple)
        }
        MaterialKind::Poster => poster(u, v, tint, fp, s),
        MaterialKind::Wood => {
            let grain = (pv.x * 3.0 + pv.y * 3.0 + 6.0 * fbm(pv, 0.8, 3, 0.5, fp, s ^ 0xfa)).sin();
            tint * (0.8 + 0.25 * grain * band(1.0, fp)) * (1.0 + 0.2 * fbm(pv, 10.0, 3, 0.6, fp, s))
        }
    };
    c.map(|x| x.clamp(0.01, 0.95))
}

/// Posters: rectangles over three scales, each cell a random saturated colour
/// or left to the coarser level, plus "text" stripes at the finest scale.
fn poster(u: f64, v: f64, tint: Vector3<f64>, fp: f64, salt: u64) -> Vector3<f64> {
    const PALETTE: [[f64; 3]; 8] = [
        [0.85, 0.1, 0.08],
        [0.05, 0.2, 0.6],
        [0.9, 0.75, 0.1],
        [0.05, 0.05, 0.05],
        [0.9, 0.9, 0.88],
        [0.1, 0.5, 0.2],
        [0.6, 0.2, 0.5],
        [0.95, 0.45, 0.1],
    ];
    let mut c = tint;
    let mut cell = 0.45;
    for level in 0..3 {
        let (i, j) = ((u / cell).floor() as i64, (v / cell).floor() as i64);
        let h = hash3(i, j, level, salt);
        if unit(h) < 0.6 {
            let pick = Vector3::from(PALETTE[(mix64(h) % 8) as usize]);
            // Fade to the palette mean as cells shrink under the footprint.
            let w = 1.0 - smoothstep(0.25 * cell, cell, fp);
            c = lerp3(c, pick, w * 0.5 + 0.5 * w);
        }
        cell /= 2.9;
    }
    // Text lines: dark dashes on a 4 cm pitch.
    let line = (v / 0.04).floor();
    let word = hash3((u / 0.07).floor() as i64, line as i64, 9, salt);
    let in_line = ((v / 0.04).fract() - 0.5).abs() < 0.25;
    if in_line && unit(word) < 0.5 {
        let w = 1.0 - smoothstep(0.01, 0.04, fp);
        c = lerp3(c, Vector3::repeat(0.03), 0.8 * w);
    }
    c
}

/// Sky radiance seen along unit direction `d` (a function of direction only,
/// so the sky agrees between photos); below the horizon, distant haze.
pub fn sky(d: &Vector3<f64>, salt: u64) -> Vector3<f64> {
    if d.z < 0.0 {
        return Vector3::new(0.42, 0.4, 0.37);
    }
    let t = d.z.sqrt();
    let horizon = Vector3::new(0.85, 0.88, 0.92);
    let zenith = Vector3::new(0.32, 0.48, 0.85);
    let base = lerp3(horizon, zenith, t);
    let cloud = smoothstep(0.05, 0.6, fbm(*d, 2.5, 3, 0.5, 0.0, salt));
    lerp3(base, Vector3::new(0.95, 0.95, 0.95), 0.5 * cloud) * 1.2
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn perlin_is_bounded_and_deterministic() {
        let mut max: f64 = 0.0;
        for i in 0..10_000 {
            let p = Vector3::new(i as f64 * 0.173, (i % 97) as f64 * 0.311, (i % 13) as f64 * 0.77);
            let a = perlin(p, 5);
            assert_eq!(a, perlin(p, 5));
            max = max.max(a.abs());
        }
        assert!(max < 1.5 && max > 0.3, "{max}");
    }

    #[test]
    fn band_limits_fine_octaves() {
        let p = Vector3::new(1.3, 2.7, 0.4);
        // A footprint of 10 m leaves no octave of a 5 cycles/m noise.
        assert_eq!(fbm(p, 5.0, 6, 0.5, 10.0, 1), 0.0);
        assert!(fbm(p, 5.0, 6, 0.5, 0.001, 1) != 0.0);
    }
}
