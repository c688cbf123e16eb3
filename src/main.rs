use clap::Parser;

fn main() -> anyhow::Result<()> {
    gail::cli::run(gail::cli::Cli::parse())
}
