//! Cost of the WGSL evaluator against the CPU runtime, in the same run (docs/engines.md).
//!
//! `cargo run --release -p fiberlut-wgpu --example gpu_bench [-- POINTS REPS]`
//!
//! For each table: POINTS (default 10^6) random (θi, θo, φ[, params]) evaluated by the
//! shader's `flut_eval_total` entry point and the same number of (θi, u) sampled by
//! `flut_sample_all` (one dispatch, submit to completion, median of REPS dispatches after one
//! warm-up), and by `fiberlut::Material::{eval, sample}` on one CPU thread (median of REPS
//! passes). On lavapipe the "GPU" is the CPU itself, emulated by LLVM-compiled
//! shaders on every core the driver uses (LP_NUM_THREADS, by default all of them).

use std::time::Instant;

use fiberlut::format::AxisRole;
use fiberlut::{AlignedBytes, Lod, Lut, Query};
use fiberlut_wgpu::{Entry, Evaluator, Gpu, GpuMaterial, GpuPoint};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args
        .get(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_000_000);
    let reps: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(7);
    let gpu = match Gpu::new() {
        Ok(g) => g,
        Err(e) => {
            eprintln!("gpu_bench: {e}");
            std::process::exit(1);
        }
    };
    let lim = gpu.device.limits();
    println!(
        "adapter: {} (max 2D texture {}, max array layers {})",
        gpu.describe(),
        lim.max_texture_dimension_2d,
        lim.max_texture_array_layers
    );
    println!("{n} points, median of {reps}");
    let ev = Evaluator::new(&gpu.device);
    for name in ["dark_brown", "brown_textured"] {
        let path = format!("{}/../luts/default/{name}.flut", env!("CARGO_MANIFEST_DIR"));
        let bytes = AlignedBytes::copy_from(&std::fs::read(&path).expect("read table"));
        let lut = Lut::from_bytes(bytes.as_bytes()).expect("load table");
        let m = &lut.materials()[0];
        let axes: Vec<(f32, f32)> = m
            .meta()
            .axes
            .iter()
            .filter(|a| a.role == AxisRole::Param)
            .map(|a| (a.lo as f32, a.hi as f32))
            .collect();
        let mut rng = fiberlut::rng::SplitMix64::new(12345);
        let mut u = || rng.next_f32();
        let hp = core::f32::consts::FRAC_PI_2;
        let pts: Vec<GpuPoint> = (0..n)
            .map(|_| {
                let mut params = [0.0; 4];
                for (p, &(lo, hi)) in params.iter_mut().zip(&axes) {
                    *p = lo + (hi - lo) * u();
                }
                GpuPoint {
                    theta_i: hp * (2.0 * u() - 1.0),
                    theta_o: hp * (2.0 * u() - 1.0),
                    phi: core::f32::consts::PI * (2.0 * u() - 1.0),
                    reserved: 0.0,
                    params,
                }
            })
            .collect();
        let gm =
            GpuMaterial::upload(&gpu.device, &gpu.queue, &ev.material_layout, m).expect("upload");
        // The same θi, parameters and three uniform numbers for the sampler.
        let spts: Vec<GpuPoint> = pts
            .iter()
            .map(|p| GpuPoint::sample(p.theta_i, [u(), u(), u()], p.params))
            .collect();
        let time_gpu = |pts: &[GpuPoint], entry: Entry| {
            let batch = ev.batch(&gpu, pts, Lod::FULL, entry).expect("batch");
            ev.dispatch(&gpu, &gm, &batch, false).expect("warm-up");
            median(
                (0..reps)
                    .map(|_| {
                        let t = Instant::now();
                        ev.dispatch(&gpu, &gm, &batch, false).expect("dispatch");
                        t.elapsed().as_secs_f64() * 1e9 / n as f64
                    })
                    .collect(),
            )
        };
        let gpu_eval = time_gpu(&pts, Entry::EvalTotal);
        let gpu_sample = time_gpu(&spts, Entry::Sample);
        let np = axes.len();
        let mut sink = 0.0f32;
        let mut time_cpu = |f: &mut dyn FnMut(&GpuPoint, &Query) -> f32, pts: &[GpuPoint]| {
            median(
                (0..reps)
                    .map(|_| {
                        let t = Instant::now();
                        for p in pts {
                            let q = Query {
                                params: &p.params[..np],
                                lod: Lod::FULL,
                            };
                            sink += f(p, &q);
                        }
                        t.elapsed().as_secs_f64() * 1e9 / n as f64
                    })
                    .collect(),
            )
        };
        let cpu_eval = time_cpu(
            &mut |p, q| m.eval(q, p.theta_i, p.theta_o, p.phi).total.0[0],
            &pts,
        );
        let cpu_sample = time_cpu(
            &mut |p, q| {
                m.sample(q, p.theta_i, [p.theta_o, p.phi, p.reserved])
                    .map_or(0.0, |s| s.weight.0[0])
            },
            &spts,
        );
        let adapter = gpu.adapter.get_info().name;
        println!(
            "{name}: shader on {adapter}: {gpu_eval:.1} ns/eval, {gpu_sample:.1} ns/sample; \
             CPU runtime (1 thread): {cpu_eval:.1} ns/eval, {cpu_sample:.1} ns/sample; \
             GPU/CPU time ratio eval {:.2}, sample {:.2} (checksum {sink:e})",
            gpu_eval / cpu_eval,
            gpu_sample / cpu_sample
        );
    }
}
