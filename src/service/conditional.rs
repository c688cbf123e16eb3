//! Strong validators for what the web page downloads (its bundle, a location's scene,
//! mesh and thumbnail): an ETag from the content's SHA-256, and `If-None-Match`
//! answered with 304 Not Modified, so a returning visitor revalidates a 3.5 MB mesh
//! with one small request instead of downloading it again.

use axum::http::{HeaderMap, HeaderName, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use sha2::{Digest, Sha256};

/// The strong ETag of `bytes`: the first 128 bits of their SHA-256, quoted.
pub fn etag_of(bytes: &[u8]) -> String {
    let digest = Sha256::digest(bytes);
    let hex: String = digest[..16].iter().map(|b| format!("{b:02x}")).collect();
    format!("\"{hex}\"")
}

/// Whether the request's `If-None-Match` names `etag` (or is `*`). The comparison is
/// the weak one RFC 9110 §13.1.2 prescribes for this header: a `W/` prefix is ignored.
pub fn none_match_hits(headers: &HeaderMap, etag: &str) -> bool {
    headers
        .get_all(header::IF_NONE_MATCH)
        .iter()
        .filter_map(|v| v.to_str().ok())
        .flat_map(|v| v.split(','))
        .map(str::trim)
        .any(|tag| tag == "*" || tag.strip_prefix("W/").unwrap_or(tag) == etag)
}

/// Whether the request's `Accept-Encoding` takes gzip (`gzip`, `x-gzip` or `*`, at a
/// quality above 0).
pub fn accepts_gzip(headers: &HeaderMap) -> bool {
    headers
        .get_all(header::ACCEPT_ENCODING)
        .iter()
        .filter_map(|v| v.to_str().ok())
        .flat_map(|v| v.split(','))
        .any(|item| {
            let mut parts = item.split(';');
            let coding = parts.next().unwrap_or("").trim().to_ascii_lowercase();
            let quality = parts
                .filter_map(|p| p.trim().strip_prefix("q="))
                .find_map(|q| q.trim().parse::<f32>().ok())
                .unwrap_or(1.0);
            matches!(coding.as_str(), "gzip" | "x-gzip" | "*") && quality > 0.0
        })
}

/// `body` with its `etag` and `headers`, or 304 with the ETag alone when the client
/// already holds it. `Cache-Control` is `no-cache` (revalidated on each use) unless
/// `headers` set it.
pub fn respond<B: IntoResponse>(
    request: &HeaderMap,
    etag: &str,
    headers: &[(HeaderName, &'static str)],
    body: B,
) -> Response {
    // Revalidated on each use unless the caller says otherwise: most names do not
    // change with the content (a content-hashed one is immutable, `routes::web`).
    let cache_control = headers
        .iter()
        .find(|(name, _)| name == header::CACHE_CONTROL)
        .map_or("no-cache", |(_, v)| *v);
    let mut res = if none_match_hits(request, etag) {
        StatusCode::NOT_MODIFIED.into_response()
    } else {
        let mut res = body.into_response();
        for (name, value) in headers {
            res.headers_mut()
                .insert(name.clone(), HeaderValue::from_static(value));
        }
        res
    };
    if let Ok(v) = HeaderValue::from_str(etag) {
        res.headers_mut().insert(header::ETAG, v);
    }
    res.headers_mut()
        .insert(header::CACHE_CONTROL, HeaderValue::from_static(cache_control));
    res
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with(value: &str) -> HeaderMap {
        let mut h = HeaderMap::new();
        h.insert(header::IF_NONE_MATCH, HeaderValue::from_str(value).unwrap());
        h
    }

    #[test]
    fn etags_follow_the_content_and_match_as_the_rfc_says() {
        let a = etag_of(b"mesh one");
        assert_eq!(a, etag_of(b"mesh one"));
        assert_ne!(a, etag_of(b"mesh two"));
        assert!(a.starts_with('"') && a.ends_with('"') && a.len() == 34, "{a}");
        assert!(none_match_hits(&with(&a), &a));
        assert!(none_match_hits(&with(&format!("W/{a}")), &a));
        assert!(none_match_hits(&with(&format!("\"other\", {a}")), &a));
        assert!(none_match_hits(&with("*"), &a));
        assert!(!none_match_hits(&with("\"other\""), &a));
        assert!(!none_match_hits(&HeaderMap::new(), &a));
    }

    #[test]
    fn gzip_is_taken_as_accept_encoding_says() {
        let with = |v: &str| {
            let mut h = HeaderMap::new();
            h.insert(header::ACCEPT_ENCODING, HeaderValue::from_str(v).unwrap());
            h
        };
        assert!(accepts_gzip(&with("gzip, deflate, br")));
        assert!(accepts_gzip(&with("br;q=1.0, GZIP;q=0.5")));
        assert!(accepts_gzip(&with("*")));
        assert!(!accepts_gzip(&with("gzip;q=0")));
        assert!(!accepts_gzip(&with("br, deflate")));
        assert!(!accepts_gzip(&with("identity")));
        assert!(!accepts_gzip(&HeaderMap::new()));
    }

    #[test]
    fn a_hit_is_304_without_a_body_and_a_miss_is_the_body() {
        let tag = etag_of(b"x");
        let hit = respond(&with(&tag), &tag, &[(header::CONTENT_TYPE, "text/plain")], "x");
        assert_eq!(hit.status(), StatusCode::NOT_MODIFIED);
        assert_eq!(hit.headers()[header::ETAG], tag.as_str());
        assert!(hit.headers().get(header::CONTENT_TYPE).is_none());
        let miss = respond(
            &HeaderMap::new(),
            &tag,
            &[(header::CONTENT_TYPE, "text/plain")],
            "x",
        );
        assert_eq!(miss.status(), StatusCode::OK);
        assert_eq!(miss.headers()[header::CONTENT_TYPE], "text/plain");
        assert_eq!(miss.headers()[header::ETAG], tag.as_str());
    }
}
