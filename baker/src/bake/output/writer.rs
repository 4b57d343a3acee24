//! The writer of a bake's outputs: every material's files written in every requested format,
//! recorded in the cache and summarized (shared by a whole bake and a merge, so both write
//! the same files).

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Serialize;

use super::cache::{hash_hex, Cache, Entry, OutputRecord, CACHE_FILE};
use super::exr::write_table_exr;
use crate::bake::compute::verify::HeldOut;
use crate::bake::manifest::Format;
use crate::bake::plan::Job;
use crate::bake::table::{build_flut, Table};
use crate::bake::types::{BakeError, NodeValues};
use crate::io::atomic::{remove_stale_temps, write_atomic};
use crate::io::texture::{write_table_textures, Container};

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

/// Create `out_dir`, check that it can be written and remove stale temporary files.
pub fn prepare_out_dir(out_dir: &Path) -> Result<(), BakeError> {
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

/// Writes materials' outputs and keeps the cache and the summary.
pub struct Writer<'a> {
    out_dir: PathBuf,
    formats: &'a [Format],
    cache: Cache,
    reports: Vec<MaterialReport>,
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
    pub fn cached(&mut self, job: &Job, t0: Instant) -> bool {
        let ih = job.input_hash(self.formats);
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
            model: job.source.name().into(),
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
        let ih = job.input_hash(self.formats);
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
                path: out_dir.join(CACHE_FILE).display().to_string(),
                source,
            })?;
        self.reports.push(MaterialReport {
            name: job.name.clone(),
            model: job.source.name().into(),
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
    let build_err = |message: String| BakeError::Build {
        material: job.name.clone(),
        message,
    };
    let write = |name: String, bytes: &[u8]| {
        let p = dir.join(&name);
        write_atomic(&p, bytes).map_err(|source| BakeError::Write {
            path: p.display().to_string(),
            source,
        })?;
        Ok::<_, BakeError>(name)
    };
    for f in formats {
        match f {
            Format::Flut => files.push(write(format!("{}.flut", job.name), flut.as_bytes())?),
            Format::Exr => {
                let name = format!("{}.exr", job.name);
                write_table_exr(&dir.join(&name), flut.as_bytes())
                    .map_err(|e| build_err(e.to_string()))?;
                files.push(name);
            }
            Format::Dds | Format::Ktx2 => {
                let c = match f {
                    Format::Dds => Container::Dds,
                    _ => Container::Ktx2,
                };
                let names = write_table_textures(dir, &job.name, flut.as_bytes(), c)
                    .map_err(|e| build_err(e.to_string()))?;
                files.extend(names);
            }
            Format::Bincode => {
                #[cfg(feature = "bincode")]
                {
                    let bytes = super::bincode::encode(flut.as_bytes()).map_err(build_err)?;
                    files.push(write(format!("{}.bincode", job.name), &bytes)?);
                }
                #[cfg(not(feature = "bincode"))]
                return Err(BakeError::FormatUnavailable(*f));
            }
        }
    }
    Ok((files, flut.len()))
}

fn resolution_text(t: &Table) -> String {
    let s = &t.spec;
    let mut r = match t.values {
        NodeValues::Lobe(_) => format!("{}x{}", s.theta_i.nodes, s.phi_nodes),
        NodeValues::Dense(_) => {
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
