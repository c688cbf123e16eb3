//! Load driver of `bench/cluster`: 1, 2 and 3 nodes of the real service (`Application`:
//! axum, queue, claims, heartbeats, catalog) on one fresh PostgreSQL database each run,
//! each node with its own data directory and the `Fixed` stand-in pipeline (a fixed
//! cost that sleeps, so that this machine's two cores do not cap the result). Clients
//! submit to the nodes in turn; every accepted job must end `done`. Prints one JSON
//! object per run.
//!
//!   bench_cluster POSTGRES_URL OUT [WORK_MS] [JOBS_PER_NODE]

use std::sync::Arc;
use std::sync::atomic::AtomicUsize;
use std::time::{Duration, Instant};

use gail::service::Application;
use gail::service::config::Settings;
use serde_json::{Value, json};

#[path = "support/fixed.rs"]
mod fixed;
use fixed::Fixed;

fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    sorted[((sorted.len() - 1) as f64 * q).round() as usize]
}

fn photo(seed: u32) -> Vec<u8> {
    let img = image::RgbImage::from_fn(320, 240, |x, y| {
        image::Rgb([
            ((x * 3 + y * 5 + seed * 7) % 251) as u8,
            (x / 5) as u8,
            (y / 4) as u8 ^ seed as u8,
        ])
    });
    let mut out = Vec::new();
    image::DynamicImage::ImageRgb8(img)
        .write_to(&mut std::io::Cursor::new(&mut out), image::ImageFormat::Jpeg)
        .unwrap();
    out
}

async fn fresh_database(url: &str) -> String {
    use sqlx::Connection;
    let (base, _) = url.rsplit_once('/').expect("a postgres URL with a database");
    let name = format!("gail_bench_{:08x}", rand::random::<u32>());
    let mut c = sqlx::PgConnection::connect(&format!("{base}/postgres"))
        .await
        .expect("PostgreSQL");
    sqlx::query(sqlx::AssertSqlSafe(format!("CREATE DATABASE \"{name}\"")))
        .execute(&mut c)
        .await
        .unwrap();
    format!("{base}/{name}")
}

async fn drop_database(url: &str) {
    use sqlx::Connection;
    let (base, name) = url.rsplit_once('/').unwrap();
    if let Ok(mut c) = sqlx::PgConnection::connect(&format!("{base}/postgres")).await {
        let sql = format!("DROP DATABASE IF EXISTS \"{name}\" WITH (FORCE)");
        let _ = sqlx::query(sqlx::AssertSqlSafe(sql)).execute(&mut c).await;
    }
}

async fn node(dir: &std::path::Path, db: &str, work: Duration) -> (String, tokio::sync::oneshot::Sender<()>) {
    let toml = format!(
        "[server]\nlisten = \"127.0.0.1:0\"\ndata_dir = {:?}\nshutdown_grace_seconds = 1\n[log]\nfilter = \"warn\"\n\
         [database]\nurl = {db:?}\n[jobs]\nworkers = 2\nmax_queued = 100000\nmax_queued_per_client = 100000\n\
         poll_interval_ms = 50\n[cluster]\nheartbeat_ms = 500\n",
        dir.to_string_lossy()
    );
    let settings = Settings::from_toml(&toml).expect("bench settings");
    let app = Application::build(
        settings,
        Arc::new(Fixed {
            work,
            calls: AtomicUsize::new(0),
        }),
    )
    .await
    .expect("a node starts");
    let state = app.state().clone();
    let addr = app.local_addr();
    let (tx, rx) = tokio::sync::oneshot::channel::<()>();
    tokio::spawn(app.run(async move {
        let _ = rx.await;
    }));
    state.cluster.wait_initial_load().await;
    (format!("http://{addr}"), tx)
}

