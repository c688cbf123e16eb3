use std::process::ExitCode;

use clap::Parser;

/// Errors print as one line, their causes joined (`error: outer: cause: cause`,
/// [`gail::cli::error_chain`]), never a
/// backtrace (not even with `RUST_BACKTRACE` set); the exit code is 1. An error the command
/// has reported already (`gail serve` in JSON log mode logs it as a JSON line) is not printed
/// again.
fn main() -> ExitCode {
    match gail::cli::run(gail::cli::Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            if e.downcast_ref::<gail::cli::Reported>().is_none() {
                eprintln!("error: {}", gail::cli::error_chain(&e));
            }
            ExitCode::FAILURE
        }
    }
}
