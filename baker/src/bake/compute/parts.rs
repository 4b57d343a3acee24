//! Partial results of work units ([`super::units`]) and their reduction to a material's node
//! values: the one way every bake computes tables, whole or sharded.
//!
//! A run of consecutive units of one material becomes a list of [`Part`]s:
//!
//! * an analytic row unit gives that row's node values ([`Part::Row`]);
//! * the Monte Carlo batches of one row: all [`BATCHES`] give the finished row; batches
//!   0..b give their sums, reduced in batch order ([`Part::Sums`]); batches a..b with a > 0
//!   give one [`Part::Sums`] per batch;
//! * a ladder unit gives the chosen resolution and every node value ([`Part::Material`]).
//!
//! Reducing a row's sums adds them in batch order to the first (which starts at batch 0):
//! the same floating-point additions, in the same order, as a run of all the batches
//! ([`crate::mc::simulate`]), so the node values are bit-identical however the batches were
//! split. Floating-point addition is not associative, so batches after the first part are
//! kept one by one rather than pre-summed.

use fiberlut::Angles;
use rayon::prelude::*;

use super::mc_source::{self, McSums};
use super::moments::lobe_form_row;
use super::units::UnitKind;
use crate::bake::manifest::{Representation, Source};
use crate::bake::plan::Job;
use crate::bake::table::table_spec;
use crate::bake::types::{NodeValues, Res, TableError, TOLERANCE_LADDER};
use crate::mc::{Simulation, BATCHES};
use crate::model::registry::{build, ModelOptions};
use crate::model::FiberModel;

/// The partial result of a run of units.
#[derive(Clone, Debug, PartialEq)]
pub enum Part {
    /// The finished node values of row (`combo`, `theta_i`).
    Row {
        combo: usize,
        theta_i: usize,
        values: NodeValues,
    },
    /// The Monte Carlo sums of batches `start..end` of row (`combo`, `theta_i`), reduced in
    /// batch order (`end = start + 1` unless `start = 0`).
    Sums {
        combo: usize,
        theta_i: usize,
        start: usize,
        end: usize,
        sums: McSums,
    },
    /// A whole material: the resolution its ladder chose and every node value (before the lobe
    /// selection).
    Material { res: Res, values: NodeValues },
}

/// What a part covers, without its values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PartKey {
    Row {
        combo: usize,
        theta_i: usize,
    },
    Sums {
        combo: usize,
        theta_i: usize,
        start: usize,
        end: usize,
    },
    Material,
}

impl Part {
    pub fn key(&self) -> PartKey {
        match *self {
            Part::Row { combo, theta_i, .. } => PartKey::Row { combo, theta_i },
            Part::Sums {
                combo,
                theta_i,
                start,
                end,
                ..
            } => PartKey::Sums {
                combo,
                theta_i,
                start,
                end,
            },
            Part::Material { .. } => PartKey::Material,
        }
    }
}

/// The parts a run of consecutive units (in canonical order) produces.
pub fn part_keys(kinds: &[UnitKind]) -> Vec<PartKey> {
    // Consecutive batches of one row form one run.
    let next_batch = |a: &UnitKind, b: &UnitKind| match *a {
        UnitKind::Batch {
            combo,
            theta_i,
            batch,
        } => {
            *b == UnitKind::Batch {
                combo,
                theta_i,
                batch: batch + 1,
            }
        }
        _ => false,
    };
    let mut keys = Vec::new();
    for run in kinds.chunk_by(next_batch) {
        match run[0] {
            UnitKind::Node { combo, theta_i } => keys.push(PartKey::Row { combo, theta_i }),
            UnitKind::Ladder => keys.push(PartKey::Material),
            UnitKind::Batch {
                combo,
                theta_i,
                batch,
            } => {
                let end = batch + run.len();
                if batch == 0 && end == BATCHES {
                    keys.push(PartKey::Row { combo, theta_i });
                } else if batch == 0 {
                    keys.push(PartKey::Sums {
                        combo,
                        theta_i,
                        start: 0,
                        end,
                    });
                } else {
                    keys.extend((batch..end).map(|b| PartKey::Sums {
                        combo,
                        theta_i,
                        start: b,
                        end: b + 1,
                    }));
                }
            }
        }
    }
    keys
}

