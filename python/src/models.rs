//! The analytic models on arrays, and the Monte Carlo ground truth.

use fiberlut::{Angles, Lobe};
use fiberlut_bake::cli::params::{options, parse_model, ParamArgs};
use fiberlut_bake::mc::{
    path::{Projection, Scattering},
    simulate, McConfig,
};
use fiberlut_bake::model::registry::{build, ModelKind};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{check_finite, check_theta, for_blocks, input, Out, Shared};

/// Model parameters as the command line takes them (alpha in degrees): eta, beta, beta_m,
/// beta_n, alpha, sigma_a, eumelanin, pheomelanin, color.
#[derive(FromPyObject, Default)]
pub struct Params {
    eta: Option<f64>,
    beta: Option<f64>,
    beta_m: Option<f64>,
    beta_n: Option<f64>,
    alpha: Option<f64>,
    sigma_a: Option<[f64; 3]>,
    eumelanin: Option<f64>,
    pheomelanin: Option<f64>,
    color: Option<[f64; 3]>,
}

impl Params {
    /// Resolve as `fiberlut eval --model` does, with its messages.
    fn resolve(&self) -> PyResult<fiberlut_bake::FiberParams> {
        let given = [
            self.sigma_a.is_some(),
            self.eumelanin.is_some() || self.pheomelanin.is_some(),
            self.color.is_some(),
        ];
        if given.iter().filter(|&&g| g).count() > 1 {
            return Err(PyValueError::new_err(
                "give the absorption one way only: sigma_a, eumelanin/pheomelanin or color",
            ));
        }
        let a = ParamArgs {
            eta: self.eta,
            beta: self.beta,
            beta_m: self.beta_m,
            beta_n: self.beta_n,
            alpha: self.alpha,
            sigma_a: self.sigma_a,
            eumelanin: self.eumelanin,
            pheomelanin: self.pheomelanin,
            color: self.color,
        };
        for (name, v) in [
            ("eta", a.eta),
            ("beta", a.beta),
            ("beta_m", a.beta_m),
            ("beta_n", a.beta_n),
            ("alpha", a.alpha),
        ] {
            if let Some(v) = v {
                if !v.is_finite() {
                    return Err(PyValueError::new_err(format!(
                        "invalid {name}: {v} (must be finite)"
                    )));
                }
            }
        }
        a.resolve().map_err(crate::value_error)
    }
}

/// Names of the analytic models.
#[pyfunction]
pub fn model_names() -> Vec<&'static str> {
    ModelKind::ALL.iter().map(|k| k.name()).collect()
}

/// The resolved parameters (eta, beta, beta_m, beta_n, alpha in degrees, sigma_a).
#[pyfunction]
pub fn resolve_params(py: Python<'_>, params: Params) -> PyResult<Bound<'_, PyDict>> {
    let p = params.resolve()?;
    let d = PyDict::new(py);
    d.set_item("eta", p.eta)?;
    d.set_item("beta", p.beta)?;
    d.set_item("beta_m", p.beta_m)?;
    d.set_item("beta_n", p.beta_n)?;
    d.set_item("alpha", p.alpha.to_degrees())?;
    d.set_item("sigma_a", p.sigma_a.0.to_vec())?;
    Ok(d)
}

/// S per lobe (n×4×3) and total (n×3) of an analytic model at n (θi, θo, φ) in radians,
/// evaluated in f64 and written as f32.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub fn model_eval(
    py: Python<'_>,
    model: &str,
    params: Params,
    h: Option<f64>,
    n: usize,
    ti: (usize, usize),
    to: (usize, usize),
    phi: (usize, usize),
    out: (usize, usize),
) -> PyResult<()> {
    let kind = parse_model(model).map_err(crate::value_error)?;
    let p = params.resolve()?;
    let m = build(kind, &p, options(h)).map_err(|e| PyValueError::new_err(e.to_string()))?;
    // SAFETY: the wrapper's contract (arrays::In::slice, arrays::Out::f32).
    let (ti, to, phi, ol, ot) = unsafe {
        (
            input(ti),
            input(to),
            input(phi),
            Shared::of(
                Out {
                    addr: out.0,
                    len: 12 * n,
                }
                .f32(),
            ),
            Shared::of(
                Out {
                    addr: out.1,
                    len: 3 * n,
                }
                .f32(),
            ),
        )
    };
    if ti.len() != n || to.len() != n || phi.len() != n {
        return Err(PyValueError::new_err("internal: array lengths differ"));
    }
    check_theta("theta_i", ti)?;
    check_theta("theta_o", to)?;
    check_finite("phi", phi)?;
    py.allow_threads(|| {
        for_blocks(n, |r| {
            for i in r {
                let half = core::f64::consts::FRAC_PI_2;
                // check_theta allowed f32's rounding of π/2; the models take |θ| ≤ π/2.
                let a = Angles {
                    theta_i: f64::from(ti[i]).clamp(-half, half),
                    theta_o: f64::from(to[i]).clamp(-half, half),
                    phi: f64::from(phi[i]),
                };
                let s = m.eval(&a);
                let t = s.total();
                // SAFETY: one task per index; outputs sized 12n and 3n.
                unsafe {
                    for l in Lobe::ALL {
                        for (c, x) in s.lobe(l).value.0.iter().enumerate() {
                            ol.set(i * 12 + l.index() * 3 + c, *x as f32);
                        }
                    }
                    for (c, x) in t.0.iter().enumerate() {
                        ot.set(i * 3 + c, *x as f32);
                    }
                }
            }
        })
    });
    Ok(())
}

