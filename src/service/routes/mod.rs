//! The HTTP surface: routes, the OpenAPI document, operational endpoints and
//! the per-request middleware (request id, body-size check, timeout, metrics,
//! access log).

pub mod localizations;
pub mod locations;
pub mod openapi;
pub mod viewer;
pub mod web;

use std::time::{Duration, Instant};

use axum::Json;
use axum::Router;
use axum::extract::{DefaultBodyLimit, MatchedPath, Request, State};
use axum::http::{HeaderMap, HeaderValue, Method, StatusCode, header};
use axum::middleware::{self, Next};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use tower_http::compression::CompressionLayer;
use tower_http::cors::{AllowOrigin, Any, CorsLayer};
use tracing::Instrument;
use utoipa::OpenApi;
use utoipa::openapi::security::{HttpAuthScheme, HttpBuilder, SecurityScheme};

use super::api::{Health, Readiness};
use super::problem::{Problem, ProblemDoc, REQUEST_ID};
use super::state::AppState;

#[derive(OpenApi)]
#[openapi(
    info(title = "GAIL localization service", description = "Localize photographs on 3D models of real places."),
    paths(
        localizations::submit,
        localizations::list_jobs,
        localizations::get_job,
        localizations::cancel_job,
        localizations::overlay,
        localizations::promote,
        locations::list,
        locations::show,
        locations::register,
        locations::reload,
        locations::remove,
        viewer::scene,
        viewer::mesh_ply,
        viewer::thumbnail,
        web::index,
        healthz,
        readyz,
        metrics_text,
    ),
    components(schemas(super::problem::ProblemDoc)),
    modifiers(&SecurityAddon)
)]
pub struct ApiDoc;

struct SecurityAddon;

impl utoipa::Modify for SecurityAddon {
    fn modify(&self, openapi: &mut utoipa::openapi::OpenApi) {
        let components = openapi.components.get_or_insert_with(Default::default);
        components.add_security_scheme(
            "api_key",
            SecurityScheme::Http(HttpBuilder::new().scheme(HttpAuthScheme::Bearer).build()),
        );
    }
}

pub fn router(state: AppState) -> Router {
    let s = &state.settings;
    let cors = cors_layer(&s.cors.allowed_origins, s.cors.max_age_seconds);
    Router::new()
        .route(
            "/v1/localizations",
            post(localizations::submit).get(localizations::list_jobs),
        )
        .route(
            "/v1/localizations/{id}",
            get(localizations::get_job).delete(localizations::cancel_job),
        )
        .route("/v1/localizations/{id}/overlay.png", get(localizations::overlay))
        .route("/v1/localizations/{id}/promote", post(localizations::promote))
        .route("/v1/locations", get(locations::list).post(locations::register))
        .route(
            "/v1/locations/{name}",
            get(locations::show).delete(locations::remove),
        )
        .route("/v1/locations/{name}/reload", post(locations::reload))
        .route("/healthz", get(healthz))
        .route("/readyz", get(readyz))
        .route("/metrics", get(metrics_text))
        .route("/openapi.json", get(openapi_json))
        .route("/v1/openapi.json", get(openapi_json))
        .merge(viewer::routes(Default::default()))
        .merge(web::routes())
        .fallback(not_found)
        .method_not_allowed_fallback(method_not_allowed)
        .layer(DefaultBodyLimit::max(s.server.max_body_bytes))
        .layer(middleware::from_fn_with_state(state.clone(), request_context))
        // Outside the request context, so that its own answers (413 on the declared
        // length, the timeout's 503, anonymous mode's 403) carry CORS headers too: a
        // page on an allowed origin reads why, instead of an opaque network error.
        .layer(cors)
        // gzip for whoever asks (Accept-Encoding): the page's script, the scene, the
        // mesh, the JSON. Not images (already compressed: tower-http's default
        // predicate leaves image/* alone) nor bodies under 32 bytes.
        .layer(CompressionLayer::new().gzip(true))
        .with_state(state)
}

fn cors_layer(origins: &[String], max_age: u64) -> CorsLayer {
    let base = CorsLayer::new()
        .allow_methods([Method::GET, Method::POST, Method::DELETE])
        .allow_headers([
            header::AUTHORIZATION,
            header::CONTENT_TYPE,
            header::HeaderName::from_static("idempotency-key"),
            header::HeaderName::from_static("x-api-key"),
            header::HeaderName::from_static("x-request-id"),
        ])
        .expose_headers([
            header::LOCATION,
            header::RETRY_AFTER,
            header::HeaderName::from_static("x-request-id"),
        ])
        .max_age(Duration::from_secs(max_age));
    if origins.iter().any(|o| o == "*") {
        base.allow_origin(Any)
    } else {
        let list: Vec<HeaderValue> = origins.iter().filter_map(|o| o.parse().ok()).collect();
        base.allow_origin(AllowOrigin::list(list))
    }
}

