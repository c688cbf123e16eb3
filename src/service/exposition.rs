//! What `/metrics` exposes: the catalog of the service's metrics (name, type, HELP
//! text; [`describe`] hands it to the recorder at start, so that each has its `# HELP`
//! line) and the process metrics (`process_*`, read from `/proc/self` on Linux, as
//! Prometheus' own client libraries name them), appended to the recorder's text.

use std::fmt::Write as _;

/// A metric's Prometheus type.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Kind {
    Counter,
    Gauge,
    Histogram,
}

/// Every metric the service records: name, type, HELP text. Gauges read from the
/// shared database say so ("cluster-wide": every node reports the same value).
pub const CATALOG: &[(&str, Kind, &str)] = &[
    (
        "gail_http_requests_total",
        Kind::Counter,
        "HTTP requests answered by this node, by method, route and status.",
    ),
    (
        "gail_http_request_seconds",
        Kind::Histogram,
        "Time to answer an HTTP request on this node, by route (seconds).",
    ),
    (
        "gail_submissions_total",
        Kind::Counter,
        "Localization jobs admitted to the queue by this node.",
    ),
    (
        "gail_submissions_refused_total",
        Kind::Counter,
        "Submissions this node refused for the queue's bounds, by why (too-many-jobs, queue-full).",
    ),
    (
        "gail_jobs_total",
        Kind::Counter,
        "Jobs this node's workers finished, by outcome and the stage a rejection was at.",
    ),
    (
        "gail_job_seconds",
        Kind::Histogram,
        "Time this node's workers took to run a job (seconds).",
    ),
    (
        "gail_stage_seconds",
        Kind::Histogram,
        "Time of each pipeline stage of the jobs this node ran, by stage (seconds).",
    ),
    (
        "gail_job_end_write_failures_total",
        Kind::Counter,
        "Attempts of this node to write a job's end that failed (retried until the lease runs out).",
    ),
    (
        "gail_auto_promotions_total",
        Kind::Counter,
        "Automatic promotions (jobs.auto_promote) tried by this node, by outcome.",
    ),
    (
        "gail_webhooks_total",
        Kind::Counter,
        "Webhook delivery attempts made by this node, by outcome (delivered, failed, retry).",
    ),
    (
        "gail_queue_jobs",
        Kind::Gauge,
        "Jobs in the job store by state (queued, running, done, failed, cancelled); cluster-wide: \
         read from the shared database when /metrics is asked, every node reports the same.",
    ),
    (
        "gail_queue_depth",
        Kind::Gauge,
        "Jobs queued and not yet running; cluster-wide: read from the shared database when \
         /metrics is asked, every node reports the same.",
    ),
    (
        "gail_worker_jobs",
        Kind::Gauge,
        "Jobs this node's workers are running now (holding their claims); at most jobs.workers.",
    ),
    (
        "gail_locations_loaded",
        Kind::Gauge,
        "Locations loaded on this node.",
    ),
];

/// Give the installed recorder every metric's HELP text (once, at start).
pub fn describe() {
    for &(name, kind, help) in CATALOG {
        match kind {
            Kind::Counter => metrics::describe_counter!(name, help),
            Kind::Gauge => metrics::describe_gauge!(name, help),
            Kind::Histogram => metrics::describe_histogram!(name, help),
        }
    }
}

/// The process metrics in the Prometheus text format (empty where `/proc` is not there).
pub fn process_metrics() -> String {
    let mut out = String::new();
    let Some(p) = read_process() else {
        return out;
    };
    let mut metric = |name: &str, kind: &str, help: &str, value: f64| {
        let _ = writeln!(out, "# HELP {name} {help}\n# TYPE {name} {kind}\n{name} {value}");
    };
    if let Some(v) = p.resident_bytes {
        metric(
            "process_resident_memory_bytes",
            "gauge",
            "Resident memory size in bytes.",
            v as f64,
        );
    }
    if let Some(v) = p.cpu_seconds {
        metric(
            "process_cpu_seconds_total",
            "counter",
            "Total user and system CPU time spent in seconds.",
            v,
        );
    }
    if let Some(v) = p.open_fds {
        metric(
            "process_open_fds",
            "gauge",
            "Number of open file descriptors.",
            v as f64,
        );
    }
    if let Some(v) = p.start_time_seconds {
        metric(
            "process_start_time_seconds",
            "gauge",
            "Start time of the process since the Unix epoch in seconds.",
            v,
        );
    }
    out
}

/// What `/proc` says of this process (each part where it could be read).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ProcessStats {
    pub resident_bytes: Option<u64>,
    pub cpu_seconds: Option<f64>,
    pub open_fds: Option<u64>,
    pub start_time_seconds: Option<f64>,
}

/// `/proc`'s clock ticks per second (USER_HZ: 100 on every Linux architecture).
const TICKS_PER_SECOND: f64 = 100.0;

fn read_process() -> Option<ProcessStats> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let boot = std::fs::read_to_string("/proc/stat")
        .ok()
        .and_then(|s| boot_time(&s));
    let fds = std::fs::read_dir("/proc/self/fd").ok().map(|d| d.count() as u64);
    let mut p = parse_process(&stat, &status, boot);
    // The directory's own descriptor, open while it is read, is not one of the process's.
    p.open_fds = fds.map(|n| n.saturating_sub(1));
    Some(p)
}

