//! Procedural site geometry: a plaza framed by buildings with relief
//! (recessed windows with reveals and mullions, sills, string courses,
//! cornices, chimneys), free-standing objects (fountain, columns, statues,
//! benches) and occluders (trees, lamp posts).
//!
//! The site is built from parametric patches (flat quads, surfaces of
//! revolution, lumpy blobs, the ground) that are tessellated at the end to a
//! common edge length chosen so the mesh meets the triangle budget: a larger
//! budget subdivides every surface, and curved or displaced ones gain detail.
//! Units are metres, up is +z, the plaza is centred on the origin.

use std::f64::consts::{PI, TAU};

use nalgebra::{Point2, Point3, Vector3};
use rand::Rng;

use super::texture::{Material, MaterialKind, perlin};
use crate::engine::mesh::Mesh;
use crate::engine::options::{self as opt, Checked};

/// Options of [`build_scene`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SiteOptions {
    /// Approximate number of triangles of the mesh. Default 150,000. Every
    /// surface is subdivided to one edge length chosen to meet it; a budget
    /// below what the shapes need at their coarsest is exceeded.
    pub triangles: usize,
    /// Half sizes of the plaza, metres: x in `plaza_half_x`, y in
    /// `plaza_half_y` (drawn uniformly). Default 16–22 and 13–18.
    pub plaza_half_x: (f64, f64),
    pub plaza_half_y: (f64, f64),
    /// Storeys of a building, drawn uniformly. Default 2–6.
    pub floors: (u32, u32),
}

impl Default for SiteOptions {
    fn default() -> Self {
        Self {
            triangles: 150_000,
            plaza_half_x: (16.0, 22.0),
            plaza_half_y: (13.0, 18.0),
            floors: (2, 6),
        }
    }
}

impl SiteOptions {
    /// Refuses plaza sizes that are not positive or not ordered, and no
    /// storey or storey ranges not ordered.
    pub fn check(&self) -> Checked {
        for (name, (lo, hi)) in [
            ("plaza_half_x", self.plaza_half_x),
            ("plaza_half_y", self.plaza_half_y),
        ] {
            opt::positive(&format!("{name}.0"), lo)?;
            opt::ordered(&format!("{name}.0"), lo, &format!("{name}.1"), hi)?;
        }
        opt::count_at_least("floors.0", self.floors.0 as usize, 1)?;
        opt::ordered_counts(
            "floors.0",
            self.floors.0 as usize,
            "floors.1",
            self.floors.1 as usize,
        )
    }
}

/// A building front facing the plaza: points `origin + u·along + z·up` for
/// `u` in `[0, width]`, `z` in `[0, height]`; `normal` points into the plaza.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Facade {
    pub origin: Point3<f64>,
    pub along: Vector3<f64>,
    pub normal: Vector3<f64>,
    pub width: f64,
    pub height: f64,
}

/// What camera placement needs to know about the site.
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    /// The open plaza (inside the building fronts), in xy.
    pub plaza_min: Point2<f64>,
    pub plaza_max: Point2<f64>,
    /// Footprints of free-standing things (centre, radius) cameras must avoid.
    pub obstacles: Vec<(Point2<f64>, f64)>,
    pub facades: Vec<Facade>,
}

impl Layout {
    /// Whether a camera at `p` (xy) is in the open: inside the plaza by
    /// `margin` and `margin` away from every obstacle.
    pub fn is_free(&self, p: &Point2<f64>, margin: f64) -> bool {
        p.x > self.plaza_min.x + margin
            && p.y > self.plaza_min.y + margin
            && p.x < self.plaza_max.x - margin
            && p.y < self.plaza_max.y - margin
            && self.obstacles.iter().all(|(c, r)| (p - c).norm() > r + margin)
    }
}

/// A generated site: its mesh, and per triangle its material and normal.
#[derive(Clone, Debug)]
pub struct Scene {
    pub mesh: Mesh,
    /// The material palette.
    pub materials: Vec<Material>,
    /// Index into `materials` of each triangle.
    pub triangle_material: Vec<u32>,
    /// Unit normal of each triangle (zero for degenerate ones).
    pub normals: Vec<Vector3<f64>>,
    pub layout: Layout,
    /// Unit direction towards the sun.
    pub sun_dir: Vector3<f64>,
    /// Salt of the sky's clouds.
    pub sky_salt: u64,
}

type SurfaceFn = Box<dyn Fn(f64, f64) -> Point3<f64>>;

