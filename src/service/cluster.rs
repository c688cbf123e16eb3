//! A cluster of nodes on one database, with no shared disk (issue 18).
//!
//! - **Catalog.** Each location has a name and a version: the SHA-256 of its manifest,
//!   the sorted list of its files (path, SHA-256, size; `.gail-*` entries such as the
//!   derived `.gail-cache/` left out). With PostgreSQL every file is a content-addressed
//!   blob in the database (`blobs`, `blob_chunks`), so a node that never saw the folder
//!   rebuilds it, and a promotion moves one photo and `location.json`, not the location.
//!   With SQLite (one node) the catalog row names the folder and nothing is copied.
//! - **Changes.** Register, upload, reload, promote [`publish`] the folder they changed;
//!   remove deletes the row. Each then NOTIFYs [`CATALOG_CHANNEL`]; every node LISTENs and
//!   also re-reads the catalog every `cluster.poll_interval_ms`.
//! - **Sync.** Each node's sync task ([`spawn`]) compares the catalog with what it holds
//!   and, one location at a time in the background, materialises a new version into its
//!   own cache (`DATA_DIR/cache/locations/NAME`, rebuilt from the blobs whenever lost),
//!   loads it and swaps it in (the localizer's snapshot swap), or unloads a location
//!   removed from the catalog or not in `locations.serve`.
//! - **Registry.** Each node writes its heartbeat (`nodes`) and what it holds, with
//!   the version (`node_locations`), every `cluster.heartbeat_ms` and after each change.
//!   A submission is admitted only when a live node holds its location ([`admits`]);
//!   a worker claims only jobs for the locations it holds ([`held`]).

use std::collections::{BTreeMap, BTreeSet};
use std::io::{Read, Write};
use std::path::{Component, Path, PathBuf};
use std::time::Duration;

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use tokio::task::JoinHandle;

use super::clock::now_ms;
use super::db::{CHUNK_BYTES, CatalogEntry};
use super::error::ServiceError;
use super::localizer::{LocalizeError, LocationInfo};
use super::node::lock;
use super::photo::hex;
use super::state::AppState;

/// The file naming the manifest a cached folder was built from (left out of manifests).
const LOCAL_MANIFEST: &str = ".gail-manifest.json";

/// A location's files.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Manifest {
    pub files: Vec<ManifestFile>,
}

#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ManifestFile {
    /// Relative, `/`-separated.
    pub path: String,
    pub sha256: String,
    pub size: u64,
}

impl Manifest {
    /// The manifest's JSON and its version (the JSON's SHA-256).
    pub fn encode(&self) -> (String, String) {
        let json = serde_json::to_string(self).expect("a manifest serialises");
        let version = hex(&Sha256::digest(json.as_bytes()));
        (json, version)
    }
}

fn file_error(path: &Path, e: std::io::Error) -> ServiceError {
    ServiceError::file(path, e)
}

/// Every regular file under `dir` (top-level `.gail-*` entries left out), hashed, sorted.
pub fn build_manifest(dir: &Path) -> Result<Manifest, ServiceError> {
    fn walk(root: &Path, dir: &Path, out: &mut Vec<ManifestFile>) -> Result<(), ServiceError> {
        let entries = std::fs::read_dir(dir).map_err(|e| file_error(dir, e))?;
        for entry in entries {
            let entry = entry.map_err(|e| file_error(dir, e))?;
            let path = entry.path();
            let name = entry.file_name().to_string_lossy().into_owned();
            if dir == root && name.starts_with(".gail") {
                continue;
            }
            let meta = std::fs::metadata(&path).map_err(|e| file_error(&path, e))?;
            if meta.is_dir() {
                walk(root, &path, out)?;
            } else if meta.is_file() {
                let mut f = std::fs::File::open(&path).map_err(|e| file_error(&path, e))?;
                let mut h = Sha256::new();
                let mut buf = vec![0u8; 1 << 20];
                loop {
                    let n = f.read(&mut buf).map_err(|e| file_error(&path, e))?;
                    if n == 0 {
                        break;
                    }
                    h.update(&buf[..n]);
                }
                let rel = path.strip_prefix(root).expect("under the root");
                let rel: Vec<String> = rel
                    .components()
                    .map(|c| c.as_os_str().to_string_lossy().into_owned())
                    .collect();
                out.push(ManifestFile {
                    path: rel.join("/"),
                    sha256: hex(&h.finalize()),
                    size: meta.len(),
                });
            }
        }
        Ok(())
    }
    let mut files = Vec::new();
    walk(dir, dir, &mut files)?;
    files.sort_by(|a, b| a.path.cmp(&b.path));
    Ok(Manifest { files })
}

