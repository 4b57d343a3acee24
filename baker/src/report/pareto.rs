//! Run time against error: one material baked in both representations at several
//! resolutions, each table timed (eval and sample, ns per call) and measured against its
//! analytic source and against the Monte Carlo; the analytic models are timed and measured
//! beside them as reference points. All timings come from this one run.

use std::hint::black_box;
use std::time::Instant;

use fiberlut::{Angles, Lut, Query};
use serde::Serialize;

use super::histcmp::{bin_average, mc_values, relative_l2, select};
use super::material::MODELS;
use crate::bake::compute::compute;
use crate::bake::compute::verify::pooled_error;
use crate::bake::manifest::Representation;
use crate::bake::plan::{Job, ResolutionChoice};
use crate::bake::table::build_flut;
use crate::bake::types::Res;
use crate::mc::{simulate, McConfig, McResult};
use crate::model::FiberModel;
use crate::scatter::{lobe_means, Model, Table};
use fiberlut::rng::SplitMix64;

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ParetoConfig {
    /// θi nodes per lobe table (φ gets one more).
    pub lobe_nodes: Vec<usize>,
    /// Nodes per axis of the dense tables (θi = θo = n, φ = n + 1).
    pub dense_nodes: Vec<usize>,
    /// Random points per timing repetition, and repetitions (the median is reported).
    pub timing_points: usize,
    pub timing_repeats: usize,
    pub held_out_points: usize,
    /// θi of the Monte Carlo comparison, degrees; paths per θi.
    pub mc_theta_i_deg: Vec<f64>,
    pub mc_paths: u64,
    pub seed: u64,
}

/// One point of the Pareto plot.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ParetoPoint {
    /// "lobe", "dense" or "analytic".
    pub kind: &'static str,
    /// Resolution (`64x65`) or model name.
    pub label: String,
    pub bytes: Option<usize>,
    pub eval_ns: f64,
    pub sample_ns: Option<f64>,
    /// ε against the analytic source at held-out points (tables), 0 for the source itself.
    pub error_vs_source: Option<f64>,
    /// ε of the total S against the Monte Carlo, averaged over `mc_theta_i_deg`.
    pub error_vs_mc: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Pareto {
    pub material: String,
    pub source: String,
    pub config: ParetoConfig,
    pub points: Vec<ParetoPoint>,
}

