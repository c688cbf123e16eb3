//! API keys: who is calling, and may they.
//!
//! Keys come from the configuration with a role (client or admin). A presented
//! key (`Authorization: Bearer KEY` or `X-Api-Key: KEY`) is hashed and compared
//! with every configured key's hash in constant time (`subtle`), all keys
//! always, so timing says nothing about which key or prefix matched. With no
//! keys configured every caller is the admin `anonymous` (the server then
//! listens on loopback only; see `config.rs`), and a loopback address alone does
//! not prove a local caller, so [`check_anonymous_request`] also refuses what a
//! web page or a proxy can send to it.

use std::sync::Arc;

use axum::extract::{FromRef, FromRequestParts};
use axum::http::HeaderMap;
use axum::http::request::Parts;
use sha2::{Digest, Sha256};
use subtle::ConstantTimeEq;

use super::config::{ApiKey, Role};
use super::problem::Problem;

pub const ANONYMOUS: &str = "anonymous";

/// The authenticated caller.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Caller {
    pub name: String,
    pub role: Role,
}

impl Caller {
    pub fn is_admin(&self) -> bool {
        self.role == Role::Admin
    }

    pub fn require_admin(&self) -> Result<(), Problem> {
        if self.is_admin() {
            Ok(())
        } else {
            Err(Problem::forbidden("this endpoint needs an admin key"))
        }
    }

    /// Whether this caller may see a job owned by `owner`.
    pub fn may_see(&self, owner: &str) -> bool {
        self.is_admin() || self.name == owner
    }
}

/// The configured keys, hashed. Cheap to clone (shared), so that the [`Caller`]
/// extractor can take it from any router state through [`FromRef`].
#[derive(Clone)]
pub struct Auth {
    keys: Arc<[([u8; 32], String, Role)]>,
}

impl std::fmt::Debug for Auth {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Auth({} keys)", self.keys.len())
    }
}

fn digest(key: &str) -> [u8; 32] {
    Sha256::digest(key.as_bytes()).into()
}

impl Auth {
    pub fn new(keys: &[ApiKey]) -> Self {
        Self {
            keys: keys
                .iter()
                .map(|k| (digest(&k.key), k.name.clone(), k.role))
                .collect(),
        }
    }

    pub fn anonymous(&self) -> bool {
        self.keys.is_empty()
    }

    pub fn authenticate(&self, headers: &HeaderMap) -> Result<Caller, Problem> {
        if self.anonymous() {
            return Ok(Caller {
                name: ANONYMOUS.into(),
                role: Role::Admin,
            });
        }
        let presented = headers
            .get(axum::http::header::AUTHORIZATION)
            .and_then(|v| v.to_str().ok())
            .and_then(|v| v.strip_prefix("Bearer ").or_else(|| v.strip_prefix("bearer ")))
            .or_else(|| headers.get("x-api-key").and_then(|v| v.to_str().ok()))
            .map(str::trim);
        let Some(presented) = presented.filter(|k| !k.is_empty()) else {
            return Err(Problem::unauthorized(
                "an API key is required (Authorization: Bearer KEY, or X-Api-Key: KEY)",
            ));
        };
        let d = digest(presented);
        let mut found: Option<usize> = None;
        for (i, (k, _, _)) in self.keys.iter().enumerate() {
            if bool::from(k.ct_eq(&d)) {
                found = Some(i);
            }
        }
        match found {
            Some(i) => Ok(Caller {
                name: self.keys[i].1.clone(),
                role: self.keys[i].2,
            }),
            None => Err(Problem::unauthorized("the API key is not valid")),
        }
    }
}

/// Whether a `Host` (or an origin's host), port left out, names this machine's
/// loopback: `localhost`, 127.0.0.0/8 or `[::1]`.
fn is_loopback_host(host_port: &str) -> bool {
    let host = if let Some(rest) = host_port.strip_prefix('[') {
        match rest.split_once(']') {
            Some((h, port)) if port.is_empty() || port.starts_with(':') => h,
            _ => return false,
        }
    } else {
        match host_port.rsplit_once(':') {
            Some((h, port)) if port.bytes().all(|b| b.is_ascii_digit()) => h,
            _ => host_port,
        }
    };
    host.eq_ignore_ascii_case("localhost")
        || host.parse::<std::net::IpAddr>().is_ok_and(|ip| ip.is_loopback())
}

/// Whether an `Origin` is a page served from this machine's loopback (any port).
fn is_loopback_origin(origin: &str) -> bool {
    origin
        .strip_prefix("http://")
        .or_else(|| origin.strip_prefix("https://"))
        .is_some_and(|host| !host.contains('/') && is_loopback_host(host))
}

