//! # fiberlut-bake
//!
//! The offline side of fiberlut: shared fiber physics in f64, the analytic fiber models,
//! (later) the Monte Carlo ground truth, the baker and the reports.
pub mod bake;
pub mod cli;
pub mod io;
pub mod mc;
pub mod model;
pub mod physics;
