//! Fault injection (issue 19): the database connection cut and restored in the middle
//! of jobs, `gail serve` SIGKILLed during a webhook delivery and during an upload, slow
//! webhook receivers, and a full disk. Each checks that no accepted job is lost (every
//! one ends `done`) and that what the server cannot do meanwhile is answered with a
//! clear problem document (503 or 507 with Retry-After), never a bare 500.

use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use serde_json::Value;

use super::crash::{Serve, client, post_photo, query_photos, serve_config, synth_site, wait_done};
use super::support::*;
use super::webhook::{SECRET, host_port, receiver, verify};

// ---------------------------------------------------------------- helpers

/// A problem document with this status and code, and a Retry-After.
async fn assert_retry_later(r: reqwest::Response, status: u16, code: &str) -> Value {
    let retry = r
        .headers()
        .get("retry-after")
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.parse::<u64>().ok());
    let v = assert_problem(r, status, code).await;
    assert!(retry.is_some_and(|s| s > 0), "{code} carries Retry-After: {v}");
    v
}

/// A TCP proxy between the service and PostgreSQL: [`Proxy::cut`] closes every
/// connection through it and closes new ones on accept (the database gone, as for a
/// network failure or a restart), [`Proxy::restore`] lets them through again.
struct Proxy {
    addr: SocketAddr,
    state: Arc<Mutex<(bool, Vec<tokio::task::JoinHandle<()>>)>>,
    accept: tokio::task::JoinHandle<()>,
}

impl Proxy {
    async fn start(upstream: String) -> Self {
        let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
        let addr = listener.local_addr().unwrap();
        let state: Arc<Mutex<(bool, Vec<tokio::task::JoinHandle<()>>)>> = Arc::default();
        let st = state.clone();
        let accept = tokio::spawn(async move {
            loop {
                let Ok((mut down, _)) = listener.accept().await else {
                    continue;
                };
                let mut s = st.lock().unwrap();
                if s.0 {
                    drop(down);
                    continue;
                }
                let upstream = upstream.clone();
                s.1.retain(|t| !t.is_finished());
                s.1.push(tokio::spawn(async move {
                    if let Ok(mut up) = tokio::net::TcpStream::connect(&upstream).await {
                        let _ = tokio::io::copy_bidirectional(&mut down, &mut up).await;
                    }
                }));
            }
        });
        Self { addr, state, accept }
    }

    fn cut(&self) {
        let mut s = self.state.lock().unwrap();
        s.0 = true;
        for t in s.1.drain(..) {
            t.abort();
        }
    }

    fn restore(&self) {
        self.state.lock().unwrap().0 = false;
    }

    /// `url` (a PostgreSQL URL) through this proxy.
    fn route(&self, url: &str) -> String {
        let mut u = reqwest::Url::parse(url).unwrap();
        u.set_host(Some("127.0.0.1")).unwrap();
        u.set_port(Some(self.addr.port())).unwrap();
        u.to_string()
    }
}

impl Drop for Proxy {
    fn drop(&mut self) {
        self.accept.abort();
        self.cut();
    }
}

fn upstream_of(url: &str) -> String {
    let u = reqwest::Url::parse(url).unwrap();
    format!(
        "{}:{}",
        u.host_str().unwrap_or("127.0.0.1"),
        u.port().unwrap_or(5432)
    )
}

async fn submit_id(srv: &TestServer, seed: u8, location: &str) -> String {
    let r = srv.submit(seed, &[("location", location)]).await;
    assert_eq!(r.status(), 202, "{:?}", r.text().await);
    r.json::<Value>().await.unwrap()["id"]
        .as_str()
        .unwrap()
        .to_string()
}

