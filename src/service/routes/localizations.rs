//! `/v1/localizations`: submit, read, list, cancel, overlay, promote.

use std::sync::Arc;
use std::time::{Duration, Instant};

use super::PathParam;
use axum::Json;
use axum::body::{Body, Bytes};
use axum::extract::rejection::QueryRejection;
use axum::extract::{FromRequest, Multipart, Query, Request, State};
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::Deserialize;

use crate::engine::result::LocalizationResult;
use crate::service::api::{JobDoc, JobPage, LocationList};
use crate::service::auth::Caller;
use crate::service::clock::now_ms;
use crate::service::cluster;
use crate::service::db::{HintRecord, Inserted, JobFilter, JobRecord, JobState, NewJob, QueueBounds};
use crate::service::photo::{PhotoError, PhotoInfo, probe, sha256_hex};
use crate::service::problem::{Problem, ProblemDoc};
use crate::service::state::{AppState, is_job_id, new_job_id};
use crate::service::webhook::check_callback_url;

/// Query parameters of a submission. With a raw image body the job's fields
/// come from here; with multipart they come from the form.
#[derive(Debug, Default, Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct SubmitQuery {
    /// Answer `200` with the result if the job ends within this many seconds
    /// (bounded by `api.max_wait_seconds`); else `202` as without it.
    pub wait: Option<u64>,
    pub location: Option<String>,
    pub focal_px: Option<f64>,
    /// Where the photo was taken, WGS 84 degrees (with `hint_longitude` and
    /// `hint_radius_m`): only geo-referenced locations within the radius are
    /// searched, and a camera found farther away is refused.
    #[param(minimum = -90.0, maximum = 90.0)]
    pub hint_latitude: Option<f64>,
    #[param(minimum = -180.0, maximum = 180.0)]
    pub hint_longitude: Option<f64>,
    /// The hint's radius in metres (the phone's position accuracy, or more).
    #[param(exclusive_minimum = 0.0)]
    pub hint_radius_m: Option<f64>,
    pub client_ref: Option<String>,
    pub callback_url: Option<String>,
}

#[derive(Debug, Default)]
struct Fields {
    image: Option<Bytes>,
    declared_type: Option<String>,
    location: Option<String>,
    focal_px: Option<f64>,
    hint_latitude: Option<f64>,
    hint_longitude: Option<f64>,
    hint_radius_m: Option<f64>,
    client_ref: Option<String>,
    callback_url: Option<String>,
}

const MAX_TEXT: usize = 2048;

fn text_field(name: &str, bytes: &[u8]) -> Result<String, Problem> {
    if bytes.len() > MAX_TEXT {
        return Err(Problem::bad_request(
            "invalid-field",
            format!("field {name:?} is longer than {MAX_TEXT} bytes"),
        ));
    }
    let s = std::str::from_utf8(bytes)
        .map_err(|_| Problem::bad_request("invalid-field", format!("field {name:?} is not UTF-8")))?
        .trim()
        .to_string();
    Ok(s)
}

fn parse_focal(s: &str) -> Result<f64, Problem> {
    s.parse::<f64>()
        .ok()
        .filter(|f| f.is_finite() && *f > 0.0)
        .ok_or_else(|| Problem::bad_request("invalid-field", "focal_px must be a positive number of pixels"))
}

fn parse_number(name: &str, s: &str) -> Result<f64, Problem> {
    s.parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| Problem::bad_request("invalid-field", format!("{name} must be a number, not {s:?}")))
}

/// The position hint of a submission: the three fields together or none;
/// checked as the engine checks a hint (latitude within ±90°, longitude
/// within ±180°, a positive radius).
fn parse_hint(
    latitude: Option<f64>,
    longitude: Option<f64>,
    radius_m: Option<f64>,
) -> Result<Option<HintRecord>, Problem> {
    match (latitude, longitude, radius_m) {
        (None, None, None) => Ok(None),
        (Some(lat), Some(lon), Some(radius)) => {
            let h = crate::engine::pipeline::PositionHint::new(lat, lon, radius)
                .map_err(|why| Problem::bad_request("invalid-hint", why))?;
            Ok(Some(HintRecord {
                latitude_deg: h.latitude_deg,
                longitude_deg: h.longitude_deg,
                radius_m: h.radius_m,
            }))
        }
        _ => Err(Problem::bad_request(
            "invalid-hint",
            "a position hint needs all three of hint_latitude, hint_longitude and hint_radius_m",
        )),
    }
}

