//! The pinhole camera and its conversions to other tools' conventions.
//!
//! Internal convention (COLMAP's): the camera looks down +z, x right, y down;
//! pixel (0, 0) is the top-left *corner* of the top-left pixel, so the centre
//! of that pixel is (0.5, 0.5). A point in the camera frame projects as
//! `u = fx * x' + cx`, `v = fy * y' + cy`, where `(x', y')` are the normalised
//! coordinates `(x/z, y/z)` after lens distortion (radial k1, k2 and, for
//! OpenCV models, tangential p1, p2).
//!
//! Conversions happen here, at the border, and nowhere else:
//! - COLMAP: identical conventions; quaternion `[w, x, y, z]` of `cam_from_world`.
//! - Bundler: camera looks down −z, y up, image origin at the image centre.
//! - OpenCV: pixel centres at integer coordinates (cx shifted by 0.5).
//! - OpenGL: eye looks down −z, y up; a projection matrix to clip space.

use nalgebra::{Matrix3, Matrix4, Point2, Point3, Rotation3, Unit, UnitQuaternion, Vector2, Vector3};
use serde::{Deserialize, Serialize};

use super::rigid::{Rigid3, RigidJson};

use crate::engine::cmp::not_above;

/// A ray: `origin + t * dir`, `dir` of unit length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    pub origin: Point3<f64>,
    pub dir: Unit<Vector3<f64>>,
}

impl Ray {
    pub fn new(origin: Point3<f64>, dir: Vector3<f64>) -> Self {
        Self {
            origin,
            dir: Unit::new_normalize(dir),
        }
    }

    pub fn at(&self, t: f64) -> Point3<f64> {
        self.origin + self.dir.into_inner() * t
    }
}

/// Lens distortion on normalised coordinates (Brown–Conrady, OpenCV order).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Distortion {
    #[serde(default)]
    pub k1: f64,
    #[serde(default)]
    pub k2: f64,
    #[serde(default)]
    pub p1: f64,
    #[serde(default)]
    pub p2: f64,
}

impl Distortion {
    pub fn is_zero(&self) -> bool {
        self.k1 == 0.0 && self.k2 == 0.0 && self.p1 == 0.0 && self.p2 == 0.0
    }

    /// Distorted normalised coordinates of undistorted `(x, y)`.
    pub fn apply(&self, p: Vector2<f64>) -> Vector2<f64> {
        if self.is_zero() {
            return p;
        }
        let (x, y) = (p.x, p.y);
        let r2 = x * x + y * y;
        let radial = 1.0 + self.k1 * r2 + self.k2 * r2 * r2;
        Vector2::new(
            x * radial + 2.0 * self.p1 * x * y + self.p2 * (r2 + 2.0 * x * x),
            y * radial + self.p1 * (r2 + 2.0 * y * y) + 2.0 * self.p2 * x * y,
        )
    }

    /// Inverse of [`apply`](Self::apply) by Newton's method; `None` where it
    /// does not converge (outside the region where the model is invertible).
    pub fn remove(&self, distorted: Vector2<f64>) -> Option<Vector2<f64>> {
        if self.is_zero() {
            return Some(distorted);
        }
        let mut p = distorted;
        for _ in 0..50 {
            let f = self.apply(p) - distorted;
            if f.norm() < 1e-14 {
                return Some(p);
            }
            // Jacobian of apply at p.
            let (x, y) = (p.x, p.y);
            let r2 = x * x + y * y;
            let radial = 1.0 + self.k1 * r2 + self.k2 * r2 * r2;
            let d_radial = self.k1 + 2.0 * self.k2 * r2; // d radial / d r2
            let j00 = radial + 2.0 * x * x * d_radial + 2.0 * self.p1 * y + 6.0 * self.p2 * x;
            let j01 = 2.0 * x * y * d_radial + 2.0 * self.p1 * x + 2.0 * self.p2 * y;
            let j10 = 2.0 * x * y * d_radial + 2.0 * self.p1 * x + 2.0 * self.p2 * y;
            let j11 = radial + 2.0 * y * y * d_radial + 6.0 * self.p1 * y + 2.0 * self.p2 * x;
            let det = j00 * j11 - j01 * j10;
            if det.abs() < 1e-15 || !det.is_finite() {
                return None;
            }
            // Damped step: strong barrel distortion near the image edge makes
            // the full Newton step overshoot; halve it until the residual drops.
            let step = Vector2::new(j11 * f.x - j01 * f.y, -j10 * f.x + j00 * f.y) / det;
            let residual = f.norm();
            let mut scale = 1.0;
            loop {
                let candidate = p - step * scale;
                if (self.apply(candidate) - distorted).norm() < residual || scale < 1e-3 {
                    p = candidate;
                    break;
                }
                scale *= 0.5;
            }
        }
        let residual = (self.apply(p) - distorted).norm();
        (residual < 1e-9).then_some(p)
    }
}

