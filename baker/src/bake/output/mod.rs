//! The output stage: the [`writer`] that writes a material's table in every requested format
//! (`.flut` from [`crate::bake::table::build_flut`], [`exr`], DDS and KTX2 textures,
//! [`bincode`]), records it in the [`cache`] that skips unchanged materials and keeps the
//! summary; and the [`shard_file`] that carries partial results between shards and a merge.

#[cfg(feature = "bincode")]
pub mod bincode;
pub mod cache;
pub mod exr;
pub mod shard_file;
pub mod writer;
