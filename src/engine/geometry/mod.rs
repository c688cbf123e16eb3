//! Cameras, rigid and similarity transforms, rays: the conventions of the
//! whole project live here (see `rigid` and `camera` module docs).

pub mod camera;
pub mod epipolar;
pub mod geo;
pub mod rigid;

pub use camera::{Camera, CameraError, CameraJson, Distortion, Intrinsics, Ray};
pub use epipolar::{essential_from_pose, skew};
pub use rigid::{Rigid3, RigidJson, Sim3};
