//! `/v1/locations`: list and show the cluster's locations (any caller); register (a folder
//! on the server or an uploaded archive), reload, remove (admin). Each change is published
//! to the cluster's catalog (`service::cluster`), which every node follows.

use std::path::{Component, Path as FsPath, PathBuf};

use super::PathParam;
use axum::Json;
use axum::body::{Body, Bytes};
use axum::extract::rejection::{JsonRejection, QueryRejection};
use axum::extract::{FromRequest, Query, Request, State};
use axum::http::{HeaderMap, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::Deserialize;

use crate::io::archive::{ArchiveError, unpack_location};

use std::collections::{BTreeMap, BTreeSet};

use crate::service::api::{ClusterLocation, LocationHolder, LocationList, RegisterLocation};
use crate::service::auth::Caller;
use crate::service::clock::now_ms;
use crate::service::cluster;
use crate::service::db::{CatalogEntry, Holding};
use crate::service::localizer::{LocalizeError, LocationInfo};
use crate::service::problem::{Problem, ProblemDoc};
use crate::service::state::AppState;

/// Resolve `rel` under `root`: relative, no `..`, and (symlinks resolved) still inside.
pub fn resolve_under(root: &FsPath, rel: &str) -> Result<PathBuf, Problem> {
    let outside = || {
        Problem::bad_request(
            "path-outside-root",
            format!("{rel:?} is not a folder inside the locations root"),
        )
    };
    let p = FsPath::new(rel);
    if rel.is_empty() || p.is_absolute() || p.components().any(|c| !matches!(c, Component::Normal(_))) {
        return Err(outside());
    }
    let root = root.canonicalize().map_err(|e| {
        if e.kind() == std::io::ErrorKind::NotFound {
            // No root yet (nothing was ever uploaded or put there): no such folder either.
            Problem::unprocessable(
                "invalid-location",
                format!("no folder {rel:?} in the locations root"),
            )
        } else {
            Problem::for_io(&e)
                .unwrap_or_else(|| Problem::internal(format!("locations root {}: {e}", root.display())))
        }
    })?;
    let full = root.join(p).canonicalize().map_err(|_| {
        Problem::unprocessable(
            "invalid-location",
            format!("no folder {rel:?} in the locations root"),
        )
    })?;
    if !full.starts_with(&root) || !full.is_dir() {
        return Err(outside());
    }
    Ok(full)
}

fn location_problem(e: LocalizeError) -> Problem {
    match e {
        LocalizeError::UnknownLocation(n) => Problem::not_found(format!("no location {n:?}")),
        LocalizeError::Location(e) => Problem::unprocessable("invalid-location", e.to_string()),
        LocalizeError::Unavailable(m) => Problem::new(
            StatusCode::NOT_IMPLEMENTED,
            "not-implemented",
            "Not implemented",
            m,
        ),
        e => Problem::internal(e),
    }
}

/// Publish a location's folder to the catalog (see `cluster::publish`), as a problem
/// when it fails.
pub async fn publish_or_problem(state: &AppState, info: &LocationInfo, dir: &FsPath) -> Result<(), Problem> {
    cluster::publish(state, info, dir)
        .await
        .map(|_| ())
        .map_err(Problem::from)
}

/// The cluster's locations (or the one named): the catalog's, what live nodes hold and
/// what this node holds, each with its version and holders.
pub async fn cluster_view(state: &AppState, only: Option<&str>) -> Result<Vec<ClusterLocation>, Problem> {
    let alive_since = now_ms() - state.settings.cluster.node_timeout_ms as i64;
    let local: BTreeMap<String, LocationInfo> = state
        .localizer
        .locations()
        .into_iter()
        .map(|l| (l.name.clone(), l))
        .collect();
    let catalog: BTreeMap<String, CatalogEntry> = state
        .db
        .catalog()
        .await?
        .into_iter()
        .map(|e| (e.name.clone(), e))
        .collect();
    let mut holders: BTreeMap<String, Vec<Holding>> = BTreeMap::new();
    for h in state.db.holdings(alive_since).await? {
        holders.entry(h.name.clone()).or_default().push(h);
    }
    let names: BTreeSet<&String> = local.keys().chain(catalog.keys()).chain(holders.keys()).collect();
    let parse = |json: &str| serde_json::from_str::<LocationInfo>(json).ok();
    let mut out = Vec::new();
    for name in names {
        if only.is_some_and(|o| o != name.as_str()) {
            continue;
        }
        let held = holders.get(name).map(Vec::as_slice).unwrap_or_default();
        let info = local.get(name).cloned().or_else(|| {
            held.iter()
                .find_map(|h| parse(&h.info))
                .or_else(|| catalog.get(name).and_then(|e| e.info.as_deref()).and_then(parse))
                .map(|mut i| {
                    i.ready = false;
                    i
                })
        });
        let info = info.unwrap_or_else(|| LocationInfo {
            name: name.clone(),
            units: String::new(),
            photos: 0,
            triangles: None,
            ready: false,
            geo_referenced: false,
        });
        out.push(ClusterLocation {
            info,
            version: catalog.get(name).and_then(|e| e.version.clone()),
            nodes: held
                .iter()
                .map(|h| LocationHolder {
                    node: h.node_id.clone(),
                    addr: h.addr.clone(),
                    version: (!h.version.is_empty()).then(|| h.version.clone()),
                    this_node: h.node_id == state.cluster.node_id,
                })
                .collect(),
        });
    }
    Ok(out)
}

/// The cluster's locations, with the nodes holding each.
#[utoipa::path(get, operation_id = "locations_list", path = "/v1/locations", tag = "locations",
    responses((status = 200, body = LocationList)), security(("api_key" = [])))]
