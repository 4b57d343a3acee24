//! One material's section of the report: heat maps of S, longitudinal widths and cones
//! against φ, error tables against the source and the Monte Carlo, furnace and lost energy.

use crate::FiberParams;
use fiberlut::{Lobe, Material, Query};
use rayon::prelude::*;
use serde::Serialize;

use super::compare::{contender, lobe_error, model_at};
use super::histcmp::{
    bin_average, bin_moments, mc_values, select, z_scores, BinValues, McError, ZScores,
};
use crate::bake::compute::verify::pooled_error;
use crate::bake::manifest::Source;
use crate::bake::plan::Job;
use crate::mc::fit::fit_lobe;
use crate::mc::{simulate, McConfig, McResult};
use crate::model::registry::ModelKind;
use crate::model::FiberModel;
use crate::scatter::{lobe_means, Model, Table};

/// Sampling settings of a material section.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SectionConfig {
    /// θi of the heat maps and error tables, degrees.
    pub theta_i_deg: Vec<f64>,
    /// θi of the width/cone figures, degrees.
    pub widths_theta_i_deg: Vec<f64>,
    pub paths: u64,
    pub bins_theta_o: usize,
    pub bins_phi: usize,
    pub seed: u64,
    /// Held-out directions for the table-versus-source error (4 runs pooled).
    pub held_out_points: usize,
}

/// The models compared with the Monte Carlo, in report order.
pub const MODELS: [ModelKind; 4] = [
    ModelKind::Deon14,
    ModelKind::Chiang16,
    ModelKind::Deon11,
    ModelKind::Marschner03,
];

/// Per-lobe ε against the Monte Carlo (r, tt, trt, res, total).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LobeErrors {
    pub who: String,
    pub r: McError,
    pub tt: McError,
    pub trt: McError,
    pub res: McError,
    pub total: McError,
}

fn lobe_errors(who: &str, mc: &McResult, v: &BinValues) -> LobeErrors {
    LobeErrors {
        who: who.to_string(),
        r: lobe_error(mc, v, Some(Lobe::R)),
        tt: lobe_error(mc, v, Some(Lobe::Tt)),
        trt: lobe_error(mc, v, Some(Lobe::Trt)),
        res: lobe_error(mc, v, Some(Lobe::Res)),
        total: lobe_error(mc, v, None),
    }
}

/// The five heat maps of one row (total S, mean of RGB, 1/sr, on the MC bin grid).
#[derive(Clone, Debug, PartialEq)]
pub struct HeatRow {
    pub theta_i_deg: f64,
    pub bins_theta_o: usize,
    pub bins_phi: usize,
    /// (label, values), `k * bins_phi + j`.
    pub panels: Vec<(String, Vec<f64>)>,
    /// How many of `panels` are values (the rest are differences).
    pub n_values: usize,
}

/// Everything measured at one θi.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AtTheta {
    pub theta_i_deg: f64,
    /// Against the Monte Carlo: the table first, then [`MODELS`].
    pub vs_mc: Vec<LobeErrors>,
    /// The table's per-bin z-scores against the Monte Carlo (total S).
    pub table_z: ZScores,
    /// Max |T − S| over the bins of the table against its source (1/sr), and that relative to
    /// the source's largest bin.
    pub table_max_abs: f64,
    pub table_max_abs_rel_peak: f64,
    /// Albedo (mean of RGB) of the source and the table, and their relative difference.
    pub source_albedo: f64,
    pub table_albedo: f64,
    pub albedo_error: f64,
    pub mc_albedo: f64,
    pub mc_lost: f64,
    #[serde(skip)]
    pub heat: HeatRow,
}

/// One lobe's width and cone against φ for one contender (degrees).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WidthCurve {
    pub who: String,
    pub lobe: &'static str,
    /// (φ, √v, θcone), degrees.
    pub points: Vec<(f64, f64, f64)>,
}