#[derive(Debug, thiserror::Error)]
pub enum ParetoError {
    #[error("Monte Carlo: {0}")]
    Mc(#[from] crate::mc::McError),
    #[error("model: {0}")]
    Model(#[from] crate::model::ModelError),
    #[error("table: {0}")]
    Table(String),
}

/// Median of `repeats` timings of `f` over `points` calls, ns per call.
fn time_ns(repeats: usize, points: usize, mut f: impl FnMut(usize)) -> f64 {
    let mut t: Vec<f64> = (0..repeats)
        .map(|_| {
            let t0 = Instant::now();
            for i in 0..points {
                f(i);
            }
            t0.elapsed().as_secs_f64() * 1e9 / points as f64
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

/// Random directions (θi uniform in sin θ over the full range, θo likewise, φ uniform).
fn random_angles(n: usize, seed: u64) -> Vec<Angles<f64>> {
    let mut st = SplitMix64::new(seed);
    let half_pi = core::f64::consts::FRAC_PI_2;
    (0..n)
        .map(|_| Angles {
            theta_i: (2.0 * st.next_f64() - 1.0).asin().clamp(-half_pi, half_pi),
            theta_o: (2.0 * st.next_f64() - 1.0).asin().clamp(-half_pi, half_pi),
            phi: core::f64::consts::PI * (2.0 * st.next_f64() - 1.0),
        })
        .collect()
}

fn mean_mc_error(mcs: &[McResult], f: &(dyn Fn(&Angles<f64>) -> [f64; 4] + Sync)) -> f64 {
    let e: Vec<f64> = mcs
        .iter()
        .map(|mc| {
            let (s, var) = mc_values(mc, None);
            relative_l2(
                &select(&bin_average(mc, f), None),
                &s,
                &var,
                mc.bin_solid_angle(),
            )
            .relative_l2
        })
        .collect();
    e.iter().sum::<f64>() / e.len().max(1) as f64
}

/// Run the sweep on `job` (an analytic material).
pub fn run(job: &Job, cfg: &ParetoConfig, progress: &dyn Fn()) -> Result<Pareto, ParetoError> {
    let crate::bake::manifest::Source::Analytic(kind) = job.source else {
        return Err(ParetoError::Table(
            "the sweep needs an analytic source".into(),
        ));
    };
    let mut mcs = Vec::new();
    for &t in &cfg.mc_theta_i_deg {
        let mut c = McConfig::new(t.to_radians(), job.base, cfg.mc_paths);
        c.seed = cfg.seed;
        mcs.push(simulate(&c, &|_| {})?);
    }
    let pts = random_angles(cfg.timing_points, cfg.seed ^ 0x7a11);
    let mut st = SplitMix64::new(cfg.seed ^ 0x5a4d);
    let us: Vec<[f32; 3]> = (0..cfg.timing_points)
        .map(|_| core::array::from_fn(|_| st.next_f64() as f32))
        .collect();
    let mut points = Vec::new();

    let mut tables: Vec<(Representation, usize)> = Vec::new();
    tables.extend(cfg.lobe_nodes.iter().map(|&n| (Representation::Lobe, n)));
    tables.extend(cfg.dense_nodes.iter().map(|&n| (Representation::Dense, n)));
    for (repr, n) in tables {
        let mut j = job.clone();
        j.representation = repr;
        let (res, label) = match repr {
            Representation::Lobe => (
                Res {
                    theta_i: n,
                    phi: n + 1,
                    theta_o: 2 * n,
                },
                format!("{n}x{}", n + 1),
            ),
            Representation::Dense => (
                Res {
                    theta_i: n,
                    phi: n + 1,
                    theta_o: n,
                },
                format!("{n}x{n}x{}", n + 1),
            ),
        };
        j.resolution = ResolutionChoice::Fixed {
            theta_i: res.theta_i,
            phi: res.phi,
            theta_o: Some(res.theta_o),
        };
        let table = compute(&j, res).map_err(|e| ParetoError::Table(e.to_string()))?;
        let bytes = build_flut(&table, "").map_err(|e| ParetoError::Table(e.to_string()))?;
        let lut =
            Lut::from_bytes(bytes.as_bytes()).map_err(|e| ParetoError::Table(e.to_string()))?;
        let m = &lut.materials()[0];
        let q = Query::FULL;
        let eval_ns = time_ns(cfg.timing_repeats, pts.len(), |i| {
            let a = &pts[i];
            black_box(m.eval(
                &q,
                black_box(a.theta_i as f32),
                a.theta_o as f32,
                a.phi as f32,
            ));
        });
        let sample_ns = time_ns(cfg.timing_repeats, pts.len(), |i| {
            black_box(m.sample(&q, black_box(pts[i].theta_i as f32), us[i]));
        });
        let error_vs_source = pooled_error(&j, bytes.as_bytes(), cfg.held_out_points).relative_l2;
        let f = lobe_means(Table::full(m));
        points.push(ParetoPoint {
            kind: repr.name(),
            label,
            bytes: Some(bytes.as_bytes().len()),
            eval_ns,
            sample_ns: Some(sample_ns),
            error_vs_source,
            error_vs_mc: mean_mc_error(&mcs, &f),
        });
        progress();
    }

    for k in MODELS {
        let m: Box<dyn FiberModel> = super::compare::contender(k, Some(kind), &job.base)?;
        // Fewer points for the analytic models (tens of µs per call); every point has a new
        // θi, so no per-θi cache helps: this is their cost in a renderer.
        let n = (pts.len() / 8).max(64);
        let eval_ns = time_ns(cfg.timing_repeats, n, |i| {
            black_box(m.eval(black_box(&pts[i])));
        });
        let f = lobe_means(Model(m.as_ref()));
        points.push(ParetoPoint {
            kind: "analytic",
            label: k.name().to_string(),
            bytes: None,
            eval_ns,
            sample_ns: None,
            error_vs_source: (k == kind).then_some(0.0),
            error_vs_mc: mean_mc_error(&mcs, &f),
        });
        progress();
    }
    Ok(Pareto {
        material: job.name.clone(),
        source: kind.name().to_string(),
        config: cfg.clone(),
        points,
    })
}
