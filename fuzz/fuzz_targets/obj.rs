#![no_main]
//! OBJ (tobj) through `read_mesh_bytes`.
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = gail::io::read_mesh_bytes(data, gail::io::MeshFormat::Obj, std::path::Path::new("fuzz.obj"));
});
