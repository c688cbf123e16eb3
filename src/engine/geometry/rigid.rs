//! Rigid and similarity transforms.
//!
//! The one pose convention of the project: a transform named `a_from_b` maps
//! coordinates in frame `b` to coordinates in frame `a`,
//! `x_in_a = rotation * x_in_b + translation`. Composition reads right to
//! left like the names: `a_from_c = a_from_b * b_from_c`.

use nalgebra::{Matrix3, Matrix4, Point3, Rotation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::engine::cmp::not_above;

/// A proper rigid motion (rotation, then translation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rigid3 {
    /// `R` of `x_in_a = R·x_in_b + t`.
    pub rotation: UnitQuaternion<f64>,
    /// `t` of `x_in_a = R·x_in_b + t`, in frame `a`'s units.
    pub translation: Vector3<f64>,
}

impl Default for Rigid3 {
    fn default() -> Self {
        Self::identity()
    }
}

impl Rigid3 {
    /// `a_from_a`: no rotation, no translation.
    pub fn identity() -> Self {
        Self {
            rotation: UnitQuaternion::identity(),
            translation: Vector3::zeros(),
        }
    }

    /// `x_in_a = rotation·x_in_b + translation`.
    pub fn new(rotation: UnitQuaternion<f64>, translation: Vector3<f64>) -> Self {
        Self {
            rotation,
            translation,
        }
    }

    /// From a rotation matrix, re-orthonormalised (input from files is rounded).
    pub fn from_rotation_matrix(rotation: &Matrix3<f64>, translation: Vector3<f64>) -> Self {
        let rotation = UnitQuaternion::from_matrix_eps(rotation, 1e-12, 100, UnitQuaternion::identity());
        Self {
            rotation,
            translation,
        }
    }

    /// From a quaternion in COLMAP/Hamilton order `[w, x, y, z]`; it is normalised.
    pub fn from_wxyz(wxyz: [f64; 4], translation: Vector3<f64>) -> Self {
        let q = nalgebra::Quaternion::new(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
        Self {
            rotation: UnitQuaternion::from_quaternion(q),
            translation,
        }
    }

    /// The rotation as `[w, x, y, z]` with `w >= 0` (a canonical sign).
    pub fn rotation_wxyz(&self) -> [f64; 4] {
        let q = self.rotation.quaternion();
        let s = if q.w < 0.0 { -1.0 } else { 1.0 };
        [s * q.w, s * q.i, s * q.j, s * q.k]
    }

    /// `R` as a 3×3 matrix.
    pub fn rotation_matrix(&self) -> Matrix3<f64> {
        self.rotation.to_rotation_matrix().into_inner()
    }

    /// `b_from_a` of `a_from_b`: `Rᵀ`, `−Rᵀt`.
    pub fn inverse(&self) -> Self {
        let rotation = self.rotation.inverse();
        Self {
            rotation,
            translation: -(rotation * self.translation),
        }
    }

    /// A point of frame `b` in frame `a`: `R·x + t`.
    pub fn transform_point(&self, point: &Point3<f64>) -> Point3<f64> {
        self.rotation * point + self.translation
    }

    /// A direction of frame `b` in frame `a`: `R·v` (no translation).
    pub fn transform_vector(&self, vector: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * vector
    }

    /// The 4×4 homogeneous matrix `[R t; 0 1]`.
    pub fn to_matrix4(&self) -> Matrix4<f64> {
        let mut m = Matrix4::identity();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rotation_matrix());
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.translation);
        m
    }

    /// From a 4×4 matrix whose top-left block is a rotation (re-orthonormalised).
    pub fn from_matrix4(m: &Matrix4<f64>) -> Self {
        let r: Matrix3<f64> = m.fixed_view::<3, 3>(0, 0).into_owned();
        let t: Vector3<f64> = m.fixed_view::<3, 1>(0, 3).into_owned();
        Self::from_rotation_matrix(&r, t)
    }

    /// Rotation angle of `self.inverse() * other`, in radians.
    pub fn rotation_angle_to(&self, other: &Rigid3) -> f64 {
        self.rotation.angle_to(&other.rotation)
    }
}

impl std::ops::Mul for Rigid3 {
    type Output = Rigid3;
    /// `a_from_b * b_from_c = a_from_c`.
    fn mul(self, rhs: Rigid3) -> Rigid3 {
        Rigid3 {
            rotation: self.rotation * rhs.rotation,
            translation: self.rotation * rhs.translation + self.translation,
        }
    }
}

