//! The io layer: everything that reads or writes files.

pub mod error;
pub mod location;
pub mod ply;
pub mod synth;

pub use error::IoError;
