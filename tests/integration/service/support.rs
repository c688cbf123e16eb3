//! Test support: a deterministic fake [`Localizer`] (tests only: the shipped
//! binary has no fake), a real server on a free loopback port with a fresh data
//! directory and database (SQLite, or a fresh PostgreSQL database when
//! `GAIL_TEST_POSTGRES_URL` is set), and small images.

use std::collections::HashMap;
use std::future::Future;
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex, OnceLock};
use std::time::{Duration, Instant};

use gail::engine::deadline::Deadline;
use gail::engine::result::{
    CameraResult, LocalizationResult, PoseJson, Stage, Status, Timings, ValidationResult,
};
use gail::io::IoError;
use gail::service::config::Settings;
use gail::service::{Application, LocalizeError, LocalizeRequest, Localizer, LocationInfo};
use serde_json::Value;

/// Which database a test runs against.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    Sqlite,
    Postgres,
}

pub fn postgres_url() -> Option<String> {
    std::env::var("GAIL_TEST_POSTGRES_URL")
        .ok()
        .filter(|s| !s.is_empty())
}

/// Run `$body(backend)` as `NAME_sqlite` always and `NAME_postgres` (skipped with a
/// note unless GAIL_TEST_POSTGRES_URL is set).
#[macro_export]
macro_rules! both_backends {
    ($($name:ident => $case:path;)*) => {
        $(
            mod $name {
                use super::*;
                #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
                async fn sqlite() {
                    $case($crate::service::support::Backend::Sqlite).await;
                }
                #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
                async fn postgres() {
                    if $crate::service::support::postgres_url().is_none() {
                        eprintln!("GAIL_TEST_POSTGRES_URL not set: PostgreSQL variant skipped");
                        return;
                    }
                    $case($crate::service::support::Backend::Postgres).await;
                }
            }
        )*
    };
}

// ---------------------------------------------------------------- fake localizer

/// A gate that "slow" jobs wait behind.
#[derive(Default)]
pub struct Gate {
    open: Mutex<bool>,
    cv: Condvar,
}

impl Gate {
    pub fn open(&self) {
        *self.open.lock().unwrap() = true;
        self.cv.notify_all();
    }
    pub fn close(&self) {
        *self.open.lock().unwrap() = false;
    }
    /// Wait until open (true) or the deadline expires (false).
    fn pass(&self, deadline: &dyn Deadline) -> bool {
        let mut open = self.open.lock().unwrap();
        while !*open {
            if deadline.expired() {
                return false;
            }
            open = self.cv.wait_timeout(open, Duration::from_millis(10)).unwrap().0;
        }
        true
    }
}

/// Behaviour by requested location: `square` (or none) accepts, `rejecting` rejects at
/// validation, `slow` waits for the gate (and honours the deadline), `panicky` panics,
/// `vanishing` (once loaded from a folder of that name) is unknown at a job's first run;
/// a location folder named `…broken…` fails to load, `…slowload…` loads in 0.8 s,
/// `…gatedload…` once `load_gate` is open. Promoting a photo of a location loaded from a
/// folder writes a file into it (`promoted-N.txt`, N one more than the files of that name
/// it holds already, the photo's hash inside), as the real pipeline appends to its folder,
/// and adds one to the location's photo count. Accepted results state `quality` when it
/// is set.
pub struct Fake {
    pub calls: Mutex<HashMap<String, usize>>,
    pub running: AtomicUsize,
    pub gate: Gate,
    pub load_gate: Gate,
    locations: Mutex<Vec<LocationInfo>>,
    pub promoted: Mutex<Vec<String>>,
    /// The folder each location was last loaded from, and how often it was loaded.
    pub loads: Mutex<HashMap<String, (PathBuf, usize)>>,
    /// The position hint each job's last call was given.
    pub hints: Mutex<HashMap<String, Option<gail::engine::pipeline::PositionHint>>>,
    /// The `quality` of accepted results (none by default).
    pub quality: Mutex<Option<gail::engine::result::Quality>>,
}

fn info(name: &str) -> LocationInfo {
    LocationInfo {
        name: name.into(),
        units: "m".into(),
        photos: 12,
        triangles: Some(1000),
        ready: true,
        geo_referenced: false,
    }
}