/// Intrinsics of a pinhole camera with optional distortion, in pixels.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Intrinsics {
    pub width: u32,
    pub height: u32,
    pub fx: f64,
    pub fy: f64,
    pub cx: f64,
    pub cy: f64,
    #[serde(default, skip_serializing_if = "Distortion::is_zero")]
    pub distortion: Distortion,
}

impl Intrinsics {
    /// The paper's model: one focal length, principal point at the centre, no distortion.
    pub fn centred(width: u32, height: u32, focal_px: f64) -> Self {
        Self {
            width,
            height,
            fx: focal_px,
            fy: focal_px,
            cx: width as f64 / 2.0,
            cy: height as f64 / 2.0,
            distortion: Distortion::default(),
        }
    }

    pub fn k_matrix(&self) -> Matrix3<f64> {
        Matrix3::new(self.fx, 0.0, self.cx, 0.0, self.fy, self.cy, 0.0, 0.0, 1.0)
    }

    /// The same camera on an image resized by `factor` (0.5 halves it).
    /// Pixel-corner origin makes this a plain multiplication.
    pub fn scaled(&self, factor: f64) -> Self {
        Self {
            width: ((self.width as f64) * factor).round() as u32,
            height: ((self.height as f64) * factor).round() as u32,
            fx: self.fx * factor,
            fy: self.fy * factor,
            cx: self.cx * factor,
            cy: self.cy * factor,
            distortion: self.distortion,
        }
    }

    /// Whether the radial distortion is one a lens has over the image:
    /// the distorted radius `r·(1 + k1 r² + k2 r⁴)` grows with `r` out to 1.2 ×
    /// the corner's undistorted radius (so the model folds no part of the
    /// image onto another), and no pixel moves by more than 30 % of its radius.
    pub fn has_plausible_radial(&self) -> bool {
        let (k, d) = (self, &self.distortion);
        if d.k1 == 0.0 && d.k2 == 0.0 {
            return true;
        }
        // The corner's normalised radius, taken without distortion (the
        // distortion is a few tens of % at most; 1.2 × covers the difference).
        let (hw, hh) = (k.width as f64 / k.fx, k.height as f64 / k.fy);
        let r_max = 1.2 * 0.5 * (hw * hw + hh * hh).sqrt();
        (0..=40).all(|i| {
            let r = r_max * i as f64 / 40.0;
            let r2 = r * r;
            let slope = 1.0 + 3.0 * d.k1 * r2 + 5.0 * d.k2 * r2 * r2;
            let factor = 1.0 + d.k1 * r2 + d.k2 * r2 * r2;
            slope > 0.05 && (factor - 1.0).abs() <= 0.3
        })
    }

    /// Pixel of a point in the camera frame; `None` behind or on the image plane.
    pub fn project(&self, point_in_cam: &Point3<f64>) -> Option<Point2<f64>> {
        if not_above(point_in_cam.z, 1e-12) {
            return None;
        }
        let n = self.distortion.apply(Vector2::new(
            point_in_cam.x / point_in_cam.z,
            point_in_cam.y / point_in_cam.z,
        ));
        Some(Point2::new(self.fx * n.x + self.cx, self.fy * n.y + self.cy))
    }

    /// Undistorted normalised coordinates `(x/z, y/z)` of a pixel.
    pub fn normalise(&self, pixel: &Point2<f64>) -> Option<Vector2<f64>> {
        let d = Vector2::new((pixel.x - self.cx) / self.fx, (pixel.y - self.cy) / self.fy);
        self.distortion.remove(d)
    }

    /// Unit direction in the camera frame through a pixel.
    pub fn ray_dir_in_cam(&self, pixel: &Point2<f64>) -> Option<Unit<Vector3<f64>>> {
        let n = self.normalise(pixel)?;
        Some(Unit::new_normalize(Vector3::new(n.x, n.y, 1.0)))
    }

    /// Whether a pixel lies on the image.
    pub fn contains(&self, pixel: &Point2<f64>) -> bool {
        pixel.x >= 0.0 && pixel.y >= 0.0 && pixel.x < self.width as f64 && pixel.y < self.height as f64
    }
}

/// A calibrated camera: intrinsics and the pose `cam_from_world`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub intrinsics: Intrinsics,
    pub cam_from_world: Rigid3,
}

impl Camera {
    pub fn new(intrinsics: Intrinsics, cam_from_world: Rigid3) -> Self {
        Self {
            intrinsics,
            cam_from_world,
        }
    }

    /// The camera centre in world coordinates.
    pub fn position(&self) -> Point3<f64> {
        Point3::from(-(self.cam_from_world.rotation.inverse() * self.cam_from_world.translation))
    }