fn valid_request_id(v: &HeaderValue) -> Option<String> {
    let s = v.to_str().ok()?;
    (!s.is_empty()
        && s.len() <= 64
        && s.bytes()
            .all(|b| b.is_ascii_alphanumeric() || b"-_.:".contains(&b)))
    .then(|| s.to_string())
}

/// Request id (the client's `X-Request-Id` if sane, else a new one) in logs, problem
/// documents and the response; the body-size check on `Content-Length`; the timeout;
/// request metrics and the access log.
async fn request_context(State(state): State<AppState>, req: Request, next: Next) -> Response {
    let id = req
        .headers()
        .get("x-request-id")
        .and_then(valid_request_id)
        .unwrap_or_else(|| format!("{:016x}", rand::random::<u64>()));
    let method = req.method().clone();
    let route = req
        .extensions()
        .get::<MatchedPath>()
        .map(|m| m.as_str().to_string())
        .unwrap_or_else(|| "unmatched".into());
    let span = tracing::info_span!("request", request_id = %id, method = %method, path = %req.uri().path());
    let start = Instant::now();
    // A location upload has its own body and time limits (archives are big).
    let upload = req.method() == Method::POST
        && req.uri().path() == "/v1/locations"
        && locations::is_archive_upload(req.headers());
    let s = &state.settings;
    let (limit, timeout) = if upload {
        (
            s.locations.max_upload_bytes as usize,
            s.locations.upload_timeout_seconds,
        )
    } else {
        (s.server.max_body_bytes, s.server.request_timeout_seconds)
    };
    let timeout = Duration::from_secs(timeout);
    let too_large = req
        .headers()
        .get(header::CONTENT_LENGTH)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.parse::<u64>().ok())
        .is_some_and(|n| n > limit as u64);
    let refused = if state.auth.anonymous() {
        super::auth::check_anonymous_request(req.headers(), &s.cors.allowed_origins).err()
    } else {
        None
    };
    let mut res = REQUEST_ID
        .scope(id.clone(), async move {
            if let Some(problem) = refused {
                drain(req.into_body()).await;
                return problem.into_response();
            }
            if too_large {
                drain(req.into_body()).await;
                return Problem::body_too_large(limit).into_response();
            }
            let (parts, body) = req.into_parts();
            let body = ReclaimableBody::new(body);
            let req = Request::from_parts(parts, axum::body::Body::new(body.clone()));
            let res = match tokio::time::timeout(timeout, next.run(req)).await {
                Ok(r) => r,
                Err(_) => Problem::unavailable(
                    "request-timeout",
                    format!("the request was not answered within {} s", timeout.as_secs()),
                )
                .retry_after(1)
                .into_response(),
            };
            body.drain_rest().await;
            res
        })
        .instrument(span.clone())
        .await;
    if let Ok(v) = HeaderValue::from_str(&id) {
        res.headers_mut().insert("x-request-id", v);
    }
    let status = res.status().as_u16();
    let secs = start.elapsed().as_secs_f64();
    metrics::counter!("gail_http_requests_total", "method" => method_label(&method), "route" => route.clone(),
        "status" => status.to_string())
    .increment(1);
    metrics::histogram!("gail_http_request_seconds", "route" => route.clone()).record(secs);
    let ms = (secs * 1000.0) as u64;
    // Probes come every few seconds: their lines only at debug.
    if matches!(route.as_str(), "/healthz" | "/readyz") {
        span.in_scope(|| tracing::debug!(status, ms, "request"));
    } else {
        span.in_scope(|| tracing::info!(status, ms, "request"));
    }
    res
}

/// A request's method as a metric label: the standard methods by name, anything else
/// "other" (a method is any token the client likes, and each label value is a series
/// kept for the life of the process).
fn method_label(m: &Method) -> &'static str {
    match *m {
        Method::GET => "GET",
        Method::HEAD => "HEAD",
        Method::POST => "POST",
        Method::PUT => "PUT",
        Method::DELETE => "DELETE",
        Method::PATCH => "PATCH",
        Method::OPTIONS => "OPTIONS",
        Method::CONNECT => "CONNECT",
        Method::TRACE => "TRACE",
        _ => "other",
    }
}

