//! Runtime benchmarks (harness = false): `cargo bench -p fiberlut --bench runtime`.
//!
//! Every figure is a ratio against the f32 Chiang et al. 2016 near-field reference
//! (benches/reference/chiang16.rs) measured in the same run: the cases are timed in
//! interleaved rounds (each round times every case once over the same 4096 precomputed
//! pseudo-random inputs), and each case reports its median over the rounds. The lobe-form
//! cases run on the shipped default tables (luts/default/*.flut); the dense case on a
//! 32 θi × 32 θo × 33 φ table built here from analytic lobes. The load average is printed
//! first (`uptime`'s figures, from /proc/loadavg).

use std::hint::black_box;
use std::time::Instant;

use fiberlut::builder::{LobeNode, LutBuilder, MaterialSpec};
use fiberlut::format::Provenance;
use fiberlut::rng::SplitMix64;
use fiberlut::{AlignedBytes, Directions, Lut, Material, Query, Rgb};

#[path = "reference/chiang16.rs"]
mod chiang16;
use chiang16::Chiang16Ref;

const N: usize = 4096;
const ROUNDS: usize = 21;

/// Seed-like R/TT/TRT/residual lobes (β = 0.1, α = 2°) for the dense table.
fn lobes(ti: f64, phi: f64) -> [LobeNode; 4] {
    let (beta, a) = (0.1f64, -(2f64.to_radians()));
    let c2 = (phi / 2.0).cos();
    let s = ti.sin() - 2.0 * a.sin() * (c2 * a.cos() * ti.cos() + a.sin() * ti.sin());
    let hp = std::f64::consts::FRAC_PI_2;
    [
        LobeNode {
            n: Rgb::splat(0.25 * c2 * 0.05),
            theta_cone: -s.clamp(-1.0, 1.0).asin(),
            v: 2.0 * beta * beta * c2 * c2,
        },
        LobeNode {
            n: Rgb::new(0.3, 0.2, 0.1) * (8.0 * ((phi - std::f64::consts::PI).cos() - 1.0)).exp(),
            theta_cone: (-ti + 0.04).clamp(-hp, hp),
            v: 0.5 * beta * beta,
        },
        LobeNode {
            n: Rgb::new(0.05, 0.03, 0.01) * (3.0 * (phi.cos() - 1.0)).exp(),
            theta_cone: (-ti + 0.15).clamp(-hp, hp),
            v: 2.0 * beta * beta,
        },
        LobeNode {
            n: Rgb::new(0.02, 0.01, 0.005),
            theta_cone: 0.0,
            v: 30.0,
        },
    ]
}

/// One timed case: a closure that makes N calls and returns a sink value.
struct Case<'a> {
    name: String,
    run: Box<dyn FnMut() -> f32 + 'a>,
    ns: Vec<f64>,
}

fn case<'a>(name: impl Into<String>, run: impl FnMut() -> f32 + 'a) -> Case<'a> {
    Case {
        name: name.into(),
        run: Box::new(run),
        ns: Vec::new(),
    }
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn load(name: &str) -> AlignedBytes {
    let path = format!("{}/../luts/default/{name}.flut", env!("CARGO_MANIFEST_DIR"));
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    AlignedBytes::copy_from(&bytes)
}

/// Inputs: θi, θo uniform in sin, φ uniform, three sampling numbers.
fn inputs() -> Vec<[f32; 7]> {
    let mut r = SplitMix64::new(1);
    (0..N)
        .map(|_| {
            [
                (2.0 * r.next_f32() - 1.0).asin(),
                (2.0 * r.next_f32() - 1.0).asin(),
                std::f32::consts::PI * (2.0 * r.next_f32() - 1.0),
                r.next_f32(),
                r.next_f32(),
                r.next_f32(),
                r.next_f32(),
            ]
        })
        .collect()
}

fn lobe_cases<'a>(cases: &mut Vec<Case<'a>>, tag: &str, m: &'a Material<'a>, pts: &'a [[f32; 7]]) {
    let q = Query::FULL;
    cases.push(case(format!("{tag} eval"), move || {
        let mut s = 0.0;
        for p in pts {
            s += m.eval(&q, p[0], p[1], p[2]).total.0[0];
        }
        s
    }));
    cases.push(case(format!("{tag} pdf"), move || {
        let mut s = 0.0;
        for p in pts {
            s += m.pdf(&q, p[0], p[1], p[2]);
        }
        s
    }));
    cases.push(case(format!("{tag} sample"), move || {
        let mut s = 0.0;
        for p in pts {
            s += m
                .sample(&q, p[0], [p[3], p[4], p[5]])
                .map_or(0.0, |x| x.weight.0[0]);
        }
        s
    }));
}

