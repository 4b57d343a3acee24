//! ns per `eval` (all lobes, RGB) of every analytic model and of a lobe-form table of deon14 at
//! the default resolution (eval, pdf and sample, through the runtime in f32), measured in one
//! run so that the ratios are meaningful.
//!
//! `cargo bench -p fiberlut-bake --bench models`. Each case evaluates the same 2048 random
//! configurations per repetition; the figure is the median over repetitions of the mean ns
//! per call (the machines are shared and noisy, so medians, not means, are reported).
use std::hint::black_box;
use std::time::Instant;

use fiberlut::rng::SplitMix64;
use fiberlut::Angles;
use fiberlut_bake::model::registry::{build, ModelKind, ModelOptions};
use fiberlut_bake::FiberParams;

/// Median, min and max over 15 repetitions of the mean ns per call of `f` over `n` inputs.
fn time(n: usize, mut f: impl FnMut(usize)) -> (f64, f64, f64) {
    let mut reps: Vec<f64> = (0..15)
        .map(|_| {
            let t = Instant::now();
            for i in 0..n {
                f(i);
            }
            t.elapsed().as_secs_f64() * 1e9 / n as f64
        })
        .collect();
    reps.sort_by(f64::total_cmp);
    (reps[reps.len() / 2], reps[0], reps[reps.len() - 1])
}

fn main() {
    let mut st = SplitMix64::new(7);
    let pts: Vec<Angles<f64>> = (0..2048)
        .map(|_| {
            let ti = (st.next_f64() * 2.0 - 1.0).asin();
            let to = (st.next_f64() * 2.0 - 1.0).asin();
            let phi = (st.next_f64() * 2.0 - 1.0) * std::f64::consts::PI;
            Angles {
                theta_i: ti,
                theta_o: to,
                phi,
            }
        })
        .collect();
    let params = FiberParams {
        sigma_a: fiberlut::Rgb::new(0.2, 0.4, 0.8),
        ..FiberParams::default()
    };
    let mut cases: Vec<(String, ModelKind, ModelOptions)> = ModelKind::ALL
        .into_iter()
        .map(|k| {
            (
                format!("{} far field", k.name()),
                k,
                ModelOptions::default(),
            )
        })
        .collect();
    cases.push((
        "chiang16 near field (h = 0.3)".into(),
        ModelKind::Chiang16,
        ModelOptions { h: Some(0.3) },
    ));
    println!(
        "{:<34}{:>14}{:>12}{:>12}",
        "model", "median ns", "min ns", "max ns"
    );
    for (label, kind, opt) in cases {
        let model = build(kind, &params, opt).expect("default parameters are valid");
        // Repetitions sized so that slow models still finish in a few seconds.
        let t0 = Instant::now();
        for a in &pts[..64] {
            black_box(model.eval(black_box(a)));
        }
        let per = t0.elapsed().as_secs_f64() / 64.0;
        let n_pts = ((0.05 / per) as usize).clamp(16, pts.len());
        let mut reps: Vec<f64> = (0..15)
            .map(|_| {
                let t = Instant::now();
                for a in &pts[..n_pts] {
                    black_box(model.eval(black_box(a)));
                }
                t.elapsed().as_secs_f64() * 1e9 / n_pts as f64
            })
            .collect();
        reps.sort_by(f64::total_cmp);
        println!(
            "{:<34}{:>14.1}{:>12.1}{:>12.1}",
            label,
            reps[reps.len() / 2],
            reps[0],
            reps[reps.len() - 1]
        );
    }

    // deon14 tables from the same parameters: the lobe form at the default resolution (the
    // runtime's goals) and both forms at 8 to 128 nodes per axis (run time against error;
    // `fiberlut report` measures their errors).
    let text = "[[material]]\nname = \"bench\"\nmodel = \"deon14\"\nsigma_a = [0.2, 0.4, 0.8]\n";
    let manifest = fiberlut_bake::bake::manifest::Manifest::parse(text, "bench.toml").unwrap();
    let job = &fiberlut_bake::bake::plan::plan(&manifest, text, "bench.toml").unwrap()[0];
    let p32: Vec<[f32; 3]> = pts
        .iter()
        .map(|a| [a.theta_i as f32, a.theta_o as f32, a.phi as f32])
        .collect();
    let us: Vec<[f32; 3]> = (0..pts.len())
        .map(|_| {
            [
                st.next_f64() as f32,
                st.next_f64() as f32,
                st.next_f64() as f32,
            ]
        })
        .collect();
    let n = pts.len();
    let q = fiberlut::Query::FULL;
    use fiberlut_bake::bake::manifest::Representation;
    let d = fiberlut_bake::bake::plan::DEFAULT_LOBE_RESOLUTION;
    let mut tables = vec![(Representation::Lobe, d.theta_i, d.phi, true)];
    tables.extend([8, 16, 32, 128].map(|k| (Representation::Lobe, k, k + 1, false)));
    tables.extend([8, 16, 32, 64, 128].map(|k| (Representation::Dense, k, k + 1, false)));
    for (repr, ti, phi, with_pdf) in tables {
        let mut job = job.clone();
        job.representation = repr;
        let (name, theta_o) = match repr {
            Representation::Lobe => (format!("lobe {ti}x{phi}"), 0),
            Representation::Dense => (format!("dense {ti}x{ti}x{phi}"), ti),
        };
        let res = fiberlut_bake::bake::types::Res {
            theta_i: ti,
            phi,
            theta_o,
        };
        let table = fiberlut_bake::bake::compute::compute(&job, res).unwrap();
        let bytes = fiberlut_bake::bake::table::build_flut(&table, "").unwrap();
        let lut = fiberlut::Lut::from_bytes(bytes.as_bytes()).unwrap();
        let mat = &lut.materials()[0];
        let (m, lo, hi) = time(n, |i| {
            black_box(mat.eval(&q, black_box(p32[i][0]), p32[i][1], p32[i][2]));
        });
        println!(
            "{:<34}{:>14.1}{:>12.1}{:>12.1}",
            format!("{name} eval ({} B)", mat.table_bytes()),
            m,
            lo,
            hi
        );
        if with_pdf {
            let (m, lo, hi) = time(n, |i| {
                black_box(mat.pdf(&q, black_box(p32[i][0]), p32[i][1], p32[i][2]));
            });
            println!(
                "{:<34}{:>14.1}{:>12.1}{:>12.1}",
                format!("{name} pdf"),
                m,
                lo,
                hi
            );
        }
        let (m, lo, hi) = time(n, |i| {
            black_box(mat.sample(&q, black_box(p32[i][0]), us[i]));
        });
        println!(
            "{:<34}{:>14.1}{:>12.1}{:>12.1}",
            format!("{name} sample"),
            m,
            lo,
            hi
        );
    }
}