/// A similarity: `x_in_a = scale * rotation * x_in_b + translation`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sim3 {
    /// `s` of `x_in_a = s·R·x_in_b + t` (positive).
    pub scale: f64,
    /// `R` of `x_in_a = s·R·x_in_b + t`.
    pub rotation: UnitQuaternion<f64>,
    /// `t` of `x_in_a = s·R·x_in_b + t`, in frame `a`'s units.
    pub translation: Vector3<f64>,
}

impl Default for Sim3 {
    fn default() -> Self {
        Self::identity()
    }
}

impl Sim3 {
    /// Scale 1, no rotation, no translation.
    pub fn identity() -> Self {
        Self {
            scale: 1.0,
            rotation: UnitQuaternion::identity(),
            translation: Vector3::zeros(),
        }
    }

    /// `x_in_a = scale·rotation·x_in_b + translation`.
    pub fn new(scale: f64, rotation: UnitQuaternion<f64>, translation: Vector3<f64>) -> Self {
        Self {
            scale,
            rotation,
            translation,
        }
    }

    /// A point of frame `b` in frame `a`: `s·R·x + t`.
    pub fn transform_point(&self, point: &Point3<f64>) -> Point3<f64> {
        (self.rotation * point.coords * self.scale + self.translation).into()
    }

    /// `b_from_a`: scale `1/s`, `Rᵀ`, `−Rᵀt/s`.
    pub fn inverse(&self) -> Self {
        let rotation = self.rotation.inverse();
        let scale = 1.0 / self.scale;
        Self {
            scale,
            rotation,
            translation: -(rotation * self.translation) * scale,
        }
    }

    /// `[sR t; 0 1]`.
    pub fn to_matrix4(&self) -> Matrix4<f64> {
        let mut m = Matrix4::identity();
        m.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(self.rotation.to_rotation_matrix().into_inner() * self.scale));
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.translation);
        m
    }

    /// From `[sR t; 0 1]`. `None` when the block is not a positive multiple of a
    /// rotation (a reflection, a shear, a zero scale, or a projective last row).
    pub fn from_matrix4(m: &Matrix4<f64>) -> Option<Self> {
        let last = m.fixed_view::<1, 4>(3, 0);
        if (last[0].abs() + last[1].abs() + last[2].abs()) > 1e-9 || (last[3] - 1.0).abs() > 1e-9 {
            return None;
        }
        let a: Matrix3<f64> = m.fixed_view::<3, 3>(0, 0).into_owned();
        let det = a.determinant();
        if not_above(det, 0.0) || !det.is_finite() {
            return None;
        }
        let scale = det.cbrt();
        let r = a / scale;
        // Reject shears: R must be orthonormal to a loose tolerance.
        if (r.transpose() * r - Matrix3::identity()).norm() > 1e-4 {
            return None;
        }
        let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_eps(
            &r,
            1e-12,
            100,
            Rotation3::identity(),
        ));
        Some(Self {
            scale,
            rotation,
            translation: m.fixed_view::<3, 1>(0, 3).into_owned(),
        })
    }

    /// Apply to a camera pose: given `cam_from_b`, return `cam_from_a` where
    /// `self` is `a_from_b`. Scale changes the translation only.
    pub fn transform_cam_from(&self, cam_from_b: &Rigid3) -> Rigid3 {
        // x_cam = R_c x_b + t_c, x_b = (R_s^T (x_a - t_s)) / s
        // => x_cam = (R_c R_s^T / s) x_a + ... ; the rotation must stay proper, so
        // the camera's coordinates are rescaled by s (depths grow with the world).
        let rotation = cam_from_b.rotation * self.rotation.inverse();
        let translation = cam_from_b.translation * self.scale - rotation * self.translation;
        Rigid3 {
            rotation,
            translation,
        }
    }
}

impl std::ops::Mul for Sim3 {
    type Output = Sim3;
    fn mul(self, rhs: Sim3) -> Sim3 {
        Sim3 {
            scale: self.scale * rhs.scale,
            rotation: self.rotation * rhs.rotation,
            translation: self.rotation * rhs.translation * self.scale + self.translation,
        }
    }
}

