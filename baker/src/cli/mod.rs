//! Command-line front end. Each subcommand lives in its own module with an `Args` struct
//! (clap) and a `run` function; this module only dispatches. Angles are degrees here.

use clap::{Parser, Subcommand};

pub mod albedo;
pub mod bake;
pub mod eval;
pub mod inspect;
pub mod lut;
pub mod mc;
pub mod merge;
pub mod params;
pub mod points;
pub mod report;
pub mod sample;
pub mod source;
pub mod stress;

/// fiberlut: precomputed fiber scattering tables.
#[derive(Parser, Debug)]
#[command(name = "fiberlut", version, about)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Bake the tables a scene manifest asks for
    Bake(bake::BakeArgs),
    /// S per lobe and total at one point, or a batch from --points FILE.csv
    Eval(eval::EvalArgs),
    /// Importance samples of a baked table
    Sample(sample::SampleArgs),
    /// Per-lobe and total directional albedo by quadrature
    Albedo(albedo::AlbedoArgs),
    /// What a table file holds
    Inspect(inspect::InspectArgs),
    /// The Monte Carlo ground truth at one θi
    Mc(mc::McArgs),
    /// Accuracy and performance report with plots
    Report(report::ReportArgs),
    /// Merge the shard files of a sharded bake into the files a whole bake writes
    Merge(merge::MergeArgs),
    /// Random and exact-boundary checks of a model or table (NaN, Inf, negatives, pdf)
    Stress(stress::StressArgs),
}

/// Run one parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Bake(a) => bake::run(a),
        Command::Eval(a) => eval::run(a),
        Command::Sample(a) => sample::run(a),
        Command::Albedo(a) => albedo::run(a),
        Command::Inspect(a) => inspect::run(a),
        Command::Mc(args) => mc::run(args),
        Command::Report(a) => report::run(a),
        Command::Merge(a) => merge::run(a),
        Command::Stress(a) => stress::run(a),
    }
}
