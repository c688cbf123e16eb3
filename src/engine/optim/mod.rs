//! Non-linear least squares: a small dense Levenberg–Marquardt ([`lm`]),
//! robust losses shared by every refinement ([`loss`]), and the refinement
//! of an absolute pose with focal length ([`abs_pose`]).

pub mod abs_pose;
pub mod lm;
pub mod loss;

pub use abs_pose::{
    AbsolutePoseRefineOptions, AbsolutePoseRefinement, PrincipalPointMode, refine_absolute_pose,
};
pub use lm::{LeastSquaresProblem, LmOptions, LmSummary, LmTermination, levenberg_marquardt};
pub use loss::RobustLoss;
