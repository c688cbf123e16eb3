//! Load driver of `bench/service`. Prints one JSON object per line on stdout.
//!
//! - `inproc OUT` — the service's own machinery, measured in this process: the real
//!   `Application` (axum, SQLite in a fresh folder under OUT, worker pool) with a
//!   `Fixed` localizer that answers a constant rejection after a set time (the
//!   shipped binary has no such fake; this isolates the API, queue and database from
//!   the pipeline). Three runs: submit latency under concurrent clients; jobs/s end to
//!   end with a zero-cost pipeline; a burst past the queue bound (refusals must carry
//!   Retry-After, every accepted job must end).
//! - `drive BASE PHOTO LOCATION` — a running `gail serve`: GET latencies, and
//!   submissions of PHOTO (a file, or every PNG/JPEG of a folder); when the
//!   server can localize (`/readyz` says `pipeline: true`), each photo twice
//!   at once, then each job's completed latency and result, the wall time of
//!   them all and the deepest queue seen.
//! - `rss PID` — the peak resident memory (VmHWM) of a process.

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use gail::service::Application;
use gail::service::config::Settings;
use serde_json::{Value, json};

#[path = "support/fixed.rs"]
mod fixed;
use fixed::Fixed;

/// A photo-sized JPEG (about 1 MP of smooth content, ~100-200 KB).
fn photo(seed: u32) -> Vec<u8> {
    let img = image::RgbImage::from_fn(1280, 960, |x, y| {
        let v = ((x * 3 + y * 5 + seed * 7) % 251) as u8;
        image::Rgb([v, (x / 5) as u8, (y / 4) as u8 ^ seed as u8])
    });
    let mut out = Vec::new();
    image::DynamicImage::ImageRgb8(img)
        .write_to(&mut std::io::Cursor::new(&mut out), image::ImageFormat::Jpeg)
        .unwrap();
    out
}

fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let i = ((sorted.len() - 1) as f64 * q).round() as usize;
    sorted[i]
}

fn summary(mut ms: Vec<f64>) -> Value {
    ms.sort_by(|a, b| a.total_cmp(b));
    json!({ "n": ms.len(), "p50_ms": quantile(&ms, 0.5), "p99_ms": quantile(&ms, 0.99),
            "max_ms": ms.last().copied().unwrap_or(f64::NAN) })
}

/// One submission: status, latency (ms), Retry-After present, job id.
struct Sent {
    status: u16,
    ms: f64,
    retry_after: bool,
    id: Option<String>,
}

async fn submit(c: &reqwest::Client, url: &str, body: Vec<u8>) -> Sent {
    let t = Instant::now();
    let r = c
        .post(url)
        .header("content-type", "image/jpeg")
        .body(body)
        .send()
        .await
        .expect("the server answers");
    let status = r.status().as_u16();
    let retry_after = r.headers().contains_key("retry-after");
    let v: Value = r.json().await.unwrap_or(Value::Null);
    Sent {
        status,
        ms: t.elapsed().as_secs_f64() * 1e3,
        retry_after,
        id: v["id"].as_str().map(str::to_string),
    }
}

/// `clients` concurrent loops, `per_client` submissions each, photos from `photos`.
async fn load(
    base: &str,
    query: &str,
    clients: usize,
    per_client: usize,
    photos: Arc<Vec<Vec<u8>>>,
) -> (Vec<Sent>, f64) {
    let url = format!("{base}/v1/localizations?{query}");
    let t = Instant::now();
    let mut set = tokio::task::JoinSet::new();
    for k in 0..clients {
        let (url, photos) = (url.clone(), photos.clone());
        set.spawn(async move {
            let c = reqwest::Client::new();
            let mut out = Vec::new();
            for i in 0..per_client {
                let p = photos[(k * per_client + i) % photos.len()].clone();
                out.push(submit(&c, &url, p).await);
            }
            out
        });
    }
    let all: Vec<Sent> = set.join_all().await.into_iter().flatten().collect();
    (all, t.elapsed().as_secs_f64())
}