    /// The viewing direction (+z of the camera) in world coordinates.
    pub fn view_dir_in_world(&self) -> Vector3<f64> {
        self.cam_from_world.rotation.inverse() * Vector3::z()
    }

    /// Pixel of a world point; `None` behind the camera.
    pub fn project(&self, point_in_world: &Point3<f64>) -> Option<Point2<f64>> {
        self.intrinsics
            .project(&self.cam_from_world.transform_point(point_in_world))
    }

    /// Depth (camera z) of a world point.
    pub fn depth_of(&self, point_in_world: &Point3<f64>) -> f64 {
        self.cam_from_world.transform_point(point_in_world).z
    }

    /// The ray in world coordinates from the camera centre through a pixel.
    pub fn ray_in_world(&self, pixel: &Point2<f64>) -> Option<Ray> {
        let dir_in_cam = self.intrinsics.ray_dir_in_cam(pixel)?;
        let dir_in_world = self.cam_from_world.rotation.inverse() * dir_in_cam.into_inner();
        Some(Ray {
            origin: self.position(),
            dir: Unit::new_unchecked(dir_in_world),
        })
    }

    /// The world point at camera depth `depth` (z, not range) seen at `pixel`.
    pub fn unproject(&self, pixel: &Point2<f64>, depth: f64) -> Option<Point3<f64>> {
        let n = self.intrinsics.normalise(pixel)?;
        let point_in_cam = Point3::new(n.x * depth, n.y * depth, depth);
        Some(self.cam_from_world.inverse().transform_point(&point_in_cam))
    }

    /// Camera with a look-at pose: at `eye`, looking at `target`, with image
    /// "up" as close as possible to `up_in_world`.
    pub fn look_at(
        intrinsics: Intrinsics,
        eye: Point3<f64>,
        target: Point3<f64>,
        up_in_world: Vector3<f64>,
    ) -> Self {
        let z = (target - eye).normalize();
        // x (image right) = forward × up; y = z × x is then "minus up" projected: image y points down.
        let mut x = z.cross(&up_in_world);
        if x.norm() < 1e-9 {
            x = z.cross(&Vector3::x());
            if x.norm() < 1e-9 {
                x = z.cross(&Vector3::y());
            }
        }
        let x = x.normalize();
        let y = z.cross(&x);
        // Rows of cam_from_world's rotation are the camera axes in world.
        let r = Matrix3::from_rows(&[x.transpose(), y.transpose(), z.transpose()]);
        let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
        let translation = -(rotation * eye.coords);
        Self::new(intrinsics, Rigid3::new(rotation, translation))
    }

    /// The same camera for an image resized by `factor`.
    pub fn scaled(&self, factor: f64) -> Self {
        Self::new(self.intrinsics.scaled(factor), self.cam_from_world)
    }
}

/// How far an estimated camera is from a reference (true) one: what the
/// demo and the evaluation report.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraError {
    /// Distance between the centres, in world units.
    pub position: f64,
    /// Angle of the relative rotation, degrees.
    pub rotation_deg: f64,
    /// `|fx / fx_ref − 1|`.
    pub focal_rel: f64,
}

impl Camera {
    pub fn error_to(&self, reference: &Camera) -> CameraError {
        CameraError {
            position: (self.position() - reference.position()).norm(),
            rotation_deg: self
                .cam_from_world
                .rotation
                .angle_to(&reference.cam_from_world.rotation)
                .to_degrees(),
            focal_rel: (self.intrinsics.fx / reference.intrinsics.fx - 1.0).abs(),
        }
    }
}

/// The JSON form of a camera: the location format and result contracts.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CameraJson {
    #[serde(flatten)]
    pub intrinsics: Intrinsics,
    pub cam_from_world: RigidJson,
}

impl From<&Camera> for CameraJson {
    fn from(c: &Camera) -> Self {
        Self {
            intrinsics: c.intrinsics,
            cam_from_world: RigidJson::from(&c.cam_from_world),
        }
    }
}

impl From<&CameraJson> for Camera {
    fn from(j: &CameraJson) -> Self {
        Camera::new(j.intrinsics, Rigid3::from(&j.cam_from_world))
    }
}

// ----------------------------------------------------------------------------
// COLMAP

/// COLMAP camera models the project reads and writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColmapModel {
    SimplePinhole,
    Pinhole,
    SimpleRadial,
    Radial,
    OpenCv,
}

impl ColmapModel {
    pub fn from_name(name: &str) -> Option<Self> {
        Some(match name {
            "SIMPLE_PINHOLE" => Self::SimplePinhole,
            "PINHOLE" => Self::Pinhole,
            "SIMPLE_RADIAL" => Self::SimpleRadial,
            "RADIAL" => Self::Radial,
            "OPENCV" => Self::OpenCv,
            _ => return None,
        })
    }

