//! Crash of the shipped binary (issue 8): `gail serve` on a generated site is killed
//! with SIGKILL while jobs run, started again on the same data directory, and every
//! accepted job completes; and two `gail serve` nodes on one PostgreSQL database
//! (issue 18), one of them killed while both run jobs. Unlike `jobs::crash_then_restart_completes_every_job`
//! (in-process, a fake localizer), this is the real process, the real pipeline and the
//! real SQLite file, so it covers what only a dead process shows: no destructor, no
//! graceful shutdown, a WAL file left behind.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

/// A `gail serve` child process, killed if the test ends early.
pub(super) struct Serve {
    pub(super) child: Child,
    pub(super) base: String,
}

impl Serve {
    /// Start `gail serve --config FILE --listen 127.0.0.1:0 --location SITE` and wait for
    /// the address it prints ("gail serve: listening on http://ADDR").
    pub(super) fn start(config: &Path, site: &Path) -> Self {
        Self::start_with(config, &[std::ffi::OsStr::new("--location"), site.as_os_str()])
    }

    /// `gail serve --config FILE --listen 127.0.0.1:0 ARGS…`.
    pub(super) fn start_with(config: &Path, args: &[&std::ffi::OsStr]) -> Self {
        let mut child = Command::new(env!("CARGO_BIN_EXE_gail"))
            .arg("serve")
            .arg("--config")
            .arg(config)
            .args(["--listen", "127.0.0.1:0"])
            .args(args)
            .stderr(Stdio::piped())
            .stdout(Stdio::null())
            .spawn()
            .expect("gail serve starts");
        let stderr = child.stderr.take().unwrap();
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stderr).lines().map_while(Result::ok) {
                if let Some(addr) = line.strip_prefix("gail serve: listening on ") {
                    let _ = tx.send(addr.to_string());
                }
                // The rest of the log is read (so the pipe never fills) and dropped.
            }
        });
        let base = rx
            .recv_timeout(Duration::from_secs(300))
            .expect("gail serve printed its address");
        Self { child, base }
    }

    /// Wait until `/readyz` says 200: the location, loaded in the background, is in.
    pub(super) async fn ready(&self, c: &reqwest::Client) -> Value {
        let deadline = Instant::now() + Duration::from_secs(300);
        loop {
            let r = c.get(self.url("/readyz")).send().await.unwrap();
            let status = r.status();
            let v: Value = r.json().await.unwrap();
            if status == 200 {
                return v;
            }
            assert!(Instant::now() < deadline, "gail serve did not get ready: {v}");
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
    }

    pub(super) fn url(&self, path: &str) -> String {
        format!("{}{path}", self.base)
    }

    /// SIGKILL: nothing of the process runs after this.
    pub(super) fn kill(mut self) {
        self.child.kill().unwrap();
        self.child.wait().unwrap();
    }

    /// SIGTERM, and a clean exit.
    pub(super) fn stop(mut self) {
        let pid = self.child.id().to_string();
        assert!(
            Command::new("kill")
                .args(["-TERM", &pid])
                .status()
                .unwrap()
                .success()
        );
        let status = self.child.wait().unwrap();
        assert!(status.success(), "graceful exit: {status}");
    }
}

