//! `POST /v1/locations` with a tar / tar.gz body: a location folder uploaded,
//! unpacked safely under the locations root, loaded; bad archives are 4xx problems
//! and leave nothing behind.

use std::io::Write;
use std::path::Path;

use serde_json::Value;

use super::support::*;
use crate::both_backends;

both_backends! {
    upload_registers_a_location => upload_registers_a_location;
    bad_archives_are_refused_and_leave_nothing => bad_archives_are_refused_and_leave_nothing;
}

/// A minimal location folder: location.json naming a mesh and one photo.
fn location_files(name: &str) -> Vec<(String, Vec<u8>)> {
    let json = serde_json::json!({
        "format": "gail-location", "version": 1, "name": name, "units": "m", "mesh": "mesh.ply",
        "photos": [{ "image": "images/0000.png", "camera": {
            "width": 4, "height": 3, "fx": 5.0, "fy": 5.0, "cx": 2.0, "cy": 1.5,
            "cam_from_world": { "rotation_wxyz": [1, 0, 0, 0], "translation": [0, 0, 5] } } }]
    });
    vec![
        ("location.json".into(), json.to_string().into_bytes()),
        ("mesh.ply".into(), b"ply\nformat ascii 1.0\nend_header\n".to_vec()),
        ("images/0000.png".into(), png(4, 3)),
    ]
}

/// A header with `path` written verbatim: tar::Builder itself refuses unsafe paths,
/// and these tests need to send them.
fn header(path: &str, size: u64, kind: tar::EntryType) -> tar::Header {
    let mut h = tar::Header::new_gnu();
    h.as_gnu_mut().unwrap().name[..path.len()].copy_from_slice(path.as_bytes());
    h.set_size(size);
    h.set_mode(0o644);
    h.set_entry_type(kind);
    h.set_cksum();
    h
}

fn tar_of(files: &[(String, Vec<u8>)]) -> Vec<u8> {
    let mut b = tar::Builder::new(Vec::new());
    for (p, d) in files {
        b.append(&header(p, d.len() as u64, tar::EntryType::Regular), d.as_slice())
            .unwrap();
    }
    b.into_inner().unwrap()
}

fn with_symlink(files: &[(String, Vec<u8>)]) -> Vec<u8> {
    let mut b = tar::Builder::new(Vec::new());
    for (p, d) in files {
        b.append(&header(p, d.len() as u64, tar::EntryType::Regular), d.as_slice())
            .unwrap();
    }
    let mut h = header("images/escape", 0, tar::EntryType::Symlink);
    h.set_link_name("/etc").unwrap();
    h.set_cksum();
    b.append(&h, &[][..]).unwrap();
    b.into_inner().unwrap()
}

fn gzip(bytes: &[u8]) -> Vec<u8> {
    let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    e.write_all(bytes).unwrap();
    e.finish().unwrap()
}

