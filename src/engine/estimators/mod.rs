//! RANSAC estimators: models, minimal solvers and residuals plugged into the
//! one driver of [`crate::engine::ransac`].

pub mod relative_pose;
pub mod similarity;