/// A manifest path as a safe relative path (no `..`, no root, no empty parts).
fn safe_relative(path: &str) -> Option<PathBuf> {
    let p = Path::new(path);
    (!path.is_empty() && p.components().all(|c| matches!(c, Component::Normal(_)))).then(|| p.to_path_buf())
}

/// Load a location folder through the localizer (off the async runtime) and remember it.
/// It runs to the end in its own task: a cancelled request (the client gone) must not
/// leave a location served but not remembered.
pub async fn load(state: &AppState, dir: PathBuf) -> Result<LocationInfo, LocalizeError> {
    let st = state.clone();
    tokio::spawn(async move {
        let loc = st.localizer.clone();
        let d = dir.clone();
        let info = tokio::task::spawn_blocking(move || loc.load_location(&d))
            .await
            .map_err(|e| LocalizeError::Internal(format!("loading panicked: {e}")))??;
        st.location_dirs
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .insert(info.name.clone(), dir);
        Ok(info)
    })
    .await
    .map_err(|e| LocalizeError::Internal(format!("loading failed: {e}")))?
}

/// The locations this node can run jobs for: loaded, in `locations.serve`, and at the
/// catalog's version (a location being replaced by a newer version is not, so a job
/// never runs on an old version once the new one is published).
pub fn held(state: &AppState) -> Vec<String> {
    state
        .localizer
        .locations()
        .into_iter()
        .filter(|l| l.ready && state.settings.serves(&l.name))
        .filter(|l| state.cluster.is_current(&l.name))
        .map(|l| l.name)
        .collect()
}

fn alive_since(state: &AppState) -> i64 {
    now_ms() - state.settings.cluster.node_timeout_ms as i64
}

/// Whether a submission for `location` (any location when `None`) can be admitted: this
/// node holds it, or a live node says it does.
pub async fn admits(state: &AppState, location: Option<&str>) -> Result<bool, sqlx::Error> {
    let held = held(state);
    let here = match location {
        Some(name) => held.iter().any(|h| h == name),
        None => !held.is_empty(),
    };
    if here {
        return Ok(true);
    }
    state.db.held_by_live_node(location, alive_since(state)).await
}

/// Whether `name` is known anywhere: loaded here, in the catalog, or held by a node.
pub async fn is_known(state: &AppState, name: &str) -> Result<bool, sqlx::Error> {
    if state.localizer.locations().iter().any(|l| l.name == name) {
        return Ok(true);
    }
    if state.db.catalog().await?.iter().any(|e| e.name == name) {
        return Ok(true);
    }
    Ok(state.db.holdings(0).await?.iter().any(|h| h.name == name))
}

/// Write this node's heartbeat and what it holds.
pub async fn report(state: &AppState) -> Result<(), sqlx::Error> {
    let c = &state.cluster;
    // One write of this node's rows at a time (`Cluster::reporting`).
    let _one = c.reporting.lock().await;
    let addr = lock(&c.addr).clone();
    state
        .db
        .heartbeat(&c.node_id, &addr, c.started_at, now_ms())
        .await?;
    let held = held(state);
    let infos: BTreeMap<String, LocationInfo> = state
        .localizer
        .locations()
        .into_iter()
        .map(|l| (l.name.clone(), l))
        .collect();
    let rows: Vec<(String, String, String)> = held
        .into_iter()
        .map(|name| {
            let version = c.version_of(&name).unwrap_or_default();
            let info = infos
                .get(&name)
                .map(|i| serde_json::to_string(i).expect("info serialises"))
                .unwrap_or_else(|| "{}".into());
            (name, version, info)
        })
        .collect();
    state.db.set_holdings(&c.node_id, &rows).await
}