impl Fake {
    pub fn new() -> Arc<Self> {
        let gate = Gate::default();
        gate.open();
        let load_gate = Gate::default();
        load_gate.open();
        Arc::new(Self {
            calls: Mutex::new(HashMap::new()),
            running: AtomicUsize::new(0),
            gate,
            load_gate,
            locations: Mutex::new(["square", "rejecting", "slow", "panicky"].map(info).to_vec()),
            promoted: Mutex::new(Vec::new()),
            loads: Mutex::new(HashMap::new()),
            hints: Mutex::new(HashMap::new()),
            quality: Mutex::new(None),
        })
    }

    /// The names of the locations it has loaded now.
    pub fn names(&self) -> Vec<String> {
        self.locations
            .lock()
            .unwrap()
            .iter()
            .map(|l| l.name.clone())
            .collect()
    }

    pub fn calls_of(&self, job: &str) -> usize {
        self.calls.lock().unwrap().get(job).copied().unwrap_or(0)
    }

    pub fn total_calls(&self) -> usize {
        self.calls.lock().unwrap().values().sum()
    }
}

pub fn accepted(location: &str, width: u32, height: u32) -> LocalizationResult {
    LocalizationResult {
        status: Status::Accepted,
        location: Some(location.into()),
        stage: None,
        reason: None,
        code: None,
        units: Some(gail::engine::result::Units::M),
        frame: Some(gail::engine::result::Frame::Local),
        camera: Some(CameraResult {
            width,
            height,
            focal_px: 1000.0,
            principal_point: [width as f64 / 2.0, height as f64 / 2.0],
            cam_from_world: PoseJson {
                rotation_wxyz: [1.0, 0.0, 0.0, 0.0],
                translation: [0.0, 0.0, 5.0],
            },
            position: [0.0, 0.0, -5.0],
            focal_source: None,
            intrinsics: None,
        }),
        validation: Some(ValidationResult {
            e_xor: 0.02,
            e_ssd: 0.001,
            passed: true,
        }),
        quality: None,
        timings_ms: Timings {
            retrieval: 1,
            reconstruction: 2,
            calibration: 3,
            validation: 1,
            total: 7,
        },
        geopose: None,
    }
}

struct Running<'a>(&'a AtomicUsize);
impl Drop for Running<'_> {
    fn drop(&mut self) {
        self.0.fetch_sub(1, Ordering::SeqCst);
    }
}

impl Localizer for Fake {
    fn can_localize(&self) -> bool {
        true
    }

    fn locations(&self) -> Vec<LocationInfo> {
        self.locations.lock().unwrap().clone()
    }

    fn localize(
        &self,
        photo: &[u8],
        request: &LocalizeRequest,
        progress: &dyn Fn(Stage),
        deadline: &dyn Deadline,
    ) -> Result<LocalizationResult, LocalizeError> {
        let mut r = self.localize_plain(photo, request, progress, deadline)?;
        if r.is_accepted() {
            r.quality = self.quality.lock().unwrap().clone();
        }
        Ok(r)
    }

    fn overlay(&self, _photo: &[u8], _result: &LocalizationResult) -> Result<Vec<u8>, LocalizeError> {
        Ok(png(4, 3))
    }

    fn load_location(&self, dir: &Path) -> Result<LocationInfo, LocalizeError> {
        self.load_plain(dir)
    }

    fn remove_location(&self, name: &str) -> Result<(), LocalizeError> {
        let mut locs = self.locations.lock().unwrap();
        let before = locs.len();
        locs.retain(|l| l.name != name);
        if locs.len() == before {
            return Err(LocalizeError::UnknownLocation(name.into()));
        }
        Ok(())
    }

    fn promote(
        &self,
        dir: Option<&Path>,
        photo: &[u8],
        result: &LocalizationResult,
    ) -> Result<LocationInfo, LocalizeError> {
        let name = result.location.clone().unwrap_or_default();
        self.promoted.lock().unwrap().push(name.clone());
        if let Some(dir) = dir {
            let n = (1..)
                .find(|n| !dir.join(format!("promoted-{n}.txt")).exists())
                .unwrap();
            let digest = gail::service::photo::sha256_hex(photo);
            std::fs::write(dir.join(format!("promoted-{n}.txt")), format!("photo {digest}"))
                .map_err(|e| LocalizeError::Location(IoError::invalid(dir, e.to_string())))?;
        }
        let mut locs = self.locations.lock().unwrap();
        let loc = locs
            .iter_mut()
            .find(|l| l.name == name)
            .ok_or_else(|| LocalizeError::UnknownLocation(name.clone()))?;
        loc.photos += 1;
        Ok(loc.clone())
    }
}

