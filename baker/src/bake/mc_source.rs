//! Tables from the Monte Carlo ground truth (filled in with the simulator).
use super::plan::Job;
use super::tables::{Res, Table, TableError};

/// Compute a Monte Carlo material's node values.
pub fn compute(job: &Job, _res: Res) -> Result<Table, TableError> {
    Err(TableError::Source {
        material: job.name.clone(),
        message: "the Monte Carlo source is not wired in yet".into(),
    })
}
