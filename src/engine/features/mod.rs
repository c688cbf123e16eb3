//! Features: SIFT keypoints and descriptors, and descriptor matching.
//!
//! - [`GrayImage`]: the input, one channel, values in `[0, 1]`.
//! - [`sift`]: detection and description ([`extract_sift`], [`SiftOptions`]).
//! - [`matching`]: exact nearest neighbours on quantised descriptors with the
//!   ratio test, mutual check and epipolar guidance ([`match_descriptors`]).
//!
//! Keypoint coordinates follow the project convention: pixel-corner origin,
//! so the centre of the top-left pixel is `(0.5, 0.5)`.

pub mod image;
pub mod matching;
pub mod sift;
mod simd;

pub use image::GrayImage;
pub use matching::{Match, MatchOptions, match_descriptors};
pub use sift::{Features, Keypoint, SiftOptions, SiftScratch, extract_sift, extract_sift_with};