impl Drop for Serve {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// A small generated site (seconds to make): location `synth-1`.
pub(super) fn synth_site(dir: &Path) -> PathBuf {
    let site = dir.join("site");
    let out = Command::new(env!("CARGO_BIN_EXE_gail"))
        .args(["synth", "--out"])
        .arg(&site)
        .args([
            "--photos",
            "10",
            "--queries",
            "4",
            "--negatives",
            "0",
            "--width",
            "320",
            "--height",
            "240",
            "--triangles",
            "40000",
            "--antialias",
            "none",
            "--no-shadows",
        ])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    site
}

pub(super) async fn job(c: &reqwest::Client, srv: &Serve, id: &str) -> Value {
    let r = c
        .get(srv.url(&format!("/v1/localizations/{id}")))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    r.json().await.unwrap()
}

/// The client of these tests: a minute per request.
pub(super) fn client() -> reqwest::Client {
    reqwest::Client::builder()
        .timeout(Duration::from_secs(60))
        .build()
        .unwrap()
}

/// `DIR/gail.toml` for one node on SQLite in `DIR/data`: `workers` workers, jobs
/// of up to 600 s and 3 attempts, then `extra` (more sections).
pub(super) fn serve_config(dir: &Path, workers: u32, extra: &str) -> PathBuf {
    let config = dir.join("gail.toml");
    std::fs::write(
        &config,
        format!(
            "[server]\ndata_dir = {:?}\n[jobs]\nworkers = {workers}\ntimeout_seconds = 600\nmax_attempts = 3\n{extra}",
            dir.join("data").to_string_lossy()
        ),
    )
    .unwrap();
    config
}

/// `DIR/NODE.toml` for one node of a cluster on the database `url`, its data in
/// `DIR/NODE`: `workers` workers, short leases, polls and heartbeats.
fn cluster_config(dir: &Path, node: &str, url: &str, workers: u32) -> PathBuf {
    let path = dir.join(format!("{node}.toml"));
    std::fs::write(
        &path,
        format!(
            "[server]\ndata_dir = {:?}\n[database]\nurl = {url:?}\n[jobs]\nworkers = {workers}\n\
             timeout_seconds = 600\nmax_attempts = 3\nlease_seconds = 3\npoll_interval_ms = 100\n\
             [cluster]\nheartbeat_ms = 200\nnode_timeout_ms = 1500\n",
            dir.join(node).to_string_lossy(),
        ),
    )
    .unwrap();
    path
}

/// The site's query photos (PNG), in name order.
pub(super) fn query_photos(site: &Path) -> Vec<PathBuf> {
    let mut queries: Vec<PathBuf> = std::fs::read_dir(site.join("queries"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "png"))
        .collect();
    queries.sort();
    queries
}

/// POST a PNG to `/v1/localizations?location=synth-1` and `query` (`&name=value…`):
/// 202, and the job's id.
pub(super) async fn post_photo(c: &reqwest::Client, srv: &Serve, photo: &[u8], query: &str) -> String {
    let r = c
        .post(srv.url(&format!("/v1/localizations?location=synth-1{query}")))
        .header("content-type", "image/png")
        .body(photo.to_vec())
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 202, "{}", r.text().await.unwrap());
    r.json::<Value>().await.unwrap()["id"]
        .as_str()
        .unwrap()
        .to_string()
}

/// Each query photo, `rounds` times over, sent to `nodes` in turn (`client_ref=qI`):
/// the jobs' ids.
async fn post_queries(c: &reqwest::Client, nodes: &[&Serve], site: &Path, rounds: usize) -> Vec<String> {
    let n = rounds * query_photos(site).len();
    post_jobs(c, nodes, site, n).await
}

/// `n` jobs, the query photos in turn, sent to `nodes` in turn (`client_ref=qI`): their ids.
async fn post_jobs(c: &reqwest::Client, nodes: &[&Serve], site: &Path, n: usize) -> Vec<String> {
    let queries = query_photos(site);
    assert!(!queries.is_empty());
    let mut ids = Vec::new();
    for (i, q) in queries.iter().cycle().take(n).enumerate() {
        let photo = std::fs::read(q).unwrap();
        ids.push(post_photo(c, nodes[i % nodes.len()], &photo, &format!("&client_ref=q{i}")).await);
    }
    ids
}

