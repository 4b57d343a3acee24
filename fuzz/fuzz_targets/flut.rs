//! Fuzz target: `fiberlut_bake::fuzz::flut` (docs/reliability.md).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| fiberlut_bake::fuzz::flut(data));
