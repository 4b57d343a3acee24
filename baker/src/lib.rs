//! # fiberlut-bake
//!
//! The offline side of fiberlut: shared fiber physics in f64, the analytic fiber models,
//! the Monte Carlo ground truth, the baker and the reports.
// Numeric kernels index several parallel arrays (RGB channels, lobes, nodes) with one loop
// variable; iterator chains would obscure the formulas they transcribe.
#![allow(clippy::needless_range_loop)]

pub mod bake;
pub mod cli;
pub mod io;
pub mod mc;
pub mod model;
pub mod params;
pub mod physics;
pub mod render;
pub mod report;
pub mod scatter;
pub mod stress;

pub use params::FiberParams;