/// Compute the row parts of `kinds` (consecutive row or batch units of `job` at `res`).
pub fn compute(job: &Job, res: Res, kinds: &[UnitKind]) -> Result<Vec<Part>, TableError> {
    let keys = part_keys(kinds);
    match job.source {
        Source::Analytic(kind) => {
            let spec = table_spec(job, res);
            let combos = job.param_combos();
            // One model per parameter node this run touches.
            let mut models: Vec<Option<Box<dyn FiberModel>>> =
                (0..combos.len()).map(|_| None).collect();
            for key in &keys {
                let PartKey::Row { combo, .. } = *key else {
                    return Err(parts_error(job, "an analytic material has row units only"));
                };
                if models[combo].is_none() {
                    let m = build(
                        kind,
                        &job.params_at(&combos[combo]),
                        ModelOptions::default(),
                    )
                    .map_err(|source| TableError::Model {
                        material: job.name.clone(),
                        source,
                    })?;
                    models[combo] = Some(m);
                }
            }
            let thetas: Vec<f64> = (0..res.theta_i).map(|i| spec.theta_i.node(i)).collect();
            let phis: Vec<f64> = (0..res.phi).map(|j| spec.phi_axis().node(j)).collect();
            let tos: Vec<f64> = (0..res.theta_o)
                .map(|k| spec.theta_o_axis().node(k))
                .collect();
            Ok(keys
                .par_iter()
                .map(|key| {
                    let PartKey::Row { combo, theta_i } = *key else {
                        unreachable!("checked above")
                    };
                    let m = models[combo].as_deref().expect("built above");
                    let values = analytic_row(job.representation, m, thetas[theta_i], &phis, &tos);
                    Part::Row {
                        combo,
                        theta_i,
                        values,
                    }
                })
                .collect())
        }
        Source::Mc => {
            let spec = table_spec(job, res);
            let combos = job.param_combos();
            let mut parts = Vec::with_capacity(keys.len());
            for key in keys {
                let (combo, theta_i, start, end) = match key {
                    PartKey::Row { combo, theta_i } => (combo, theta_i, 0, BATCHES),
                    PartKey::Sums {
                        combo,
                        theta_i,
                        start,
                        end,
                    } => (combo, theta_i, start, end),
                    PartKey::Material => {
                        return Err(parts_error(job, "a ladder is not a row unit"))
                    }
                };
                let ti = spec.theta_i.node(theta_i);
                let cfg = mc_source::row_config(job, &combos[combo], ti, res);
                let sim = Simulation::new(&cfg).map_err(|e| TableError::Source {
                    material: job.name.clone(),
                    message: e.to_string(),
                })?;
                let sums = if start == 0 {
                    run_reduced(&sim, end, job.representation)
                } else {
                    // A single batch (see `part_keys`).
                    McSums::of(sim.batch(start, &|_| {}), job.representation)
                };
                parts.push(match key {
                    PartKey::Row { .. } => Part::Row {
                        combo,
                        theta_i,
                        values: mc_source::row_values(
                            job.representation,
                            &sums,
                            ti,
                            res,
                            job.paths,
                        ),
                    },
                    _ => Part::Sums {
                        combo,
                        theta_i,
                        start,
                        end,
                        sums,
                    },
                });
            }
            Ok(parts)
        }
    }
}

/// Batches 0..end of `sim`, run in waves of one batch per thread and reduced in batch order
/// from zero (as `simulate` does).
fn run_reduced(sim: &Simulation, end: usize, representation: Representation) -> McSums {
    let wave = rayon::current_num_threads().max(1);
    let ids: Vec<usize> = (0..end).collect();
    let mut total: Option<McSums> = None;
    for group in ids.chunks(wave) {
        let sums: Vec<McSums> = group
            .par_iter()
            .map(|&b| McSums::of(sim.batch(b, &|_| {}), representation))
            .collect();
        for s in sums {
            // From explicit zeros, as `simulate` does (0 + x is not x for x = −0).
            total.get_or_insert_with(|| s.zero_like()).add(&s);
        }
    }
    total.expect("at least one batch")
}

