//! The batch API gives bit-identical results to the single-query calls: lobe and dense
//! forms, f16 and f32 storage, a parameter axis, LOD masks and blur, non-finite inputs, and
//! batch lengths that are not multiples of the internal block.

mod common;

use common::*;
use fiberlut::{Directions, LobeMask, Lod, Lut, Material, Query, Rgb};

fn inputs(n: usize, seed: u64) -> [Vec<f32>; 6] {
    let mut r = Rng(seed);
    let mut v: [Vec<f32>; 6] = Default::default();
    for k in 0..n {
        let pi = std::f32::consts::PI;
        let mut x = [
            (r.f32() - 0.5) * pi,
            (r.f32() - 0.5) * pi,
            (r.f32() - 0.5) * 2.0 * pi,
            r.f32(),
            r.f32(),
            r.f32(),
        ];
        if k % 37 == 5 {
            x[k % 3] = f32::NAN;
        }
        if k % 41 == 7 {
            x[2] = 7.5; // wrapped
        }
        for (c, xc) in v.iter_mut().zip(x) {
            c.push(xc);
        }
    }
    v
}

fn check(m: &Material, q: &Query, n: usize) {
    let [ti, to, phi, u0, u1, u2] = inputs(n, 99 + n as u64);
    let d = Directions {
        theta_i: &ti,
        theta_o: &to,
        phi: &phi,
    };
    let mut e = vec![Rgb::zero(); n];
    let mut p = vec![0.0f32; n];
    let mut s = vec![None; n];
    assert_eq!(m.eval_batch(q, d, &mut e), n);
    assert_eq!(m.pdf_batch(q, d, &mut p), n);
    assert_eq!(m.sample_batch(q, &ti, [&u0, &u1, &u2], &mut s), n);
    for k in 0..n {
        let one = m.eval(q, ti[k], to[k], phi[k]).total;
        assert_eq!(
            e[k].0.map(f32::to_bits),
            one.0.map(f32::to_bits),
            "eval {k}"
        );
        let one = m.pdf(q, ti[k], to[k], phi[k]);
        assert_eq!(p[k].to_bits(), one.to_bits(), "pdf {k}");
        let one = m.sample(q, ti[k], [u0[k], u1[k], u2[k]]);
        assert_eq!(format!("{:?}", s[k]), format!("{one:?}"), "sample {k}");
    }
}

#[test]
fn batch_matches_single_queries_bit_for_bit() {
    let tables = [
        lobe_table("a", TestModel::narrow()),
        lobe_table_linear_partial(TestModel::rough()),
        lobe_table_beta_axis(TestModel::rough()),
        dense_table(TestModel::rough(), true, true),
    ];
    let blur = Lod {
        lobes: LobeMask::only(fiberlut::Lobe::R).with(fiberlut::Lobe::Trt),
        blur: 0.05,
    };
    for t in &tables {
        let lut = Lut::from_bytes(t.as_bytes()).unwrap();
        let m = &lut.materials()[0];
        for lod in [Lod::FULL, blur] {
            for params in [&[][..], &[0.2f32][..]] {
                let q = Query { params, lod };
                for n in [1, 7, 8, 61] {
                    check(m, &q, n);
                }
            }
        }
    }
}

#[test]
fn batch_stops_at_the_shortest_slice() {
    let t = lobe_table("a", TestModel::narrow());
    let lut = Lut::from_bytes(t.as_bytes()).unwrap();
    let m = &lut.materials()[0];
    let x = [0.1f32; 10];
    let d = Directions {
        theta_i: &x,
        theta_o: &x[..4],
        phi: &x,
    };
    let mut out = [Rgb::splat(-1.0); 10];
    assert_eq!(m.eval_batch(&Query::FULL, d, &mut out), 4);
    assert!(out[3].0[0] >= 0.0 && out[4].0[0] == -1.0);
}