impl Fake {
    fn localize_plain(
        &self,
        _photo: &[u8],
        request: &LocalizeRequest,
        progress: &dyn Fn(Stage),
        deadline: &dyn Deadline,
    ) -> Result<LocalizationResult, LocalizeError> {
        *self
            .calls
            .lock()
            .unwrap()
            .entry(request.job_id.clone())
            .or_default() += 1;
        self.hints
            .lock()
            .unwrap()
            .insert(request.job_id.clone(), request.hint);
        self.running.fetch_add(1, Ordering::SeqCst);
        let _running = Running(&self.running);
        progress(Stage::Retrieval);
        let loc = request.location.clone().unwrap_or_else(|| "square".into());
        match loc.as_str() {
            "rejecting" => {
                progress(Stage::Reconstruction);
                progress(Stage::Calibration);
                progress(Stage::Validation);
                let mut r = LocalizationResult::rejected(
                    Some(loc),
                    gail::engine::result::RejectionCode::RangeMapsDisagree,
                    "E_XOR 0.41 > 0.15",
                );
                r.validation = Some(ValidationResult {
                    e_xor: 0.41,
                    e_ssd: 0.2,
                    passed: false,
                });
                Ok(r)
            }
            "panicky" => panic!("boom in the fake pipeline"),
            // Gone at its first run (as when a location is removed between claim and run).
            "vanishing" if self.calls_of(&request.job_id) == 1 => Err(LocalizeError::UnknownLocation(loc)),
            "slow" => {
                progress(Stage::Calibration);
                if self.gate.pass(deadline) {
                    Ok(accepted(&loc, request.width, request.height))
                } else {
                    Err(LocalizeError::Interrupted)
                }
            }
            _ => {
                for s in Stage::ALL {
                    progress(s);
                }
                Ok(accepted(&loc, request.width, request.height))
            }
        }
    }

    fn load_plain(&self, dir: &Path) -> Result<LocationInfo, LocalizeError> {
        let name = dir.file_name().unwrap().to_string_lossy().to_string();
        if name.contains("broken") {
            return Err(LocalizeError::Location(IoError::invalid(dir, "no location.json")));
        }
        if name.contains("slowload") {
            std::thread::sleep(Duration::from_millis(800));
        }
        if name.contains("gatedload") {
            self.load_gate.pass(&gail::engine::deadline::NoDeadline);
        }
        {
            let mut loads = self.loads.lock().unwrap();
            let e = loads.entry(name.clone()).or_insert((dir.to_path_buf(), 0));
            *e = (dir.to_path_buf(), e.1 + 1);
        }
        let mut locs = self.locations.lock().unwrap();
        locs.retain(|l| l.name != name);
        locs.push(info(&name));
        Ok(info(&name))
    }
}

// ---------------------------------------------------------------- images

fn encode(img: image::RgbImage, format: image::ImageFormat) -> Vec<u8> {
    let mut out = Vec::new();
    image::DynamicImage::ImageRgb8(img)
        .write_to(&mut std::io::Cursor::new(&mut out), format)
        .unwrap();
    out
}

pub fn png(w: u32, h: u32) -> Vec<u8> {
    encode(
        image::RgbImage::from_fn(w, h, |x, y| image::Rgb([x as u8, y as u8, 7])),
        image::ImageFormat::Png,
    )
}

/// A small JPEG; `seed` varies the content (and so the stored photo's hash).
pub fn jpeg(seed: u8) -> Vec<u8> {
    static CACHE: OnceLock<Mutex<HashMap<u8, Vec<u8>>>> = OnceLock::new();
    let cache = CACHE.get_or_init(Default::default);
    cache
        .lock()
        .unwrap()
        .entry(seed)
        .or_insert_with(|| {
            encode(
                image::RgbImage::from_fn(64, 48, |x, y| {
                    image::Rgb([(x * 4) as u8 ^ seed, (y * 5) as u8, seed.wrapping_mul(37)])
                }),
                image::ImageFormat::Jpeg,
            )
        })
        .clone()
}

