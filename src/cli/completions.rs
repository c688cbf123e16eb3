//! `gail completions SHELL`: the shell completion script, from the same clap
//! definition the command line parses with (`clap_complete`).

use clap::CommandFactory;
use clap_complete::Shell;

#[derive(Debug, clap::Args)]
#[command(after_help = "\
Examples:
  gail completions bash > /etc/bash_completion.d/gail
  gail completions zsh > \"${fpath[1]}/_gail\"
  gail completions fish > ~/.config/fish/completions/gail.fish")]
pub struct CompletionsArgs {
    /// The shell to complete for.
    #[arg(value_enum)]
    pub shell: Shell,
}

pub fn run(args: CompletionsArgs) -> anyhow::Result<()> {
    let mut cmd = super::Cli::command();
    let mut out = std::io::stdout().lock();
    clap_complete::generate(args.shell, &mut cmd, "gail", &mut out);
    Ok(())
}
