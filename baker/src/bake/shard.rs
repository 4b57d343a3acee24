//! Sharded bakes: `fiberlut bake --shard I/N` computes a deterministic share of a manifest's
//! work units into a shard file, and `fiberlut merge` reduces the shard files of all N shards
//! to exactly the files a whole bake writes (docs/distributed.md).
//!
//! A shard depends only on the manifest, I and N: no shard reads another's output, so a failed
//! shard is rerun alone. Both paths share the whole bake's code: units are computed by
//! `compute::compute_units`, reduced by `compute::reduce_job` and written by
//! `output::writer::Writer`, exactly as [`super::bake`] does.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Serialize;

use super::compute::parts::{check_material, check_part, part_keys, Part};
use super::compute::units::{fixed_res, plan_units, shard_range, total_cost, Unit};
use super::compute::verify::HeldOut;
use super::compute::{compute_units, reduce_job};
use super::output::shard_file::{self, ReadError, ShardFile, ShardHeader};
use super::output::writer::{prepare_out_dir, BakeReport, MaterialReport, Status, Writer};
use super::plan::Prepared;
use super::table::Table;
use super::types::{BakeError, BAKER};
use crate::io::atomic::write_atomic;

/// Options of one shard's bake.
#[derive(Clone, Debug)]
pub struct ShardOptions {
    /// Shard index I, 0-based (Slurm array and Kubernetes indices start at 0).
    pub index: usize,
    /// Shard count N ≥ 1.
    pub count: usize,
    /// Where to write the shard file.
    pub file: PathBuf,
}

/// The default shard file name inside a folder: `shard-I-of-N.fls`.
pub fn shard_file_name(index: usize, count: usize) -> String {
    format!("shard-{index}-of-{count}.fls")
}

/// Hash identifying a bake: the manifest's text and the plan it resolves to (every material's
/// source, parameters, resolution, lobes, paths, seed) and the formats, hex blake3. The baker
/// version is recorded and checked separately.
pub fn manifest_hash(p: &Prepared) -> String {
    let mut h = blake3::Hasher::new();
    h.update(b"fiberlut shard manifest\0");
    h.update(&(p.text.len() as u64).to_le_bytes());
    h.update(p.text.as_bytes());
    h.update(
        serde_json::to_string(&p.jobs)
            .expect("jobs serialize")
            .as_bytes(),
    );
    h.update(format!("{:?}", p.formats).as_bytes());
    h.finalize().to_hex().to_string()
}

/// Which materials are computed (a duplicate of an earlier material is not) and their units.
fn units_of(p: &Prepared) -> (Vec<Option<usize>>, Vec<Unit>) {
    let dups = p.duplicates();
    let computes: Vec<bool> = dups.iter().map(|d| d.is_none()).collect();
    let units = plan_units(&p.jobs, &computes);
    (dups, units)
}

/// Summary of one shard's bake.
#[derive(Clone, Debug, Serialize)]
pub struct ShardReport {
    pub file: PathBuf,
    pub manifest: String,
    pub manifest_hash: String,
    pub baker: String,
    pub index: usize,
    pub count: usize,
    /// This shard's units `[start, end)` and the bake's unit count.
    pub units: [usize; 2],
    pub units_total: usize,
    /// Estimated cost of this shard's units and of the whole bake, seconds of one thread of
    /// the reference machine (`bake::compute::units`).
    pub estimated_seconds: f64,
    pub estimated_seconds_total: f64,
    pub materials: Vec<ShardMaterial>,
    pub seconds: f64,
}

/// One material's share of a shard.
#[derive(Clone, Debug, Serialize)]
pub struct ShardMaterial {
    pub name: String,
    pub units: usize,
    pub parts: usize,
    pub seconds: f64,
}