    /// COLMAP's numeric model id (binary models).
    pub fn from_id(id: i32) -> Option<Self> {
        Some(match id {
            0 => Self::SimplePinhole,
            1 => Self::Pinhole,
            2 => Self::SimpleRadial,
            3 => Self::Radial,
            4 => Self::OpenCv,
            _ => return None,
        })
    }

    pub fn id(self) -> i32 {
        match self {
            Self::SimplePinhole => 0,
            Self::Pinhole => 1,
            Self::SimpleRadial => 2,
            Self::Radial => 3,
            Self::OpenCv => 4,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::SimplePinhole => "SIMPLE_PINHOLE",
            Self::Pinhole => "PINHOLE",
            Self::SimpleRadial => "SIMPLE_RADIAL",
            Self::Radial => "RADIAL",
            Self::OpenCv => "OPENCV",
        }
    }

    pub fn num_params(self) -> usize {
        match self {
            Self::SimplePinhole => 3,
            Self::Pinhole => 4,
            Self::SimpleRadial => 4,
            Self::Radial => 5,
            Self::OpenCv => 8,
        }
    }
}

/// Intrinsics from a COLMAP camera; `None` if `params` has the wrong length.
pub fn intrinsics_from_colmap(
    model: ColmapModel,
    width: u32,
    height: u32,
    params: &[f64],
) -> Option<Intrinsics> {
    if params.len() != model.num_params() {
        return None;
    }
    let p = params;
    let (fx, fy, cx, cy, distortion) = match model {
        ColmapModel::SimplePinhole => (p[0], p[0], p[1], p[2], Distortion::default()),
        ColmapModel::Pinhole => (p[0], p[1], p[2], p[3], Distortion::default()),
        ColmapModel::SimpleRadial => (
            p[0],
            p[0],
            p[1],
            p[2],
            Distortion {
                k1: p[3],
                ..Default::default()
            },
        ),
        ColmapModel::Radial => (
            p[0],
            p[0],
            p[1],
            p[2],
            Distortion {
                k1: p[3],
                k2: p[4],
                ..Default::default()
            },
        ),
        ColmapModel::OpenCv => (
            p[0],
            p[1],
            p[2],
            p[3],
            Distortion {
                k1: p[4],
                k2: p[5],
                p1: p[6],
                p2: p[7],
            },
        ),
    };
    Some(Intrinsics {
        width,
        height,
        fx,
        fy,
        cx,
        cy,
        distortion,
    })
}

/// The smallest COLMAP model that represents these intrinsics exactly.
pub fn intrinsics_to_colmap(k: &Intrinsics) -> (ColmapModel, Vec<f64>) {
    let d = &k.distortion;
    let square = k.fx == k.fy;
    if d.p1 != 0.0 || d.p2 != 0.0 || (!square && !d.is_zero()) {
        return (
            ColmapModel::OpenCv,
            vec![k.fx, k.fy, k.cx, k.cy, d.k1, d.k2, d.p1, d.p2],
        );
    }
    match (square, d.k1 != 0.0, d.k2 != 0.0) {
        (true, false, false) => (ColmapModel::SimplePinhole, vec![k.fx, k.cx, k.cy]),
        (false, _, _) => (ColmapModel::Pinhole, vec![k.fx, k.fy, k.cx, k.cy]),
        (true, true, false) => (ColmapModel::SimpleRadial, vec![k.fx, k.cx, k.cy, d.k1]),
        (true, _, true) => (ColmapModel::Radial, vec![k.fx, k.cx, k.cy, d.k1, d.k2]),
    }
}

/// `cam_from_world` from COLMAP's `QW QX QY QZ TX TY TZ`.
pub fn pose_from_colmap(qvec_wxyz: [f64; 4], tvec: [f64; 3]) -> Rigid3 {
    Rigid3::from_wxyz(qvec_wxyz, Vector3::from(tvec))
}

/// COLMAP's `(qvec, tvec)` of a `cam_from_world`.
pub fn pose_to_colmap(cam_from_world: &Rigid3) -> ([f64; 4], [f64; 3]) {
    (cam_from_world.rotation_wxyz(), cam_from_world.translation.into())
}

// ----------------------------------------------------------------------------
// Bundler

/// A Bundler v0.3 camera: `f k1 k2`, `R` (3×3), `t`. Bundler's camera looks
/// down −z with y up; its projection is `p = −P/P.z`, `p' = f·r(p)·p` with
/// `r(p) = 1 + k1‖p‖² + k2‖p‖⁴`, in pixels from the image centre, y up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BundlerCamera {
    pub focal: f64,
    pub k1: f64,
    pub k2: f64,
    pub rotation: Matrix3<f64>,
    pub translation: Vector3<f64>,
}

/// Flips y and z: Bundler's / OpenGL's camera frame to ours (and back).
fn flip_yz() -> Matrix3<f64> {
    Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0))
}

