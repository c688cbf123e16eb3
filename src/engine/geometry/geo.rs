//! Geodesy: WGS84 geodetic coordinates ⟷ ECEF ⟷ local east-north-up (ENU),
//! and the OGC GeoPose 1.0 Basic-Quaternion of a camera.
//!
//! All conversions are closed form in f64: geodetic → ECEF is the textbook
//! formula; ECEF → geodetic is Vermeille's exact closed form (J. Geodesy
//! 76, 2002), valid everywhere except within ~43 km of the Earth's centre.
//!
//! Frames:
//! - **ECEF**: x towards (0° N, 0° E), z towards the north pole, metres.
//! - **ENU at (φ, λ)**: x east, y north, z up (the ellipsoid normal), the
//!   local tangent plane of EPSG:4461 used by GeoPose.
//! - **the location frame** (a site's mesh frame σ): related to the ENU frame
//!   at its origin by [`GeoFrame`]: `x_in_enu = enu_from_frame · (metres_per_unit · x_in_frame)`.
//!
//! The GeoPose of a camera ([`geopose`]) follows GeoPose 1.0 Basic-Quaternion:
//! the outer frame is WGS84 (EPSG:4979, ellipsoidal height) with the LTP-ENU
//! tangent frame **at the camera's own position** (not at the site's origin:
//! the two differ by the Earth's curvature, 0.009° per kilometre); the
//! quaternion is the rotation of the camera's body frame relative to that ENU
//! frame: `v_in_enu = q · v_in_body`, Hamilton convention, so the columns of
//! its matrix are the body axes in ENU. The body frame we report is
//! x **forward** (the optical axis), y **left**, z **up** (image up), the
//! frame in which GeoPose Basic-YPR's yaw (about z, from east towards north),
//! pitch (about y) and roll (about x) have their usual meaning. The identity
//! is a level camera looking east; a level camera looking north is a yaw of
//! +90°: `q = (w, x, y, z) = (cos 45°, 0, 0, sin 45°)`. Our camera frame
//! (x right, y down, z forward) relates to it by [`CAMERA_FROM_BODY`].

use nalgebra::{Matrix3, Point3, Rotation3, UnitQuaternion, Vector3};

use super::camera::Camera;
use crate::engine::result::{GeoPose, GeoPosition, GeoQuaternion};

/// A GPS fix as a phone records it with a photo (EXIF's GPS tags): plain
/// data for position hints; the io layer reads it, nothing here interprets it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GpsFix {
    /// WGS84 latitude, degrees, north positive.
    pub latitude_deg: f64,
    /// WGS84 longitude, degrees, east positive.
    pub longitude_deg: f64,
    /// Metres above mean sea level (EXIF's reference, not the ellipsoid), when recorded.
    pub altitude_m: Option<f64>,
    /// Horizontal positioning error in metres (EXIF GPSHPositioningError), when recorded.
    pub horizontal_error_m: Option<f64>,
}

/// WGS84 semi-major axis, metres.
pub const WGS84_A: f64 = 6_378_137.0;
/// WGS84 flattening.
pub const WGS84_F: f64 = 1.0 / 298.257_223_563;
/// First eccentricity squared, `f (2 − f)`.
pub const WGS84_E2: f64 = WGS84_F * (2.0 - WGS84_F);

/// A WGS84 geodetic position: latitude and longitude in degrees, ellipsoidal
/// height in metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geodetic {
    pub latitude_deg: f64,
    pub longitude_deg: f64,
    pub height_m: f64,
}

impl Geodetic {
    pub fn new(latitude_deg: f64, longitude_deg: f64, height_m: f64) -> Self {
        Self {
            latitude_deg,
            longitude_deg,
            height_m,
        }
    }
}

/// ECEF coordinates (metres) of a geodetic position.
pub fn ecef_from_geodetic(g: &Geodetic) -> Point3<f64> {
    let (sp, cp) = g.latitude_deg.to_radians().sin_cos();
    let (sl, cl) = g.longitude_deg.to_radians().sin_cos();
    // Prime vertical radius of curvature.
    let n = WGS84_A / (1.0 - WGS84_E2 * sp * sp).sqrt();
    Point3::new(
        (n + g.height_m) * cp * cl,
        (n + g.height_m) * cp * sl,
        (n * (1.0 - WGS84_E2) + g.height_m) * sp,
    )
}

