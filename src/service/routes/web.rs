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

/// A year: what a content-hashed name may be cached for, unrevalidated.
const IMMUTABLE: &str = "public, max-age=31536000, immutable";

/// The bundle as served: each asset also under a name that holds its content's hash
/// (`app.0123456789ab.js`), which never changes meaning, so a browser keeps it without
/// revalidating; the page links those names. The plain names stay served (revalidated)
/// for whoever linked them.
struct Bundle {
    /// The page, its asset links rewritten to the hashed names, and its ETag.
    index_html: String,
    index_etag: String,
    /// Per [`ASSETS`] entry: its hashed name and its ETag.
    assets: Vec<(String, String)>,
}

static BUNDLE: LazyLock<Bundle> = LazyLock::new(|| {
    let mut index_html = INDEX_HTML.to_string();
    let assets = ASSETS
        .iter()
        .map(|(name, _, bytes)| {
            let etag = etag_of(bytes);
            let hashed = hashed_name(name, &etag);
            index_html = index_html.replace(&format!("/assets/{name}\""), &format!("/assets/{hashed}\""));
            (hashed, etag)
        })
        .collect();
    let index_etag = etag_of(index_html.as_bytes());
    Bundle {
        index_html,
        index_etag,
        assets,
    }
});

/// `app.js` with the first 12 hex digits of its ETag: `app.0123456789ab.js`.
fn hashed_name(name: &str, etag: &str) -> String {
    let hash = &etag.trim_matches('"')[..12];
    match name.rsplit_once('.') {
        Some((stem, ext)) => format!("{stem}.{hash}.{ext}"),
        None => format!("{name}.{hash}"),
    }
}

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
#[utoipa::path(get, operation_id = "web_page", path = "/", tag = "web",
    params(("If-None-Match" = Option<String>, Header, description = "ETags the client holds: 304 when one is the content's")),
    responses(
        (status = 200, description = "The web page", content_type = "text/html", headers(("ETag" = String, description = "Strong validator of the content"))),
        (status = 304, description = "Not modified: the If-None-Match names this ETag"),
    ))]
pub async fn index(headers: HeaderMap) -> Response {
    let bundle = &*BUNDLE;
    conditional::respond(
        &headers,
        &bundle.index_etag,
        &[
            (header::CONTENT_TYPE, "text/html; charset=utf-8"),
            (header::CONTENT_SECURITY_POLICY, CSP),
            (header::X_CONTENT_TYPE_OPTIONS, "nosniff"),
        ],
        bundle.index_html.clone(),
    )
}

async fn asset(headers: HeaderMap, PathParam(file): PathParam<String>) -> Result<Response, Problem> {
    let bundle = &*BUNDLE;
    let (i, immutable) = ASSETS
        .iter()
        .zip(&bundle.assets)
        .enumerate()
        .find_map(|(i, ((name, _, _), (hashed, _)))| {
            (*hashed == file)
                .then_some((i, true))
                .or_else(|| (*name == file).then_some((i, false)))
        })
        .ok_or_else(|| Problem::not_found(format!("no asset {file:?}")))?;
    let (_, ty, bytes) = ASSETS[i];
    let cache_control = if immutable { IMMUTABLE } else { "no-cache" };
    Ok(conditional::respond(
        &headers,
        &bundle.assets[i].1,
        &[
            (header::CONTENT_TYPE, ty),
            (header::X_CONTENT_TYPE_OPTIONS, "nosniff"),
            (header::CACHE_CONTROL, cache_control),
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
        for ((name, _, bytes), (hashed, _)) in ASSETS.iter().zip(&BUNDLE.assets) {
            assert!(bytes.len() > 100, "{name} is empty");
            assert!(
                INDEX_HTML.contains(&format!("/assets/{name}\"")),
                "{name} not linked"
            );
            // The page as served links the hashed name only.
            assert!(
                BUNDLE.index_html.contains(&format!("/assets/{hashed}\""))
                    && !BUNDLE.index_html.contains(&format!("/assets/{name}\"")),
                "{name} → {hashed}"
            );
        }
        assert_eq!(
            hashed_name("app.js", "\"0123456789abcdef\""),
            "app.0123456789ab.js"
        );
        // No script or style from elsewhere.
        for bad in ["http://", "https://", "//cdn"] {
            assert!(!INDEX_HTML.contains(&format!("src=\"{bad}")), "{bad}");
            assert!(!INDEX_HTML.contains(&format!("href=\"{bad}")), "{bad}");
        }
    }
}
