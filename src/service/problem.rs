//! Errors as RFC 9457 problem documents (`application/problem+json`).
//!
//! Each problem has a stable machine-readable `type`, `urn:gail:problem:<code>`,
//! and the same `<code>` in the `code` member; clients switch on those, never
//! on `title` or `detail`. Every document carries the request's id.

use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::Serialize;

tokio::task_local! {
    /// The id of the request being answered (set by the request-id middleware).
    pub static REQUEST_ID: String;
}

pub const CONTENT_TYPE: &str = "application/problem+json";

#[derive(Clone, Debug, Serialize, utoipa::ToSchema)]
pub struct ProblemDoc {
    /// `urn:gail:problem:<code>`.
    #[serde(rename = "type")]
    pub type_: String,
    /// Short, stable machine-readable code (the last part of `type`).
    pub code: &'static str,
    pub title: &'static str,
    pub status: u16,
    pub detail: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub request_id: Option<String>,
}

#[derive(Clone, Debug)]
pub struct Problem {
    pub status: StatusCode,
    pub code: &'static str,
    pub title: &'static str,
    pub detail: String,
    pub retry_after: Option<u64>,
    pub www_authenticate: bool,
}

impl Problem {
    pub fn new(
        status: StatusCode,
        code: &'static str,
        title: &'static str,
        detail: impl Into<String>,
    ) -> Self {
        Self {
            status,
            code,
            title,
            detail: detail.into(),
            retry_after: None,
            www_authenticate: false,
        }
    }

    pub fn retry_after(mut self, seconds: u64) -> Self {
        self.retry_after = Some(seconds);
        self
    }

    pub fn bad_request(code: &'static str, detail: impl Into<String>) -> Self {
        Self::new(StatusCode::BAD_REQUEST, code, "Bad request", detail)
    }

    pub fn unprocessable(code: &'static str, detail: impl Into<String>) -> Self {
        Self::new(
            StatusCode::UNPROCESSABLE_ENTITY,
            code,
            "Unprocessable content",
            detail,
        )
    }

    pub fn not_found(detail: impl Into<String>) -> Self {
        Self::new(StatusCode::NOT_FOUND, "not-found", "Not found", detail)
    }

    pub fn conflict(code: &'static str, detail: impl Into<String>) -> Self {
        Self::new(StatusCode::CONFLICT, code, "Conflict", detail)
    }

    pub fn unauthorized(detail: impl Into<String>) -> Self {
        let mut p = Self::new(StatusCode::UNAUTHORIZED, "unauthorized", "Unauthorized", detail);
        p.www_authenticate = true;
        p
    }

    pub fn forbidden(detail: impl Into<String>) -> Self {
        Self::new(StatusCode::FORBIDDEN, "forbidden", "Forbidden", detail)
    }

    pub fn body_too_large(limit: usize) -> Self {
        Self::new(
            StatusCode::PAYLOAD_TOO_LARGE,
            "body-too-large",
            "Request body too large",
            format!("the request body exceeds the limit of {limit} bytes"),
        )
    }

    pub fn unavailable(code: &'static str, detail: impl Into<String>) -> Self {
        Self::new(
            StatusCode::SERVICE_UNAVAILABLE,
            code,
            "Service unavailable",
            detail,
        )
    }

    /// An unexpected failure: logged in full, answered without internals.
    pub fn internal(err: impl std::fmt::Display) -> Self {
        tracing::error!(error = %err, "internal error");
        Self::new(
            StatusCode::INTERNAL_SERVER_ERROR,
            "internal",
            "Internal server error",
            "an unexpected error occurred; the request id identifies it in the server's logs",
        )
    }

    pub fn doc(&self) -> ProblemDoc {
        ProblemDoc {
            type_: format!("urn:gail:problem:{}", self.code),
            code: self.code,
            title: self.title,
            status: self.status.as_u16(),
            detail: without_server_paths(&self.detail),
            request_id: REQUEST_ID.try_with(|id| id.clone()).ok(),
        }
    }
}

/// Folders whose absolute paths never appear in a problem's detail (the data
/// directory, the locations root, the folders of configured locations, the working
/// directory): a path under one is shown relative to it. Every server of the process
/// adds its own ([`hide_server_paths`]).
static HIDDEN_PATHS: std::sync::RwLock<Vec<String>> = std::sync::RwLock::new(Vec::new());

