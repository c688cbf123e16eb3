#![no_main]
//! Open3D: a trajectory .log, then `\0`, then a PinholeCameraIntrinsic JSON.
use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
mod common;

fuzz_target!(|data: &[u8]| {
    let (log, intrinsic) = common::split2(data);
    let dir = common::write(&["trajectory.log", "intrinsic.json"], &[Some(log), intrinsic]);
    let _ = gail::io::open3d::read_open3d_log(&dir.join("trajectory.log"));
    if intrinsic.is_some() {
        let _ = gail::io::open3d::read_open3d_intrinsic(&dir.join("intrinsic.json"));
    }
});