/// Our camera from a Bundler camera and its image size. The image centre is
/// the geometric centre `(width/2, height/2)` in pixel-corner coordinates.
pub fn camera_from_bundler(b: &BundlerCamera, width: u32, height: u32) -> Camera {
    let r = flip_yz() * b.rotation;
    let t = flip_yz() * b.translation;
    let mut k = Intrinsics::centred(width, height, b.focal);
    // Our normalised coordinates equal Bundler's with y negated, so the radial
    // terms carry over unchanged.
    k.distortion = Distortion {
        k1: b.k1,
        k2: b.k2,
        ..Default::default()
    };
    Camera::new(k, Rigid3::from_rotation_matrix(&r, t))
}

/// A Bundler camera from ours. Bundler has one focal length, no tangential
/// distortion and the principal point at the centre: `None` otherwise.
pub fn camera_to_bundler(c: &Camera) -> Option<BundlerCamera> {
    let k = &c.intrinsics;
    let centre_tol = 1e-6 * (k.width.max(k.height) as f64);
    if (k.fx - k.fy).abs() > 1e-9 * k.fx.abs()
        || k.distortion.p1 != 0.0
        || k.distortion.p2 != 0.0
        || (k.cx - k.width as f64 / 2.0).abs() > centre_tol
        || (k.cy - k.height as f64 / 2.0).abs() > centre_tol
    {
        return None;
    }
    Some(BundlerCamera {
        focal: k.fx,
        k1: k.distortion.k1,
        k2: k.distortion.k2,
        rotation: flip_yz() * c.cam_from_world.rotation_matrix(),
        translation: flip_yz() * c.cam_from_world.translation,
    })
}

/// A Bundler image coordinate (from the centre, y up) to our pixel.
pub fn pixel_from_bundler(p: Point2<f64>, width: u32, height: u32) -> Point2<f64> {
    Point2::new(p.x + width as f64 / 2.0, height as f64 / 2.0 - p.y)
}

/// Our pixel to a Bundler image coordinate.
pub fn pixel_to_bundler(p: Point2<f64>, width: u32, height: u32) -> Point2<f64> {
    Point2::new(p.x - width as f64 / 2.0, height as f64 / 2.0 - p.y)
}

// ----------------------------------------------------------------------------
// OpenCV

/// OpenCV's view of a camera: `K` with pixel centres at integer coordinates,
/// `dist = [k1, k2, p1, p2]`, and `rvec`/`tvec` of `cam_from_world`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OpenCvCamera {
    pub k: Matrix3<f64>,
    pub dist: [f64; 4],
    pub rvec: Vector3<f64>,
    pub tvec: Vector3<f64>,
    pub width: u32,
    pub height: u32,
}

pub fn camera_to_opencv(c: &Camera) -> OpenCvCamera {
    let k = &c.intrinsics;
    let d = &k.distortion;
    OpenCvCamera {
        k: Matrix3::new(k.fx, 0.0, k.cx - 0.5, 0.0, k.fy, k.cy - 0.5, 0.0, 0.0, 1.0),
        dist: [d.k1, d.k2, d.p1, d.p2],
        rvec: c.cam_from_world.rotation.scaled_axis(),
        tvec: c.cam_from_world.translation,
        width: k.width,
        height: k.height,
    }
}

pub fn camera_from_opencv(o: &OpenCvCamera) -> Camera {
    let intrinsics = Intrinsics {
        width: o.width,
        height: o.height,
        fx: o.k[(0, 0)],
        fy: o.k[(1, 1)],
        cx: o.k[(0, 2)] + 0.5,
        cy: o.k[(1, 2)] + 0.5,
        distortion: Distortion {
            k1: o.dist[0],
            k2: o.dist[1],
            p1: o.dist[2],
            p2: o.dist[3],
        },
    };
    Camera::new(
        intrinsics,
        Rigid3::new(UnitQuaternion::from_scaled_axis(o.rvec), o.tvec),
    )
}

// ----------------------------------------------------------------------------
// OpenGL

/// The OpenGL view matrix (world to eye; the eye looks down −z, y up).
pub fn opengl_view_matrix(cam_from_world: &Rigid3) -> Matrix4<f64> {
    let mut flip = Matrix4::identity();
    flip[(1, 1)] = -1.0;
    flip[(2, 2)] = -1.0;
    flip * cam_from_world.to_matrix4()
}

/// `cam_from_world` from an OpenGL view matrix.
pub fn cam_from_opengl_view(view: &Matrix4<f64>) -> Rigid3 {
    let mut flip = Matrix4::identity();
    flip[(1, 1)] = -1.0;
    flip[(2, 2)] = -1.0;
    Rigid3::from_matrix4(&(flip * view))
}