fn multipart_error(e: axum::extract::multipart::MultipartError, limit: usize) -> Problem {
    if e.status() == StatusCode::PAYLOAD_TOO_LARGE {
        Problem::body_too_large(limit)
    } else {
        Problem::bad_request(
            "invalid-multipart",
            format!("the multipart body cannot be read: {}", e.body_text()),
        )
    }
}

async fn read_multipart(state: &AppState, req: Request) -> Result<Fields, Problem> {
    let limit = state.settings.server.max_body_bytes;
    let mut mp = Multipart::from_request(req, state)
        .await
        .map_err(|e| Problem::bad_request("invalid-multipart", e.body_text()))?;
    let mut f = Fields::default();
    while let Some(field) = mp.next_field().await.map_err(|e| multipart_error(e, limit))? {
        let name = field.name().unwrap_or_default().to_string();
        let ctype = field.content_type().map(str::to_string);
        let data = field.bytes().await.map_err(|e| multipart_error(e, limit))?;
        match name.as_str() {
            "image" => {
                f.image = Some(data);
                f.declared_type = ctype;
            }
            "location" => f.location = Some(text_field(&name, &data)?),
            "focal_px" => f.focal_px = Some(parse_focal(&text_field(&name, &data)?)?),
            "hint_latitude" => f.hint_latitude = Some(parse_number(&name, &text_field(&name, &data)?)?),
            "hint_longitude" => f.hint_longitude = Some(parse_number(&name, &text_field(&name, &data)?)?),
            "hint_radius_m" => f.hint_radius_m = Some(parse_number(&name, &text_field(&name, &data)?)?),
            "client_ref" => f.client_ref = Some(text_field(&name, &data)?),
            "callback_url" => f.callback_url = Some(text_field(&name, &data)?),
            other => {
                return Err(Problem::bad_request(
                    "unknown-field",
                    format!(
                        "unknown form field {other:?} (expected image, location, focal_px, hint_latitude, hint_longitude, hint_radius_m, client_ref, callback_url)"
                    ),
                ));
            }
        }
    }
    Ok(f)
}

/// A photo the workers can decode: within the size limits (30000 px a side,
/// `api.max_image_pixels`) and the decoding budget (`jobs.decode_budget_megabytes`),
/// judged from the header as the decoder reads it.
fn admit_photo(image: &[u8], options: &crate::io::image::PhotoOptions) -> Result<(), Problem> {
    use crate::io::IoError;
    match crate::io::image::decode_cost(image, options) {
        Ok(cost) if cost.grey_bytes > options.max_decode_bytes => Err(Problem::unprocessable(
            "image-too-large",
            format!(
                "the image is {} × {} pixels; decoding it would take about {} MB, over this server's \
                 budget of {} MB a photo",
                cost.width,
                cost.height,
                cost.grey_bytes.div_ceil(1 << 20),
                options.max_decode_bytes >> 20
            ),
        )),
        Ok(_) => Ok(()),
        Err(IoError::ImageTooLarge {
            width,
            height,
            max_side,
            max_pixels,
        }) => Err(Problem::unprocessable(
            "image-too-large",
            format!(
                "the image is {width} × {height} pixels; the limit is {max_side} pixels a side and \
                 {max_pixels} pixels"
            ),
        )),
        Err(e) => Err(Problem::unprocessable("invalid-image", e.to_string())),
    }
}

/// A field of the job given in the query, merged into the form's: taken when the form
/// lacks it, refused (422 conflicting-fields) when the form says otherwise.
fn merge_field<T: PartialEq>(name: &str, form: &mut Option<T>, query: Option<T>) -> Result<(), Problem> {
    match (form.as_ref(), query) {
        (_, None) => Ok(()),
        (None, Some(q)) => {
            *form = Some(q);
            Ok(())
        }
        (Some(f), Some(q)) if *f == q => Ok(()),
        (Some(_), Some(_)) => Err(Problem::unprocessable(
            "conflicting-fields",
            format!("{name} is given both as a form field and in the query, with different values"),
        )),
    }
}