/// Bake shard `opts.index` of `opts.count` of the manifest at `manifest_path`.
pub fn bake_shard(manifest_path: &Path, opts: &ShardOptions) -> Result<ShardReport, BakeError> {
    let t0 = Instant::now();
    if opts.count == 0 || opts.index >= opts.count {
        return Err(BakeError::Shard(format!(
            "shard {}/{}: the index must lie in [0, N) and N must be at least 1",
            opts.index, opts.count
        )));
    }
    let prepared = Prepared::read(manifest_path)?;
    let hash = manifest_hash(&prepared);
    let (_, units) = units_of(&prepared);
    let range = shard_range(&units, opts.index, opts.count);
    let mine = &units[range.clone()];
    // Check the destination before any work.
    if let Some(dir) = opts.file.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|source| BakeError::OutDir {
            path: dir.display().to_string(),
            source,
        })?;
    }
    let mut records = Vec::new();
    let mut materials = Vec::new();
    for run in mine.chunk_by(|a, b| a.job == b.job) {
        let job = run[0].job;
        let kinds: Vec<_> = run.iter().map(|u| u.kind).collect();
        let tm = Instant::now();
        let parts = compute_units(&prepared.jobs[job], &kinds)?;
        materials.push(ShardMaterial {
            name: prepared.jobs[job].name.clone(),
            units: kinds.len(),
            parts: parts.len(),
            seconds: tm.elapsed().as_secs_f64(),
        });
        records.extend(parts.into_iter().map(|p| (job, p)));
    }
    let file = ShardFile {
        header: ShardHeader {
            baker: BAKER.into(),
            manifest_hash: hash.clone(),
            manifest_path: prepared.shown.clone(),
            manifest_text: prepared.text.clone(),
            index: opts.index as u32,
            count: opts.count as u32,
            units_total: units.len() as u64,
            unit_start: range.start as u64,
            unit_end: range.end as u64,
        },
        records,
    };
    write_atomic(&opts.file, &shard_file::encode(&file)).map_err(|source| BakeError::Write {
        path: opts.file.display().to_string(),
        source,
    })?;
    Ok(ShardReport {
        file: opts.file.clone(),
        manifest: prepared.shown,
        manifest_hash: hash,
        baker: BAKER.into(),
        index: opts.index,
        count: opts.count,
        units: [range.start, range.end],
        units_total: units.len(),
        estimated_seconds: total_cost(mine) as f64 * 1e-9,
        estimated_seconds_total: total_cost(&units) as f64 * 1e-9,
        materials,
        seconds: t0.elapsed().as_secs_f64(),
    })
}

