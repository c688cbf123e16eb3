//! The front door (issue 22): what an operator meets first. The shipped `gail`
//! binary's errors (one line, causes joined, no backtrace), options refused
//! at start naming their flag and field, `--help` examples, shell completions,
//! `gail healthcheck`'s exit codes, `gail serve --listen` with a host name,
//! logs without colours off a terminal and pure JSON lines in JSON mode
//! (probes' access lines at debug), and `/metrics` (HELP lines, the queue
//! gauge's name, process metrics).

use std::collections::{BTreeMap, BTreeSet};
use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Output, Stdio};
use std::sync::mpsc::Receiver;
use std::time::Duration;

use serde_json::Value;

use crate::service::support::{Backend, Opts, TestServer};

fn gail(args: &[&str]) -> Output {
    gail_with(args, &[])
}

fn gail_with(args: &[&str], env: &[(&str, &str)]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gail"))
        .args(args)
        .env("RUST_BACKTRACE", "1")
        .env_remove("RUST_LOG")
        .envs(env.iter().copied())
        .output()
        .expect("gail runs")
}

fn stderr_of(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// An error is one line, `error: outer: cause: cause`, each cause once, with no
/// backtrace even under RUST_BACKTRACE=1, and the exit code is 1.
#[test]
fn cli_errors_are_one_line_chains_without_backtraces() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("none.toml");
    let out = gail(&["serve", "--config", missing.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1), "{out:?}");
    assert_eq!(
        stderr_of(&out),
        format!(
            "error: gail serve: configuration: {}: no such file\n",
            missing.display()
        )
    );

    // An I/O error under two messages (a file where the data directory should be).
    let file = dir.path().join("a-file");
    std::fs::write(&file, "x").unwrap();
    let out = gail(&[
        "serve",
        "--listen",
        "127.0.0.1:0",
        "--data-dir",
        file.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1), "{out:?}");
    let err = stderr_of(&out);
    let last = err.lines().last().unwrap_or_default();
    assert!(
        last.starts_with(&format!("error: gail serve: {}: ", file.display())),
        "{err}"
    );
    assert_eq!(last.matches("os error").count(), 1, "the cause once: {err}");
    for bad in ["Caused by", "backtrace", "Backtrace", " at src/", "\n   0: "] {
        assert!(!err.contains(bad), "{bad:?} in {err}");
    }
}

/// A flag that sets a pipeline option out of its bounds is refused at start,
/// before any location is opened, in one line naming the flag and the
/// option's full path (`PipelineOptions::check`).
#[test]
fn a_bad_option_is_refused_at_start_naming_flag_and_field() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("no-location");
    let out = gail(&[
        "eval",
        "--location",
        missing.to_str().unwrap(),
        "--borrow-lens-min-gain",
        "1.5",
    ]);
    assert_eq!(out.status.code(), Some(1), "{out:?}");
    assert_eq!(
        stderr_of(&out),
        "error: --borrow-lens-min-gain: `borrow_reconstruction_lens.min_reconstruction_gain` \
         must be finite and at most 1, is 1.5\n"
    );
}

/// In JSON log mode a fatal error of `gail serve` is one more JSON line, and nothing
/// else is written.
#[test]
fn serve_errors_in_json_mode_are_json_lines() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("a-file");
    std::fs::write(&file, "x").unwrap();
    let out = gail_with(
        &[
            "serve",
            "--listen",
            "127.0.0.1:0",
            "--data-dir",
            file.to_str().unwrap(),
        ],
        &[("GAIL__LOG__FORMAT", "json")],
    );
    assert_eq!(out.status.code(), Some(1), "{out:?}");
    let err = stderr_of(&out);
    let lines: Vec<Value> = err
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("not JSON ({e}): {l:?}")))
        .collect();
    let last = lines.last().expect("the error is logged");
    assert_eq!(last["level"], "ERROR", "{err}");
    let message = last["error"].as_str().unwrap_or_default();
    assert!(
        message.starts_with(&format!("gail serve: {}: ", file.display())),
        "{err}"
    );
}

