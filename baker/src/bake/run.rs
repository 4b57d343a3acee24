//! `fiberlut bake`: from a scene manifest to `.flut`, EXR (and optionally bincode) files,
//! baking only what changed.

use std::path::{Path, PathBuf};
use std::time::Instant;

use fiberlut::builder::LutBuilder;
use fiberlut::format::Provenance;
use fiberlut::AlignedBytes;
use serde::Serialize;

use super::cache::{hash_hex, Cache, Entry, OutputRecord};
use super::manifest::{Format, Manifest, ManifestError, Source};
use super::parts::{self, Part};
use super::plan::{plan, Job, ResolutionChoice};
use super::tables::{table_spec, NodeValues, Res, Table, TableError};
use super::units::{fixed_res, job_units, ladder_res, UnitKind};
use super::verify::{held_out_error, HeldOut};
use crate::io::atomic::{remove_stale_temps, write_atomic};

/// The baker's name and version, recorded in every file's provenance.
pub const BAKER: &str = concat!("fiberlut-bake ", env!("CARGO_PKG_VERSION"));

/// Resolutions tried, coarse to fine, when a material gives a `tolerance`.
pub const TOLERANCE_LADDER: [(usize, usize); 6] =
    [(8, 9), (12, 17), (16, 25), (24, 33), (32, 49), (48, 65)];

/// Options of one bake.
#[derive(Clone, Debug, Default)]
pub struct BakeOptions {
    /// Output folder overriding the manifest's `[output] dir`.
    pub out: Option<PathBuf>,
    /// Show a progress bar (only drawn when stderr is a terminal).
    pub progress: bool,
}

/// What happened to one material.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Computed and written.
    Baked,
    /// Unchanged since the last bake: nothing done.
    Cached,
    /// Identical to an earlier material of the manifest: its tables were reused.
    Duplicate { of: String },
}

/// One row of the end-of-run summary.
#[derive(Clone, Debug, Serialize)]
pub struct MaterialReport {
    pub name: String,
    pub model: String,
    pub representation: String,
    /// e.g. `32x33` (θi × φ) or `32x64x33` (θi × θo × φ), times parameter nodes.
    pub resolution: String,
    pub bytes: usize,
    /// Estimated relative L2 error of the table against its source (S-weighted), where measured.
    pub max_error: Option<f64>,
    pub seconds: f64,
    pub status: Status,
    /// What was skipped or collapsed (dropped lobes, symmetric halves, …).
    pub skipped: Vec<String>,
    pub files: Vec<String>,
}

/// Result of a bake.
#[derive(Clone, Debug, Serialize)]
pub struct BakeReport {
    pub out_dir: PathBuf,
    pub materials: Vec<MaterialReport>,
}