fn media_type(headers: &HeaderMap) -> String {
    headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.split(';').next())
        .map(|v| v.trim().to_ascii_lowercase())
        .unwrap_or_default()
}

/// A submission as its request states it (the form and the query merged), with every
/// check that needs only the request and the settings passed: what [`submit`] then
/// admits against the cluster and the queue.
struct SubmitForm {
    image: Bytes,
    info: PhotoInfo,
    location: Option<String>,
    focal_px: Option<f64>,
    hint: Option<HintRecord>,
    client_ref: Option<String>,
    callback_url: Option<String>,
    idempotency_key: Option<String>,
}

impl SubmitForm {
    /// Read and check the request: its Idempotency-Key, body (multipart or a raw photo),
    /// the query's fields merged in, the photo (type, size, decoding budget), the
    /// reference, callback and position hint.
    async fn read(state: &AppState, query: &SubmitQuery, req: Request) -> Result<Self, Problem> {
        let headers = req.headers().clone();
        let idempotency_key = match headers.get("idempotency-key") {
            None => None,
            Some(v) => {
                let k = v.to_str().map(str::trim).unwrap_or_default();
                if k.is_empty() || k.len() > 200 {
                    return Err(Problem::bad_request(
                        "invalid-idempotency-key",
                        "Idempotency-Key must be 1 to 200 visible ASCII characters",
                    ));
                }
                Some(k.to_string())
            }
        };
        let limit = state.settings.server.max_body_bytes;
        let mt = media_type(&headers);
        let mut fields = match mt.as_str() {
            "multipart/form-data" => read_multipart(state, req).await?,
            t if crate::io::image::PHOTO_MEDIA_TYPES.contains(&t) => {
                let body = super::read_limited(req.into_body(), limit).await?;
                Fields {
                    image: Some(body),
                    declared_type: Some(mt.clone()),
                    ..Fields::default()
                }
            }
            "" => {
                return Err(Problem::new(
                    StatusCode::UNSUPPORTED_MEDIA_TYPE,
                    "unsupported-media-type",
                    "Unsupported media type",
                    "no Content-Type: send multipart/form-data or the photo (image/jpeg, image/png, image/webp, image/heic, image/heif, image/avif)",
                ));
            }
            other => {
                return Err(Problem::new(
                    StatusCode::UNSUPPORTED_MEDIA_TYPE,
                    "unsupported-media-type",
                    "Unsupported media type",
                    format!(
                        "Content-Type {other} is not multipart/form-data nor a photo type we read (image/jpeg, image/png, image/webp, image/heic, image/heif, image/avif)"
                    ),
                ));
            }
        };
        // The job's fields come from the query (a raw photo body has no other place for them)
        // and, with multipart, from the form as well: a field given in both must agree.
        let focal = match query.focal_px {
            Some(f) => Some(parse_focal(&f.to_string())?),
            None => None,
        };
        merge_field("location", &mut fields.location, query.location.clone())?;
        merge_field("focal_px", &mut fields.focal_px, focal)?;
        merge_field("hint_latitude", &mut fields.hint_latitude, query.hint_latitude)?;
        merge_field("hint_longitude", &mut fields.hint_longitude, query.hint_longitude)?;
        merge_field("hint_radius_m", &mut fields.hint_radius_m, query.hint_radius_m)?;
        merge_field("client_ref", &mut fields.client_ref, query.client_ref.clone())?;
        merge_field(
            "callback_url",
            &mut fields.callback_url,
            query.callback_url.clone(),
        )?;

        let Some(image) = fields.image.take() else {
            return Err(Problem::bad_request(
                "missing-field",
                "the form has no field \"image\"",
            ));
        };
        let info = probe(&image).map_err(|e| match e {
            PhotoError::Empty => Problem::bad_request("empty-image", "the image is empty"),
            PhotoError::NotAnImage => Problem::unprocessable(
                "invalid-image",
                "the upload is not a JPEG, PNG, WebP or HEIF image",
            ),
            e @ PhotoError::Damaged(..) => Problem::unprocessable("invalid-image", e.to_string()),
        })?;
        // A declared photo type must agree with the bytes; a generic one
        // (application/octet-stream, a multipart part without a type) says nothing.
        if let Some(declared) = fields.declared_type.as_deref().map(|t| {
            t.split(';')
                .next()
                .unwrap_or_default()
                .trim()
                .to_ascii_lowercase()
        }) && declared.starts_with("image/")
            && !info.format.matches_media_type(&declared)
        {
            return Err(Problem::new(
                StatusCode::UNSUPPORTED_MEDIA_TYPE,
                "media-type-mismatch",
                "Unsupported media type",
                format!(
                    "declared {declared} but the content is {}",
                    info.format.media_type()
                ),
            ));
        }
        // The decoder's own reading of the header: its size limits, and what decoding will
        // hold (the per-worker budget), before the job is admitted.
        admit_photo(&image, &state.settings.photo_options())?;
        if fields.location.as_deref() == Some("") {
            fields.location = None;
        }
        if let Some(r) = &fields.client_ref
            && r.len() > 200
        {
            return Err(Problem::bad_request(
                "invalid-field",
                "client_ref is longer than 200 bytes",
            ));
        }
        if let Some(url) = &fields.callback_url {
            check_callback_url(url, &state.settings.webhooks).map_err(|why| {
                Problem::unprocessable("callback-not-allowed", format!("callback_url refused: {why}"))
            })?;
        }

        let hint = parse_hint(fields.hint_latitude, fields.hint_longitude, fields.hint_radius_m)?;
        Ok(SubmitForm {
            image,
            info,
            location: fields.location,
            focal_px: fields.focal_px,
            hint,
            client_ref: fields.client_ref,
            callback_url: fields.callback_url,
            idempotency_key,
        })
    }