/// In anonymous mode (every caller is the admin, on a loopback address) refuse, with
/// 403, what does not come straight from a local program:
/// - a `Host` that is not a loopback name: a page on another site whose name was made
///   to resolve to 127.0.0.1 (DNS rebinding) sends its own name;
/// - an `Origin` other than a loopback page or one of `allowed_origins`, or
///   `Sec-Fetch-Site: cross-site`: a cross-site request from a browser (CSRF);
/// - `Forwarded` or `X-Forwarded-For`: a proxy on this machine relays callers from
///   anywhere (configure API keys to serve behind one).
pub fn check_anonymous_request(headers: &HeaderMap, allowed_origins: &[String]) -> Result<(), Problem> {
    let text = |name: &str| headers.get(name).map(|v| v.to_str().unwrap_or("\u{fffd}"));
    if let Some(host) = text("host")
        && !is_loopback_host(host.trim())
    {
        return Err(Problem::forbidden(
            "anonymous mode answers only requests addressed to a loopback name \
             (localhost, 127.0.0.1, [::1]); configure API keys to serve other names",
        ));
    }
    if let Some(origin) = text("origin") {
        let origin = origin.trim();
        if !is_loopback_origin(origin) && !allowed_origins.iter().any(|o| o == origin) {
            return Err(Problem::forbidden(
                "anonymous mode refuses requests from pages of other sites (Origin); \
                 configure API keys or cors.allowed_origins",
            ));
        }
    } else if text("sec-fetch-site").is_some_and(|s| s.eq_ignore_ascii_case("cross-site")) {
        return Err(Problem::forbidden(
            "anonymous mode refuses cross-site requests (Sec-Fetch-Site)",
        ));
    }
    if headers.contains_key("forwarded") || headers.contains_key("x-forwarded-for") {
        return Err(Problem::forbidden(
            "anonymous mode serves local callers only, not requests relayed by a proxy; \
             configure API keys to serve behind one",
        ));
    }
    Ok(())
}

impl<S> FromRequestParts<S> for Caller
where
    S: Send + Sync,
    Auth: FromRef<S>,
{
    type Rejection = Problem;

    async fn from_request_parts(parts: &mut Parts, state: &S) -> Result<Self, Self::Rejection> {
        Auth::from_ref(state).authenticate(&parts.headers)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_and_roles() {
        let auth = Auth::new(&[
            ApiKey {
                name: "app".into(),
                key: "client-key-0123456789".into(),
                role: Role::Client,
            },
            ApiKey {
                name: "ops".into(),
                key: "admin-key-0123456789".into(),
                role: Role::Admin,
            },
        ]);
        let mut h = HeaderMap::new();
        assert_eq!(auth.authenticate(&h).unwrap_err().status.as_u16(), 401);
        h.insert("authorization", "Bearer client-key-0123456789".parse().unwrap());
        let c = auth.authenticate(&h).unwrap();
        assert_eq!((c.name.as_str(), c.role), ("app", Role::Client));
        let mut h = HeaderMap::new();
        h.insert("x-api-key", "admin-key-0123456789".parse().unwrap());
        assert!(auth.authenticate(&h).unwrap().is_admin());
        h.insert("x-api-key", "admin-key-012345678".parse().unwrap());
        assert!(auth.authenticate(&h).is_err());
        assert!(Auth::new(&[]).authenticate(&HeaderMap::new()).unwrap().is_admin());
    }

    #[test]
    fn anonymous_requests_must_come_from_a_local_program() {
        let check = |pairs: &[(&str, &str)]| {
            let mut h = HeaderMap::new();
            for (k, v) in pairs {
                h.insert(
                    axum::http::HeaderName::from_bytes(k.as_bytes()).unwrap(),
                    v.parse().unwrap(),
                );
            }
            check_anonymous_request(&h, &["https://app.example".to_string()])
        };
        for ok in [
            vec![],
            vec![("host", "127.0.0.1:8080")],
            vec![("host", "localhost")],
            vec![("host", "[::1]:80"), ("origin", "http://[::1]:80")],
            vec![("host", "127.0.0.2:1"), ("origin", "http://localhost:5173")],
            vec![("host", "localhost:8080"), ("origin", "https://app.example")],
            vec![("host", "127.0.0.1:8080"), ("sec-fetch-site", "same-origin")],
        ] {
            assert!(check(&ok).is_ok(), "{ok:?}");
        }
        for bad in [
            vec![("host", "evil.example")],
            vec![("host", "evil.example:8080")],
            vec![("host", "127.0.0.1.evil.example")],
            vec![("host", "[::2]:80")],
            vec![("host", "localhost"), ("origin", "https://evil.example")],
            vec![("host", "localhost"), ("origin", "null")],
            vec![("host", "localhost"), ("origin", "http://localhost.evil.example")],
            vec![("host", "localhost"), ("sec-fetch-site", "cross-site")],
            vec![("host", "localhost"), ("x-forwarded-for", "203.0.113.9")],
            vec![("host", "localhost"), ("forwarded", "for=203.0.113.9")],
        ] {
            let e = check(&bad).expect_err(&format!("{bad:?}"));
            assert_eq!(e.status.as_u16(), 403, "{bad:?}");
        }
    }
}
