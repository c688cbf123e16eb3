//! The io layer: everything that reads or writes files.

pub mod error;
pub mod location;
pub mod mesh;
pub mod obj;
pub mod ply;
pub mod retrieval_cache;

pub use error::IoError;
pub use mesh::{MeshFormat, read_mesh, read_mesh_bytes};