#[test]
fn help_has_examples_and_defaults() {
    let out = gail(&["serve", "--help"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("Examples:") && text.contains("--listen localhost:9000"),
        "{text}"
    );
    let out = gail(&["healthcheck", "--help"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("Examples:") && text.contains("[default: 3]"),
        "{text}"
    );
    let out = gail(&["--help"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("Examples:") && text.contains("completions"),
        "{text}"
    );
    let out = gail(&["synth", "--help"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("[default: 32]"), "{text}");
}

#[test]
fn completions_for_bash_and_zsh() {
    let out = gail(&["completions", "bash"]);
    assert!(out.status.success(), "{out:?}");
    let script = String::from_utf8_lossy(&out.stdout);
    assert!(script.len() > 1000, "{script}");
    assert!(
        script.contains("_gail()") && script.contains("complete "),
        "{script}"
    );
    assert!(
        script.contains("healthcheck") && script.contains("--listen"),
        "{script}"
    );
    let out = gail(&["completions", "zsh"]);
    assert!(out.status.success() && String::from_utf8_lossy(&out.stdout).contains("#compdef gail"));
    assert_eq!(
        gail(&["completions", "tcsh"]).status.code(),
        Some(2),
        "unknown shell"
    );
}

async fn healthcheck(args: &[&str]) -> Output {
    let args: Vec<String> = args.iter().map(|s| s.to_string()).collect();
    tokio::task::spawn_blocking(move || {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        gail(&args)
    })
    .await
    .unwrap()
}

/// Exit 0 against a healthy server (alive, and ready with `--ready`), 1 with the reason
/// against a port nobody listens on.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn healthcheck_exit_codes() {
    let srv = TestServer::start(Opts::new(Backend::Sqlite)).await;
    let out = healthcheck(&["healthcheck", &srv.base]).await;
    assert_eq!(out.status.code(), Some(0), "{out:?}");
    assert!(
        String::from_utf8_lossy(&out.stdout).contains("/healthz: 200 OK"),
        "{out:?}"
    );
    let out = healthcheck(&["healthcheck", "--ready", &srv.addr.to_string()]).await;
    assert_eq!(out.status.code(), Some(0), "{out:?}");
    srv.stop().await;

    let closed = {
        let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        l.local_addr().unwrap()
    };
    let started = std::time::Instant::now();
    let out = healthcheck(&["healthcheck", "--timeout", "2", &format!("http://{closed}")]).await;
    assert_eq!(out.status.code(), Some(1), "{out:?}");
    let err = stderr_of(&out);
    assert!(
        err.starts_with(&format!("error: healthcheck http://{closed}/healthz: ")),
        "{err}"
    );
    assert!(err.to_lowercase().contains("connect"), "the reason: {err}");
    assert!(started.elapsed() < Duration::from_secs(20));
}

/// `gail serve` as shipped, stderr piped (not a terminal); its stderr lines as they come.
struct Served {
    child: Child,
    base: String,
    lines: Receiver<String>,
    _dir: tempfile::TempDir,
}

impl Served {
    fn start(listen: &str, env: &[(&str, &str)], json: bool) -> Self {
        let dir = tempfile::tempdir().unwrap();
        let mut child = Command::new(env!("CARGO_BIN_EXE_gail"))
            .args(["serve", "--listen", listen, "--data-dir"])
            .arg(dir.path().join("data"))
            .env("GAIL__JOBS__WORKERS", "1")
            .env_remove("RUST_LOG")
            .envs(env.iter().copied())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let stderr = child.stderr.take().unwrap();
        let (tx, lines) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stderr).lines().map_while(Result::ok) {
                let _ = tx.send(line);
            }
        });
        let mut seen = Vec::new();
        let base = loop {
            let line = lines
                .recv_timeout(Duration::from_secs(120))
                .unwrap_or_else(|_| panic!("gail serve did not say where it listens: {seen:?}"));
            let url = if json {
                serde_json::from_str::<Value>(&line)
                    .ok()
                    .and_then(|v| v["url"].as_str().map(String::from))
            } else {
                line.strip_prefix("gail serve: listening on ").map(String::from)
            };
            seen.push(line);
            if let Some(u) = url {
                break u;
            }
        };
        Self {
            child,
            base,
            lines,
            _dir: dir,
        }
    }

    /// SIGTERM, wait for the exit, and every stderr line it wrote.
    fn stop(mut self) -> Vec<String> {
        let pid = self.child.id().to_string();
        assert!(
            Command::new("kill")
                .args(["-TERM", &pid])
                .status()
                .unwrap()
                .success()
        );
        let status = self.child.wait().unwrap();
        assert!(status.success(), "{status}");
        let mut all = Vec::new();
        while let Ok(l) = self.lines.recv_timeout(Duration::from_secs(10)) {
            all.push(l);
        }
        all
    }
}

