//! A one-material table baked in-process from parameters, through exactly the path
//! `fiberlut bake` takes (manifest entry → plan → node values → builder).

use toml::Spanned;

use super::compute::compute;
use super::manifest::{Manifest, MaterialSpec, Output, ParamValue, Resolution, Source};
use super::plan::plan;
use super::table::build_flut;
use super::types::Res;
use crate::model::registry::ModelKind;
use crate::FiberParams;

/// Bake a one-material table of `kind` at `params` through the baker's own path (manifest
/// entry → plan → node values → builder), at a small resolution: `theta_i` × `phi` nodes
/// (× `theta_o` for the dense form). Used to stress tables at extreme parameters and by the
/// renderer's table panel.
pub fn model_table(
    kind: ModelKind,
    params: &FiberParams,
    form: fiberlut::Representation,
    theta_i: usize,
    phi: usize,
    theta_o: usize,
) -> Result<fiberlut::AlignedBytes, String> {
    // Manifests reject a parameter the model does not read: leave out the unread roughness.
    let rough = |name: &str, v: f64| {
        kind.roughness_params()
            .contains(&name)
            .then(|| at(ParamValue::Fixed(v)))
    };
    let dense = form == fiberlut::Representation::Dense;
    let spec = MaterialSpec {
        name: at("stress".to_string()),
        model: at(Source::Analytic(kind)),
        representation: form,
        eta: Some(at(ParamValue::Fixed(params.eta))),
        beta: rough("beta", params.beta),
        beta_m: rough("beta_m", params.beta_m),
        beta_n: rough("beta_n", params.beta_n),
        alpha: Some(at(ParamValue::Fixed(params.alpha.to_degrees()))),
        sigma_a: Some(at(params.sigma_a.0)),
        eumelanin: None,
        pheomelanin: None,
        color: None,
        resolution: Some(at(Resolution {
            theta_i,
            phi,
            theta_o: dense.then_some(theta_o),
        })),
        tolerance: None,
        lobes: Default::default(),
        paths: None,
        seed: None,
        scattering: None,
    };
    let m = Manifest {
        output: Output::default(),
        materials: vec![at(spec)],
    };
    let jobs = plan(&m, "", "stress").map_err(|e| e.to_string())?;
    let res = Res {
        theta_i,
        phi,
        theta_o,
    };
    let t = compute(&jobs[0], res).map_err(|e| e.to_string())?;
    build_flut(&t, "").map_err(|e| e.to_string())
}

/// A manifest value with no place in a manifest's text.
fn at<T>(v: T) -> Spanned<T> {
    Spanned::new(0..0, v)
}