pub async fn list(State(state): State<AppState>, _caller: Caller) -> Result<Json<LocationList>, Problem> {
    Ok(Json(LocationList {
        items: cluster_view(&state, None).await?,
    }))
}

/// One location.
#[utoipa::path(get, operation_id = "locations_get", path = "/v1/locations/{name}", tag = "locations",
    params(("name" = String, Path, description = "Location name")),
    responses((status = 200, body = ClusterLocation), (status = 404, body = ProblemDoc, content_type = "application/problem+json")),
    security(("api_key" = [])))]
pub async fn show(
    State(state): State<AppState>,
    _caller: Caller,
    PathParam(name): PathParam<String>,
) -> Result<Json<ClusterLocation>, Problem> {
    cluster_view(&state, Some(&name))
        .await?
        .into_iter()
        .next()
        .map(Json)
        .ok_or_else(|| Problem::not_found(format!("no location {name:?}")))
}

/// Query of `POST /v1/locations`.
#[derive(Debug, Default, Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct RegisterQuery {
    /// Uploads: replace an existing location folder (and loaded location) of the same
    /// name; without it such an upload is refused with 409. A folder registration (JSON)
    /// always loads the folder in place of a loaded location of the same name.
    pub replace: Option<bool>,
}

/// Media types of a location archive (the content decides between tar and tar.gz).
const ARCHIVE_TYPES: &[&str] = &[
    "application/x-tar",
    "application/tar",
    "application/gzip",
    "application/x-gzip",
    "application/tar+gzip",
    "application/x-gtar",
    "application/x-compressed-tar",
];

/// Whether the request's body is a location archive.
pub fn is_archive_upload(headers: &HeaderMap) -> bool {
    let mt = headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.split(';').next())
        .map(|v| v.trim().to_ascii_lowercase())
        .unwrap_or_default();
    ARCHIVE_TYPES.contains(&mt.as_str())
}

