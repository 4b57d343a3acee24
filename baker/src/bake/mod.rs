//! The baker: from a scene manifest to the runtime's tables and EXR files, baking only what
//! the scene needs.
#[cfg(feature = "bincode")]
pub mod bincode_out;
pub mod cache;
pub mod exr_out;
pub mod manifest;
pub mod mc_source;
pub mod moments;
pub mod plan;
pub mod progress;
pub mod run;
pub mod tables;
pub mod verify;