/// Every job ends done, each run at most twice (once more after a fault).
async fn all_done(srv: &TestServer, ids: &[String], secs: u64) {
    let deadline = Instant::now() + Duration::from_secs(secs);
    for id in ids {
        let v = loop {
            let (status, v) = srv.get_json(&format!("/v1/localizations/{id}")).await;
            if status == 200 && matches!(v["state"].as_str(), Some("done" | "failed" | "cancelled")) {
                break v;
            }
            assert!(Instant::now() < deadline, "job {id} did not end: {status} {v}");
            tokio::time::sleep(Duration::from_millis(50)).await;
        };
        assert_eq!(v["state"], "done", "no accepted job is lost: {v}");
        assert!((1..=2).contains(&v["attempts"].as_u64().unwrap()), "{v}");
    }
}

// ---------------------------------------------------------------- the database cut

/// PostgreSQL out of reach (every connection cut, new ones closed) while two jobs are
/// in the pipeline and one is queued: submissions, reads and `/readyz` answer 503
/// `storage-unavailable` with Retry-After; once the database is back, every job ends
/// done and new submissions are taken.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_database_cut_and_restored_mid_run_loses_no_job() {
    let Some(url) = postgres_url() else {
        eprintln!("GAIL_TEST_POSTGRES_URL not set: database cut test skipped");
        return;
    };
    let shared = shared(Backend::Postgres).await;
    let proxy = Proxy::start(upstream_of(&url)).await;
    let mut via = shared.clone();
    via.database_url = proxy.route(&shared.database_url);
    let srv = TestServer::start(
        Opts::new(Backend::Postgres)
            .share(&via)
            .toml("[jobs]\nworkers = 2\nlease_seconds = 4"),
    )
    .await;
    srv.fake.gate.close();
    let mut ids = Vec::new();
    for seed in 1..=3 {
        ids.push(submit_id(&srv, seed, "slow").await);
    }
    let fake = srv.fake.clone();
    eventually(10, "two jobs in the pipeline", || {
        fake.running.load(Ordering::SeqCst) == 2
    })
    .await;

    proxy.cut();
    // The pipelines end while the database is away: their ends cannot be written yet.
    srv.fake.gate.open();
    let t = Instant::now();
    let r = srv.submit(9, &[("location", "square")]).await;
    assert_retry_later(r, 503, "storage-unavailable").await;
    assert!(
        t.elapsed() < Duration::from_secs(15),
        "answered in {:?}",
        t.elapsed()
    );
    let r = srv
        .client
        .get(srv.url(&format!("/v1/localizations/{}", ids[0])))
        .send()
        .await
        .unwrap();
    assert_retry_later(r, 503, "storage-unavailable").await;
    let (status, ready) = srv.get_json("/readyz").await;
    assert_eq!(
        (status, &ready["database"]),
        (503, &Value::Bool(false)),
        "{ready}"
    );
    tokio::time::sleep(Duration::from_secs(2)).await;

    proxy.restore();
    all_done(&srv, &ids, 60).await;
    let (status, ready) = srv.get_json("/readyz").await;
    assert_eq!(status, 200, "{ready}");
    let after = submit_id(&srv, 10, "square").await;
    all_done(&srv, &[after], 30).await;
    srv.stop().await;
}

// ---------------------------------------------------------------- slow receivers

