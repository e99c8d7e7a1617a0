//! Entry point of the `biped` binary: parse the command line, run, map errors to exit codes.
#![forbid(unsafe_code)]

use biped_cli::{run, Cli};
use std::process::ExitCode;

fn main() -> ExitCode {
    // clap prints its own errors and exits with code 2 (0 for --help/--version).
    let cli = Cli::parse_with_generated_help();
    match run(&cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
