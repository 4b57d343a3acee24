//! Instruction-count probe for the runtime's hot paths, run under callgrind by
//! runtime/tools/icount_gate.sh (docs/runtime-speed.md, "Instruction-count gate").
//!
//! `cargo run --release -p fiberlut --example icount -- luts/default/blonde.flut` evaluates,
//! computes the pdf of and samples the first material of the table at 1000 fixed
//! pseudo-random configurations, each loop in its own never-inlined function so that
//! callgrind can count the instructions of exactly that loop (`--toggle-collect`).

use std::hint::black_box;

use fiberlut::{AlignedBytes, Directions, Lut, Material, Query, Rgb};

#[path = "../benches/reference/chiang16.rs"]
#[allow(dead_code)]
mod chiang16;
use chiang16::Chiang16Ref;

/// Calls per counted loop.
pub const CALLS: usize = 1000;

fn inputs() -> Vec<[f32; 6]> {
    let mut s = 0x1234_5678_9abc_def0u64;
    let mut f = || {
        s = s.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = s;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 40) as f32 / 16_777_216.0
    };
    (0..CALLS)
        .map(|_| {
            let pi = std::f32::consts::PI;
            [
                (2.0 * f() - 1.0).asin(),
                (2.0 * f() - 1.0).asin(),
                pi * (2.0 * f() - 1.0),
                f(),
                f(),
                f(),
            ]
        })
        .collect()
}

#[inline(never)]
fn icount_eval(m: &Material, pts: &[[f32; 6]]) -> f32 {
    let q = Query::FULL;
    pts.iter()
        .map(|p| m.eval(&q, p[0], p[1], p[2]).total.0[1])
        .sum()
}

#[inline(never)]
fn icount_pdf(m: &Material, pts: &[[f32; 6]]) -> f32 {
    let q = Query::FULL;
    pts.iter().map(|p| m.pdf(&q, p[0], p[1], p[2])).sum()
}

#[inline(never)]
fn icount_sample(m: &Material, pts: &[[f32; 6]]) -> f32 {
    let q = Query::FULL;
    pts.iter()
        .map(|p| {
            m.sample(&q, p[0], [p[3], p[4], p[5]])
                .map_or(0.0, |s| s.weight.0[1])
        })
        .sum()
}

#[inline(never)]
fn icount_eval_batch(m: &Material, soa: &[Vec<f32>]) -> f32 {
    let mut out = vec![Rgb::zero(); soa[0].len()];
    let d = Directions {
        theta_i: &soa[0],
        theta_o: &soa[1],
        phi: &soa[2],
    };
    m.eval_batch(&Query::FULL, d, &mut out);
    out.iter().map(|x| x.0[1]).sum()
}

#[inline(never)]
fn icount_ref_eval(pool: &[Chiang16Ref], pts: &[[f32; 6]]) -> f32 {
    pts.iter()
        .enumerate()
        .map(|(i, p)| pool[i % pool.len()].eval(p[0], p[1], p[2])[1])
        .sum()
}

#[inline(never)]
fn icount_ref_sample(pool: &[Chiang16Ref], pts: &[[f32; 6]]) -> f32 {
    pts.iter()
        .enumerate()
        .map(|(i, p)| {
            pool[i % pool.len()]
                .sample(p[0], [p[3], p[4], p[5], p[2] / std::f32::consts::TAU + 0.5])
                .map_or(0.0, |s| s.f[1] / s.pdf.max(1e-30))
        })
        .sum()
}

fn main() {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "luts/default/blonde.flut".into());
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let file = AlignedBytes::copy_from(&bytes);
    let lut = Lut::from_bytes(file.as_bytes()).unwrap_or_else(|e| panic!("{path}: {e}"));
    let m = &lut.materials()[0];
    let pts = inputs();
    let e = icount_eval(black_box(m), black_box(&pts));
    let p = icount_pdf(black_box(m), black_box(&pts));
    let s = icount_sample(black_box(m), black_box(&pts));
    let soa: Vec<Vec<f32>> = (0..3).map(|c| pts.iter().map(|p| p[c]).collect()).collect();
    let b = icount_eval_batch(black_box(m), black_box(&soa));
    assert_eq!(b.to_bits(), e.to_bits(), "eval_batch differs from eval");
    // The speed reference (benches/reference/chiang16.rs): brown hair at 64 offsets h.
    let pool: Vec<Chiang16Ref> = (0..64)
        .map(|i| {
            let h = -0.99 + 1.98 * (i as f32 + 0.5) / 64.0;
            Chiang16Ref::new(h, 1.55, [0.42, 0.75, 1.5], 0.3, 0.3, 2f32.to_radians())
        })
        .collect();
    let re = icount_ref_eval(black_box(&pool), black_box(&pts));
    let rs = icount_ref_sample(black_box(&pool), black_box(&pts));
    println!("reference sums eval {re:e} sample {rs:e}");
    println!("{path}: {CALLS} calls each; sums eval {e:e} pdf {p:e} sample {s:e}");
}
