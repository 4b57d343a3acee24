//! The compute stage: a job cut into work units ([`units`]), each unit's partial result
//! computed from the material's source (analytic models through [`moments`], the Monte Carlo
//! through [`mc_source`]), the partial results reduced in a fixed order to the material's node
//! values ([`parts`]), and the table measured against its source ([`verify`]).
//!
//! Every node value is computed independently of every other and results are collected in
//! node order (rayon's order-preserving `collect`), so the tables are bit-identical for any
//! thread count and however the units were split across shards.

pub mod mc_source;
pub mod moments;
pub mod parts;
pub mod units;
pub mod verify;

use super::plan::{Job, ResolutionChoice};
use super::table::{build_flut, table_spec, Table};
use super::types::{BakeError, NodeValues, Res, TableError, TOLERANCE_LADDER};
use parts::{parts_error, Part};
use units::{fixed_res, ladder_res, UnitKind};
use verify::{pooled_error, HeldOut, HELD_OUT_POINTS};

/// Compute a material's table at resolution `res`: every row unit computed and reduced
/// ([`parts`]), then the lobe selection applied.
pub fn compute(job: &Job, res: Res) -> Result<Table, TableError> {
    let values = parts::compute_all(job, res)?;
    Ok(Table::with_lobes(
        table_spec(job, res),
        values,
        &job.lobes,
        res,
    ))
}

/// Compute the parts of consecutive units of `job` ([`units`], canonical order): the one
/// place where a bake computes anything.
pub fn compute_units(job: &Job, kinds: &[UnitKind]) -> Result<Vec<Part>, BakeError> {
    match fixed_res(job) {
        Some(res) => Ok(parts::compute(job, res, kinds)?),
        None => {
            if kinds != [UnitKind::Ladder] {
                return Err(parts_error(job, "a material with a tolerance is one unit").into());
            }
            let (res, values) = ladder(job)?;
            Ok(vec![Part::Material { res, values }])
        }
    }
}

/// Reduce every part of `job` (all its units, canonical order) to its table and measure the
/// table's error against its source.
pub fn reduce_job(job: &Job, parts: Vec<Part>) -> Result<(Table, HeldOut), BakeError> {
    let (res, values) = match fixed_res(job) {
        Some(res) => (res, parts::assemble(job, res, parts)?),
        None => {
            let mut it = parts.into_iter();
            match (it.next(), it.next()) {
                (Some(Part::Material { res, values }), None) => {
                    parts::check_material(job, res, &values)?;
                    (res, values)
                }
                _ => {
                    let message = "expected one whole-material part at a ladder resolution";
                    return Err(parts_error(job, message).into());
                }
            }
        }
    };
    measured(job, res, values)
}

/// The tolerance ladder: the coarsest rung whose claimed error is within the tolerance (the
/// finest rung when none is, or when the source has no pointwise error), with its node values
/// before the lobe selection.
fn ladder(job: &Job) -> Result<(Res, NodeValues), BakeError> {
    let ResolutionChoice::Tolerance(tol) = job.resolution else {
        unreachable!("ladder() is called for tolerance materials only")
    };
    let mut last = None;
    for rung in TOLERANCE_LADDER {
        let res = ladder_res(rung);
        let values = parts::compute_all(job, res)?;
        let (_, e) = measured(job, res, values.clone())?;
        last = Some((res, values));
        if e.relative_l2.is_some_and(|x| x <= tol) {
            break;
        }
    }
    Ok(last.expect("the ladder is not empty"))
}

/// The table of `values` with the lobe selection applied, and the error the summary claims
/// for it.
fn measured(job: &Job, res: Res, values: NodeValues) -> Result<(Table, HeldOut), BakeError> {
    let t = Table::with_lobes(table_spec(job, res), values, &job.lobes, res);
    let e = pooled_error(job, build_flut(&t, "")?.as_bytes(), HELD_OUT_POINTS);
    Ok((t, e))
}
