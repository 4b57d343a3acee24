//! A baked table as an EXR file for engines and artists (layout in docs/format.md).
//!
//! One part per stored lobe, named by the lobe (`r`, `tt`, `trt`, `res`). Each part is an
//! atlas whose x axis is φ (the φ nodes over [0, π], left to right) and whose rows run over
//! the outer nodes in the `.flut` storage order: parameter axes slowest, then θi, then (dense
//! form) θo. So a part is a stack of θi × φ slices (lobe form) or θi·θo × φ slices (dense),
//! one per parameter node, which an engine imports as a 2D-array texture (one slice per
//! parameter node) or a 3D texture.
//!
//! Channels (f16, the very values of the `.flut` array):
//! * lobe form: `N.R`, `N.G`, `N.B` (azimuthal density, per radian), `cone_offset`
//!   (θcone + θi of the row's node, radians), `sigma` (the lobe width √v, radians);
//! * dense form: `S.R`, `S.G`, `S.B` (1/sr);
//! * grey tables (one colour channel in the `.flut`) have `N` or `S` instead of the three.
//!
//! The JSON metadata attribute holds the material's metadata (axes, parameters, lobes,
//! provenance) in the `.flut` file's schema.

use std::path::Path;

use fiberlut::{AlignedBytes, Lobe, Lut, Representation};
use half::f16;

use crate::io::exr::{write_exr, ExrError, Part};

/// Channel names per representation and number of colour channels (1 grey, 3 RGB), in
/// record order.
pub fn channel_names(r: Representation, color_channels: u8) -> &'static [&'static str] {
    match (r, color_channels) {
        (Representation::Lobe, 1) => &["N", "cone_offset", "sigma"],
        (Representation::Lobe, _) => &["N.R", "N.G", "N.B", "cone_offset", "sigma"],
        (Representation::Dense, 1) => &["S"],
        (Representation::Dense, _) => &["S.R", "S.G", "S.B"],
    }
}

/// Convert a single-material `.flut` file into EXR parts and metadata.
pub fn table_parts(flut: &[u8]) -> Result<(Vec<Part>, String), String> {
    let aligned = AlignedBytes::copy_from(flut);
    let lut = Lut::from_bytes(aligned.as_bytes()).map_err(|e| e.to_string())?;
    let mat = lut
        .materials()
        .first()
        .ok_or("the table holds no material")?;
    let meta = mat.meta();
    let names = channel_names(mat.representation(), meta.color_channels);
    let rec = names.len();
    let width = meta
        .axes
        .last()
        .map(|a| a.nodes as usize)
        .ok_or("the table has no axes")?;
    let values: Vec<f32> = mat.stored_values().collect();
    let lobes: Vec<Lobe> = Lobe::ALL
        .into_iter()
        .filter(|l| mat.lobes().contains(*l))
        .collect();
    let per_lobe = values.len() / lobes.len().max(1);
    let height = per_lobe / rec / width;
    let mut parts = Vec::new();
    for (s, l) in lobes.iter().enumerate() {
        let block = &values[s * per_lobe..(s + 1) * per_lobe];
        let channels = names
            .iter()
            .enumerate()
            .map(|(c, n)| {
                (
                    n.to_string(),
                    block
                        .chunks_exact(rec)
                        .map(|r| f16::from_f32(r[c]))
                        .collect(),
                )
            })
            .collect();
        parts.push(Part {
            name: l.name().to_string(),
            width,
            height,
            channels,
        });
    }
    let json = serde_json::json!({
        "fiberlut_exr": 1,
        "provenance": lut.metadata().provenance,
        "material": meta,
        "layout": {
            "x": "phi nodes over [0, pi]",
            "y": "outer nodes in storage order: parameter axes (slowest), theta_i, then theta_o for the dense form",
            "channels": names,
        }
    });
    Ok((parts, json.to_string()))
}

/// Write the EXR of a single-material `.flut` file atomically.
pub fn write_table_exr(path: &Path, flut: &[u8]) -> Result<(), ExrError> {
    let (parts, meta) = table_parts(flut).map_err(|e| ExrError::Io {
        path: path.display().to_string(),
        source: std::io::Error::other(e),
    })?;
    write_exr(path, &parts, &meta)
}
