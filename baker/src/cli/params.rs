//! Model parameters on the command line (docs/cli.md), in degrees, resolved into
//! [`FiberParams`] (radians, σa per unit radius).

use crate::FiberParams;
use anyhow::{bail, Context};
use clap::Args;
use fiberlut::Rgb;
use serde::Serialize;

use crate::model::registry::{ModelKind, ModelOptions};
use crate::physics::absorption::{sigma_a_from_color, sigma_a_from_melanin};

/// Material parameters shared by every command that builds a model.
#[derive(Args, Debug, Clone, Default)]
pub struct ParamArgs {
    /// Refractive index of the fiber (> 1) [default: 1.55]
    #[arg(long, allow_hyphen_values = true)]
    pub eta: Option<f64>,
    /// Beckmann roughness (rms slope) of the fiber surface, for deon14 and mc [default: 0.1]
    #[arg(long, allow_hyphen_values = true)]
    pub beta: Option<f64>,
    /// Longitudinal roughness in pbrt-v4's convention, [0, 1] (chiang16, deon11, marschner03) [default: 0.3]
    #[arg(long = "beta-m", allow_hyphen_values = true)]
    pub beta_m: Option<f64>,
    /// Azimuthal roughness in pbrt-v4's convention, [0, 1] (chiang16, deon11, marschner03) [default: 0.3]
    #[arg(long = "beta-n", allow_hyphen_values = true)]
    pub beta_n: Option<f64>,
    /// Cuticle tilt in degrees; positive leans the scales toward the root [default: 2]
    #[arg(long, allow_hyphen_values = true)]
    pub alpha: Option<f64>,
    /// Absorption per unit radius, as r,g,b
    #[arg(long = "sigma-a", value_parser = parse_rgb, allow_hyphen_values = true, conflicts_with_all = ["eumelanin", "pheomelanin", "color"])]
    pub sigma_a: Option<[f64; 3]>,
    /// Eumelanin concentration (pbrt-v4's absorption constants)
    #[arg(long, conflicts_with = "color", allow_hyphen_values = true)]
    pub eumelanin: Option<f64>,
    /// Pheomelanin concentration (pbrt-v4's absorption constants)
    #[arg(long, conflicts_with = "color", allow_hyphen_values = true)]
    pub pheomelanin: Option<f64>,
    /// Target colour r,g,b in (0, 1], inverted with Chiang et al.'s fit at beta_n
    #[arg(long, value_parser = parse_rgb, allow_hyphen_values = true)]
    pub color: Option<[f64; 3]>,
}

/// Parse `r,g,b` (three comma-separated finite numbers).
pub fn parse_rgb(s: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!(
            "expected three comma-separated numbers r,g,b, got '{s}'"
        ));
    }
    let mut out = [0.0; 3];
    for (o, p) in out.iter_mut().zip(&parts) {
        *o = p
            .parse::<f64>()
            .map_err(|_| format!("'{p}' is not a number"))?;
        if !o.is_finite() {
            return Err(format!("'{p}' is not finite"));
        }
    }
    Ok(out)
}

impl ParamArgs {
    /// Resolve into validated library parameters. The error names the parameter.
    pub fn resolve(&self) -> anyhow::Result<FiberParams> {
        let d = FiberParams::default();
        let mut p = FiberParams {
            eta: self.eta.unwrap_or(d.eta),
            beta: self.beta.unwrap_or(d.beta),
            beta_m: self.beta_m.unwrap_or(d.beta_m),
            beta_n: self.beta_n.unwrap_or(d.beta_n),
            alpha: self.alpha.map(f64::to_radians).unwrap_or(d.alpha),
            sigma_a: d.sigma_a,
        };
        if let Some(s) = self.sigma_a {
            p.sigma_a = Rgb(s);
        } else if let Some(c) = self.color {
            if c.iter().any(|&x| !(x > 0.0 && x <= 1.0)) {
                bail!(
                    "invalid color: {},{},{} (every channel must lie in (0, 1])",
                    c[0],
                    c[1],
                    c[2]
                );
            }
            p.sigma_a = sigma_a_from_color(Rgb(c), p.beta_n);
        } else if self.eumelanin.is_some() || self.pheomelanin.is_some() {
            let (eu, ph) = (
                self.eumelanin.unwrap_or(0.0),
                self.pheomelanin.unwrap_or(0.0),
            );
            for (name, v) in [("eumelanin", eu), ("pheomelanin", ph)] {
                if !(v.is_finite() && v >= 0.0) {
                    bail!("invalid {name}: {v} (must be finite and non-negative)");
                }
            }
            p.sigma_a = sigma_a_from_melanin(eu, ph);
        }
        // Report alpha in degrees, as the user gave it.
        p.validate().map_err(|e| {
            if e.name == "alpha" {
                anyhow::anyhow!(
                    "invalid alpha: {} degrees (|alpha| must be at most 30 degrees)",
                    e.value.to_degrees()
                )
            } else {
                anyhow::anyhow!(e)
            }
        })?;
        Ok(p)
    }
}

/// Parse a model name.
pub fn parse_model(s: &str) -> anyhow::Result<ModelKind> {
    ModelKind::from_name(s).with_context(|| {
        format!("unknown model '{s}': expected one of marschner03, deon11, chiang16, deon14")
    })
}

/// Build options from `--h`.
pub fn options(h: Option<f64>) -> ModelOptions {
    ModelOptions { h }
}

/// The resolved parameters as printed in JSON (docs/cli.md): angles in degrees; only the
/// parameters the model reads.
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct ParamsJson {
    pub eta: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub beta: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub beta_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub beta_n: Option<f64>,
    pub alpha: f64,
    pub sigma_a: [f64; 3],
    #[serde(skip_serializing_if = "Option::is_none")]
    pub h: Option<f64>,
}

impl ParamsJson {
    pub fn new(kind: ModelKind, p: &FiberParams, h: Option<f64>) -> ParamsJson {
        let uses = |n: &str| kind.roughness_params().contains(&n);
        ParamsJson {
            eta: p.eta,
            beta: uses("beta").then_some(p.beta),
            beta_m: uses("beta_m").then_some(p.beta_m),
            beta_n: uses("beta_n").then_some(p.beta_n),
            alpha: p.alpha.to_degrees(),
            sigma_a: p.sigma_a.0,
            h,
        }
    }
}
