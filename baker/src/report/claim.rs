//! The seed's claim in numbers: the R lobe of deon14 (non-separable: its longitudinal width
//! √v_R = √2·β·cos(φ/2) and cone depend on φ) against the Monte Carlo, compared with the best
//! separable model, whose one longitudinal width may also be fitted to the Monte Carlo.
//!
//! Per setting (β, θi): one Monte Carlo run (σa = 0, η and alpha at the contract defaults);
//! the R-lobe ε (`histcmp`, noise-debiased) of deon14; of chiang16, deon11 and marschner03
//! with the roughness mapping of [`super::compare::separable_beta_m`]; of each of those with
//! its width refitted ([`super::compare::fit_width`]); and of the best separable lobe there
//! is: the Monte Carlo's own N_R(φ) times one fitted M_c. The ratio reported is
//! ε(deon14) / min over the three separable models, native or refitted.

use crate::FiberParams;
use fiberlut::Lobe;
use serde::Serialize;

use super::compare::{fit_width, lobe_error, model_at, FittedWidth, SEPARABLE};
use super::histcmp::{bin_average, mc_values, McError};
use crate::mc::{simulate, McConfig, McError as SimError};
use crate::model::registry::ModelKind;
use crate::model::ModelError;
use crate::scatter::{lobe_means, Model};

/// Where the claim is tested.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ClaimGrid {
    pub betas: Vec<f64>,
    pub theta_i_deg: Vec<f64>,
    /// Monte Carlo paths per setting.
    pub paths: u64,
    pub bins_theta_o: usize,
    pub bins_phi: usize,
}

impl ClaimGrid {
    /// The full grid: β ∈ {0.05, 0.1, 0.2, 0.3} × θi ∈ {0°, 30°, 60°}.
    pub fn full(paths: u64) -> ClaimGrid {
        ClaimGrid {
            betas: vec![0.05, 0.1, 0.2, 0.3],
            theta_i_deg: vec![0.0, 30.0, 60.0],
            paths,
            bins_theta_o: 128,
            bins_phi: 36,
        }
    }
}

/// One separable model at one setting.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SeparableResult {
    pub model: &'static str,
    pub beta_m: f64,
    pub native: McError,
    pub fitted: FittedWidth,
}

/// One setting of the claim.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ClaimRow {
    pub beta: f64,
    pub theta_i_deg: f64,
    pub deon14: McError,
    pub separable: Vec<SeparableResult>,
    /// The Monte Carlo's N_R(φ) with one fitted width: no separable lobe does better.
    pub oracle_separable: FittedWidth,
    /// The best of `separable` (native or fitted): name and ε.
    pub best_separable: (String, f64),
    /// ε(deon14) / ε(best separable); the claim holds where it is ≤ 0.5.
    pub ratio: f64,
    /// ε(deon14) / ε(oracle separable).
    pub ratio_oracle: f64,
    /// Energy the Monte Carlo lost (mean of RGB): where it is large, the reference is biased.
    pub mc_lost: f64,
}

#[derive(Debug, thiserror::Error)]
pub enum ClaimError {
    #[error("Monte Carlo: {0}")]
    Mc(#[from] SimError),
    #[error("model: {0}")]
    Model(#[from] ModelError),
}

/// Run the claim over `grid` (progress: called once per finished setting).
pub fn run(grid: &ClaimGrid, seed: u64, progress: &dyn Fn()) -> Result<Vec<ClaimRow>, ClaimError> {
    let mut rows = Vec::new();
    for &beta in &grid.betas {
        for &t in &grid.theta_i_deg {
            let params = FiberParams {
                beta,
                ..FiberParams::default()
            };
            let mut cfg = McConfig::new(t.to_radians(), params, grid.paths);
            cfg.seed = seed;
            cfg.bins_theta_o = grid.bins_theta_o;
            cfg.bins_phi = grid.bins_phi;
            let mc = simulate(&cfg, &|_| {})?;
            rows.push(row(&mc, beta, t)?);
            progress();
        }
    }
    Ok(rows)
}

fn row(mc: &crate::mc::McResult, beta: f64, t: f64) -> Result<ClaimRow, ClaimError> {
    let base = mc.config.params;
    let r = Some(Lobe::R);
    let (s, var) = mc_values(mc, r);
    let d14 = model_at(ModelKind::Deon14, &base)?;
    let deon14 = lobe_error(mc, &bin_average(mc, lobe_means(Model(d14.as_ref()))), r);
    let mut separable = Vec::new();
    for kind in SEPARABLE {
        let m = model_at(kind, &base)?;
        let bins = bin_average(mc, lobe_means(Model(m.as_ref())));
        separable.push(SeparableResult {
            model: kind.name(),
            beta_m: m.params().beta_m,
            native: lobe_error(mc, &bins, r),
            fitted: fit_width(mc, &bins[Lobe::R.index()], &s, &var),
        });
    }
    let oracle = fit_width(mc, &s, &s, &var);
    let best = separable
        .iter()
        .flat_map(|x| {
            [
                (x.model.to_string(), x.native.relative_l2),
                (
                    format!("{} (fitted width)", x.model),
                    x.fitted.error.relative_l2,
                ),
            ]
        })
        .fold(None::<(String, f64)>, |acc, c| match acc {
            Some(a) if a.1 <= c.1 => Some(a),
            _ => Some(c),
        })
        .expect("three separable models");
    let ratio = |b: f64| {
        if b > 0.0 {
            deon14.relative_l2 / b
        } else {
            f64::INFINITY
        }
    };
    Ok(ClaimRow {
        beta,
        theta_i_deg: t,
        deon14,
        ratio: ratio(best.1),
        ratio_oracle: ratio(oracle.error.relative_l2),
        best_separable: best,
        separable,
        oracle_separable: oracle,
        mc_lost: mc.lost.iter().sum::<f64>() / 3.0,
    })
}
