//! `fiberlut albedo`: per-lobe and total directional albedo ∫ S dωo by quadrature
//! (docs/cli.md).

use std::collections::BTreeMap;

use anyhow::bail;
use clap::Args;
use fiberlut::{Lobe, Rgb};
use rayon::prelude::*;
use serde::Serialize;

use super::params::{options, parse_model, ParamArgs, ParamsJson};
use crate::model::registry::build;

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
    model: &'static str,
    params: ParamsJson,
    theta_i: f64,
    lobes: BTreeMap<&'static str, [f64; 3]>,
    total: [f64; 3],
}

/// Run `fiberlut albedo`.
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
    if let Some(path) = &args.lut {
        return run_lut(path, &args, &thetas);
    }
    let kind = parse_model(args.model.as_deref().unwrap_or("deon14"))?;
    let params = args.params.resolve()?;
    let model = build(kind, &params, options(args.h))?;
    let rows: Vec<[Rgb<f64>; 4]> = thetas
        .par_iter()
        .map(|t| model.albedo(t.to_radians()))
        .collect();
    let docs: Vec<AlbedoJson> = thetas
        .iter()
        .zip(&rows)
        .map(|(&t, a)| AlbedoJson {
            model: kind.name(),
            params: ParamsJson::new(kind, &params, args.h),
            theta_i: t,
            lobes: Lobe::ALL
                .into_iter()
                .map(|l| (l.name(), a[l.index()].0))
                .collect(),
            total: a.iter().fold(Rgb::zero(), |s, x| s + *x).0,
        })
        .collect();
    if args.json {
        return print_json(&docs, args.theta_i.is_some());
    }
    println!(
        "directional albedo of {} (mean of RGB per lobe; total per channel)",
        kind.name()
    );
    println!(
        "{:>8}{:>10}{:>10}{:>10}{:>10}{:>10}{:>10}{:>10}",
        "theta_i", "r", "tt", "trt", "res", "total_r", "total_g", "total_b"
    );
    for d in &docs {
        let m = |n: &str| Rgb(d.lobes[n]).mean();
        println!(
            "{:>8.1}{:>10.5}{:>10.5}{:>10.5}{:>10.5}{:>10.5}{:>10.5}{:>10.5}",
            d.theta_i,
            m("r"),
            m("tt"),
            m("trt"),
            m("res"),
            d.total[0],
            d.total[1],
            d.total[2]
        );
    }
    Ok(())
}

#[derive(Serialize)]
struct LutAlbedoJson {
    model: String,
    lut: String,
    material: String,
    theta_i: f64,
    lobes: BTreeMap<&'static str, [f32; 3]>,
    total: [f32; 3],
}

/// `fiberlut albedo --lut`: the table's exact albedo (what its sampler's weights equal).
fn run_lut(path: &std::path::Path, args: &AlbedoArgs, thetas: &[f64]) -> anyhow::Result<()> {
    let data = super::inspect::load(path)?;
    let lut = fiberlut::Lut::from_bytes(data.as_bytes())?;
    let (mat, params) = super::lut::select(&lut, &args.table)?;
    let q = fiberlut::Query {
        params: &params,
        lod: fiberlut::Lod::FULL,
    };
    let docs: Vec<LutAlbedoJson> = thetas
        .iter()
        .map(|&t| {
            let a = mat.albedo(&q, t.to_radians() as f32);
            LutAlbedoJson {
                model: mat.meta().model.clone(),
                lut: path.display().to_string(),
                material: mat.name().to_string(),
                theta_i: t,
                lobes: Lobe::ALL
                    .into_iter()
                    .filter(|l| mat.lobes().contains(*l))
                    .map(|l| (l.name(), a.lobes[l.index()].0))
                    .collect(),
                total: a.total.0,
            }
        })
        .collect();
    if args.json {
        return print_json(&docs, args.theta_i.is_some());
    }
    println!(
        "directional albedo of table {} material {}",
        path.display(),
        mat.name()
    );
    println!(
        "{:>8}{:>10}{:>10}{:>10}",
        "theta_i", "total_r", "total_g", "total_b"
    );
    for d in &docs {
        println!(
            "{:>8.1}{:>10.5}{:>10.5}{:>10.5}",
            d.theta_i, d.total[0], d.total[1], d.total[2]
        );
    }
    Ok(())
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
