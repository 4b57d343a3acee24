//! Runtime benchmarks (harness = false): `cargo bench -p fiberlut --bench runtime`.
//!
//! Each figure is the median over 21 batches of the time per call; inputs are precomputed
//! pseudo-random (θi, θo, φ, u) so the loop measures the call, not the generator.

use std::hint::black_box;
use std::time::Instant;

use fiberlut::builder::{LobeNode, LutBuilder, MaterialSpec};
use fiberlut::format::Provenance;
use fiberlut::{Lut, Query, Rgb};

struct Rng(u64);
impl Rng {
    fn f32(&mut self) -> f32 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 40) as f32 / 16_777_216.0
    }
}

/// Seed-like R/TT/TRT/residual lobes (β = 0.1, α = 2°).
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

fn median_ns(iters: usize, mut f: impl FnMut() -> f32) -> f64 {
    let mut t = Vec::new();
    let mut sink = 0.0f32;
    for _ in 0..21 {
        let s = Instant::now();
        for _ in 0..iters {
            sink += f();
        }
        t.push(s.elapsed().as_nanos() as f64 / iters as f64);
    }
    black_box(sink);
    t.sort_by(f64::total_cmp);
    t[10]
}

fn main() {
    let prov = Provenance {
        baker: "bench".into(),
        input_hash: String::new(),
    };
    let spec = MaterialSpec::new("bench", "seed-like");
    let mut b = LutBuilder::new(prov.clone());
    b.add_lobe_material(&spec, |p| lobes(p.theta_i, p.phi))
        .unwrap();
    let lobe_file = b.to_aligned().unwrap();
    let mut b = LutBuilder::new(prov);
    b.add_dense_material(&spec, |p| {
        lobes(p.theta_i, p.phi)
            .map(|l| l.n * fiberlut::longitudinal::mc(p.theta_o, l.theta_cone, l.v.max(1e-10)))
    })
    .unwrap();
    let dense_file = b.to_aligned().unwrap();

    let lut = Lut::from_bytes(lobe_file.as_bytes()).unwrap();
    let dlut = Lut::from_bytes(dense_file.as_bytes()).unwrap();
    let (m, d) = (&lut.materials()[0], &dlut.materials()[0]);
    let q = Query::FULL;

    let n = 4096;
    let mut r = Rng(1);
    let pts: Vec<[f32; 6]> = (0..n)
        .map(|_| {
            [
                (2.0 * r.f32() - 1.0).asin(),
                (2.0 * r.f32() - 1.0).asin(),
                std::f32::consts::PI * (2.0 * r.f32() - 1.0),
                r.f32(),
                r.f32(),
                r.f32(),
            ]
        })
        .collect();
    let mut i = 0usize;
    let mut next = || {
        i = (i + 1) % n;
        pts[i]
    };

    println!("fiberlut runtime benchmarks (median of 21 batches)");
    println!(
        "table bytes, lobe form, default resolution (4 lobes x 32 theta_i x 33 phi x 5 ch, f16): {}",
        m.table_bytes()
    );
    println!("file bytes, lobe form: {}", lut.file_len());
    println!(
        "table bytes, dense form, default resolution (4 x 32 x 32 x 33 x 3 ch, f16): {}",
        d.table_bytes()
    );
    let t = median_ns(20_000, || {
        let p = next();
        m.eval(&q, p[0], p[1], p[2]).total.0[0]
    });
    println!("lobe eval (all lobes, RGB):   {t:8.1} ns/call");
    let t = median_ns(20_000, || {
        let p = next();
        m.pdf(&q, p[0], p[1], p[2])
    });
    println!("lobe pdf:                     {t:8.1} ns/call");
    let t = median_ns(20_000, || {
        let p = next();
        m.sample(&q, p[0], [p[3], p[4], p[5]])
            .map_or(0.0, |s| s.weight.0[0])
    });
    println!("lobe sample (incl. eval+pdf): {t:8.1} ns/call");
    let t = median_ns(20_000, || {
        let p = next();
        d.eval(&q, p[0], p[1], p[2]).total.0[0]
    });
    println!("dense eval (all lobes, RGB):  {t:8.1} ns/call");
    let t = median_ns(20_000, || {
        let p = next();
        d.sample(&q, p[0], [p[3], p[4], p[5]])
            .map_or(0.0, |s| s.weight.0[0])
    });
    println!("dense sample:                 {t:8.1} ns/call");
    let t = median_ns(200, || {
        Lut::from_bytes(lobe_file.as_bytes()).unwrap().file_len() as f32
    });
    println!("load lobe file (checks+derive): {:8.1} us", t / 1000.0);
    let t = median_ns(20, || {
        Lut::from_bytes(dense_file.as_bytes()).unwrap().file_len() as f32
    });
    println!("load dense file (checks+derive): {:8.1} us", t / 1000.0);
}
