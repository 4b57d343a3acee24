//! The output stage: a material's table written in every requested format (`.flut` from
//! [`crate::bake::table::build_flut`], [`exr`], DDS and KTX2 textures, [`bincode`]), the
//! [`cache`] that skips unchanged materials, the [`writer`] that does both and keeps the
//! summary, and the [`shard_file`] that carries partial results between shards and a merge.

#[cfg(feature = "bincode")]
pub mod bincode;
pub mod cache;
pub mod exr;
pub mod shard_file;
pub mod writer;

use std::path::Path;

use crate::bake::manifest::Format;
use crate::bake::plan::Job;
use crate::bake::table::{build_flut, Table};
use crate::bake::types::BakeError;
use crate::io::atomic::write_atomic;
use crate::io::texture::{write_table_textures, Container};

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
                exr::write_table_exr(&dir.join(&name), flut.as_bytes())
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
                    let bytes = bincode::encode(flut.as_bytes()).map_err(build_err)?;
                    files.push(write(format!("{}.bincode", job.name), &bytes)?);
                }
                #[cfg(not(feature = "bincode"))]
                return Err(BakeError::FormatUnavailable(*f));
            }
        }
    }
    Ok((files, flut.len()))
}
