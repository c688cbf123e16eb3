//! API keys: who is calling, and may they.
//!
//! Keys come from the configuration with a role (client or admin). A presented
//! key (`Authorization: Bearer KEY` or `X-Api-Key: KEY`) is hashed and compared
//! with every configured key's hash in constant time (`subtle`), all keys
//! always, so timing says nothing about which key or prefix matched. With no
//! keys configured every caller is the admin `anonymous` (the server then
//! listens on loopback only; see `config.rs`).

use axum::extract::FromRequestParts;
use axum::http::HeaderMap;
use axum::http::request::Parts;
use sha2::{Digest, Sha256};
use subtle::ConstantTimeEq;

use super::config::{ApiKey, Role};
use super::problem::Problem;
use super::state::AppState;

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

#[derive(Clone)]
pub struct Auth {
    keys: Vec<([u8; 32], String, Role)>,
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

impl FromRequestParts<AppState> for Caller {
    type Rejection = Problem;

    async fn from_request_parts(parts: &mut Parts, state: &AppState) -> Result<Self, Self::Rejection> {
        state.auth.authenticate(&parts.headers)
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
}
