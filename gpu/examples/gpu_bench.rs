//! Cost of the WGSL evaluator against the CPU runtime, in the same run (docs/engines.md).
//!
//! `cargo run --release -p fiberlut-wgpu --example gpu_bench [-- POINTS REPS]`
//!
//! For each table: POINTS (default 10^6) random (θi, θo, φ[, params]) evaluated by the
//! shader's `flut_eval_total` entry point (one dispatch, submit to completion, median of REPS
//! dispatches after one warm-up) and by `fiberlut::Material::eval` on one CPU thread (median
//! of REPS passes). On lavapipe the "GPU" is the CPU itself, emulated by LLVM-compiled
//! shaders on every core the driver uses (LP_NUM_THREADS, by default all of them).

use std::time::Instant;

use fiberlut::format::AxisRole;
use fiberlut::{AlignedBytes, Lod, Lut, Query};
use fiberlut_wgpu::{Evaluator, Gpu, GpuMaterial, GpuPoint};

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
        let batch = ev.batch(&gpu, &pts, Lod::FULL, false).expect("batch");
        ev.dispatch(&gpu, &gm, &batch, false).expect("warm-up");
        let gpu_ns = median(
            (0..reps)
                .map(|_| {
                    let t = Instant::now();
                    ev.dispatch(&gpu, &gm, &batch, false).expect("dispatch");
                    t.elapsed().as_secs_f64() * 1e9 / n as f64
                })
                .collect(),
        );
        let np = axes.len();
        let mut sink = 0.0f32;
        let cpu_ns = median(
            (0..reps)
                .map(|_| {
                    let t = Instant::now();
                    for p in &pts {
                        let q = Query {
                            params: &p.params[..np],
                            lod: Lod::FULL,
                        };
                        sink += m.eval(&q, p.theta_i, p.theta_o, p.phi).total.0[0];
                    }
                    t.elapsed().as_secs_f64() * 1e9 / n as f64
                })
                .collect(),
        );
        println!(
            "{name}: shader on {} {gpu_ns:.1} ns/eval; CPU runtime (1 thread) {cpu_ns:.1} ns/eval; \
             ratio {:.2} (checksum {sink:e})",
            gpu.adapter.get_info().name,
            gpu_ns / cpu_ns
        );
    }
}
