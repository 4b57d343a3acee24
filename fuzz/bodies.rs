//! Bodies of the fuzz targets (fuzz/fuzz_targets/*.rs), included by each target and by the
//! stable corpus replay test (baker/tests/fuzz_corpus.rs) so that CI exercises every saved
//! input without nightly. Each function must return normally for *any* input: a panic, an
//! abort or an allocation over libFuzzer's limit is a finding. They use only the public API
//! of `fiberlut` and `fiberlut-bake`.
// Each fuzz target calls one of the bodies.
#![allow(dead_code)]

use fiberlut::{AlignedBytes, Lut, Query};

/// Pixel budget of the EXR target, bytes (16 MiB: far above any table, far below memory).
pub const EXR_BUDGET: u64 = 1 << 24;

/// `.flut` loader: load from an aligned copy; whatever loads must evaluate, sample and
/// integrate to finite, non-negative numbers.
pub fn flut(data: &[u8]) {
    let a = AlignedBytes::copy_from(data);
    let Ok(lut) = Lut::from_bytes(a.as_bytes()) else {
        return;
    };
    let q = Query::FULL;
    for m in lut.materials() {
        for &(ti, to, phi) in &[
            (0.0f32, 0.0f32, 0.0f32),
            (0.7, -0.3, 2.0),
            (
                -core::f32::consts::FRAC_PI_2,
                core::f32::consts::FRAC_PI_2,
                -core::f32::consts::PI,
            ),
        ] {
            let e = m.eval(&q, ti, to, phi);
            let pdf = m.pdf(&q, ti, to, phi);
            assert!(
                e.total.is_finite() && e.total.0.iter().all(|&x| x >= 0.0),
                "eval {e:?}"
            );
            assert!(pdf.is_finite() && pdf >= 0.0, "pdf {pdf}");
            let a = m.albedo(&q, ti).total;
            assert!(
                a.is_finite() && a.0.iter().all(|&x| x >= 0.0),
                "albedo {a:?}"
            );
            if let Some(s) = m.sample(&q, ti, [0.3, 0.6, 0.9]) {
                assert!(
                    s.pdf.is_finite() && s.pdf > 0.0 && s.value.is_finite(),
                    "{s:?}"
                );
            }
        }
    }
}

/// EXR import path: `fiberlut_bake::io::exr::read_exr` with [`EXR_BUDGET`].
pub fn exr(data: &[u8]) {
    let _ = fiberlut_bake::io::exr::read_exr(data, EXR_BUDGET);
}

/// Manifest parser and planner (what `fiberlut bake` does before computing anything).
pub fn manifest(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(m) = fiberlut_bake::bake::manifest::Manifest::parse(text, "fuzz.toml") {
        let _ = fiberlut_bake::bake::plan::plan(&m, text, "fuzz.toml");
    }
}