/// Run the Monte Carlo simulation at θi (radians) and return its tallies (flat lists, shaped
/// by the Python layer).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub fn mc<'py>(
    py: Python<'py>,
    theta_i: f64,
    params: Params,
    paths: u64,
    seed: u64,
    bins_theta_o: usize,
    bins_phi: usize,
    projection: &str,
    scattering: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let projection = match projection {
        "macro" => Projection::Macro,
        "meso" => Projection::Meso,
        other => {
            return Err(PyValueError::new_err(format!(
                "invalid projection: '{other}' (expected macro or meso)"
            )))
        }
    };
    let scattering = Scattering::from_name(scattering).ok_or_else(|| {
        PyValueError::new_err(format!(
            "invalid scattering: '{scattering}' (expected multiple or single)"
        ))
    })?;
    let cfg = McConfig {
        theta_i,
        params: params.resolve()?,
        paths,
        seed,
        bins_theta_o,
        bins_phi,
        projection,
        scattering,
    };
    cfg.validate()
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let r = py
        .allow_threads(|| simulate(&cfg, &|_| {}))
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let d = PyDict::new(py);
    let flat3 = |v: &[[f64; 3]]| v.iter().flatten().copied().collect::<Vec<f64>>();
    d.set_item(
        "albedo",
        r.lobes.iter().flat_map(|l| l.albedo).collect::<Vec<_>>(),
    )?;
    d.set_item(
        "albedo_stderr",
        r.lobes.iter().flat_map(|l| l.stderr).collect::<Vec<_>>(),
    )?;
    d.set_item("lost", r.lost.to_vec())?;
    d.set_item("lost_stderr", r.lost_stderr.to_vec())?;
    d.set_item("lost_by_cause", flat3(&r.lost_by_cause))?;
    let mut hist = Vec::new();
    let mut hist_se = Vec::new();
    let mut phi_w = Vec::new();
    let mut phi_wse = Vec::new();
    let mut mean_sin = Vec::new();
    let mut mean_sin2 = Vec::new();
    for l in 0..4 {
        hist.extend(flat3(&r.hist[l]));
        hist_se.extend_from_slice(&r.hist_stderr[l]);
        for b in &r.phi[l] {
            phi_w.extend_from_slice(&b.weight_rgb);
            phi_wse.push(b.weight_stderr);
            mean_sin.push(b.mean_sin.unwrap_or(f64::NAN));
            mean_sin2.push(b.mean_sin2.unwrap_or(f64::NAN));
        }
    }
    d.set_item("hist", hist)?;
    d.set_item("hist_stderr", hist_se)?;
    d.set_item("phi_weight", phi_w)?;
    d.set_item("phi_weight_stderr", phi_wse)?;
    d.set_item("phi_mean_sin", mean_sin)?;
    d.set_item("phi_mean_sin2", mean_sin2)?;
    Ok(d)
}