// ---------------------------------------------------------------- server

/// Options of a test server. `toml` is merged over the defaults (after the test's
/// own data dir, listen address and database are set).
#[derive(Clone)]
pub struct Opts {
    pub backend: Backend,
    pub toml: String,
    /// Share the data dir and database of another server (restart, or two instances).
    pub share: Option<Shared>,
    /// Return only once the locations there were at start are loaded (the default).
    pub wait_loaded: bool,
}

impl Opts {
    pub fn new(backend: Backend) -> Self {
        Self {
            backend,
            toml: String::new(),
            share: None,
            wait_loaded: true,
        }
    }
    /// Return as soon as the server listens (locations may still be loading).
    pub fn no_wait(mut self) -> Self {
        self.wait_loaded = false;
        self
    }
    pub fn toml(mut self, t: &str) -> Self {
        self.toml.push('\n');
        self.toml.push_str(t);
        self
    }
    pub fn share(mut self, s: &Shared) -> Self {
        self.share = Some(s.clone());
        self
    }
}

/// A data directory and database, kept alive while any server uses them.
#[derive(Clone)]
pub struct Shared {
    pub data_dir: PathBuf,
    pub database_url: String,
    _tmp: Arc<tempfile::TempDir>,
    _pg: Option<Arc<PgDatabase>>,
}

/// A fresh PostgreSQL database, dropped at the end.
pub struct PgDatabase {
    admin_url: String,
    name: String,
}

impl Drop for PgDatabase {
    fn drop(&mut self) {
        let admin = self.admin_url.clone();
        let name = self.name.clone();
        // Dropping needs a connection; do it on a throwaway runtime in another thread.
        let _ = std::thread::spawn(move || {
            let rt = tokio::runtime::Builder::new_current_thread()
                .enable_all()
                .build()
                .unwrap();
            rt.block_on(async move {
                use sqlx::Connection;
                if let Ok(mut c) = sqlx::PgConnection::connect(&admin).await {
                    let sql = format!("DROP DATABASE IF EXISTS \"{name}\" WITH (FORCE)");
                    let _ = sqlx::query(sqlx::AssertSqlSafe(sql)).execute(&mut c).await;
                }
            })
        })
        .join();
    }
}

fn with_db(url: &str, db: &str) -> String {
    let (base, _) = url.rsplit_once('/').expect("a postgres URL with a database");
    format!("{base}/{db}")
}

async fn fresh_postgres() -> (String, PgDatabase) {
    use sqlx::Connection;
    let url = postgres_url().expect("GAIL_TEST_POSTGRES_URL");
    let admin_url = with_db(&url, "postgres");
    let name = format!("gail_t_{:016x}", rand::random::<u64>());
    let mut c = sqlx::PgConnection::connect(&admin_url)
        .await
        .expect("connect to PostgreSQL");
    sqlx::query(sqlx::AssertSqlSafe(format!("CREATE DATABASE \"{name}\"")))
        .execute(&mut c)
        .await
        .expect("create a test database");
    (with_db(&url, &name), PgDatabase { admin_url, name })
}

impl Shared {
    /// Another node's own data directory on the same database (a cluster: nothing on
    /// disk is shared).
    pub fn sibling(&self) -> Shared {
        let tmp = tempfile::tempdir().unwrap();
        Shared {
            data_dir: tmp.path().join("data"),
            database_url: self.database_url.clone(),
            _tmp: Arc::new(tmp),
            _pg: self._pg.clone(),
        }
    }
}

pub async fn shared(backend: Backend) -> Shared {
    let tmp = tempfile::tempdir().unwrap();
    let (database_url, pg) = match backend {
        Backend::Sqlite => (String::new(), None),
        Backend::Postgres => {
            let (u, d) = fresh_postgres().await;
            (u, Some(Arc::new(d)))
        }
    };
    Shared {
        data_dir: tmp.path().join("data"),
        database_url,
        _tmp: Arc::new(tmp),
        _pg: pg,
    }
}

