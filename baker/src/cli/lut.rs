//! The `--lut FILE` side of `eval` and `sample`: evaluating and sampling a baked table with
//! the runtime crate, exactly as a renderer would (f32).

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{bail, Context};
use clap::Args;
use fiberlut::format::AxisRole;
use fiberlut::{Lobe, Lod, Lut, Material, Query};
use serde::Serialize;

use super::inspect::load;
use super::points::{angles_from_degrees, read_points, write_batch};

/// Which material of a table, and where in its parameter space.
#[derive(Args, Debug, Clone, Default)]
pub struct TableArgs {
    /// Material in the table (required when the table holds several)
    #[arg(long, requires = "lut")]
    pub material: Option<String>,
    /// Value of a baked parameter axis, NAME=VALUE (degrees for alpha); repeat per axis
    #[arg(long = "param", requires = "lut", value_parser = parse_param)]
    pub param: Vec<(String, f64)>,
}

fn parse_param(s: &str) -> Result<(String, f64), String> {
    let (k, v) = s
        .split_once('=')
        .ok_or_else(|| format!("expected NAME=VALUE, got '{s}'"))?;
    let v: f64 = v
        .trim()
        .parse()
        .map_err(|_| format!("'{v}' is not a number"))?;
    if !v.is_finite() {
        return Err(format!("'{v}' is not finite"));
    }
    Ok((k.trim().to_string(), v))
}

/// Pick the material and turn `--param` into the table's axis order (radians for alpha).
pub fn select<'a>(
    lut: &'a Lut<'a>,
    args: &TableArgs,
) -> anyhow::Result<(&'a Material<'a>, Vec<f32>)> {
    let mat = match &args.material {
        Some(name) => lut.material(name).with_context(|| {
            let names: Vec<&str> = lut.materials().iter().map(|m| m.name()).collect();
            format!(
                "no material '{name}' in the table (it holds: {})",
                names.join(", ")
            )
        })?,
        None => {
            if lut.materials().len() > 1 {
                let names: Vec<&str> = lut.materials().iter().map(|m| m.name()).collect();
                bail!(
                    "the table holds several materials ({}): choose one with --material",
                    names.join(", ")
                );
            }
            &lut.materials()[0]
        }
    };
    let axes: Vec<&fiberlut::format::Axis> = mat
        .meta()
        .axes
        .iter()
        .filter(|a| a.role == AxisRole::Param)
        .collect();
    for (k, _) in &args.param {
        if !axes.iter().any(|a| &a.name == k) {
            let names: Vec<&str> = axes.iter().map(|a| a.name.as_str()).collect();
            bail!(
                "material '{}' has no parameter axis '{k}' (axes: {})",
                mat.name(),
                if names.is_empty() {
                    "none".into()
                } else {
                    names.join(", ")
                }
            );
        }
    }
    let mut values = Vec::new();
    for a in axes {
        let v = match args.param.iter().find(|(k, _)| k == &a.name) {
            Some((_, v)) => {
                let v = if a.name == "alpha" {
                    v.to_radians()
                } else {
                    *v
                };
                if v < a.lo.min(a.hi) - 1e-12 || v > a.lo.max(a.hi) + 1e-12 {
                    bail!(
                        "invalid {}: {} (the table covers [{}, {}])",
                        a.name,
                        v,
                        a.lo,
                        a.hi
                    );
                }
                v
            }
            None => bail!(
                "material '{}' has a parameter axis '{}': give --param {}=VALUE",
                mat.name(),
                a.name,
                a.name
            ),
        };
        values.push(v as f32);
    }
    Ok((mat, values))
}

#[derive(Serialize)]
struct LobeJson {
    value: [f32; 3],
    #[serde(skip_serializing_if = "Option::is_none")]
    cone: Option<f32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    variance: Option<f32>,
}

