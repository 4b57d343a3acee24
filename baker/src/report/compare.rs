//! The models a report compares with the Monte Carlo, and the separable lobe with a fitted
//! width that makes the comparison fair to the separable models.

use crate::FiberParams;
use fiberlut::longitudinal::{fit_moments, mc as m_c};
use fiberlut::Lobe;

use super::histcmp::{relative_l2, BinValues, McError, GL3};
use crate::mc::McResult;
use crate::model::registry::{build, ModelKind, ModelOptions};
use crate::model::{FiberModel, ModelError};

/// The separable baselines, in report order.
pub const SEPARABLE: [ModelKind; 3] = [
    ModelKind::Chiang16,
    ModelKind::Deon11,
    ModelKind::Marschner03,
];

pub use crate::model::roughness::separable_params;

/// Build `kind` at the Monte Carlo's material `base` (Beckmann β), mapping the roughness for
/// the separable models.
pub fn model_at(kind: ModelKind, base: &FiberParams) -> Result<Box<dyn FiberModel>, ModelError> {
    let p = if kind == ModelKind::Deon14 {
        *base
    } else {
        separable_params(base)
    };
    build(kind, &p, ModelOptions::default())
}

/// `kind` at a material whose source is `source`: the source model itself with the
/// material's own parameters, any other model through [`model_at`].
pub fn contender(
    kind: ModelKind,
    source: Option<ModelKind>,
    base: &FiberParams,
) -> Result<Box<dyn FiberModel>, ModelError> {
    if source == Some(kind) {
        build(kind, base, ModelOptions::default())
    } else {
        model_at(kind, base)
    }
}

/// Per φ bin, the marginal N_j and the moment-fitted cone of one lobe's bin averages
/// ([`super::histcmp::bin_moments`]); (0, 0) for an empty bin.
fn phi_marginals(mc: &McResult, values: &[f64]) -> Vec<(f64, f64)> {
    super::histcmp::bin_moments(mc, values)
        .into_iter()
        .map(|m| m.map_or((0.0, 0.0), |(n, m1, m2)| (n, fit_moments(m1, m2).theta_c)))
        .collect()
}

/// Bin averages of the separable lobe N_j · M_c(θo; θc_j, v) on `mc`'s grid.
fn separable_bins(mc: &McResult, marg: &[(f64, f64)], v: f64) -> Vec<f64> {
    let (kk, ll) = (mc.config.bins_theta_o, mc.config.bins_phi);
    let mut out = vec![0.0; kk * ll];
    for k in 0..kk {
        let (sa, sb) = mc.sin_edges(k);
        for (j, &(n, cone)) in marg.iter().enumerate() {
            if n <= 0.0 {
                continue;
            }
            let mut avg = 0.0;
            for (x, w) in GL3 {
                let s: f64 = 0.5 * (sa + sb) + 0.5 * (sb - sa) * x;
                avg += 0.5 * w * m_c(s.asin(), cone, v);
            }
            out[k * ll + j] = n * avg;
        }
    }
    out
}

/// A separable lobe whose width was fitted to the Monte Carlo.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct FittedWidth {
    /// The fitted variance v (radians²), one value for every φ.
    pub v: f64,
    pub error: McError,
}

/// Keep a lobe's azimuthal marginal N(φ) and cone (from `values`, the bin averages of a
/// separable model's lobe, or the Monte Carlo's own histogram for the best separable lobe
/// there is) and replace its longitudinal width by the single v that minimizes ε against the
/// Monte Carlo (`s`, `var`): golden-section search on ln v ∈ [ln 1e-6, ln 4], 60 steps.
pub fn fit_width(mc: &McResult, values: &[f64], s: &[f64], var: &[f64]) -> FittedWidth {
    let marg = phi_marginals(mc, values);
    let omega = mc.bin_solid_angle();
    let err = |lnv: f64| relative_l2(&separable_bins(mc, &marg, lnv.exp()), s, var, omega);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (1e-6f64.ln(), 4f64.ln());
    let mut c = b - g * (b - a);
    let mut d = a + g * (b - a);
    let (mut fc, mut fd) = (err(c).relative_l2, err(d).relative_l2);
    for _ in 0..60 {
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = err(c).relative_l2;
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = err(d).relative_l2;
        }
    }
    let lnv = 0.5 * (a + b);
    FittedWidth {
        v: lnv.exp(),
        error: err(lnv),
    }
}

/// ε of one lobe of `values` against the Monte Carlo.
pub fn lobe_error(mc: &McResult, values: &BinValues, lobe: Option<Lobe>) -> McError {
    let (s, var) = super::histcmp::mc_values(mc, lobe);
    relative_l2(
        &super::histcmp::select(values, lobe),
        &s,
        &var,
        mc.bin_solid_angle(),
    )
}
