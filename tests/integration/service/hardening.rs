//! Issue 19's smaller gaps, each refused or survived: leftovers of a crash swept at
//! start, a lost database not silently replaced, `/metrics` behind the admin key,
//! problem documents for undecodable path segments and without server paths, and
//! photos judged at submission as the decoder will judge them (size, memory).

use std::time::{Duration, SystemTime};

use serde_json::Value;

use super::support::*;
use crate::both_backends;

both_backends! {
    leftovers_of_a_crash_are_swept_at_start => leftovers_of_a_crash_are_swept_at_start;
    metrics_can_require_an_admin_key => metrics_can_require_an_admin_key;
    odd_paths_get_problems_without_server_paths => odd_paths_get_problems_without_server_paths;
    photos_are_judged_at_submission_as_the_decoder_judges_them =>
        photos_are_judged_at_submission_as_the_decoder_judges_them;
}

fn age(path: &std::path::Path, by: Duration) {
    let t = SystemTime::now() - by;
    if path.is_dir() {
        std::fs::File::open(path).unwrap().set_modified(t).unwrap();
    } else {
        std::fs::File::options()
            .append(true)
            .open(path)
            .unwrap()
            .set_modified(t)
            .unwrap();
    }
}

async fn leftovers_of_a_crash_are_swept_at_start(b: Backend) {
    let shared = shared(b).await;
    // A server ran (its database exists), then crashed in the middle of things.
    TestServer::start(Opts::new(b).share(&shared)).await.stop().await;
    let data = shared.data_dir.clone();
    let root = data.join("locations");
    // What a crash in the middle of an upload, a staging and a photo write leaves.
    let spool = data.join("uploads/location-00000000deadbeef.tar");
    let staged = root.join(".plaza.partial-4242");
    let staged_file = root.join(".retrieval.bin.partial-77");
    let temp_photo = data.join("photos/ab/.abcdef.123.tmp");
    // A folder set aside while being replaced, its replacement never installed: put back.
    let aside = root.join(".fountain.previous-4242");
    // One set aside whose replacement was installed: the old copy goes.
    let replaced = root.join(".square.previous-4242");
    for dir in [&staged, &aside, &replaced, &root.join("square")] {
        std::fs::create_dir_all(dir).unwrap();
    }
    std::fs::write(aside.join("location.json"), b"{}").unwrap();
    std::fs::create_dir_all(temp_photo.parent().unwrap()).unwrap();
    std::fs::create_dir_all(spool.parent().unwrap()).unwrap();
    for f in [&spool, &staged_file, &temp_photo] {
        std::fs::write(f, b"half written").unwrap();
    }
    // What is not a leftover stays.
    let keep = [
        root.join("square"),
        root.join(".hidden-but-mine"),
        data.join("uploads/notes.txt"),
    ];
    std::fs::create_dir_all(&keep[1]).unwrap();
    std::fs::write(&keep[2], b"x").unwrap();
    let leftovers = [&spool, &staged, &staged_file, &temp_photo, &replaced];
    if b == Backend::Postgres {
        // A shared data directory: entries younger than an upload's time limit may be
        // another server's, and stay; older ones go.
        let srv = TestServer::start(Opts::new(b).share(&shared)).await;
        for p in leftovers {
            assert!(p.exists(), "{} is young: kept", p.display());
        }
        srv.stop().await;
        for p in leftovers.iter().chain([&&aside]) {
            age(p, Duration::from_secs(3 * 3600));
        }
    }
    let srv = TestServer::start(Opts::new(b).share(&shared)).await;
    for p in leftovers {
        assert!(!p.exists(), "{} was swept", p.display());
    }
    assert!(!aside.exists());
    assert!(
        root.join("fountain/location.json").is_file(),
        "the set-aside folder is back"
    );
    for p in &keep {
        assert!(p.exists(), "{} kept", p.display());
    }
    srv.stop().await;
}

/// SQLite's file deleted (or a volume not mounted) after the data directory was used:
/// the server refuses to start rather than serve an empty queue; on a fresh data
/// directory, or when told to, it creates the file.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_lost_database_is_not_silently_recreated() {
    let shared = shared(Backend::Sqlite).await;
    let srv = TestServer::start(Opts::new(Backend::Sqlite).share(&shared)).await;
    assert_eq!(srv.submit(1, &[]).await.status(), 202);
    srv.stop().await;
    let db = shared.data_dir.join("gail.sqlite");
    assert!(db.is_file(), "created on the first start");
    for ext in ["", "-wal", "-shm"] {
        let _ = std::fs::remove_file(format!("{}{ext}", db.display()));
    }
    let fake: std::sync::Arc<dyn gail::service::Localizer> = Fake::new();
    let e = match gail::service::Application::build(settings_for(&shared, ""), fake.clone()).await {
        Ok(_) => panic!("started on a lost database"),
        Err(e) => e.to_string(),
    };
    assert!(
        e.contains("gail.sqlite is missing") && e.contains("create_if_missing"),
        "{e}"
    );
    assert!(!db.exists(), "nothing was created");
    let app = gail::service::Application::build(
        settings_for(&shared, "[database]\ncreate_if_missing = true"),
        fake,
    )
    .await
    .expect("told to start afresh");
    drop(app);
    assert!(db.is_file());
}

