//! `fiberlut bake SCENE.toml [--out DIR]`.

use std::io::IsTerminal;
use std::path::PathBuf;

use clap::Args;

use crate::bake::run::{bake, BakeOptions, Status};

#[derive(Args, Debug)]
pub struct BakeArgs {
    /// Scene manifest (TOML); luts/default.toml is the default scene
    pub manifest: PathBuf,
    /// Output folder (overrides the manifest's [output] dir)
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the summary as JSON
    #[arg(long)]
    pub json: bool,
}

/// Run `fiberlut bake`.
pub fn run(args: BakeArgs) -> anyhow::Result<()> {
    let report = bake(
        &args.manifest,
        &BakeOptions {
            out: args.out.clone(),
            progress: std::io::stderr().is_terminal(),
        },
    )?;
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
        return Ok(());
    }
    println!(
        "baked {} into {}",
        args.manifest.display(),
        report.out_dir.display()
    );
    println!(
        "{:<18}{:<13}{:<7}{:<20}{:>9}{:>12}{:>9}  status",
        "material", "model", "repr", "resolution", "bytes", "max error", "seconds"
    );
    for m in &report.materials {
        let err = m
            .max_error
            .map_or("-".to_string(), |e| format!("{:.3}%", 100.0 * e));
        let status = match &m.status {
            Status::Baked => "baked".to_string(),
            Status::Cached => "cached (no work)".to_string(),
            Status::Duplicate { of } => format!("identical to {of}: reused"),
        };
        println!(
            "{:<18}{:<13}{:<7}{:<20}{:>9}{:>12}{:>9.2}  {}",
            m.name, m.model, m.representation, m.resolution, m.bytes, err, m.seconds, status
        );
    }
    let all_cached = report.materials.iter().all(|m| m.status == Status::Cached);
    if all_cached {
        println!("nothing to do: every material is unchanged since the last bake");
    }
    println!("skipped:");
    for m in &report.materials {
        if !m.skipped.is_empty() {
            println!("  {}: {}", m.name, m.skipped.join("; "));
        }
    }
    println!("max error: S-weighted relative L2 of the table against its source at random non-node points");
    Ok(())
}