/// Why a bake failed.
#[derive(Debug, thiserror::Error)]
pub enum BakeError {
    #[error(transparent)]
    Manifest(#[from] ManifestError),
    #[error("cannot read manifest {path}: {source}")]
    ReadManifest {
        path: String,
        source: std::io::Error,
    },
    #[error("output folder {path}: {source}")]
    OutDir {
        path: String,
        source: std::io::Error,
    },
    #[error("cannot write {path}: {source}")]
    Write {
        path: String,
        source: std::io::Error,
    },
    #[error(transparent)]
    Table(#[from] TableError),
    #[error("material '{material}': {message}")]
    Build { material: String, message: String },
    #[error("format {0:?} needs the baker built with the `bincode` feature")]
    FormatUnavailable(Format),
    /// A sharded bake's own errors (bad shard index, …).
    #[error("{0}")]
    Shard(String),
}

/// The hash of everything a material's output depends on: the baker version, the resolved
/// job (source, parameters at every axis, resolution, lobes, paths, seed) and the formats.
pub(crate) fn input_hash(job: &Job, formats: &[Format]) -> String {
    let mut h = blake3::Hasher::new();
    h.update(BAKER.as_bytes());
    h.update(&fiberlut::format::FORMAT_VERSION.to_le_bytes());
    h.update(
        serde_json::to_string(job)
            .expect("a job serializes")
            .as_bytes(),
    );
    h.update(format!("{formats:?}").as_bytes());
    h.finalize().to_hex().to_string()
}

/// The same hash without the material's name, to find identical materials.
pub(crate) fn content_hash(job: &Job) -> String {
    let mut j = job.clone();
    j.name.clear();
    input_hash(&j, &[])
}

/// A manifest read and resolved: what every bake (whole, shard or merge) starts from.
#[derive(Clone, Debug)]
pub struct Prepared {
    /// The manifest's text, as read.
    pub text: String,
    /// The manifest's path as shown in messages.
    pub shown: String,
    /// The `[output] dir` of the manifest.
    pub output_dir: PathBuf,
    pub jobs: Vec<Job>,
    /// Requested formats, sorted and deduplicated.
    pub formats: Vec<Format>,
}

impl Prepared {
    /// Read and resolve the manifest at `path`.
    pub fn read(path: &Path) -> Result<Prepared, BakeError> {
        let text = std::fs::read_to_string(path).map_err(|source| BakeError::ReadManifest {
            path: path.display().to_string(),
            source,
        })?;
        Prepared::from_text(text, path.display().to_string())
    }

    /// Resolve a manifest's text (`shown` names it in errors).
    pub fn from_text(text: String, shown: String) -> Result<Prepared, BakeError> {
        let manifest = Manifest::parse(&text, &shown)?;
        let jobs = plan(&manifest, &text, &shown)?;
        let formats = dedup_formats(&manifest.output.formats);
        for f in &formats {
            if *f == Format::Bincode && !cfg!(feature = "bincode") {
                return Err(BakeError::FormatUnavailable(*f));
            }
        }
        Ok(Prepared {
            output_dir: manifest.output.dir.clone(),
            text,
            shown,
            jobs,
            formats,
        })
    }

    /// For each material, the earlier material it is identical to (same content hash), if any.
    pub fn duplicates(&self) -> Vec<Option<usize>> {
        let hashes: Vec<String> = self.jobs.iter().map(content_hash).collect();
        (0..hashes.len())
            .map(|j| hashes[..j].iter().position(|h| *h == hashes[j]))
            .collect()
    }
}

/// Create `out_dir`, check that it can be written and remove stale temporary files.
pub(crate) fn prepare_out_dir(out_dir: &Path) -> Result<(), BakeError> {
    let out_err = |source| BakeError::OutDir {
        path: out_dir.display().to_string(),
        source,
    };
    std::fs::create_dir_all(out_dir).map_err(out_err)?;
    // Fail early, before any work, if the folder cannot be written.
    let probe = out_dir.join(format!(".fiberlut-write-probe-{}", std::process::id()));
    std::fs::write(&probe, b"").map_err(out_err)?;
    std::fs::remove_file(&probe).map_err(out_err)?;
    remove_stale_temps(out_dir).map_err(out_err)?;
    Ok(())
}

/// Compute the parts of consecutive units of `job` (`bake::units`, canonical order): the one
/// place where a bake computes anything.
pub fn compute_units(job: &Job, kinds: &[UnitKind]) -> Result<Vec<Part>, BakeError> {
    match fixed_res(job) {
        Some(res) => Ok(parts::compute(job, res, kinds)?),
        None => {
            if kinds != [UnitKind::Ladder] {
                return Err(TableError::Parts {
                    material: job.name.clone(),
                    message: "a material with a tolerance is one unit".into(),
                }
                .into());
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
                    return Err(TableError::Parts {
                        material: job.name.clone(),
                        message: "expected one whole-material part at a ladder resolution".into(),
                    }
                    .into())
                }
            }
        }
    };
    let t = Table::with_lobes(table_spec(job, res), values, &job.lobes, res);
    let e = claimed_error(job, build_flut(&t, "")?.as_bytes());
    Ok((t, e))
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
        let t = Table::with_lobes(table_spec(job, res), values.clone(), &job.lobes, res);
        let e = claimed_error(job, build_flut(&t, "")?.as_bytes());
        last = Some((res, values));
        if e.relative_l2.is_some_and(|x| x <= tol) {
            break;
        }
    }
    Ok(last.expect("the ladder is not empty"))
}

/// Writes materials' outputs and keeps the cache and the summary (shared by `bake` and
/// `merge`, so both write the same files).
pub(crate) struct Writer<'a> {
    pub out_dir: PathBuf,
    formats: &'a [Format],
    cache: Cache,
    pub reports: Vec<MaterialReport>,
}