struct Patch {
    f: SurfaceFn,
    /// Lengths along s and t, metres (sets the tessellation for the budget).
    len: [f64; 2],
    min_res: [u32; 2],
    material: u32,
}

struct Builder {
    patches: Vec<Patch>,
    materials: Vec<Material>,
}

impl Builder {
    fn material(&mut self, kind: MaterialKind, tint: [f64; 3], rng: &mut impl Rng) -> u32 {
        self.materials.push(Material {
            kind,
            tint,
            salt: rng.random(),
        });
        (self.materials.len() - 1) as u32
    }

    fn patch(&mut self, f: SurfaceFn, len: [f64; 2], min_res: [u32; 2], material: u32) {
        if len[0] > 1e-6 && len[1] > 1e-6 {
            self.patches.push(Patch {
                f,
                len,
                min_res,
                material,
            });
        }
    }

    /// The parallelogram `o + s·a + t·b`.
    fn quad(&mut self, o: Point3<f64>, a: Vector3<f64>, b: Vector3<f64>, material: u32) {
        let len = [a.norm(), b.norm()];
        self.patch(Box::new(move |s, t| o + a * s + b * t), len, [1, 1], material);
    }

    /// The box with corner `o` and edges `a`, `b`, `c` (`c` up): five faces,
    /// or six with `bottom`.
    fn boxed(
        &mut self,
        o: Point3<f64>,
        a: Vector3<f64>,
        b: Vector3<f64>,
        c: Vector3<f64>,
        material: u32,
        bottom: bool,
    ) {
        self.quad(o, a, c, material);
        self.quad(o + b, a, c, material);
        self.quad(o, b, c, material);
        self.quad(o + a, b, c, material);
        self.quad(o + c, a, b, material);
        if bottom {
            self.quad(o, a, b, material);
        }
    }

    /// A surface of revolution about the vertical through `base`: `profile`
    /// is a polyline of (radius, height) pairs; one patch per segment keeps
    /// its corners sharp.
    fn revolve(&mut self, base: Point3<f64>, profile: &[(f64, f64)], segments: u32, material: u32) {
        for w in profile.windows(2) {
            let ((r0, z0), (r1, z1)) = (w[0], w[1]);
            let len = [TAU * r0.max(r1), ((r1 - r0).powi(2) + (z1 - z0).powi(2)).sqrt()];
            self.patch(
                Box::new(move |s, t| {
                    let (sin, cos) = (TAU * s).sin_cos();
                    let r = r0 + (r1 - r0) * t;
                    base + Vector3::new(r * cos, r * sin, z0 + (z1 - z0) * t)
                }),
                len,
                [segments, 1],
                material,
            );
        }
    }

    /// A lumpy ellipsoid: radii displaced by two octaves of noise of the
    /// direction, so finer tessellation shows finer relief.
    fn blob(&mut self, centre: Point3<f64>, radii: Vector3<f64>, lumps: f64, salt: u64, material: u32) {
        let len = [TAU * radii.x.max(radii.y), PI * radii.z];
        self.patch(
            Box::new(move |s, t| {
                let (st, ct) = (TAU * s).sin_cos();
                let (sp, cp) = (PI * t).sin_cos();
                let d = Vector3::new(sp * ct, sp * st, cp);
                let r = 1.0 + lumps * (perlin(d * 1.7, salt) + 0.5 * perlin(d * 4.1, salt ^ 1));
                centre + d.component_mul(&radii) * r
            }),
            len,
            [32, 16],
            material,
        );
    }

