//! Non-linear least squares: a small dense Levenberg–Marquardt ([`lm`]),
//! robust losses ([`loss`]), refinement of an absolute pose with focal length
//! ([`abs_pose`]) and of a relative pose ([`relative_pose`]), and sparse
//! bundle adjustment with the Schur complement ([`bundle`]).

pub mod abs_pose;
pub mod bundle;
pub mod lm;
pub mod loss;
pub mod relative_pose;

pub use abs_pose::{
    AbsolutePoseRefineOptions, AbsolutePoseRefinement, PoseUncertainty, PrincipalPointMode, RadialMode,
    pose_uncertainty, refine_absolute_pose,
};
pub use lm::{LeastSquaresProblem, LmOptions, LmSummary, LmTermination, levenberg_marquardt};
pub use loss::RobustLoss;
