//! The `mc --json` document of docs/cli.md.
//!
//! Extensions beyond the contract (allowed by it): `params.projection`, `params.scattering`, `lost_stderr`, `lost_by_cause` (the parts
//! of `lost` by what ended the paths, plus `weight_complement`; docs/mc.md), `bins_theta_o`, `bins_phi`,
//! and per φ bin `weight_stderr` and the moment fit `cone` (degrees) and `variance`
//! (radians², of M_c), present where the bin is not empty. `weight` is the mean of RGB.

use fiberlut::Lobe;
use serde::Serialize;

use super::fit::fit_lobe;
use super::path::Cause;
use super::McResult;

#[derive(Serialize)]
struct Params {
    eta: f64,
    beta: f64,
    /// Degrees, contract sign (> 0 toward the root).
    alpha: f64,
    sigma_a: [f64; 3],
    projection: &'static str,
    scattering: &'static str,
}

#[derive(Serialize)]
struct LobeOut {
    albedo: [f64; 3],
    stderr: [f64; 3],
}

#[derive(Serialize)]
struct Lobes<T> {
    r: T,
    tt: T,
    trt: T,
    res: T,
}

#[derive(Serialize)]
struct PhiOut {
    phi: f64,
    phi_lo: f64,
    phi_hi: f64,
    weight: f64,
    weight_stderr: f64,
    mean_sin: Option<f64>,
    mean_sin2: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    cone: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    variance: Option<f64>,
}

#[derive(Serialize)]
struct Doc {
    theta_i: f64,
    params: Params,
    paths: u64,
    seed: u64,
    seconds: f64,
    bins_theta_o: usize,
    bins_phi: usize,
    lobes: Lobes<LobeOut>,
    lost: [f64; 3],
    lost_stderr: [f64; 3],
    lost_by_cause: serde_json::Map<String, serde_json::Value>,
    phi_moments: Lobes<Vec<PhiOut>>,
}

/// Degrees, rounded to 1e-12 so that a θi given as 30° prints as 30, not 29.999999999999996.
pub(crate) fn deg(x: f64) -> f64 {
    (x.to_degrees() * 1e12).round() / 1e12
}

/// The JSON document of one run (angles in degrees), `seconds` the wall time to report.
pub fn to_json(result: &McResult, seconds: f64) -> String {
    let c = &result.config;
    let lobe = |l: Lobe| LobeOut {
        albedo: result.lobe(l).albedo,
        stderr: result.lobe(l).stderr,
    };
    let phi = |l: Lobe| -> Vec<PhiOut> {
        result.phi[l.index()]
            .iter()
            .zip(fit_lobe(result, l))
            .map(|(b, f)| PhiOut {
                phi: deg(0.5 * (b.phi_lo + b.phi_hi)),
                phi_lo: deg(b.phi_lo),
                phi_hi: deg(b.phi_hi),
                weight: b.weight,
                weight_stderr: b.weight_stderr,
                mean_sin: b.mean_sin,
                mean_sin2: b.mean_sin2,
                cone: f.map(|f| f.cone.to_degrees()),
                variance: f.map(|f| f.v),
            })
            .collect()
    };
    let doc = Doc {
        theta_i: deg(c.theta_i),
        params: Params {
            eta: c.params.eta,
            beta: c.params.beta,
            alpha: deg(c.params.alpha),
            sigma_a: c.params.sigma_a.0,
            projection: c.projection.name(),
            scattering: c.scattering.name(),
        },
        paths: c.paths,
        seed: c.seed,
        seconds,
        bins_theta_o: c.bins_theta_o,
        bins_phi: c.bins_phi,
        lobes: Lobes {
            r: lobe(Lobe::R),
            tt: lobe(Lobe::Tt),
            trt: lobe(Lobe::Trt),
            res: lobe(Lobe::Res),
        },
        lost: result.lost,
        lost_stderr: result.lost_stderr,
        lost_by_cause: {
            let mut m = serde_json::Map::new();
            let mut rest = result.lost;
            for cause in Cause::ALL {
                let v = result.lost_by_cause[cause as usize];
                for c in 0..3 {
                    rest[c] -= v[c];
                }
                m.insert(cause.name().into(), serde_json::json!(v));
            }
            m.insert("weight_complement".into(), serde_json::json!(rest));
            m
        },
        phi_moments: Lobes {
            r: phi(Lobe::R),
            tt: phi(Lobe::Tt),
            trt: phi(Lobe::Trt),
            res: phi(Lobe::Res),
        },
    };
    serde_json::to_string(&doc).expect("plain data serializes")
}
