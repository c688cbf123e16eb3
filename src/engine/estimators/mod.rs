//! RANSAC estimators (implementations of [`crate::engine::ransac::Estimator`])
//! and the robust estimation entry points built on them: absolute pose
//! (P3P, P4Pf, Tsai), relative pose (essential, fundamental), similarity.

pub mod absolute_pose;
pub mod relative_pose;
pub mod similarity;

pub use absolute_pose::{
    AbsolutePoseError, AbsolutePoseOptions, AbsolutePoseReport, P3pEstimator, P4pfEstimator, PoseModel,
    TsaiEstimator, estimate_absolute_pose, estimate_absolute_pose_tsai, estimate_absolute_pose_unknown_focal,
};
