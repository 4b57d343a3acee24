//! `fiberlut albedo`: per-lobe and total directional albedo ∫ S dωo by quadrature
//! (docs/cli.md).

use std::collections::BTreeMap;

use anyhow::bail;
use clap::Args;

use rayon::prelude::*;
use serde::Serialize;

use super::params::ParamArgs;
use super::source::{with_source, Num, Selector, Subject, SubjectJson};
use crate::scatter::Albedo;

/// θi (degrees) of the table printed when no `--theta-i` is given.
pub const DEFAULT_THETAS: [f64; 11] = [
    0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 85.0, 89.0,
];

#[derive(Args, Debug)]
pub struct AlbedoArgs {
    /// Model: marschner03, deon11, chiang16 or deon14 [default: deon14]
    #[arg(long, conflicts_with = "lut")]
    pub model: Option<String>,
    /// A baked .flut table instead of a model
    #[arg(long)]
    pub lut: Option<std::path::PathBuf>,
    #[command(flatten)]
    pub table: super::lut::TableArgs,
    #[command(flatten)]
    pub params: ParamArgs,
    /// Near-field offset h in [-1, 1] (chiang16 only)
    #[arg(long, allow_hyphen_values = true)]
    pub h: Option<f64>,
    /// Incident longitudinal angle, degrees; without it a table over theta_i
    #[arg(long = "theta-i", allow_hyphen_values = true)]
    pub theta_i: Option<f64>,
    /// Print JSON (one document; an array of documents for the table)
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct AlbedoJson {
    #[serde(flatten)]
    subject: SubjectJson,
    theta_i: f64,
    lobes: BTreeMap<&'static str, [Num; 3]>,
    total: [Num; 3],
}

/// Run `fiberlut albedo`: a model's albedo by quadrature, a table's exact albedo (what its
/// sampler's weights equal).
pub fn run(args: AlbedoArgs) -> anyhow::Result<()> {
    let thetas: Vec<f64> = match args.theta_i {
        Some(t) => vec![t],
        None => DEFAULT_THETAS.to_vec(),
    };
    for &t in &thetas {
        if !t.is_finite() || t.abs() > 90.0 {
            bail!("invalid theta_i: {t} degrees (must lie in [-90, 90])");
        }
    }
    let sel = Selector {
        model: args.model.as_deref().unwrap_or("deon14"),
        lut: args.lut.as_deref(),
        table: &args.table,
        params: &args.params,
        h: args.h,
    };
    with_source(&sel, |subject| {
        let s = subject.scatter();
        let p = s.precision();
        let rows: Vec<Albedo> = thetas
            .par_iter()
            .map(|t| s.albedo(t.to_radians()))
            .collect();
        let docs: Vec<AlbedoJson> = thetas
            .iter()
            .zip(&rows)
            .map(|(&t, a)| AlbedoJson {
                subject: subject.json(false),
                theta_i: t,
                lobes: subject
                    .lobes()
                    .into_iter()
                    .map(|l| (l.name(), Num::rgb(a.lobes[l.index()], p)))
                    .collect(),
                total: Num::rgb(a.total, p),
            })
            .collect();
        if args.json {
            return print_json(&docs, args.theta_i.is_some());
        }
        // Per-lobe channel means for a model; totals only for a table.
        let per_lobe = matches!(subject, Subject::Model { .. });
        let (of, lobe_cols) = match subject {
            Subject::Model { kind, .. } => (
                format!("{} (mean of RGB per lobe; total per channel)", kind.name()),
                format!("{:>10}{:>10}{:>10}{:>10}", "r", "tt", "trt", "res"),
            ),
            Subject::Table { path, table, .. } => (
                format!(
                    "table {} material {}",
                    path.display(),
                    table.material.name()
                ),
                String::new(),
            ),
        };
        println!("directional albedo of {of}");
        println!(
            "{:>8}{lobe_cols}{:>10}{:>10}{:>10}",
            "theta_i", "total_r", "total_g", "total_b"
        );
        for (d, a) in docs.iter().zip(&rows) {
            let lobes: String = a
                .lobes
                .iter()
                .filter(|_| per_lobe)
                .map(|l| format!("{:>10.5}", l.mean()))
                .collect();
            let t = a.total.0;
            println!(
                "{:>8.1}{lobes}{:>10.5}{:>10.5}{:>10.5}",
                d.theta_i, t[0], t[1], t[2]
            );
        }
        Ok(())
    })
}

/// One JSON document for a single θi, an array of them for the table.
fn print_json<T: Serialize>(docs: &[T], single: bool) -> anyhow::Result<()> {
    if single {
        println!("{}", serde_json::to_string(&docs[0])?);
    } else {
        println!("{}", serde_json::to_string(docs)?);
    }
    Ok(())
}
