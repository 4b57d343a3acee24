//! Fuzz target: `bodies::exr` (fuzz/bodies.rs; docs/reliability.md).
#![no_main]

#[path = "../bodies.rs"]
mod bodies;

libfuzzer_sys::fuzz_target!(|data: &[u8]| bodies::exr(data));
