//! The `fiberlut` command line (contract.md §2). Errors are reported on stderr as one line
//! with a non-zero exit status.
use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let cli = fiberlut_bake::cli::Cli::parse();
    match fiberlut_bake::cli::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
