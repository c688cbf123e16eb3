//! Features: SIFT keypoints and descriptors, and descriptor matching.
//!
//! - [`GrayImage`]: the input, one channel, values in `[0, 1]`.
//! - [`sift`]: detection and description ([`extract_sift`], [`SiftOptions`]).
//! - [`matching`]: exact nearest neighbours on quantised descriptors with the
//!   ratio test, mutual check ([`match_descriptors`]) and epipolar guidance
//!   ([`match_guided`]).
//!
//! Keypoint coordinates follow the project convention: pixel-corner origin,
//! so the centre of the top-left pixel is `(0.5, 0.5)`.

pub mod image;
pub mod matching;
pub mod sift;
pub(crate) mod simd;

pub use image::{GrayImage, Orientation, RowDownscaler};
pub use matching::{
    Descriptor, GuidedOptions, Match, MatchKernel, MatchOptions, NearestTwo, match_descriptors,
    match_descriptors_with, match_guided, nearest_two, nearest_two_with, sampson_distance,
};
pub use sift::{
    DESCRIPTOR_LEN, Features, Keypoint, SiftOptions, SiftScratch, extract_sift, extract_sift_with,
};
