//! `/v1/locations/{name}/scene`, `…/mesh.ply`, `…/thumbnail.jpg`: what the web
//! page draws a location with (see [`crate::service::assets`]).

use std::sync::Arc;

use super::PathParam;
use axum::extract::State;
use axum::http::{HeaderMap, header};
use axum::response::Response;
use axum::routing::get;
use axum::{Extension, Json, Router};

use crate::service::assets::{AssetError, AssetOptions, LocationAssets, Prepared, SceneDoc};
use crate::service::auth::Caller;
use crate::service::conditional;
use crate::service::problem::{Problem, ProblemDoc};
use crate::service::state::AppState;

/// The routes, with their own asset cache (one per server).
pub fn routes(options: AssetOptions) -> Router<AppState> {
    Router::new()
        .route("/v1/locations/{name}/scene", get(scene))
        .route("/v1/locations/{name}/mesh.ply", get(mesh_ply))
        .route("/v1/locations/{name}/thumbnail.jpg", get(thumbnail))
        .layer(Extension(Arc::new(LocationAssets::new(options))))
}

fn asset_problem(e: AssetError) -> Problem {
    match e {
        AssetError::UnknownLocation(n) => Problem::not_found(format!("no location {n:?}")),
        e @ AssetError::NoThumbnail { .. } => Problem::not_found(e.to_string()),
        AssetError::Location(m) => Problem::unprocessable("invalid-location", m),
    }
}

/// The prepared assets of a loaded location (computed off the async runtime).
async fn prepared(
    state: &AppState,
    assets: &Arc<LocationAssets>,
    name: &str,
) -> Result<Arc<Prepared>, Problem> {
    let dir = state
        .location_dirs
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .get(name)
        .cloned()
        .ok_or_else(|| asset_problem(AssetError::UnknownLocation(name.into())))?;
    let assets = assets.clone();
    tokio::task::spawn_blocking(move || assets.get(&dir))
        .await
        .map_err(Problem::internal)?
        .map_err(asset_problem)
}

/// The revalidation the page relies on: the assets change when a location is
/// reloaded, so the browser asks again each time (the answer is cached here).
/// A location's scene for the 3D view: support cameras, frame, mesh sizes.
#[utoipa::path(get, operation_id = "locations_scene", path = "/v1/locations/{name}/scene", tag = "locations",
    params(("name" = String, Path, description = "Location name"), ("If-None-Match" = Option<String>, Header, description = "ETags the client holds: 304 when one is the content's")),
    responses(
        (status = 200, body = SceneDoc, headers(("ETag" = String, description = "Strong validator of the content"))),
        (status = 304, description = "Not modified: the If-None-Match names this ETag"),
        (status = 404, body = ProblemDoc, content_type = "application/problem+json"),
        (status = 422, description = "The location's folder cannot be read", body = ProblemDoc, content_type = "application/problem+json"),
    ),
    security(("api_key" = [])))]
pub async fn scene(
    State(state): State<AppState>,
    Extension(assets): Extension<Arc<LocationAssets>>,
    _caller: Caller,
    headers: HeaderMap,
    PathParam(name): PathParam<String>,
) -> Result<Response, Problem> {
    let p = prepared(&state, &assets, &name).await?;
    Ok(conditional::respond(
        &headers,
        &p.scene_etag,
        &[],
        Json(p.scene.clone()),
    ))
}

/// The location's mesh decimated for a browser: binary little-endian PLY, f32
/// vertices about the scene's `origin`, u32 triangles.
#[utoipa::path(get, operation_id = "locations_mesh", path = "/v1/locations/{name}/mesh.ply", tag = "locations",
    params(("name" = String, Path, description = "Location name"), ("If-None-Match" = Option<String>, Header, description = "ETags the client holds: 304 when one is the content's")),
    responses(
        (status = 200, description = "Binary PLY (gzip-encoded when Accept-Encoding takes it)", content_type = "application/octet-stream", headers(("ETag" = String, description = "Strong validator of this encoding of the content"))),
        (status = 304, description = "Not modified: the If-None-Match names this ETag"),
        (status = 404, body = ProblemDoc, content_type = "application/problem+json"),
        (status = 422, description = "The location's folder cannot be read", body = ProblemDoc, content_type = "application/problem+json"),
    ),
    security(("api_key" = [])))]
pub async fn mesh_ply(
    State(state): State<AppState>,
    Extension(assets): Extension<Arc<LocationAssets>>,
    _caller: Caller,
    headers: HeaderMap,
    PathParam(name): PathParam<String>,
) -> Result<Response, Problem> {
    let p = prepared(&state, &assets, &name).await?;
    // The compressed copy made once with the mesh (the router's gzip layer leaves an
    // answer that has a Content-Encoding alone).
    let mut res = if conditional::accepts_gzip(&headers) {
        conditional::respond(
            &headers,
            &p.mesh_gzip_etag,
            &[
                (header::CONTENT_TYPE, "application/octet-stream"),
                (header::CONTENT_ENCODING, "gzip"),
            ],
            p.mesh_ply_gzip.clone(),
        )
    } else {
        conditional::respond(
            &headers,
            &p.mesh_etag,
            &[(header::CONTENT_TYPE, "application/octet-stream")],
            p.mesh_ply.clone(),
        )
    };
    res.headers_mut().insert(
        header::VARY,
        axum::http::HeaderValue::from_static("accept-encoding"),
    );
    Ok(res)
}

/// A JPEG of the location's first support photo, at most 320 px a side.
#[utoipa::path(get, operation_id = "locations_thumbnail", path = "/v1/locations/{name}/thumbnail.jpg", tag = "locations",
    params(("name" = String, Path, description = "Location name"), ("If-None-Match" = Option<String>, Header, description = "ETags the client holds: 304 when one is the content's")),
    responses(
        (status = 200, description = "JPEG", content_type = "image/jpeg", headers(("ETag" = String, description = "Strong validator of the content"))),
        (status = 304, description = "Not modified: the If-None-Match names this ETag"),
        (status = 404, description = "No such location, or no photo to show", body = ProblemDoc, content_type = "application/problem+json"),
    ),
    security(("api_key" = [])))]
pub async fn thumbnail(
    State(state): State<AppState>,
    Extension(assets): Extension<Arc<LocationAssets>>,
    _caller: Caller,
    headers: HeaderMap,
    PathParam(name): PathParam<String>,
) -> Result<Response, Problem> {
    let p = prepared(&state, &assets, &name).await?;
    let (Some(jpeg), Some(etag)) = (p.thumbnail.clone(), p.thumbnail_etag.as_deref()) else {
        return Err(asset_problem(AssetError::NoThumbnail { name }));
    };
    Ok(conditional::respond(
        &headers,
        etag,
        &[(header::CONTENT_TYPE, "image/jpeg")],
        jpeg,
    ))
}
