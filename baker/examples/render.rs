//! Render the four-panel fiber comparison (docs/render.md), front-lit and back-lit:
//!
//! `cargo run --release -p fiberlut-bake --example render -- --out DIR [--width W --height H
//! --spp N --seed S --env-samples K --bounces B --exposure E --mc-table FILE --preview]`
//!
//! Writes `DIR/{front,back}_{chiang16,deon14,deon14_table,mc_table}.png` and the 2×2
//! composites `DIR/render_{front,back}.png`, and prints each panel's render time.
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use clap::Parser;
use fiberlut_bake::render::{render_views, write_views, RenderConfig};

#[derive(Parser)]
#[command(about = "Render the fiber comparison panels as PNG")]
struct Args {
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// Start from the small preview settings (160x120, 4 spp) instead of the full quality.
    #[arg(long)]
    preview: bool,
    #[arg(long)]
    width: Option<u32>,
    #[arg(long)]
    height: Option<u32>,
    /// Camera samples per pixel.
    #[arg(long)]
    spp: Option<u32>,
    #[arg(long)]
    seed: Option<u64>,
    /// Environment directions per fiber vertex.
    #[arg(long)]
    env_samples: Option<u32>,
    /// Fiber-to-fiber bounces after the first hit.
    #[arg(long)]
    bounces: Option<u32>,
    #[arg(long)]
    exposure: Option<f32>,
    /// The MC-fitted table (default: luts/default/mc_medium_brown.flut).
    #[arg(long)]
    mc_table: Option<PathBuf>,
}

fn main() -> anyhow::Result<()> {
    let a = Args::parse();
    let mut cfg = if a.preview {
        RenderConfig::preview()
    } else {
        RenderConfig::default()
    };
    cfg.width = a.width.unwrap_or(cfg.width);
    cfg.height = a.height.unwrap_or(cfg.height);
    cfg.samples_per_pixel = a.spp.unwrap_or(cfg.samples_per_pixel);
    cfg.seed = a.seed.unwrap_or(cfg.seed);
    cfg.env_samples = a.env_samples.unwrap_or(cfg.env_samples);
    cfg.bounces = a.bounces.unwrap_or(cfg.bounces);
    cfg.exposure = a.exposure.unwrap_or(cfg.exposure);
    if let Some(t) = a.mc_table {
        cfg.mc_table = t;
    }
    let t0 = Instant::now();
    let views = render_views(&cfg).context("rendering")?;
    let render_s = t0.elapsed().as_secs_f64();
    for v in &views {
        for p in &v.panels {
            println!(
                "{:5} {:12} {:7.2} s  {}",
                v.name, p.name, p.seconds, p.label
            );
        }
    }
    let files = write_views(&views, &a.out).context("writing the PNGs")?;
    println!(
        "{}x{}, {} spp, {} env samples, {} bounces: rendered in {:.1} s on {} threads; wrote {} files to {}",
        cfg.width,
        cfg.height,
        cfg.samples_per_pixel,
        cfg.env_samples,
        cfg.bounces,
        render_s,
        rayon::current_num_threads(),
        files.len(),
        a.out.display()
    );
    Ok(())
}
