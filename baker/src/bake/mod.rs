//! The baker: from a scene manifest to the runtime's tables and EXR files, baking only what
//! the scene needs.
//!
//! Modules by data flow, each using only those before it: [`manifest`] (TOML → typed
//! materials), [`types`] (resolution, node values, errors, the tolerance ladder), [`plan`]
//! (materials → jobs; [`plan::Prepared`], a manifest read and resolved), [`table`] (a table's
//! layout, lobe selection and `.flut` encoding), [`compute`] (work units → node values →
//! tables), [`output`] (tables → files, the cache, shard files), [`whole`] (the in-process
//! bake, [`bake`]), and the commands [`run`] (`fiberlut bake`) and [`shard`]
//! (`fiberlut bake --shard`, `fiberlut merge`).
pub mod compute;
pub mod inline;
pub mod manifest;
pub mod output;
pub mod plan;
pub mod progress;
pub mod run;
pub mod shard;
pub mod table;
pub mod types;
pub mod whole;

pub use whole::bake;