/// More slow deliveries to one receiver than there are delivery slots: another
/// client's callback still goes out at once (deliveries to one host take at most
/// `webhooks.per_host_concurrency` slots).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn many_slow_deliveries_to_one_host_do_not_delay_another_hosts() {
    let (slow, slow_url) = receiver(0).await;
    slow.delay_ms.store(8000, Ordering::SeqCst);
    // Another port: another origin.
    let (fast, fast_url) = receiver(0).await;
    let cfg = format!(
        "[webhooks]\nallowed_hosts = [{:?}, {:?}]\nsecret = \"{SECRET}\"\npoll_interval_ms = 20\n\
         timeout_seconds = 20\nconcurrency = 4\nper_host_concurrency = 2",
        host_port(&slow_url),
        host_port(&fast_url),
    );
    let srv = TestServer::start(Opts::new(Backend::Sqlite).toml(&cfg)).await;
    let mut slow_ids = Vec::new();
    for seed in 60..66 {
        let r = srv.submit(seed, &[("callback_url", &slow_url)]).await;
        assert_eq!(r.status(), 202);
        slow_ids.push(
            r.json::<Value>().await.unwrap()["id"]
                .as_str()
                .unwrap()
                .to_string(),
        );
    }
    let s2 = slow.clone();
    eventually(10, "slow deliveries under way", || {
        s2.calls.load(Ordering::SeqCst) >= 2
    })
    .await;
    let t = Instant::now();
    let r = srv.submit(70, &[("callback_url", &fast_url)]).await;
    assert_eq!(r.status(), 202);
    let f2 = fast.clone();
    eventually(4, "the other host's callback delivered meanwhile", || {
        !f2.got.lock().unwrap().is_empty()
    })
    .await;
    let (headers, body) = fast.got.lock().unwrap()[0].clone();
    verify(&headers, &body);
    assert!(t.elapsed() < Duration::from_secs(4));
    assert_eq!(
        slow.calls.load(Ordering::SeqCst),
        2,
        "the slow host holds two slots, no more"
    );
    // Every job is done whatever its callback does.
    all_done(&srv, &slow_ids, 30).await;
    srv.stop().await;
}

// ---------------------------------------------------------------- a full disk

/// A small tmpfs mounted for the test (root only), unmounted when dropped.
struct Tmpfs {
    dir: PathBuf,
    _tmp: tempfile::TempDir,
}

impl Tmpfs {
    fn mount(megabytes: u32) -> Option<Self> {
        // SAFETY: geteuid has no preconditions.
        if unsafe { libc::geteuid() } != 0 {
            return None;
        }
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("disk");
        std::fs::create_dir(&dir).unwrap();
        let ok = std::process::Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={megabytes}m"), "tmpfs"])
            .arg(&dir)
            .status()
            .is_ok_and(|s| s.success());
        ok.then_some(Self { dir, _tmp: tmp })
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        // Lazy: unmounted even while a file on it is still open.
        let _ = std::process::Command::new("umount")
            .arg("-l")
            .arg(&self.dir)
            .status();
    }
}

/// Fill the file system holding `dir` (a file of zeros written until ENOSPC).
fn fill(dir: &Path) -> PathBuf {
    use std::io::Write;
    let path = dir.join("filler");
    let mut f = std::fs::File::create(&path).unwrap();
    let block = vec![0u8; 64 << 10];
    loop {
        match f.write(&block) {
            Ok(0) => break,
            Ok(_) => {}
            Err(e) => {
                assert_eq!(e.raw_os_error(), Some(28), "{e}");
                break;
            }
        }
    }
    // Smaller writes fill the last partial block.
    while f.write(&[0u8; 512]).is_ok_and(|n| n > 0) {}
    let _ = f.sync_all();
    path
}