/// Publish the folder `dir` of the loaded location `info` to the catalog: its manifest
/// and version, and (PostgreSQL) every file not stored yet as a blob; other nodes are
/// notified when the version changed. This node holds that version from now on.
pub async fn publish(state: &AppState, info: &LocationInfo, dir: &Path) -> Result<String, ServiceError> {
    let d = dir.to_path_buf();
    let manifest = tokio::task::spawn_blocking(move || build_manifest(&d))
        .await
        .map_err(|e| ServiceError::Corrupt(format!("hashing a location panicked: {e}")))??;
    let in_db = state.blobs_in_db();
    if in_db {
        for f in &manifest.files {
            if !state.db.blob_exists(&f.sha256).await? {
                upload_file(state, &dir.join(&f.path), f).await?;
            }
        }
    }
    let (json, version) = manifest.encode();
    let entry = CatalogEntry {
        name: info.name.clone(),
        dir: dir.to_string_lossy().into_owned(),
        version: Some(version.clone()),
        manifest: in_db.then_some(json),
        info: Some(serde_json::to_string(info).expect("info serialises")),
    };
    let changed = state.db.publish_location(&entry, now_ms()).await?;
    state.cluster.set_version(&info.name, &version);
    lock(&state.cluster.catalog).insert(info.name.clone(), version.clone());
    if changed {
        state.db.notify_catalog(&info.name).await?;
        tracing::info!(location = %info.name, version = %&version[..12], "catalog: new version published");
    }
    let _ = report(state).await;
    Ok(version)
}

/// Take `name` out of the catalog and tell every node.
pub async fn unpublish(state: &AppState, name: &str) -> Result<(), ServiceError> {
    state.db.delete_location(name).await?;
    state.cluster.forget(name);
    state.db.notify_catalog(name).await?;
    let _ = report(state).await;
    Ok(())
}

/// One file into the blob store, a chunk at a time (checked against its hash).
async fn upload_file(state: &AppState, path: &Path, f: &ManifestFile) -> Result<(), ServiceError> {
    use tokio::io::AsyncReadExt;
    let mut file = tokio::fs::File::open(path)
        .await
        .map_err(|e| file_error(path, e))?;
    let mut h = Sha256::new();
    let (mut seq, mut size) = (0i64, 0u64);
    loop {
        let mut buf = Vec::with_capacity(CHUNK_BYTES);
        while buf.len() < CHUNK_BYTES {
            let mut part = vec![0u8; CHUNK_BYTES - buf.len()];
            let n = file.read(&mut part).await.map_err(|e| file_error(path, e))?;
            if n == 0 {
                break;
            }
            buf.extend_from_slice(&part[..n]);
        }
        if buf.is_empty() && seq > 0 {
            break;
        }
        h.update(&buf);
        size += buf.len() as u64;
        state.db.put_blob_chunk(&f.sha256, seq, &buf).await?;
        seq += 1;
        if buf.len() < CHUNK_BYTES {
            break;
        }
    }
    if hex(&h.finalize()) != f.sha256 || size != f.size {
        return Err(ServiceError::Corrupt(format!(
            "{} changed while it was published",
            path.display()
        )));
    }
    state
        .db
        .finish_blob(&f.sha256, size as i64, seq, now_ms())
        .await?;
    Ok(())
}

/// Where this node keeps its copies of catalog locations.
pub fn cache_root(state: &AppState) -> PathBuf {
    state.settings.server.data_dir.join("cache").join("locations")
}

/// Build `cache_root/NAME` at the manifest's version: files the current copy has at the
/// same hash are linked from it, the rest read from the blob store; staged beside it,
/// then swapped in. The derived `.gail-cache/` moves over (the loader rebuilds what is stale).
async fn materialize(state: &AppState, name: &str, manifest_json: &str) -> Result<PathBuf, ServiceError> {
    if !crate::io::archive::is_folder_name(name) {
        return Err(ServiceError::Corrupt(format!(
            "catalog location name {name:?} is not a folder name"
        )));
    }
    let manifest: Manifest = serde_json::from_str(manifest_json)
        .map_err(|e| ServiceError::Corrupt(format!("the manifest of {name:?}: {e}")))?;
    let root = cache_root(state);
    std::fs::create_dir_all(&root).map_err(|e| file_error(&root, e))?;
    let target = root.join(name);
    let old: BTreeMap<String, String> = std::fs::read(target.join(LOCAL_MANIFEST))
        .ok()
        .and_then(|b| serde_json::from_slice::<Manifest>(&b).ok())
        .map(|m| m.files.into_iter().map(|f| (f.path, f.sha256)).collect())
        .unwrap_or_default();
    // What an interrupted fetch (a killed node) left behind.
    if let Ok(entries) = std::fs::read_dir(&root) {
        for e in entries.flatten() {
            if is_leftover(&e.file_name().to_string_lossy(), name) {
                let _ = std::fs::remove_dir_all(e.path());
            }
        }
    }
    let stage = root.join(format!(".stage-{name}-{:016x}", rand::random::<u64>()));
    let result: Result<PathBuf, ServiceError> = async {
        for f in &manifest.files {
            let rel = safe_relative(&f.path).ok_or_else(|| {
                ServiceError::Corrupt(format!("the manifest of {name:?} names {:?}", f.path))
            })?;
            let dst = stage.join(&rel);
            let parent = dst.parent().expect("has a parent");
            std::fs::create_dir_all(parent).map_err(|e| file_error(parent, e))?;
            if old.get(&f.path) == Some(&f.sha256) {
                let src = target.join(&rel);
                if std::fs::hard_link(&src, &dst).is_ok() || std::fs::copy(&src, &dst).is_ok() {
                    continue;
                }
            }
            download_file(state, f, &dst).await?;
        }
        std::fs::write(stage.join(LOCAL_MANIFEST), manifest_json).map_err(|e| file_error(&stage, e))?;
        let cache = target.join(".gail-cache");
        if cache.is_dir() {
            let _ = std::fs::rename(&cache, stage.join(".gail-cache"));
        }
        let trash = root.join(format!(".old-{name}-{:016x}", rand::random::<u64>()));
        if target.exists() {
            std::fs::rename(&target, &trash).map_err(|e| file_error(&target, e))?;
        }
        std::fs::rename(&stage, &target).map_err(|e| file_error(&target, e))?;
        let _ = std::fs::remove_dir_all(&trash);
        Ok(target.clone())
    }
    .await;
    if result.is_err() {
        let _ = std::fs::remove_dir_all(&stage);
    }
    result
}

