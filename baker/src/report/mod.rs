//! `fiberlut report SCENE.toml [--out DIR]`: accuracy against the analytic lobes and the
//! Monte Carlo, and run time against error, written as `index.html`, `report.md`,
//! `report.json` and PNG figures (docs/accuracy.md, docs/performance.md are generated from
//! the same blocks with `--docs DIR`).
//!
//! One module per concept: [`histcmp`] (bin-averaged comparison with the Monte Carlo),
//! [`compare`] (the models compared and the fitted-width separable lobe), [`claim`] (the
//! seed's R-lobe claim), [`material`] (a material's section), [`pareto`] (run time against
//! error), [`plot`] (figures), [`doc`] (Markdown/HTML from one block list), [`machine`].

pub mod claim;
pub mod compare;
pub mod doc;
pub mod histcmp;
pub mod machine;
pub mod material;
pub mod pareto;
pub mod plot;
mod write;

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::bake::manifest::Source;
use crate::bake::plan::Prepared;

pub use write::write_report;

/// How thoroughly to measure.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Effort {
    /// Every section at converged path counts (minutes).
    Full,
    /// The same sections at small path counts and few settings (seconds): for tests and a
    /// first look. Its numbers are noisy and are labelled as such.
    Quick,
}

/// What `fiberlut report` was asked to do.
#[derive(Clone, Debug)]
pub struct ReportOptions {
    pub out: PathBuf,
    pub effort: Effort,
    /// Also write accuracy.md and performance.md (and the figures they show) into this folder.
    pub docs: Option<PathBuf>,
    pub progress: bool,
    /// The command line shown at the top of every output.
    pub command: String,
}

/// Every number the report shows (report.json).
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub generator: String,
    pub command: String,
    pub scene: String,
    pub effort: Effort,
    pub machine: machine::Machine,
    pub settings: Settings,
    pub bake: crate::bake::output::writer::BakeReport,
    pub materials: Vec<material::MaterialSection>,
    pub claim: Vec<claim::ClaimRow>,
    pub claim_grid: claim::ClaimGrid,
    pub pareto: Option<pareto::Pareto>,
    /// The rendered comparison (`crate::render`), when the scene has a Monte Carlo material.
    pub renders: Option<Renders>,
}

/// One rendered panel: (name, label, seconds).
pub type RenderedPanel = (String, String, f64);

/// What the rendered comparison drew (the images are `render_front.png`, `render_back.png`).
#[derive(Clone, Debug, Serialize)]
pub struct Renders {
    /// The Monte Carlo material whose fitted table is the fourth panel.
    pub mc_material: String,
    pub width: u32,
    pub height: u32,
    pub samples_per_pixel: u32,
    /// Per view (`front`, `back`): per panel (name, label, seconds).
    pub views: Vec<(String, Vec<RenderedPanel>)>,
    /// Files written, relative to the report folder.
    pub files: Vec<String>,
}

#[derive(Clone, Debug, Serialize)]
pub struct Settings {
    pub section: material::SectionConfig,
    pub pareto: pareto::ParetoConfig,
}

impl Settings {
    pub fn new(effort: Effort) -> Settings {
        match effort {
            Effort::Full => Settings {
                section: material::SectionConfig {
                    theta_i_deg: vec![0.0, 30.0, 60.0, 80.0],
                    widths_theta_i_deg: vec![0.0, 30.0, 60.0],
                    paths: 4_000_000,
                    bins_theta_o: 64,
                    bins_phi: 36,
                    seed: 11,
                    held_out_points: 4096,
                },
                pareto: pareto::ParetoConfig {
                    lobe_nodes: vec![8, 16, 32, 64, 128],
                    dense_nodes: vec![8, 16, 32, 64, 128],
                    timing_points: 4096,
                    timing_repeats: 9,
                    held_out_points: 4096,
                    mc_theta_i_deg: vec![0.0, 30.0, 60.0],
                    mc_paths: 4_000_000,
                    seed: 13,
                },
            },
            Effort::Quick => Settings {
                section: material::SectionConfig {
                    theta_i_deg: vec![0.0, 60.0],
                    widths_theta_i_deg: vec![0.0],
                    paths: 200_000,
                    bins_theta_o: 32,
                    bins_phi: 18,
                    seed: 11,
                    held_out_points: 512,
                },
                pareto: pareto::ParetoConfig {
                    lobe_nodes: vec![8, 16],
                    dense_nodes: vec![8],
                    timing_points: 512,
                    timing_repeats: 3,
                    held_out_points: 512,
                    mc_theta_i_deg: vec![30.0],
                    mc_paths: 200_000,
                    seed: 13,
                },
            },
        }
    }