/// A request body the middleware takes back once the handler is done, to read what the
/// handler left (an answer given before the body's end: a bad form field, a bad query).
///
/// Why: hyper closes a connection whose request body was not read to its end, after
/// sending the answer without `Connection: close`. A client that put the connection back
/// in its pool and sends its next request on it meets the close: a reset, not an answer.
/// Reading the rest (bounded by [`drain`]) keeps the connection usable.
#[derive(Clone)]
struct ReclaimableBody(std::sync::Arc<std::sync::Mutex<Option<axum::body::Body>>>);

impl ReclaimableBody {
    fn new(body: axum::body::Body) -> Self {
        Self(std::sync::Arc::new(std::sync::Mutex::new(Some(body))))
    }

    /// Take the body back and read what is left of it (nothing when the handler read it all).
    async fn drain_rest(&self) {
        let rest = self.0.lock().unwrap_or_else(|e| e.into_inner()).take();
        if let Some(body) = rest.filter(|b| !hyper::body::Body::is_end_stream(b)) {
            drain(body).await;
        }
    }
}

impl hyper::body::Body for ReclaimableBody {
    type Data = axum::body::Bytes;
    type Error = axum::Error;

    fn poll_frame(
        self: std::pin::Pin<&mut Self>,
        cx: &mut std::task::Context<'_>,
    ) -> std::task::Poll<Option<Result<hyper::body::Frame<Self::Data>, Self::Error>>> {
        let mut body = self.0.lock().unwrap_or_else(|e| e.into_inner());
        match body.as_mut() {
            Some(b) => std::pin::Pin::new(b).poll_frame(cx),
            None => std::task::Poll::Ready(None),
        }
    }

    fn is_end_stream(&self) -> bool {
        self.0
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .as_ref()
            .is_none_or(hyper::body::Body::is_end_stream)
    }

    fn size_hint(&self) -> hyper::body::SizeHint {
        self.0
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .as_ref()
            .map(hyper::body::Body::size_hint)
            .unwrap_or_else(|| hyper::body::SizeHint::with_exact(0))
    }
}

/// Most bytes of a refused body read (and discarded) before answering.
const DRAIN_MAX: usize = 64 << 20;

/// Read and discard what is left of a refused body (bounded in size and time), so that
/// a client still sending reads the answer instead of a reset connection.
async fn drain(mut body: axum::body::Body) {
    use http_body_util::BodyExt;
    let mut seen = 0usize;
    let _ = tokio::time::timeout(Duration::from_secs(5), async {
        while let Some(Ok(frame)) = body.frame().await {
            if let Some(d) = frame.data_ref() {
                seen += d.len();
                if seen > DRAIN_MAX {
                    break;
                }
            }
        }
    })
    .await;
}

/// The whole body, or 413 past `limit` bytes.
pub async fn read_limited(mut body: axum::body::Body, limit: usize) -> Result<axum::body::Bytes, Problem> {
    use http_body_util::BodyExt;
    let mut buf: Vec<u8> = Vec::new();
    while let Some(frame) = body.frame().await {
        let frame =
            frame.map_err(|e| Problem::bad_request("invalid-body", format!("reading the body: {e}")))?;
        if let Ok(data) = frame.into_data() {
            if buf.len() + data.len() > limit {
                // What is left is read by the request context (`ReclaimableBody`).
                return Err(Problem::body_too_large(limit));
            }
            buf.extend_from_slice(&data);
        }
    }
    Ok(buf.into())
}

async fn not_found(req: Request) -> Problem {
    Problem::not_found(format!("no route {}", req.uri().path()))
}

async fn method_not_allowed(req: Request) -> Problem {
    Problem::new(
        StatusCode::METHOD_NOT_ALLOWED,
        "method-not-allowed",
        "Method not allowed",
        format!("{} is not allowed on {}", req.method(), req.uri().path()),
    )
}

/// Liveness: the process answers.
#[utoipa::path(get, operation_id = "operations_healthz", path = "/healthz", tag = "operations", responses((status = 200, body = Health)))]
pub async fn healthz() -> Json<Health> {
    Json(Health { status: "ok".into() })
}

