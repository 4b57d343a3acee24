//! File input and output: atomic writes and EXR.
pub mod atomic;
pub mod exr;