/// How many jobs `srv`'s own workers are running now: its `gail_worker_jobs` gauge.
async fn worker_jobs(c: &reqwest::Client, srv: &Serve) -> usize {
    let text = c
        .get(srv.url("/metrics"))
        .send()
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    let line = text
        .lines()
        .find(|l| l.starts_with("gail_worker_jobs "))
        .unwrap_or_else(|| panic!("no gail_worker_jobs in /metrics:\n{text}"));
    line["gail_worker_jobs ".len()..].trim().parse::<f64>().unwrap() as usize
}

/// Wait (up to `secs`) until `srv`'s own workers run `n` jobs at once. Watching the
/// node's own gauge, not the cluster's running list: on a loaded machine the cluster
/// may never show every worker busy at one instant, and what a kill test needs is
/// that the node about to be killed holds its claims. Should the queue run dry first,
/// another round of the site's queries goes to `nodes` (their ids join `ids`).
async fn wait_busy(
    c: &reqwest::Client,
    srv: &Serve,
    n: usize,
    secs: u64,
    refill: (&[&Serve], &Path),
    ids: &mut Vec<String>,
) {
    let deadline = Instant::now() + Duration::from_secs(secs);
    let mut rounds = 0;
    loop {
        let busy = worker_jobs(c, srv).await;
        if busy >= n {
            return;
        }
        assert!(
            Instant::now() < deadline,
            "the node's workers never ran {n} jobs at once ({busy} now, {rounds} rounds added)"
        );
        let queued: Value = c
            .get(srv.url("/v1/localizations?state=queued&limit=1"))
            .send()
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
        if queued["items"].as_array().is_some_and(Vec::is_empty) && rounds < 8 {
            let (nodes, site) = refill;
            ids.extend(post_queries(c, nodes, site, 1).await);
            rounds += 1;
        }
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sigkill_while_jobs_run_then_restart_completes_every_job() {
    let tmp = tempfile::tempdir().unwrap();
    let site = synth_site(tmp.path());
    let config = serve_config(tmp.path(), 2, "");
    let c = client();

    let first = Serve::start(&config, &site);
    let ready = first.ready(&c).await;
    assert_eq!(ready["pipeline"], true, "this build cannot localize: {ready}");

    // Every query photo, twice over (so some are still queued at the crash).
    let mut ids = post_queries(&c, &[&first], &site, 2).await;

    // Kill it while workers are inside the pipeline: at once when one is seen
    // busy (a look at every job first took long enough, on a fast machine,
    // for the one seen running to finish before the kill).
    wait_busy(&c, &first, 1, 120, (&[&first], &site), &mut ids).await;
    first.kill();

    // Restart on the same data: the jobs left running are queued again, and all end.
    let second = Serve::start(&config, &site);
    second.ready(&c).await;
    // Every one done, none run more than twice (once before the crash, once after).
    let rerun = wait_done(&c, &second, &ids).await;
    for id in &ids {
        let v = job(&c, &second, id).await;
        assert!(
            matches!(v["result"]["status"].as_str(), Some("accepted" | "rejected")),
            "{v}"
        );
    }
    // The kill interrupted the jobs in the workers' hands (the queue was
    // not empty, so they were busy), and those ran again. Not only the ones
    // seen running: one of those may have finished in the instant between
    // the look and the kill, and a worker taken the next.
    assert!(
        rerun >= 1,
        "no job ran again, though a worker was busy just before the kill"
    );
    second.stop();
}

pub(super) async fn wait_done(c: &reqwest::Client, srv: &Serve, ids: &[String]) -> usize {
    let deadline = Instant::now() + Duration::from_secs(900);
    let mut rerun = 0;
    for id in ids {
        let v = loop {
            let v = job(c, srv, id).await;
            if matches!(v["state"].as_str(), Some("done" | "failed" | "cancelled")) {
                break v;
            }
            assert!(Instant::now() < deadline, "job {id} did not end: {v}");
            tokio::time::sleep(Duration::from_millis(200)).await;
        };
        assert_eq!(v["state"], "done", "every job completes: {v}");
        let attempts = v["attempts"].as_u64().unwrap();
        assert!((1..=2).contains(&attempts), "{v}");
        if attempts == 2 {
            rerun += 1;
        }
    }
    rerun
}

/// Two `gail serve` processes on one PostgreSQL database, each with its own data
/// directory: A is given the site, B fetches it from the database (no shared disk). Jobs
/// are sent to both, and A is SIGKILLed while both run them: B runs A's again once their
/// leases expire, and every job ends done.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn two_gail_serve_nodes_share_a_location_through_postgres_and_survive_a_sigkill() {
    if super::support::postgres_url().is_none() {
        eprintln!("GAIL_TEST_POSTGRES_URL not set: cluster test skipped");
        return;
    }
    let db = super::support::shared(super::support::Backend::Postgres).await;
    let tmp = tempfile::tempdir().unwrap();
    let site = synth_site(tmp.path());
    let config = |node: &str| cluster_config(tmp.path(), node, &db.database_url, 1);
    let c = client();
    let a = Serve::start(&config("a"), &site);
    a.ready(&c).await;
    let b = Serve::start_with(&config("b"), &[]);
    b.ready(&c).await;
    let listed: Value = c
        .get(b.url("/v1/locations/synth-1"))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(listed["nodes"].as_array().map(Vec::len), Some(2), "{listed}");
    assert_eq!(listed["ready"], true, "B loaded it: {listed}");
    assert!(
        tmp.path()
            .join("b/cache/locations/synth-1/location.json")
            .is_file()
    );

    let mut ids = post_queries(&c, &[&a, &b], &site, 2).await;
    // A (one worker) is killed holding a claim.
    wait_busy(&c, &a, 1, 120, (&[&a, &b], &site), &mut ids).await;
    a.kill();
    let rerun = wait_done(&c, &b, &ids).await;
    assert!(rerun >= 1, "the job A was running ran again on B");
    b.stop();
}

/// Issue 18: three `gail serve` processes on one PostgreSQL database, each with its own
/// data directory. B (two workers) is SIGKILLed while it holds two claimed jobs, with
/// more queued: A and C (one worker each) run B's jobs again once their leases expire,
/// and every job ends done — none lost, none failed for good, none run more than twice.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn three_gail_serve_nodes_finish_every_job_when_one_is_sigkilled_holding_claims() {
    if super::support::postgres_url().is_none() {
        eprintln!("GAIL_TEST_POSTGRES_URL not set: three-node test skipped");
        return;
    }
    let db = super::support::shared(super::support::Backend::Postgres).await;
    let tmp = tempfile::tempdir().unwrap();
    let site = synth_site(tmp.path());
    let config = |node: &str, workers: u32| cluster_config(tmp.path(), node, &db.database_url, workers);
    let c = client();
    let a = Serve::start(&config("a", 1), &site);
    a.ready(&c).await;
    let b = Serve::start_with(&config("b", 2), &[]);
    let cc = Serve::start_with(&config("c", 1), &[]);
    b.ready(&c).await;
    cc.ready(&c).await;
    let listed: Value = c
        .get(cc.url("/v1/locations/synth-1"))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(listed["nodes"].as_array().map(Vec::len), Some(3), "{listed}");

    // Issue 18's 15 jobs across the nodes.
    let mut ids = post_jobs(&c, &[&a, &b, &cc], &site, 15).await;
    // B (two workers) is killed holding two claims.
    wait_busy(&c, &b, 2, 180, (&[&a, &b, &cc], &site), &mut ids).await;
    b.kill();
    let rerun_a = wait_done(&c, &a, &ids).await;
    // Both of B's claims, as a rule; one at least (one of them may have ended in the
    // instant before the kill, its worker not yet holding the next).
    assert!(rerun_a >= 1, "the jobs B held ran again (reruns: {rerun_a})");
    // C sees the same: every job done.
    assert_eq!(wait_done(&c, &cc, &ids).await, rerun_a);
    a.stop();
    cc.stop();
}