/// The serialised form of a rigid transform, as the JSON contracts print it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RigidJson {
    /// The rotation as a unit quaternion `[w, x, y, z]`, `w ≥ 0`.
    pub rotation_wxyz: [f64; 4],
    /// The translation `t`.
    pub translation: [f64; 3],
}

impl From<&Rigid3> for RigidJson {
    fn from(r: &Rigid3) -> Self {
        Self {
            rotation_wxyz: r.rotation_wxyz(),
            translation: r.translation.into(),
        }
    }
}

impl From<&RigidJson> for Rigid3 {
    fn from(j: &RigidJson) -> Self {
        Rigid3::from_wxyz(j.rotation_wxyz, Vector3::from(j.translation))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    pub(crate) fn arb_rigid() -> impl Strategy<Value = Rigid3> {
        (
            prop::array::uniform3(-3.0f64..3.0),
            prop::array::uniform3(-100.0f64..100.0),
        )
            .prop_map(|(aa, t)| {
                Rigid3::new(
                    UnitQuaternion::from_scaled_axis(Vector3::from(aa)),
                    Vector3::from(t),
                )
            })
    }

    proptest! {
        #[test]
        fn inverse_round_trip(t in arb_rigid(), p in prop::array::uniform3(-50.0f64..50.0)) {
            let p = Point3::from(p);
            let back = t.inverse().transform_point(&t.transform_point(&p));
            prop_assert!((back - p).norm() < 1e-9);
        }

        #[test]
        fn matrix_round_trip(t in arb_rigid()) {
            let back = Rigid3::from_matrix4(&t.to_matrix4());
            prop_assert!((back.translation - t.translation).norm() < 1e-9);
            prop_assert!(back.rotation.angle_to(&t.rotation) < 1e-9);
        }

        #[test]
        fn wxyz_round_trip(t in arb_rigid()) {
            let back = Rigid3::from_wxyz(t.rotation_wxyz(), t.translation);
            prop_assert!(back.rotation.angle_to(&t.rotation) < 1e-12);
            prop_assert!(t.rotation_wxyz()[0] >= 0.0);
        }

        #[test]
        fn composition_matches_sequential(a in arb_rigid(), b in arb_rigid(), p in prop::array::uniform3(-5.0f64..5.0)) {
            let p = Point3::from(p);
            let seq = a.transform_point(&b.transform_point(&p));
            let comp = (a * b).transform_point(&p);
            prop_assert!((seq - comp).norm() < 1e-8);
        }

        #[test]
        fn sim3_matrix_and_inverse(t in arb_rigid(), s in 0.01f64..100.0, p in prop::array::uniform3(-5.0f64..5.0)) {
            let sim = Sim3::new(s, t.rotation, t.translation);
            let back = Sim3::from_matrix4(&sim.to_matrix4()).unwrap();
            prop_assert!((back.scale - s).abs() < 1e-9 * s);
            let p = Point3::from(p);
            let q = sim.inverse().transform_point(&sim.transform_point(&p));
            prop_assert!((q - p).norm() < 1e-7);
        }

        #[test]
        fn sim3_moves_cameras_with_the_world(cam in arb_rigid(), t in arb_rigid(), s in 0.1f64..10.0, p in prop::array::uniform3(-5.0f64..5.0)) {
            // A point and a camera mapped by the same similarity keep their
            // image: the point in the new camera is the old one scaled by s.
            let sim = Sim3::new(s, t.rotation, t.translation);
            let p_b = Point3::from(p);
            let p_a = sim.transform_point(&p_b);
            let cam_from_a = sim.transform_cam_from(&cam);
            let in_cam_old = cam.transform_point(&p_b);
            let in_cam_new = cam_from_a.transform_point(&p_a);
            prop_assert!((in_cam_new.coords - in_cam_old.coords * s).norm() < 1e-6 * (1.0 + in_cam_new.coords.norm()));
        }
    }

    #[test]
    fn sim3_refuses_reflections_and_shears() {
        let mut m = Matrix4::identity();
        m[(0, 0)] = -1.0;
        assert!(Sim3::from_matrix4(&m).is_none());
        let mut m = Matrix4::identity();
        m[(0, 1)] = 0.5;
        assert!(Sim3::from_matrix4(&m).is_none());
        let mut m = Matrix4::identity() * 2.0;
        m[(3, 3)] = 1.0;
        assert_relative_eq!(Sim3::from_matrix4(&m).unwrap().scale, 2.0, epsilon = 1e-12);
    }
}