fn main() {
    let loadavg = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "fiberlut runtime benchmarks: median of {ROUNDS} interleaved rounds of {N} calls, load average {}",
        loadavg.split_whitespace().take(3).collect::<Vec<_>>().join(" ")
    );

    // Reference: a pool of 1024 near-field instances at random offsets h, brown hair.
    let mut r = SplitMix64::new(7);
    let pool: Vec<Chiang16Ref> = (0..1024)
        .map(|_| {
            Chiang16Ref::new(
                1.98 * r.next_f32() - 0.99,
                1.55,
                [0.42, 0.75, 1.5],
                0.3,
                0.3,
                2f32.to_radians(),
            )
        })
        .collect();
    let pts = inputs();
    let soa: Vec<Vec<f32>> = (0..6).map(|c| pts.iter().map(|p| p[c]).collect()).collect();

    let shipped = ["blonde", "dark_brown", "light_fur", "red"];
    let files: Vec<AlignedBytes> = shipped.iter().map(|n| load(n)).collect();
    let luts: Vec<Lut> = files
        .iter()
        .map(|f| Lut::from_bytes(f.as_bytes()).unwrap())
        .collect();
    // The same tables with the f32 block copy made at load (`Lut::widen`).
    let wide: Vec<Lut> = luts
        .iter()
        .map(|l| {
            let mut w = l.clone();
            w.widen();
            w
        })
        .collect();

    let prov = Provenance {
        baker: "bench".into(),
        input_hash: String::new(),
    };
    let mut spec = MaterialSpec::new("bench", "seed-like");
    spec.theta_i.nodes = 32;
    spec.theta_o_nodes = 32;
    spec.phi_nodes = 33;
    let mut b = LutBuilder::new(prov);
    b.add_dense_material(&spec, |p| {
        lobes(p.theta_i, p.phi)
            .map(|l| l.n * fiberlut::longitudinal::mc(p.theta_o, l.theta_cone, l.v.max(1e-10)))
    })
    .unwrap();
    let dense_file = b.to_aligned().unwrap();
    let dlut = Lut::from_bytes(dense_file.as_bytes()).unwrap();
    let d = &dlut.materials()[0];

    let mut cases: Vec<Case> = Vec::new();
    let (pool, pts) = (&pool, &pts[..]);
    cases.push(case("reference Chiang16 f32 eval", move || {
        let mut s = 0.0;
        for (i, p) in pts.iter().enumerate() {
            s += pool[i & 1023].eval(p[0], p[1], p[2])[0];
        }
        s
    }));
    cases.push(case("reference Chiang16 f32 sample", move || {
        let mut s = 0.0;
        for (i, p) in pts.iter().enumerate() {
            s += pool[i & 1023]
                .sample(p[0], [p[3], p[4], p[5], p[6]])
                .map_or(0.0, |x| {
                    x.f[0] / x.pdf.max(1e-30) + 1e-9 * (x.theta_l + x.phi)
                });
        }
        s
    }));
    for (tag, set) in [("lobe", &luts), ("widened", &wide)] {
        for (name, lut) in shipped.iter().zip(set) {
            lobe_cases(
                &mut cases,
                &format!("{tag} {name}"),
                &lut.materials()[0],
                pts,
            );
        }
    }
    // Batch API on the first shipped table, the same inputs as SoA slices.
    let soa = &soa;
    let bname = shipped[0];
    for (tag, m0) in [
        ("lobe", &luts[0].materials()[0]),
        ("widened", &wide[0].materials()[0]),
    ] {
        cases.push(case(format!("{tag} {bname} eval_batch"), move || {
            let mut out = vec![Rgb::zero(); N];
            let d = Directions {
                theta_i: &soa[0],
                theta_o: &soa[1],
                phi: &soa[2],
            };
            m0.eval_batch(&Query::FULL, d, &mut out);
            out.iter().map(|x| x.0[0]).sum()
        }));
        cases.push(case(format!("{tag} {bname} pdf_batch"), move || {
            let mut out = vec![0.0f32; N];
            let d = Directions {
                theta_i: &soa[0],
                theta_o: &soa[1],
                phi: &soa[2],
            };
            m0.pdf_batch(&Query::FULL, d, &mut out);
            out.iter().sum()
        }));
        cases.push(case(format!("{tag} {bname} sample_batch"), move || {
            let mut out = vec![None; N];
            m0.sample_batch(&Query::FULL, &soa[0], [&soa[3], &soa[4], &soa[5]], &mut out);
            out.iter().map(|x| x.map_or(0.0, |s| s.weight.0[0])).sum()
        }));
    }
    let q = Query::FULL;
    cases.push(case("dense 32x32x33 eval", move || {
        let mut s = 0.0;
        for p in pts {
            s += d.eval(&q, p[0], p[1], p[2]).total.0[0];
        }
        s
    }));
    cases.push(case("dense 32x32x33 sample", move || {
        let mut s = 0.0;
        for p in pts {
            s += d
                .sample(&q, p[0], [p[3], p[4], p[5]])
                .map_or(0.0, |x| x.weight.0[0]);
        }
        s
    }));

    let mut sink = 0.0f32;
    for _ in 0..ROUNDS {
        for c in cases.iter_mut() {
            let t = Instant::now();
            sink += (c.run)();
            c.ns.push(t.elapsed().as_nanos() as f64 / N as f64);
        }
    }
    black_box(sink);

    let meds: Vec<f64> = cases.iter_mut().map(|c| median(&mut c.ns)).collect();
    let (ref_eval, ref_sample) = (meds[0], meds[1]);
    println!("{:<34} {:>10} {:>16}", "case", "ns/call", "ref / case");
    for (c, &t) in cases.iter().zip(&meds) {
        let is_sample = c.name.ends_with("sample") || c.name.ends_with("sample_batch");
        let reference = if is_sample { ref_sample } else { ref_eval };
        let against = if is_sample {
            "x (ref sample)"
        } else {
            "x (ref eval)"
        };
        println!(
            "{:<34} {:>10.1} {:>8.2} {against}",
            c.name,
            t,
            reference / t
        );
    }

    let t0 = Instant::now();
    let reps = 50;
    for _ in 0..reps {
        black_box(Lut::from_bytes(files[0].as_bytes()).unwrap().file_len());
    }
    println!(
        "load blonde.flut (checks + derived tables): {:.1} us",
        t0.elapsed().as_secs_f64() * 1e6 / reps as f64
    );
    println!(
        "table bytes: lobe blonde {}, dense {}; widened copy of blonde {} bytes",
        luts[0].materials()[0].table_bytes(),
        d.table_bytes(),
        luts[0].clone().widen()
    );
}
