//! The queue's durability: crash and restart, graceful shutdown, retention;
//! two servers on one PostgreSQL queue; the shipped `gail serve` binary.

use std::collections::HashSet;
use std::io::{BufRead, BufReader};
use std::sync::atomic::Ordering;
use std::time::Duration;

use serde_json::Value;

use super::support::*;
use crate::both_backends;

both_backends! {
    crash_then_restart_completes_every_job => crash_then_restart_completes_every_job;
    graceful_shutdown_requeues_running_jobs => graceful_shutdown_requeues_running_jobs;
    retention_deletes_old_jobs_and_photos => retention_deletes_old_jobs_and_photos;
}

async fn submit_ids(srv: &TestServer, n: u8, location: &str) -> Vec<String> {
    let mut ids = Vec::new();
    for i in 0..n {
        let r = srv.submit(100 + i, &[("location", location)]).await;
        assert_eq!(r.status(), 202);
        ids.push(
            r.json::<Value>().await.unwrap()["id"]
                .as_str()
                .unwrap()
                .to_string(),
        );
    }
    ids
}

/// The crash is in-process: the first server's runtime is dropped at once while its
/// workers are inside the localizer, so none of their writes happen and the rows
/// stay `running` (as after SIGKILL). A second server on the same data directory and
/// database recovers them (SQLite: at start; PostgreSQL: when the lease expires).
async fn crash_then_restart_completes_every_job(b: Backend) {
    let cfg = "[jobs]\nworkers = 2\nlease_seconds = 3";
    let first = TestServer::start(Opts::new(b).toml(cfg)).await;
    first.fake.gate.close();
    let ids = submit_ids(&first, 5, "slow").await;
    let fake1 = first.fake.clone();
    eventually(10, "two jobs running", || {
        fake1.running.load(Ordering::SeqCst) == 2
    })
    .await;
    let shared = first.shared.clone();
    first.crash();
    // The crashed server's localizer calls end now, into the void.
    fake1.gate.open();

    let second = TestServer::start(Opts::new(b).toml(cfg).share(&shared)).await;
    for id in &ids {
        let v = second.wait_final(id).await;
        assert_eq!(v["state"], "done", "{v}");
        assert_eq!(v["result"]["status"], "accepted");
    }
    // The two interrupted jobs ran again (attempt 2); every job ran once on the second server.
    let (_, list) = second.get_json("/v1/localizations?limit=50").await;
    let retried = list["items"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|j| j["attempts"] == 2)
        .count();
    assert_eq!(retried, 2, "{list}");
    for id in &ids {
        assert_eq!(second.fake.calls_of(id), 1);
    }
    second.stop().await;
}

async fn graceful_shutdown_requeues_running_jobs(b: Backend) {
    let cfg = "[jobs]\nworkers = 1\n[server]\nshutdown_grace_seconds = 0";
    let first = TestServer::start(Opts::new(b).toml(cfg)).await;
    first.fake.gate.close();
    let ids = submit_ids(&first, 2, "slow").await;
    let fake1 = first.fake.clone();
    eventually(10, "a job running", || fake1.running.load(Ordering::SeqCst) == 1).await;
    let shared = first.shared.clone();
    first.stop().await;
    assert_eq!(
        fake1.running.load(Ordering::SeqCst),
        0,
        "the running job was interrupted"
    );

    let second = TestServer::start(Opts::new(b).toml(cfg).share(&shared)).await;
    for id in &ids {
        let v = second.wait_final(id).await;
        assert_eq!(v["state"], "done");
        assert_eq!(v["attempts"], 1, "an interrupted attempt does not count: {v}");
    }
    second.stop().await;
}

