//! Building and running the server: bind, connect and migrate, recover jobs, serve
//! (loading locations in the background) until told to stop, then stop gracefully.

use std::collections::BTreeMap;
use std::future::Future;
use std::net::SocketAddr;
use std::sync::Arc;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use tokio::net::TcpListener;
use tokio::sync::Notify;

use super::auth::Auth;
use super::config::Settings;
use super::db::Db;
use super::error::ServiceError;
use super::localizer::Localizer;
use super::node::Cluster;
use super::photo::PhotoStore;
use super::state::{AppState, Inner, prometheus};
use super::{cluster, jobs, routes, webhook};

pub struct Application {
    listener: TcpListener,
    state: AppState,
}

impl Application {
    /// Bind the listener (port 0 picks a free one), open the data directory and database
    /// (migrating it), re-queue jobs a crashed server left running. Locations are loaded
    /// by [`Application::run`], in the background.
    pub async fn build(settings: Settings, localizer: Arc<dyn Localizer>) -> Result<Self, ServiceError> {
        settings.validate()?;
        let data_dir = settings.server.data_dir.clone();
        std::fs::create_dir_all(&data_dir).map_err(|e| ServiceError::file(&data_dir, e))?;
        let root = settings.locations_root();
        std::fs::create_dir_all(&root).map_err(|e| ServiceError::file(&root, e))?;
        let photos = PhotoStore::open(&data_dir.join("photos"))?;
        // Problem details name files relative to these, never by the server's absolute paths.
        let cwd = std::env::current_dir().ok();
        let parents: Vec<&std::path::Path> = settings
            .locations
            .paths
            .iter()
            .filter_map(|p| p.parent())
            .filter(|p| !p.as_os_str().is_empty())
            .collect();
        super::problem::hide_server_paths(
            [root.as_path(), data_dir.as_path()]
                .into_iter()
                .chain(parents)
                .chain(cwd.as_deref()),
        );
        let db = Db::connect(&settings.database, &data_dir).await?;
        // What a crash left half-written. A SQLite data directory is this server's alone;
        // one shared through PostgreSQL may hold other servers' uploads in progress, so
        // there only what is older than an upload's time limit goes.
        let min_age =
            (!db.is_sqlite()).then(|| Duration::from_secs(settings.locations.upload_timeout_seconds));
        let swept = sweep_leftovers(&data_dir, &root, min_age);
        if swept > 0 {
            tracing::info!(entries = swept, "removed what an earlier run left half-written");
        }
        let listen = settings.server.listen;
        let listener = TcpListener::bind(listen)
            .await
            .map_err(|source| ServiceError::Bind { addr: listen, source })?;
        let http = super::webhook::http_client(&settings.webhooks)
            .map_err(|e| ServiceError::Config(format!("HTTP client: {e}")))?;
        let instance_id = format!("{:016x}", rand::random::<u64>());
        let state = AppState::new(Inner {
            auth: Auth::new(&settings.auth.keys),
            db,
            photos,
            localizer,
            cluster: Cluster::new(instance_id.clone()),
            instance_id,
            work_queued: Notify::new(),
            job_ended: Notify::new(),
            leased_jobs: Mutex::new(Default::default()),
            stopping: AtomicBool::new(false),
            interrupt: Arc::new(AtomicBool::new(false)),
            location_dirs: Mutex::new(BTreeMap::new()),
            location_admin: tokio::sync::Mutex::new(()),
            decode_slot: std::sync::Arc::new(tokio::sync::Semaphore::new(1)),
            http,
            metrics: prometheus(),
            settings,
        });

        // SQLite belongs to one server: whatever is `running` was left by a crash.
        // A shared PostgreSQL queue re-queues only jobs whose lease has expired.
        jobs::recover(&state, state.db.is_sqlite()).await;
        let advertise = &state.settings.cluster.advertise;
        state.cluster.set_addr(if advertise.is_empty() {
            listener
                .local_addr()
                .map(|a| format!("http://{a}"))
                .unwrap_or_default()
        } else {
            advertise.clone()
        });
        // Locations load in the background once the server runs (`cluster::spawn`):
        // /healthz answers at once, /readyz names what is loading.
        Ok(Self { listener, state })
    }

    pub fn local_addr(&self) -> SocketAddr {
        self.listener
            .local_addr()
            .expect("a bound listener has an address")
    }

    pub fn state(&self) -> &AppState {
        &self.state
    }