pub struct TestServer {
    #[allow(dead_code)]
    pub addr: SocketAddr,
    pub base: String,
    pub client: reqwest::Client,
    pub fake: Arc<Fake>,
    pub shared: Shared,
    /// The server's state, for what a test runs on the server's own runtime ([`Self::on_server`]).
    pub state: gail::service::state::AppState,
    rt: Option<tokio::runtime::Runtime>,
    stop: Option<tokio::sync::oneshot::Sender<()>>,
    done: Option<tokio::sync::oneshot::Receiver<()>>,
}

impl TestServer {
    pub async fn start(opts: Opts) -> Self {
        Self::start_with(opts, Fake::new()).await
    }

    /// A server on another localizer (e.g. the real pipeline); `fake` is then an
    /// unused stand-in.
    pub async fn start_with_localizer(opts: Opts, localizer: Arc<dyn Localizer>) -> Self {
        Self::start_on(opts, Fake::new(), localizer).await
    }

    /// A server with its own runtime (so it can be crashed: the runtime is dropped
    /// without any shutdown) and its own database pool.
    pub async fn start_with(opts: Opts, fake: Arc<Fake>) -> Self {
        let localizer: Arc<dyn Localizer> = fake.clone();
        Self::start_on(opts, fake, localizer).await
    }

    async fn start_on(opts: Opts, fake: Arc<Fake>, localizer: Arc<dyn Localizer>) -> Self {
        let shared = match &opts.share {
            Some(s) => s.clone(),
            None => shared(opts.backend).await,
        };
        let settings = settings_for(&shared, &opts.toml);
        let rt = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(2)
            .enable_all()
            .build()
            .unwrap();
        let (addr_tx, addr_rx) = tokio::sync::oneshot::channel();
        let (stop_tx, stop_rx) = tokio::sync::oneshot::channel::<()>();
        let (done_tx, done_rx) = tokio::sync::oneshot::channel();
        rt.spawn(async move {
            let app = match Application::build(settings, localizer).await {
                Ok(a) => a,
                Err(e) => {
                    let _ = addr_tx.send(Err(e.to_string()));
                    return;
                }
            };
            let st = app.state().clone();
            let _ = addr_tx.send(Ok((app.local_addr(), st)));
            let _ = app
                .run(async move {
                    let _ = stop_rx.await;
                })
                .await;
            let _ = done_tx.send(());
        });
        let (addr, state) = addr_rx.await.unwrap().expect("the server starts");
        if opts.wait_loaded {
            // Generous: a real location's first load (features, BVH) shares two
            // cores with the rest of the suite, and a failure here says only
            // that the machine was busy.
            tokio::time::timeout(Duration::from_secs(400), state.cluster.wait_initial_load())
                .await
                .expect("the locations there were at start load");
        }
        TestServer {
            addr,
            base: format!("http://{addr}"),
            client: reqwest::Client::builder()
                .timeout(Duration::from_secs(60))
                .build()
                .unwrap(),
            fake,
            shared,
            state,
            rt: Some(rt),
            stop: Some(stop_tx),
            done: Some(done_rx),
        }
    }