async fn retention_deletes_old_jobs_and_photos(b: Backend) {
    let srv =
        TestServer::start(Opts::new(b).toml("[jobs]\nretention_hours = 0\ncleanup_interval_seconds = 1"))
            .await;
    // The job waits behind the gate while its photo is made two hours old: the cleanup
    // spares photos stored or submitted again within the hour (a submission of the same
    // photo may be under way while the last job using it is deleted).
    srv.fake.gate.close();
    let ids = submit_ids(&srv, 1, "slow").await;
    let photos = srv.shared.data_dir.join("photos");
    let count_files = |dir: &std::path::Path| walk(dir).len();
    assert_eq!(count_files(&photos), 1);
    // In a cluster the photo is a blob in the database too; plant two blobs no job nor
    // location refers to, an old one (swept) and a young one (spared).
    let pg = match b {
        Backend::Postgres => {
            use sqlx::Connection;
            let mut c = sqlx::PgConnection::connect(&srv.shared.database_url)
                .await
                .unwrap();
            let now = std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .unwrap()
                .as_millis() as i64;
            for (sha, at) in [("c".repeat(64), now - 7_200_000), ("d".repeat(64), now)] {
                sqlx::query("INSERT INTO blobs (sha256, size, chunks, created_at) VALUES ($1, 0, 0, $2)")
                    .bind(sha)
                    .bind(at)
                    .execute(&mut c)
                    .await
                    .unwrap();
            }
            Some(c)
        }
        Backend::Sqlite => None,
    };
    for p in walk(&photos) {
        std::fs::File::options()
            .append(true)
            .open(&p)
            .unwrap()
            .set_modified(std::time::SystemTime::now() - Duration::from_secs(7200))
            .unwrap();
    }
    srv.fake.gate.open();
    // Two photos no job refers to (a refused submission's): the one stored
    // two hours ago is swept, the one stored just now is spared.
    let plant = |sha: &str, age: Duration| {
        let dir = photos.join(&sha[..2]);
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(sha);
        std::fs::write(&path, b"orphan").unwrap();
        std::fs::File::options()
            .append(true)
            .open(&path)
            .unwrap()
            .set_modified(std::time::SystemTime::now() - age)
            .unwrap();
        path
    };
    let old_orphan = plant(&"a".repeat(64), Duration::from_secs(7200));
    let young_orphan = plant(&"b".repeat(64), Duration::ZERO);
    let c = srv.client.clone();
    let url = srv.url(&format!("/v1/localizations/{}", ids[0]));
    let deadline = std::time::Instant::now() + Duration::from_secs(20);
    loop {
        let s = c.get(&url).send().await.unwrap().status();
        if s == 404 {
            break;
        }
        assert!(
            std::time::Instant::now() < deadline,
            "the old job was not deleted"
        );
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    tokio::time::sleep(Duration::from_millis(200)).await;
    let deadline = std::time::Instant::now() + Duration::from_secs(10);
    while old_orphan.exists() && std::time::Instant::now() < deadline {
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    assert!(!old_orphan.exists(), "an old photo no job refers to is swept");
    assert!(young_orphan.exists(), "a young one is spared");
    assert_eq!(count_files(&photos), 1, "the job's photo was deleted too");
    if let Some(mut c) = pg {
        let deadline = std::time::Instant::now() + Duration::from_secs(10);
        let blobs = loop {
            let blobs: Vec<String> = sqlx::query_scalar("SELECT sha256 FROM blobs ORDER BY sha256")
                .fetch_all(&mut c)
                .await
                .unwrap();
            if blobs.len() <= 1 || std::time::Instant::now() > deadline {
                break blobs;
            }
            tokio::time::sleep(Duration::from_millis(100)).await;
        };
        assert_eq!(
            blobs,
            ["d".repeat(64)],
            "the job's photo blob and the old orphan went"
        );
    }
    srv.stop().await;
}

fn walk(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    if let Ok(rd) = std::fs::read_dir(dir) {
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                out.extend(walk(&p));
            } else {
                out.push(p);
            }
        }
    }
    out
}

/// Two server instances (each its own runtime, database pool and two workers) in this
/// process, sharing one PostgreSQL queue and data directory: 50 jobs, each run exactly once.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn two_servers_share_a_postgres_queue() {
    if postgres_url().is_none() {
        eprintln!("GAIL_TEST_POSTGRES_URL not set: skipped");
        return;
    }
    let cfg = "[jobs]\nworkers = 2\npoll_interval_ms = 20";
    let a = TestServer::start(Opts::new(Backend::Postgres).toml(cfg)).await;
    let b = TestServer::start(Opts::new(Backend::Postgres).toml(cfg).share(&a.shared)).await;
    let mut ids = Vec::new();
    for i in 0..50u8 {
        let srv = if i % 2 == 0 { &a } else { &b };
        let r = srv.submit(150 + i, &[("location", "square")]).await;
        assert_eq!(r.status(), 202);
        ids.push(
            r.json::<Value>().await.unwrap()["id"]
                .as_str()
                .unwrap()
                .to_string(),
        );
    }
    for id in &ids {
        let v = a.wait_final(id).await;
        assert_eq!(v["state"], "done");
        assert_eq!(v["attempts"], 1);
    }
    let unique: HashSet<_> = ids.iter().collect();
    assert_eq!(unique.len(), 50);
    for id in &ids {
        let n = a.fake.calls_of(id) + b.fake.calls_of(id);
        assert_eq!(n, 1, "job {id} ran {n} times");
    }
    assert!(
        a.fake.total_calls() > 0 && b.fake.total_calls() > 0,
        "both servers worked"
    );
    assert_eq!(a.fake.total_calls() + b.fake.total_calls(), 50);
    b.stop().await;
    a.stop().await;
}

