//! # fiberlut
//!
//! The embeddable runtime of the fiberlut project: conventions, the shared longitudinal lobe,
//! zero-copy loading of `.flut` tables ([`Lut::from_bytes`]), evaluation, exact importance
//! sampling and LOD ([`Material`]), and (with `std`) the table builder ([`builder`]), the
//! single writer of the format (docs/format.md, docs/runtime.md).
//!
//! The core is `no_std` + `alloc`; the `std` feature (default) adds `std::error::Error` impls
//! and the builder.
#![cfg_attr(not(feature = "std"), no_std)]
// No unsafe code, except the one documented call that maps a file (feature `mmap`).
#![deny(unsafe_code)]
// `!(x > 0.0)` is used on purpose: unlike `x <= 0.0` it is also true for NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

extern crate alloc;

pub mod aligned;
#[allow(clippy::excessive_precision)] // published series coefficients, written to full length
pub mod bessel;
#[cfg(feature = "std")]
pub mod builder;
#[allow(clippy::nonminimal_bool)] // `!(x >= a)` forms that also reject NaN
pub mod conventions;
pub mod distrib;
pub mod format;
pub mod longitudinal;
pub mod lut;
#[cfg(feature = "mmap")]
pub mod mmap;
pub mod query;
pub mod real;
pub mod rng;
pub mod shaders;

pub use aligned::{Aligned64, AlignedBytes};
pub use conventions::{angles_from_world, wrap_angle, Angles, InvalidInput, Lobe, LobeMask, Rgb};
pub use format::{LoadError, Representation};
pub use lut::{Directions, Lut, Material};
pub use query::{Albedo, Eval, LobeShape, Lod, Query, Sample, WorldSample};
pub use real::Real;