/// Drop the points of φ where the lobe carries under 1% of its largest N over φ: a width
/// fitted to almost no energy is noise (and for the Monte Carlo, unresolved).
fn significant(points: Vec<(f64, f64, f64, f64)>) -> Vec<(f64, f64, f64)> {
    let peak = points.iter().map(|p| p.3).fold(0.0, f64::max);
    points
        .into_iter()
        .filter(|p| p.3 >= 0.01 * peak && p.3 > 0.0)
        .map(|p| (p.0, p.1, p.2))
        .collect()
}

/// Width figure data at one θi.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Widths {
    pub theta_i_deg: f64,
    pub curves: Vec<WidthCurve>,
}

/// White furnace (σa = 0) of the models and the Monte Carlo at the material's roughness.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FurnaceRow {
    pub theta_i_deg: f64,
    /// (model, ∫ S dωo) for each of [`MODELS`].
    pub models: Vec<(String, f64)>,
    pub mc_albedo: f64,
    pub mc_lost: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MaterialSection {
    pub name: String,
    pub source: String,
    /// The model drawn as "analytic" in the heat maps: the source, or deon14 for a Monte Carlo
    /// material.
    pub analytic: String,
    #[serde(serialize_with = "crate::bake::plan::ser_params")]
    pub params: FiberParams,
    /// Parameter axes are evaluated at their first node.
    pub axes_at_first_node: bool,
    /// ε of the table against its source at held-out points (analytic sources only).
    pub table_vs_source: Option<f64>,
    pub held_out_points: usize,
    pub at_theta: Vec<AtTheta>,
    pub widths: Vec<Widths>,
    pub furnace: Vec<FurnaceRow>,
}

#[derive(Debug, thiserror::Error)]
pub enum SectionError {
    #[error("material {name}: Monte Carlo: {source}")]
    Mc {
        name: String,
        source: crate::mc::McError,
    },
    #[error("material {name}: model: {source}")]
    Model {
        name: String,
        source: crate::model::ModelError,
    },
}