/// Register (or replace) a location (admin): a folder already under the locations root
/// (JSON `{"path": …}`), or an upload: a tar or tar.gz of a location folder
/// (location.json, mesh, images; at the top or in one top folder), unpacked into
/// `ROOT/NAME` after every entry is checked (only plain relative paths, regular files
/// and folders; size limits) and the result is checked to be a location.
#[utoipa::path(post, operation_id = "locations_register", path = "/v1/locations", tag = "admin", params(RegisterQuery),
    request_body(description = "A folder under the locations root (JSON), or a location folder as a tar archive, plain or gzip-compressed",
        content(
            (RegisterLocation = "application/json"),
            ("application/x-tar"),
            ("application/gzip"),
        )),
    responses(
        (status = 201, body = LocationInfo),
        (status = 400, description = "Bad body, path outside the root, unsafe or damaged archive", body = ProblemDoc, content_type = "application/problem+json"),
        (status = 403, body = ProblemDoc, content_type = "application/problem+json"),
        (status = 409, description = "Upload: a location of that name exists (see replace)", body = ProblemDoc, content_type = "application/problem+json"),
        (status = 413, description = "Upload: body or unpacked archive over the limits", body = ProblemDoc, content_type = "application/problem+json"),
        (status = 422, description = "Not a readable location", body = ProblemDoc, content_type = "application/problem+json"),
    ),
    security(("api_key" = [])))]
pub async fn register(
    State(state): State<AppState>,
    caller: Caller,
    query: Result<Query<RegisterQuery>, QueryRejection>,
    req: Request,
) -> Result<Response, Problem> {
    caller.require_admin()?;
    let Query(query) = query.map_err(|e| Problem::bad_request("invalid-parameter", e.body_text()))?;
    if is_archive_upload(req.headers()) {
        return upload(&state, query.replace.unwrap_or(false), req).await;
    }
    // `replace` says nothing more here: registering a folder always loads it in place of
    // a loaded location of the same name.
    let Json(body) = Json::<RegisterLocation>::from_request(req, &state)
        .await
        .map_err(|e: JsonRejection| Problem::bad_request("invalid-json", e.body_text()))?;
    let _one_at_a_time = state.location_admin.lock().await;
    let root = state.settings.locations_root();
    let dir = resolve_under(&root, &body.path)?;
    let info = cluster::load(&state, dir.clone())
        .await
        .map_err(location_problem)?;
    publish_or_problem(&state, &info, &dir).await?;
    tracing::info!(location = %info.name, dir = %dir.display(), "location registered");
    Ok((StatusCode::CREATED, Json(info)).into_response())
}

fn archive_problem(e: ArchiveError) -> Problem {
    let detail = e.to_string();
    match e {
        ArchiveError::NotAnArchive(_) | ArchiveError::Damaged(_) | ArchiveError::Duplicate { .. } => {
            Problem::bad_request("invalid-archive", detail)
        }
        ArchiveError::UnsafePath { .. } | ArchiveError::UnsupportedEntry { .. } => {
            Problem::bad_request("unsafe-archive-entry", detail)
        }
        ArchiveError::TooLarge { .. } | ArchiveError::Expands { .. } => Problem::new(
            StatusCode::PAYLOAD_TOO_LARGE,
            "archive-too-large",
            "Archive too large",
            detail,
        ),
        ArchiveError::NotALocation(_) => Problem::unprocessable("invalid-location", detail),
        ArchiveError::BadName { .. } => Problem::unprocessable("invalid-location-name", detail),
        ArchiveError::Exists { .. } => {
            Problem::conflict("location-exists", format!("{detail}; pass replace=true"))
        }
        ArchiveError::Io(e) => match &e {
            crate::io::IoError::File { error, .. } => Problem::for_io(error),
            _ => None,
        }
        .unwrap_or_else(|| Problem::internal(e)),
    }
}

/// The upload's body in a file (the archive is read twice), removed when dropped.
struct Spool {
    path: PathBuf,
}