    /// Run `f` on the server's runtime (where its database pool lives) and wait for it.
    pub async fn on_server<T: Send + 'static>(&self, f: impl Future<Output = T> + Send + 'static) -> T {
        let rt = self.rt.as_ref().expect("the server runs");
        rt.spawn(f).await.expect("the task ends")
    }

    pub fn url(&self, path: &str) -> String {
        format!("{}{}", self.base, path)
    }

    /// Graceful shutdown, waiting until it is complete.
    pub async fn stop(mut self) {
        if let Some(s) = self.stop.take() {
            let _ = s.send(());
        }
        if let Some(d) = self.done.take() {
            let _ = tokio::time::timeout(Duration::from_secs(60), d).await;
        }
        if let Some(rt) = self.rt.take() {
            rt.shutdown_background();
        }
    }

    /// A crash: the server's runtime is dropped at once. Nothing it was doing
    /// (requests, workers' database writes) goes on; its blocking threads running the
    /// localizer finish into the void.
    pub fn crash(mut self) {
        if let Some(rt) = self.rt.take() {
            rt.shutdown_background();
        }
    }

    /// Submit a JPEG as multipart with the given text fields.
    pub async fn submit(&self, seed: u8, fields: &[(&str, &str)]) -> reqwest::Response {
        self.submit_as(None, seed, fields).await
    }

    pub async fn submit_as(&self, key: Option<&str>, seed: u8, fields: &[(&str, &str)]) -> reqwest::Response {
        let mut form = reqwest::multipart::Form::new().part(
            "image",
            reqwest::multipart::Part::bytes(jpeg(seed))
                .file_name("photo.jpg")
                .mime_str("image/jpeg")
                .unwrap(),
        );
        for (k, v) in fields {
            form = form.text(k.to_string(), v.to_string());
        }
        let mut req = self.client.post(self.url("/v1/localizations")).multipart(form);
        if let Some(k) = key {
            req = req.bearer_auth(k);
        }
        req.send().await.unwrap()
    }

    pub async fn get_json(&self, path: &str) -> (u16, Value) {
        let r = self.client.get(self.url(path)).send().await.unwrap();
        let status = r.status().as_u16();
        (status, r.json().await.unwrap_or(Value::Null))
    }

    /// Poll a job until it is final.
    pub async fn wait_final(&self, id: &str) -> Value {
        self.wait_final_as(None, id).await
    }

    pub async fn wait_final_as(&self, key: Option<&str>, id: &str) -> Value {
        let deadline = Instant::now() + Duration::from_secs(60);
        loop {
            let mut req = self.client.get(self.url(&format!("/v1/localizations/{id}")));
            if let Some(k) = key {
                req = req.bearer_auth(k);
            }
            let r = req.send().await.unwrap();
            assert_eq!(r.status(), 200);
            let v: Value = r.json().await.unwrap();
            if matches!(v["state"].as_str(), Some("done" | "failed" | "cancelled")) {
                return v;
            }
            assert!(Instant::now() < deadline, "job {id} did not finish: {v}");
            tokio::time::sleep(Duration::from_millis(30)).await;
        }
    }
}

impl Drop for TestServer {
    fn drop(&mut self) {
        if let Some(rt) = self.rt.take() {
            rt.shutdown_background();
        }
    }
}

/// A test server's settings on `shared`, with `extra` TOML merged on top.
pub fn settings_for(shared: &Shared, extra: &str) -> Settings {
    let toml = format!(
        "[server]\nlisten = \"127.0.0.1:0\"\ndata_dir = {:?}\n[database]\nurl = {:?}\n[jobs]\npoll_interval_ms = 50\n",
        shared.data_dir.to_string_lossy(),
        shared.database_url
    );
    merge(&toml, extra)
}

fn merge(base: &str, extra: &str) -> Settings {
    // Later tables of the same name would be a TOML error: merge as two layers.
    use figment::Figment;
    use figment::providers::{Format, Toml};
    let s: Settings = Figment::from(Toml::string(gail::service::config::DEFAULT_TOML))
        .merge(Toml::string(base))
        .merge(Toml::string(extra))
        .extract()
        .expect("test settings");
    s.validate().expect("valid test settings");
    s
}

/// Wait until `f` holds (polling), or panic after `secs`.
pub async fn eventually<F: FnMut() -> bool>(secs: u64, what: &str, mut f: F) {
    let deadline = Instant::now() + Duration::from_secs(secs);
    while !f() {
        assert!(Instant::now() < deadline, "timed out waiting for {what}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

/// Assert a problem document with this status and code.
pub async fn assert_problem(r: reqwest::Response, status: u16, code: &str) -> Value {
    assert_eq!(r.status().as_u16(), status, "status for {code}");
    let ct = r
        .headers()
        .get("content-type")
        .map(|v| v.to_str().unwrap().to_string())
        .unwrap_or_default();
    assert_eq!(ct, "application/problem+json", "content type for {code}");
    assert!(r.headers().contains_key("x-request-id"));
    let v: Value = r.json().await.unwrap();
    assert_eq!(v["code"], code, "{v}");
    assert_eq!(v["type"], format!("urn:gail:problem:{code}"));
    assert_eq!(v["status"], status);
    assert!(v["request_id"].is_string(), "{v}");
    v
}
