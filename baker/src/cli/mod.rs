//! Command-line front end. Each subcommand lives in its own module with an `Args` struct
//! (clap) and a `run` function; this module only dispatches. Angles are degrees here.

use clap::{Parser, Subcommand};

pub mod mc;

/// fiberlut: precomputed fiber scattering tables.
#[derive(Parser, Debug)]
#[command(name = "fiberlut", version, about)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// The Monte Carlo ground truth at one θi (contract.md §2, §3).
    Mc(mc::McArgs),
}

/// Run one parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Mc(args) => mc::run(args),
    }
}
