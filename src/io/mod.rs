//! The io layer: everything that reads or writes files.

pub mod archive;
pub mod bundler;
pub mod calibrated;
pub mod clock;
pub mod colmap;
pub mod error;
pub mod gps;
pub mod heif;
pub mod image;
pub mod import;
pub mod location;
pub mod mesh;
pub mod obj;
pub mod open3d;
pub mod ply;
pub mod retrieval_cache;
pub mod sites;
pub mod support_cache;
pub mod synth;
mod text;
pub mod thumbnail;
pub mod variant;

pub use error::IoError;
pub use mesh::{MeshFormat, read_mesh, read_mesh_bytes};