/// One analytic row: lobe form, every lobe's (N, θcone, v) at each φ node; dense form, S_p at
/// each (θo, φ) node.
fn analytic_row(
    representation: Representation,
    m: &dyn FiberModel,
    theta_i: f64,
    phis: &[f64],
    tos: &[f64],
) -> NodeValues {
    match representation {
        Representation::Lobe => NodeValues::Lobe(lobe_form_row(m, theta_i, phis)),
        Representation::Dense => NodeValues::Dense(
            tos.iter()
                .flat_map(|&theta_o| {
                    phis.iter().map(move |&phi| {
                        m.eval(&Angles {
                            theta_i,
                            theta_o,
                            phi,
                        })
                        .lobes
                        .map(|l| l.value)
                    })
                })
                .collect(),
        ),
    }
}

pub(super) fn parts_error(job: &Job, message: impl Into<String>) -> TableError {
    TableError::Parts {
        material: job.name.clone(),
        message: message.into(),
    }
}

/// Values per row: φ nodes (lobe) or θo × φ nodes (dense).
fn row_len(job: &Job, res: Res) -> usize {
    match job.representation {
        Representation::Lobe => res.phi,
        Representation::Dense => res.theta_o * res.phi,
    }
}

/// Check that `values` have the representation of `job` and `len` nodes.
fn check_values(job: &Job, values: &NodeValues, len: usize) -> Result<(), TableError> {
    let (form, got) = match values {
        NodeValues::Lobe(v) => (Representation::Lobe, v.len()),
        NodeValues::Dense(v) => (Representation::Dense, v.len()),
    };
    if form == job.representation && got == len {
        return Ok(());
    }
    Err(parts_error(
        job,
        format!(
            "expected {len} {} node values, got {got} {}",
            job.representation.name(),
            form.name()
        ),
    ))
}

/// Reduce the row parts of every row of `job` at `res`, in canonical order, to the material's
/// node values (builder order: parameter nodes, θi, then φ or θo × φ).
pub fn assemble(job: &Job, res: Res, parts: Vec<Part>) -> Result<NodeValues, TableError> {
    let combos = job.param_combos().len();
    let len = row_len(job, res);
    let mut rows: Vec<NodeValues> = Vec::with_capacity(combos * res.theta_i);
    let mut it = parts.into_iter().peekable();
    for combo in 0..combos {
        for theta_i in 0..res.theta_i {
            let here = format!("row (parameter node {combo}, theta_i node {theta_i})");
            let values = match it.next() {
                Some(Part::Row {
                    combo: c,
                    theta_i: t,
                    values,
                }) if (c, t) == (combo, theta_i) => values,
                Some(Part::Sums {
                    combo: c,
                    theta_i: t,
                    start: 0,
                    end,
                    mut sums,
                }) if (c, t) == (combo, theta_i) && job.source == Source::Mc => {
                    // Add the remaining batches, one by one, in batch order.
                    let mut next = end;
                    while next < BATCHES {
                        match it.next() {
                            Some(Part::Sums {
                                combo: c,
                                theta_i: t,
                                start,
                                end,
                                sums: s,
                            }) if (c, t) == (combo, theta_i)
                                && start == next
                                && end == next + 1 =>
                            {
                                if !sums.add(&s) {
                                    return Err(parts_error(
                                        job,
                                        format!("{here}: batch {start} has another layout"),
                                    ));
                                }
                                next = end;
                            }
                            _ => {
                                return Err(parts_error(
                                    job,
                                    format!("{here}: path batch {next} is missing"),
                                ))
                            }
                        }
                    }
                    check_sums(job, &sums, res, &here)?;
                    let ti = table_spec(job, res).theta_i.node(theta_i);
                    mc_source::row_values(job.representation, &sums, ti, res, job.paths)
                }
                _ => {
                    return Err(parts_error(
                        job,
                        format!("{here} is missing or out of order"),
                    ))
                }
            };
            check_values(job, &values, len)?;
            rows.push(values);
        }
    }
    if it.next().is_some() {
        return Err(parts_error(job, "more parts than rows"));
    }
    Ok(concat(job.representation, rows))
}

