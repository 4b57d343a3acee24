//! Command-line front end. Each subcommand lives in its own module with an `Args` struct
//! (clap) and a `run` function; this module only dispatches. Angles are degrees here.

use clap::{Parser, Subcommand};

/// fiberlut: precomputed fiber scattering tables.
#[derive(Parser, Debug)]
#[command(name = "fiberlut", version, about)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {}

/// Run one parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {}
}