/// The shipped binary: `gail serve` runs the pipeline; with no location loaded
/// it is alive but not ready, refuses a submission (no node holds a location to
/// search: the job could never run), and stops cleanly on SIGTERM.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn gail_serve_binary_runs_the_pipeline() {
    let dir = tempfile::tempdir().unwrap();
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_gail"))
        .args(["serve", "--listen", "127.0.0.1:0", "--data-dir"])
        .arg(dir.path().join("data"))
        .env("GAIL__JOBS__WORKERS", "1")
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let stderr = child.stderr.take().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            if let Some(addr) = line.strip_prefix("gail serve: listening on ") {
                let _ = tx.send(addr.to_string());
            }
        }
    });
    let base = rx
        .recv_timeout(Duration::from_secs(60))
        .expect("the server starts");
    let c = reqwest::Client::new();
    assert_eq!(
        c.get(format!("{base}/healthz")).send().await.unwrap().status(),
        200
    );
    let r = c.get(format!("{base}/readyz")).send().await.unwrap();
    assert_eq!(r.status(), 503);
    let v: Value = r.json().await.unwrap();
    assert_eq!(
        (v["pipeline"].as_bool(), v["database"].as_bool()),
        (Some(true), Some(true))
    );
    let r = c
        .post(format!("{base}/v1/localizations"))
        .header("content-type", "image/jpeg")
        .body(jpeg(1))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 503, "a submission no node can run is refused");
    let p: Value = r.json().await.unwrap();
    assert_eq!(p["code"], "no-location-loaded", "{p}");
    let (_, v) = (
        200,
        c.get(format!("{base}/v1/locations"))
            .send()
            .await
            .unwrap()
            .json::<Value>()
            .await
            .unwrap(),
    );
    assert!(v["items"].as_array().unwrap().is_empty());
    assert!(
        dir.path().join("data/gail.sqlite").exists(),
        "SQLite created on first start"
    );

    let pid = child.id().to_string();
    assert!(
        std::process::Command::new("kill")
            .args(["-TERM", &pid])
            .status()
            .unwrap()
            .success()
    );
    let status = child.wait().unwrap();
    assert!(status.success(), "graceful exit on SIGTERM: {status}");
}

/// The job's end cannot be written (an injected write failure of that one update,
/// while claims, progress and leases still work): its lease is no longer renewed once
/// the pipeline has ended, so the reaper re-queues it and it runs again, instead of
/// staying `running` for good with a lease renewed by the heartbeat.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_job_whose_end_cannot_be_written_goes_back_to_the_queue() {
    use sqlx::Connection;
    let cfg = "[jobs]\nworkers = 1\nlease_seconds = 3";
    let srv = TestServer::start(Opts::new(Backend::Sqlite).toml(cfg)).await;
    let db = srv.shared.data_dir.join("gail.sqlite");
    let mut c = sqlx::SqliteConnection::connect(&format!("sqlite://{}", db.display()))
        .await
        .unwrap();
    sqlx::query(
        "CREATE TRIGGER fail_end BEFORE UPDATE OF state ON jobs \
         WHEN NEW.state IN ('done', 'failed') \
         BEGIN SELECT RAISE(ABORT, 'disk I/O error (injected)'); END",
    )
    .execute(&mut c)
    .await
    .unwrap();
    let ids = submit_ids(&srv, 1, "square").await;
    let fake = srv.fake.clone();
    let id = ids[0].clone();
    eventually(20, "the job run again after its end was lost", || {
        fake.calls_of(&id) >= 2
    })
    .await;
    sqlx::query("DROP TRIGGER fail_end")
        .execute(&mut c)
        .await
        .unwrap();
    let v = srv.wait_final(&ids[0]).await;
    assert_eq!(v["state"], "done", "{v}");
    assert!(v["attempts"].as_i64().unwrap() >= 2, "{v}");
    srv.stop().await;
}
