//! `gail serve`: the HTTP localization service.

use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::Arc;

use anyhow::Context;

use crate::engine::pipeline::PipelineOptions;
use crate::service::config::{Overrides, Settings};
use crate::service::pipeline::PipelineLocalizer;
use crate::service::{Application, startup, telemetry};

#[derive(Debug, clap::Args)]
pub struct ServeArgs {
    /// Configuration file (TOML) layered over the defaults (config/default.toml).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Address to listen on (overrides server.listen).
    #[arg(long, value_name = "ADDR:PORT")]
    pub listen: Option<SocketAddr>,
    /// Data directory (overrides server.data_dir).
    #[arg(long, value_name = "DIR")]
    pub data_dir: Option<PathBuf>,
    /// A location folder to load (repeatable; added to locations.paths).
    #[arg(long = "location", value_name = "DIR")]
    pub locations: Vec<PathBuf>,
}

pub fn run(args: ServeArgs) -> anyhow::Result<()> {
    let overrides = Overrides {
        listen: args.listen,
        data_dir: args.data_dir,
        locations: args.locations,
    };
    let settings = Settings::load(args.config.as_deref(), &overrides).context("gail serve")?;
    telemetry::init(&settings.log);
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .context("starting the async runtime")?;
    runtime.block_on(async move {
        let localizer = Arc::new(
            PipelineLocalizer::new(PipelineOptions::default()).with_photo_options(settings.photo_options()),
        );
        let app = Application::build(settings, localizer)
            .await
            .context("gail serve")?;
        eprintln!("gail serve: listening on http://{}", app.local_addr());
        app.run(startup::shutdown_signal()).await.context("gail serve")
    })
}