async fn run(url: &str, out: &std::path::Path, nodes: usize, work: Duration, per_node: usize) -> Value {
    let db = fresh_database(url).await;
    let mut bases = Vec::new();
    let mut stops = Vec::new();
    for i in 0..nodes {
        let (b, s) = node(&out.join(format!("n{nodes}-{i}")), &db, work).await;
        bases.push(b);
        stops.push(s);
    }
    // Every node knows the others hold "bench" before the clock starts.
    tokio::time::sleep(Duration::from_millis(1200)).await;
    let jobs = per_node * nodes;
    let photos: Arc<Vec<Vec<u8>>> = Arc::new((0..32).map(photo).collect());
    let clients = 8;
    let t = Instant::now();
    let mut set = tokio::task::JoinSet::new();
    for k in 0..clients {
        let (bases, photos) = (bases.clone(), photos.clone());
        set.spawn(async move {
            let c = reqwest::Client::new();
            let mut sent = Vec::new();
            let mut i = k;
            while i < jobs {
                let base = &bases[i % bases.len()];
                let t = Instant::now();
                let r = c
                    .post(format!("{base}/v1/localizations?location=bench"))
                    .header("content-type", "image/jpeg")
                    .body(photos[i % photos.len()].clone())
                    .send()
                    .await
                    .expect("a node answers");
                let status = r.status().as_u16();
                let v: Value = r.json().await.unwrap_or(Value::Null);
                sent.push((
                    status,
                    t.elapsed().as_secs_f64() * 1e3,
                    v["id"].as_str().map(str::to_string),
                ));
                i += clients;
            }
            sent
        });
    }
    let sent: Vec<(u16, f64, Option<String>)> = set.join_all().await.into_iter().flatten().collect();
    let submit_secs = t.elapsed().as_secs_f64();
    let ids: Vec<String> = sent.iter().filter_map(|s| s.2.clone()).collect();
    let c = reqwest::Client::new();
    let (mut done, mut failed) = (0usize, 0usize);
    let mut open: Vec<&String> = ids.iter().collect();
    let limit = Instant::now() + Duration::from_secs(600);
    while !open.is_empty() && Instant::now() < limit {
        let mut still = Vec::new();
        for id in open {
            let v: Value = c
                .get(format!("{}/v1/localizations/{id}", bases[0]))
                .send()
                .await
                .unwrap()
                .json()
                .await
                .unwrap();
            match v["state"].as_str() {
                Some("done") => done += 1,
                Some("failed" | "cancelled") => failed += 1,
                _ => still.push(id),
            }
        }
        open = still;
        if !open.is_empty() {
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    }
    let secs = t.elapsed().as_secs_f64();
    let mut ms: Vec<f64> = sent.iter().map(|s| s.1).collect();
    ms.sort_by(|a, b| a.total_cmp(b));
    for s in stops {
        let _ = s.send(());
    }
    tokio::time::sleep(Duration::from_millis(1500)).await;
    drop_database(&db).await;
    json!({ "run": "cluster", "nodes": nodes, "workers_per_node": 2, "work_ms": work.as_millis() as u64,
            "jobs": jobs, "accepted": ids.len(), "done": done, "failed": failed, "lost": ids.len() - done,
            "submit_seconds": submit_secs, "seconds": secs, "jobs_per_s": done as f64 / secs,
            "submit_p50_ms": quantile(&ms, 0.5), "submit_p99_ms": quantile(&ms, 0.99),
            "submit_max_ms": ms.last().copied().unwrap_or(f64::NAN) })
}

#[tokio::main(flavor = "multi_thread")]
async fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 3 {
        eprintln!("usage: bench_cluster POSTGRES_URL OUT [WORK_MS] [JOBS_PER_NODE]");
        std::process::exit(2);
    }
    let out = std::path::PathBuf::from(&args[2]).join(format!("run-{}", std::process::id()));
    let work = Duration::from_millis(args.get(3).map_or(250, |s| s.parse().expect("WORK_MS")));
    let per_node = args.get(4).map_or(60, |s| s.parse().expect("JOBS_PER_NODE"));
    for nodes in 1..=3 {
        let v = run(&args[1], &out, nodes, work, per_node).await;
        println!("{v}");
    }
    let _ = std::fs::remove_dir_all(&out);
}
