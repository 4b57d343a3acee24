//! A material's table: its layout for the runtime's builder, its node values with the
//! manifest's lobe selection applied, and its encoding as a `.flut` file by the builder (the
//! single writer of `.flut`).

use fiberlut::builder::{AxisSpec, LutBuilder, MaterialSpec as TableSpec};
use fiberlut::format::{Dtype, Param, Provenance};
use fiberlut::{AlignedBytes, Lobe, LobeMask, Rgb};

use super::manifest::LobeSelection;
use super::plan::Job;
use super::types::{BakeError, NodeValues, Res, BAKER};
use crate::model::LobeParams;

/// A lobe whose albedo stays below this fraction of the total at every θi node (and every
/// parameter node) is dropped by `lobes = "auto"`, its energy folded into the residual.
pub const AUTO_LOBE_THRESHOLD: f64 = 1e-3;

/// Largest finite f16 (values from 65520 up round to ∞).
const F16_MAX: f64 = 65504.0;

/// A material ready for the builder.
#[derive(Clone, Debug)]
pub struct Table {
    pub spec: TableSpec,
    pub values: NodeValues,
    /// Lobes dropped by `lobes = "auto"` (energy folded into the residual) or not listed.
    pub dropped: Vec<Lobe>,
    /// Whether the dropped energy was folded into a kept residual lobe.
    pub folded: bool,
}

impl Table {
    /// A table of computed node values with the manifest's lobe selection applied.
    pub fn with_lobes(
        spec: TableSpec,
        values: NodeValues,
        lobes: &LobeSelection,
        res: Res,
    ) -> Table {
        let mut table = Table {
            spec,
            values,
            dropped: Vec::new(),
            folded: false,
        };
        select_lobes(&mut table, lobes, res);
        // f16 holds at most 65504, less than the peak N or S of extremely narrow lobes (β →
        // 1e-4, η → 1): such a table is stored in f32 (the format allows either), and every
        // table that fits f16 keeps its bytes.
        if table.max_stored_value() > F16_MAX {
            table.spec.dtype = Dtype::F32;
        }
        table
    }

    /// Indices of the lobes the table keeps.
    fn kept(&self) -> Vec<usize> {
        Lobe::ALL
            .iter()
            .filter(|l| self.spec.lobes.contains(**l))
            .map(|l| l.index())
            .collect()
    }

    /// The largest magnitude the builder will store (N or S of a kept lobe, or a cone).
    /// Widths are stored as σ = √v ≤ [`fiberlut::format::SIGMA_MAX`], which fits f16.
    pub fn max_stored_value(&self) -> f64 {
        let kept = self.kept();
        let rgb = |c: Rgb<f64>| c.0.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        match &self.values {
            NodeValues::Lobe(v) => v
                .iter()
                .flat_map(|n| kept.iter().map(move |&p| rgb(n[p].n).max(n[p].cone.abs())))
                .fold(0.0, f64::max),
            NodeValues::Dense(v) => v
                .iter()
                .flat_map(|n| kept.iter().map(move |&p| rgb(n[p])))
                .fold(0.0, f64::max),
        }
    }

    /// Whether every stored value is grey (r = g = b in f32), so the builder stores one colour
    /// channel instead of three.
    pub fn is_grey(&self) -> bool {
        let grey = |c: Rgb<f64>| c.0[0] as f32 == c.0[1] as f32 && c.0[1] as f32 == c.0[2] as f32;
        let kept = self.kept();
        match &self.values {
            NodeValues::Lobe(v) => v.iter().all(|n| kept.iter().all(|&p| grey(n[p].n))),
            NodeValues::Dense(v) => v.iter().all(|n| kept.iter().all(|&p| grey(n[p]))),
        }
    }
}

/// The table layout for `job` at resolution `res`.
pub fn table_spec(job: &Job, res: Res) -> TableSpec {
    let mut spec = TableSpec::new(&job.name, job.source.name());
    spec.params = job.base.to_params();
    // θi nodes uniform in θi (the builder's default warp; see its docs).
    spec.theta_i.nodes = res.theta_i as u32;
    spec.phi_nodes = res.phi as u32;
    spec.theta_o_nodes = res.theta_o as u32;
    // Parameters baked as axes are recorded as [lo, hi] (docs/cli.md).
    for a in &job.axes {
        let (lo, hi) = if a.name == "alpha" {
            (a.lo.to_radians(), a.hi.to_radians())
        } else {
            (a.lo, a.hi)
        };
        if let Some(p) = spec.params.iter_mut().find(|p| p.name == a.name) {
            p.values = vec![lo, hi];
        } else {
            spec.params.push(Param::new(a.name, &[lo, hi]));
        }
        spec.param_axes
            .push(AxisSpec::param(a.name, lo, hi, a.nodes as u32));
    }
    spec
}