/// Why shards could not be merged. Every message names the file(s) at fault.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    #[error("no shard files given")]
    NoShards,
    #[error(transparent)]
    Read(#[from] ReadError),
    #[error("shard {path} was baked by {found}; this is {BAKER}: rebake it with this baker (or merge with the one that baked it)")]
    Baker { path: String, found: String },
    #[error("shard {path} belongs to another bake than {first}: manifest hash {found} differs from {expected} (a different manifest, or the manifest changed between shards)")]
    Manifest {
        path: String,
        first: String,
        found: String,
        expected: String,
    },
    #[error("shard {path} is one of {found} shards, but {first} is one of {expected}")]
    Count {
        path: String,
        first: String,
        found: u32,
        expected: u32,
    },
    #[error("shard index {index} of {count} is given twice: {first} and {second}")]
    Duplicate {
        index: u32,
        count: u32,
        first: String,
        second: String,
    },
    #[error("missing shard{s} {list} of {count} (0-based): bake {it} with --shard I/{count} and merge again", s = if .missing.len() == 1 { "" } else { "s" }, list = join(.missing), it = if .missing.len() == 1 { "it" } else { "them" })]
    Missing { missing: Vec<u32>, count: u32 },
    #[error("shard {path}: its manifest hash does not match the manifest it carries (corrupt, or written by another baker)")]
    Hash { path: String },
    #[error("shard {path}: {message}")]
    Contents { path: String, message: String },
    #[error(transparent)]
    Bake(#[from] BakeError),
}

fn join(v: &[u32]) -> String {
    v.iter().map(u32::to_string).collect::<Vec<_>>().join(", ")
}

/// Summary of a merge: the bake's summary plus the shards merged.
#[derive(Clone, Debug, Serialize)]
pub struct MergeReport {
    pub out_dir: PathBuf,
    pub manifest: String,
    pub manifest_hash: String,
    pub shards: Vec<PathBuf>,
    pub materials: Vec<MaterialReport>,
    pub seconds: f64,
}

/// Merge the shard files `paths` (all N shards of one bake, any order) into `out_dir`: the
/// files, byte for byte, that `fiberlut bake` of the same manifest writes into an empty
/// folder, the cache `.fiberlut-cache.json` included.
pub fn merge(paths: &[PathBuf], out_dir: &Path) -> Result<MergeReport, MergeError> {
    let t0 = Instant::now();
    if paths.is_empty() {
        return Err(MergeError::NoShards);
    }
    let shown = |p: &PathBuf| p.display().to_string();
    let mut shards: Vec<(PathBuf, ShardFile)> = Vec::with_capacity(paths.len());
    for p in paths {
        let s = shard_file::read(p)?;
        if s.header.baker != BAKER {
            return Err(MergeError::Baker {
                path: shown(p),
                found: s.header.baker,
            });
        }
        shards.push((p.clone(), s));
    }
    let (first_path, first) = (&shards[0].0, &shards[0].1.header);
    for (p, s) in &shards[1..] {
        if s.header.manifest_hash != first.manifest_hash {
            return Err(MergeError::Manifest {
                path: shown(p),
                first: shown(first_path),
                found: s.header.manifest_hash.clone(),
                expected: first.manifest_hash.clone(),
            });
        }
        if s.header.count != first.count {
            return Err(MergeError::Count {
                path: shown(p),
                first: shown(first_path),
                found: s.header.count,
                expected: first.count,
            });
        }
    }
    let count = first.count;
    let mut by_index: BTreeMap<u32, usize> = BTreeMap::new();
    for (k, (p, s)) in shards.iter().enumerate() {
        if let Some(&j) = by_index.get(&s.header.index) {
            return Err(MergeError::Duplicate {
                index: s.header.index,
                count,
                first: shown(&shards[j].0),
                second: shown(p),
            });
        }
        by_index.insert(s.header.index, k);
    }
    let missing: Vec<u32> = (0..count).filter(|i| !by_index.contains_key(i)).collect();
    if !missing.is_empty() {
        return Err(MergeError::Missing { missing, count });
    }
    // Re-plan from the manifest the shards carry, and check that it is the one they hash.
    let prepared = Prepared::from_text(first.manifest_text.clone(), first.manifest_path.clone())?;
    let hash = manifest_hash(&prepared);
    if hash != first.manifest_hash {
        return Err(MergeError::Hash {
            path: shown(first_path),
        });
    }
    let (spaths, mut files): (Vec<PathBuf>, Vec<Option<ShardFile>>) =
        shards.into_iter().map(|(p, s)| (p, Some(s))).unzip();
    let (dups, units) = units_of(&prepared);
    // Every shard must hold exactly the parts of its units; gather them per material.
    let mut parts: Vec<Vec<Part>> = vec![Vec::new(); prepared.jobs.len()];
    let order: Vec<usize> = by_index.values().copied().collect();
    for &k in &order {
        let path = shown(&spaths[k]);
        let s = files[k].take().expect("each shard once");
        let h = &s.header;
        let range = shard_range(&units, h.index as usize, count as usize);
        if h.units_total != units.len() as u64
            || (h.unit_start, h.unit_end) != (range.start as u64, range.end as u64)
        {
            return Err(MergeError::Contents {
                path,
                message: format!(
                    "holds units {}..{} of {}, but shard {} of {count} is units {}..{} of {}",
                    h.unit_start,
                    h.unit_end,
                    h.units_total,
                    h.index,
                    range.start,
                    range.end,
                    units.len()
                ),
            });
        }
        let mine = &units[range];
        let mut expected = Vec::new();
        for run in mine.chunk_by(|a, b| a.job == b.job) {
            let kinds: Vec<_> = run.iter().map(|u| u.kind).collect();
            expected.extend(part_keys(&kinds).into_iter().map(|key| (run[0].job, key)));
        }
        let found: Vec<_> = s.records.iter().map(|(job, p)| (*job, p.key())).collect();
        if found != expected {
            return Err(MergeError::Contents {
                path,
                message: format!(
                    "its {} records do not match the {} parts of its units",
                    found.len(),
                    expected.len()
                ),
            });
        }
        for (job, p) in s.records {
            let j = &prepared.jobs[job];
            let checked = match (fixed_res(j), &p) {
                (Some(res), _) => check_part(j, res, &p),
                (None, Part::Material { res, values }) => check_material(j, *res, values),
                (None, _) => unreachable!("the keys matched above"),
            };
            checked.map_err(|e| MergeError::Contents {
                path: path.clone(),
                message: e.to_string(),
            })?;
            parts[job].push(p);
        }
    }
    prepare_out_dir(out_dir)?;
    let mut writer = Writer::new(out_dir.to_path_buf(), &prepared.formats);
    let mut tables: Vec<Option<(Table, HeldOut)>> = vec![None; prepared.jobs.len()];
    for (j, job) in prepared.jobs.iter().enumerate() {
        let tm = Instant::now();
        let (table, err, status) = match dups[j] {
            Some(first) => {
                let (t, e) = tables[first].as_ref().expect("an earlier material");
                let mut t = t.clone();
                t.spec.name = job.name.clone();
                (
                    t,
                    e.clone(),
                    Status::Duplicate {
                        of: prepared.jobs[first].name.clone(),
                    },
                )
            }
            None => {
                let (t, e) = reduce_job(job, std::mem::take(&mut parts[j]))?;
                tables[j] = Some((t.clone(), e.clone()));
                (t, e, Status::Baked)
            }
        };
        writer.write(job, &table, &err, status, tm)?;
    }
    let BakeReport { out_dir, materials } = writer.finish(&prepared.jobs)?;
    Ok(MergeReport {
        out_dir,
        manifest: prepared.shown,
        manifest_hash: hash,
        shards: order.iter().map(|&k| spaths[k].clone()).collect(),
        materials,
        seconds: t0.elapsed().as_secs_f64(),
    })
}
