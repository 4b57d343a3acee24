//! `fiberlut bake SCENE.toml [--out DIR] [--shard I/N [--shard-out FILE]]`.

use std::io::IsTerminal;
use std::path::PathBuf;

use clap::Args;

use crate::bake::output::writer::Status;
use crate::bake::plan::Prepared;
use crate::bake::run::{bake, BakeOptions};
use crate::bake::shard::{bake_shard, shard_file_name, ShardOptions};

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
    /// Bake only shard I of N (0-based, 0 <= I < N) into a shard file for `fiberlut merge`;
    /// the file is DIR/shard-I-of-N.fls with DIR from --out (else the manifest's [output] dir)
    #[arg(long, value_name = "I/N", value_parser = parse_shard, allow_hyphen_values = true)]
    pub shard: Option<(usize, usize)>,
    /// With --shard: write the shard file here instead
    #[arg(long, value_name = "FILE", requires = "shard")]
    pub shard_out: Option<PathBuf>,
}

/// Parse `I/N` with 0 <= I < N (0-based, as Slurm array and Kubernetes indices are).
fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let (i, n) = s
        .split_once('/')
        .ok_or_else(|| format!("'{s}' is not I/N (e.g. 0/4: the first of four shards)"))?;
    let i: usize = i
        .trim()
        .parse()
        .map_err(|_| format!("shard index '{i}' is not a non-negative integer"))?;
    let n: usize = n
        .trim()
        .parse()
        .map_err(|_| format!("shard count '{n}' is not a positive integer"))?;
    if n == 0 {
        return Err("the shard count N must be at least 1".into());
    }
    if i >= n {
        return Err(format!(
            "shard index {i} is out of range for {n} shards (indices are 0-based: 0..={})",
            n - 1
        ));
    }
    Ok((i, n))
}

/// `fiberlut bake --shard I/N`.
fn run_shard(args: &BakeArgs, index: usize, count: usize) -> anyhow::Result<()> {
    let file = match &args.shard_out {
        Some(f) => f.clone(),
        None => {
            let dir = match &args.out {
                Some(d) => d.clone(),
                None => Prepared::read(&args.manifest)?.output_dir,
            };
            dir.join(shard_file_name(index, count))
        }
    };
    let r = bake_shard(&args.manifest, &ShardOptions { index, count, file })?;
    if args.json {
        println!("{}", serde_json::to_string(&r)?);
        return Ok(());
    }
    println!(
        "baked shard {}/{} of {} into {}",
        r.index,
        r.count,
        args.manifest.display(),
        r.file.display()
    );
    println!(
        "units {}..{} of {} (estimated {:.1} of {:.1} single-thread seconds); manifest hash {}",
        r.units[0],
        r.units[1],
        r.units_total,
        r.estimated_seconds,
        r.estimated_seconds_total,
        &r.manifest_hash[..16]
    );
    println!(
        "{:<18}{:>8}{:>8}{:>9}",
        "material", "units", "parts", "seconds"
    );
    for m in &r.materials {
        println!(
            "{:<18}{:>8}{:>8}{:>9.2}",
            m.name, m.units, m.parts, m.seconds
        );
    }
    if r.materials.is_empty() {
        println!("(no units: more shards than units; the shard file is still needed by merge)");
    }
    Ok(())
}

/// Run `fiberlut bake`.
pub fn run(args: BakeArgs) -> anyhow::Result<()> {
    if let Some((index, count)) = args.shard {
        return run_shard(&args, index, count);
    }
    let started = std::time::Instant::now();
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
    println!(
        "time: {:.2} s wall clock for the whole bake on {} threads (per material: the seconds column)",
        started.elapsed().as_secs_f64(),
        rayon::current_num_threads()
    );
    Ok(())
}
