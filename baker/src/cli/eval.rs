//! `fiberlut eval`: S per lobe and total at one point, or a batch from a CSV file
//! (docs/cli.md).

use std::collections::BTreeMap;
use std::path::PathBuf;

use clap::Args;
use fiberlut::Lobe;
use rayon::prelude::*;
use serde::Serialize;

use super::params::{options, parse_model, ParamArgs, ParamsJson};
use super::points::{angles_from_degrees, read_points, write_batch};
use crate::model::registry::{build, ModelKind};
use crate::model::{FiberModel, Scattering};

#[derive(Args, Debug)]
pub struct EvalArgs {
    /// Model: marschner03, deon11, chiang16 or deon14
    #[arg(long, required_unless_present = "lut", conflicts_with = "lut")]
    pub model: Option<String>,
    /// A baked .flut table instead of a model
    #[arg(long)]
    pub lut: Option<PathBuf>,
    #[command(flatten)]
    pub table: super::lut::TableArgs,
    #[command(flatten)]
    pub params: ParamArgs,
    /// Near-field offset h in [-1, 1] (chiang16 only); without it the far field
    #[arg(long, allow_hyphen_values = true)]
    pub h: Option<f64>,
    /// Incident longitudinal angle, degrees
    #[arg(
        long = "theta-i",
        allow_hyphen_values = true,
        required_unless_present = "points"
    )]
    pub theta_i: Option<f64>,
    /// Outgoing longitudinal angle, degrees
    #[arg(
        long = "theta-o",
        allow_hyphen_values = true,
        required_unless_present = "points"
    )]
    pub theta_o: Option<f64>,
    /// Relative azimuth phi_o - phi_i, degrees
    #[arg(long, allow_hyphen_values = true, required_unless_present = "points")]
    pub phi: Option<f64>,
    /// Batch input: CSV with a header and columns theta_i,theta_o,phi (degrees); CSV on stdout
    #[arg(long, conflicts_with_all = ["theta_i", "theta_o", "phi", "json"])]
    pub points: Option<PathBuf>,
    /// Print one JSON document
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct LobeJson {
    value: [f64; 3],
    #[serde(skip_serializing_if = "Option::is_none")]
    cone: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    variance: Option<f64>,
}

#[derive(Serialize)]
struct EvalJson {
    model: &'static str,
    params: ParamsJson,
    theta_i: f64,
    theta_o: f64,
    phi: f64,
    lobes: BTreeMap<&'static str, LobeJson>,
    total: [f64; 3],
}

/// Run `fiberlut eval`.
pub fn run(args: EvalArgs) -> anyhow::Result<()> {
    if let Some(lut) = &args.lut {
        return super::lut::eval(
            lut,
            &args.table,
            args.theta_i,
            args.theta_o,
            args.phi,
            args.points.as_deref(),
            args.json,
        );
    }
    let kind = parse_model(args.model.as_deref().unwrap_or_default())?;
    let params = args.params.resolve()?;
    let model = build(kind, &params, options(args.h))?;
    if let Some(path) = &args.points {
        return run_batch(model.as_ref(), path);
    }
    let (ti, to, phi) = (
        args.theta_i.unwrap_or(0.0),
        args.theta_o.unwrap_or(0.0),
        args.phi.unwrap_or(0.0),
    );
    let a = angles_from_degrees(ti, to, phi)?;
    let s = model.eval(&a);
    if args.json {
        let out = eval_json(kind, &params, args.h, (ti, to, phi), &s);
        println!("{}", serde_json::to_string(&out)?);
    } else {
        println!(
            "model {}  theta_i {ti}°  theta_o {to}°  phi {phi}°",
            kind.name()
        );
        println!(
            "{:<6}{:>14}{:>14}{:>14}{:>12}{:>14}",
            "lobe", "S_r", "S_g", "S_b", "cone °", "variance"
        );
        for l in Lobe::ALL {
            let v = s.lobe(l);
            let cone = v
                .cone
                .map_or("-".into(), |c| format!("{:.4}", c.to_degrees()));
            let var = v.variance.map_or("-".into(), |x| format!("{x:.6}"));
            println!(
                "{:<6}{:>14.6e}{:>14.6e}{:>14.6e}{:>12}{:>14}",
                l.name(),
                v.value.0[0],
                v.value.0[1],
                v.value.0[2],
                cone,
                var
            );
        }
        let t = s.total();
        println!(
            "{:<6}{:>14.6e}{:>14.6e}{:>14.6e}",
            "total", t.0[0], t.0[1], t.0[2]
        );
    }
    Ok(())
}

fn eval_json(
    kind: ModelKind,
    p: &crate::FiberParams,
    h: Option<f64>,
    deg: (f64, f64, f64),
    s: &Scattering,
) -> EvalJson {
    let lobes = Lobe::ALL
        .into_iter()
        .map(|l| {
            let v = s.lobe(l);
            (
                l.name(),
                LobeJson {
                    value: v.value.0,
                    cone: v.cone.map(f64::to_degrees),
                    variance: v.variance,
                },
            )
        })
        .collect();
    EvalJson {
        model: kind.name(),
        params: ParamsJson::new(kind, p, h),
        theta_i: deg.0,
        theta_o: deg.1,
        phi: deg.2,
        lobes,
        total: s.total().0,
    }
}

fn run_batch(model: &dyn FiberModel, path: &std::path::Path) -> anyhow::Result<()> {
    let (rows, angles) = read_points(path)?;
    let values: Vec<[[f64; 3]; 5]> = angles
        .par_iter()
        .map(|a| {
            let s: Scattering = model.eval(a);
            let t = s.total().0;
            [
                s.lobe(Lobe::R).value.0,
                s.lobe(Lobe::Tt).value.0,
                s.lobe(Lobe::Trt).value.0,
                s.lobe(Lobe::Res).value.0,
                t,
            ]
        })
        .collect();
    write_batch(&rows, &values)
}
