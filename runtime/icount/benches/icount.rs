//! Instruction counts of the runtime's hot paths, and their regression gate
//! (docs/runtime-speed.md, "Instruction-count gate").
//!
//! `cargo bench -p fiberlut-icount` runs every benchmark under callgrind (gungraun) and reports
//! its instructions (Ir). Each benchmark makes [`CALLS`] calls on the first material of the
//! shipped luts/default/blonde.flut at the same fixed pseudo-random configurations, so
//! Ir / [`CALLS`] is the instruction count per call. `eval`, `pdf` and `sample` carry a hard
//! limit of [`CALLS`] × their budget in `runtime/icount/budget.txt` (instructions per call):
//! a count above it fails the run (exit status 3). Each runs on the table as loaded (read in
//! place) and after `Lut::widen` (the f32 block copy), both under the same limit. Loading the
//! table and drawing the configurations happen in the benchmarks' setup, which gungraun does
//! not count.
//!
//! The f32 Chiang 2016 reference of the wall-clock benchmarks
//! (runtime/benches/reference/chiang16.rs) is counted too, at the same configurations, for the
//! instruction ratio reference / table; it has no limit.

use std::hint::black_box;

use fiberlut::rng::SplitMix64;
use fiberlut::{AlignedBytes, Directions, Lut, Material, Query, Rgb};
use gungraun::{
    library_benchmark, library_benchmark_group, main, Callgrind, EventKind, LibraryBenchmarkConfig,
};

#[path = "../../benches/reference/chiang16.rs"]
#[allow(dead_code)]
mod chiang16;
use chiang16::Chiang16Ref;

/// Calls per benchmark.
const CALLS: usize = 1000;

/// The committed budget, instructions per call: lines `eval N`, `pdf N`, `sample N`.
const BUDGET: &str = include_str!("../budget.txt");

/// The table every benchmark reads (compiled in, so the count does not depend on the working
/// directory gungraun runs the benchmark in).
static BLONDE: &[u8] = include_bytes!("../../../luts/default/blonde.flut");

/// One configuration: θi, θo, φ (radians) and three uniform numbers for sampling.
type Point = [f32; 6];

/// The budget of `call` in instructions per call. The budget file is part of the benchmark's
/// source, so a missing or malformed line is a build defect and panics with its name.
fn budget(call: &str) -> u64 {
    BUDGET
        .lines()
        .filter(|l| !l.starts_with('#'))
        .find_map(|l| match l.split_whitespace().collect::<Vec<_>>()[..] {
            [name, n] if name == call => n.parse().ok(),
            _ => None,
        })
        .unwrap_or_else(|| panic!("runtime/icount/budget.txt has no line `{call} N`"))
}

/// A benchmark configuration whose instruction count may not exceed CALLS × budget(call).
fn gated(call: &str) -> LibraryBenchmarkConfig {
    let mut tool = Callgrind::with_args(["--cache-sim=no"]);
    tool.hard_limits([(EventKind::Ir, budget(call) * CALLS as u64)]);
    let mut config = LibraryBenchmarkConfig::default();
    config.tool(tool);
    config
}

/// A configuration without a limit, for the reference's counts.
fn counted() -> LibraryBenchmarkConfig {
    let mut config = LibraryBenchmarkConfig::default();
    config.tool(Callgrind::with_args(["--cache-sim=no"]));
    config
}

/// [`CALLS`] configurations with θi and θo uniform in sin θ over [−π/2, π/2] and φ uniform in
/// [−π, π], from the project's generator.
fn points() -> Vec<Point> {
    let mut rng = SplitMix64::new(0x1234_5678_9abc_def0);
    let mut u = || rng.next_f32();
    let pi = std::f32::consts::PI;
    (0..CALLS)
        .map(|_| {
            [
                (2.0 * u() - 1.0).asin(),
                (2.0 * u() - 1.0).asin(),
                pi * (2.0 * u() - 1.0),
                u(),
                u(),
                u(),
            ]
        })
        .collect()
}

/// The first material of blonde.flut and the configurations, leaked so that nothing is dropped
/// inside a counted benchmark.
fn blonde() -> (&'static Material<'static>, &'static [Point]) {
    table(false)
}

/// [`blonde`] with the f32 block copy made at load (`Lut::widen`).
fn blonde_widened() -> (&'static Material<'static>, &'static [Point]) {
    table(true)
}