/// The data directory (SQLite database, photo store) on a 24 MB tmpfs, filled while two
/// jobs run: a submission gets 507 `insufficient-storage` with Retry-After, `/readyz`
/// says 503 (storage), never a 500; once space is freed every accepted job ends done.
/// Needs root (a real tmpfs); skipped with a note otherwise.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_full_disk_is_507_and_loses_no_job() {
    let Some(disk) = Tmpfs::mount(24) else {
        if std::env::var_os("CI").is_some() && unsafe { libc::geteuid() } == 0 {
            panic!("CI runs as root: the full-disk test needs its tmpfs");
        }
        eprintln!("not root, or tmpfs cannot be mounted: full-disk test skipped");
        return;
    };
    let mut shared = shared(Backend::Sqlite).await;
    shared.data_dir = disk.dir.join("data");
    let srv = TestServer::start(
        Opts::new(Backend::Sqlite)
            .share(&shared)
            .toml("[jobs]\nworkers = 2\nlease_seconds = 4"),
    )
    .await;
    srv.fake.gate.close();
    let mut ids = Vec::new();
    for seed in 1..=3 {
        ids.push(submit_id(&srv, seed, "slow").await);
    }
    let fake = srv.fake.clone();
    eventually(10, "two jobs in the pipeline", || {
        fake.running.load(Ordering::SeqCst) == 2
    })
    .await;

    let filler = fill(&disk.dir);
    // A new photo cannot be stored.
    let r = srv.submit(20, &[("location", "square")]).await;
    assert_retry_later(r, 507, "insufficient-storage").await;
    let (status, ready) = srv.get_json("/readyz").await;
    assert_eq!(status, 503, "{ready}");
    assert_eq!(ready["storage"], false, "{ready}");
    // The pipelines end on a full disk; reads still answer (200, or a clear 503/507).
    srv.fake.gate.open();
    tokio::time::sleep(Duration::from_secs(1)).await;
    for id in &ids {
        let r = srv
            .client
            .get(srv.url(&format!("/v1/localizations/{id}")))
            .send()
            .await
            .unwrap();
        let s = r.status().as_u16();
        assert!(matches!(s, 200 | 503 | 507), "{s}: {:?}", r.text().await);
    }

    std::fs::remove_file(&filler).unwrap();
    all_done(&srv, &ids, 60).await;
    let after = submit_id(&srv, 21, "square").await;
    all_done(&srv, &[after], 30).await;
    let (status, ready) = srv.get_json("/readyz").await;
    assert_eq!(status, 200, "{ready}");
    srv.stop().await;
}

// ---------------------------------------------------------------- SIGKILL

/// The first query photo of the site.
fn first_query(site: &Path) -> Vec<u8> {
    std::fs::read(&query_photos(site)[0]).unwrap()
}

/// `gail serve` SIGKILLed while its callback is being delivered (the receiver has the
/// request and has not answered): started again, it delivers the callback again, signed,
/// and the job stays done.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sigkill_during_a_webhook_delivery_delivers_it_after_restart() {
    let tmp = tempfile::tempdir().unwrap();
    let site = synth_site(tmp.path());
    let (rec, url) = receiver(0).await;
    rec.delay_ms.store(120_000, Ordering::SeqCst);
    let config = serve_config(
        tmp.path(),
        1,
        &format!(
            "[webhooks]\nallowed_hosts = [{:?}]\nsecret = \"{SECRET}\"\npoll_interval_ms = 50\n\
             timeout_seconds = 2\ninitial_backoff_ms = 100\n",
            host_port(&url)
        ),
    );
    let c = client();
    let node = Serve::start(&config, &site);
    node.ready(&c).await;
    let photo = first_query(&site);
    let id = post_photo(&c, &node, &photo, &format!("&callback_url={url}")).await;
    let r2 = rec.clone();
    eventually(300, "the callback under way", || {
        r2.calls.load(Ordering::SeqCst) >= 1
    })
    .await;
    node.kill();
    // The receiver answers from now on; the delivery the kill cut short is made again.
    rec.delay_ms.store(0, Ordering::SeqCst);
    let node = Serve::start(&config, &site);
    node.ready(&c).await;
    let r2 = rec.clone();
    eventually(60, "the callback delivered after the restart", || {
        !r2.got.lock().unwrap().is_empty()
    })
    .await;
    let (headers, body) = rec.got.lock().unwrap()[0].clone();
    verify(&headers, &body);
    let doc: Value = serde_json::from_slice(&body).unwrap();
    assert_eq!(
        (doc["id"].as_str(), doc["state"].as_str()),
        (Some(id.as_str()), Some("done"))
    );
    assert_eq!(
        wait_done(&c, &node, std::slice::from_ref(&id)).await,
        0,
        "the job ran once"
    );
    let deadline = Instant::now() + Duration::from_secs(30);
    loop {
        let v = super::crash::job(&c, &node, &id).await;
        if v["webhook"]["state"] == "delivered" {
            break;
        }
        assert!(Instant::now() < deadline, "{v}");
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    node.stop();
}

