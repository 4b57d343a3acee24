//! `fiberlut report SCENE.toml [--out DIR] [--quick] [--docs DIR]`.

use std::io::IsTerminal;
use std::path::PathBuf;

use anyhow::Context;
use clap::Args;

use crate::bake::manifest::Manifest;
use crate::report::{measure, write_report, Effort, ReportOptions};

#[derive(Args, Debug)]
pub struct ReportArgs {
    /// Scene manifest (TOML); luts/default.toml is the default scene
    pub manifest: PathBuf,
    /// Output folder (default: `report` inside the manifest's output folder)
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Small path counts and few settings: seconds instead of minutes, noisy numbers
    #[arg(long)]
    pub quick: bool,
    /// Also write accuracy.md and performance.md (and their figures) into this folder
    #[arg(long)]
    pub docs: Option<PathBuf>,
    /// Print report.json to stdout as well
    #[arg(long)]
    pub json: bool,
}

/// Run `fiberlut report`.
pub fn run(args: ReportArgs) -> anyhow::Result<()> {
    let out = match &args.out {
        Some(o) => o.clone(),
        None => {
            let shown = args.manifest.display().to_string();
            let text = std::fs::read_to_string(&args.manifest)
                .with_context(|| format!("reading {shown}"))?;
            let m = Manifest::parse(&text, &shown)?;
            args.manifest
                .parent()
                .unwrap_or(std::path::Path::new("."))
                .join(&m.output.dir)
                .join("report")
        }
    };
    let command = std::iter::once("fiberlut".to_string())
        .chain(std::env::args().skip(1))
        .collect::<Vec<_>>()
        .join(" ");
    let opts = ReportOptions {
        out: out.clone(),
        effort: if args.quick {
            Effort::Quick
        } else {
            Effort::Full
        },
        docs: args.docs.clone(),
        progress: std::io::stderr().is_terminal(),
        command,
    };
    let report = measure(&args.manifest, &opts)?;
    write_report(&report, &out, args.docs.as_deref())?;
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        let holds = report.claim.iter().filter(|c| c.ratio <= 0.5).count();
        println!("report written to {}", out.join("index.html").display());
        println!(
            "the seed's claim (deon14 R-lobe error at most half the best separable model's) holds in {holds} of {} settings",
            report.claim.len()
        );
        if let Some(d) = &args.docs {
            println!("docs written to {}", d.display());
        }
    }
    Ok(())
}