    /// The job's row (its id from `now`), with the hash an idempotent replay must
    /// match; the photo's bytes and header reading beside it.
    fn into_job(self, owner: &str, now: i64) -> (NewJob, Bytes, PhotoInfo) {
        let sha = sha256_hex(&self.image);
        let mut request = serde_json::json!([
            sha,
            self.location,
            self.focal_px,
            self.client_ref,
            self.callback_url
        ]);
        // Appended only when given, so that a job submitted before hints
        // existed keeps its hash (an idempotent replay across an upgrade).
        if let (Some(h), Some(a)) = (self.hint, request.as_array_mut()) {
            a.push(serde_json::json!([h.latitude_deg, h.longitude_deg, h.radius_m]));
        }
        let request_hash = sha256_hex(request.to_string().as_bytes());

        let new = NewJob {
            id: new_job_id(now),
            owner: owner.to_string(),
            location: self.location,
            focal_px: self.focal_px,
            hint: self.hint,
            client_ref: self.client_ref,
            callback_url: self.callback_url,
            photo_sha256: sha.clone(),
            media_type: self.info.format.media_type().into(),
            width: self.info.width as i64,
            height: self.info.height as i64,
            idempotency_key: self.idempotency_key,
            request_hash: Some(request_hash),
            created_at: now,
        };
        (new, self.image, self.info)
    }
}

/// Admitted only when some live node of the cluster holds the location loaded (this
/// one, or another by its heartbeat): a job no node can run is refused now rather
/// than left queued, or failed by a node that lacks it.
async fn admit_location(state: &AppState, location: Option<&str>) -> Result<(), Problem> {
    match location {
        Some(loc) => {
            if !cluster::admits(state, Some(loc)).await? {
                if cluster::is_known(state, loc).await? {
                    return Err(Problem::unavailable(
                        "location-unavailable",
                        format!(
                            "no live node holds the location {loc:?} loaded now (it is loading, or every node serving it is down)"
                        ),
                    )
                    .retry_after(state.settings.jobs.retry_after_seconds));
                }
                return Err(Problem::unprocessable(
                    "unknown-location",
                    format!("no location named {loc:?} is loaded"),
                ));
            }
        }
        None => {
            if !cluster::admits(state, None).await? {
                return Err(Problem::unavailable(
                    "no-location-loaded",
                    "no live node holds any location loaded now",
                )
                .retry_after(state.settings.jobs.retry_after_seconds));
            }
        }
    }
    Ok(())
}