/// Whether `entry` is a staged or replaced copy of `name` (`.stage-NAME-` or `.old-NAME-`
/// and 16 hex digits), not of another location whose name starts like it.
fn is_leftover(entry: &str, name: &str) -> bool {
    [".stage-", ".old-"].iter().any(|kind| {
        entry
            .strip_prefix(kind)
            .and_then(|r| r.strip_prefix(name))
            .and_then(|r| r.strip_prefix('-'))
            .is_some_and(|r| r.len() == 16 && r.bytes().all(|b| b.is_ascii_hexdigit()))
    })
}

async fn download_file(state: &AppState, f: &ManifestFile, dst: &Path) -> Result<(), ServiceError> {
    let chunks = state
        .db
        .blob_chunks(&f.sha256)
        .await?
        .ok_or_else(|| ServiceError::Corrupt(format!("blob {} ({}) is not stored", f.sha256, f.path)))?;
    let mut out = std::fs::File::create(dst).map_err(|e| file_error(dst, e))?;
    let mut h = Sha256::new();
    for seq in 0..chunks {
        let data = state.db.blob_chunk(&f.sha256, seq).await?;
        h.update(&data);
        out.write_all(&data).map_err(|e| file_error(dst, e))?;
    }
    out.sync_all().map_err(|e| file_error(dst, e))?;
    if hex(&h.finalize()) != f.sha256 {
        return Err(ServiceError::Corrupt(format!(
            "blob {} ({}) does not match its hash",
            f.sha256, f.path
        )));
    }
    Ok(())
}

/// Load `dir` in the background bookkeeping: named as loading meanwhile, failures kept
/// for /readyz, workers woken and the registry written once it is in.
async fn load_here(state: &AppState, label: &str, dir: PathBuf) -> Result<LocationInfo, LocalizeError> {
    lock(&state.cluster.loading).insert(label.to_string());
    let r = load(state, dir).await;
    lock(&state.cluster.loading).remove(label);
    match &r {
        Ok(info) => {
            lock(&state.cluster.failed).remove(label);
            lock(&state.cluster.failed).remove(&info.name);
        }
        Err(e) => {
            lock(&state.cluster.failed).insert(label.to_string(), e.to_string());
        }
    }
    r
}

async fn unload_here(state: &AppState, name: &str) {
    let loc = state.localizer.clone();
    let n = name.to_string();
    let _ = tokio::task::spawn_blocking(move || loc.remove_location(&n)).await;
    lock(&state.location_dirs).remove(name);
    lock(&state.cluster.versions).remove(name);
    tracing::info!(location = %name, "location unloaded");
}

