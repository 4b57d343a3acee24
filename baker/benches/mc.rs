//! Monte Carlo throughput: paths/s at β = 0.3, σa = 0, θi = 30° (η = 1.55 and alpha of
//! `FiberParams::default()`, the CLI's default bins), multiple scattering on the microsurface
//! (the default) against single scattering in the same run, on one thread and on all threads;
//! the median of several repetitions, the two modes interleaved repetition by repetition so
//! that both see the same machine load.
//!
//! `cargo bench -p fiberlut-bake --bench mc` (env `MC_BENCH_PATHS`, `MC_BENCH_REPS` to resize).

use std::time::Instant;

use fiberlut_bake::mc::path::Scattering;
use fiberlut_bake::mc::{simulate, McConfig};
use fiberlut_bake::FiberParams;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let env = |k: &str, d: u64| {
        std::env::var(k)
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(d)
    };
    let paths = env("MC_BENCH_PATHS", 1_000_000);
    let reps = env("MC_BENCH_REPS", 5) as usize;
    let params = FiberParams {
        beta: 0.3,
        ..FiberParams::default()
    };
    let modes = [Scattering::Multiple, Scattering::Single];
    let all = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut thread_counts = vec![1];
    if all > 1 {
        thread_counts.push(all);
    }
    for threads in thread_counts {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("thread pool");
        let cfgs = modes.map(|scattering| McConfig {
            scattering,
            ..McConfig::new(30f64.to_radians(), params, paths)
        });
        // One warm-up run per mode, then the timed repetitions, interleaved.
        for cfg in &cfgs {
            pool.install(|| simulate(cfg, &|_| {}).expect("valid"));
        }
        let mut rates = [Vec::new(), Vec::new()];
        for _ in 0..reps {
            for (cfg, r) in cfgs.iter().zip(rates.iter_mut()) {
                let t = Instant::now();
                let res = pool.install(|| simulate(cfg, &|_| {}).expect("valid"));
                let s = t.elapsed().as_secs_f64();
                std::hint::black_box(res);
                r.push(paths as f64 / s);
            }
        }
        let med = rates.clone().map(median);
        for (k, mode) in modes.iter().enumerate() {
            let r = &rates[k];
            println!(
                "mc beta=0.3 theta_i=30 sigma_a=0 scattering={:<8}: {threads:>2} thread(s): median {:.3} M paths/s ({:.3} M paths/s per thread), {} paths x {} reps, min {:.3} max {:.3}",
                mode.name(),
                med[k] / 1e6,
                med[k] / 1e6 / threads as f64,
                paths,
                reps,
                r.iter().cloned().fold(f64::INFINITY, f64::min) / 1e6,
                r.iter().cloned().fold(0.0, f64::max) / 1e6,
            );
        }
        println!(
            "  multiple / single throughput ratio ({threads} thread(s)): {:.3}",
            med[0] / med[1]
        );
    }
}
