//! Monte Carlo throughput: paths/s at β = 0.1, σa = 0, θi = 30° (alpha = 2°, η = 1.55, the
//! CLI's default bins), on one thread and on all threads; the median of several repetitions.
//!
//! `cargo bench -p fiberlut-bake --bench mc` (env `MC_BENCH_PATHS`, `MC_BENCH_REPS` to resize).

use std::time::Instant;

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
        beta: 0.1,
        ..FiberParams::default()
    };
    let cfg = McConfig::new(30f64.to_radians(), params, paths);
    let all = std::thread::available_parallelism().map_or(1, |n| n.get());
    for threads in [1, all] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("thread pool");
        // One warm-up run, then the timed repetitions.
        pool.install(|| simulate(&cfg, &|_| {}).expect("valid"));
        let rates: Vec<f64> = (0..reps)
            .map(|_| {
                let t = Instant::now();
                let r = pool.install(|| simulate(&cfg, &|_| {}).expect("valid"));
                let s = t.elapsed().as_secs_f64();
                std::hint::black_box(r);
                paths as f64 / s
            })
            .collect();
        let m = median(rates.clone());
        println!(
            "mc beta=0.1 theta_i=30 sigma_a=0: {threads:>2} thread(s): median {:.3} M paths/s ({:.3} M paths/s per thread), {} paths x {} reps, min {:.3} max {:.3}",
            m / 1e6,
            m / 1e6 / threads as f64,
            paths,
            reps,
            rates.iter().cloned().fold(f64::INFINITY, f64::min) / 1e6,
            rates.iter().cloned().fold(0.0, f64::max) / 1e6,
        );
    }
}