/// Submit a photo to localize.
#[utoipa::path(
    post, operation_id = "localizations_submit", path = "/v1/localizations", tag = "localizations",
    params(SubmitQuery, ("Idempotency-Key" = Option<String>, Header, description = "Makes retries safe: the same key returns the same job")),
    request_body(description = "multipart/form-data with field `image` (and optional `location`, `focal_px`, `hint_latitude`, `hint_longitude`, `hint_radius_m` (the three together), `client_ref`, `callback_url`), or a raw photo body: image/jpeg, image/png, image/webp, image/heic, image/heif or image/avif (the type is taken from the bytes; a declared type that disagrees is refused with 415)", content(("multipart/form-data"), ("image/jpeg"), ("image/png"), ("image/webp"), ("image/heic"), ("image/heif"), ("image/avif"))),
    responses(
        (status = 202, description = "Accepted and queued", body = JobDoc, headers(("Location" = String, description = "URL of the job"))),
        (status = 200, description = "Finished within ?wait=", body = JobDoc),
        (status = 400, description = "Malformed request", body = ProblemDoc, content_type = "application/problem+json"),
        (status = 401, description = "No or bad API key", body = ProblemDoc, content_type = "application/problem+json"),
        (status = 413, description = "Body too large", body = ProblemDoc, content_type = "application/problem+json"),
        (status = 415, description = "Not multipart nor a photo type we read (JPEG, PNG, WebP, HEIC/HEIF, AVIF), or a declared type the bytes contradict", body = ProblemDoc, content_type = "application/problem+json"),
        (status = 422, description = "Not a usable image, unknown location, callback host not allowed", body = ProblemDoc, content_type = "application/problem+json"),
        (status = 429, description = "This client has too many queued jobs", body = ProblemDoc, content_type = "application/problem+json"),
        (status = 503, description = "Queue full or no pipeline", body = ProblemDoc, content_type = "application/problem+json"),
    ),
    security(("api_key" = []))
)]
pub async fn submit(
    State(state): State<AppState>,
    caller: Caller,
    query: Result<Query<SubmitQuery>, QueryRejection>,
    req: Request,
) -> Result<Response, Problem> {
    let Query(query) = query.map_err(|e| Problem::bad_request("invalid-parameter", e.body_text()))?;
    if !state.localizer.can_localize() {
        return Err(Problem::unavailable(
            "pipeline-unavailable",
            "this server has no localization pipeline (it serves locations only)",
        ));
    }
    let form = SubmitForm::read(&state, &query, req).await?;
    admit_location(&state, form.location.as_deref()).await?;
    let (new, image, info) = form.into_job(&caller.name, now_ms());
    let bounds = QueueBounds {
        max_queued: state.settings.jobs.max_queued as i64,
        max_queued_per_owner: state.settings.jobs.max_queued_per_client as i64,
    };
    let retry = state.settings.jobs.retry_after_seconds;
    // Replays are answered before the queue bound: they add nothing.
    // A fast refusal that stores no photo when the queue is plainly full. It is only a
    // shortcut: the bound itself is enforced by `admit_job`, atomically with the insert.
    if new.idempotency_key.is_none() || !replay_exists(&state, &new).await? {
        let (all, mine) = state.db.queued_counts(&caller.name).await?;
        if all >= bounds.max_queued {
            return Err(refused(Inserted::QueueFull, retry));
        }
        if mine >= bounds.max_queued_per_owner {
            return Err(refused(Inserted::OwnerLimit, retry));
        }
    }

    // Durable before the 202: the photo on disk, then the row. A submission refused
    // by the atomic check below leaves its photo in the store (content-addressed: a
    // retry reuses it; see `jobs::cleanup`).
    state.store_photo(image).await?;
    let (job, replayed) = match state.db.admit_job(&new, bounds).await? {
        Inserted::New(j) => (j, false),
        r @ (Inserted::QueueFull | Inserted::OwnerLimit) => return Err(refused(r, retry)),
        Inserted::Existing(j) => {
            if j.request_hash != new.request_hash {
                return Err(Problem::unprocessable(
                    "idempotency-key-reused",
                    "this Idempotency-Key was used for a different request",
                ));
            }
            (j, true)
        }
    };
    if !replayed {
        metrics::counter!("gail_submissions_total").increment(1);
        state.work_queued.notify_one();
        tracing::info!(job = %job.id, owner = %caller.name, width = info.width, height = info.height, "job queued");
    }

    let wait = query.wait.unwrap_or(0).min(state.settings.api.max_wait_seconds);
    let job = if wait > 0 && !job.state.is_final() {
        wait_for(&state, &job.id, Duration::from_secs(wait))
            .await?
            .unwrap_or(job)
    } else {
        job
    };
    let status = if job.state.is_final() {
        StatusCode::OK
    } else {
        StatusCode::ACCEPTED
    };
    let mut res = (status, Json(JobDoc::from_record(&job))).into_response();
    let loc = format!("/v1/localizations/{}", job.id);
    res.headers_mut()
        .insert(header::LOCATION, HeaderValue::from_str(&loc).expect("ascii id"));
    if replayed {
        res.headers_mut()
            .insert("idempotent-replayed", HeaderValue::from_static("true"));
    }
    Ok(res)
}