/// The OpenGL projection matrix (eye to clip space, NDC in [−1, 1]³) that puts
/// a point where [`Intrinsics::project`] does (distortion aside): NDC x = −1 at
/// the left image edge, NDC y = +1 at the top edge.
pub fn opengl_projection_matrix(k: &Intrinsics, near: f64, far: f64) -> Matrix4<f64> {
    let (w, h) = (k.width as f64, k.height as f64);
    Matrix4::new(
        2.0 * k.fx / w,
        0.0,
        1.0 - 2.0 * k.cx / w,
        0.0,
        0.0,
        2.0 * k.fy / h,
        2.0 * k.cy / h - 1.0,
        0.0,
        0.0,
        0.0,
        -(far + near) / (far - near),
        -2.0 * far * near / (far - near),
        0.0,
        0.0,
        -1.0,
        0.0,
    )
}

/// Intrinsics from an OpenGL projection matrix and the viewport size.
pub fn intrinsics_from_opengl_projection(p: &Matrix4<f64>, width: u32, height: u32) -> Intrinsics {
    let (w, h) = (width as f64, height as f64);
    Intrinsics {
        width,
        height,
        fx: p[(0, 0)] * w / 2.0,
        fy: p[(1, 1)] * h / 2.0,
        cx: (1.0 - p[(0, 2)]) * w / 2.0,
        cy: (p[(1, 2)] + 1.0) * h / 2.0,
        distortion: Distortion::default(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector4;
    use proptest::prelude::*;

    fn arb_pose() -> impl Strategy<Value = Rigid3> {
        (
            prop::array::uniform3(-3.0f64..3.0),
            prop::array::uniform3(-20.0f64..20.0),
        )
            .prop_map(|(aa, t)| {
                Rigid3::new(
                    UnitQuaternion::from_scaled_axis(Vector3::from(aa)),
                    Vector3::from(t),
                )
            })
    }

    fn arb_intrinsics() -> impl Strategy<Value = Intrinsics> {
        // Real images: aspect between 1:1 and 2:1 either way, focal 0.5–2 widths.
        (
            100u32..4000,
            0.5f64..2.0,
            0.5f64..2.0,
            0.9f64..1.1,
            -0.1f64..0.1,
            -0.1f64..0.1,
        )
            .prop_map(|(w, ratio, f, aspect, dx, dy)| Intrinsics {
                width: w,
                height: ((w as f64 * ratio) as u32).max(1),
                fx: f * w as f64,
                fy: f * w as f64 * aspect,
                cx: w as f64 * (0.5 + dx),
                cy: (w as f64 * ratio).max(1.0).floor() * (0.5 + dy),
                distortion: Distortion::default(),
            })
    }

    fn arb_distortion() -> impl Strategy<Value = Distortion> {
        (-0.2f64..0.2, -0.05f64..0.05, -0.005f64..0.005, -0.005f64..0.005)
            .prop_map(|(k1, k2, p1, p2)| Distortion { k1, k2, p1, p2 })
    }

    /// Scales distortion so that it displaces the image corners by at most
    /// about 20 %, as real lenses do (stronger models stop being invertible).
    fn with_realistic_distortion(mut k: Intrinsics, d: Distortion) -> Intrinsics {
        let r2max = [
            (0.0, 0.0),
            (k.width as f64, 0.0),
            (0.0, k.height as f64),
            (k.width as f64, k.height as f64),
        ]
        .iter()
        .map(|&(u, v)| ((u - k.cx) / k.fx).powi(2) + ((v - k.cy) / k.fy).powi(2))
        .fold(0.0, f64::max)
        .max(1.0);
        k.distortion = Distortion {
            k1: d.k1 / r2max,
            k2: d.k2 / (r2max * r2max),
            p1: d.p1 / r2max.sqrt(),
            p2: d.p2 / r2max.sqrt(),
        };
        k
    }

    /// A world point in front of the camera that lands on the image.
    fn visible_point(c: &Camera, u: f64, v: f64, depth: f64) -> Point3<f64> {
        let k = &c.intrinsics;
        c.unproject(&Point2::new(u * k.width as f64, v * k.height as f64), depth)
            .unwrap()
    }

    proptest! {
        #[test]
        fn project_unproject_round_trip(k in arb_intrinsics(), d in arb_distortion(), pose in arb_pose(),
                                        u in 0.05f64..0.95, v in 0.05f64..0.95, depth in 0.1f64..100.0) {
            let k = with_realistic_distortion(k, d);
            let c = Camera::new(k, pose);
            let px = Point2::new(u * k.width as f64, v * k.height as f64);
            let p = c.unproject(&px, depth).unwrap();
            prop_assert!((c.depth_of(&p) - depth).abs() < 1e-7 * depth);
            let back = c.project(&p).unwrap();
            prop_assert!((back - px).norm() < 1e-6);
            // The ray through the pixel passes through the point.
            let ray = c.ray_in_world(&px).unwrap();
            let t = (p - ray.origin).dot(&ray.dir);
            prop_assert!((ray.at(t) - p).norm() < 1e-6 * (1.0 + depth));
        }

        #[test]
        fn colmap_round_trip(k in arb_intrinsics(), d in arb_distortion(), pose in arb_pose(), radial in 0usize..4) {
            let mut k = k;
            // Exercise every model: square pixels without distortion, square
            // with k1, k1+k2, and the general OpenCV case.
            match radial {
                0 => { k.fy = k.fx; }
                1 => { k.fy = k.fx; k.distortion.k1 = d.k1; }
                2 => { k.fy = k.fx; k.distortion.k1 = d.k1; k.distortion.k2 = d.k2; }
                _ => { k = with_realistic_distortion(k, d); }
            }
            let (model, params) = intrinsics_to_colmap(&k);
            let back = intrinsics_from_colmap(model, k.width, k.height, &params).unwrap();
            prop_assert_eq!(back, k);
            let via_name = ColmapModel::from_name(model.name()).unwrap();
            prop_assert_eq!(ColmapModel::from_id(via_name.id()), Some(model));
            let (q, t) = pose_to_colmap(&pose);
            let pose_back = pose_from_colmap(q, t);
            prop_assert!(pose_back.rotation.angle_to(&pose.rotation) < 1e-12);
            prop_assert!((pose_back.translation - pose.translation).norm() < 1e-12);
        }

        #[test]
        fn bundler_round_trip_and_projection(w in 100u32..4000, ratio in 0.5f64..2.0, f_rel in 0.5f64..2.0,
                                             k1 in -0.1f64..0.1, k2 in -0.01f64..0.01, pose in arb_pose(),
                                             u in 0.1f64..0.9, v in 0.1f64..0.9, depth in 1.0f64..50.0) {
            let h = ((w as f64 * ratio) as u32).max(1);
            let f = f_rel * w as f64;
            let mut k = Intrinsics::centred(w, h, f);
            k = with_realistic_distortion(k, Distortion { k1, k2, ..Default::default() });
            let c = Camera::new(k, pose);
            let b = camera_to_bundler(&c).unwrap();
            let back = camera_from_bundler(&b, w, h);
            prop_assert!((back.intrinsics.fx - k.fx).abs() < 1e-9 * f);
            prop_assert!(back.cam_from_world.rotation.angle_to(&pose.rotation) < 1e-9);
            prop_assert!((back.cam_from_world.translation - pose.translation).norm() < 1e-9);
            // Bundler's own projection formula gives the same pixel.
            let p = visible_point(&c, u, v, depth);
            let pb = b.rotation * p.coords + b.translation;
            let n = -pb.xy() / pb.z;
            let r2 = n.norm_squared();
            let img = n * b.focal * (1.0 + b.k1 * r2 + b.k2 * r2 * r2);
            let px = pixel_from_bundler(Point2::from(img), w, h);
            let ours = c.project(&p).unwrap();
            prop_assert!((px - ours).norm() < 1e-6, "bundler {px} ours {ours}");
            prop_assert!((pixel_to_bundler(px, w, h) - Point2::from(img)).norm() < 1e-9);
        }

        #[test]
        fn opencv_round_trip_and_projection(k in arb_intrinsics(), d in arb_distortion(), pose in arb_pose(),
                                            u in 0.1f64..0.9, v in 0.1f64..0.9, depth in 1.0f64..50.0) {
            let k = with_realistic_distortion(k, d);
            let c = Camera::new(k, pose);
            let o = camera_to_opencv(&c);
            let back = camera_from_opencv(&o);
            prop_assert!((back.intrinsics.cx - k.cx).abs() < 1e-9 && (back.intrinsics.cy - k.cy).abs() < 1e-9);
            prop_assert!(back.cam_from_world.rotation.angle_to(&pose.rotation) < 1e-9);
            // OpenCV's projectPoints: x = K·distort(P) with pixel centres at integers.
            let p = visible_point(&c, u, v, depth);
            let pc = UnitQuaternion::from_scaled_axis(o.rvec) * p.coords + o.tvec;
            let dd = Distortion { k1: o.dist[0], k2: o.dist[1], p1: o.dist[2], p2: o.dist[3] };
            let n = dd.apply(pc.xy() / pc.z);
            let cv = Point2::new(o.k[(0, 0)] * n.x + o.k[(0, 2)], o.k[(1, 1)] * n.y + o.k[(1, 2)]);
            let ours = c.project(&p).unwrap();
            prop_assert!((cv.coords + Vector2::repeat(0.5) - ours.coords).norm() < 1e-6);
        }

        #[test]
        fn opengl_round_trip_and_projection(k in arb_intrinsics(), pose in arb_pose(),
                                            u in 0.1f64..0.9, v in 0.1f64..0.9, depth in 1.0f64..50.0) {
            let c = Camera::new(k, pose);
            let view = opengl_view_matrix(&pose);
            let proj = opengl_projection_matrix(&k, 0.1, 100.0);
            let back_pose = cam_from_opengl_view(&view);
            prop_assert!(back_pose.rotation.angle_to(&pose.rotation) < 1e-9);
            let back_k = intrinsics_from_opengl_projection(&proj, k.width, k.height);
            prop_assert!((back_k.fx - k.fx).abs() < 1e-6 && (back_k.cx - k.cx).abs() < 1e-6);
            prop_assert!((back_k.fy - k.fy).abs() < 1e-6 && (back_k.cy - k.cy).abs() < 1e-6);
            let p = visible_point(&c, u, v, depth);
            let clip = proj * view * Vector4::new(p.x, p.y, p.z, 1.0);
            let ndc = clip.xyz() / clip.w;
            let px = Point2::new((ndc.x + 1.0) * k.width as f64 / 2.0, (1.0 - ndc.y) * k.height as f64 / 2.0);
            let ours = c.project(&p).unwrap();
            prop_assert!((px - ours).norm() < 1e-6, "gl {px} ours {ours}");
            prop_assert!(ndc.z > -1.0 && ndc.z < 1.0);
        }

        #[test]
        fn scaling_keeps_projections_proportional(k in arb_intrinsics(), pose in arb_pose(), s in 0.1f64..2.0,
                                                  u in 0.1f64..0.9, v in 0.1f64..0.9, depth in 1.0f64..50.0) {
            let c = Camera::new(k, pose);
            let p = visible_point(&c, u, v, depth);
            let a = c.project(&p).unwrap();
            let b = c.scaled(s).project(&p).unwrap();
            prop_assert!((a.coords * s - b.coords).norm() < 1e-6);
        }
    }

    #[test]
    fn error_to_measures_position_rotation_and_focal() {
        let k = Intrinsics::centred(640, 480, 500.0);
        let truth = Camera::look_at(k, Point3::new(10.0, 0.0, 0.0), Point3::origin(), Vector3::z());
        let mut moved = Camera::look_at(k, Point3::new(10.0, 3.0, 4.0), Point3::origin(), Vector3::z());
        moved.intrinsics.fx = 550.0;
        let e = moved.error_to(&truth);
        assert!((e.position - 5.0).abs() < 1e-12);
        assert!((e.focal_rel - 0.1).abs() < 1e-12);
        assert!(e.rotation_deg > 1.0);
        assert_eq!(truth.error_to(&truth).position, 0.0);
    }

    #[test]
    fn behind_the_camera_does_not_project() {
        let c = Camera::new(Intrinsics::centred(640, 480, 500.0), Rigid3::identity());
        assert!(c.project(&Point3::new(0.0, 0.0, -1.0)).is_none());
        assert!(c.project(&Point3::new(0.0, 0.0, 0.0)).is_none());
        let centre = c.project(&Point3::new(0.0, 0.0, 2.0)).unwrap();
        assert_eq!(centre, Point2::new(320.0, 240.0));
    }

    #[test]
    fn look_at_looks_at_the_target_with_up_up() {
        let k = Intrinsics::centred(640, 480, 500.0);
        let c = Camera::look_at(
            k,
            Point3::new(10.0, 0.0, 2.0),
            Point3::new(0.0, 0.0, 2.0),
            Vector3::z(),
        );
        let centre = c.project(&Point3::new(0.0, 0.0, 2.0)).unwrap();
        assert!((centre - Point2::new(320.0, 240.0)).norm() < 1e-9);
        // A point above the target appears higher in the image (smaller v).
        let above = c.project(&Point3::new(0.0, 0.0, 3.0)).unwrap();
        assert!(above.y < 240.0);
        assert!((c.position() - Point3::new(10.0, 0.0, 2.0)).norm() < 1e-12);
    }

    #[test]
    fn bundler_refuses_off_centre_principal_point() {
        let mut k = Intrinsics::centred(640, 480, 500.0);
        k.cx += 3.0;
        assert!(camera_to_bundler(&Camera::new(k, Rigid3::identity())).is_none());
    }

    #[test]
    fn camera_json_round_trip() {
        let mut k = Intrinsics::centred(640, 480, 500.0);
        k.distortion.k1 = 0.01;
        let c = Camera::look_at(k, Point3::new(1.0, 2.0, 3.0), Point3::origin(), Vector3::z());
        let json = serde_json::to_string(&CameraJson::from(&c)).unwrap();
        let back = Camera::from(&serde_json::from_str::<CameraJson>(&json).unwrap());
        assert_eq!(back.intrinsics, c.intrinsics);
        assert!(back.cam_from_world.rotation.angle_to(&c.cam_from_world.rotation) < 1e-12);
    }
}
