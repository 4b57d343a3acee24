//! `fiberlut stress (--model M [params] | --lut FILE [--material NAME]) [--count N] [--seed S]
//! [--json]`: random and exact-boundary evaluations, samples and albedos, with counts of every
//! property violation (NaN, ∞, negative, pdf mismatch, …) and the worst cases
//! ([`crate::stress`]). Exits non-zero when anything fails.

use anyhow::{bail, Context};
use clap::Args;
use fiberlut::Lut;
use serde::Serialize;

use super::inspect::load;
use super::lut::{material, param_axes, select, TableArgs};
use super::params::{options, parse_model, ParamArgs, ParamsJson};
use crate::model::registry::build;
use crate::stress::{stress_model, stress_table, StressOptions, StressReport};

#[derive(Args, Debug)]
pub struct StressArgs {
    /// Model: marschner03, deon11, chiang16 or deon14
    #[arg(long, conflicts_with = "lut", required_unless_present = "lut")]
    pub model: Option<String>,
    /// A baked .flut table instead of a model
    #[arg(long)]
    pub lut: Option<std::path::PathBuf>,
    #[command(flatten)]
    pub table: TableArgs,
    #[command(flatten)]
    pub params: ParamArgs,
    /// Near-field offset h in [-1, 1] (chiang16 only)
    #[arg(long, allow_hyphen_values = true)]
    pub h: Option<f64>,
    /// Random points after the exact-boundary ones (each: an evaluation, and a sample for a table)
    #[arg(long, default_value_t = 100_000)]
    pub count: u64,
    /// Seed of the random points
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Print JSON (one document)
    #[arg(long)]
    pub json: bool,
}

/// Most random points one run accepts.
pub const MAX_COUNT: u64 = 1_000_000_000;

#[derive(Serialize)]
struct StressJson {
    subject: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    params: Option<ParamsJson>,
    /// Parameter-axis values stressed (tables with axes), one list per run.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    axis_values: Vec<Vec<f32>>,
    count: u64,
    seed: u64,
    passed: bool,
    failures: u64,
    #[serde(flatten)]
    report: StressReport,
}

/// Run `fiberlut stress`.
pub fn run(args: StressArgs) -> anyhow::Result<()> {
    if args.count > MAX_COUNT {
        bail!(
            "invalid count: {} (must be at most {MAX_COUNT})",
            args.count
        );
    }
    let opts = StressOptions {
        count: args.count,
        seed: args.seed,
    };
    let (subject, params, report, axis_values) = match &args.lut {
        Some(path) => {
            let data = load(path)?;
            let lut = Lut::from_bytes(data.as_bytes())?;
            let axes: Vec<(f64, f64)> = param_axes(material(&lut, args.table.material.as_deref())?)
                .map(|a| (a.lo, a.hi))
                .collect();
            let mut report = StressReport::default();
            let mut axis_values = Vec::new();
            if axes.is_empty() || !args.table.param.is_empty() {
                // No axes, or the user chose the point: one run there.
                let (mat, params) = select(&lut, &args.table)?;
                report = stress_table(mat, &params, &opts);
                if !params.is_empty() {
                    axis_values.push(params);
                }
            } else {
                // Every corner of the parameter box and its centre, sharing the count.
                let sets = axis_points(&axes);
                let mat = material(&lut, args.table.material.as_deref())?;
                let per = StressOptions {
                    count: opts.count.div_ceil(sets.len() as u64),
                    ..opts
                };
                for (k, p) in sets.iter().enumerate() {
                    report.merge(stress_table(
                        mat,
                        p,
                        &StressOptions {
                            seed: opts.seed.wrapping_add(k as u64),
                            ..per
                        },
                    ));
                }
                axis_values = sets;
            }
            (path.display().to_string(), None, report, axis_values)
        }
        None => {
            let kind = parse_model(args.model.as_deref().context("give --model or --lut")?)?;
            let p = args.params.resolve()?;
            let model = build(kind, &p, options(args.h))?;
            let report = stress_model(model.as_ref(), &opts);
            let params = Some(ParamsJson::new(kind, &p, args.h));
            (kind.name().to_string(), params, report, Vec::new())
        }
    };
    let out = StressJson {
        subject,
        params,
        axis_values,
        count: opts.count,
        seed: opts.seed,
        passed: report.failures() == 0,
        failures: report.failures(),
        report,
    };
    if args.json {
        println!("{}", serde_json::to_string(&out)?);
    } else {
        print_table(&out);
    }
    if !out.passed {
        bail!("stress found {} failures in {}", out.failures, out.subject);
    }
    Ok(())
}

/// Every corner of the axes' box, then its centre.
fn axis_points(axes: &[(f64, f64)]) -> Vec<Vec<f32>> {
    let mut pts = vec![Vec::new()];
    for &(lo, hi) in axes {
        pts = pts
            .into_iter()
            .flat_map(|p: Vec<f32>| [lo, hi].map(|v| [p.clone(), vec![v as f32]].concat()))
            .collect();
    }
    pts.push(
        axes.iter()
            .map(|&(lo, hi)| (0.5 * (lo + hi)) as f32)
            .collect(),
    );
    pts
}

fn print_table(o: &StressJson) {
    let r = &o.report;
    println!(
        "stress {}: {} random points (seed {}) plus the exact-boundary grid",
        o.subject, o.count, o.seed
    );
    println!(
        "  {} evaluations, {} samples, {} albedos",
        r.evaluations, r.samples, r.albedos
    );
    for (name, n) in [
        ("NaN", r.nan),
        ("Inf", r.inf),
        ("negative", r.negative),
        ("pdf = 0 where S > 0", r.pdf_zero),
        ("pdf/value mismatch", r.pdf_mismatch),
        ("phi symmetry", r.symmetry),
        ("albedo > 1", r.albedo),
        ("sample failed", r.sample_failed),
    ] {
        println!("  {name:<22} {n}");
    }
    println!(
        "  largest sample reproduction error {:.3e}, largest symmetry error {:.3e}, largest albedo {:.6}",
        r.max_sample_error, r.max_symmetry_error, r.max_albedo
    );
    for c in &r.worst {
        println!("  worst {}: {}", c.kind, c.detail);
    }
    println!("  {}", if o.passed { "PASSED" } else { "FAILED" });
}
