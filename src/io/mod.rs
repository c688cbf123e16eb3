//! The io layer: everything that reads or writes files.

pub mod error;
pub mod location;
pub mod ply;
pub mod retrieval_cache;

pub use error::IoError;
