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
    // Per panel: mean linear radiance over the image, and the mean absolute difference from
    // the analytic deon14 panel relative to that panel's mean (same pixels, same random
    // numbers, so this is the models' difference plus the noise their weights differ by).
    for v in &views {
        let mean = |px: &[[f32; 3]]| {
            let mut m = [0.0f64; 3];
            for p in px {
                for c in 0..3 {
                    m[c] += p[c] as f64 / px.len() as f64;
                }
            }
            m
        };
        let reference = v.panels.iter().find(|p| p.name == "deon14");
        for p in &v.panels {
            let m = mean(&p.image.pixels);
            let rel = reference.map(|r| {
                let rm = mean(&r.image.pixels);
                let d: f64 = p
                    .image
                    .pixels
                    .iter()
                    .zip(&r.image.pixels)
                    .map(|(a, b)| (0..3).map(|c| (a[c] - b[c]).abs() as f64).sum::<f64>())
                    .sum::<f64>()
                    / p.image.pixels.len() as f64;
                d / (rm[0] + rm[1] + rm[2])
            });
            println!(
                "{:5} {:12} mean RGB {:.4} {:.4} {:.4}  mean |diff| vs deon14 {:.3}",
                v.name,
                p.name,
                m[0],
                m[1],
                m[2],
                rel.unwrap_or(0.0)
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