/// Geodetic position of an ECEF point (Vermeille 2002, closed form).
/// Longitude in (−180°, 180°]; on the polar axis it is 0.
pub fn geodetic_from_ecef(p: &Point3<f64>) -> Geodetic {
    let a2 = WGS84_A * WGS84_A;
    let e4 = WGS84_E2 * WGS84_E2;
    let rho2 = p.x * p.x + p.y * p.y;
    let rho = rho2.sqrt();
    let pp = rho2 / a2;
    let q = (1.0 - WGS84_E2) / a2 * p.z * p.z;
    let r = (pp + q - e4) / 6.0;
    let s = e4 * pp * q / (4.0 * r * r * r);
    let t = (1.0 + s + (s * (2.0 + s)).sqrt()).cbrt();
    let u = r * (1.0 + t + 1.0 / t);
    let v = (u * u + e4 * q).sqrt();
    let w = WGS84_E2 * (u + v - q) / (2.0 * v);
    let k = (u + v + w * w).sqrt() - w;
    let d = k * rho / (k + WGS84_E2);
    let dz = (d * d + p.z * p.z).sqrt();
    // Half-angle forms: stable at the equator and the poles alike.
    let latitude = 2.0 * p.z.atan2(d + dz);
    let height = (k + WGS84_E2 - 1.0) / k * dz;
    let longitude = if rho > 0.0 { p.y.atan2(p.x) } else { 0.0 };
    Geodetic::new(latitude.to_degrees(), longitude.to_degrees(), height)
}

/// The rotation `enu_from_ecef` of the tangent frame at latitude/longitude
/// (degrees): its rows are east, north and up in ECEF.
pub fn enu_from_ecef(latitude_deg: f64, longitude_deg: f64) -> Rotation3<f64> {
    let (sp, cp) = latitude_deg.to_radians().sin_cos();
    let (sl, cl) = longitude_deg.to_radians().sin_cos();
    Rotation3::from_matrix_unchecked(Matrix3::new(
        -sl,
        cl,
        0.0,
        -sp * cl,
        -sp * sl,
        cp,
        cp * cl,
        cp * sl,
        sp,
    ))
}

/// ENU coordinates (metres) of an ECEF point in the tangent frame at `origin`.
pub fn enu_from_ecef_point(origin: &Geodetic, p: &Point3<f64>) -> Vector3<f64> {
    enu_from_ecef(origin.latitude_deg, origin.longitude_deg) * (p - ecef_from_geodetic(origin))
}

/// ECEF point of ENU coordinates (metres) in the tangent frame at `origin`.
pub fn ecef_from_enu_point(origin: &Geodetic, enu: &Vector3<f64>) -> Point3<f64> {
    ecef_from_geodetic(origin) + enu_from_ecef(origin.latitude_deg, origin.longitude_deg).inverse() * enu
}

/// How a location's frame sits on the Earth: its origin's WGS84 position,
/// its rotation to the ENU frame at that origin, and its unit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GeoFrame {
    pub latitude_deg: f64,
    pub longitude_deg: f64,
    /// Ellipsoidal height of the origin, metres.
    pub height_m: f64,
    /// `x_in_enu = enu_from_frame · (metres_per_unit · x_in_frame)`.
    pub enu_from_frame: UnitQuaternion<f64>,
    /// Metres per frame unit (1 for metric frames).
    pub metres_per_unit: f64,
}

impl GeoFrame {
    /// The origin as a geodetic position.
    pub fn origin(&self) -> Geodetic {
        Geodetic::new(self.latitude_deg, self.longitude_deg, self.height_m)
    }

    /// ENU coordinates (metres, tangent frame at the origin) of a frame point.
    pub fn enu_of(&self, point_in_frame: &Point3<f64>) -> Vector3<f64> {
        self.enu_from_frame * (point_in_frame.coords * self.metres_per_unit)
    }

    /// ECEF coordinates of a frame point.
    pub fn ecef_of(&self, point_in_frame: &Point3<f64>) -> Point3<f64> {
        ecef_from_enu_point(&self.origin(), &self.enu_of(point_in_frame))
    }