/// The answer to a submission refused by the queue bound.
fn refused(why: Inserted, retry_after: u64) -> Problem {
    if matches!(why, Inserted::OwnerLimit) {
        metrics::counter!("gail_submissions_refused_total", "why" => "too-many-jobs").increment(1);
        Problem::new(
            StatusCode::TOO_MANY_REQUESTS,
            "too-many-jobs",
            "Too many requests",
            "you have too many queued jobs; retry when some have finished",
        )
        .retry_after(retry_after)
    } else {
        metrics::counter!("gail_submissions_refused_total", "why" => "queue-full").increment(1);
        Problem::unavailable("queue-full", "the localization queue is full; retry later")
            .retry_after(retry_after)
    }
}

async fn replay_exists(state: &AppState, new: &NewJob) -> Result<bool, Problem> {
    let key = new.idempotency_key.as_deref().unwrap_or_default();
    Ok(state.db.job_by_key(&new.owner, key).await?.is_some())
}

/// Poll the job until it is final or `timeout` passes; woken early when a job of this
/// instance ends (jobs finished by other servers are seen at the next poll).
async fn wait_for(state: &AppState, id: &str, timeout: Duration) -> Result<Option<JobRecord>, Problem> {
    let until = Instant::now() + timeout;
    loop {
        let notified = state.job_ended.notified();
        let job = state.db.job(id).await?;
        match &job {
            Some(j) if !j.state.is_final() => {}
            _ => return Ok(job),
        }
        let left = until.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return Ok(job);
        }
        let _ = tokio::time::timeout(left.min(Duration::from_millis(250)), notified).await;
    }
}

async fn visible_job(state: &AppState, caller: &Caller, id: &str) -> Result<JobRecord, Problem> {
    if !is_job_id(id) {
        return Err(Problem::bad_request(
            "invalid-id",
            format!("{id:?} is not a job id (32 lowercase hex digits)"),
        ));
    }
    match state.db.job(id).await? {
        Some(j) if caller.may_see(&j.owner) => Ok(j),
        _ => Err(Problem::not_found(format!("no job {id}"))),
    }
}

/// A job: its state, progress stage and, once done, the result.
#[utoipa::path(
    get, operation_id = "localizations_get", path = "/v1/localizations/{id}", tag = "localizations",
    params(("id" = String, Path, description = "Job id")),
    responses(
        (status = 200, body = JobDoc),
        (status = 400, description = "Malformed id", body = ProblemDoc, content_type = "application/problem+json"),
        (status = 404, description = "No such job (or not yours)", body = ProblemDoc, content_type = "application/problem+json"),
    ),
    security(("api_key" = []))
)]
pub async fn get_job(
    State(state): State<AppState>,
    caller: Caller,
    PathParam(id): PathParam<String>,
) -> Result<Json<JobDoc>, Problem> {
    let j = visible_job(&state, &caller, &id).await?;
    Ok(Json(JobDoc::from_record(&j)))
}

