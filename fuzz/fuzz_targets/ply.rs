#![no_main]
//! PLY: ASCII and binary, any property types (`io::ply` through `read_mesh_bytes`).
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = gail::io::read_mesh_bytes(data, gail::io::MeshFormat::Ply, std::path::Path::new("fuzz.ply"));
});
