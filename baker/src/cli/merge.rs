//! `fiberlut merge SHARD... --out DIR`: the shard files of a sharded bake
//! (`fiberlut bake --shard I/N`) into the files a whole bake writes.

use std::path::PathBuf;

use clap::Args;

use crate::bake::output::writer::Status;
use crate::bake::shard::merge;

#[derive(Args, Debug)]
pub struct MergeArgs {
    /// The shard files, all N of one bake, in any order
    #[arg(required = true, value_name = "SHARD")]
    pub shards: Vec<PathBuf>,
    /// Output folder (the files `fiberlut bake --out DIR` would write)
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Print the summary as JSON
    #[arg(long)]
    pub json: bool,
}

/// Run `fiberlut merge`.
pub fn run(args: MergeArgs) -> anyhow::Result<()> {
    let r = merge(&args.shards, &args.out)?;
    if args.json {
        println!("{}", serde_json::to_string(&r)?);
        return Ok(());
    }
    println!(
        "merged {} shards of {} into {}",
        r.shards.len(),
        r.manifest,
        r.out_dir.display()
    );
    println!(
        "{:<18}{:<13}{:<7}{:<20}{:>9}{:>12}  status",
        "material", "model", "repr", "resolution", "bytes", "max error"
    );
    for m in &r.materials {
        let err = m
            .max_error
            .map_or("-".to_string(), |e| format!("{:.3}%", 100.0 * e));
        let status = match &m.status {
            Status::Duplicate { of } => format!("identical to {of}: reused"),
            _ => "merged".to_string(),
        };
        println!(
            "{:<18}{:<13}{:<7}{:<20}{:>9}{:>12}  {}",
            m.name, m.model, m.representation, m.resolution, m.bytes, err, status
        );
    }
    Ok(())
}
