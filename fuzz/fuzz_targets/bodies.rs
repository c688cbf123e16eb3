//! The fuzz targets' bodies, one function each, shared by the targets
//! (`fuzz_target!(|data| bodies::NAME(data))`) and by `cargo test`, which feeds every
//! seed of `fuzz/corpus/NAME` through `NAME` (`tests/integration/fuzz_corpus.rs`), so the
//! corpus is a regression suite where no fuzzer runs. Each body returns nothing and
//! must not panic, whatever `data` is.
//!
//! The readers take paths: inputs are written to files in one scratch folder per
//! process (on tmpfs where there is one).

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The process's scratch folder (kept for its life).
pub fn scratch() -> &'static Path {
    static DIR: OnceLock<tempfile::TempDir> = OnceLock::new();
    DIR.get_or_init(|| {
        let base = if Path::new("/dev/shm").is_dir() {
            PathBuf::from("/dev/shm")
        } else {
            std::env::temp_dir()
        };
        tempfile::Builder::new()
            .prefix("gail-fuzz-")
            .tempdir_in(base)
            .expect("a scratch folder")
    })
    .path()
}

/// Write `parts` as `names` in the scratch folder (each part replaces the last run's);
/// a part left `None` removes the file.
pub fn write(names: &[&str], parts: &[Option<&[u8]>]) -> &'static Path {
    let dir = scratch();
    for (name, part) in names.iter().zip(parts) {
        let path = dir.join(name);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).unwrap();
        }
        match part {
            Some(bytes) => std::fs::write(&path, bytes).unwrap(),
            None => {
                let _ = std::fs::remove_file(&path);
            }
        }
    }
    dir
}

/// The input split at its first `\0` into two files' contents (the second absent
/// when there is no `\0`), so one target can feed a pair of files.
pub fn split2(data: &[u8]) -> (&[u8], Option<&[u8]>) {
    match data.iter().position(|&b| b == 0) {
        Some(i) => (&data[..i], Some(&data[i + 1..])),
        None => (data, None),
    }
}

/// PLY: ASCII and binary, any property types (`io::ply` through `read_mesh_bytes`).
pub fn ply(data: &[u8]) {
    let _ = gail::io::read_mesh_bytes(data, gail::io::MeshFormat::Ply, Path::new("fuzz.ply"));
}

/// OBJ (tobj) through `read_mesh_bytes`.
pub fn obj(data: &[u8]) {
    let _ = gail::io::read_mesh_bytes(data, gail::io::MeshFormat::Obj, Path::new("fuzz.obj"));
}

/// COLMAP text model: cameras.txt, then `\0`, then images.txt.
pub fn colmap_text(data: &[u8]) {
    let (cameras, images) = split2(data);
    let dir = write(
        &["cameras.txt", "images.txt"],
        &[Some(cameras), Some(images.unwrap_or(b""))],
    );
    let _ = gail::io::colmap::read_colmap_text(dir);
}

/// COLMAP binary model: the first byte says where to cut the rest into cameras.bin
/// and images.bin (a binary file is full of zeros, so no `\0` separator).
pub fn colmap_binary(data: &[u8]) {
    let Some((&cut, rest)) = data.split_first() else {
        return;
    };
    let cut = (cut as usize * rest.len()) / 255;
    let (cameras, images) = rest.split_at(cut.min(rest.len()));
    let dir = write(&["cameras.bin", "images.bin"], &[Some(cameras), Some(images)]);
    let _ = gail::io::colmap::read_colmap_binary(dir);
}

/// Bundler v0.3: bundle.out, then `\0`, then list.txt.
pub fn bundler(data: &[u8]) {
    let (bundle, list) = split2(data);
    let dir = write(
        &["bundle.out", "list.txt"],
        &[Some(bundle), Some(list.unwrap_or(b""))],
    );
    let _ = gail::io::bundler::read_bundler(&dir.join("bundle.out"), &dir.join("list.txt"));
}

/// Open3D: a trajectory .log, then `\0`, then a PinholeCameraIntrinsic JSON.
pub fn open3d(data: &[u8]) {
    let (log, intrinsic) = split2(data);
    let dir = write(&["trajectory.log", "intrinsic.json"], &[Some(log), intrinsic]);
    let _ = gail::io::open3d::read_open3d_log(&dir.join("trajectory.log"));
    if intrinsic.is_some() {
        let _ = gail::io::open3d::read_open3d_intrinsic(&dir.join("intrinsic.json"));
    }
}

/// location.json, then `\0`, then queries/queries.json.
pub fn location_json(data: &[u8]) {
    let (location, queries) = split2(data);
    let dir = write(
        &["location.json", "queries/queries.json"],
        &[Some(location), queries],
    );
    let _ = gail::io::location::read_location_file(dir);
    let _ = gail::io::location::read_queries(dir);
}

/// Photo intake: the service's submit-time check (`service::photo::probe`), the
/// header probe, and the decoder with EXIF (orientation, focal prior), under small
/// limits so that each run stays fast.
pub fn image(data: &[u8]) {
    let _ = gail::service::photo::probe(data);
    let _ = gail::io::image::probe_dimensions(data);
    let options = gail::io::image::PhotoOptions {
        max_working_side: Some(256),
        max_side: 2048,
        max_pixels: 1 << 20,
        apply_orientation: true,
        max_decode_bytes: 64 << 20,
    };
    let _ = gail::io::image::decode_photo(data, &options);
}

/// A location upload: tar or tar.gz (the content decides), unpacked and checked
/// under a scratch root with small limits.
pub fn tar(data: &[u8]) {
    let dir = write(&["upload.tar"], &[Some(data)]);
    let root = dir.join("root");
    std::fs::create_dir_all(&root).unwrap();
    let opts = gail::io::archive::ArchiveOptions {
        max_total_bytes: 4 << 20,
        max_entries: 1000,
        expansion_floor_bytes: 1 << 20,
        ..Default::default()
    };
    if let Ok(unpacked) = gail::io::archive::unpack_location(&dir.join("upload.tar"), &root, &opts) {
        // Installed then rolled back: every run starts from an empty root.
        if let Ok(installed) = unpacked.install(false) {
            let _ = installed.rollback();
        }
    }
}

/// A submission's multipart/form-data body, read field by field as the submit
/// handler reads it (axum's `Multipart`, a fixed boundary).
pub fn multipart(data: &[u8]) {
    use axum::extract::{FromRequest, Multipart};
    let rt = tokio::runtime::Builder::new_current_thread().build().unwrap();
    rt.block_on(async {
        let req = axum::http::Request::builder()
            .method("POST")
            .uri("/v1/localizations")
            .header("content-type", "multipart/form-data; boundary=gailfuzzboundary")
            .body(axum::body::Body::from(data.to_vec()))
            .unwrap();
        let Ok(mut mp) = Multipart::from_request(req, &()).await else {
            return;
        };
        while let Ok(Some(field)) = mp.next_field().await {
            let _ = field.name().map(str::len);
            let _ = field.content_type().map(str::len);
            if field.bytes().await.is_err() {
                break;
            }
        }
    });
}