/// Per-lobe albedo (mean of RGB) at every outer node (params…, θi) of a lobe-form table,
/// by the trapezoid rule over φ ∈ [0, π], doubled for φ < 0: exactly what the runtime's
/// piecewise-linear N integrates to.
pub fn lobe_albedos(values: &[[LobeParams; 4]], n_phi: usize) -> Vec<[f64; 4]> {
    let h = core::f64::consts::PI / (n_phi - 1) as f64;
    values
        .chunks(n_phi)
        .map(|row| {
            core::array::from_fn(|p| {
                let mut s = 0.0;
                for w in row.windows(2) {
                    s += 0.5 * h * (w[0][p].n.mean() + w[1][p].n.mean());
                }
                2.0 * s
            })
        })
        .collect()
}

/// Apply the manifest's lobe selection: keep the listed lobes, or with `auto` drop every
/// non-residual lobe whose albedo stays below [`AUTO_LOBE_THRESHOLD`]; fold the energy of
/// dropped lobes into the residual when the residual is kept, so total albedo is unchanged.
pub fn select_lobes(table: &mut Table, sel: &LobeSelection, res: Res) {
    let keep: Vec<Lobe> = match sel {
        LobeSelection::All => Lobe::ALL.to_vec(),
        LobeSelection::List(v) => v.clone(),
        LobeSelection::Auto => match &table.values {
            NodeValues::Lobe(v) => {
                let alb = lobe_albedos(v, res.phi);
                Lobe::ALL
                    .into_iter()
                    .filter(|l| {
                        *l == Lobe::Res
                            || alb.iter().any(|a| {
                                let total: f64 = a.iter().sum();
                                a[l.index()] >= AUTO_LOBE_THRESHOLD * total
                            })
                    })
                    .collect()
            }
            // Dense tables keep every lobe: their values are not separable into a residual shape.
            NodeValues::Dense(_) => Lobe::ALL.to_vec(),
        },
    };
    table.dropped = Lobe::ALL
        .into_iter()
        .filter(|l| !keep.contains(l))
        .collect();
    table.folded = false;
    let mut mask = LobeMask::NONE;
    for l in &keep {
        mask = mask.with(*l);
    }
    table.spec.lobes = mask;
    if table.dropped.is_empty() || !keep.contains(&Lobe::Res) {
        return;
    }
    table.folded = true;
    match &mut table.values {
        NodeValues::Lobe(v) => {
            for node in v.iter_mut() {
                for l in &table.dropped {
                    let n = node[l.index()].n;
                    node[Lobe::Res.index()].n += n;
                }
            }
        }
        NodeValues::Dense(v) => {
            for node in v.iter_mut() {
                for l in &table.dropped {
                    let s = node[l.index()];
                    node[Lobe::Res.index()] += s;
                }
            }
        }
    }
}

/// Encode one material as a `.flut` file (loaded back by the builder as a check).
pub fn build_flut(t: &Table, input_hash: &str) -> Result<AlignedBytes, BakeError> {
    let mut b = LutBuilder::new(Provenance {
        baker: BAKER.into(),
        input_hash: input_hash.into(),
    });
    let err = |e: fiberlut::builder::BuildError| BakeError::Build {
        material: t.spec.name.clone(),
        message: e.to_string(),
    };
    let n_phi = t.spec.phi_nodes as usize;
    let n_to = t.spec.theta_o_nodes as usize;
    let n_ti = t.spec.theta_i.nodes as usize;
    let param_nodes: Vec<usize> = t.spec.param_axes.iter().map(|a| a.nodes as usize).collect();
    let outer = |idx: &fiberlut::builder::NodeIndex| {
        let mut o = 0usize;
        for (a, n) in param_nodes.iter().enumerate() {
            o = o * n + idx.params[a];
        }
        o * n_ti + idx.theta_i
    };
    match &t.values {
        NodeValues::Lobe(v) => {
            b.add_lobe_material(&t.spec, |p| {
                let r = &v[outer(&p.index) * n_phi + p.index.phi];
                r.map(|l| fiberlut::builder::LobeNode {
                    n: l.n,
                    theta_cone: l.cone,
                    v: l.v,
                })
            })
            .map_err(err)?;
        }
        NodeValues::Dense(v) => {
            b.add_dense_material(&t.spec, |p| {
                v[(outer(&p.index) * n_to + p.index.theta_o) * n_phi + p.index.phi]
            })
            .map_err(err)?;
        }
    }
    b.to_aligned().map_err(err)
}
