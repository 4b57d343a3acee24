//! The values every stage of a bake passes on: the baker's name, the tolerance ladder, a
//! table's resolution, its node values, and the errors of a bake.

use fiberlut::Rgb;

use super::manifest::{Format, ManifestError};
use crate::model::registry::ModelError;
use crate::model::LobeParams;

/// The baker's name and version, recorded in every file's provenance.
pub const BAKER: &str = concat!("fiberlut-bake ", env!("CARGO_PKG_VERSION"));

/// Resolutions tried, coarse to fine, when a material gives a `tolerance`.
pub const TOLERANCE_LADDER: [(usize, usize); 6] =
    [(8, 9), (12, 17), (16, 25), (24, 33), (32, 49), (48, 65)];

/// Resolution of one table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Res {
    pub theta_i: usize,
    pub phi: usize,
    /// Dense form only.
    pub theta_o: usize,
}

/// The computed node values of one material, in the builder's node order.
#[derive(Clone, Debug, PartialEq)]
pub enum NodeValues {
    /// Per (params…, θi, φ) node, every lobe's N, cone and v.
    Lobe(Vec<[LobeParams; 4]>),
    /// Per (params…, θi, θo, φ) node, every lobe's S.
    Dense(Vec<[Rgb<f64>; 4]>),
}

/// Why a table could not be computed.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    #[error("material '{material}': {source}")]
    Model {
        material: String,
        source: ModelError,
    },
    #[error("material '{material}': {message}")]
    Source { material: String, message: String },
    /// Partial results that do not reduce to the material's table (a sharded bake).
    #[error("material '{material}': {message}")]
    Parts { material: String, message: String },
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
