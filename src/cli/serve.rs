//! `gail serve`: the HTTP localization service.

use std::net::{SocketAddr, ToSocketAddrs};
use std::path::PathBuf;
use std::sync::Arc;

use anyhow::Context;

use crate::engine::pipeline::PipelineOptions;
use crate::service::config::{LogFormat, Overrides, Settings};
use crate::service::pipeline_localizer::PipelineLocalizer;
use crate::service::{Application, startup, telemetry};

#[derive(Debug, clap::Args)]
#[command(after_help = "\
Examples:
  gail serve --location path/to/LOCATION_DIR
  gail serve --listen localhost:9000 --data-dir /var/lib/gail/data --location sites/sceaux
  GAIL__AUTH__KEYS='[{name=\"app\",key=\"a-secret-of-16-chars-or-more\",role=\"client\"}]' \\
    gail serve --listen 0.0.0.0:8080
  gail serve --config gail.toml      (any subset of config/default.toml)")]
pub struct ServeArgs {
    /// Configuration file (TOML) layered over the defaults (config/default.toml).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Address to listen on, HOST:PORT (an IP address or a host name, resolved; an IPv4
    /// address preferred), overriding server.listen [default: 127.0.0.1:8080].
    #[arg(long, value_name = "HOST:PORT", value_parser = parse_listen)]
    pub listen: Option<SocketAddr>,
    /// Data directory (overrides server.data_dir) [default: gail-data].
    #[arg(long, value_name = "DIR")]
    pub data_dir: Option<PathBuf>,
    /// A location folder to load (repeatable; added to locations.paths).
    #[arg(long = "location", value_name = "DIR")]
    pub locations: Vec<PathBuf>,
}

/// `HOST:PORT` → the address to bind: an IP address as given, a host name resolved (the
/// first IPv4 address it has, else the first address).
pub fn parse_listen(s: &str) -> Result<SocketAddr, String> {
    if let Ok(a) = s.parse::<SocketAddr>() {
        return Ok(a);
    }
    let addrs: Vec<SocketAddr> = s
        .to_socket_addrs()
        .map_err(|e| format!("{s:?} is not HOST:PORT that resolves: {e}"))?
        .collect();
    addrs
        .iter()
        .find(|a| a.is_ipv4())
        .or(addrs.first())
        .copied()
        .ok_or_else(|| format!("{s:?} resolves to no address"))
}

pub fn run(args: ServeArgs) -> anyhow::Result<()> {
    let overrides = Overrides {
        listen: args.listen,
        data_dir: args.data_dir,
        locations: args.locations,
    };
    let settings = Settings::load(args.config.as_deref(), &overrides).context("gail serve")?;
    telemetry::init(&settings.log);
    let json = settings.log.format == LogFormat::Json;
    let served = serve(settings);
    match served {
        // JSON lines only on stderr: the error is one more of them.
        Err(e) if json => {
            let message = crate::cli::error_chain(&e);
            tracing::error!(error = %message, "gail serve stopped");
            Err(crate::cli::Reported(message).into())
        }
        other => other,
    }
}

fn serve(settings: Settings) -> anyhow::Result<()> {
    let json = settings.log.format == LogFormat::Json;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .context("starting the async runtime")?;
    runtime.block_on(async move {
        let localizer = Arc::new(
            PipelineLocalizer::new(PipelineOptions::default())
                .context("the pipeline's options")?
                .with_photo_options(settings.photo_options()),
        );
        let app = Application::build(settings, localizer)
            .await
            .context("gail serve")?;
        let url = format!("http://{}", app.local_addr());
        if json {
            tracing::info!(url = %url, "gail serve: listening");
        } else {
            eprintln!("gail serve: listening on {url}");
        }
        app.run(startup::shutdown_signal()).await.context("gail serve")
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn listen_addresses() {
        assert_eq!(parse_listen("127.0.0.1:80"), Ok("127.0.0.1:80".parse().unwrap()));
        assert_eq!(parse_listen("[::1]:80"), Ok("[::1]:80".parse().unwrap()));
        let local = parse_listen("localhost:8080").unwrap();
        assert!(local.ip().is_loopback() && local.port() == 8080, "{local}");
        assert!(parse_listen("localhost").is_err(), "a port is needed");
        assert!(parse_listen("127.0.0.1:99999").is_err());
    }
}
