//! The `gail` command line: parses arguments, calls the io layer and the
//! engine, formats results. No computation lives here.

pub mod completions;
pub mod demo;
pub mod eval;
pub mod healthcheck;
pub mod import;
pub mod index;
pub mod localize;
pub mod progress;
pub mod serve;
pub mod synth;

use clap::{Parser, Subcommand};

/// An error the command has reported itself already (as a JSON log line, say): `main`
/// exits with 1 without printing it again.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct Reported(pub String);

/// An error and its causes on one line, `outer: cause: cause` (what `{:#}` prints), a
/// cause left out where the message before it says it already (`"{path}: {source}"`
/// messages with the same `source()`), never a backtrace.
pub fn error_chain(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain() {
        let msg = cause.to_string();
        if msg.is_empty() || out.contains(&msg) {
            continue;
        }
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(&msg);
    }
    out
}

const EXAMPLES: &str = "\
Examples:
  gail synth --out site --seed 1            a generated location
  gail index --location site                build its cache
  gail localize --location site photo.jpg   one JSON result per photo
  gail serve --listen localhost:8080 --location site
  gail healthcheck http://127.0.0.1:8080    exit 0 when the server answers
  gail completions bash > /etc/bash_completion.d/gail

Run `gail help COMMAND` for a command's options.";

#[derive(Debug, Parser)]
#[command(
    name = "gail",
    version,
    about = "Localize photos on 3D models of real places",
    after_help = EXAMPLES
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Print the version and exit.
    Version,
    /// Import calibrated photos (COLMAP, Bundler, Open3D) and a mesh as a location.
    Import(import::ImportArgs),
    /// Export a location's cameras as COLMAP text or Bundler.
    Export(import::ExportArgs),
    /// Generate a synthetic location (site, photos, cameras, queries, negatives).
    Synth(synth::SynthArgs),
    /// Run the HTTP localization service.
    Serve(serve::ServeArgs),
    /// Localize a location's query photos the direct way and compare with the truth.
    Demo(demo::DemoArgs),
    /// Localize photos on the given locations: one JSON result per photo on stdout.
    Localize(localize::LocalizeArgs),
    /// Leave-one-out evaluation of a location (plus negatives): table and JSON report.
    Eval(eval::EvalArgs),
    /// Build or refresh a location's support features and retrieval index (DIR/.gail-cache/).
    Index(index::IndexArgs),
    /// Ask a running server whether it is alive (/healthz) or ready (/readyz): exit 0 or 1.
    Healthcheck(healthcheck::HealthcheckArgs),
    /// Print a shell completion script (bash, zsh, fish, elvish, powershell) on stdout.
    Completions(completions::CompletionsArgs),
}

pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Version => {
            println!("gail {}", env!("CARGO_PKG_VERSION"));
            Ok(())
        }
        Command::Import(args) => import::run_import(args),
        Command::Export(args) => import::run_export(args),
        Command::Synth(args) => synth::run(args),
        Command::Serve(args) => serve::run(args),
        Command::Demo(args) => demo::run(args),
        Command::Localize(args) => localize::run(args),
        Command::Eval(args) => eval::run(args),
        Command::Index(args) => index::run(args),
        Command::Healthcheck(args) => healthcheck::run(args),
        Command::Completions(args) => completions::run(args),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn error_chains_on_one_line() {
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "no such file");
        let e = anyhow::Error::new(io)
            .context("reading a.json")
            .context("gail index");
        assert_eq!(error_chain(&e), "gail index: reading a.json: no such file");
        // A message that names its source already says it once.
        let file = crate::service::error::ServiceError::file(
            "data",
            std::io::Error::new(std::io::ErrorKind::PermissionDenied, "denied"),
        );
        let e = anyhow::Error::new(file).context("gail serve");
        assert_eq!(error_chain(&e), "gail serve: data: denied");
    }

    #[test]
    fn the_command_line_is_consistent() {
        use clap::CommandFactory;
        Cli::command().debug_assert();
    }
}