/// Check that a row part has the layout of `job` at `res` (node count, form, bins), before
/// it is reduced: a merge checks each shard file's parts this way.
pub fn check_part(job: &Job, res: Res, part: &Part) -> Result<(), TableError> {
    match part {
        Part::Row {
            combo,
            theta_i,
            values,
        } => check_values(job, values, row_len(job, res)).map_err(|e| at_row(e, *combo, *theta_i)),
        Part::Sums {
            combo,
            theta_i,
            sums,
            ..
        } => check_sums(
            job,
            sums,
            res,
            &format!("row (parameter node {combo}, theta_i node {theta_i})"),
        ),
        Part::Material { .. } => Err(parts_error(job, "a whole-material part for a row unit")),
    }
}

/// Check a whole-material part: a ladder rung's resolution and its node count.
pub fn check_material(job: &Job, res: Res, values: &NodeValues) -> Result<(), TableError> {
    if !TOLERANCE_LADDER
        .iter()
        .any(|&r| super::units::ladder_res(r) == res)
    {
        return Err(parts_error(
            job,
            format!(
                "resolution {}x{} (theta_o {}) is not a rung of the tolerance ladder",
                res.theta_i, res.phi, res.theta_o
            ),
        ));
    }
    check_values(
        job,
        values,
        job.param_combos().len() * res.theta_i * row_len(job, res),
    )
}

fn at_row(e: TableError, combo: usize, theta_i: usize) -> TableError {
    match e {
        TableError::Parts { material, message } => TableError::Parts {
            material,
            message: format!("row (parameter node {combo}, theta_i node {theta_i}): {message}"),
        },
        e => e,
    }
}

/// Check the layout of reduced Monte Carlo sums against the bins of `res`.
fn check_sums(job: &Job, sums: &McSums, res: Res, here: &str) -> Result<(), TableError> {
    let cfg = mc_source::row_config(job, &vec![0; job.axes.len()], 0.0, res);
    let (kk, ll) = (cfg.bins_theta_o, cfg.bins_phi);
    let ok = match (job.representation, sums) {
        (Representation::Lobe, McSums::Lobe { phi_w, phi_m }) => {
            phi_w.len() == 4 * ll && phi_m.len() == 4 * ll
        }
        (Representation::Dense, McSums::Dense { hist }) => hist.len() == 4 * kk * ll,
        _ => false,
    };
    if ok {
        Ok(())
    } else {
        Err(parts_error(
            job,
            format!("{here}: the Monte Carlo sums do not match the resolution"),
        ))
    }
}

/// The rows' node values one after another (their forms checked by `check_values`).
fn concat(representation: Representation, rows: Vec<NodeValues>) -> NodeValues {
    let (mut lobe, mut dense) = (Vec::new(), Vec::new());
    for r in rows {
        match r {
            NodeValues::Lobe(v) => lobe.extend(v),
            NodeValues::Dense(v) => dense.extend(v),
        }
    }
    match representation {
        Representation::Lobe => NodeValues::Lobe(lobe),
        Representation::Dense => NodeValues::Dense(dense),
    }
}