    /// WGS84 position of a frame point.
    pub fn geodetic_of(&self, point_in_frame: &Point3<f64>) -> Geodetic {
        geodetic_from_ecef(&self.ecef_of(point_in_frame))
    }

    /// The frame point at a WGS84 position (inverse of [`geodetic_of`](Self::geodetic_of)).
    pub fn frame_point_of(&self, g: &Geodetic) -> Point3<f64> {
        let enu = enu_from_ecef_point(&self.origin(), &ecef_from_geodetic(g));
        Point3::from(self.enu_from_frame.inverse() * enu / self.metres_per_unit)
    }

    /// The rotation from the frame's axes to the ENU axes at `at` (a geodetic
    /// position, usually of a point of the site): the frame's rotation to ENU
    /// at its origin, then the tangent frame's turn between the two places.
    pub fn enu_at_from_frame(&self, at: &Geodetic) -> UnitQuaternion<f64> {
        let enu_at_from_ecef = enu_from_ecef(at.latitude_deg, at.longitude_deg);
        let ecef_from_enu_origin = enu_from_ecef(self.latitude_deg, self.longitude_deg).inverse();
        let turn = UnitQuaternion::from_rotation_matrix(&(enu_at_from_ecef * ecef_from_enu_origin));
        turn * self.enu_from_frame
    }
}

/// `x_in_camera = CAMERA_FROM_BODY · x_in_body`: the GeoPose body frame
/// (x forward, y left, z up) in our camera frame (x right, y down, z forward).
/// Its columns: forward = camera +z, left = camera −x, up = camera −y.
pub const CAMERA_FROM_BODY: [[f64; 3]; 3] = [[0.0, -1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]];

fn camera_from_body() -> Rotation3<f64> {
    let m = CAMERA_FROM_BODY;
    Rotation3::from_matrix_unchecked(Matrix3::from_row_slice(&[
        m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2], m[2][0], m[2][1], m[2][2],
    ]))
}

/// `enu_from_body` and the WGS84 position of a camera in a location frame:
/// the rotation (module docs: body x forward, y left, z up) relative to the
/// ENU frame at the camera's own position.
pub fn camera_enu_orientation(camera: &Camera, frame: &GeoFrame) -> (Geodetic, UnitQuaternion<f64>) {
    let position = frame.geodetic_of(&camera.position());
    let frame_from_camera = camera.cam_from_world.rotation.inverse();
    let body = UnitQuaternion::from_rotation_matrix(&camera_from_body());
    let enu_from_body = frame.enu_at_from_frame(&position) * frame_from_camera * body;
    (position, enu_from_body)
}

