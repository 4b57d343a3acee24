//! A whole bake in one process: every material of a resolved manifest computed, reduced and
//! written, baking only what changed.

use std::path::Path;
use std::time::Instant;

use super::compute::units::job_units;
use super::compute::verify::HeldOut;
use super::compute::{compute_units, reduce_job};
use super::output::writer::{prepare_out_dir, BakeReport, Status, Writer};
use super::plan::Prepared;
use super::progress::Progress;
use super::table::Table;
use super::types::BakeError;

/// Bake every material of `prepared` into `out_dir`: per material, compute all its units,
/// reduce them to its table and write its outputs (materials unchanged since the last bake
/// are skipped, and a material identical to one baked earlier in the run reuses its table).
/// `progress` shows a progress bar (only drawn when stderr is a terminal).
pub fn bake(prepared: &Prepared, out_dir: &Path, progress: bool) -> Result<BakeReport, BakeError> {
    prepare_out_dir(out_dir)?;
    let jobs = &prepared.jobs;
    let mut writer = Writer::new(out_dir.to_path_buf(), &prepared.formats);
    let progress = Progress::new(progress, jobs.len());
    let mut baked: Vec<(String, String, Table, HeldOut)> = Vec::new(); // (content hash, name, table, error)
    for job in jobs {
        progress.start(&job.name);
        let t0 = Instant::now();
        if writer.cached(job, t0) {
            progress.finish_one();
            continue;
        }
        let ch = job.content_hash();
        let (table, err, status) = if let Some((_, first, t, e)) = baked.iter().find(|b| b.0 == ch)
        {
            let mut t = t.clone();
            t.spec.name = job.name.clone();
            (t, e.clone(), Status::Duplicate { of: first.clone() })
        } else {
            let parts = compute_units(job, &job_units(job))?;
            let (t, e) = reduce_job(job, parts)?;
            baked.push((ch, job.name.clone(), t.clone(), e.clone()));
            (t, e, Status::Baked)
        };
        writer.write(job, &table, &err, status, t0)?;
        progress.finish_one();
    }
    progress.done();
    writer.finish(jobs)
}