    pub fn claim_grid(effort: Effort) -> claim::ClaimGrid {
        match effort {
            Effort::Full => claim::ClaimGrid::full(8_000_000),
            Effort::Quick => claim::ClaimGrid {
                betas: vec![0.1, 0.3],
                theta_i_deg: vec![0.0, 60.0],
                paths: 300_000,
                bins_theta_o: 64,
                bins_phi: 18,
            },
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error(transparent)]
    Bake(#[from] crate::bake::types::BakeError),
    #[error("reading {path}: {source}")]
    Read {
        path: String,
        source: std::io::Error,
    },
    #[error("table {path}: {msg}")]
    Table { path: String, msg: String },
    #[error(transparent)]
    Section(#[from] material::SectionError),
    #[error("the seed's claim: {0}")]
    Claim(#[from] claim::ClaimError),
    #[error("run time against error: {0}")]
    Pareto(#[from] pareto::ParetoError),
    #[error(transparent)]
    Plot(#[from] plot::PlotError),
    #[error("rendered comparison: {0}")]
    Render(#[from] crate::render::RenderError),
    #[error("writing {path}: {source}")]
    Write {
        path: String,
        source: std::io::Error,
    },
}

/// Measure everything for the scene at `manifest_path` (the tables are baked, or taken from
/// the bake cache, into `OUT/tables`).
pub fn measure(manifest_path: &Path, opts: &ReportOptions) -> Result<Report, ReportError> {
    let settings = Settings::new(opts.effort);
    let grid = Settings::claim_grid(opts.effort);
    let tables_dir = opts.out.join("tables");
    let prepared = Prepared::read(manifest_path)?;
    let baked = crate::bake::bake(&prepared, &tables_dir, opts.progress)?;
    let Prepared { shown, jobs, .. } = prepared;
    // One line per phase on stderr (a report takes minutes; CI logs show where).
    let t0 = std::time::Instant::now();
    let say = |what: &str| eprintln!("report: {what} ({:.1} s)", t0.elapsed().as_secs_f64());

    let mut materials = Vec::new();
    for job in &jobs {
        say(&format!("material {}", job.name));
        let path = tables_dir.join(format!("{}.flut", job.name));
        let bytes = std::fs::read(&path).map_err(|source| ReportError::Read {
            path: path.display().to_string(),
            source,
        })?;
        let bytes = fiberlut::AlignedBytes::copy_from(&bytes);
        let lut = fiberlut::Lut::from_bytes(bytes.as_bytes()).map_err(|e| ReportError::Table {
            path: path.display().to_string(),
            msg: e.to_string(),
        })?;
        let m = lut.materials().first().ok_or_else(|| ReportError::Table {
            path: path.display().to_string(),
            msg: "no material".into(),
        })?;
        materials.push(material::section(
            job,
            m,
            bytes.as_bytes(),
            &settings.section,
        )?);
    }
    say("the seed's claim");
    let claim = claim::run(&grid, 17, &|| {})?;
    say("run time against error");
    let pareto_job = jobs
        .iter()
        .find(|j| matches!(j.source, Source::Analytic(_)) && j.axes.is_empty())
        .or_else(|| {
            jobs.iter()
                .find(|j| matches!(j.source, Source::Analytic(_)))
        });
    let pareto = match pareto_job {
        Some(j) => Some(pareto::run(j, &settings.pareto, &|| {})?),
        None => None,
    };
    let mc_job = jobs.iter().find(|j| matches!(j.source, Source::Mc));
    let renders = match mc_job {
        Some(j) => {
            say("rendered comparison");
            Some(render(j, &tables_dir, opts)?)
        }
        None => None,
    };
    Ok(Report {
        generator: format!("fiberlut-bake {}", env!("CARGO_PKG_VERSION")),
        command: opts.command.clone(),
        scene: shown,
        effort: opts.effort,
        machine: machine::Machine::this(),
        settings,
        bake: baked,
        materials,
        claim,
        claim_grid: grid,
        pareto,
        renders,
    })
    .inspect(|_| say("measured"))
}

/// The four-panel front- and back-lit renders (`crate::render`) with the scene's Monte Carlo
/// material `job` as the MC-fitted panel, written into the report folder.
fn render(
    job: &crate::bake::plan::Job,
    tables_dir: &Path,
    opts: &ReportOptions,
) -> Result<Renders, ReportError> {
    use crate::render::{render_views, write_views, RenderConfig};
    let mc_table = tables_dir.join(format!("{}.flut", job.name));
    let cfg = match opts.effort {
        Effort::Full => RenderConfig {
            width: 320,
            height: 240,
            samples_per_pixel: 8,
            mc_table,
            ..RenderConfig::default()
        },
        Effort::Quick => RenderConfig {
            width: 96,
            height: 72,
            samples_per_pixel: 2,
            mc_table,
            ..RenderConfig::default()
        },
    };
    let views = render_views(&cfg)?;
    let written = write_views(&views, &opts.out)?;
    Ok(Renders {
        mc_material: job.name.clone(),
        width: cfg.width,
        height: cfg.height,
        samples_per_pixel: cfg.samples_per_pixel,
        views: views
            .iter()
            .map(|v| {
                (
                    v.name.to_string(),
                    v.panels
                        .iter()
                        .map(|p| (p.name.to_string(), p.label.clone(), p.seconds))
                        .collect(),
                )
            })
            .collect(),
        files: written
            .iter()
            .filter_map(|p| p.file_name().map(|f| f.to_string_lossy().to_string()))
            .collect(),
    })
}