async fn post_archive(srv: &TestServer, query: &str, ctype: &str, body: Vec<u8>) -> reqwest::Response {
    srv.client
        .post(srv.url(&format!("/v1/locations{query}")))
        .header("content-type", ctype)
        .body(body)
        .send()
        .await
        .unwrap()
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map(|rd| {
            rd.flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

async fn upload_registers_a_location(b: Backend) {
    let srv = TestServer::start(Opts::new(b)).await;
    let root = srv.shared.data_dir.join("locations");
    // In one top folder, gzip-compressed, as `tar czf plaza.tgz plaza/` makes it.
    let nested: Vec<_> = location_files("plaza")
        .into_iter()
        .map(|(p, d)| (format!("plaza/{p}"), d))
        .collect();
    let r = post_archive(&srv, "", "application/gzip", gzip(&tar_of(&nested))).await;
    assert_eq!(r.status(), 201);
    let v: Value = r.json().await.unwrap();
    assert_eq!(v["name"], "plaza");
    assert_eq!(srv.get_json("/v1/locations/plaza").await.0, 200);
    assert_eq!(
        std::fs::read(root.join("plaza/images/0000.png")).unwrap(),
        png(4, 3)
    );
    assert_eq!(names(&root), ["plaza"]);
    assert!(
        names(&srv.shared.data_dir.join("uploads")).is_empty(),
        "spool removed"
    );

    // Again: refused without replace, accepted with it; a plain tar this time.
    let plain = tar_of(&location_files("plaza"));
    let r = post_archive(&srv, "", "application/x-tar", plain.clone()).await;
    assert_problem(r, 409, "location-exists").await;
    let r = post_archive(&srv, "?replace=true", "application/x-tar", plain).await;
    assert_eq!(r.status(), 201);
    assert_eq!(names(&root), ["plaza"]);

    // Registered: a restart on the same data loads it again.
    let shared = srv.shared.clone();
    srv.stop().await;
    let again = TestServer::start(Opts::new(b).share(&shared)).await;
    assert_eq!(again.get_json("/v1/locations/plaza").await.0, 200);
    again.stop().await;
}

async fn bad_archives_are_refused_and_leave_nothing(b: Backend) {
    let srv = TestServer::start(Opts::new(b).toml("[locations]\nmax_upload_bytes = 200000")).await;
    let root = srv.shared.data_dir.join("locations");
    let good = location_files("plaza");
    let plus = |p: &str| {
        let mut f = good.clone();
        f.push((p.into(), b"x".to_vec()));
        tar_of(&f)
    };
    let whole = tar_of(&good);
    let cases: Vec<(&str, Vec<u8>, u16, &str)> = vec![
        ("traversal", plus("../../escaped"), 400, "unsafe-archive-entry"),
        (
            "nested traversal",
            plus("images/../../escaped"),
            400,
            "unsafe-archive-entry",
        ),
        ("absolute path", plus("/tmp/escaped"), 400, "unsafe-archive-entry"),
        ("symlink", with_symlink(&good), 400, "unsafe-archive-entry"),
        // Cut inside the photo's content (512-byte blocks: header, location.json, header,
        // mesh, header, photo).
        (
            "truncated",
            whole[..512 * 5 + 20].to_vec(),
            400,
            "invalid-archive",
        ),
        (
            "truncated gzip",
            {
                let g = gzip(&whole);
                g[..g.len() / 2].to_vec()
            },
            400,
            "invalid-archive",
        ),
        (
            "not an archive",
            b"hello, not a tar at all".repeat(50),
            400,
            "invalid-archive",
        ),
        ("empty", Vec::new(), 400, "invalid-archive"),
        (
            "not a location",
            tar_of(&[("notes.txt".into(), b"hi".to_vec())]),
            422,
            "invalid-location",
        ),
        ("missing photo", tar_of(&good[..2]), 422, "invalid-location"),
        (
            "bad name",
            tar_of(&location_files("a b/c")),
            422,
            "invalid-location-name",
        ),
        // Unpacks fine, but the localizer cannot load it: removed again.
        (
            "fails to load",
            tar_of(&location_files("broken-site")),
            422,
            "invalid-location",
        ),
        ("over the body limit", vec![0u8; 300_000], 413, "body-too-large"),
    ];
    for (what, body, status, code) in cases {
        let r = post_archive(&srv, "", "application/x-tar", body).await;
        let v = assert_problem(r, status, code).await;
        eprintln!("{what}: {}", v["detail"]);
        assert!(names(&root).is_empty(), "{what} left {:?}", names(&root));
        assert!(!srv.shared.data_dir.join("escaped").exists());
        assert!(!Path::new("/tmp/escaped").exists());
    }
    assert!(names(&srv.shared.data_dir.join("uploads")).is_empty());
    // replace says nothing more to a folder registration (which always loads the folder
    // in place of a location of the same name): the answer is about the folder.
    let r = srv
        .client
        .post(srv.url("/v1/locations?replace=true"))
        .json(&serde_json::json!({ "path": "x" }))
        .send()
        .await
        .unwrap();
    assert_problem(r, 422, "invalid-location").await;
    // The server is fine: a good upload still works.
    let r = post_archive(&srv, "", "application/x-tar", tar_of(&good)).await;
    assert_eq!(r.status(), 201);
    srv.stop().await;
}

/// A client key cannot upload.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn upload_needs_an_admin_key() {
    let keys = "[auth]\nkeys = [{ name = \"app\", key = \"client-key-0000001\", role = \"client\" }]";
    let srv = TestServer::start(Opts::new(Backend::Sqlite).toml(keys)).await;
    let r = srv
        .client
        .post(srv.url("/v1/locations"))
        .bearer_auth("client-key-0000001")
        .header("content-type", "application/x-tar")
        .body(tar_of(&location_files("plaza")))
        .send()
        .await
        .unwrap();
    assert_problem(r, 403, "forbidden").await;
    assert!(names(&srv.shared.data_dir.join("locations")).is_empty());
    srv.stop().await;
}

/// The client gives up while its upload is being loaded: the upload still runs to its
/// end, so the served location and its folder agree (before, the dropped request
/// rolled the folder back while the load it had started went on: a ghost location,
/// served with no folder).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_cancelled_upload_leaves_no_ghost() {
    let srv = TestServer::start(Opts::new(Backend::Sqlite)).await;
    let root = srv.shared.data_dir.join("locations");
    let r = srv
        .client
        .post(srv.url("/v1/locations"))
        .header("content-type", "application/x-tar")
        .timeout(std::time::Duration::from_millis(400))
        .body(tar_of(&location_files("slowload-plaza")))
        .send()
        .await;
    assert!(r.is_err(), "the client gave up before the answer: {r:?}");
    tokio::time::sleep(std::time::Duration::from_millis(1500)).await;
    let served = srv.get_json("/v1/locations/slowload-plaza").await.0 == 200;
    let folder = root.join("slowload-plaza/location.json").is_file();
    assert!(served && folder, "served {served}, folder {folder}");
    // And it was remembered: reload finds its folder.
    let r = srv
        .client
        .post(srv.url("/v1/locations/slowload-plaza/reload"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    srv.stop().await;
}