impl Drop for Spool {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// Write the body to a new file under `dir`, refusing it past `limit` bytes. Chunks go
/// to a blocking writer over a small channel, so a slow disk slows the upload instead
/// of filling memory.
async fn spool(body: Body, dir: &FsPath, limit: u64) -> Result<Spool, Problem> {
    use http_body_util::BodyExt;
    use std::io::Write;
    let failed = |path: &FsPath, e: std::io::Error| {
        Problem::for_io(&e).unwrap_or_else(|| Problem::internal(format!("{}: {e}", path.display())))
    };
    std::fs::create_dir_all(dir).map_err(|e| failed(dir, e))?;
    let spool = Spool {
        path: dir.join(format!("location-{:016x}.tar", rand::random::<u64>())),
    };
    let file = std::fs::File::create_new(&spool.path).map_err(|e| failed(&spool.path, e))?;
    let (tx, mut rx) = tokio::sync::mpsc::channel::<Bytes>(8);
    let writer = tokio::task::spawn_blocking(move || -> std::io::Result<()> {
        let mut out = std::io::BufWriter::with_capacity(1 << 20, file);
        while let Some(chunk) = rx.blocking_recv() {
            out.write_all(&chunk)?;
        }
        out.into_inner().map_err(|e| e.into_error())?.sync_all()
    });
    let mut body = body;
    let mut seen = 0u64;
    let received = loop {
        match body.frame().await {
            None => break Ok(()),
            Some(Err(e)) => {
                break Err(Problem::bad_request(
                    "invalid-body",
                    format!("reading the body: {e}"),
                ));
            }
            Some(Ok(frame)) => {
                let Ok(data) = frame.into_data() else { continue };
                seen += data.len() as u64;
                if seen > limit {
                    // What is left is read by the request context (`ReclaimableBody`).
                    break Err(Problem::body_too_large(limit as usize));
                }
                if tx.send(data).await.is_err() {
                    break Ok(()); // the writer failed: its error is below
                }
            }
        }
    };
    drop(tx);
    let written = writer.await.map_err(Problem::internal)?;
    received?;
    written.map_err(|e| failed(&spool.path, e))?;
    Ok(spool)
}

/// `POST /v1/locations` with an archive: spool, unpack and check (staged, invisible),
/// install as `ROOT/NAME`, load; a location that fails to load is removed again (and
/// the folder it replaced put back). Once spooled, the upload runs to the end in its
/// own task: a client that goes away (a cancelled request drops its handler) gets no
/// answer but cannot leave a location served whose folder was rolled back.
async fn upload(state: &AppState, replace: bool, req: Request) -> Result<Response, Problem> {
    let s = &state.settings;
    let archive = spool(
        req.into_body(),
        &s.server.data_dir.join("uploads"),
        s.locations.max_upload_bytes,
    )
    .await?;
    let st = state.clone();
    tokio::spawn(async move { install_upload(&st, replace, archive).await })
        .await
        .map_err(Problem::internal)?
}

async fn install_upload(state: &AppState, replace: bool, archive: Spool) -> Result<Response, Problem> {
    let _one_at_a_time = state.location_admin.lock().await;
    let s = &state.settings;
    let (path, root, opts) = (archive.path.clone(), s.locations_root(), s.archive_options());
    let unpacked = tokio::task::spawn_blocking(move || unpack_location(&path, &root, &opts))
        .await
        .map_err(Problem::internal)?
        .map_err(archive_problem)?;
    drop(archive);
    let name = unpacked.name().to_string();
    let (files, bytes) = unpacked.size();
    let in_catalog = state.db.catalog().await?.iter().any(|e| e.name == name);
    if !replace && (in_catalog || state.localizer.locations().iter().any(|l| l.name == name)) {
        return Err(Problem::conflict(
            "location-exists",
            format!("a location named {name:?} is loaded; pass replace=true"),
        ));
    }
    let installed = tokio::task::spawn_blocking(move || unpacked.install(replace))
        .await
        .map_err(Problem::internal)?
        .map_err(archive_problem)?;
    let dir = installed.path().to_path_buf();
    let replaced = installed.replaced();
    match cluster::load(state, dir.clone()).await {
        Ok(info) => {
            tokio::task::spawn_blocking(move || installed.keep())
                .await
                .map_err(Problem::internal)?
                .map_err(archive_problem)?;
            publish_or_problem(state, &info, &dir).await?;
            tracing::info!(location = %info.name, dir = %dir.display(), files, bytes, replaced,
                "location uploaded and registered");
            Ok((StatusCode::CREATED, Json(info)).into_response())
        }
        Err(e) => {
            tokio::task::spawn_blocking(move || installed.rollback())
                .await
                .map_err(Problem::internal)?
                .map_err(archive_problem)?;
            if replaced {
                // The old folder is back; make sure the loaded location is the old one too.
                if let Err(again) = cluster::load(state, dir.clone()).await {
                    tracing::warn!(location = %name, error = %again, "reloading the replaced location failed");
                }
            }
            Err(location_problem(e))
        }
    }
}

/// Reload a location from its folder (admin).
#[utoipa::path(post, operation_id = "locations_reload", path = "/v1/locations/{name}/reload", tag = "admin",
    params(("name" = String, Path, description = "Location name")),
    responses((status = 200, body = LocationInfo), (status = 404, body = ProblemDoc, content_type = "application/problem+json")),
    security(("api_key" = [])))]