/// Poll until every job is final; returns (done, other-final, still-open).
async fn wait_all(base: &str, ids: &[String], limit: Duration) -> (usize, usize, usize) {
    let c = reqwest::Client::new();
    let until = Instant::now() + limit;
    let (mut done, mut other) = (0, 0);
    let mut open: Vec<&String> = ids.iter().collect();
    while !open.is_empty() && Instant::now() < until {
        let mut still = Vec::new();
        for id in open {
            let v: Value = c
                .get(format!("{base}/v1/localizations/{id}"))
                .send()
                .await
                .unwrap()
                .json()
                .await
                .unwrap();
            match v["state"].as_str() {
                Some("done") => done += 1,
                Some("failed" | "cancelled") => other += 1,
                _ => still.push(id),
            }
        }
        open = still;
        if !open.is_empty() {
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
    }
    (done, other, open.len())
}

async fn start(
    dir: &std::path::Path,
    toml: &str,
    work: Duration,
) -> (String, tokio::sync::oneshot::Sender<()>) {
    let base = format!(
        "[server]\nlisten = \"127.0.0.1:0\"\ndata_dir = {:?}\nshutdown_grace_seconds = 1\n[log]\nfilter = \"warn\"\n",
        dir.to_string_lossy()
    );
    let settings = Settings::from_toml(&format!("{base}{toml}")).expect("bench settings");
    let app = Application::build(
        settings,
        Arc::new(Fixed {
            work,
            calls: AtomicUsize::new(0),
        }),
    )
    .await
    .expect("the server starts");
    let addr = app.local_addr();
    let (tx, rx) = tokio::sync::oneshot::channel::<()>();
    tokio::spawn(app.run(async move {
        let _ = rx.await;
    }));
    (format!("http://{addr}"), tx)
}

async fn inproc(out: &std::path::Path) {
    let photos = Arc::new((0..32).map(photo).collect::<Vec<_>>());
    let bytes = photos.iter().map(Vec::len).sum::<usize>() / photos.len();

    // 1. Submit latency: 16 clients × 25 photos, queue unbounded enough, zero-cost jobs.
    let dir = out.join(format!("inproc-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (base, stop) = start(
        &dir.join("a"),
        "[jobs]\nworkers = 2\nmax_queued = 100000\nmax_queued_per_client = 100000\n",
        Duration::ZERO,
    )
    .await;
    let (sent, secs) = load(&base, "location=bench", 16, 25, photos.clone()).await;
    let ids: Vec<String> = sent.iter().filter_map(|s| s.id.clone()).collect();
    let accepted = sent.iter().filter(|s| s.status == 202).count();
    let t = Instant::now();
    let (done, other, open) = wait_all(&base, &ids, Duration::from_secs(300)).await;
    let drain = t.elapsed().as_secs_f64();
    println!(
        "{}",
        json!({ "run": "submit", "clients": 16, "requests": sent.len(), "photo_bytes": bytes,
                "accepted": accepted, "seconds": secs, "submits_per_s": sent.len() as f64 / secs,
                "latency": summary(sent.iter().map(|s| s.ms).collect()),
                "jobs_done": done, "jobs_failed": other, "jobs_open": open,
                "jobs_per_s_end_to_end": done as f64 / (secs + drain) })
    );
    let _ = stop.send(());

    // 2. The bound: 2 workers each holding a job 200 ms, max_queued 20, 64 simultaneous
    //    submissions (32 clients × 2), the queue's depth sampled meanwhile; then
    //    everything accepted must end.
    let (base, stop) = start(
        &dir.join("d"),
        "[jobs]\nworkers = 2\nmax_queued = 20\nmax_queued_per_client = 100000\nretry_after_seconds = 1\n",
        Duration::from_millis(200),
    )
    .await;
    let sampling = Arc::new(std::sync::atomic::AtomicBool::new(true));
    let sampler = {
        let (base, sampling) = (base.clone(), sampling.clone());
        tokio::spawn(async move {
            let c = reqwest::Client::new();
            let mut deepest = 0usize;
            while sampling.load(Ordering::Relaxed) {
                let v: Value = c
                    .get(format!("{base}/v1/localizations?state=queued&limit=200"))
                    .send()
                    .await
                    .unwrap()
                    .json()
                    .await
                    .unwrap();
                deepest = deepest.max(v["items"].as_array().map_or(0, Vec::len));
                tokio::time::sleep(Duration::from_millis(5)).await;
            }
            deepest
        })
    };
    let (sent, _) = load(&base, "location=bench", 32, 2, photos.clone()).await;
    sampling.store(false, Ordering::Relaxed);
    let deepest = sampler.await.unwrap();
    let ids: Vec<String> = sent.iter().filter_map(|s| s.id.clone()).collect();
    let refused: Vec<&Sent> = sent.iter().filter(|s| s.status != 202).collect();
    let refused_ok = refused
        .iter()
        .filter(|s| matches!(s.status, 429 | 503) && s.retry_after)
        .count();
    let (done, other, open) = wait_all(&base, &ids, Duration::from_secs(300)).await;
    println!(
        "{}",
        json!({ "run": "bound", "max_queued": 20, "workers": 2, "sent": sent.len(),
                "accepted": ids.len(), "refused": refused.len(), "refused_with_retry_after": refused_ok,
                "deepest_queue_seen": deepest, "overshoot": deepest.saturating_sub(20),
                "done": done, "failed": other, "lost": open + other })
    );
    let _ = stop.send(());
    tokio::time::sleep(Duration::from_millis(300)).await;
    let _ = std::fs::remove_dir_all(&dir);
}

/// The photos to submit: `path` itself, or every PNG/JPEG in the folder `path`, by name.
fn photos_at(path: &str) -> Vec<std::path::PathBuf> {
    let p = std::path::Path::new(path);
    if !p.is_dir() {
        return vec![p.to_path_buf()];
    }
    let mut v: Vec<_> = std::fs::read_dir(p)
        .expect("the query folder")
        .flatten()
        .map(|e| e.path())
        .filter(|f| {
            f.extension()
                .and_then(|x| x.to_str())
                .is_some_and(|x| matches!(x, "png" | "jpg" | "jpeg"))
        })
        .collect();
    v.sort();
    v
}

async fn drive(base: &str, photo_path: &str, location: &str) {
    let c = reqwest::Client::new();
    let ready: Value = c
        .get(format!("{base}/readyz"))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let mut gets = Vec::new();
    for _ in 0..200 {
        let t = Instant::now();
        let r = c.get(format!("{base}/v1/locations")).send().await.unwrap();
        assert_eq!(r.status(), 200);
        let _ = r.bytes().await;
        gets.push(t.elapsed().as_secs_f64() * 1e3);
    }
    let locations: Value = c
        .get(format!("{base}/v1/locations"))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let photos = photos_at(photo_path);
    assert!(!photos.is_empty(), "no photo at {photo_path}");
    let bodies: Vec<(Vec<u8>, &str)> = photos
        .iter()
        .map(|p| {
            let png = p.extension().is_some_and(|x| x == "png");
            (
                std::fs::read(p).expect("a query photo"),
                if png { "image/png" } else { "image/jpeg" },
            )
        })
        .collect();
    // With the pipeline: every photo twice, all at once, so jobs queue behind
    // the workers; without it, 100 submissions (refused or stored) for latency.
    let pipeline = ready["pipeline"] == true;
    let n = if pipeline { 2 * bodies.len() } else { 100 };
    let mut submits = Vec::new();
    let mut statuses = std::collections::BTreeMap::<u16, usize>::new();
    let mut ids = Vec::new();
    let start = Instant::now();
    for i in 0..n {
        let (body, ctype) = &bodies[i % bodies.len()];
        let t = Instant::now();
        let r = c
            .post(format!("{base}/v1/localizations?location={location}"))
            .header("content-type", *ctype)
            .body(body.clone())
            .send()
            .await
            .unwrap();
        submits.push(t.elapsed().as_secs_f64() * 1e3);
        *statuses.entry(r.status().as_u16()).or_default() += 1;
        let v: Value = r.json().await.unwrap_or(Value::Null);
        if let Some(id) = v["id"].as_str() {
            ids.push((id.to_string(), Instant::now(), i % bodies.len()));
        }
    }
    // Completed-job latency (from its submission), and the queue meanwhile.
    let count = |v: &Value| v["items"].as_array().map_or(0, Vec::len);
    let mut deepest_queue = 0;
    let mut most_running = 0;
    let mut completed: Vec<Option<Value>> = vec![None; ids.len()];
    while completed.iter().any(Option::is_none) {
        for state in ["queued", "running"] {
            let v: Value = c
                .get(format!("{base}/v1/localizations?state={state}&limit=100"))
                .send()
                .await
                .unwrap()
                .json()
                .await
                .unwrap_or(Value::Null);
            if state == "queued" {
                deepest_queue = deepest_queue.max(count(&v));
            } else {
                most_running = most_running.max(count(&v));
            }
        }
        for (k, (id, since, photo)) in ids.iter().enumerate() {
            if completed[k].is_some() {
                continue;
            }
            let v: Value = c
                .get(format!("{base}/v1/localizations/{id}"))
                .send()
                .await
                .unwrap()
                .json()
                .await
                .unwrap();
            if matches!(v["state"].as_str(), Some("done" | "failed" | "cancelled")) {
                completed[k] = Some(json!({ "state": v["state"], "status": v["result"]["status"],
                    "stage": v["result"]["stage"], "photo": photos[*photo].file_name().map(|f| f.to_string_lossy().into_owned()),
                    "pipeline_ms": v["result"]["timings_ms"]["total"],
                    "seconds": since.elapsed().as_secs_f64() }));
            } else if since.elapsed() > Duration::from_secs(600) {
                completed[k] = Some(json!({ "state": "timeout" }));
            }
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    let wall = start.elapsed().as_secs_f64();
    println!(
        "{}",
        json!({ "run": "drive", "ready": ready, "locations": locations["items"],
                "get_locations": summary(gets), "submit": summary(submits),
                "submit_statuses": statuses, "completed": completed,
                "jobs_wall_seconds": wall, "deepest_queue_seen": deepest_queue,
                "most_running_seen": most_running })
    );
}

fn rss(pid: &str) {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).expect("the process is alive");
    let kb = |key: &str| {
        status
            .lines()
            .find_map(|l| l.strip_prefix(key))
            .and_then(|v| v.split_whitespace().next())
            .and_then(|v| v.parse::<u64>().ok())
            .unwrap_or(0)
    };
    println!(
        "{}",
        json!({ "run": "rss", "pid": pid, "vm_hwm_mb": kb("VmHWM:") as f64 / 1024.0,
                "vm_rss_mb": kb("VmRSS:") as f64 / 1024.0 })
    );
}

#[tokio::main(flavor = "multi_thread")]
async fn main() {
    let args: Vec<String> = std::env::args().collect();
    match args.get(1).map(String::as_str) {
        Some("inproc") => {
            inproc(std::path::Path::new(
                args.get(2).map_or("bench/out/service", |s| s),
            ))
            .await
        }
        Some("drive") if args.len() == 5 => drive(&args[2], &args[3], &args[4]).await,
        Some("rss") if args.len() == 3 => rss(&args[2]),
        _ => {
            eprintln!("usage: bench_service inproc OUT | drive BASE PHOTO LOCATION | rss PID");
            std::process::exit(2);
        }
    }
}