#[derive(Debug, Default, Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct ListQuery {
    /// queued | running | done | failed | cancelled
    pub state: Option<String>,
    pub location: Option<String>,
    /// accepted | rejected
    pub outcome: Option<String>,
    pub client_ref: Option<String>,
    /// Page size (default `api.default_page_size`, at most `api.max_page_size`).
    pub limit: Option<u32>,
    /// `next_cursor` of the previous page.
    pub cursor: Option<String>,
}

/// Jobs, newest first; clients see their own, admins every job.
#[utoipa::path(
    get, operation_id = "localizations_list", path = "/v1/localizations", tag = "localizations",
    params(ListQuery),
    responses(
        (status = 200, body = JobPage),
        (status = 400, description = "Bad filter", body = ProblemDoc, content_type = "application/problem+json"),
    ),
    security(("api_key" = []))
)]
pub async fn list_jobs(
    State(state): State<AppState>,
    caller: Caller,
    query: Result<Query<ListQuery>, QueryRejection>,
) -> Result<Json<JobPage>, Problem> {
    let Query(q) = query.map_err(|e| Problem::bad_request("invalid-parameter", e.body_text()))?;
    if let Some(s) = &q.state
        && JobState::parse(s).is_none()
    {
        return Err(Problem::bad_request(
            "invalid-parameter",
            "state must be queued, running, done, failed or cancelled",
        ));
    }
    if let Some(o) = &q.outcome
        && o != "accepted"
        && o != "rejected"
    {
        return Err(Problem::bad_request(
            "invalid-parameter",
            "outcome must be accepted or rejected",
        ));
    }
    if q.client_ref.as_ref().is_some_and(|r| r.len() > 200) {
        return Err(Problem::bad_request(
            "invalid-parameter",
            "client_ref is at most 200 bytes",
        ));
    }
    if let Some(c) = &q.cursor
        && !is_job_id(c)
    {
        return Err(Problem::bad_request(
            "invalid-parameter",
            "cursor is not a cursor from a previous page",
        ));
    }
    let api = &state.settings.api;
    let limit = q.limit.unwrap_or(api.default_page_size);
    if limit == 0 || limit > api.max_page_size {
        return Err(Problem::bad_request(
            "invalid-parameter",
            format!("limit must be between 1 and {}", api.max_page_size),
        ));
    }
    let filter = JobFilter {
        owner: (!caller.is_admin()).then(|| caller.name.clone()),
        state: q.state,
        location: q.location,
        outcome: q.outcome,
        client_ref: q.client_ref,
        before: q.cursor,
        limit: limit as i64 + 1,
    };
    let mut rows = state.db.list_jobs(&filter).await?;
    let more = rows.len() > limit as usize;
    rows.truncate(limit as usize);
    let next_cursor = if more {
        rows.last().map(|j| j.id.clone())
    } else {
        None
    };
    Ok(Json(JobPage {
        items: rows.iter().map(JobDoc::from_record).collect(),
        next_cursor,
    }))
}

/// Cancel a queued job.
#[utoipa::path(
    delete, operation_id = "localizations_cancel", path = "/v1/localizations/{id}", tag = "localizations",
    params(("id" = String, Path, description = "Job id")),
    responses(
        (status = 200, description = "Cancelled", body = JobDoc),
        (status = 404, body = ProblemDoc, content_type = "application/problem+json"),
        (status = 409, description = "Running or finished: cannot be cancelled", body = ProblemDoc, content_type = "application/problem+json"),
    ),
    security(("api_key" = []))
)]
pub async fn cancel_job(
    State(state): State<AppState>,
    caller: Caller,
    PathParam(id): PathParam<String>,
) -> Result<Json<JobDoc>, Problem> {
    let j = visible_job(&state, &caller, &id).await?;
    if !state.db.cancel(&j.id, now_ms()).await? {
        let now = state.db.job(&j.id).await?.unwrap_or(j);
        return Err(Problem::conflict(
            "not-cancellable",
            format!(
                "the job is {}; only queued jobs can be cancelled",
                now.state.as_str()
            ),
        ));
    }
    let j = state
        .db
        .job(&id)
        .await?
        .ok_or_else(|| Problem::not_found("gone"))?;
    state.job_ended.notify_waiters();
    Ok(Json(JobDoc::from_record(&j)))
}

