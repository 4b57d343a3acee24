//! A one-material table baked in-process from parameters, through exactly the path
//! `fiberlut bake` takes (manifest text → plan → node values → builder).

/// Bake a one-material table of `kind` at `params` through the baker's own path (manifest
/// text → plan → node values → builder), at a small resolution: `theta_i` × `phi` nodes
/// (× `theta_o` for the dense form). Used to stress tables at extreme parameters and by the
/// renderer's table panel.
pub fn model_table(
    kind: crate::model::registry::ModelKind,
    params: &crate::FiberParams,
    form: fiberlut::Representation,
    theta_i: usize,
    phi: usize,
    theta_o: usize,
) -> Result<fiberlut::AlignedBytes, String> {
    use super::{compute::compute, manifest::Manifest, plan::plan, table::build_flut, types::Res};
    let p = params;
    let text = format!(
        "[[material]]\nname = \"stress\"\nmodel = \"{}\"\nrepresentation = \"{}\"\n\
         eta = {:?}\nbeta = {:?}\nbeta_m = {:?}\nbeta_n = {:?}\nalpha = {:?}\n\
         sigma_a = [{:?}, {:?}, {:?}]\nresolution = {{ theta_i = {theta_i}, phi = {phi}{} }}\n",
        kind.name(),
        form.name(),
        p.eta,
        p.beta,
        p.beta_m,
        p.beta_n,
        p.alpha.to_degrees(),
        p.sigma_a.0[0],
        p.sigma_a.0[1],
        p.sigma_a.0[2],
        match form {
            fiberlut::Representation::Lobe => String::new(),
            fiberlut::Representation::Dense => format!(", theta_o = {theta_o}"),
        },
    );
    // Manifests reject a parameter the model does not read: drop the unread roughness.
    let text: String = text
        .lines()
        .filter(|l| {
            let key = l.split(" =").next().unwrap_or("");
            !matches!(key, "beta" | "beta_m" | "beta_n") || kind.roughness_params().contains(&key)
        })
        .map(|l| format!("{l}\n"))
        .collect();
    let m = Manifest::parse(&text, "stress").map_err(|e| e.to_string())?;
    let jobs = plan(&m, &text, "stress").map_err(|e| e.to_string())?;
    let t = compute(
        &jobs[0],
        Res {
            theta_i,
            phi,
            theta_o,
        },
    )
    .map_err(|e| e.to_string())?;
    build_flut(&t, "").map_err(|e| e.to_string())
}