async fn metrics_can_require_an_admin_key(b: Backend) {
    let keys = "[auth]\nkeys = [{ name = \"app\", key = \"client-key-0123456789\", role = \"client\" }, \
                { name = \"ops\", key = \"admin-key-0123456789\", role = \"admin\" }]";
    let get = |srv: &TestServer, key: Option<&str>| {
        let mut r = srv.client.get(srv.url("/metrics"));
        if let Some(k) = key {
            r = r.bearer_auth(k);
        }
        r.send()
    };
    // Off by default: anyone reaching the port reads it.
    let srv = TestServer::start(Opts::new(b).toml(keys)).await;
    assert_eq!(get(&srv, None).await.unwrap().status(), 200);
    srv.stop().await;
    let srv = TestServer::start(
        Opts::new(b)
            .toml(keys)
            .toml("[server]\nmetrics_require_admin = true"),
    )
    .await;
    assert_problem(get(&srv, None).await.unwrap(), 401, "unauthorized").await;
    assert_problem(
        get(&srv, Some("client-key-0123456789")).await.unwrap(),
        403,
        "forbidden",
    )
    .await;
    let r = get(&srv, Some("admin-key-0123456789")).await.unwrap();
    assert_eq!(r.status(), 200);
    assert!(r.text().await.unwrap().contains("gail_"));
    srv.stop().await;
}

async fn odd_paths_get_problems_without_server_paths(b: Backend) {
    let srv = TestServer::start(Opts::new(b)).await;
    // A path segment that is not UTF-8 once percent-decoded.
    for path in [
        "/v1/localizations/%FF%FE",
        "/v1/localizations/%C3%28/overlay.png",
        "/v1/locations/%FF",
        "/v1/locations/%FF/scene",
    ] {
        let r = srv.client.get(srv.url(path)).send().await.unwrap();
        let v = assert_problem(r, 400, "invalid-path").await;
        assert!(v["detail"].as_str().unwrap().contains("UTF-8"), "{path}: {v}");
    }
    // A 422 about a location folder names it relative to the locations root.
    let root = srv.shared.data_dir.join("locations");
    std::fs::create_dir_all(root.join("sites/broken-one")).unwrap();
    let r = srv
        .client
        .post(srv.url("/v1/locations"))
        .json(&serde_json::json!({ "path": "sites/broken-one" }))
        .send()
        .await
        .unwrap();
    let v = assert_problem(r, 422, "invalid-location").await;
    let detail = v["detail"].as_str().unwrap();
    assert!(detail.contains("sites/broken-one"), "{detail}");
    let tmp = srv
        .shared
        .data_dir
        .parent()
        .unwrap()
        .to_string_lossy()
        .to_string();
    assert!(!detail.contains(&tmp) && !detail.contains("/tmp/"), "{detail}");
    srv.stop().await;
}

/// A PNG header claiming `w × h` pixels (`interlace` 1: Adam7), with an IDAT and IEND.
fn png_claiming(w: u32, h: u32, interlace: u8) -> Vec<u8> {
    fn chunk(out: &mut Vec<u8>, kind: &[u8], data: &[u8]) {
        out.extend_from_slice(&(data.len() as u32).to_be_bytes());
        let mut crc = crc32fast::Hasher::new();
        crc.update(kind);
        crc.update(data);
        out.extend_from_slice(kind);
        out.extend_from_slice(data);
        out.extend_from_slice(&crc.finalize().to_be_bytes());
    }
    let mut out = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut ihdr = Vec::new();
    ihdr.extend_from_slice(&w.to_be_bytes());
    ihdr.extend_from_slice(&h.to_be_bytes());
    ihdr.extend_from_slice(&[8, 6, 0, 0, interlace]);
    chunk(&mut out, b"IHDR", &ihdr);
    chunk(
        &mut out,
        b"IDAT",
        &[0x78, 0x9c, 0x03, 0x00, 0x00, 0x00, 0x00, 0x01],
    );
    chunk(&mut out, b"IEND", &[]);
    out
}

async fn photos_are_judged_at_submission_as_the_decoder_judges_them(b: Backend) {
    let srv = TestServer::start(Opts::new(b).toml("[jobs]\ndecode_budget_megabytes = 32")).await;
    let post = |body: Vec<u8>| {
        srv.client
            .post(srv.url("/v1/localizations"))
            .header("content-type", "image/png")
            .body(body)
            .send()
    };
    // 40,000 × 10 is few pixels but over the decoder's 30,000 px a side.
    let v = assert_problem(
        post(png_claiming(40_000, 10, 0)).await.unwrap(),
        422,
        "image-too-large",
    )
    .await;
    assert!(
        v["detail"].as_str().unwrap().contains("30000 pixels a side"),
        "{v}"
    );
    // 4,000 × 4,000 RGBA: read row by row it costs little and is admitted; interlaced it
    // is held whole (64 MB), over this server's 32 MB budget.
    let r = post(png_claiming(4_000, 4_000, 0)).await.unwrap();
    assert_eq!(r.status(), 202, "{:?}", r.text().await);
    let v = assert_problem(
        post(png_claiming(4_000, 4_000, 1)).await.unwrap(),
        422,
        "image-too-large",
    )
    .await;
    let detail = v["detail"].as_str().unwrap();
    assert!(detail.contains("budget of 32 MB"), "{detail}");
    let _: Value = v;
    srv.stop().await;
}
