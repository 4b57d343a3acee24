//! # fiberlut
//!
//! The embeddable runtime of the fiberlut project: conventions, the shared longitudinal lobe,
//! and (as the crate grows) zero-copy loading, evaluation and exact importance sampling of
//! baked fiber scattering tables.
//!
//! The core is `no_std` + `alloc`; the `std` feature (default) adds `std::error::Error` impls.
#![cfg_attr(not(feature = "std"), no_std)]
#![forbid(unsafe_code)]

extern crate alloc;

pub mod bessel;
pub mod conventions;
pub mod longitudinal;
pub mod real;

pub use conventions::{
    angles_from_world, wrap_angle, Angles, FiberParams, InvalidInput, Lobe, LobeMask, Rgb,
};
pub use real::Real;