/// The configured folders (`locations.paths`): loaded here and, in a cluster, published
/// so that every node can serve them.
async fn load_configured(state: &AppState) {
    for dir in state.settings.locations.paths.clone() {
        let label = dir.display().to_string();
        match load_here(state, &label, dir.clone()).await {
            Ok(info) => {
                tracing::info!(location = %info.name, dir = %dir.display(), "location loaded");
                if state.blobs_in_db() {
                    if let Err(e) = publish(state, &info, &dir).await {
                        tracing::warn!(location = %info.name, error = %e, "publishing a configured location failed");
                    }
                } else {
                    state.cluster.set_version(&info.name, "");
                }
            }
            Err(e) => {
                tracing::error!(dir = %dir.display(), error = %e, "a configured location failed to load")
            }
        }
    }
}

/// Bring what this node holds in line with the catalog, one location at a time.
pub async fn sync_once(state: &AppState) -> Result<(), ServiceError> {
    let catalog = state.db.catalog().await?;
    {
        let mut seen = lock(&state.cluster.catalog);
        seen.clear();
        for e in &catalog {
            if let Some(v) = &e.version {
                seen.insert(e.name.clone(), v.clone());
            }
        }
    }
    for e in &catalog {
        if !state.settings.serves(&e.name) {
            continue;
        }
        let here = state.cluster.version_of(&e.name);
        let loaded = state.localizer.locations().iter().any(|l| l.name == e.name);
        let current = match &e.version {
            Some(v) => loaded && here.as_deref() == Some(v.as_str()),
            None => loaded,
        };
        if current {
            continue;
        }
        // A version that failed to load is tried again once the catalog has another.
        if lock(&state.cluster.failed)
            .get(&e.name)
            .is_some_and(|why| why.starts_with(&failure_key(e)))
        {
            continue;
        }
        let _one_at_a_time = state.location_admin.lock().await;
        // The catalog may have changed while this waited for the lock: a removal (or a
        // new version) on this node must not be undone by loading the entry read before
        // it (`locations_admin` saw a deleted location come back). The next sync acts on
        // whatever the catalog holds then.
        let still = state.db.catalog().await?;
        if !still
            .iter()
            .any(|now| now.name == e.name && now.version == e.version)
        {
            continue;
        }
        let loaded = state.localizer.locations().iter().any(|l| l.name == e.name);
        if loaded && e.version.is_some() && state.cluster.version_of(&e.name) == e.version {
            continue;
        }
        let dir = match (&e.manifest, state.blobs_in_db()) {
            (Some(m), true) => match materialize(state, &e.name, m).await {
                Ok(d) => d,
                Err(err) => {
                    tracing::warn!(location = %e.name, error = %err, "fetching a location from the database failed");
                    // Not remembered as that version's failure: tried again at the next sync
                    // (a database or disk that failed for a while).
                    lock(&state.cluster.failed)
                        .insert(e.name.clone(), format!("fetching {}: {err}", failure_key(e)));
                    continue;
                }
            },
            _ => PathBuf::from(&e.dir),
        };
        match load_here(state, &e.name, dir.clone()).await {
            Ok(info) => {
                state
                    .cluster
                    .set_version(&info.name, e.version.as_deref().unwrap_or(""));
                tracing::info!(location = %info.name, dir = %dir.display(),
                    version = %e.version.as_deref().unwrap_or("-"), "catalog location loaded");
                state.work_queued.notify_waiters();
                let _ = report(state).await;
            }
            Err(err) => {
                tracing::warn!(location = %e.name, error = %err, "a catalog location failed to load");
                lock(&state.cluster.failed).insert(e.name.clone(), format!("{}: {err}", failure_key(e)));
            }
        }
    }
    // Unload what the catalog no longer has (removed on another node), and what this
    // node does not serve.
    let in_catalog: BTreeSet<&str> = catalog.iter().map(|e| e.name.as_str()).collect();
    let from_catalog: Vec<(String, String)> = lock(&state.cluster.versions)
        .iter()
        .map(|(n, v)| (n.clone(), v.clone()))
        .collect();
    for (name, version) in from_catalog {
        let removed = !version.is_empty() && !in_catalog.contains(name.as_str());
        if removed || !state.settings.serves(&name) {
            let _one_at_a_time = state.location_admin.lock().await;
            unload_here(state, &name).await;
        }
    }
    report(state).await?;
    Ok(())
}

/// How a failed load is remembered: the version that failed (tried again once the
/// catalog has another), then why.
fn failure_key(e: &CatalogEntry) -> String {
    format!("version {}", e.version.as_deref().unwrap_or("-"))
}