/// Every node value of `job` at `res`, computed whole (all its row units at once).
pub fn compute_all(job: &Job, res: Res) -> Result<NodeValues, TableError> {
    let kinds = super::units::node_units(job, res);
    let parts = compute(job, res, &kinds)?;
    assemble(job, res, parts)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bake::compute::units::{fixed_res, node_units};
    use crate::bake::manifest::Manifest;
    use crate::bake::plan::plan;
    use crate::mc::simulate;

    fn job(text: &str) -> Job {
        let m = Manifest::parse(text, "t.toml").unwrap();
        plan(&m, text, "t.toml").unwrap().remove(0)
    }

    const MC_LOBE: &str = "[[material]]\nname = \"a\"\nmodel = \"mc\"\nbeta = { range = [0.15, 0.3], nodes = 2 }\neumelanin = 0.4\npaths = 1000\nresolution = { theta_i = 3, phi = 5 }\n";
    const MC_DENSE: &str = "[[material]]\nname = \"d\"\nmodel = \"mc\"\nrepresentation = \"dense\"\nbeta = 0.2\npaths = 1000\nresolution = { theta_i = 2, theta_o = 4, phi = 5 }\n";

    /// The f64 node values, bit for bit (Debug prints the shortest round-trip form of every
    /// f64, −0 included).
    fn bits(v: &NodeValues) -> String {
        format!("{v:?}")
    }

    /// Cut the units anywhere (inside rows, at row boundaries, after batch 0, before the last
    /// batch): the reduced f64 node values are those of the whole computation, bit for bit.
    /// (The `.flut` stores f16, so the byte-identical outputs of tests/shard.rs alone would not
    /// see a last-bit difference.)
    #[test]
    fn cut_units_reduce_bit_identically() {
        for text in [MC_LOBE, MC_DENSE] {
            let job = job(text);
            let res = fixed_res(&job).unwrap();
            let kinds = node_units(&job, res);
            let whole = bits(&compute_all(&job, res).unwrap());
            let n = kinds.len();
            for cuts in [
                vec![1],
                vec![63],
                vec![64],
                vec![65, 100],
                vec![3, 64 + 17, 2 * 64 + 62, n - 1],
            ] {
                let mut bounds = vec![0];
                bounds.extend(cuts.iter().copied().filter(|&c| c < n));
                bounds.push(n);
                let mut parts = Vec::new();
                for w in bounds.windows(2) {
                    parts.extend(compute(&job, res, &kinds[w[0]..w[1]]).unwrap());
                }
                // A cut inside a row leaves batch sums to reduce; one at a row boundary none.
                let inside = cuts.iter().any(|c| c % BATCHES != 0);
                assert_eq!(
                    parts.iter().any(|p| matches!(p, Part::Sums { .. })),
                    inside,
                    "{cuts:?}"
                );
                let merged = bits(&assemble(&job, res, parts).unwrap());
                assert!(
                    merged == whole,
                    "{text}: cuts {cuts:?} change the node values"
                );
            }
        }
    }

    /// The batch-wise sums of a row are those of `simulate` (its φ bins and histogram, bit for
    /// bit), so the baker's tables are the simulation's.
    #[test]
    fn row_sums_are_simulate_s() {
        for text in [MC_LOBE, MC_DENSE] {
            let job = job(text);
            let res = fixed_res(&job).unwrap();
            let cfg = mc_source::row_config(&job, &vec![1; job.axes.len()], 0.4, res);
            let sim = Simulation::new(&cfg).unwrap();
            let r = simulate(&cfg, &|_| {}).unwrap();
            let nf = cfg.paths as f64;
            match run_reduced(&sim, BATCHES, job.representation) {
                McSums::Lobe { phi_w, phi_m } => assert_eq!(
                    format!(
                        "{:?}",
                        crate::mc::phi_bins(&phi_w, &phi_m, cfg.bins_phi, nf)
                    ),
                    format!("{:?}", r.phi)
                ),
                McSums::Dense { hist } => assert_eq!(
                    format!(
                        "{:?}",
                        crate::mc::hist_values(&hist, cfg.bins_theta_o, cfg.bins_phi, nf)
                    ),
                    format!("{:?}", r.hist)
                ),
            }
        }
    }

    #[test]
    fn part_keys_follow_the_cuts() {
        let b = |batch| UnitKind::Batch {
            combo: 0,
            theta_i: 2,
            batch,
        };
        let all: Vec<UnitKind> = (0..BATCHES).map(b).collect();
        assert_eq!(
            part_keys(&all),
            vec![PartKey::Row {
                combo: 0,
                theta_i: 2
            }]
        );
        assert_eq!(
            part_keys(&all[..10]),
            vec![PartKey::Sums {
                combo: 0,
                theta_i: 2,
                start: 0,
                end: 10
            }]
        );
        let tail = part_keys(&all[61..]);
        assert_eq!(tail.len(), 3);
        assert_eq!(
            tail[0],
            PartKey::Sums {
                combo: 0,
                theta_i: 2,
                start: 61,
                end: 62
            }
        );
    }
}
