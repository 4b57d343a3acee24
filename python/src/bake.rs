//! Bakes and EXR exports.

use std::path::PathBuf;

use fiberlut_bake::bake::plan::Prepared;
use fiberlut_bake::bake::types::BakeError;
use fiberlut_bake::io::exr::read_exr as read_exr_bytes;
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyBytes;

/// Largest pixel payload `read_exr` accepts (the default exports are a few MB).
const EXR_BUDGET: u64 = 1 << 30;

/// Bake a manifest as `fiberlut bake` does (the progress bar drawn on stderr when `progress`
/// and stderr is a terminal); the report as JSON (`fiberlut bake --json`).
#[pyfunction]
#[pyo3(signature = (manifest, out=None, progress=true))]
pub fn bake(
    py: Python<'_>,
    manifest: PathBuf,
    out: Option<PathBuf>,
    progress: bool,
) -> PyResult<String> {
    let r = py.allow_threads(|| {
        let prepared = Prepared::read(&manifest)?;
        let out_dir = out.as_deref().unwrap_or(&prepared.output_dir);
        fiberlut_bake::bake::bake(&prepared, out_dir, progress)
    });
    match r {
        Ok(report) => {
            serde_json::to_string(&report).map_err(|e| PyValueError::new_err(e.to_string()))
        }
        Err(e) => {
            let os = matches!(
                e,
                BakeError::ReadManifest { .. } | BakeError::OutDir { .. } | BakeError::Write { .. }
            );
            // The CLI prints the error through anyhow; so does this message.
            let msg = crate::message(&anyhow::Error::from(e));
            Err(if os {
                PyOSError::new_err(msg)
            } else {
                PyValueError::new_err(msg)
            })
        }
    }
}

/// Read an EXR export: (metadata JSON, [(part name, width, height, [(channel, f32 bytes)])]).
#[pyfunction]
#[allow(clippy::type_complexity)]
pub fn read_exr<'py>(
    py: Python<'py>,
    path: PathBuf,
) -> PyResult<(
    String,
    Vec<(String, usize, usize, Vec<(String, Bound<'py, PyBytes>)>)>,
)> {
    let bytes = std::fs::read(&path)
        .map_err(|e| PyOSError::new_err(format!("cannot read {}: {e}", path.display())))?;
    let f = py
        .allow_threads(|| read_exr_bytes(&bytes, EXR_BUDGET))
        .map_err(|e| crate::LoadError::new_err(format!("{}: {e}", path.display())))?;
    let mut parts = Vec::new();
    for p in f.parts {
        let mut chans = Vec::new();
        for (name, v) in p.channels {
            let raw: Vec<u8> = v.iter().flat_map(|h| h.to_f32().to_le_bytes()).collect();
            chans.push((name, PyBytes::new(py, &raw)));
        }
        parts.push((p.name, p.width, p.height, chans));
    }
    Ok((f.metadata, parts))
}