/// Build the section of `job`, whose table is `table` (loaded from the bake's output).
pub fn section(
    job: &Job,
    table: &Material,
    table_bytes: &[u8],
    cfg: &SectionConfig,
) -> Result<MaterialSection, SectionError> {
    let name = job.name.clone();
    let base = job.base;
    let model_err = |source| SectionError::Model {
        name: name.clone(),
        source,
    };
    let mc_err = |source| SectionError::Mc {
        name: name.clone(),
        source,
    };
    let source = match job.source {
        Source::Analytic(k) => Some(k),
        Source::Mc => None,
    };
    let analytic_kind = source.unwrap_or(ModelKind::Deon14);
    let analytic = contender(analytic_kind, source, &base).map_err(model_err)?;
    let models: Vec<(ModelKind, Box<dyn FiberModel>)> = MODELS
        .iter()
        .map(|&k| contender(k, source, &base).map(|m| (k, m)))
        .collect::<Result<_, _>>()
        .map_err(model_err)?;

    let table_vs_source = if matches!(job.source, Source::Analytic(_)) {
        pooled_error(job, table_bytes, cfg.held_out_points).relative_l2
    } else {
        None
    };

    let run_mc = |t: f64, params: FiberParams, paths: u64| {
        let mut c = McConfig::new(t.to_radians(), params, paths);
        c.seed = cfg.seed;
        c.bins_theta_o = cfg.bins_theta_o;
        c.bins_phi = cfg.bins_phi;
        simulate(&c, &|_| {})
    };

    let mut at_theta = Vec::new();
    let mut widths = Vec::new();
    for &t in &cfg.theta_i_deg {
        let mc = run_mc(t, base, cfg.paths).map_err(mc_err)?;
        let tv = bin_average(&mc, lobe_means(Table::full(table)));
        let av = bin_average(&mc, lobe_means(Model(analytic.as_ref())));
        let model_bins: Vec<(ModelKind, BinValues)> = models
            .iter()
            .map(|(k, m)| {
                if *k == analytic_kind {
                    (*k, av.clone())
                } else {
                    (*k, bin_average(&mc, lobe_means(Model(m.as_ref()))))
                }
            })
            .collect();
        let mut vs_mc = vec![lobe_errors("table", &mc, &tv)];
        for (k, b) in &model_bins {
            vs_mc.push(lobe_errors(k.name(), &mc, b));
        }
        let (s, var) = mc_values(&mc, None);
        let t_tot = select(&tv, None);
        let a_tot = select(&av, None);
        let reference = if matches!(job.source, Source::Mc) {
            &s
        } else {
            &a_tot
        };
        let peak = reference.iter().cloned().fold(0.0, f64::max);
        let max_abs = t_tot
            .iter()
            .zip(reference)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let source_albedo = match job.source {
            Source::Mc => mc.total_albedo().iter().sum::<f64>() / 3.0,
            Source::Analytic(_) => {
                let a = analytic.albedo(t.to_radians());
                a.iter().map(|l| l.mean()).sum()
            }
        };
        let table_albedo = table
            .albedo(&Query::FULL, (t as f32).to_radians())
            .total
            .mean() as f64;
        let diff = |x: &[f64], y: &[f64]| x.iter().zip(y).map(|(a, b)| a - b).collect::<Vec<_>>();
        let heat = HeatRow {
            theta_i_deg: t,
            bins_theta_o: cfg.bins_theta_o,
            bins_phi: cfg.bins_phi,
            panels: vec![
                (format!("{} (analytic)", analytic.name()), a_tot.clone()),
                ("table".into(), t_tot.clone()),
                ("Monte Carlo".into(), s.clone()),
                (
                    if matches!(job.source, Source::Mc) {
                        "table − Monte Carlo".into()
                    } else {
                        "table − source".into()
                    },
                    diff(&t_tot, reference),
                ),
                (
                    format!("{} − Monte Carlo", analytic.name()),
                    diff(&a_tot, &s),
                ),
            ],
            n_values: 3,
        };
        if cfg.widths_theta_i_deg.contains(&t) {
            widths.push(width_curves(&mc, table, &model_bins, &models));
        }
        at_theta.push(AtTheta {
            theta_i_deg: t,
            vs_mc,
            table_z: z_scores(&t_tot, &s, &var),
            table_max_abs: max_abs,
            table_max_abs_rel_peak: if peak > 0.0 { max_abs / peak } else { 0.0 },
            source_albedo,
            table_albedo,
            albedo_error: if source_albedo > 0.0 {
                table_albedo / source_albedo - 1.0
            } else {
                0.0
            },
            mc_albedo: mc.total_albedo().iter().sum::<f64>() / 3.0,
            mc_lost: mc.lost.iter().sum::<f64>() / 3.0,
            heat,
        });
    }

    // White furnace: σa = 0 at the material's roughness and tilt.
    let white = FiberParams {
        sigma_a: fiberlut::Rgb::zero(),
        ..base
    };
    let white_models: Vec<Box<dyn FiberModel>> = MODELS
        .iter()
        .map(|&k| model_at(k, &white))
        .collect::<Result<_, _>>()
        .map_err(model_err)?;
    // The models' albedo quadratures take seconds each: the θi rows run in parallel (collected
    // in order, so the numbers do not depend on the thread count).
    let furnace = cfg
        .theta_i_deg
        .par_iter()
        .map(|&t| {
            let mc = run_mc(t, white, cfg.paths / 4).map_err(mc_err)?;
            Ok(FurnaceRow {
                theta_i_deg: t,
                models: white_models
                    .iter()
                    .map(|m| {
                        let a = m.albedo(t.to_radians());
                        (m.name().to_string(), a.iter().map(|l| l.mean()).sum())
                    })
                    .collect(),
                mc_albedo: mc.total_albedo().iter().sum::<f64>() / 3.0,
                mc_lost: mc.lost.iter().sum::<f64>() / 3.0,
            })
        })
        .collect::<Result<Vec<_>, SectionError>>()?;

    Ok(MaterialSection {
        name,
        source: job.source.name().to_string(),
        analytic: analytic.name().to_string(),
        params: base,
        axes_at_first_node: !job.axes.is_empty(),
        table_vs_source,
        held_out_points: 4 * cfg.held_out_points,
        at_theta,
        widths,
        furnace,
    })
}