async fn accepted_job(
    state: &AppState,
    caller: &Caller,
    id: &str,
) -> Result<(JobRecord, LocalizationResult), Problem> {
    let j = visible_job(state, caller, id).await?;
    if j.state != JobState::Done {
        return Err(Problem::conflict(
            "not-ready",
            format!("the job is {}, not done", j.state.as_str()),
        ));
    }
    let result: LocalizationResult = j
        .result
        .as_deref()
        .and_then(|s| serde_json::from_str(s).ok())
        .ok_or_else(|| Problem::internal("a done job has no readable result"))?;
    if !result.is_accepted() {
        return Err(Problem::conflict(
            "not-accepted",
            "the photo was rejected: there is no camera",
        ));
    }
    Ok((j, result))
}

/// The photo superimposed on the mesh rendered from the found camera.
#[utoipa::path(
    get, operation_id = "localizations_overlay", path = "/v1/localizations/{id}/overlay.png", tag = "localizations",
    params(("id" = String, Path, description = "Job id")),
    responses(
        (status = 200, description = "PNG", content_type = "image/png"),
        (status = 404, body = ProblemDoc, content_type = "application/problem+json"),
        (status = 409, description = "Not done, or rejected", body = ProblemDoc, content_type = "application/problem+json"),
    ),
    security(("api_key" = []))
)]
pub async fn overlay(
    State(state): State<AppState>,
    caller: Caller,
    PathParam(id): PathParam<String>,
) -> Result<Response, Problem> {
    let (job, result) = accepted_job(&state, &caller, &id).await?;
    let photo = state.load_photo(&job.photo_sha256).await?;
    // Held by the decoding itself, which outlives a request given up on.
    let slot = Arc::clone(&state.decode_slot)
        .acquire_owned()
        .await
        .map_err(Problem::internal)?;
    let st = state.clone();
    let png = tokio::task::spawn_blocking(move || -> Result<Vec<u8>, Problem> {
        let _slot = slot;
        st.localizer.overlay(&photo, &result).map_err(Problem::from)
    })
    .await
    .map_err(Problem::internal)??;
    Ok((
        [
            (header::CONTENT_TYPE, "image/png"),
            (header::CACHE_CONTROL, "private, max-age=3600"),
        ],
        Body::from(png),
    )
        .into_response())
}

/// Add an accepted photo to its location's support set (admin): the photo is
/// stored in the location folder with the camera found, appended to its
/// `location.json`, and used by the next localizations (the paper's
/// self-training).
#[utoipa::path(
    post, operation_id = "localizations_promote", path = "/v1/localizations/{id}/promote", tag = "admin",
    params(("id" = String, Path, description = "Job id")),
    responses(
        (status = 200, description = "Promoted; the location now", body = LocationList),
        (status = 403, body = ProblemDoc, content_type = "application/problem+json"),
        (status = 404, description = "No such job", body = ProblemDoc, content_type = "application/problem+json"),
        (status = 409, description = "Not done, not accepted, promoted already (this job or the same photo), or the location changed on disk", body = ProblemDoc, content_type = "application/problem+json"),
        (status = 503, description = "The location is being changed (another promotion, on this node or another) or this node's copy is behind the catalog (location-busy), the database or the data directory cannot be used now (storage-unavailable), or the request took too long (request-timeout)", body = ProblemDoc, content_type = "application/problem+json"),
        (status = 422, description = "The location is no longer loaded, or the photo is unusable", body = ProblemDoc, content_type = "application/problem+json"),
    ),
    security(("api_key" = []))
)]
pub async fn promote(
    State(state): State<AppState>,
    caller: Caller,
    PathParam(id): PathParam<String>,
) -> Result<Json<LocationList>, Problem> {
    caller.require_admin()?;
    let (job, result) = accepted_job(&state, &caller, &id).await?;
    if job.promoted_at.is_some() {
        return Err(Problem::conflict(
            "already-promoted",
            "this photo was promoted already",
        ));
    }
    let info = crate::service::promotion::promote_job(&state, &job, &result).await?;
    let items = super::locations::cluster_view(&state, Some(info.name.as_str())).await?;
    Ok(Json(LocationList { items }))
}
