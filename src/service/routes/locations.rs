//! `/v1/locations`: list and show (any caller); register, reload, remove (admin).

use std::path::{Component, Path as FsPath, PathBuf};

use axum::Json;
use axum::extract::rejection::JsonRejection;
use axum::extract::{Path, State};
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};

use crate::service::api::{LocationList, RegisterLocation};
use crate::service::auth::Caller;
use crate::service::localizer::{LocalizeError, LocationInfo};
use crate::service::problem::{Problem, ProblemDoc};
use crate::service::state::{AppState, now_ms};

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
    let root = root
        .canonicalize()
        .map_err(|e| Problem::internal(format!("locations root {}: {e}", root.display())))?;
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

/// Load a location folder through the localizer (off the async runtime) and remember it.
pub async fn load(state: &AppState, dir: PathBuf) -> Result<LocationInfo, LocalizeError> {
    let loc = state.localizer.clone();
    let d = dir.clone();
    let info = tokio::task::spawn_blocking(move || loc.load_location(&d))
        .await
        .map_err(|e| LocalizeError::Internal(format!("loading panicked: {e}")))??;
    state
        .location_dirs
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .insert(info.name.clone(), dir);
    Ok(info)
}

/// The loaded locations.
#[utoipa::path(get, path = "/v1/locations", tag = "locations",
    responses((status = 200, body = LocationList)), security(("api_key" = [])))]
pub async fn list(State(state): State<AppState>, _caller: Caller) -> Json<LocationList> {
    Json(LocationList {
        items: state.localizer.locations(),
    })
}

/// One location.
#[utoipa::path(get, path = "/v1/locations/{name}", tag = "locations",
    params(("name" = String, Path, description = "Location name")),
    responses((status = 200, body = LocationInfo), (status = 404, body = ProblemDoc, content_type = "application/problem+json")),
    security(("api_key" = [])))]
pub async fn show(
    State(state): State<AppState>,
    _caller: Caller,
    Path(name): Path<String>,
) -> Result<Json<LocationInfo>, Problem> {
    state
        .localizer
        .locations()
        .into_iter()
        .find(|l| l.name == name)
        .map(Json)
        .ok_or_else(|| Problem::not_found(format!("no location {name:?}")))
}

/// Register (or replace) a location from a folder under the locations root (admin).
#[utoipa::path(post, path = "/v1/locations", tag = "admin", request_body = RegisterLocation,
    responses(
        (status = 201, body = LocationInfo),
        (status = 400, description = "Bad body, or path outside the root", body = ProblemDoc, content_type = "application/problem+json"),
        (status = 403, body = ProblemDoc, content_type = "application/problem+json"),
        (status = 422, description = "Not a readable location", body = ProblemDoc, content_type = "application/problem+json"),
    ),
    security(("api_key" = [])))]
pub async fn register(
    State(state): State<AppState>,
    caller: Caller,
    body: Result<Json<RegisterLocation>, JsonRejection>,
) -> Result<Response, Problem> {
    caller.require_admin()?;
    let Json(body) = body.map_err(|e| Problem::bad_request("invalid-json", e.body_text()))?;
    let root = state.settings.locations_root();
    let dir = resolve_under(&root, &body.path)?;
    let info = load(&state, dir.clone()).await.map_err(location_problem)?;
    state
        .db
        .save_location(&info.name, &dir.to_string_lossy(), now_ms())
        .await?;
    tracing::info!(location = %info.name, dir = %dir.display(), "location registered");
    Ok((StatusCode::CREATED, Json(info)).into_response())
}

/// Reload a location from its folder (admin).
#[utoipa::path(post, path = "/v1/locations/{name}/reload", tag = "admin",
    params(("name" = String, Path, description = "Location name")),
    responses((status = 200, body = LocationInfo), (status = 404, body = ProblemDoc, content_type = "application/problem+json")),
    security(("api_key" = [])))]
pub async fn reload(
    State(state): State<AppState>,
    caller: Caller,
    Path(name): Path<String>,
) -> Result<Json<LocationInfo>, Problem> {
    caller.require_admin()?;
    let dir = state
        .location_dirs
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .get(&name)
        .cloned()
        .ok_or_else(|| Problem::not_found(format!("no location {name:?}")))?;
    let info = load(&state, dir).await.map_err(location_problem)?;
    Ok(Json(info))
}

/// Unload a location (admin). Its files stay on disk.
#[utoipa::path(delete, path = "/v1/locations/{name}", tag = "admin",
    params(("name" = String, Path, description = "Location name")),
    responses((status = 204), (status = 404, body = ProblemDoc, content_type = "application/problem+json")),
    security(("api_key" = [])))]
pub async fn remove(
    State(state): State<AppState>,
    caller: Caller,
    Path(name): Path<String>,
) -> Result<StatusCode, Problem> {
    caller.require_admin()?;
    let loc = state.localizer.clone();
    let n = name.clone();
    tokio::task::spawn_blocking(move || loc.remove_location(&n))
        .await
        .map_err(Problem::internal)?
        .map_err(location_problem)?;
    state
        .location_dirs
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .remove(&name);
    state.db.delete_location(&name).await?;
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