/// Width and cone against φ per lobe (R, TT, TRT): the Monte Carlo's moment fit per φ bin
/// (bins whose N has a relative standard error under 10%), deon14's own lobe parameters, the
/// table's stored lobes, and the separable models' bin-moment fits.
fn width_curves(
    mc: &McResult,
    table: &Material,
    model_bins: &[(ModelKind, BinValues)],
    models: &[(ModelKind, Box<dyn FiberModel>)],
) -> Widths {
    let t = mc.config.theta_i;
    let deg = |x: f64| x.to_degrees();
    let ll = mc.config.bins_phi;
    let centres: Vec<f64> = (0..ll)
        .map(|j| {
            let (a, b) = mc.phi_edges(j);
            0.5 * (a + b)
        })
        .collect();
    let mut curves = Vec::new();
    for lobe in [Lobe::R, Lobe::Tt, Lobe::Trt] {
        let fits = fit_lobe(mc, lobe);
        curves.push(WidthCurve {
            who: "Monte Carlo".into(),
            lobe: lobe.name(),
            points: significant(
                fits.iter()
                    .flatten()
                    .filter(|f| !f.clamped && f.n_stderr < 0.1 * f.n.mean())
                    .map(|f| {
                        let phi = deg(0.5 * (f.phi_lo + f.phi_hi));
                        (phi, deg(f.v.sqrt()), deg(f.cone), f.n.mean())
                    })
                    .collect(),
            ),
        });
        for (k, m) in models {
            let points = if *k == ModelKind::Deon14 {
                centres
                    .iter()
                    .filter_map(|&phi| {
                        let p = m.lobe_params(t, phi)?[lobe.index()];
                        Some((deg(phi), deg(p.v.sqrt()), deg(p.cone), p.n.mean()))
                    })
                    .collect()
            } else {
                let bins = &model_bins.iter().find(|(kk, _)| kk == k).expect("bins").1;
                bin_moment_fits(mc, &bins[lobe.index()])
                    .into_iter()
                    .zip(&centres)
                    .filter_map(|(f, &phi)| f.map(|(n, v, c)| (deg(phi), deg(v.sqrt()), deg(c), n)))
                    .collect()
            };
            let points = significant(points);
            curves.push(WidthCurve {
                who: k.name().to_string(),
                lobe: lobe.name(),
                points,
            });
        }
        let shapes: Vec<(f64, f64, f64, f64)> = centres
            .iter()
            .filter_map(|&phi| {
                let s = table.lobe_shapes(&Query::FULL, t as f32, phi as f32)[lobe.index()]?;
                Some((
                    deg(phi),
                    deg((s.v as f64).sqrt()),
                    deg(s.theta_cone as f64),
                    s.n.mean() as f64,
                ))
            })
            .collect();
        let shapes = significant(shapes);
        if !shapes.is_empty() {
            curves.push(WidthCurve {
                who: "table".into(),
                lobe: lobe.name(),
                points: shapes,
            });
        }
    }
    Widths {
        theta_i_deg: deg(t),
        curves,
    }
}

/// Per φ bin, (N, v, θcone) of the M_c matching the sin-moments of a lobe's bin averages;
/// `None` where the lobe is empty or the moments are not those of any M_c.
fn bin_moment_fits(mc: &McResult, values: &[f64]) -> Vec<Option<(f64, f64, f64)>> {
    bin_moments(mc, values)
        .into_iter()
        .map(|m| {
            let (n, m1, m2) = m?;
            let f = fiberlut::longitudinal::fit_moments(m1, m2);
            (!f.clamped).then_some((n, f.v, f.theta_c))
        })
        .collect()
}