#[derive(Serialize)]
struct EvalJson {
    model: String,
    lut: String,
    material: String,
    params: BTreeMap<String, serde_json::Value>,
    theta_i: f64,
    theta_o: f64,
    phi: f64,
    lobes: BTreeMap<&'static str, LobeJson>,
    total: [f32; 3],
}

/// `fiberlut eval --lut`.
pub fn eval(
    path: &Path,
    args: &TableArgs,
    ti: Option<f64>,
    to: Option<f64>,
    phi: Option<f64>,
    points: Option<&Path>,
    json: bool,
) -> anyhow::Result<()> {
    let data = load(path)?;
    let lut = Lut::from_bytes(data.as_bytes())?;
    let (mat, params) = select(&lut, args)?;
    let q = Query {
        params: &params,
        lod: Lod::FULL,
    };
    if let Some(points) = points {
        let (rows, angles) = read_points(points)?;
        let values: Vec<[[f64; 3]; 5]> = angles
            .iter()
            .map(|a| {
                let e = mat.eval(&q, a.theta_i as f32, a.theta_o as f32, a.phi as f32);
                let c = |r: fiberlut::Rgb| r.0.map(f64::from);
                [
                    c(e.lobes[0]),
                    c(e.lobes[1]),
                    c(e.lobes[2]),
                    c(e.lobes[3]),
                    c(e.total),
                ]
            })
            .collect();
        return write_batch(&rows, &values);
    }
    let (ti, to, phi) = (ti.unwrap_or(0.0), to.unwrap_or(0.0), phi.unwrap_or(0.0));
    let a = angles_from_degrees(ti, to, phi)?;
    let e = mat.eval(&q, a.theta_i as f32, a.theta_o as f32, a.phi as f32);
    let shapes = mat.lobe_shapes(&q, a.theta_i as f32, a.phi as f32);
    if json {
        let axis_names: Vec<&str> = mat
            .meta()
            .axes
            .iter()
            .filter(|a| a.role == AxisRole::Param)
            .map(|a| a.name.as_str())
            .collect();
        let mut pj: BTreeMap<String, serde_json::Value> = mat
            .meta()
            .params
            .iter()
            .map(|p| {
                (
                    p.name.clone(),
                    super::inspect::param_json(
                        &p.name,
                        &p.values,
                        axis_names.contains(&p.name.as_str()),
                    ),
                )
            })
            .collect();
        for (k, v) in &args.param {
            pj.insert(k.clone(), serde_json::json!(v));
        }
        let lobes = Lobe::ALL
            .into_iter()
            .filter(|l| mat.lobes().contains(*l))
            .map(|l| {
                let s = shapes[l.index()];
                (
                    l.name(),
                    LobeJson {
                        value: e.lobes[l.index()].0,
                        cone: s.map(|s| s.theta_cone.to_degrees()),
                        variance: s.map(|s| s.v),
                    },
                )
            })
            .collect();
        let out = EvalJson {
            model: mat.meta().model.clone(),
            lut: path.display().to_string(),
            material: mat.name().to_string(),
            params: pj,
            theta_i: ti,
            theta_o: to,
            phi,
            lobes,
            total: e.total.0,
        };
        println!("{}", serde_json::to_string(&out)?);
    } else {
        println!(
            "table {} material {}  theta_i {ti}°  theta_o {to}°  phi {phi}°",
            path.display(),
            mat.name()
        );
        println!("{:<6}{:>14}{:>14}{:>14}", "lobe", "S_r", "S_g", "S_b");
        for l in Lobe::ALL.into_iter().filter(|l| mat.lobes().contains(*l)) {
            let v = e.lobes[l.index()].0;
            println!(
                "{:<6}{:>14.6e}{:>14.6e}{:>14.6e}",
                l.name(),
                v[0],
                v[1],
                v[2]
            );
        }
        println!(
            "{:<6}{:>14.6e}{:>14.6e}{:>14.6e}",
            "total", e.total.0[0], e.total.0[1], e.total.0[2]
        );
    }
    Ok(())
}