/// Readiness: database reachable and writable, photo store writable, the locations
/// there were at start loaded (`loading` names what is still loading), pipeline present.
#[utoipa::path(get, operation_id = "operations_readyz", path = "/readyz", tag = "operations",
    responses((status = 200, body = Readiness), (status = 503, description = "Not ready", body = Readiness)))]
pub async fn readyz(State(state): State<AppState>) -> Response {
    let probe = Duration::from_secs(3);
    let database = tokio::time::timeout(probe, async {
        state.db.ping().await?;
        state
            .db
            .probe_write(&state.instance_id, super::clock::now_ms())
            .await
    })
    .await
    .is_ok_and(|r| r.is_ok());
    let photos = state.photos.clone();
    let instance = state.instance_id.clone();
    let storage = tokio::time::timeout(
        probe,
        tokio::task::spawn_blocking(move || photos.probe_write(&instance)),
    )
    .await
    .is_ok_and(|r| r.is_ok_and(|w| w.is_ok()));
    let locations = state.localizer.locations().len();
    let pipeline = state.localizer.can_localize();
    let loaded = state.cluster.initial_load_done();
    let loading = state.cluster.loading();
    let ready = database && storage && locations > 0 && pipeline && loaded && !state.is_stopping();
    let status = if ready {
        StatusCode::OK
    } else {
        StatusCode::SERVICE_UNAVAILABLE
    };
    (
        status,
        Json(Readiness {
            ready,
            database,
            storage,
            locations,
            pipeline,
            loaded,
            loading,
            failed: state.cluster.failed(),
        }),
    )
        .into_response()
}

/// Prometheus metrics (text exposition format): the recorder's, each with its HELP text
/// (`exposition::CATALOG`), then the process metrics (`exposition::process_metrics`).
#[utoipa::path(get, operation_id = "operations_metrics", path = "/metrics", tag = "operations",
    responses(
        (status = 200, description = "Prometheus text format", content_type = "text/plain"),
        (status = 401, description = "With server.metrics_require_admin: no valid key", body = ProblemDoc, content_type = "application/problem+json"),
        (status = 403, description = "With server.metrics_require_admin: not an admin key", body = ProblemDoc, content_type = "application/problem+json"),
    ))]
pub async fn metrics_text(State(state): State<AppState>, headers: HeaderMap) -> Result<Response, Problem> {
    if state.settings.server.metrics_require_admin {
        state.auth.authenticate(&headers)?.require_admin()?;
    }
    if let Ok(counts) = state.db.count_by_state().await {
        for st in ["queued", "running", "done", "failed", "cancelled"] {
            let n = counts.iter().find(|(s, _)| s == st).map_or(0, |(_, n)| *n);
            metrics::gauge!("gail_queue_jobs", "state" => st).set(n as f64);
        }
        let queued = counts.iter().find(|(s, _)| s == "queued").map_or(0, |(_, n)| *n);
        metrics::gauge!("gail_queue_depth").set(queued as f64);
    }
    metrics::gauge!("gail_locations_loaded").set(state.localizer.locations().len() as f64);
    let held = state.leased_jobs.lock().unwrap_or_else(|e| e.into_inner()).len();
    metrics::gauge!("gail_worker_jobs").set(held as f64);
    let mut text = state.metrics.render();
    if !text.is_empty() && !text.ends_with('\n') {
        text.push('\n');
    }
    text.push_str(&super::exposition::process_metrics());
    Ok((
        [(header::CONTENT_TYPE, "text/plain; version=0.0.4; charset=utf-8")],
        text,
    )
        .into_response())
}

/// The OpenAPI document, as this server is configured (`openapi::served`).
async fn openapi_json(State(state): State<AppState>) -> Response {
    Json(openapi::served(&state)).into_response()
}

/// A path parameter, like axum's `Path`, whose rejection (a segment that is not
/// UTF-8 once percent-decoded, or does not parse) is a problem document, not
/// axum's plain text.
pub struct PathParam<T>(pub T);

impl<S, T> axum::extract::FromRequestParts<S> for PathParam<T>
where
    S: Send + Sync,
    T: serde::de::DeserializeOwned + Send,
{
    type Rejection = Problem;

    async fn from_request_parts(parts: &mut axum::http::request::Parts, state: &S) -> Result<Self, Problem> {
        match axum::extract::Path::<T>::from_request_parts(parts, state).await {
            Ok(axum::extract::Path(v)) => Ok(PathParam(v)),
            Err(e) => Err(Problem::bad_request("invalid-path", e.body_text())),
        }
    }
}
