//! PLY meshes: the site models' usual format.

mod write;

pub use write::{PlyPrecision, write_ply, write_ply_file};
