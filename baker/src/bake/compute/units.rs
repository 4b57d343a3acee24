//! Work units: a bake cut into independent pieces, each with an estimated cost, and their
//! deterministic assignment to the shards of a sharded bake (docs/distributed.md).
//!
//! The units of a manifest are listed in one canonical order: material (manifest order), then
//! parameter node (first axis slowest), then θi node, then (Monte Carlo) path batch:
//!
//! * an analytic material at a fixed resolution has one unit per (parameter node, θi node):
//!   every φ (and θo) node of that row;
//! * a Monte Carlo material at a fixed resolution has one unit per (parameter node, θi node,
//!   path batch), the [`BATCHES`] batches of the simulation ([`crate::mc::Simulation`]);
//! * a material whose resolution is chosen by `tolerance` is one unit: its ladder is
//!   sequential (each rung is tried only when the coarser one missed the tolerance).
//!
//! A material identical to an earlier one (the bake's duplicate detection) has no units.
//!
//! Shard I of N gets the contiguous run of units whose cost midpoints fall in
//! [I·C/N, (I+1)·C/N), C the total cost: a function of the manifest and N only, computed in
//! integers, so every machine agrees. Contiguity means a shard splits at most two
//! (θi node) rows into path batches, which keeps shard files small ([`super::parts`]).

use core::ops::Range;

use super::verify::HELD_OUT_POINTS;
use crate::bake::manifest::{Representation, Source};
use crate::bake::plan::{Job, ResolutionChoice};
use crate::bake::types::{Res, TOLERANCE_LADDER};
use crate::mc::BATCHES;
use crate::model::registry::ModelKind;

/// One unit of a material.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum UnitKind {
    /// Row (parameter node `combo`, θi node `theta_i`) of an analytic material.
    Node { combo: usize, theta_i: usize },
    /// Path batch `batch` of row (`combo`, `theta_i`) of a Monte Carlo material.
    Batch {
        combo: usize,
        theta_i: usize,
        batch: usize,
    },
    /// A whole material with a tolerance ladder.
    Ladder,
}

/// One unit of a manifest.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Unit {
    /// Index of the material in the manifest.
    pub job: usize,
    pub kind: UnitKind,
    /// Estimated cost, nanoseconds of one thread of the reference machine (see [`cost`]).
    pub cost: u64,
}

/// Estimated nanoseconds of one lobe-form node (θo-marginal moments by adaptive quadrature,
/// or deon14's closed-form lobe parameters), one thread. Measured by
/// `cargo run --release -p fiberlut-bake --example unit_costs` (docs/distributed.md).
pub const fn lobe_node_ns(kind: ModelKind) -> u64 {
    match kind {
        ModelKind::Marschner03 => 7_400_000,
        ModelKind::Deon11 => 137_000_000,
        ModelKind::Chiang16 => 80_000_000,
        ModelKind::Deon14 => 91_000,
    }
}

/// Estimated nanoseconds of one dense node (one `eval`), one thread (same measurement).
pub const fn dense_node_ns(kind: ModelKind) -> u64 {
    match kind {
        ModelKind::Marschner03 => 1_700,
        ModelKind::Deon11 => 162_000,
        ModelKind::Chiang16 => 124_000,
        ModelKind::Deon14 => 78_000,
    }
}

/// Estimated nanoseconds of one Monte Carlo path, one thread (same measurement).
pub const MC_PATH_NS: u64 = 920;

/// The fixed resolution of a material (dense θo defaults to 64), or `None` with a tolerance.
pub fn fixed_res(job: &Job) -> Option<Res> {
    match job.resolution {
        ResolutionChoice::Fixed {
            theta_i,
            phi,
            theta_o,
        } => Some(Res {
            theta_i,
            phi,
            theta_o: theta_o.unwrap_or(64),
        }),
        ResolutionChoice::Tolerance(_) => None,
    }
}

/// The resolution of ladder rung `(theta_i, phi)` (dense θo = 2 θi).
pub fn ladder_res((theta_i, phi): (usize, usize)) -> Res {
    Res {
        theta_i,
        phi,
        theta_o: 2 * theta_i,
    }
}

/// The units of one material at resolution `res`, in canonical order (no ladder).
pub fn node_units(job: &Job, res: Res) -> Vec<UnitKind> {
    let combos = job.param_combos().len();
    let mut v = Vec::new();
    for combo in 0..combos {
        for theta_i in 0..res.theta_i {
            match job.source {
                Source::Analytic(_) => v.push(UnitKind::Node { combo, theta_i }),
                Source::Mc => v.extend((0..BATCHES).map(|batch| UnitKind::Batch {
                    combo,
                    theta_i,
                    batch,
                })),
            }
        }
    }
    v
}

/// The units of one material, in canonical order.
pub fn job_units(job: &Job) -> Vec<UnitKind> {
    match fixed_res(job) {
        Some(res) => node_units(job, res),
        None => vec![UnitKind::Ladder],
    }
}

