//! The web page at `/`: upload a photo, watch it localize, see it on the model.
//!
//! The page is built from `web/src` by `web/build.mjs` (esbuild, three.js from
//! the npm registry) into `web/dist`, which is checked in and embedded here, so
//! `cargo build` needs neither npm nor a network and the page loads nothing
//! from elsewhere at run time. A test below fails when `web/dist` is older than
//! its sources (run `npm --prefix web run build`).

use std::sync::LazyLock;

use super::PathParam;
use axum::Router;
use axum::http::{HeaderMap, header};
use axum::response::Response;
use axum::routing::get;

use crate::service::conditional::{self, etag_of};

use crate::service::problem::Problem;
use crate::service::state::AppState;

const INDEX_HTML: &str = include_str!("../../../web/dist/index.html");

/// The bundle's files, by the name the page asks for under `/assets/`.
const ASSETS: &[(&str, &str, &[u8])] = &[
    (
        "app.js",
        "text/javascript; charset=utf-8",
        include_bytes!("../../../web/dist/app.js"),
    ),
    (
        "app.css",
        "text/css; charset=utf-8",
        include_bytes!("../../../web/dist/app.css"),
    ),
];

/// Everything the page uses is served from here: say so to the browser, so
/// that nothing can load from a CDN by accident (blob: for the user's own photo).
const CSP: &str = "default-src 'self'; img-src 'self' blob: data:; style-src 'self'; \
                   script-src 'self'; connect-src 'self'; object-src 'none'; base-uri 'none'; \
                   frame-ancestors 'none'";

pub fn routes() -> Router<AppState> {
    Router::new()
        .route("/", get(index))
        .route("/assets/{file}", get(asset))
}

/// The web page (HTML; its script and style are under `/assets/`).
#[utoipa::path(get, path = "/", tag = "web",
    params(("If-None-Match" = Option<String>, Header, description = "ETags the client holds: 304 when one is the content's")),
    responses(
        (status = 200, description = "The web page", content_type = "text/html", headers(("ETag" = String, description = "Strong validator of the content"))),
        (status = 304, description = "Not modified: the If-None-Match names this ETag"),
    ))]
pub async fn index(headers: HeaderMap) -> Response {
    static ETAG: LazyLock<String> = LazyLock::new(|| etag_of(INDEX_HTML.as_bytes()));
    conditional::respond(
        &headers,
        &ETAG,
        &[
            (header::CONTENT_TYPE, "text/html; charset=utf-8"),
            (header::CONTENT_SECURITY_POLICY, CSP),
            (header::X_CONTENT_TYPE_OPTIONS, "nosniff"),
        ],
        INDEX_HTML,
    )
}

async fn asset(headers: HeaderMap, PathParam(file): PathParam<String>) -> Result<Response, Problem> {
    static ETAGS: LazyLock<Vec<String>> =
        LazyLock::new(|| ASSETS.iter().map(|(_, _, bytes)| etag_of(bytes)).collect());
    let i = ASSETS
        .iter()
        .position(|(name, _, _)| *name == file)
        .ok_or_else(|| Problem::not_found(format!("no asset {file:?}")))?;
    let (_, ty, bytes) = ASSETS[i];
    Ok(conditional::respond(
        &headers,
        &ETAGS[i],
        &[
            (header::CONTENT_TYPE, ty),
            (header::X_CONTENT_TYPE_OPTIONS, "nosniff"),
        ],
        bytes,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use sha2::{Digest, Sha256};
    use std::path::{Path as FsPath, PathBuf};

    fn files_under(dir: &FsPath, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                files_under(&p, out);
            } else {
                out.push(p);
            }
        }
    }

    /// The digest `web/build.mjs` writes to `web/dist/SOURCES.sha256`: for each
    /// input in sorted order of its path relative to `web/`, the path, a NUL, the
    /// length in decimal, a NUL, the bytes.
    fn sources_digest(web: &FsPath) -> String {
        let mut files = Vec::new();
        files_under(&web.join("src"), &mut files);
        for f in ["build.mjs", "package.json", "package-lock.json"] {
            files.push(web.join(f));
        }
        let mut rel: Vec<(String, PathBuf)> = files
            .into_iter()
            .map(|p| {
                let r = p.strip_prefix(web).unwrap().to_string_lossy().replace('\\', "/");
                (r, p)
            })
            .collect();
        rel.sort();
        let mut h = Sha256::new();
        for (r, p) in rel {
            let bytes = std::fs::read(&p).unwrap();
            h.update(r.as_bytes());
            h.update([0]);
            h.update(bytes.len().to_string().as_bytes());
            h.update([0]);
            h.update(&bytes);
        }
        h.finalize().iter().map(|b| format!("{b:02x}")).collect()
    }

    #[test]
    fn the_checked_in_bundle_is_built_from_the_current_sources() {
        let web = FsPath::new(env!("CARGO_MANIFEST_DIR")).join("web");
        let recorded = std::fs::read_to_string(web.join("dist/SOURCES.sha256")).unwrap();
        assert_eq!(
            recorded.trim(),
            sources_digest(&web),
            "web/dist is stale: run `npm --prefix web ci && npm --prefix web run build` and commit web/dist"
        );
    }

    #[test]
    fn the_page_links_only_embedded_assets() {
        for (name, _, bytes) in ASSETS {
            assert!(bytes.len() > 100, "{name} is empty");
            assert!(
                INDEX_HTML.contains(&format!("/assets/{name}")),
                "{name} not linked"
            );
        }
        // No script or style from elsewhere.
        for bad in ["http://", "https://", "//cdn"] {
            assert!(!INDEX_HTML.contains(&format!("src=\"{bad}")), "{bad}");
            assert!(!INDEX_HTML.contains(&format!("href=\"{bad}")), "{bad}");
        }
    }
}