pub async fn reload(
    State(state): State<AppState>,
    caller: Caller,
    PathParam(name): PathParam<String>,
) -> Result<Json<LocationInfo>, Problem> {
    caller.require_admin()?;
    let dir = state
        .location_dirs
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .get(&name)
        .cloned()
        .ok_or_else(|| Problem::not_found(format!("no location {name:?}")))?;
    let _one_at_a_time = state.location_admin.lock().await;
    let info = cluster::load(&state, dir.clone())
        .await
        .map_err(location_problem)?;
    // What changed in the folder is a new version for the whole cluster.
    publish_or_problem(&state, &info, &dir).await?;
    Ok(Json(info))
}

/// Remove a location from the cluster (admin): out of the catalog, unloaded here, and
/// unloaded by every other node when notified. Its files stay on disk.
#[utoipa::path(delete, operation_id = "locations_remove", path = "/v1/locations/{name}", tag = "admin",
    params(("name" = String, Path, description = "Location name")),
    responses((status = 204), (status = 404, body = ProblemDoc, content_type = "application/problem+json")),
    security(("api_key" = [])))]
pub async fn remove(
    State(state): State<AppState>,
    caller: Caller,
    PathParam(name): PathParam<String>,
) -> Result<StatusCode, Problem> {
    caller.require_admin()?;
    let _one_at_a_time = state.location_admin.lock().await;
    let in_catalog = state.db.catalog().await?.iter().any(|e| e.name == name);
    // Out of the catalog first: no node takes a new job for it from now on.
    if in_catalog {
        cluster::unpublish(&state, &name).await?;
    }
    let loc = state.localizer.clone();
    let n = name.clone();
    let unloaded = tokio::task::spawn_blocking(move || loc.remove_location(&n))
        .await
        .map_err(Problem::internal)?;
    match unloaded {
        Ok(()) => {}
        // Held by other nodes only: they unload it when notified.
        Err(LocalizeError::UnknownLocation(_)) if in_catalog => {}
        Err(e) => return Err(location_problem(e)),
    }
    state
        .location_dirs
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .remove(&name);
    let _ = cluster::report(&state).await;
    Ok(StatusCode::NO_CONTENT)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_cannot_escape_the_root() {
        let root = tempfile::tempdir().unwrap();
        std::fs::create_dir_all(root.path().join("a/b")).unwrap();
        let outside = tempfile::tempdir().unwrap();
        std::os::unix::fs::symlink(outside.path(), root.path().join("link")).unwrap();
        assert!(resolve_under(root.path(), "a/b").is_ok());
        for bad in ["../x", "/etc", "a/../../x", "", "link", "./a"] {
            let e = resolve_under(root.path(), bad).unwrap_err();
            assert_eq!(e.code, "path-outside-root", "{bad}");
        }
        assert_eq!(
            resolve_under(root.path(), "nope").unwrap_err().code,
            "invalid-location"
        );
    }
}
