//! `fiberlut bake MANIFEST` as one call: the manifest file read and resolved, then baked whole
//! into its output folder by [`super::bake`]. The command behind `cli/bake.rs`.

use std::path::{Path, PathBuf};

use super::output::writer::BakeReport;
use super::plan::Prepared;
use super::types::BakeError;

/// Options of one bake.
#[derive(Clone, Debug, Default)]
pub struct BakeOptions {
    /// Output folder overriding the manifest's `[output] dir`.
    pub out: Option<PathBuf>,
    /// Show a progress bar (only drawn when stderr is a terminal).
    pub progress: bool,
}

/// Bake the manifest file at `manifest_path` into `opts.out`, else into its `[output] dir`
/// (relative to the manifest's folder).
pub fn bake(manifest_path: &Path, opts: &BakeOptions) -> Result<BakeReport, BakeError> {
    let prepared = Prepared::read(manifest_path)?;
    let out_dir = opts.out.as_deref().unwrap_or(&prepared.output_dir);
    super::bake(&prepared, out_dir, opts.progress)
}
