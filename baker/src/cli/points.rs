//! Angles given on the command line and `--points` files: parsing, validation and the batch
//! output of `fiberlut eval` (docs/cli.md). Shared by the model and table paths.

use std::io::Write;

use anyhow::{bail, Context};
use fiberlut::Angles;

/// Validate angles given in degrees and convert them (the error names the parameter).
pub fn angles_from_degrees(theta_i: f64, theta_o: f64, phi: f64) -> anyhow::Result<Angles<f64>> {
    for (name, v) in [("theta_i", theta_i), ("theta_o", theta_o), ("phi", phi)] {
        if !v.is_finite() {
            bail!("invalid {name}: {v} (must be a finite number of degrees)");
        }
    }
    for (name, v) in [("theta_i", theta_i), ("theta_o", theta_o)] {
        if v.abs() > 90.0 {
            bail!("invalid {name}: {v} degrees (must lie in [-90, 90])");
        }
    }
    Ok(Angles::new(
        theta_i.to_radians(),
        theta_o.to_radians(),
        phi.to_radians(),
    )?)
}

/// One row of a `--points` file, with its line number for error messages.
pub struct PointRow {
    pub line: usize,
    pub theta_i: f64,
    pub theta_o: f64,
    pub phi: f64,
}

/// Parse a points CSV: a header naming at least theta_i, theta_o and phi (any order, extra
/// columns ignored), then one row per point. Errors name the line and the column.
pub fn parse_points(text: &str) -> anyhow::Result<Vec<PointRow>> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (_, header) = lines
        .next()
        .context("points file is empty: expected a header theta_i,theta_o,phi")?;
    let cols: Vec<&str> = header.split(',').map(str::trim).collect();
    let find = |name: &str| {
        cols.iter().position(|c| *c == name).with_context(|| {
            format!("points file header has no column '{name}' (header: '{header}')")
        })
    };
    let (ci, co, cp) = (find("theta_i")?, find("theta_o")?, find("phi")?);
    let mut rows = Vec::new();
    for (n, line) in lines {
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != cols.len() {
            bail!(
                "points file line {}: expected {} fields, found {}",
                n + 1,
                cols.len(),
                fields.len()
            );
        }
        let get = |c: usize, name: &str| -> anyhow::Result<f64> {
            let v: f64 = fields[c].parse().map_err(|_| {
                anyhow::anyhow!(
                    "points file line {}: {name} '{}' is not a number",
                    n + 1,
                    fields[c]
                )
            })?;
            Ok(v)
        };
        rows.push(PointRow {
            line: n + 1,
            theta_i: get(ci, "theta_i")?,
            theta_o: get(co, "theta_o")?,
            phi: get(cp, "phi")?,
        });
    }
    Ok(rows)
}

/// The output columns of a batch evaluation (docs/cli.md).
pub const BATCH_HEADER: &str = "theta_i,theta_o,phi,r_r,r_g,r_b,tt_r,tt_g,tt_b,trt_r,trt_g,trt_b,res_r,res_g,res_b,total_r,total_g,total_b";

/// Read and validate a points file: rows and their angles (radians).
pub fn read_points(path: &std::path::Path) -> anyhow::Result<(Vec<PointRow>, Vec<Angles<f64>>)> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read points file {}", path.display()))?;
    let rows = parse_points(&text)?;
    let angles = rows
        .iter()
        .map(|r| {
            angles_from_degrees(r.theta_i, r.theta_o, r.phi)
                .with_context(|| format!("points file line {}", r.line))
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    Ok((rows, angles))
}

/// Write batch results: the input angles, then each lobe's RGB and the total (docs/cli.md).
pub fn write_batch(rows: &[PointRow], values: &[[[f64; 3]; 5]]) -> anyhow::Result<()> {
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    writeln!(out, "{BATCH_HEADER}")?;
    for (r, v) in rows.iter().zip(values) {
        write!(out, "{},{},{}", r.theta_i, r.theta_o, r.phi)?;
        for rgb in v {
            for c in rgb {
                write!(out, ",{c:e}")?;
            }
        }
        writeln!(out)?;
    }
    out.flush()?;
    Ok(())
}