/// The OGC GeoPose 1.0 Basic-Quaternion of a camera (module docs: the frame
/// conventions). The quaternion's sign is chosen with `w ≥ 0`.
pub fn geopose(camera: &Camera, frame: &GeoFrame) -> GeoPose {
    let (position, q) = camera_enu_orientation(camera, frame);
    let q = q.quaternion();
    let s = if q.w < 0.0 { -1.0 } else { 1.0 };
    GeoPose {
        position: GeoPosition {
            lat: position.latitude_deg,
            lon: position.longitude_deg,
            h: position.height_m,
        },
        quaternion: GeoQuaternion {
            x: s * q.i,
            y: s * q.j,
            z: s * q.k,
            w: s * q.w,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::geometry::Intrinsics;
    use proptest::prelude::*;

    fn frame(lat: f64, lon: f64, h: f64) -> GeoFrame {
        GeoFrame {
            latitude_deg: lat,
            longitude_deg: lon,
            height_m: h,
            enu_from_frame: UnitQuaternion::identity(),
            metres_per_unit: 1.0,
        }
    }

    fn quat(g: &GeoPose) -> UnitQuaternion<f64> {
        let q = &g.quaternion;
        UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q.w, q.x, q.y, q.z))
    }

    proptest! {
        #[test]
        fn geodetic_ecef_round_trip(
            lat in -90.0f64..=90.0,
            lon in -179.999f64..180.0,
            h in -10_000.0f64..1_000_000.0,
        ) {
            let g = Geodetic::new(lat, lon, h);
            let back = geodetic_from_ecef(&ecef_from_geodetic(&g));
            // 1e-9° of latitude is 0.1 mm on the ground.
            prop_assert!((back.latitude_deg - lat).abs() < 1e-9, "{back:?}");
            prop_assert!((back.height_m - h).abs() < 1e-6, "{back:?}");
            if lat.abs() < 89.999 {
                prop_assert!((back.longitude_deg - lon).abs() < 1e-9, "{back:?}");
            }
        }

        #[test]
        fn ecef_geodetic_round_trip(
            x in -7.0e6f64..7.0e6, y in -7.0e6f64..7.0e6, z in -7.0e6f64..7.0e6,
        ) {
            let p = Point3::new(x, y, z);
            prop_assume!(p.coords.norm() > 6.0e6);
            let back = ecef_from_geodetic(&geodetic_from_ecef(&p));
            prop_assert!((back - p).norm() < 1e-6, "{p} → {back}");
        }

        #[test]
        fn frame_points_round_trip(
            lat in -80.0f64..80.0, lon in -180.0f64..180.0,
            aa in prop::array::uniform3(-3.0f64..3.0),
            p in prop::array::uniform3(-500.0f64..500.0),
            mpu in 0.1f64..10.0,
        ) {
            let f = GeoFrame {
                enu_from_frame: UnitQuaternion::from_scaled_axis(Vector3::from(aa)),
                metres_per_unit: mpu,
                ..frame(lat, lon, 120.0)
            };
            let p = Point3::from(p);
            let back = f.frame_point_of(&f.geodetic_of(&p));
            prop_assert!((back - p).norm() * mpu < 1e-6, "{p} → {back}");
        }
    }

    #[test]
    fn known_points() {
        let o = ecef_from_geodetic(&Geodetic::new(0.0, 0.0, 0.0));
        assert!((o - Point3::new(WGS84_A, 0.0, 0.0)).norm() < 1e-9);
        let pole = ecef_from_geodetic(&Geodetic::new(90.0, 0.0, 0.0));
        let b = WGS84_A * (1.0 - WGS84_F);
        assert!(pole.x.abs() < 1e-9 && (pole.z - b).abs() < 1e-6, "{pole}");
        let g = geodetic_from_ecef(&Point3::new(0.0, 0.0, -b - 10.0));
        assert!(
            (g.latitude_deg + 90.0).abs() < 1e-12 && (g.height_m - 10.0).abs() < 1e-6,
            "{g:?}"
        );
        let g = geodetic_from_ecef(&Point3::new(0.0, -WGS84_A - 5.0, 0.0));
        assert!(g.latitude_deg.abs() < 1e-12 && (g.longitude_deg + 90.0).abs() < 1e-12);
        assert!((g.height_m - 5.0).abs() < 1e-6);
        // The ENU rotation is proper and its up is the ellipsoid normal.
        let r = enu_from_ecef(48.8, 2.3);
        assert!((r.matrix().determinant() - 1.0).abs() < 1e-12);
        let up = r.inverse() * Vector3::z();
        let p1 = ecef_from_geodetic(&Geodetic::new(48.8, 2.3, 0.0));
        let p2 = ecef_from_geodetic(&Geodetic::new(48.8, 2.3, 100.0));
        assert!(((p2 - p1) / 100.0 - up).norm() < 1e-9);
    }

    #[test]
    fn level_camera_looking_north_at_the_origin() {
        let f = frame(45.0, 7.0, 250.0);
        let north = Camera::look_at(
            Intrinsics::centred(640, 480, 500.0),
            Point3::origin(),
            Point3::new(0.0, 10.0, 0.0),
            Vector3::z(),
        );
        let g = geopose(&north, &f);
        assert!((g.position.lat - 45.0).abs() < 1e-12 && (g.position.lon - 7.0).abs() < 1e-12);
        assert!((g.position.h - 250.0).abs() < 1e-6);
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let q = &g.quaternion;
        for (got, want) in [(q.w, h), (q.x, 0.0), (q.y, 0.0), (q.z, h)] {
            assert!((got - want).abs() < 1e-12, "{q:?}");
        }
        // Body axes in ENU: forward = north, left = west, up = up.
        let r = quat(&g);
        assert!((r * Vector3::x() - Vector3::y()).norm() < 1e-12);
        assert!((r * Vector3::y() + Vector3::x()).norm() < 1e-12);
        assert!((r * Vector3::z() - Vector3::z()).norm() < 1e-12);
        // Looking east is the identity; pitched 30° up is −30° about body y.
        let east = Camera::look_at(
            north.intrinsics,
            Point3::origin(),
            Point3::new(1.0, 0.0, 0.0),
            Vector3::z(),
        );
        assert!(quat(&geopose(&east, &f)).angle() < 1e-12);
        let up30 = Camera::look_at(
            north.intrinsics,
            Point3::origin(),
            Point3::new(30f64.to_radians().cos(), 0.0, 30f64.to_radians().sin()),
            Vector3::z(),
        );
        let want = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), -30f64.to_radians());
        assert!(quat(&geopose(&up30, &f)).angle_to(&want) < 1e-12);
    }

    #[test]
    fn camera_100_m_east_of_the_origin() {
        let (lat, lon, h0) = (43.7, 10.4, 30.0);
        let f = frame(lat, lon, h0);
        let cam = Camera::look_at(
            Intrinsics::centred(640, 480, 500.0),
            Point3::new(100.0, 0.0, 0.0),
            Point3::new(200.0, 0.0, 0.0),
            Vector3::z(),
        );
        let g = geopose(&cam, &f);
        // Exactly: the point moves 100 m along the parallel's tangent, so its
        // distance to the polar axis grows from p0 to √(p0² + 100²).
        let o = ecef_from_geodetic(&f.origin());
        let p0 = (o.x * o.x + o.y * o.y).sqrt();
        let dlon = 100f64.atan2(p0).to_degrees();
        assert!(
            (g.position.lon - lon - dlon).abs() < 1e-11,
            "{} vs {}",
            g.position.lon - lon,
            dlon
        );
        // The tangent plane leaves the ellipsoid: about d²/(2 N) ≈ 0.78 mm higher.
        let n = WGS84_A / (1.0 - WGS84_E2 * lat.to_radians().sin().powi(2)).sqrt();
        let rise = 100.0 * 100.0 / (2.0 * (n + h0));
        assert!((g.position.h - h0 - rise).abs() < 1e-5, "{}", g.position.h - h0);
        assert!((rise - 0.000784).abs() < 2e-6);
        assert!((g.position.lat - lat).abs() < 1e-7);
        // Origin's east, seen from 100 m further east, points up by
        // asin(cos φ · sin Δλ) in the local frame; no roll, no yaw change
        // to first order.
        let r = quat(&g);
        let forward = r * Vector3::x();
        let pitch_up = forward.z.asin();
        let want = (lat.to_radians().cos() * dlon.to_radians().sin()).asin();
        assert!((pitch_up - want).abs() < 1e-12, "{pitch_up} vs {want}");
        assert!(want > 1e-5);
        assert!((r * Vector3::y()).z.abs() < 1e-9, "no roll");
    }

    #[test]
    fn rotated_scaled_frame() {
        // A frame whose x is north, y west, z up, in units of 0.5 m.
        let f = GeoFrame {
            enu_from_frame: UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2),
            metres_per_unit: 0.5,
            ..frame(-33.9, 151.2, 5.0)
        };
        assert!((f.enu_of(&Point3::new(2.0, 0.0, 0.0)) - Vector3::new(0.0, 1.0, 0.0)).norm() < 1e-12);
        // A camera looking along frame +x looks north.
        let cam = Camera::look_at(
            Intrinsics::centred(64, 48, 50.0),
            Point3::new(0.0, 0.0, 4.0),
            Point3::new(1.0, 0.0, 4.0),
            Vector3::z(),
        );
        let g = geopose(&cam, &f);
        assert!((g.position.h - 7.0).abs() < 1e-6, "{}", g.position.h);
        let want = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2);
        assert!(quat(&g).angle_to(&want) < 1e-12);
        assert!(g.quaternion.w >= 0.0);
    }
}