impl<'a> Writer<'a> {
    pub fn new(out_dir: PathBuf, formats: &'a [Format]) -> Writer<'a> {
        let cache = Cache::load(&out_dir);
        Writer {
            out_dir,
            formats,
            cache,
            reports: Vec::new(),
        }
    }

    /// Whether `job`'s outputs are up to date; if so, report it as cached.
    fn cached(&mut self, job: &Job, t0: Instant) -> bool {
        let ih = input_hash(job, self.formats);
        if !self.cache.is_fresh(&self.out_dir, &job.name, &ih) {
            return false;
        }
        let files = self.cache.materials[&job.name]
            .outputs
            .iter()
            .map(|o| o.file.clone())
            .collect::<Vec<_>>();
        let bytes = files
            .iter()
            .filter(|f| f.ends_with(".flut"))
            .filter_map(|f| std::fs::metadata(self.out_dir.join(f)).ok())
            .map(|m| m.len() as usize)
            .sum();
        self.reports.push(MaterialReport {
            name: job.name.clone(),
            model: model_name(job),
            representation: job.representation.name().into(),
            resolution: "-".into(),
            bytes,
            max_error: None,
            seconds: t0.elapsed().as_secs_f64(),
            status: Status::Cached,
            skipped: vec!["unchanged since the last bake".into()],
            files,
        });
        true
    }

    /// Write `job`'s outputs from its table, record them in the cache and report them.
    pub fn write(
        &mut self,
        job: &Job,
        table: &Table,
        err: &HeldOut,
        status: Status,
        t0: Instant,
    ) -> Result<(), BakeError> {
        let out_dir = &self.out_dir;
        let ih = input_hash(job, self.formats);
        let (files, bytes) = write_outputs(out_dir, job, table, self.formats, &ih)?;
        let records = files
            .iter()
            .map(|f| {
                std::fs::read(out_dir.join(f)).map(|b| OutputRecord {
                    file: f.clone(),
                    blake3: hash_hex(&b),
                })
            })
            .collect::<Result<Vec<_>, _>>()
            .map_err(|source| BakeError::Write {
                path: out_dir.display().to_string(),
                source,
            })?;
        self.cache.record(
            &job.name,
            Entry {
                input_hash: ih,
                outputs: records,
            },
        );
        self.cache
            .save(out_dir)
            .map_err(|source| BakeError::Write {
                path: out_dir.join(super::cache::CACHE_FILE).display().to_string(),
                source,
            })?;
        self.reports.push(MaterialReport {
            name: job.name.clone(),
            model: model_name(job),
            representation: job.representation.name().into(),
            resolution: resolution_text(table),
            bytes,
            max_error: err.relative_l2,
            seconds: t0.elapsed().as_secs_f64(),
            status,
            skipped: skipped_text(job, table),
            files,
        });
        Ok(())
    }

    /// Forget materials no longer in the manifest and save the cache.
    pub fn finish(mut self, jobs: &[Job]) -> Result<BakeReport, BakeError> {
        let names: Vec<&str> = jobs.iter().map(|j| j.name.as_str()).collect();
        self.cache.retain(&names);
        self.cache
            .save(&self.out_dir)
            .map_err(|source| BakeError::Write {
                path: self.out_dir.display().to_string(),
                source,
            })?;
        Ok(BakeReport {
            out_dir: self.out_dir,
            materials: self.reports,
        })
    }
}

/// Bake a manifest file: per material, compute all its units, reduce them to its table and
/// write its outputs (materials unchanged since the last bake are skipped, and a material
/// identical to one baked earlier in the run reuses its table).
pub fn bake(manifest_path: &Path, opts: &BakeOptions) -> Result<BakeReport, BakeError> {
    let prepared = Prepared::read(manifest_path)?;
    let base = manifest_path.parent().unwrap_or(Path::new("."));
    let out_dir = opts
        .out
        .clone()
        .unwrap_or_else(|| base.join(&prepared.output_dir));
    prepare_out_dir(&out_dir)?;
    let jobs = &prepared.jobs;
    let mut writer = Writer::new(out_dir, &prepared.formats);
    let progress = super::progress::Progress::new(opts.progress, jobs.len());
    let mut baked: Vec<(String, String, Table, HeldOut)> = Vec::new(); // (content hash, name, table, error)
    for job in jobs {
        progress.start(&job.name);
        let t0 = Instant::now();
        if writer.cached(job, t0) {
            progress.finish_one();
            continue;
        }
        let ch = content_hash(job);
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

fn model_name(job: &Job) -> String {
    match job.source {
        Source::Analytic(k) => k.name().to_string(),
        Source::Mc => "mc".into(),
    }
}

fn dedup_formats(f: &[Format]) -> Vec<Format> {
    let mut v = f.to_vec();
    v.sort();
    v.dedup();
    v
}

fn resolution_text(t: &Table) -> String {
    let s = &t.spec;
    let mut r = match t.values {
        super::tables::NodeValues::Lobe(_) => format!("{}x{}", s.theta_i.nodes, s.phi_nodes),
        super::tables::NodeValues::Dense(_) => {
            format!("{}x{}x{}", s.theta_i.nodes, s.theta_o_nodes, s.phi_nodes)
        }
    };
    for a in &s.param_axes {
        r.push_str(&format!("x{}{}", a.nodes, a.name));
    }
    r
}

fn skipped_text(job: &Job, t: &Table) -> Vec<String> {
    let mut v = vec!["phi < 0 (mirror symmetry)".to_string()];
    if t.spec.theta_i_mirror {
        v.push("theta_i < 0 (axis reversal, alpha = 0)".into());
    }
    if job.axes.is_empty() {
        v.push("no parameter axes".into());
    }
    if t.is_grey() {
        v.push("grey: one colour channel instead of three".into());
    }
    if !t.dropped.is_empty() {
        let names: Vec<&str> = t.dropped.iter().map(|l| l.name()).collect();
        v.push(format!(
            "lobes {} dropped{}",
            names.join(", "),
            if t.folded {
                " (energy folded into res)"
            } else {
                " (energy not kept: res not listed)"
            }
        ));
    }
    v
}

/// The error the summary claims: four independent held-out runs of 4096 points, pooled.
fn claimed_error(job: &Job, bytes: &[u8]) -> HeldOut {
    let runs: Vec<HeldOut> = (0..4u64)
        .map(|k| held_out_error(job, bytes, 0x5eed + k))
        .collect();
    HeldOut::pooled(&runs)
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
        super::tables::NodeValues::Lobe(v) => {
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
        super::tables::NodeValues::Dense(v) => {
            b.add_dense_material(&t.spec, |p| {
                v[(outer(&p.index) * n_to + p.index.theta_o) * n_phi + p.index.phi]
            })
            .map_err(err)?;
        }
    }
    b.to_aligned().map_err(err)
}

/// Write every requested format of one material; returns the file names and the `.flut` size.
fn write_outputs(
    dir: &Path,
    job: &Job,
    t: &Table,
    formats: &[Format],
    input_hash: &str,
) -> Result<(Vec<String>, usize), BakeError> {
    let flut = build_flut(t, input_hash)?;
    let mut files = Vec::new();
    let werr = |path: &Path| {
        let path = path.display().to_string();
        move |source| BakeError::Write { path, source }
    };
    for f in formats {
        match f {
            Format::Flut => {
                let name = format!("{}.flut", job.name);
                let p = dir.join(&name);
                write_atomic(&p, flut.as_bytes()).map_err(werr(&p))?;
                files.push(name);
            }
            Format::Exr => {
                let name = format!("{}.exr", job.name);
                let p = dir.join(&name);
                super::exr_out::write_table_exr(&p, flut.as_bytes()).map_err(|e| {
                    BakeError::Build {
                        material: job.name.clone(),
                        message: e.to_string(),
                    }
                })?;
                files.push(name);
            }
            Format::Dds | Format::Ktx2 => {
                let c = match f {
                    Format::Dds => crate::io::texture::Container::Dds,
                    _ => crate::io::texture::Container::Ktx2,
                };
                let names =
                    crate::io::texture::write_table_textures(dir, &job.name, flut.as_bytes(), c)
                        .map_err(|e| BakeError::Build {
                            material: job.name.clone(),
                            message: e.to_string(),
                        })?;
                files.extend(names);
            }
            Format::Bincode => {
                #[cfg(feature = "bincode")]
                {
                    let name = format!("{}.bincode", job.name);
                    let p = dir.join(&name);
                    let bytes = super::bincode_out::encode(flut.as_bytes()).map_err(|e| {
                        BakeError::Build {
                            material: job.name.clone(),
                            message: e,
                        }
                    })?;
                    write_atomic(&p, &bytes).map_err(werr(&p))?;
                    files.push(name);
                }
                #[cfg(not(feature = "bincode"))]
                return Err(BakeError::FormatUnavailable(*f));
            }
        }
    }
    Ok((files, flut.len()))
}
