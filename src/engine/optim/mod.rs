//! Non-linear least squares: relative-pose refinement and bundle adjustment.

pub mod bundle;
pub mod relative_pose;
