//! `fiberlut eval`: S per lobe and total at one point, or a batch from a CSV file
//! (docs/cli.md).

use std::collections::BTreeMap;
use std::path::PathBuf;

use clap::Args;
use fiberlut::Angles;
use rayon::prelude::*;
use serde::Serialize;

use super::params::ParamArgs;
use super::points::{angles_from_degrees, read_points, write_batch};
use super::source::{with_source, Num, Selector, Subject, SubjectJson};
use crate::scatter::{Eval, Precision, Scatter};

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
    value: [Num; 3],
    #[serde(skip_serializing_if = "Option::is_none")]
    cone: Option<Num>,
    #[serde(skip_serializing_if = "Option::is_none")]
    variance: Option<Num>,
}

#[derive(Serialize)]
struct EvalJson {
    #[serde(flatten)]
    subject: SubjectJson,
    theta_i: f64,
    theta_o: f64,
    phi: f64,
    lobes: BTreeMap<&'static str, LobeJson>,
    total: [Num; 3],
}

/// Run `fiberlut eval`.
pub fn run(args: EvalArgs) -> anyhow::Result<()> {
    let sel = Selector {
        model: args.model.as_deref().unwrap_or_default(),
        lut: args.lut.as_deref(),
        table: &args.table,
        params: &args.params,
        h: args.h,
    };
    with_source(&sel, |subject| {
        let s = subject.scatter();
        if let Some(path) = &args.points {
            return run_batch(s.as_ref(), path);
        }
        let (ti, to, phi) = (
            args.theta_i.unwrap_or(0.0),
            args.theta_o.unwrap_or(0.0),
            args.phi.unwrap_or(0.0),
        );
        let a = angles_from_degrees(ti, to, phi)?;
        let e = s.eval(&a);
        let p = s.precision();
        if args.json {
            let shapes = shapes(subject, &a, &e);
            let lobes = subject
                .lobes()
                .into_iter()
                .map(|l| {
                    let (cone, variance) = shapes[l.index()];
                    let value = Num::rgb(e.lobes[l.index()].value, p);
                    (
                        l.name(),
                        LobeJson {
                            value,
                            cone,
                            variance,
                        },
                    )
                })
                .collect();
            let out = EvalJson {
                subject: subject.json(true),
                theta_i: ti,
                theta_o: to,
                phi,
                lobes,
                total: Num::rgb(e.total, p),
            };
            println!("{}", serde_json::to_string(&out)?);
            return Ok(());
        }
        // Cone and variance columns for the models, whose S carries them per point.
        let cols = matches!(subject, Subject::Model { .. });
        match subject {
            Subject::Model { kind, .. } => print!("model {}", kind.name()),
            Subject::Table { path, table, .. } => {
                print!(
                    "table {} material {}",
                    path.display(),
                    table.material.name()
                )
            }
        }
        println!("  theta_i {ti}°  theta_o {to}°  phi {phi}°");
        let head = format!("{:<6}{:>14}{:>14}{:>14}", "lobe", "S_r", "S_g", "S_b");
        let shape_head = format!("{:>12}{:>14}", "cone °", "variance");
        println!("{head}{}", if cols { shape_head.as_str() } else { "" });
        let row = |name: &str, v: [f64; 3]| {
            format!("{name:<6}{:>14.6e}{:>14.6e}{:>14.6e}", v[0], v[1], v[2])
        };
        for l in subject.lobes() {
            let v = e.lobes[l.index()];
            let mut line = row(l.name(), v.value.0);
            if cols {
                let cone = v
                    .cone
                    .map_or("-".into(), |c| format!("{:.4}", c.to_degrees()));
                let var = v.variance.map_or("-".into(), |x| format!("{x:.6}"));
                line += &format!("{cone:>12}{var:>14}");
            }
            println!("{line}");
        }
        println!("{}", row("total", e.total.0));
        Ok(())
    })
}

/// Each lobe's cone angle (degrees) and variance at `a`: a model's from its S, a lobe table's
/// from its interpolated lobe parameters.
fn shapes(subject: &Subject, a: &Angles<f64>, e: &Eval) -> [(Option<Num>, Option<Num>); 4] {
    match subject {
        Subject::Model { .. } => e.lobes.map(|l| {
            let f = |x| Num(x, Precision::F64);
            (l.cone.map(|c| f(c.to_degrees())), l.variance.map(f))
        }),
        Subject::Table { table, .. } => {
            let shapes = (table.material).lobe_shapes(&table.query, a.theta_i as f32, a.phi as f32);
            let f = |x: f32| Num(x as f64, Precision::F32);
            shapes.map(|s| (s.map(|s| f(s.theta_cone.to_degrees())), s.map(|s| f(s.v))))
        }
    }
}

fn run_batch(s: &dyn Scatter, path: &std::path::Path) -> anyhow::Result<()> {
    let (rows, angles) = read_points(path)?;
    let values: Vec<[[f64; 3]; 5]> = angles
        .par_iter()
        .map(|a| {
            let e = s.eval(a);
            let v = |l: usize| e.lobes[l].value.0;
            [v(0), v(1), v(2), v(3), e.total.0]
        })
        .collect();
    write_batch(&rows, &values)
}