fn table(widen: bool) -> (&'static Material<'static>, &'static [Point]) {
    let file: &'static AlignedBytes = Box::leak(Box::new(AlignedBytes::copy_from(BLONDE)));
    let mut lut = Lut::from_bytes(file.as_bytes()).expect("luts/default/blonde.flut loads");
    if widen {
        lut.widen();
    }
    let lut: &'static Lut<'static> = Box::leak(Box::new(lut));
    (&lut.materials()[0], Box::leak(points().into_boxed_slice()))
}

/// The same configurations in structure-of-arrays form for the batch call, with its output.
fn blonde_batch(
    widen: bool,
) -> (
    &'static Material<'static>,
    [&'static [f32]; 3],
    &'static mut [Rgb<f32>],
) {
    let (m, pts) = table(widen);
    let column = |c: usize| -> &'static [f32] {
        Box::leak(pts.iter().map(|p| p[c]).collect::<Box<[f32]>>())
    };
    let out = Box::leak(vec![Rgb::zero(); CALLS].into_boxed_slice());
    (m, [column(0), column(1), column(2)], out)
}

/// The reference: brown hair (η = 1.55, σa = (0.42, 0.75, 1.5), β_m = β_n = 0.3, α = 2°) at 64
/// offsets h, as a renderer holds one instance per shading point.
fn reference() -> (&'static [Chiang16Ref], &'static [Point]) {
    let pool: Vec<Chiang16Ref> = (0..64)
        .map(|i| {
            let h = -0.99 + 1.98 * (i as f32 + 0.5) / 64.0;
            Chiang16Ref::new(h, 1.55, [0.42, 0.75, 1.5], 0.3, 0.3, 2f32.to_radians())
        })
        .collect();
    (
        Box::leak(pool.into_boxed_slice()),
        Box::leak(points().into_boxed_slice()),
    )
}

#[library_benchmark(config = gated("eval"))]
#[bench::blonde(blonde())]
#[bench::blonde_widened(blonde_widened())]
fn eval((m, pts): (&Material, &[Point])) -> f32 {
    let q = Query::FULL;
    pts.iter()
        .map(|p| black_box(m).eval(&q, p[0], p[1], p[2]).total.0[1])
        .sum()
}

#[library_benchmark(config = gated("pdf"))]
#[bench::blonde(blonde())]
#[bench::blonde_widened(blonde_widened())]
fn pdf((m, pts): (&Material, &[Point])) -> f32 {
    let q = Query::FULL;
    pts.iter()
        .map(|p| black_box(m).pdf(&q, p[0], p[1], p[2]))
        .sum()
}

#[library_benchmark(config = gated("sample"))]
#[bench::blonde(blonde())]
#[bench::blonde_widened(blonde_widened())]
fn sample((m, pts): (&Material, &[Point])) -> f32 {
    let q = Query::FULL;
    pts.iter()
        .map(|p| {
            black_box(m)
                .sample(&q, p[0], [p[3], p[4], p[5]])
                .map_or(0.0, |s| s.weight.0[1])
        })
        .sum()
}

#[library_benchmark(config = counted())]
#[bench::blonde(blonde_batch(false))]
#[bench::blonde_widened(blonde_batch(true))]
fn eval_batch((m, [theta_i, theta_o, phi], out): (&Material, [&[f32]; 3], &mut [Rgb<f32>])) -> f32 {
    let d = Directions {
        theta_i,
        theta_o,
        phi,
    };
    black_box(m).eval_batch(&Query::FULL, d, out);
    out.iter().map(|x| x.0[1]).sum()
}

#[library_benchmark(config = counted())]
#[bench::brown(reference())]
fn reference_eval((pool, pts): (&[Chiang16Ref], &[Point])) -> f32 {
    pts.iter()
        .enumerate()
        .map(|(i, p)| black_box(&pool[i % pool.len()]).eval(p[0], p[1], p[2])[1])
        .sum()
}

#[library_benchmark(config = counted())]
#[bench::brown(reference())]
fn reference_sample((pool, pts): (&[Chiang16Ref], &[Point])) -> f32 {
    pts.iter()
        .enumerate()
        .map(|(i, p)| {
            black_box(&pool[i % pool.len()])
                .sample(p[0], [p[3], p[4], p[5], p[2] / std::f32::consts::TAU + 0.5])
                .map_or(0.0, |s| s.f[1] / s.pdf.max(1e-30))
        })
        .sum()
}

library_benchmark_group!(
    name = runtime,
    benchmarks = [
        eval,
        pdf,
        sample,
        eval_batch,
        reference_eval,
        reference_sample
    ]
);

main!(library_benchmark_groups = runtime);
