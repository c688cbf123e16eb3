//! A cluster (issue 18): two or three in-process nodes on one PostgreSQL database, each
//! with its own data directory (nothing on disk shared), and the one-node rules on
//! SQLite. A node takes only jobs for the locations it holds loaded; a submission is
//! admitted only when a live node holds its location; a location registered on one node
//! is fetched from the database by the others, promoted and removed everywhere; a node
//! killed mid-jobs loses none of them.

use std::future::Future;
use std::path::Path;
use std::time::{Duration, Instant};

use serde_json::Value;

use super::support::{Backend, Fake, Opts, TestServer, assert_problem, postgres_url};

/// Short heartbeats and leases, so that a dead node is noticed in seconds.
const FAST: &str = "[cluster]\nheartbeat_ms = 200\nnode_timeout_ms = 1500\npoll_interval_ms = 1000\n\
                    [jobs]\nlease_seconds = 3\n";

/// Poll `f` until it gives a value, or panic after `secs`.
async fn until<T, F, Fut>(secs: u64, what: &str, mut f: F) -> T
where
    F: FnMut() -> Fut,
    Fut: Future<Output = Option<T>>,
{
    let deadline = Instant::now() + Duration::from_secs(secs);
    loop {
        if let Some(v) = f().await {
            return v;
        }
        assert!(Instant::now() < deadline, "timed out waiting for {what}");
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

fn skip_without_postgres() -> bool {
    if postgres_url().is_none() {
        eprintln!("GAIL_TEST_POSTGRES_URL not set: cluster test skipped");
        return true;
    }
    false
}

/// A location folder as the fake localizer takes it (it reads only the folder's name),
/// with files for the other nodes to fetch.
fn write_site(root: &Path, name: &str) -> std::path::PathBuf {
    let dir = root.join("sites").join(name);
    std::fs::create_dir_all(dir.join("images")).unwrap();
    std::fs::write(dir.join("location.json"), format!("{{\"name\": {name:?}}}")).unwrap();
    std::fs::write(dir.join("mesh.ply"), vec![7u8; 5 << 20]).unwrap(); // more than a chunk
    std::fs::write(dir.join("images/0001.jpg"), super::support::jpeg(3)).unwrap();
    dir
}

async fn register(srv: &TestServer, rel: &str) -> Value {
    let r = srv
        .client
        .post(srv.url("/v1/locations"))
        .json(&serde_json::json!({ "path": rel }))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 201);
    r.json().await.unwrap()
}

/// `GET /v1/locations/NAME` on `srv`: the catalog's version and the holders' versions.
async fn holders(srv: &TestServer, name: &str) -> Option<(Option<String>, Vec<(String, Option<String>)>)> {
    let (s, v) = srv.get_json(&format!("/v1/locations/{name}")).await;
    if s != 200 {
        return None;
    }
    let nodes = v["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| {
            (
                n["node"].as_str().unwrap().to_string(),
                n["version"].as_str().map(str::to_string),
            )
        })
        .collect();
    Some((v["version"].as_str().map(str::to_string), nodes))
}

/// Whether all `n` nodes hold `name` at the catalog's version, as `srv` sees it.
async fn held_everywhere(srv: &TestServer, name: &str, n: usize) -> Option<String> {
    let (version, nodes) = holders(srv, name).await?;
    let version = version?;
    (nodes.len() == n && nodes.iter().all(|(_, v)| v.as_deref() == Some(&version))).then_some(version)
}