/// `/proc/self/stat` and `/proc/self/status` (and the boot time from `/proc/stat`) → stats.
pub fn parse_process(stat: &str, status: &str, boot_time: Option<u64>) -> ProcessStats {
    // The command name (field 2) may hold spaces and parentheses: fields after its last ')'.
    let fields: Vec<&str> = stat
        .rfind(')')
        .map(|i| stat[i + 1..].split_whitespace().collect())
        .unwrap_or_default();
    // After the name, field 3 (state) is index 0: utime 14, stime 15, starttime 22.
    let field = |n: usize| fields.get(n - 3).and_then(|v| v.parse::<u64>().ok());
    let cpu_seconds = match (field(14), field(15)) {
        (Some(u), Some(s)) => Some((u + s) as f64 / TICKS_PER_SECOND),
        _ => None,
    };
    let start_time_seconds = match (field(22), boot_time) {
        (Some(t), Some(b)) => Some(b as f64 + t as f64 / TICKS_PER_SECOND),
        _ => None,
    };
    let resident_bytes = status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().strip_suffix("kB"))
        .and_then(|v| v.trim().parse::<u64>().ok())
        .map(|kb| kb * 1024);
    ProcessStats {
        resident_bytes,
        cpu_seconds,
        open_fds: None,
        start_time_seconds,
    }
}

/// `btime` of `/proc/stat`: the boot time, seconds since the Unix epoch.
pub fn boot_time(proc_stat: &str) -> Option<u64> {
    proc_stat
        .lines()
        .find_map(|l| l.strip_prefix("btime "))
        .and_then(|v| v.trim().parse().ok())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn proc_files_parse() {
        let stat = "4242 (gail (x) y) S 1 4242 4242 0 -1 4194560 1000 0 0 0 250 50 0 0 20 0 9 0 \
                    123400 1000000 2000 18446744073709551615";
        let status = "Name:\tgail\nVmPeak:\t  9000 kB\nVmRSS:\t    2048 kB\nThreads:\t9\n";
        let p = parse_process(stat, status, Some(1_700_000_000));
        assert_eq!(p.resident_bytes, Some(2048 * 1024));
        assert_eq!(p.cpu_seconds, Some(3.0));
        assert_eq!(p.start_time_seconds, Some(1_700_000_000.0 + 1234.0));
        assert_eq!(
            boot_time("cpu 1 2 3\nbtime 1700000000\nprocesses 5\n"),
            Some(1_700_000_000)
        );
        assert_eq!(parse_process("garbage", "", None), ProcessStats::default());
    }

    #[test]
    fn this_process_is_measured() {
        if !std::path::Path::new("/proc/self/stat").exists() {
            return;
        }
        let text = process_metrics();
        for name in [
            "process_resident_memory_bytes",
            "process_cpu_seconds_total",
            "process_open_fds",
            "process_start_time_seconds",
        ] {
            assert!(text.contains(&format!("# HELP {name} ")), "{text}");
            assert!(text.contains(&format!("\n{name} ")), "{text}");
        }
        let p = read_process().unwrap();
        assert!(p.resident_bytes.unwrap() > 0 && p.open_fds.unwrap() >= 3, "{p:?}");
    }

    /// Every metric the source records (through the `metrics` crate's `counter`, `gauge`
    /// and `histogram` macros, each with a literal name)
    /// is in the catalog with that type, so none goes out without its HELP line; and
    /// the catalog names nothing the source no longer records.
    #[test]
    fn the_catalog_lists_exactly_what_the_source_records() {
        fn rust_files(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
            for e in std::fs::read_dir(dir).unwrap() {
                let p = e.unwrap().path();
                if p.is_dir() {
                    rust_files(&p, out);
                } else if p.extension().is_some_and(|x| x == "rs") {
                    out.push(p);
                }
            }
        }
        let mut files = Vec::new();
        rust_files(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src"),
            &mut files,
        );
        let mut recorded = std::collections::BTreeSet::new();
        for f in files {
            let text = std::fs::read_to_string(&f).unwrap();
            for (macro_name, kind) in [
                ("counter", Kind::Counter),
                ("gauge", Kind::Gauge),
                ("histogram", Kind::Histogram),
            ] {
                let call = format!("metrics::{macro_name}!(");
                for (at, _) in text.match_indices(&call) {
                    let rest = text[at + call.len()..].trim_start();
                    let name = rest
                        .strip_prefix('"')
                        .and_then(|r| r.split('"').next())
                        .unwrap_or_else(|| panic!("{}: {call} without a literal name", f.display()));
                    recorded.insert((name.to_string(), kind));
                }
            }
        }
        assert!(recorded.len() >= 10, "{recorded:?}");
        for (name, kind) in &recorded {
            assert!(
                CATALOG.iter().any(|&(n, k, _)| n == name && k == *kind),
                "{name} ({kind:?}) is recorded but not in CATALOG"
            );
        }
        for &(name, kind, _) in CATALOG {
            assert!(
                recorded.contains(&(name.to_string(), kind)),
                "CATALOG lists {name} ({kind:?}), which nothing records"
            );
        }
    }

    /// Under Prometheus' naming guide no gauge's name is a counter's without its `_total`
    /// (or any other suffix): `gail_jobs` beside `gail_jobs_total` read as one metric.
    #[test]
    fn no_gauge_shadows_another_metric() {
        for &(g, kind, _) in CATALOG {
            if kind != Kind::Gauge {
                continue;
            }
            for &(other, _, _) in CATALOG {
                assert!(
                    other == g || !other.starts_with(&format!("{g}_")),
                    "the gauge {g} is a prefix of {other}"
                );
            }
        }
        let mut names: Vec<&str> = CATALOG.iter().map(|c| c.0).collect();
        names.sort_unstable();
        assert!(names.windows(2).all(|w| w[0] != w[1]), "a name twice");
        for &(name, kind, _) in CATALOG {
            assert_eq!(name.ends_with("_total"), kind == Kind::Counter, "{name}");
        }
    }
}
