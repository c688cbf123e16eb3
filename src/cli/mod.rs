//! The `gail` command line: parses arguments, calls the io layer and the
//! engine, formats results. No computation lives here.

pub mod synth;

use clap::{Parser, Subcommand};

#[derive(Debug, Parser)]
#[command(name = "gail", version, about = "Localize photos on 3D models of real places")]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Print the version and exit.
    Version,
    /// Generate a synthetic location (site, photos, cameras, queries, negatives).
    Synth(synth::SynthArgs),
}

pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Version => {
            println!("gail {}", env!("CARGO_PKG_VERSION"));
            Ok(())
        }
        Command::Synth(args) => synth::run(args),
    }
}