/// `--listen localhost:0`: the host name is resolved (to a loopback address) and the
/// server answers there; its text log carries no colour codes off a terminal; the
/// healthcheck finds it alive but not ready (no location), exit 1 with the status.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn serve_listens_on_a_host_name() {
    let srv = Served::start("localhost:0", &[], false);
    let url: reqwest::Url = srv.base.parse().unwrap();
    let ip: std::net::IpAddr = url.host_str().unwrap().trim_matches(['[', ']']).parse().unwrap();
    assert!(ip.is_loopback() && url.port().unwrap() != 0, "{}", srv.base);
    let c = reqwest::Client::new();
    let r = c.get(format!("{}/healthz", srv.base)).send().await.unwrap();
    assert_eq!(r.status(), 200);
    let out = healthcheck(&["healthcheck", &srv.base]).await;
    assert_eq!(out.status.code(), Some(0), "{out:?}");
    let out = healthcheck(&["healthcheck", "--ready", &srv.base]).await;
    assert_eq!(out.status.code(), Some(1), "{out:?}");
    assert!(stderr_of(&out).contains("503 Service Unavailable"), "{out:?}");
    // No target: server.listen of the configuration (here from a GAIL__ variable).
    let addr = format!("{}:{}", url.host_str().unwrap(), url.port().unwrap());
    let out = tokio::task::spawn_blocking(move || {
        gail_with(&["healthcheck"], &[("GAIL__SERVER__LISTEN", addr.as_str())])
    })
    .await
    .unwrap();
    assert_eq!(out.status.code(), Some(0), "{out:?}");
    let lines = srv.stop();
    assert!(!lines.is_empty());
    for l in &lines {
        assert!(!l.contains('\u{1b}'), "an ANSI escape off a terminal: {l:?}");
    }
}

/// In JSON mode stderr holds JSON lines only, from start to stop; the probes'
/// access lines are at debug (not shown at the default filter), others' at info.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn json_logs_are_json_lines_and_probes_stay_quiet() {
    let srv = Served::start(
        "127.0.0.1:0",
        &[("GAIL__LOG__FORMAT", "json"), ("GAIL__LOG__FILTER", "info")],
        true,
    );
    let c = reqwest::Client::new();
    for path in ["/healthz", "/readyz", "/healthz", "/v1/locations"] {
        c.get(format!("{}{path}", srv.base)).send().await.unwrap();
    }
    let lines = srv.stop();
    let mut requests = Vec::new();
    for l in &lines {
        let v: Value = serde_json::from_str(l).unwrap_or_else(|e| panic!("not JSON ({e}): {l:?}"));
        assert!(!l.contains('\u{1b}'), "{l:?}");
        if v["message"] == "request" {
            requests.push(l.clone());
        }
    }
    assert!(
        requests.iter().any(|l| l.contains("/v1/locations")),
        "other requests are logged at info: {lines:#?}"
    );
    assert!(
        !requests
            .iter()
            .any(|l| l.contains("/healthz") || l.contains("/readyz")),
        "probes at debug only: {requests:#?}"
    );
}

/// `/metrics`: every metric has HELP text, the jobs-by-state gauge is
/// `gail_queue_jobs` (no gauge named as a counter's prefix), the process metrics.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn metrics_are_described_and_named_apart() {
    let srv = TestServer::start(Opts::new(Backend::Sqlite)).await;
    // One request of each kind first, so the HTTP metrics exist too.
    srv.client.get(srv.url("/healthz")).send().await.unwrap();
    let text = srv
        .client
        .get(srv.url("/metrics"))
        .send()
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    srv.stop().await;
    let mut types = BTreeMap::new();
    let mut helps = BTreeSet::new();
    for line in text.lines() {
        let mut words = line.split_whitespace();
        match (words.next(), words.next(), words.next(), words.next()) {
            (Some("#"), Some("TYPE"), Some(name), Some(kind)) => {
                types.insert(name.to_string(), kind.to_string());
            }
            (Some("#"), Some("HELP"), Some(name), Some(_)) => {
                helps.insert(name.to_string());
            }
            _ => {}
        }
    }
    for name in types.keys() {
        assert!(helps.contains(name), "no HELP for {name}:\n{text}");
    }
    for (name, kind) in [
        ("gail_queue_jobs", "gauge"),
        ("gail_queue_depth", "gauge"),
        ("gail_locations_loaded", "gauge"),
        ("gail_http_requests_total", "counter"),
        ("process_resident_memory_bytes", "gauge"),
        ("process_cpu_seconds_total", "counter"),
        ("process_open_fds", "gauge"),
        ("process_start_time_seconds", "gauge"),
    ] {
        assert_eq!(types.get(name).map(String::as_str), Some(kind), "{name}:\n{text}");
    }
    assert!(text.contains("gail_queue_jobs{state=\"queued\"} "), "{text}");
    assert!(!types.contains_key("gail_jobs"), "{text}");
    assert!(
        text.contains("# HELP gail_queue_jobs ") && text.contains("cluster-wide"),
        "{text}"
    );
    for (g, kind) in &types {
        if kind != "gauge" {
            continue;
        }
        for other in types.keys() {
            assert!(
                other == g || !other.starts_with(&format!("{g}_")),
                "the gauge {g} is a prefix of {other}"
            );
        }
    }
}
