//! `jobs.auto_promote` (issue 21): an accepted job whose quality passes the stricter
//! thresholds is promoted by the worker that finished it, as the promote endpoint
//! does; off, or below a threshold, nothing is promoted; in a cluster, promotions of
//! one location on several nodes at once all reach the catalog (none is lost to
//! another node's version). On the stand-in localizer (`Fake`: its promotion adds a
//! photo to the location's count and a file to its folder); `promote.rs` has the real
//! pipeline's.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use gail::engine::result::Quality;
use serde_json::Value;

use super::support::{Backend, Opts, TestServer, assert_problem, postgres_url};

/// A quality every default threshold lets through.
fn good() -> Quality {
    Quality {
        position_accuracy: 0.05,
        position_accuracy_m: Some(0.05),
        rotation_accuracy_deg: 0.1,
        focal_accuracy_pct: Some(0.5),
        inliers: 800,
        correspondences: 1000,
        inlier_rms_px: 0.8,
        max_e_xor: 0.15,
        max_e_ssd: 0.05,
    }
}

async fn job(srv: &TestServer, id: &str) -> Value {
    let (s, v) = srv.get_json(&format!("/v1/localizations/{id}")).await;
    assert_eq!(s, 200, "{v}");
    v
}

async fn submit(srv: &TestServer, seed: u8, location: &str) -> String {
    let r = srv.submit(seed, &[("location", location)]).await;
    assert_eq!(r.status(), 202, "{}", r.text().await.unwrap());
    r.json::<Value>().await.unwrap()["id"]
        .as_str()
        .unwrap()
        .to_string()
}

/// Poll job `id` until it says promoted, or panic after `secs`.
async fn until_promoted(srv: &TestServer, id: &str, secs: u64) -> Value {
    let deadline = Instant::now() + Duration::from_secs(secs);
    loop {
        let v = job(srv, id).await;
        if v["promoted"] == true {
            return v;
        }
        assert!(Instant::now() < deadline, "job {id} was not promoted: {v}");
        tokio::time::sleep(Duration::from_millis(30)).await;
    }
}

async fn photos_of(srv: &TestServer, name: &str) -> u64 {
    let (s, v) = srv.get_json(&format!("/v1/locations/{name}")).await;
    assert_eq!(s, 200, "{v}");
    v["photos"].as_u64().unwrap()
}

const ON: &str = "[jobs]\nworkers = 1\nauto_promote = true\n";

async fn on_promotes_an_accepted_job_that_passes(backend: Backend) {
    let srv = TestServer::start(Opts::new(backend).toml(ON)).await;
    *srv.fake.quality.lock().unwrap() = Some(good());
    let before = photos_of(&srv, "square").await;

    // A rejected job first (the worker runs them in order): never promoted.
    let rejected = submit(&srv, 1, "rejecting").await;
    let id = submit(&srv, 2, "square").await;
    let v = srv.wait_final(&id).await;
    assert_eq!(v["result"]["status"], "accepted", "{v}");
    let v = until_promoted(&srv, &id, 30).await;
    assert_eq!(v["state"], "done", "{v}");
    assert_eq!(v["result"]["status"], "accepted", "the job keeps its result: {v}");
    assert_eq!(photos_of(&srv, "square").await, before + 1);
    assert_eq!(*srv.fake.promoted.lock().unwrap(), vec!["square".to_string()]);
    let r = job(&srv, &rejected).await;
    assert_eq!(
        (r["result"]["status"].as_str(), &r["promoted"]),
        (Some("rejected"), &Value::Bool(false))
    );

    // The promote endpoint knows: promoted already.
    let r = srv
        .client
        .post(srv.url(&format!("/v1/localizations/{id}/promote")))
        .send()
        .await
        .unwrap();
    assert_problem(r, 409, "already-promoted").await;
    assert_eq!(srv.fake.promoted.lock().unwrap().len(), 1);
    srv.stop().await;
}