/// Start the node: register it, load the configured folders, then follow the catalog
/// (notifications and a poll), and write the heartbeat. Returns the tasks (aborted at stop).
pub fn spawn(state: &AppState) -> Vec<JoinHandle<()>> {
    let mut tasks = Vec::new();
    let heartbeat = Duration::from_millis(state.settings.cluster.heartbeat_ms);
    let poll = Duration::from_millis(state.settings.cluster.poll_interval_ms);
    {
        let st = state.clone();
        tasks.push(tokio::spawn(async move {
            let mut tick = tokio::time::interval(heartbeat);
            loop {
                tick.tick().await;
                if let Err(e) = report(&st).await {
                    tracing::warn!(error = %e, "writing the node's heartbeat failed");
                }
            }
        }));
    }
    {
        let st = state.clone();
        tasks.push(tokio::spawn(async move {
            load_configured(&st).await;
            let mut first = true;
            loop {
                if let Err(e) = sync_once(&st).await {
                    tracing::warn!(error = %e, "following the catalog failed");
                }
                if first {
                    first = false;
                    st.cluster.initial.send_replace(true);
                    tracing::info!(
                        locations = st.localizer.locations().len(),
                        "initial locations loaded"
                    );
                }
                tokio::select! {
                    _ = st.cluster.changed.notified() => {}
                    _ = tokio::time::sleep(poll) => {}
                }
            }
        }));
    }
    if state.blobs_in_db() {
        let st = state.clone();
        tasks.push(tokio::spawn(async move {
            loop {
                match st.db.catalog_listener().await {
                    Ok(Some(mut l)) => loop {
                        match l.recv().await {
                            Ok(n) => {
                                tracing::debug!(location = %n.payload(), "catalog notification");
                                st.cluster.changed.notify_one();
                            }
                            Err(e) => {
                                tracing::warn!(error = %e, "catalog notifications lost; polling until back");
                                break;
                            }
                        }
                    },
                    Ok(None) => return,
                    Err(e) => tracing::warn!(error = %e, "listening for catalog changes failed"),
                }
                tokio::time::sleep(poll.min(Duration::from_secs(5))).await;
            }
        }));
    }
    tasks
}

/// A node leaving: its rows go (others stop counting on it at once), as do rows of
/// nodes dead for a day.
pub async fn leave(state: &AppState) {
    if let Err(e) = state
        .db
        .drop_nodes(&state.cluster.node_id, now_ms() - 86_400_000)
        .await
    {
        tracing::warn!(error = %e, "deregistering the node failed");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn manifests_follow_content_and_leave_out_derived_files() {
        let a = tempfile::tempdir().unwrap();
        std::fs::create_dir_all(a.path().join("images/validated")).unwrap();
        std::fs::create_dir_all(a.path().join(".gail-cache")).unwrap();
        std::fs::write(a.path().join("location.json"), b"{}").unwrap();
        std::fs::write(a.path().join("images/validated/x.png"), b"png").unwrap();
        std::fs::write(a.path().join(".gail-cache/support.bin"), b"derived").unwrap();
        std::fs::write(a.path().join(LOCAL_MANIFEST), b"[]").unwrap();
        let m = build_manifest(a.path()).unwrap();
        let paths: Vec<&str> = m.files.iter().map(|f| f.path.as_str()).collect();
        assert_eq!(paths, ["images/validated/x.png", "location.json"]);
        assert_eq!(m.files[1].size, 2);
        let (_, v1) = m.encode();
        // The derived cache changing changes nothing; a file changing changes the version.
        std::fs::write(a.path().join(".gail-cache/support.bin"), b"other").unwrap();
        assert_eq!(build_manifest(a.path()).unwrap().encode().1, v1);
        std::fs::write(a.path().join("location.json"), b"{ }").unwrap();
        assert_ne!(build_manifest(a.path()).unwrap().encode().1, v1);
    }

    #[test]
    fn leftovers_are_told_apart_from_other_locations() {
        assert!(is_leftover(".stage-a-0123456789abcdef", "a"));
        assert!(is_leftover(".old-a-0123456789abcdef", "a"));
        assert!(!is_leftover(".stage-a-b-0123456789abcdef", "a"), "location a-b's");
        assert!(!is_leftover(
            ".stage-a-b-0123456789abcdef",
            "a-b-0123456789abcdef"
        ));
        assert!(!is_leftover("a", "a") && !is_leftover(".gail-manifest.json", "a"));
    }

    #[test]
    fn manifest_paths_stay_inside() {
        assert!(safe_relative("images/a.jpg").is_some());
        for bad in ["", "/etc/passwd", "../x", "a/../../x", "./a"] {
            assert!(safe_relative(bad).is_none(), "{bad}");
        }
    }
}