async fn submit_id(srv: &TestServer, seed: u8, location: &str) -> String {
    let r = srv.submit(seed, &[("location", location)]).await;
    assert_eq!(r.status(), 202, "{}", r.text().await.unwrap());
    r.json::<Value>().await.unwrap()["id"]
        .as_str()
        .unwrap()
        .to_string()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_location_registered_on_one_node_is_fetched_promoted_and_removed_by_the_others() {
    if skip_without_postgres() {
        return;
    }
    let a = TestServer::start(Opts::new(Backend::Postgres).toml(FAST)).await;
    let b = TestServer::start(Opts::new(Backend::Postgres).toml(FAST).share(&a.shared.sibling())).await;
    let c = TestServer::start(Opts::new(Backend::Postgres).toml(FAST).share(&a.shared.sibling())).await;
    assert_ne!(a.shared.data_dir, b.shared.data_dir);

    let site = write_site(&a.shared.data_dir.join("locations"), "harbour");
    let info = register(&a, "sites/harbour").await;
    assert_eq!(info["name"], "harbour");
    let started = Instant::now();
    let (rb, rc, ra) = (&b, &c, &a);
    let v1 = until(60, "harbour held by all three nodes", || async move {
        held_everywhere(rb, "harbour", 3).await
    })
    .await;
    eprintln!(
        "harbour on all three nodes {} ms after its registration",
        started.elapsed().as_millis()
    );
    // B and C rebuilt the folder from the database, into their own data directories.
    for node in [&b, &c] {
        let copy = node.shared.data_dir.join("cache/locations/harbour");
        for f in ["location.json", "mesh.ply", "images/0001.jpg"] {
            assert_eq!(
                std::fs::read(copy.join(f)).unwrap(),
                std::fs::read(site.join(f)).unwrap(),
                "{f}"
            );
        }
        assert_eq!(node.fake.loads.lock().unwrap()["harbour"].0, copy);
    }
    // Every node lists the cluster's locations with their holders, the same way.
    let (_, on_a) = a.get_json("/v1/locations/harbour").await;
    let (_, on_c) = c.get_json("/v1/locations/harbour").await;
    assert_eq!(on_a["nodes"].as_array().unwrap().len(), 3, "{on_a}");
    assert_eq!(on_a["version"], on_c["version"]);

    // A job submitted to C runs (on any node: all hold it), its photo read from the
    // database wherever it runs.
    let id = submit_id(&c, 1, "harbour").await;
    let job = c.wait_final(&id).await;
    assert_eq!(job["state"], "done", "{job}");

    // Promoting on C changes C's copy of the folder: a new version, which A and B load.
    let r = c
        .client
        .post(c.url(&format!("/v1/localizations/{id}/promote")))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    let promoted: Value = r.json().await.unwrap();
    let v2 = promoted["items"][0]["version"].as_str().unwrap().to_string();
    assert_ne!(v2, v1, "{promoted}");
    let v2r = v2.as_str();
    until(60, "the promoted version on every node", || async move {
        (held_everywhere(ra, "harbour", 3).await.as_deref() == Some(v2r)).then_some(())
    })
    .await;
    assert!(
        b.shared
            .data_dir
            .join("cache/locations/harbour/promoted-1.txt")
            .is_file()
    );
    assert!(
        a.shared
            .data_dir
            .join("cache/locations/harbour/promoted-1.txt")
            .is_file()
    );
    // A's next job runs on the new version: A loaded it again.
    assert_eq!(a.fake.loads.lock().unwrap()["harbour"].1, 2);

    // Removing on A unloads it everywhere, and submissions are refused.
    let r = a
        .client
        .delete(a.url("/v1/locations/harbour"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 204);
    until(60, "harbour unloaded on B and C", || async move {
        let gone = |f: &Fake| !f.names().iter().any(|n| n == "harbour");
        (gone(&rb.fake) && gone(&rc.fake)).then_some(())
    })
    .await;
    until(30, "harbour out of B's listing", || async move {
        holders(rb, "harbour").await.is_none().then_some(())
    })
    .await;
    assert_problem(
        b.submit(2, &[("location", "harbour")]).await,
        422,
        "unknown-location",
    )
    .await;
    c.stop().await;
    b.stop().await;
    a.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_node_with_a_partial_serve_never_takes_another_locations_job() {
    if skip_without_postgres() {
        return;
    }
    let a = TestServer::start(
        Opts::new(Backend::Postgres)
            .toml(FAST)
            .toml("[locations]\nserve = [\"square\"]"),
    )
    .await;
    let b = TestServer::start(
        Opts::new(Backend::Postgres)
            .toml(FAST)
            .toml("[locations]\nserve = [\"rej*\"]")
            .share(&a.shared.sibling()),
    )
    .await;
    let mut square = Vec::new();
    let mut rejecting = Vec::new();
    for i in 0..12u8 {
        // Each node is sent jobs for both locations.
        let node = if i % 2 == 0 { &a } else { &b };
        if (i / 2) % 2 == 0 {
            square.push(submit_id(node, i, "square").await);
        } else {
            rejecting.push(submit_id(node, i, "rejecting").await);
        }
    }
    for id in square.iter().chain(&rejecting) {
        let v = a.wait_final(id).await;
        assert_eq!(v["state"], "done", "{v}");
    }
    for id in &square {
        assert_eq!(
            (a.fake.calls_of(id), b.fake.calls_of(id)),
            (1, 0),
            "square job {id}"
        );
    }
    for id in &rejecting {
        assert_eq!(
            (a.fake.calls_of(id), b.fake.calls_of(id)),
            (0, 1),
            "rejecting job {id}"
        );
    }
    // "slow" is served by neither: refused at submission, on both.
    for node in [&a, &b] {
        let p = assert_problem(
            node.submit(40, &[("location", "slow")]).await,
            503,
            "location-unavailable",
        )
        .await;
        assert!(p["detail"].as_str().unwrap().contains("slow"), "{p}");
    }
    b.stop().await;
    a.stop().await;
}

/// One node (SQLite or PostgreSQL): a location it does not serve is refused at
/// submission, an unknown one is 422 as ever, the one it serves runs.
async fn one_node_refuses_what_it_does_not_serve(backend: Backend) {
    let srv = TestServer::start(Opts::new(backend).toml("[locations]\nserve = [\"square\"]")).await;
    let r = srv.submit(1, &[("location", "slow")]).await;
    assert_eq!(r.headers()["retry-after"], "5");
    assert_problem(r, 503, "location-unavailable").await;
    assert_problem(
        srv.submit(2, &[("location", "atlantis")]).await,
        422,
        "unknown-location",
    )
    .await;
    let id = submit_id(&srv, 3, "square").await;
    assert_eq!(srv.wait_final(&id).await["state"], "done");
    // A job naming no location runs too (square is there to search).
    let r = srv.submit(4, &[]).await;
    assert_eq!(r.status(), 202);
    let id = r.json::<Value>().await.unwrap()["id"]
        .as_str()
        .unwrap()
        .to_string();
    assert_eq!(srv.wait_final(&id).await["state"], "done");
    assert_eq!(srv.fake.calls_of(&id), 1);
    srv.stop().await;

    // Serving nothing: even a job naming no location is refused.
    let srv = TestServer::start(Opts::new(backend).toml("[locations]\nserve = []")).await;
    assert_problem(srv.submit(5, &[]).await, 503, "no-location-loaded").await;
    srv.stop().await;
}

crate::both_backends! {
    one_node_refuses_unserved_locations => one_node_refuses_what_it_does_not_serve;
}

/// A node's heartbeat task and its sync both write what it holds (`cluster::report`);
/// at once, on PostgreSQL, one transaction's delete missed the rows the other had just
/// inserted, and its inserts then broke `node_locations`' key ("duplicate key value",
/// seen on a 4M-triangle location whose publishing took minutes). Many at once: none fails.
async fn concurrent_reports_do_not_collide(backend: Backend) {
    let srv = TestServer::start(Opts::new(backend)).await;
    let state = srv.state.clone();
    let failures = srv
        .on_server(async move {
            let reports: Vec<_> = (0..24)
                .map(|_| {
                    let st = state.clone();
                    tokio::spawn(async move { gail::service::cluster::report(&st).await })
                })
                .collect();
            let mut failures = Vec::new();
            for r in reports {
                if let Err(e) = r.await.expect("a report ends") {
                    failures.push(e.to_string());
                }
            }
            failures
        })
        .await;
    assert!(
        failures.is_empty(),
        "{} of 24 failed: {:?}",
        failures.len(),
        failures.first()
    );
    // And what it holds is listed once each.
    let (_, holders) = holders(&srv, "square").await.expect("square is held");
    assert_eq!(holders.len(), 1, "{holders:?}");
    srv.stop().await;
}

crate::both_backends! {
    concurrent_reports_of_a_node_do_not_collide => concurrent_reports_do_not_collide;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_location_whose_only_node_died_is_refused_at_submission() {
    if skip_without_postgres() {
        return;
    }
    let a = TestServer::start(Opts::new(Backend::Postgres).toml(FAST)).await;
    let b = TestServer::start(
        Opts::new(Backend::Postgres)
            .toml(FAST)
            .toml("[locations]\nserve = [\"square\"]")
            .share(&a.shared.sibling()),
    )
    .await;
    write_site(&a.shared.data_dir.join("locations"), "lighthouse");
    register(&a, "sites/lighthouse").await;
    // B does not serve it, but A holds it: B admits the job, and A runs it.
    let rb = &b;
    until(30, "B sees A holding lighthouse", || async move {
        holders(rb, "lighthouse")
            .await
            .is_some_and(|(_, n)| n.len() == 1)
            .then_some(())
    })
    .await;
    let id = submit_id(&b, 1, "lighthouse").await;
    assert_eq!(b.wait_final(&id).await["state"], "done");
    assert_eq!((a.fake.calls_of(&id), b.fake.calls_of(&id)), (1, 0));
    // A dies; once its heartbeat is stale, B refuses jobs for lighthouse.
    a.crash();
    until(30, "A's heartbeat stale", || async move {
        holders(rb, "lighthouse")
            .await
            .is_some_and(|(_, n)| n.is_empty())
            .then_some(())
    })
    .await;
    assert_problem(
        b.submit(3, &[("location", "lighthouse")]).await,
        503,
        "location-unavailable",
    )
    .await;
    b.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_node_killed_mid_jobs_loses_none() {
    if skip_without_postgres() {
        return;
    }
    // Every node's workers hold their jobs at the gate, so B surely has two when it dies.
    let nodes: Vec<std::sync::Arc<Fake>> = (0..3).map(|_| Fake::new()).collect();
    for f in &nodes {
        f.gate.close();
    }
    let a = TestServer::start_with(Opts::new(Backend::Postgres).toml(FAST), nodes[0].clone()).await;
    let b = TestServer::start_with(
        Opts::new(Backend::Postgres).toml(FAST).share(&a.shared.sibling()),
        nodes[1].clone(),
    )
    .await;
    let c = TestServer::start_with(
        Opts::new(Backend::Postgres).toml(FAST).share(&a.shared.sibling()),
        nodes[2].clone(),
    )
    .await;
    let mut ids = Vec::new();
    for i in 0..15u8 {
        let node = [&a, &b, &c][i as usize % 3];
        ids.push(submit_id(node, i, "slow").await);
    }
    let bfake = b.fake.clone();
    super::support::eventually(60, "B running two jobs", || {
        bfake.running.load(std::sync::atomic::Ordering::SeqCst) == 2
    })
    .await;
    let held_by_b: Vec<String> = ids.iter().filter(|id| bfake.calls_of(id) == 1).cloned().collect();
    assert_eq!(held_by_b.len(), 2);
    b.crash(); // its runtime dropped: no shutdown, no lease renewed, no end written
    bfake.gate.open(); // its blocked threads finish into the void
    a.fake.gate.open();
    c.fake.gate.open();
    for id in &ids {
        let v = a.wait_final(id).await;
        assert_eq!(v["state"], "done", "no job failed or lost: {v}");
        let runs = a.fake.calls_of(id) + c.fake.calls_of(id);
        if held_by_b.contains(id) {
            assert_eq!(
                (v["attempts"].as_u64(), runs),
                (Some(2), 1),
                "re-run once after the kill: {v}"
            );
        } else {
            assert_eq!((v["attempts"].as_u64(), runs), (Some(1), 1), "run once: {v}");
        }
    }
    c.stop().await;
    a.stop().await;
}

/// `/healthz` answers at once; `/readyz` is 503 naming what is loading until it is loaded.
async fn ready_means_loaded(backend: Backend) {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("gatedload-x");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("location.json"), b"{}").unwrap();
    let fake = Fake::new();
    fake.load_gate.close();
    let srv = TestServer::start_with(
        Opts::new(backend)
            .toml(&format!("[locations]\npaths = [{:?}]", dir.to_string_lossy()))
            .no_wait(),
        fake.clone(),
    )
    .await;
    assert_eq!(srv.get_json("/healthz").await.0, 200);
    let (s, v) = srv.get_json("/readyz").await;
    assert_eq!(
        (s, &v["ready"], &v["loaded"]),
        (503, &Value::Bool(false), &Value::Bool(false)),
        "{v}"
    );
    assert_eq!(v["loading"], serde_json::json!([dir.to_string_lossy()]), "{v}");
    // Not loaded yet: no job for it is admitted.
    assert_problem(
        srv.submit(1, &[("location", "gatedload-x")]).await,
        422,
        "unknown-location",
    )
    .await;
    fake.load_gate.open();
    let rs = &srv;
    let last = until(30, "ready", || async move {
        let (s, v) = rs.get_json("/readyz").await;
        (s == 200).then_some(v)
    })
    .await;
    assert_eq!(last["loading"], serde_json::json!([]));
    let id = submit_id(&srv, 2, "gatedload-x").await;
    assert_eq!(srv.wait_final(&id).await["state"], "done");
    srv.stop().await;
}

crate::both_backends! {
    readyz_names_what_is_loading => ready_means_loaded;
}

/// A job whose location is gone when it runs (removed, or being replaced, between the
/// claim and the run) goes back to the queue instead of failing.
async fn a_vanished_location_requeues_the_job(backend: Backend) {
    let srv = TestServer::start(Opts::new(backend)).await;
    std::fs::create_dir_all(srv.shared.data_dir.join("locations/vanishing")).unwrap();
    register(&srv, "vanishing").await;
    let id = submit_id(&srv, 1, "vanishing").await;
    let v = srv.wait_final(&id).await;
    assert_eq!(v["state"], "done", "{v}");
    assert_eq!(
        srv.fake.calls_of(&id),
        2,
        "run again after the first run found no location"
    );
    assert_eq!(v["attempts"], 1, "the first run did not count: {v}");
    srv.stop().await;
}

crate::both_backends! {
    vanished_location_requeues => a_vanished_location_requeues_the_job;
}

/// A catalog entry whose files are not all in the database yet (a fetch that fails) is
/// named by /readyz and fetched again at the next sync, once they are; the node rebuilds
/// the folder from the blobs alone (it never saw it).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_failed_fetch_is_retried_until_the_files_are_there() {
    use sqlx::Connection;
    if skip_without_postgres() {
        return;
    }
    let a = TestServer::start(
        Opts::new(Backend::Postgres)
            .toml("[cluster]\nheartbeat_ms = 200\nnode_timeout_ms = 1500\npoll_interval_ms = 200"),
    )
    .await;
    let body = b"{\"name\": \"reef\"}";
    let sha = gail::service::photo::sha256_hex(body);
    let manifest = format!(
        "{{\"files\":[{{\"path\":\"location.json\",\"sha256\":\"{sha}\",\"size\":{}}}]}}",
        body.len()
    );
    let mut db = sqlx::PgConnection::connect(&a.shared.database_url).await.unwrap();
    sqlx::query(
        "INSERT INTO locations (name, dir, registered_at, version, manifest) VALUES ('reef', '/elsewhere', 0, 'v-reef', $1)",
    )
    .bind(&manifest)
    .execute(&mut db)
    .await
    .unwrap();
    let ra = &a;
    let why = until(30, "the failed fetch named by /readyz", || async move {
        let (_, v) = ra.get_json("/readyz").await;
        v["failed"]["reef"].as_str().map(str::to_string)
    })
    .await;
    assert!(why.contains("not stored"), "{why}");
    assert!(!a.fake.names().iter().any(|n| n == "reef"));
    sqlx::query("INSERT INTO blob_chunks (sha256, seq, data) VALUES ($1, 0, $2)")
        .bind(&sha)
        .bind(&body[..])
        .execute(&mut db)
        .await
        .unwrap();
    sqlx::query("INSERT INTO blobs (sha256, size, chunks, created_at) VALUES ($1, $2, 1, 0)")
        .bind(&sha)
        .bind(body.len() as i64)
        .execute(&mut db)
        .await
        .unwrap();
    until(30, "reef fetched and loaded", || async move {
        ra.fake.names().iter().any(|n| n == "reef").then_some(())
    })
    .await;
    let copy = a.shared.data_dir.join("cache/locations/reef/location.json");
    assert_eq!(std::fs::read(copy).unwrap(), body);
    let (_, v) = a.get_json("/readyz").await;
    assert!(v["failed"].get("reef").is_none(), "{v}");
    a.stop().await;
}