/// Hide `dirs` (as given and canonical) from problem details from now on.
pub fn hide_server_paths<'a>(dirs: impl IntoIterator<Item = &'a std::path::Path>) {
    let mut hidden = HIDDEN_PATHS.write().unwrap_or_else(|e| e.into_inner());
    for dir in dirs {
        let absolute = std::path::absolute(dir).ok();
        let canonical = dir.canonicalize().ok();
        for p in [Some(dir.to_path_buf()), absolute, canonical]
            .into_iter()
            .flatten()
        {
            let s = p.to_string_lossy().trim_end_matches('/').to_string();
            if p.is_absolute() && s.len() > 1 && !hidden.contains(&s) {
                hidden.push(s);
            }
        }
    }
    // Longest first, so that a folder inside another is cut at its own end.
    hidden.sort_by_key(|s| std::cmp::Reverse(s.len()));
}

/// `detail` with every hidden folder's absolute path cut off the paths under it.
fn without_server_paths(detail: &str) -> String {
    let hidden = HIDDEN_PATHS.read().unwrap_or_else(|e| e.into_inner());
    let mut out = detail.to_string();
    for dir in hidden.iter() {
        if out.contains(dir.as_str()) {
            out = out.replace(&format!("{dir}/"), "").replace(dir.as_str(), ".");
        }
    }
    out
}

impl std::fmt::Display for Problem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} {}: {}", self.status.as_u16(), self.code, self.detail)
    }
}

impl IntoResponse for Problem {
    fn into_response(self) -> Response {
        let body = serde_json::to_vec(&self.doc()).expect("problem serialises");
        let mut res = (self.status, body).into_response();
        let h = res.headers_mut();
        h.insert(header::CONTENT_TYPE, HeaderValue::from_static(CONTENT_TYPE));
        if let Some(s) = self.retry_after {
            h.insert(header::RETRY_AFTER, HeaderValue::from(s));
        }
        if self.www_authenticate {
            h.insert(
                header::WWW_AUTHENTICATE,
                HeaderValue::from_static("Bearer realm=\"gail\""),
            );
        }
        res
    }
}

/// Retry-After of a storage failure the operator must fix (a full disk): a minute.
const FULL_RETRY_SECONDS: u64 = 60;
/// Retry-After of a storage failure that may pass by itself (a read-only remount, a
/// database restarting or busy).
const UNAVAILABLE_RETRY_SECONDS: u64 = 10;

impl Problem {
    /// 507 insufficient-storage, with Retry-After: the request was fine, the server's
    /// disk is full.
    pub fn insufficient_storage() -> Self {
        Self::new(
            StatusCode::INSUFFICIENT_STORAGE,
            "insufficient-storage",
            "Insufficient storage",
            "the server's storage is full; retry later",
        )
        .retry_after(FULL_RETRY_SECONDS)
    }

    /// 503 storage-unavailable, with Retry-After: the data directory or the database
    /// cannot be written now (read-only, unreachable, restarting).
    pub fn storage_unavailable() -> Self {
        Self::unavailable(
            "storage-unavailable",
            "the server cannot store data right now (its storage is read-only or its database unreachable); retry later",
        )
        .retry_after(UNAVAILABLE_RETRY_SECONDS)
    }

    /// The answer to a failed file operation: 507 or 503 when the storage is at fault
    /// (logged), `None` for anything else.
    pub fn for_io(e: &std::io::Error) -> Option<Self> {
        // ENOSPC, EDQUOT: full. EROFS: read-only. EIO: the device failing.
        let p = match e.raw_os_error()? {
            28 | 122 => Self::insufficient_storage(),
            30 | 5 => Self::storage_unavailable(),
            _ => return None,
        };
        tracing::error!(error = %e, status = p.status.as_u16(), "storage failure");
        Some(p)
    }

    /// The answer to a failed database operation: 507 when its disk is full, 503 when
    /// it is read-only, busy, restarting or unreachable, `None` for anything else.
    pub fn for_database(e: &sqlx::Error) -> Option<Self> {
        let p = match e {
            sqlx::Error::PoolTimedOut | sqlx::Error::PoolClosed | sqlx::Error::WorkerCrashed => {
                Self::storage_unavailable()
            }
            sqlx::Error::Io(io) => Self::for_io(io).unwrap_or_else(Self::storage_unavailable),
            sqlx::Error::Database(db) => {
                let code = db.code().unwrap_or_default();
                if db.try_downcast_ref::<sqlx::sqlite::SqliteError>().is_some() {
                    // Extended result codes: the primary code is the low byte.
                    match code.parse::<u32>().map(|c| c & 0xff) {
                        Ok(13) => Self::insufficient_storage(), // SQLITE_FULL
                        // READONLY, IOERR, BUSY, LOCKED, CANTOPEN
                        Ok(8 | 10 | 5 | 6 | 14) => Self::storage_unavailable(),
                        _ => return None,
                    }
                } else {
                    // PostgreSQL SQLSTATE: disk full; other insufficient resources,
                    // read-only transaction, operator intervention, connection exception.
                    match &*code {
                        "53100" => Self::insufficient_storage(),
                        c if c.starts_with("53") || c.starts_with("57P") || c.starts_with("08") => {
                            Self::storage_unavailable()
                        }
                        "25006" => Self::storage_unavailable(),
                        _ => return None,
                    }
                }
            }
            _ => return None,
        };
        tracing::error!(error = %e, status = p.status.as_u16(), "database storage failure");
        Some(p)
    }
}