async fn off_promotes_nothing(backend: Backend) {
    let srv = TestServer::start(Opts::new(backend).toml("[jobs]\nworkers = 1\n")).await;
    *srv.fake.quality.lock().unwrap() = Some(good());
    let before = photos_of(&srv, "square").await;
    let first = submit(&srv, 3, "square").await;
    let second = submit(&srv, 4, "square").await;
    for id in [&first, &second] {
        let v = srv.wait_final(id).await;
        assert_eq!(v["result"]["status"], "accepted", "{v}");
    }
    // The worker would have promoted the first before it began the second.
    tokio::time::sleep(Duration::from_millis(300)).await;
    for id in [&first, &second] {
        assert_eq!(job(&srv, id).await["promoted"], false);
    }
    assert!(srv.fake.promoted.lock().unwrap().is_empty());
    assert_eq!(photos_of(&srv, "square").await, before);
    srv.stop().await;
}

async fn below_the_thresholds_is_not_promoted(backend: Backend) {
    // A stricter limit than the default, in metres: 0.05 m passes it, 0.5 m does not.
    let srv = TestServer::start(
        Opts::new(backend).toml(&format!("{ON}auto_promote_max_position_accuracy_m = 0.1\n")),
    )
    .await;
    let before = photos_of(&srv, "square").await;
    let few = Quality {
        inliers: 30,
        ..good()
    };
    let blurred = Quality {
        inlier_rms_px: 6.0,
        ..good()
    };
    let loose = Quality {
        rotation_accuracy_deg: 3.0,
        ..good()
    };
    let narrow = Quality {
        max_e_xor: 0.03, // E_XOR 0.02 of 0.03: a margin of a third
        ..good()
    };
    let far = Quality {
        position_accuracy: 0.5,
        position_accuracy_m: Some(0.5),
        ..good()
    };
    let mut refused = Vec::new();
    for (seed, quality) in [
        (10, None),
        (11, Some(few)),
        (12, Some(blurred)),
        (13, Some(loose)),
        (14, Some(narrow)),
        (15, Some(far)),
    ] {
        *srv.fake.quality.lock().unwrap() = quality;
        let id = submit(&srv, seed, "square").await;
        let v = srv.wait_final(&id).await;
        assert_eq!(v["result"]["status"], "accepted", "{v}");
        refused.push(id);
    }
    // Then one that passes: once it is promoted, the worker (one, in order) has
    // decided on every job before it.
    *srv.fake.quality.lock().unwrap() = Some(good());
    let id = submit(&srv, 16, "square").await;
    until_promoted(&srv, &id, 30).await;
    for id in &refused {
        let v = job(&srv, id).await;
        assert_eq!(v["promoted"], false, "{v}");
        assert_eq!(v["result"]["status"], "accepted", "{v}");
    }
    assert_eq!(srv.fake.promoted.lock().unwrap().len(), 1);
    assert_eq!(photos_of(&srv, "square").await, before + 1);
    srv.stop().await;
}

crate::both_backends! {
    auto_promote_on => on_promotes_an_accepted_job_that_passes;
    auto_promote_off => off_promotes_nothing;
    auto_promote_below_thresholds => below_the_thresholds_is_not_promoted;
}

// ---------------------------------------------------------------- a cluster

const FAST: &str = "[cluster]\nheartbeat_ms = 200\nnode_timeout_ms = 1500\npoll_interval_ms = 1000\n\
                    [jobs]\nlease_seconds = 3\nworkers = 1\nauto_promote = true\n";

fn write_site(root: &Path, name: &str) -> PathBuf {
    let dir = root.join("sites").join(name);
    std::fs::create_dir_all(dir.join("images")).unwrap();
    std::fs::write(dir.join("location.json"), format!("{{\"name\": {name:?}}}")).unwrap();
    std::fs::write(dir.join("images/0001.jpg"), super::support::jpeg(3)).unwrap();
    dir
}