    /// Tessellate every patch to edge length about `h`, or coarser where the
    /// budget allows; returns the mesh and per-triangle materials.
    fn finish(self, budget: usize) -> (Mesh, Vec<u32>, Vec<Material>) {
        let res = |p: &Patch, h: f64| -> (u64, u64) {
            let n = |len: f64, min: u32| ((len / h).ceil() as u64).clamp(min as u64, 1 << 20);
            (n(p.len[0], p.min_res[0]), n(p.len[1], p.min_res[1]))
        };
        let count = |h: f64| -> u64 {
            self.patches
                .iter()
                .map(|p| {
                    let (a, b) = res(p, h);
                    2 * a * b
                })
                .sum()
        };
        // Bisection in log h: the count decreases with h.
        let (mut lo, mut hi) = (1e-3f64, 1e3f64);
        for _ in 0..60 {
            let mid = (lo * hi).sqrt();
            if count(mid) > budget as u64 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let h = hi;
        let mut positions = Vec::new();
        let mut triangles = Vec::new();
        let mut materials = Vec::new();
        for p in &self.patches {
            let (nu, nv) = res(p, h);
            let (nu, nv) = (nu as u32, nv as u32);
            let base = positions.len() as u32;
            for j in 0..=nv {
                for i in 0..=nu {
                    positions.push((p.f)(i as f64 / nu as f64, j as f64 / nv as f64));
                }
            }
            for j in 0..nv {
                for i in 0..nu {
                    let k = base + j * (nu + 1) + i;
                    triangles.push([k, k + 1, k + nu + 2]);
                    triangles.push([k, k + nu + 2, k + nu + 1]);
                    materials.push(p.material);
                    materials.push(p.material);
                }
            }
        }
        let mesh = Mesh::new(positions, triangles).expect("tessellation yields a valid mesh");
        (mesh, materials, self.materials)
    }
}

fn range(rng: &mut impl Rng, (a, b): (f64, f64)) -> f64 {
    if b > a { rng.random_range(a..b) } else { a }
}

fn jitter_tint(rng: &mut impl Rng, base: [f64; 3], amount: f64) -> [f64; 3] {
    let l = 1.0 + rng.random_range(-amount..amount);
    base.map(|c| (c * l * (1.0 + rng.random_range(-0.06..0.06))).clamp(0.02, 0.95))
}

const FACADE_TINTS: [[f64; 3]; 6] = [
    [0.62, 0.5, 0.38],
    [0.7, 0.64, 0.52],
    [0.55, 0.32, 0.22],
    [0.72, 0.58, 0.3],
    [0.5, 0.5, 0.48],
    [0.68, 0.42, 0.3],
];

/// Build a site from `rng`. Deterministic for a given RNG state.
pub fn build_scene(options: &SiteOptions, rng: &mut impl Rng) -> Scene {
    let mut b = Builder {
        patches: Vec::new(),
        materials: Vec::new(),
    };
    let hx = range(rng, options.plaza_half_x);
    let hy = range(rng, options.plaza_half_y);
    let depth = 10.0;
    let margin = depth + 14.0;

    // Ground: one patch with a gentle relief (a few centimetres).
    let paving = b.material(
        MaterialKind::Paving,
        jitter_tint(rng, [0.55, 0.52, 0.47], 0.1),
        rng,
    );
    let relief_salt: u64 = rng.random();
    let (gx, gy) = (hx + margin, hy + margin);
    b.patch(
        Box::new(move |s, t| {
            let x = -gx + 2.0 * gx * s;
            let y = -gy + 2.0 * gy * t;
            let z = 0.05 * perlin(Vector3::new(x / 7.0, y / 7.0, 0.5), relief_salt);
            Point3::new(x, y, z)
        }),
        [2.0 * gx, 2.0 * gy],
        [8, 8],
        paving,
    );

    // Buildings on four sides; the x sides run past the corners.
    let mut facades = Vec::new();
    let sides = [
        (
            Vector3::y(),
            Point3::new(hx + depth, -hy, 0.0),
            2.0 * (hx + depth),
        ),
        (-Vector3::x(), Point3::new(hx, hy, 0.0), 2.0 * hy),
        (
            -Vector3::y(),
            Point3::new(-hx - depth, hy, 0.0),
            2.0 * (hx + depth),
        ),
        (Vector3::x(), Point3::new(-hx, -hy, 0.0), 2.0 * hy),
    ];
    for (side, &(normal, start, length)) in sides.iter().enumerate() {
        let along = Vector3::z().cross(&normal);
        let mut u = 0.0;
        let mut first = true;
        while length - u > 3.0 {
            let mut w = rng.random_range(7.0..14.0f64).min(length - u);
            if length - u - w < 4.0 {
                w = length - u;
            }
            // Streets: gaps between buildings, never at the corners, one side kept closed.
            if !first && side != 0 && length - u - w > 6.0 && rng.random_bool(0.18) {
                u += rng.random_range(5.0..8.0);
                first = false;
                continue;
            }
            first = false;
            let facade = Facade {
                origin: start + along * u,
                along,
                normal,
                width: w,
                height: 0.0,
            };
            facades.push(building(&mut b, facade, depth, options, rng));
            u += w;
        }
    }

    let plaza_min = Point2::new(-hx, -hy);
    let plaza_max = Point2::new(hx, hy);
    let mut obstacles: Vec<(Point2<f64>, f64)> = Vec::new();
    // Place a footprint of radius r at least `gap` from the fronts and others.
    let mut place = |rng: &mut dyn rand::RngCore, r: f64, wall: Option<(f64, f64)>, centre: bool| {
        for _ in 0..200 {
            let p = if centre {
                Point2::new(rng.random_range(-0.3..0.3) * hx, rng.random_range(-0.3..0.3) * hy)
            } else if let Some((dmin, dmax)) = wall {
                // Near a random front.
                let d = rng.random_range(dmin..dmax) + r;
                match rng.random_range(0..4) {
                    0 => Point2::new(rng.random_range(-hx + d..hx - d), -hy + d),
                    1 => Point2::new(hx - d, rng.random_range(-hy + d..hy - d)),
                    2 => Point2::new(rng.random_range(-hx + d..hx - d), hy - d),
                    _ => Point2::new(-hx + d, rng.random_range(-hy + d..hy - d)),
                }
            } else {
                Point2::new(
                    rng.random_range(-hx + r + 2.0..hx - r - 2.0),
                    rng.random_range(-hy + r + 2.0..hy - r - 2.0),
                )
            };
            let ok = p.x.abs() + r < hx - 0.8
                && p.y.abs() + r < hy - 0.8
                && obstacles.iter().all(|(c, rc)| (p - c).norm() > r + rc + 1.5);
            if ok {
                obstacles.push((p, r));
                return Some(p);
            }
        }
        None
    };
    let ground = |p: Point2<f64>| Point3::new(p.x, p.y, -0.2);

    // Fountain: basin wall, rim, water, pedestal, bowl, finial.
    if rng.random_bool(0.85) {
        let r = rng.random_range(2.5..3.5);
        if let Some(c) = place(rng, r, None, true) {
            let stone = b.material(MaterialKind::Trim, jitter_tint(rng, [0.7, 0.68, 0.62], 0.1), rng);
            let water = b.material(MaterialKind::Water, [0.18, 0.28, 0.32], rng);
            let marble = b.material(
                MaterialKind::Marble,
                jitter_tint(rng, [0.8, 0.78, 0.74], 0.05),
                rng,
            );
            let c3 = ground(c);
            let h = rng.random_range(0.5..0.8);
            b.revolve(
                c3,
                &[
                    (r, 0.0),
                    (r, h),
                    (r + 0.12, h + 0.05),
                    (r + 0.1, h + 0.15),
                    (r - 0.3, h + 0.15),
                    (r - 0.3, 0.0),
                ],
                48,
                stone,
            );
            b.revolve(c3, &[(0.0, h - 0.1), (r - 0.3, h - 0.1)], 48, water);
            let ph = rng.random_range(1.4..2.2);
            b.revolve(c3, &[(0.5, 0.0), (0.5, 0.4), (0.3, 0.5), (0.25, ph)], 24, marble);
            let br = rng.random_range(0.8..1.3);
            b.revolve(
                c3 + Vector3::z() * ph,
                &[
                    (0.25, 0.0),
                    (br, 0.35),
                    (br + 0.05, 0.45),
                    (br - 0.1, 0.45),
                    (0.0, 0.3),
                ],
                32,
                marble,
            );
            let salt = rng.random();
            b.blob(
                c3 + Vector3::z() * (ph + 0.9),
                Vector3::new(0.3, 0.3, 0.5),
                0.15,
                salt,
                marble,
            );
        }
    }
    // Columns, some carrying a statue.
    for _ in 0..rng.random_range(2..=4) {
        let r = rng.random_range(0.3..0.5);
        if let Some(c) = place(rng, r + 0.3, None, false) {
            let m = b.material(
                MaterialKind::Marble,
                jitter_tint(rng, [0.75, 0.72, 0.66], 0.1),
                rng,
            );
            let height = rng.random_range(4.5..8.0);
            let c3 = ground(c);
            b.revolve(
                c3,
                &[
                    (r + 0.3, 0.0),
                    (r + 0.3, 0.6),
                    (r + 0.1, 0.7),
                    (r, 0.9),
                    (r * 0.85, height - 0.6),
                    (r + 0.15, height - 0.4),
                    (r + 0.3, height - 0.3),
                    (r + 0.3, height),
                    (0.0, height),
                ],
                32,
                m,
            );
            if rng.random_bool(0.5) {
                let bronze = b.material(MaterialKind::Bronze, [0.35, 0.24, 0.13], rng);
                let salt = rng.random();
                b.blob(
                    c3 + Vector3::z() * (height + 0.7),
                    Vector3::new(0.4, 0.35, 0.75),
                    0.2,
                    salt,
                    bronze,
                );
            }
        }
    }
    // Statues: a pedestal with a body and a head.
    for _ in 0..rng.random_range(1..=3) {
        if let Some(c) = place(rng, 1.0, None, false) {
            let stone = b.material(MaterialKind::Stone, jitter_tint(rng, [0.6, 0.58, 0.55], 0.1), rng);
            let kind = if rng.random_bool(0.5) {
                MaterialKind::Bronze
            } else {
                MaterialKind::Marble
            };
            let tint = if kind == MaterialKind::Bronze {
                [0.35, 0.24, 0.13]
            } else {
                [0.82, 0.8, 0.76]
            };
            let body = b.material(kind, tint, rng);
            let ph = rng.random_range(1.0..1.8);
            let s = rng.random_range(0.6..0.8);
            let c3 = ground(c);
            b.boxed(
                c3 + Vector3::new(-s, -s, 0.0),
                Vector3::x() * 2.0 * s,
                Vector3::y() * 2.0 * s,
                Vector3::z() * (ph + 0.2),
                stone,
                false,
            );
            b.boxed(
                c3 + Vector3::new(-s - 0.1, -s - 0.1, ph + 0.2),
                Vector3::x() * (2.0 * s + 0.2),
                Vector3::y() * (2.0 * s + 0.2),
                Vector3::z() * 0.15,
                stone,
                true,
            );
            let top = ph + 0.35;
            let bh = rng.random_range(0.7..1.0);
            let (s1, s2): (u64, u64) = (rng.random(), rng.random());
            b.blob(
                c3 + Vector3::z() * (top + bh),
                Vector3::new(0.45, 0.35, bh),
                0.22,
                s1,
                body,
            );
            b.blob(
                c3 + Vector3::z() * (top + 2.0 * bh + 0.2),
                Vector3::new(0.2, 0.2, 0.26),
                0.12,
                s2,
                body,
            );
        }
    }
    // Benches.
    for _ in 0..rng.random_range(2..=4) {
        if let Some(c) = place(rng, 1.0, Some((1.0, 4.0)), false) {
            let wood = b.material(MaterialKind::Wood, jitter_tint(rng, [0.45, 0.3, 0.18], 0.15), rng);
            let metal = b.material(MaterialKind::Metal, [0.12, 0.14, 0.13], rng);
            let (a, bb) = if rng.random_bool(0.5) {
                (Vector3::x() * 1.8, Vector3::y() * 0.5)
            } else {
                (Vector3::y() * 1.8, Vector3::x() * 0.5)
            };
            let o = ground(c) - a * 0.5 - bb * 0.5;
            b.boxed(o + Vector3::z() * 0.62, a, bb, Vector3::z() * 0.06, wood, true);
            for k in [0.05, 0.9] {
                b.boxed(o + a * k, a * 0.05, bb, Vector3::z() * 0.64, metal, false);
            }
        }
    }
    // Trees in front of the facades: trunk and foliage crown.
    for _ in 0..rng.random_range(3..=6) {
        let cr = rng.random_range(1.8..2.8);
        if let Some(c) = place(rng, cr * 0.6, Some((1.5, 4.0)), false) {
            let bark = b.material(MaterialKind::Bark, jitter_tint(rng, [0.3, 0.22, 0.15], 0.15), rng);
            let leaves = b.material(
                MaterialKind::Foliage,
                jitter_tint(rng, [0.2, 0.35, 0.12], 0.2),
                rng,
            );
            let th = rng.random_range(2.5..3.8);
            let c3 = ground(c);
            b.revolve(c3, &[(0.3, 0.0), (0.2, 0.6), (0.17, th + 0.5)], 16, bark);
            let salt = rng.random();
            b.blob(
                c3 + Vector3::z() * (th + cr * 0.8),
                Vector3::new(cr, cr, cr * 0.85),
                0.25,
                salt,
                leaves,
            );
        }
    }
    // Lamp posts.
    for _ in 0..rng.random_range(4..=8) {
        if let Some(c) = place(rng, 0.3, Some((0.8, 3.0)), false) {
            let metal = b.material(MaterialKind::Metal, jitter_tint(rng, [0.08, 0.12, 0.1], 0.3), rng);
            let glass = b.material(MaterialKind::Glass, [0.6, 0.6, 0.5], rng);
            let h = rng.random_range(3.5..5.0);
            let c3 = ground(c);
            b.revolve(
                c3,
                &[(0.15, 0.0), (0.12, 0.4), (0.07, 0.5), (0.06, h), (0.0, h)],
                12,
                metal,
            );
            b.revolve(
                c3 + Vector3::z() * h,
                &[(0.06, 0.0), (0.22, 0.15), (0.2, 0.55), (0.0, 0.6)],
                12,
                glass,
            );
        }
    }

    let (mesh, triangle_material, materials) = b.finish(options.triangles);
    let normals = (0..mesh.num_triangles())
        .map(|i| mesh.triangle_normal(i))
        .collect();
    let elevation = rng.random_range(35.0f64..55.0).to_radians();
    let azimuth = rng.random_range(0.0..TAU);
    let sun_dir = Vector3::new(
        elevation.cos() * azimuth.cos(),
        elevation.cos() * azimuth.sin(),
        elevation.sin(),
    );
    Scene {
        mesh,
        materials,
        triangle_material,
        normals,
        layout: Layout {
            plaza_min,
            plaza_max,
            obstacles,
            facades,
        },
        sun_dir,
        sky_salt: rng.random(),
    }
}

/// One building: the detailed front, plain sides and back, a flat roof with
/// chimneys. Returns the front with its height filled in.
fn building(b: &mut Builder, mut f: Facade, depth: f64, options: &SiteOptions, rng: &mut impl Rng) -> Facade {
    let floors = rng.random_range(options.floors.0..=options.floors.1.max(options.floors.0));
    let fh = rng.random_range(3.0..3.6);
    let height = floors as f64 * fh;
    f.height = height;
    let (o, e, n, up) = (f.origin, f.along, f.normal, Vector3::z());
    let w = f.width;
    let kind = if rng.random_bool(0.5) {
        MaterialKind::Stone
    } else {
        MaterialKind::Plaster
    };
    let base_tint = FACADE_TINTS[rng.random_range(0..FACADE_TINTS.len())];
    let tint = jitter_tint(rng, base_tint, 0.1);
    let wall = b.material(kind, tint, rng);
    let trim = b.material(MaterialKind::Trim, jitter_tint(rng, [0.75, 0.72, 0.66], 0.1), rng);
    let roof = b.material(MaterialKind::Roof, jitter_tint(rng, [0.25, 0.24, 0.23], 0.2), rng);
    let glass = b.material(
        MaterialKind::Glass,
        jitter_tint(rng, [0.07, 0.09, 0.11], 0.3),
        rng,
    );
    let frame = b.material(MaterialKind::Metal, jitter_tint(rng, [0.5, 0.5, 0.48], 0.4), rng);
    let below = -0.3;

    // Body: sides, back and roof (the front is built below, with openings).
    let back = -n * depth;
    let vertical = up * (height - below);
    let base = o + up * below;
    b.quad(base, back, vertical, wall);
    b.quad(base + e * w, back, vertical, wall);
    b.quad(base + back, e * w, vertical, wall);
    b.quad(o + up * height, e * w, back, roof);
    for _ in 0..rng.random_range(0..=2) {
        let (cu, cd) = (
            rng.random_range(0.5..(w - 1.5).max(0.6)),
            rng.random_range(2.0..depth - 2.0),
        );
        b.boxed(
            o + up * height + e * cu - n * cd,
            e * 0.8,
            -n * 0.6,
            up * rng.random_range(0.8..1.6),
            wall,
            false,
        );
    }

    // Openings: bays across, one window per bay and floor.
    let bays = ((w / rng.random_range(2.6..3.6)).round() as usize).max(1);
    let bw = w / bays as f64;
    let ww = bw * rng.random_range(0.38..0.55);
    let wh = (fh * rng.random_range(0.42..0.55)).min(fh - 1.3);
    let sill = 0.9;
    let shop = rng.random_bool(0.5);
    let recess = rng.random_range(0.18..0.32);
    let hood = rng.random_bool(0.5);
    let mut ucuts = vec![0.0];
    for i in 0..bays {
        let a = i as f64 * bw + 0.5 * (bw - ww);
        ucuts.push(a);
        ucuts.push(a + ww);
    }
    ucuts.push(w);
    let poster = b.material(
        MaterialKind::Poster,
        jitter_tint(rng, [0.8, 0.78, 0.72], 0.1),
        rng,
    );
    for k in 0..floors {
        let z0 = k as f64 * fh;
        let (s0, h0) = if k == 0 && shop {
            (0.45, (fh - 0.8).min(2.6))
        } else {
            (sill, wh)
        };
        let zcuts = [if k == 0 { below } else { z0 }, z0 + s0, z0 + s0 + h0, z0 + fh];
        for r in 0..3 {
            for j in 0..ucuts.len() - 1 {
                let (u0, u1) = (ucuts[j], ucuts[j + 1]);
                let (za, zb) = (zcuts[r], zcuts[r + 1]);
                let opening = r == 1 && j % 2 == 1;
                let corner = o + e * u0 + up * za;
                let (du, dz) = (e * (u1 - u0), up * (zb - za));
                if !opening {
                    b.quad(corner, du, dz, wall);
                    // Posters on wide ground-floor piers.
                    if k == 0 && r == 1 && u1 - u0 > 1.1 && rng.random_bool(0.35) {
                        let ph = (zb - za - 0.3).min(1.3);
                        b.quad(
                            o + e * (u0 + 0.15) + up * (za + 0.15) + n * 0.01,
                            e * (u1 - u0 - 0.3),
                            up * ph,
                            poster,
                        );
                    }
                    continue;
                }
                // Recessed opening: glass at the back, four reveals.
                let d = -n * recess;
                b.quad(corner + d, du, dz, glass);
                b.quad(corner, d, dz, trim);
                b.quad(corner + du, d, dz, trim);
                b.quad(corner, du, d, trim);
                b.quad(corner + dz, du, d, trim);
                // Mullion and transom.
                let bar = 0.06;
                b.boxed(
                    corner + d + e * (0.5 * (u1 - u0) - 0.5 * bar),
                    e * bar,
                    n * 0.05,
                    dz,
                    frame,
                    true,
                );
                b.boxed(
                    corner + d + up * (0.62 * (zb - za)),
                    du,
                    n * 0.05,
                    up * bar,
                    frame,
                    true,
                );
                // Sill and hood.
                let x = 0.08;
                b.boxed(
                    corner - e * x - up * 0.08,
                    du + e * 2.0 * x,
                    n * 0.09,
                    up * 0.08,
                    trim,
                    true,
                );
                if hood {
                    b.boxed(
                        corner + dz - e * 0.12,
                        du + e * 0.24,
                        n * 0.07,
                        up * 0.16,
                        trim,
                        true,
                    );
                }
            }
        }
        // String course at each floor line.
        if k > 0 {
            b.boxed(o + up * (z0 - 0.1), e * w, n * 0.12, up * 0.18, trim, true);
        }
    }
    // Plinth and cornice.
    b.boxed(
        o + up * below,
        e * w,
        n * 0.05,
        up * (0.3 - below).min(0.75),
        trim,
        false,
    );
    b.boxed(
        o + up * (height - 0.4) - e * 0.15,
        e * (w + 0.3),
        n * 0.45,
        up * 0.4,
        trim,
        true,
    );
    f
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn meets_the_triangle_budget_and_scales() {
        for budget in [60_000usize, 400_000] {
            let options = SiteOptions {
                triangles: budget,
                ..Default::default()
            };
            let scene = build_scene(&options, &mut ChaCha8Rng::seed_from_u64(3));
            let n = scene.mesh.num_triangles();
            assert!(n <= budget && n as f64 > 0.8 * budget as f64, "{n} for {budget}");
            assert_eq!(scene.triangle_material.len(), n);
            assert_eq!(scene.normals.len(), n);
            assert!(scene.layout.facades.len() >= 6);
            let b = scene.mesh.bounds();
            assert!(b.max.z > 6.0 && b.min.z < 0.0);
        }
    }

    #[test]
    fn free_space_excludes_obstacles() {
        let scene = build_scene(&SiteOptions::default(), &mut ChaCha8Rng::seed_from_u64(9));
        let l = &scene.layout;
        assert!(!l.obstacles.is_empty());
        for (c, _) in &l.obstacles {
            assert!(!l.is_free(c, 0.0));
        }
        assert!(!l.is_free(&Point2::new(l.plaza_max.x + 1.0, 0.0), 0.0));
    }
}