impl From<super::error::ServiceError> for Problem {
    fn from(e: super::error::ServiceError) -> Self {
        use super::error::ServiceError as E;
        let storage = match &e {
            E::File { source, .. } => Problem::for_io(source),
            E::Database(db) => Problem::for_database(db),
            _ => None,
        };
        storage.unwrap_or_else(|| Problem::internal(e))
    }
}

/// A localizer's refusal as the API words it.
impl From<super::localizer::LocalizeError> for Problem {
    fn from(e: super::localizer::LocalizeError) -> Self {
        use super::localizer::LocalizeError;
        match e {
            LocalizeError::Unavailable(m) => Problem::new(
                StatusCode::NOT_IMPLEMENTED,
                "not-implemented",
                "Not implemented",
                m,
            ),
            LocalizeError::UnknownLocation(l) => {
                Problem::unprocessable("unknown-location", format!("no location {l:?}"))
            }
            LocalizeError::Location(e) => Problem::unprocessable("invalid-location", e.to_string()),
            LocalizeError::BadPhoto(m) => Problem::unprocessable("invalid-image", m),
            e @ LocalizeError::AlreadyInSupport { .. } => {
                Problem::conflict("already-promoted", e.to_string())
            }
            LocalizeError::Conflict(m) => Problem::conflict("conflict", m),
            e => Problem::internal(e),
        }
    }
}

impl From<sqlx::Error> for Problem {
    fn from(e: sqlx::Error) -> Self {
        Problem::for_database(&e).unwrap_or_else(|| Problem::internal(e))
    }
}

#[cfg(test)]
mod storage_tests {
    use super::*;

    #[test]
    fn a_full_or_read_only_disk_is_507_or_503_with_retry_after() {
        use std::io::Write;
        // /dev/full: every write fails with ENOSPC.
        let err = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .and_then(|mut f| f.write_all(b"x").and_then(|_| f.flush()))
            .expect_err("/dev/full is full");
        let p = Problem::from(super::super::error::ServiceError::file("/dev/full", err));
        assert_eq!(
            (p.status.as_u16(), p.code, p.retry_after),
            (507, "insufficient-storage", Some(60))
        );
        let ro = std::io::Error::from_raw_os_error(30);
        let p = Problem::from(super::super::error::ServiceError::file("/x", ro));
        assert_eq!((p.status.as_u16(), p.code), (503, "storage-unavailable"));
        assert!(p.retry_after.is_some());
        let other = std::io::Error::from_raw_os_error(2);
        let p = Problem::from(super::super::error::ServiceError::file("/x", other));
        assert_eq!(
            p.status.as_u16(),
            500,
            "a missing file is not the storage's fault"
        );
    }

    #[tokio::test]
    async fn a_read_only_sqlite_database_is_503() {
        use sqlx::Connection;
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("db.sqlite");
        let mut rw = sqlx::SqliteConnection::connect(&format!("sqlite://{}?mode=rwc", path.display()))
            .await
            .unwrap();
        sqlx::query("CREATE TABLE t (x INTEGER)")
            .execute(&mut rw)
            .await
            .unwrap();
        rw.close().await.unwrap();
        let mut ro = sqlx::SqliteConnection::connect(&format!("sqlite://{}?mode=ro", path.display()))
            .await
            .unwrap();
        let err = sqlx::query("INSERT INTO t VALUES (1)")
            .execute(&mut ro)
            .await
            .expect_err("read-only");
        let p = Problem::from(err);
        assert_eq!((p.status.as_u16(), p.code), (503, "storage-unavailable"), "{p}");
        assert_eq!(Problem::from(sqlx::Error::PoolTimedOut).status.as_u16(), 503);
        assert_eq!(Problem::from(sqlx::Error::RowNotFound).status.as_u16(), 500);
    }
}
