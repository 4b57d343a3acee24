//! Measures the per-node and per-path costs behind the shard balancer's cost constants
//! (`bake::compute::units`, docs/distributed.md): one thread, medians of five timings each.
//! `cargo run --release -p fiberlut-bake --example unit_costs`.
use std::time::Instant;

use fiberlut::Angles;
use fiberlut_bake::bake::compute::moments::lobe_form;
use fiberlut_bake::mc::{simulate, McConfig};
use fiberlut_bake::model::registry::{build, ModelKind, ModelOptions};
use fiberlut_bake::FiberParams;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a pool");
    let p = FiberParams {
        beta: 0.2,
        ..FiberParams::default()
    };
    let thetas: Vec<f64> = (0..8).map(|i| -1.4 + 2.8 * i as f64 / 7.0).collect();
    let phis: Vec<f64> = (0..9)
        .map(|j| core::f64::consts::PI * j as f64 / 8.0)
        .collect();
    println!("model        lobe node (us)   dense node (us)");
    for kind in ModelKind::ALL {
        let m = build(kind, &p, ModelOptions::default()).expect("valid");
        let lobe = median(
            (0..5)
                .map(|_| {
                    let t0 = Instant::now();
                    for &t in &thetas {
                        for &f in &phis {
                            std::hint::black_box(lobe_form(m.as_ref(), t, f));
                        }
                    }
                    t0.elapsed().as_secs_f64() / (thetas.len() * phis.len()) as f64
                })
                .collect(),
        );
        let dense = median(
            (0..5)
                .map(|_| {
                    let t0 = Instant::now();
                    for &t in &thetas {
                        for &o in &thetas {
                            for &f in &phis {
                                std::hint::black_box(m.eval(&Angles {
                                    theta_i: t,
                                    theta_o: o,
                                    phi: f,
                                }));
                            }
                        }
                    }
                    t0.elapsed().as_secs_f64() / (thetas.len().pow(2) * phis.len()) as f64
                })
                .collect(),
        );
        println!(
            "{:<12} {:>14.1} {:>17.2}",
            kind.name(),
            lobe * 1e6,
            dense * 1e6
        );
    }
    let paths = 200_000;
    let per_path = median(
        (0..5)
            .map(|_| {
                let cfg = McConfig::new(0.3, p, paths);
                let t0 = Instant::now();
                pool.install(|| simulate(&cfg, &|_| {}).expect("valid"));
                t0.elapsed().as_secs_f64() / paths as f64
            })
            .collect(),
    );
    println!("mc path (us): {:.3}", per_path * 1e6);
}
