//! PLY meshes: the site models' usual format.

mod read;
mod write;

pub use read::{read_ply, read_ply_file};
pub use write::{PlyPrecision, write_ply, write_ply_file};