/// The catalog's version of `name` when every one of `n` nodes holds it, as `srv` sees it.
async fn held_everywhere(srv: &TestServer, name: &str, n: usize) -> Option<String> {
    let (s, v) = srv.get_json(&format!("/v1/locations/{name}")).await;
    if s != 200 {
        return None;
    }
    let version = v["version"].as_str()?.to_string();
    let nodes = v["nodes"].as_array()?;
    (nodes.len() == n && nodes.iter().all(|h| h["version"] == version.as_str())).then_some(version)
}

async fn until_held_everywhere(srv: &TestServer, name: &str, n: usize, secs: u64) -> String {
    let deadline = Instant::now() + Duration::from_secs(secs);
    loop {
        if let Some(v) = held_everywhere(srv, name, n).await {
            return v;
        }
        assert!(
            Instant::now() < deadline,
            "{name} not held by {n} nodes at one version"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

/// The photo digests in a copy's `promoted-N.txt` files, by N.
fn promoted_files(dir: &Path) -> Vec<String> {
    (1..)
        .map(|n| dir.join(format!("promoted-{n}.txt")))
        .take_while(|p| p.is_file())
        .map(|p| std::fs::read_to_string(p).unwrap())
        .collect()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn auto_promotions_on_two_nodes_at_once_all_reach_the_catalog() {
    if postgres_url().is_none() {
        eprintln!("GAIL_TEST_POSTGRES_URL not set: cluster test skipped");
        return;
    }
    let a = TestServer::start(Opts::new(Backend::Postgres).toml(FAST)).await;
    let b = TestServer::start(Opts::new(Backend::Postgres).toml(FAST).share(&a.shared.sibling())).await;
    for node in [&a, &b] {
        *node.fake.quality.lock().unwrap() = Some(good());
    }
    let site = write_site(&a.shared.data_dir.join("locations"), "quay");
    let r = a
        .client
        .post(a.url("/v1/locations"))
        .json(&serde_json::json!({ "path": "sites/quay" }))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 201, "{}", r.text().await.unwrap());
    until_held_everywhere(&a, "quay", 2, 60).await;

    // Six jobs, submitted to both nodes at once; each node's worker takes what it can.
    let mut ids = Vec::new();
    for seed in 20..26u8 {
        let node = if seed % 2 == 0 { &a } else { &b };
        ids.push(submit(node, seed, "quay").await);
    }
    for id in &ids {
        let v = until_promoted(&a, id, 120).await;
        assert_eq!(v["result"]["status"], "accepted", "{v}");
    }
    let ran_on_b = b.fake.promoted.lock().unwrap().len();
    let ran_on_a = a.fake.promoted.lock().unwrap().len();
    eprintln!("promoted on A: {ran_on_a}, on B: {ran_on_b}");
    assert_eq!(ran_on_a + ran_on_b, ids.len());

    // The last version holds all six photos, on both nodes: no promotion was made on a
    // copy that lacked another node's. (A job says promoted once its photo joined the
    // support set of the node that ran it; that node publishes the new version just
    // after, and the other node fetches it: so this waits for the versions to settle.)
    let mut want: Vec<String> = (20..26u8)
        .map(|s| {
            format!(
                "photo {}",
                gail::service::photo::sha256_hex(&super::support::jpeg(s))
            )
        })
        .collect();
    want.sort();
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        let settled = held_everywhere(&a, "quay", 2).await.is_some();
        // Each node's copy: the folder it loaded last (A's own until it fetches another
        // node's version into its cache).
        let copies = [&a, &b].map(|n| n.fake.loads.lock().unwrap()["quay"].0.clone());
        assert!(copies[0] == site || copies[0].starts_with(&a.shared.data_dir));
        let got: Vec<Vec<String>> = copies
            .iter()
            .map(|c| {
                let mut g = promoted_files(c);
                g.sort();
                g
            })
            .collect();
        if settled && got.iter().all(|g| *g == want) {
            break;
        }
        assert!(
            Instant::now() < deadline,
            "the copies {copies:?} hold {got:?}, not all of {want:?}"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    b.stop().await;
    a.stop().await;
}