    /// Serve until `shutdown` completes; then stop taking requests and jobs, give running
    /// jobs `server.shutdown_grace_seconds` to finish, interrupt and re-queue the rest.
    pub async fn run(self, shutdown: impl Future<Output = ()> + Send + 'static) -> Result<(), ServiceError> {
        let Self { listener, state } = self;
        let addr = listener.local_addr().ok();
        if state.settings.anonymous() {
            tracing::warn!("no API keys configured: serving anonymously (loopback only)");
        }
        if !state.localizer.can_localize() {
            tracing::warn!("no localization pipeline in this build: serving locations only");
        }
        let node = cluster::spawn(&state);
        let workers = jobs::spawn_workers(&state);
        let housekeeping = jobs::spawn_housekeeping(&state);
        let dispatcher = webhook::spawn_dispatcher(&state);
        tracing::info!(addr = ?addr, backend = state.db.backend(), workers = workers.len(), "serving");

        let stop = Arc::new(Notify::new());
        let stop_http = stop.clone();
        let app = routes::router(state.clone());
        let limits = super::http::ConnectionLimits {
            header_read_timeout: Duration::from_secs(state.settings.server.header_read_timeout_seconds),
            max_connections: state.settings.server.max_connections,
        };
        let server = tokio::spawn(super::http::serve(listener, app, limits, stop_http));
        shutdown.await;
        tracing::info!("shutting down: no new requests or jobs");
        state.stopping.store(true, Ordering::SeqCst);
        stop.notify_waiters();
        state.work_queued.notify_waiters();

        let grace = Duration::from_secs(state.settings.server.shutdown_grace_seconds);
        let mut pending = workers;
        let deadline = tokio::time::Instant::now() + grace;
        for w in pending.iter_mut() {
            if tokio::time::timeout_at(deadline, &mut *w).await.is_err() {
                break;
            }
        }
        if pending.iter().any(|w| !w.is_finished()) {
            tracing::warn!("grace period over: interrupting running jobs (they go back to the queue)");
            state.interrupt.store(true, Ordering::SeqCst);
            for w in pending {
                let _ = tokio::time::timeout(Duration::from_secs(30), w).await;
            }
        }
        let _ = tokio::time::timeout(Duration::from_secs(5), server).await;
        dispatcher.abort();
        for h in housekeeping.into_iter().chain(node) {
            h.abort();
        }
        cluster::leave(&state).await;
        state.db.close().await;
        tracing::info!("stopped");
        Ok(())
    }
}

/// Completes on SIGINT or SIGTERM.
pub async fn shutdown_signal() {
    let ctrl_c = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    #[cfg(unix)]
    let term = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(_) => std::future::pending::<()>().await,
        }
    };
    #[cfg(not(unix))]
    let term = std::future::pending::<()>();
    tokio::select! {
        _ = ctrl_c => {}
        _ = term => {}
    }
}

/// Remove what a crash leaves behind: upload spools (`DATA_DIR/uploads/`), staged
/// location folders (`ROOT/.NAME.partial-PID`) and photos being written
/// (`DATA_DIR/photos/ab/.SHA.N.tmp`); a location folder set aside while being
/// replaced (`ROOT/.NAME.previous-PID`) is put back when its replacement never
/// arrived, else removed. With `min_age`, only entries unmodified for that long.
/// Returns how many entries were handled.
pub fn sweep_leftovers(
    data_dir: &std::path::Path,
    root: &std::path::Path,
    min_age: Option<Duration>,
) -> usize {
    use std::path::Path;
    let old_enough = |p: &Path| match min_age {
        None => true,
        Some(age) => p
            .symlink_metadata()
            .and_then(|m| m.modified())
            .ok()
            .and_then(|t| t.elapsed().ok())
            .is_some_and(|e| e >= age),
    };
    let remove = |p: &Path| {
        let r = if p.is_dir() {
            std::fs::remove_dir_all(p)
        } else {
            std::fs::remove_file(p)
        };
        match r {
            Ok(()) => 1,
            Err(e) => {
                tracing::warn!(path = %p.display(), error = %e, "could not remove a leftover");
                0
            }
        }
    };
    let entries = |dir: &Path| -> Vec<(String, std::path::PathBuf)> {
        std::fs::read_dir(dir)
            .map(|d| {
                d.flatten()
                    .map(|e| (e.file_name().to_string_lossy().into_owned(), e.path()))
                    .collect()
            })
            .unwrap_or_default()
    };
    let mut n = 0;
    for (name, path) in entries(&data_dir.join("uploads")) {
        if name.starts_with("location-") && name.ends_with(".tar") && old_enough(&path) {
            n += remove(&path);
        }
    }
    for (name, path) in entries(root) {
        let Some(rest) = name.strip_prefix('.') else {
            continue;
        };
        if !old_enough(&path) {
            continue;
        }
        if rest
            .rsplit_once(".partial-")
            .is_some_and(|(_, pid)| pid.parse::<u32>().is_ok())
        {
            n += remove(&path);
        } else if let Some((location, pid)) = rest.rsplit_once(".previous-")
            && pid.parse::<u32>().is_ok()
            && !location.is_empty()
        {
            let target = root.join(location);
            if target.symlink_metadata().is_ok() {
                n += remove(&path);
            } else if std::fs::rename(&path, &target).is_ok() {
                tracing::warn!(
                    location,
                    "put back a location folder whose replacement was interrupted"
                );
                n += 1;
            }
        }
    }
    for (_, dir) in entries(&data_dir.join("photos")) {
        for (name, path) in entries(&dir) {
            if name.starts_with('.') && name.ends_with(".tmp") && old_enough(&path) {
                n += remove(&path);
            }
        }
    }
    n
}
