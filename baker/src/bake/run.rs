//! `fiberlut bake MANIFEST`: the manifest file read and resolved, then baked whole into its
//! output folder by [`super::bake`].

use std::path::Path;

use super::output::writer::BakeReport;
use super::plan::Prepared;
use super::types::BakeError;

/// Bake the manifest file at `manifest_path` into `out`, else into its `[output] dir`
/// (relative to the manifest's folder); `progress` shows a progress bar.
pub fn bake_file(
    manifest_path: &Path,
    out: Option<&Path>,
    progress: bool,
) -> Result<BakeReport, BakeError> {
    let prepared = Prepared::read(manifest_path)?;
    let out_dir = out.unwrap_or(&prepared.output_dir);
    super::bake(&prepared, out_dir, progress)
}
