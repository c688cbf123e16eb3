//! Layered configuration: `config/default.toml` (compiled in), an optional
//! file, `GAIL__SECTION__KEY` environment variables, then command-line flags.

use std::net::SocketAddr;
use std::path::{Path, PathBuf};

use figment::Figment;
use figment::providers::{Env, Format, Toml};
use serde::Deserialize;

use super::error::ServiceError;

pub const DEFAULT_TOML: &str = include_str!("../../config/default.toml");

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Settings {
    pub server: ServerSettings,
    pub log: LogSettings,
    pub database: DatabaseSettings,
    pub jobs: JobSettings,
    pub api: ApiSettings,
    pub locations: LocationSettings,
    pub auth: AuthSettings,
    pub cors: CorsSettings,
    pub webhooks: WebhookSettings,
    pub cluster: ClusterSettings,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ServerSettings {
    pub listen: SocketAddr,
    pub data_dir: PathBuf,
    pub request_timeout_seconds: u64,
    pub max_body_bytes: usize,
    pub shutdown_grace_seconds: u64,
    pub header_read_timeout_seconds: u64,
    pub max_connections: usize,
    pub metrics_require_admin: bool,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LogSettings {
    pub format: LogFormat,
    pub filter: String,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LogFormat {
    Text,
    Json,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DatabaseSettings {
    pub url: String,
    pub max_connections: u32,
    pub create_if_missing: bool,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JobSettings {
    pub workers: usize,
    pub max_queued: u64,
    pub max_queued_per_client: u64,
    pub retry_after_seconds: u64,
    pub timeout_seconds: u64,
    pub lease_seconds: u64,
    pub max_attempts: u32,
    pub poll_interval_ms: u64,
    pub retention_hours: u64,
    pub cleanup_interval_seconds: u64,
    pub decode_budget_megabytes: u64,
    pub auto_promote: bool,
    pub auto_promote_min_inliers: usize,
    pub auto_promote_max_inlier_rms_px: f64,
    pub auto_promote_min_validation_margin: f64,
    pub auto_promote_max_rotation_accuracy_deg: f64,
    pub auto_promote_max_position_accuracy_m: f64,
    pub auto_promote_max_focal_accuracy_pct: f64,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ApiSettings {
    pub max_wait_seconds: u64,
    pub default_page_size: u32,
    pub max_page_size: u32,
    pub max_image_pixels: u64,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LocationSettings {
    pub root: PathBuf,
    pub paths: Vec<PathBuf>,
    pub max_upload_bytes: u64,
    pub max_unpacked_bytes: u64,
    pub max_upload_entries: u64,
    pub upload_timeout_seconds: u64,
    pub serve: Vec<String>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClusterSettings {
    pub heartbeat_ms: u64,
    pub node_timeout_ms: u64,
    pub poll_interval_ms: u64,
    pub advertise: String,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AuthSettings {
    pub keys: Vec<ApiKey>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    Client,
    Admin,
}

#[derive(Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ApiKey {
    pub name: String,
    pub key: String,
    pub role: Role,
}

impl std::fmt::Debug for ApiKey {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ApiKey")
            .field("name", &self.name)
            .field("key", &"<redacted>")
            .field("role", &self.role)
            .finish()
    }
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CorsSettings {
    pub allowed_origins: Vec<String>,
    pub max_age_seconds: u64,
}

#[derive(Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WebhookSettings {
    pub allowed_hosts: Vec<String>,
    pub secret: String,
    pub signature_header: String,
    pub timeout_seconds: u64,
    pub max_attempts: u32,
    pub initial_backoff_ms: u64,
    pub max_backoff_seconds: u64,
    pub poll_interval_ms: u64,
    pub allowed_ports: Vec<u16>,
    pub allow_private_addresses: bool,
    pub concurrency: usize,
    pub per_host_concurrency: usize,
}

impl std::fmt::Debug for WebhookSettings {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WebhookSettings")
            .field("allowed_hosts", &self.allowed_hosts)
            .field("secret", &"<redacted>")
            .field("signature_header", &self.signature_header)
            .finish_non_exhaustive()
    }
}

/// Overrides from `gail serve` flags (the last layer).
#[derive(Clone, Debug, Default)]
pub struct Overrides {
    pub listen: Option<SocketAddr>,
    pub data_dir: Option<PathBuf>,
    pub locations: Vec<PathBuf>,
}

impl Settings {
    /// The defaults, then `file`, then `GAIL__…` variables of the process environment, then `overrides`.
    pub fn load(file: Option<&Path>, overrides: &Overrides) -> Result<Self, ServiceError> {
        let mut fig = Figment::from(Toml::string(DEFAULT_TOML));
        if let Some(path) = file {
            if !path.is_file() {
                return Err(ServiceError::Config(format!("{}: no such file", path.display())));
            }
            fig = fig.merge(Toml::file(path));
        }
        fig = fig.merge(Env::prefixed("GAIL__").split("__"));
        let mut s: Settings = fig.extract().map_err(|e| ServiceError::Config(e.to_string()))?;
        s.apply(overrides);
        s.validate()?;
        Ok(s)
    }

    /// The defaults with a TOML fragment merged on top (no file, no environment): for tests
    /// and embedding.
    pub fn from_toml(extra: &str) -> Result<Self, ServiceError> {
        let s: Settings = Figment::from(Toml::string(DEFAULT_TOML))
            .merge(Toml::string(extra))
            .extract()
            .map_err(|e| ServiceError::Config(e.to_string()))?;
        s.validate()?;
        Ok(s)
    }

    pub fn apply(&mut self, o: &Overrides) {
        if let Some(l) = o.listen {
            self.server.listen = l;
        }
        if let Some(d) = &o.data_dir {
            self.server.data_dir = d.clone();
        }
        self.locations.paths.extend(o.locations.iter().cloned());
    }

    pub fn validate(&self) -> Result<(), ServiceError> {
        let bad = |m: String| Err(ServiceError::Config(m));
        if self.auth.keys.is_empty() && !self.server.listen.ip().is_loopback() {
            return bad(format!(
                "no API keys are configured (auth.keys), so the server runs anonymously and only on a \
                 loopback address; refusing to listen on {}",
                self.server.listen
            ));
        }
        for k in &self.auth.keys {
            if k.key.len() < 16 {
                return bad(format!("auth key {:?} is shorter than 16 characters", k.name));
            }
        }
        let mut names: Vec<&str> = self.auth.keys.iter().map(|k| k.name.as_str()).collect();
        names.sort_unstable();
        if names.windows(2).any(|w| w[0] == w[1]) {
            return bad("two auth keys share a name".into());
        }
        if self.api.max_wait_seconds >= self.server.request_timeout_seconds {
            return bad("api.max_wait_seconds must be below server.request_timeout_seconds".into());
        }
        if !self.webhooks.allowed_hosts.is_empty() && self.webhooks.secret.is_empty() {
            return bad("webhooks.allowed_hosts is set but webhooks.secret is empty".into());
        }
        if self.api.default_page_size == 0 || self.api.default_page_size > self.api.max_page_size {
            return bad("api.default_page_size must be between 1 and api.max_page_size".into());
        }
        if self.server.header_read_timeout_seconds == 0 || self.server.max_connections == 0 {
            return bad(
                "server.header_read_timeout_seconds and server.max_connections must be at least 1".into(),
            );
        }
        if self.jobs.lease_seconds < 3 || self.jobs.max_attempts == 0 {
            return bad("jobs.lease_seconds must be at least 3 and jobs.max_attempts at least 1".into());
        }
        if self.cluster.heartbeat_ms == 0 || self.cluster.node_timeout_ms < 2 * self.cluster.heartbeat_ms {
            return bad(
                "cluster.heartbeat_ms must be at least 1 and cluster.node_timeout_ms at least twice it"
                    .into(),
            );
        }
        if self.cluster.poll_interval_ms == 0 {
            return bad("cluster.poll_interval_ms must be at least 1".into());
        }
        for p in &self.locations.serve {
            let name = p.strip_suffix('*').unwrap_or(p);
            if name.contains('*') || (p != "*" && name.is_empty()) {
                return bad(format!(
                    "locations.serve: {p:?} is neither a location name, a prefix ending in *, nor *"
                ));
            }
        }
        if self.jobs.decode_budget_megabytes < 16 {
            return bad("jobs.decode_budget_megabytes must be at least 16".into());
        }
        let j = &self.jobs;
        let finite_non_negative = [
            j.auto_promote_max_inlier_rms_px,
            j.auto_promote_max_rotation_accuracy_deg,
            j.auto_promote_max_position_accuracy_m,
            j.auto_promote_max_focal_accuracy_pct,
        ]
        .iter()
        .all(|v| v.is_finite() && *v >= 0.0);
        if !finite_non_negative || !(0.0..1.0).contains(&j.auto_promote_min_validation_margin) {
            return bad("jobs.auto_promote_max_* must be numbers of at least 0 and \
                 jobs.auto_promote_min_validation_margin at least 0 and below 1"
                .into());
        }
        if self.database.max_connections < 2 {
            return bad("database.max_connections must be at least 2".into());
        }
        Ok(())
    }

    pub fn workers(&self) -> usize {
        if self.jobs.workers == 0 {
            std::thread::available_parallelism().map_or(1, |n| n.get())
        } else {
            self.jobs.workers
        }
    }

    pub fn locations_root(&self) -> PathBuf {
        if self.locations.root.as_os_str().is_empty() {
            self.server.data_dir.join("locations")
        } else {
            self.locations.root.clone()
        }
    }

    /// How photos are decoded (by the workers, and for overlays and promotions):
    /// the size limits and the per-decode memory budget.
    pub fn photo_options(&self) -> crate::io::image::PhotoOptions {
        crate::io::image::PhotoOptions {
            max_pixels: self.api.max_image_pixels,
            max_decode_bytes: self.jobs.decode_budget_megabytes.saturating_mul(1 << 20),
            ..Default::default()
        }
    }

    /// The unpacking limits of an uploaded location archive.
    pub fn archive_options(&self) -> crate::io::archive::ArchiveOptions {
        crate::io::archive::ArchiveOptions {
            max_total_bytes: self.locations.max_unpacked_bytes,
            max_entries: self.locations.max_upload_entries,
            ..Default::default()
        }
    }

    /// Whether this node serves the location `name` (`locations.serve`: names, prefixes
    /// ending in `*`, or `*` for all).
    pub fn serves(&self, name: &str) -> bool {
        self.locations.serve.iter().any(|p| match p.strip_suffix('*') {
            Some(prefix) => name.starts_with(prefix),
            None => p == name,
        })
    }

    pub fn anonymous(&self) -> bool {
        self.auth.keys.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_parse_and_are_safe() {
        let s = Settings::from_toml("").unwrap();
        assert!(s.server.listen.ip().is_loopback());
        assert!(s.anonymous());
        assert_eq!(s.database.url, "");
        assert!(s.serves("anything"), "every location by default");
    }

    #[test]
    fn serve_patterns_shard_the_catalog() {
        let s = Settings::from_toml("[locations]\nserve = [\"paris\", \"it-*\"]").unwrap();
        assert!(s.serves("paris") && s.serves("it-roma") && s.serves("it-"));
        assert!(!s.serves("paris-2") && !s.serves("fr-lyon") && !s.serves("i"));
        let none = Settings::from_toml("[locations]\nserve = []").unwrap();
        assert!(!none.serves("paris"));
    }

    #[test]
    fn refuses_public_anonymous_listen_and_typos() {
        let e = Settings::from_toml("[server]\nlisten = \"0.0.0.0:8080\"").unwrap_err();
        assert!(e.to_string().contains("loopback"), "{e}");
        let ok = Settings::from_toml(
            "[server]\nlisten = \"0.0.0.0:8080\"\n[auth]\nkeys = [{ name = \"a\", key = \"0123456789abcdef\", role = \"admin\" }]",
        );
        assert!(ok.is_ok(), "{:?}", ok.err());
        let e = Settings::from_toml("[locations]\nserve = [\"a*b\"]").unwrap_err();
        assert!(e.to_string().contains("locations.serve"), "{e}");
        let e = Settings::from_toml("[jobs]\nworkerz = 3").unwrap_err();
        assert!(e.to_string().contains("workerz"), "{e}");
    }
}
