//! The baker: from a scene manifest to the runtime's tables and EXR files, baking only what
//! the scene needs.
#[cfg(feature = "bincode")]
pub mod bincode_out;
pub mod cache;
pub mod exr_out;
pub mod inline;
pub mod manifest;
pub mod mc_source;
pub mod moments;
pub mod parts;
pub mod plan;
pub mod progress;
pub mod run;
pub mod shard;
pub mod shard_file;
pub mod tables;
pub mod units;
pub mod verify;
