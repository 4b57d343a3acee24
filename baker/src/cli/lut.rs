//! The `--lut FILE` material selection shared by `eval`, `albedo`, `sample` and `stress`:
//! `--material` and `--param NAME=VALUE` turned into a material and its query values.

use anyhow::{bail, Context};
use clap::Args;
use fiberlut::format::{Axis, AxisRole};
use fiberlut::{Lut, Material};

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

/// The parameter axes of `mat`, in axis order.
pub fn param_axes<'a>(mat: &'a Material) -> impl Iterator<Item = &'a Axis> {
    mat.meta().axes.iter().filter(|a| a.role == AxisRole::Param)
}

/// The material called `name`, or the table's only one.
pub fn material<'a>(lut: &'a Lut<'a>, name: Option<&str>) -> anyhow::Result<&'a Material<'a>> {
    let names = || -> Vec<&str> { lut.materials().iter().map(|m| m.name()).collect() };
    match name {
        Some(name) => lut.material(name).with_context(|| {
            let names = names().join(", ");
            format!("no material '{name}' in the table (it holds: {names})")
        }),
        None if lut.materials().len() > 1 => bail!(
            "the table holds several materials ({}): choose one with --material",
            names().join(", ")
        ),
        None => Ok(&lut.materials()[0]),
    }
}

/// Pick the material and turn `--param` into the table's axis order (radians for alpha).
pub fn select<'a>(
    lut: &'a Lut<'a>,
    args: &TableArgs,
) -> anyhow::Result<(&'a Material<'a>, Vec<f32>)> {
    let mat = material(lut, args.material.as_deref())?;
    let axes: Vec<&Axis> = param_axes(mat).collect();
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
