//! File input and output: atomic writes, EXR, and GPU texture files (DDS, KTX2).
pub mod atomic;
pub mod dds;
pub mod exr;
pub mod ktx2;
pub mod texture;