/// A tar of the site's location folder (location.json, mesh, images) as the location
/// `name` (its location.json renamed), under `name/`.
fn site_tar(site: &Path, name: &str) -> Vec<u8> {
    let mut b = tar::Builder::new(Vec::new());
    let mut meta: Value =
        serde_json::from_slice(&std::fs::read(site.join("location.json")).unwrap()).unwrap();
    meta["name"] = Value::String(name.into());
    let meta = serde_json::to_vec_pretty(&meta).unwrap();
    let mut h = tar::Header::new_gnu();
    h.set_size(meta.len() as u64);
    h.set_mode(0o644);
    h.set_cksum();
    b.append_data(&mut h, format!("{name}/location.json"), meta.as_slice())
        .unwrap();
    for entry in std::fs::read_dir(site).unwrap().flatten() {
        let file = entry.file_name().to_string_lossy().to_string();
        if entry.path().is_dir() {
            if file == "images" {
                b.append_dir_all(format!("{name}/images"), entry.path()).unwrap();
            }
        } else if file != "location.json" {
            b.append_path_with_name(entry.path(), format!("{name}/{file}"))
                .unwrap();
        }
    }
    b.into_inner().unwrap()
}

/// `gail serve` SIGKILLed in the middle of a location upload (half the archive sent)
/// while a job is queued: started again, the spool is gone, no half location is
/// served, the job ends done, and the same upload then succeeds.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sigkill_during_an_upload_leaves_nothing_and_loses_no_job() {
    use tokio::io::AsyncWriteExt;
    let tmp = tempfile::tempdir().unwrap();
    let site = synth_site(tmp.path());
    let config = serve_config(tmp.path(), 1, "");
    let c = client();
    let node = Serve::start(&config, &site);
    node.ready(&c).await;
    let photo = first_query(&site);
    let ids = vec![
        post_photo(&c, &node, &photo, "&client_ref=a").await,
        post_photo(&c, &node, &photo, "&client_ref=b").await,
    ];
    let archive = site_tar(&site, "plaza");
    let addr = node.base.trim_start_matches("http://").to_string();
    let mut conn = tokio::net::TcpStream::connect(&addr).await.unwrap();
    let head = format!(
        "POST /v1/locations HTTP/1.1\r\nHost: {addr}\r\nContent-Type: application/x-tar\r\nContent-Length: {}\r\n\r\n",
        archive.len()
    );
    conn.write_all(head.as_bytes()).await.unwrap();
    conn.write_all(&archive[..archive.len() / 2]).await.unwrap();
    conn.flush().await.unwrap();
    let uploads = tmp.path().join("data/uploads");
    let spooled = || {
        std::fs::read_dir(&uploads)
            .map(|d| d.flatten().count())
            .unwrap_or(0)
    };
    eventually(30, "the upload spooled", || spooled() > 0).await;
    node.kill();
    drop(conn);

    let node = Serve::start(&config, &site);
    node.ready(&c).await;
    assert_eq!(spooled(), 0, "the spool of the cut upload was swept");
    let r = c.get(node.url("/v1/locations/plaza")).send().await.unwrap();
    assert_problem(r, 404, "not-found").await;
    let root = tmp.path().join("data/locations");
    let leftovers: Vec<String> = std::fs::read_dir(&root)
        .map(|d| {
            d.flatten()
                .map(|e| e.file_name().to_string_lossy().to_string())
                .collect()
        })
        .unwrap_or_default();
    assert!(leftovers.is_empty(), "nothing half-installed: {leftovers:?}");
    wait_done(&c, &node, &ids).await;
    let r = c
        .post(node.url("/v1/locations"))
        .header("content-type", "application/x-tar")
        .body(archive)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 201, "{}", r.text().await.unwrap());
    node.stop();
}
