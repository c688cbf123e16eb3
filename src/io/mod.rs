//! The io layer: everything that reads or writes files.

pub mod error;
pub mod image;

pub use error::IoError;