/// Estimated cost of the row units of `job` at `res`: an analytic row costs its node count
/// times the model's per-node constant, a Monte Carlo batch its paths times [`MC_PATH_NS`].
fn row_cost(job: &Job, res: Res, kind: UnitKind) -> u64 {
    match (job.source, kind) {
        (Source::Analytic(k), _) => match job.representation {
            Representation::Lobe => res.phi as u64 * lobe_node_ns(k),
            Representation::Dense => (res.theta_o * res.phi) as u64 * dense_node_ns(k),
        },
        (Source::Mc, UnitKind::Batch { batch, .. }) => {
            let bounds = crate::mc::batch_bounds(job.paths);
            (bounds[batch + 1] - bounds[batch]).saturating_mul(MC_PATH_NS)
        }
        // A Monte Carlo row as a whole (inside a ladder): all its paths.
        (Source::Mc, _) => job.paths.saturating_mul(MC_PATH_NS),
    }
}

/// Estimated cost of one unit. A ladder is charged every rung and, for an analytic source,
/// every rung's held-out error measurement (4 × [`HELD_OUT_POINTS`] evaluations of the
/// model): an upper bound, since it stops at the first rung that meets the tolerance.
pub fn cost(job: &Job, kind: UnitKind) -> u64 {
    match kind {
        UnitKind::Ladder => {
            let combos = job.param_combos().len() as u64;
            let held_out = match job.source {
                Source::Analytic(k) => 4 * HELD_OUT_POINTS as u64 * dense_node_ns(k),
                Source::Mc => 0,
            };
            TOLERANCE_LADDER
                .iter()
                .map(|&r| {
                    let res = ladder_res(r);
                    let row = UnitKind::Node {
                        combo: 0,
                        theta_i: 0,
                    };
                    (combos * res.theta_i as u64)
                        .saturating_mul(row_cost(job, res, row))
                        .saturating_add(held_out)
                })
                .fold(0u64, u64::saturating_add)
        }
        _ => row_cost(
            job,
            fixed_res(job).expect("row units have a fixed resolution"),
            kind,
        ),
    }
}

/// Every unit of a manifest, in canonical order; `computes[j]` says whether material j is
/// computed (false for a duplicate of an earlier material).
pub fn plan_units(jobs: &[Job], computes: &[bool]) -> Vec<Unit> {
    let mut v = Vec::new();
    for (j, job) in jobs.iter().enumerate() {
        if !computes[j] {
            continue;
        }
        for kind in job_units(job) {
            v.push(Unit {
                job: j,
                kind,
                // Every unit costs at least 1, so the assignment below never divides by zero.
                cost: cost(job, kind).max(1),
            });
        }
    }
    v
}

/// The units of shard `index` of `count` (0-based): a contiguous range of `units`.
///
/// Unit u with cost c_u and cumulative cost S_u before it goes to shard
/// ⌊(2 S_u + c_u) N / (2 C)⌋: the shard whose equal share of the total cost C holds the unit's
/// midpoint. This is non-decreasing in u, so each shard's units are contiguous.
pub fn shard_range(units: &[Unit], index: usize, count: usize) -> Range<usize> {
    let owner = assignment(units, count);
    let start = owner.partition_point(|&s| s < index);
    let end = owner.partition_point(|&s| s <= index);
    start..end
}

/// The shard of every unit (see [`shard_range`]).
pub fn assignment(units: &[Unit], count: usize) -> Vec<usize> {
    let total: u128 = units.iter().map(|u| u.cost as u128).sum();
    let n = count as u128;
    let mut before = 0u128;
    units
        .iter()
        .map(|u| {
            let c = u.cost as u128;
            let s = ((2 * before + c) * n / (2 * total.max(1))) as usize;
            before += c;
            // The midpoint lies strictly below C, so s < N; the clamp only guards the bound.
            s.min(count - 1)
        })
        .collect()
}

/// Sum of the costs of `units`.
pub fn total_cost(units: &[Unit]) -> u64 {
    units.iter().map(|u| u.cost).fold(0, u64::saturating_add)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn units(costs: &[u64]) -> Vec<Unit> {
        costs
            .iter()
            .map(|&cost| Unit {
                job: 0,
                kind: UnitKind::Ladder,
                cost,
            })
            .collect()
    }

    /// Shards are contiguous, cover every unit once, and each holds its equal share of the
    /// cost to within one unit on either side.
    #[test]
    fn shards_are_contiguous_and_balanced() {
        let costs: Vec<u64> = (0..500u64).map(|k| 1 + (k * 7919) % 1000).collect();
        let u = units(&costs);
        let total: u64 = costs.iter().sum();
        let max = *costs.iter().max().unwrap();
        for n in [1usize, 2, 3, 4, 7, 64, 499, 500, 600] {
            let mut next = 0;
            for i in 0..n {
                let r = shard_range(&u, i, n);
                assert_eq!(r.start, next, "n = {n}, shard {i}");
                next = r.end;
                let c = total_cost(&u[r]) as f64;
                let share = total as f64 / n as f64;
                assert!(
                    (c - share).abs() <= max as f64,
                    "n = {n}, shard {i}: {c} vs {share}"
                );
            }
            assert_eq!(next, u.len(), "n = {n}");
        }
        // More shards than units: some are empty, none is lost.
        let few = units(&[5, 5]);
        let sizes: Vec<usize> = (0..5).map(|i| shard_range(&few, i, 5).len()).collect();
        assert_eq!(sizes.iter().sum::<usize>(), 2);
    }
}
