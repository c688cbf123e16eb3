//! `gail healthcheck`: asks a running server's `/healthz` (alive) or `/readyz`
//! (ready to localize) and exits 0 when it answers 2xx, 1 otherwise with the
//! reason on stderr. For container health checks and scripts: no shell, curl
//! or wget needed in the image.

use std::net::{IpAddr, Ipv4Addr, Ipv6Addr, SocketAddr};
use std::path::PathBuf;
use std::time::Duration;

use anyhow::{Context, bail};

use crate::service::config::{Overrides, Settings};

#[derive(Debug, clap::Args)]
#[command(after_help = "\
Examples:
  gail healthcheck                          the address in server.listen (config, GAIL__ variables)
  gail healthcheck localhost:8080
  gail healthcheck --ready http://10.0.0.5:8080
  HEALTHCHECK CMD [\"gail\", \"healthcheck\", \"http://127.0.0.1:8080\"]   (a Dockerfile)")]
pub struct HealthcheckArgs {
    /// The server: a base URL (http://host:port) or an address (host:port). Default:
    /// server.listen of the configuration (default.toml, --config, GAIL__ variables),
    /// a wildcard address (0.0.0.0, ::) asked on its loopback.
    #[arg(value_name = "URL|ADDR")]
    pub target: Option<String>,
    /// Ask /readyz (database and storage writable, locations loaded) instead of /healthz.
    #[arg(long)]
    pub ready: bool,
    /// Seconds to wait for the connection and the answer.
    #[arg(long, value_name = "SECONDS", default_value_t = 3,
        value_parser = clap::value_parser!(u64).range(1..=300))]
    pub timeout: u64,
    /// Configuration file (as `gail serve --config`) whose server.listen is the default target.
    #[arg(long, value_name = "FILE", conflicts_with = "target")]
    pub config: Option<PathBuf>,
}

pub fn run(args: HealthcheckArgs) -> anyhow::Result<()> {
    let base = match &args.target {
        Some(t) => base_url(t),
        None => {
            let settings = Settings::load(args.config.as_deref(), &Overrides::default())
                .context("reading the configuration for the server's address")?;
            format!("http://{}", asked_addr(settings.server.listen))
        }
    };
    let url = format!("{base}{}", if args.ready { "/readyz" } else { "/healthz" });
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .context("starting the async runtime")?;
    let status = runtime
        .block_on(check(&url, Duration::from_secs(args.timeout)))
        .with_context(|| format!("healthcheck {url}"))?;
    println!("{url}: {status}");
    Ok(())
}

/// `host:port` → `http://host:port`; a URL as given, without a trailing slash.
pub fn base_url(target: &str) -> String {
    let t = target.trim().trim_end_matches('/');
    if t.contains("://") {
        t.to_string()
    } else {
        format!("http://{t}")
    }
}

/// Where to ask a server listening on `listen`: a wildcard address on its loopback.
pub fn asked_addr(listen: SocketAddr) -> SocketAddr {
    let ip = match listen.ip() {
        IpAddr::V4(ip) if ip.is_unspecified() => IpAddr::V4(Ipv4Addr::LOCALHOST),
        IpAddr::V6(ip) if ip.is_unspecified() => IpAddr::V6(Ipv6Addr::LOCALHOST),
        ip => ip,
    };
    SocketAddr::new(ip, listen.port())
}

/// GET `url` within `timeout`: the status when it is 2xx, else why not.
async fn check(url: &str, timeout: Duration) -> anyhow::Result<reqwest::StatusCode> {
    let client = reqwest::Client::builder()
        .timeout(timeout)
        .connect_timeout(timeout)
        .no_proxy()
        .redirect(reqwest::redirect::Policy::none())
        .build()
        .context("building the HTTP client")?;
    let res = client.get(url).send().await?;
    let status = res.status();
    if status.is_success() {
        return Ok(status);
    }
    let body = res.text().await.unwrap_or_default();
    let body: String = body.trim().chars().take(400).collect();
    if body.is_empty() {
        bail!("answered {status}")
    }
    bail!("answered {status}: {body}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn targets() {
        assert_eq!(base_url("localhost:8080"), "http://localhost:8080");
        assert_eq!(base_url("https://gail.example.org/"), "https://gail.example.org");
        assert_eq!(
            asked_addr("0.0.0.0:8080".parse().unwrap()),
            "127.0.0.1:8080".parse().unwrap()
        );
        assert_eq!(asked_addr("[::]:9".parse().unwrap()), "[::1]:9".parse().unwrap());
        assert_eq!(
            asked_addr("10.1.2.3:80".parse().unwrap()),
            "10.1.2.3:80".parse().unwrap()
        );
    }
}
