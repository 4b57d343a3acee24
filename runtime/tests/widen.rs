//! A widened material (`Material::widen`, the f32 block copy) gives bit-identical results to
//! the same material read in place: eval, pdf, sample, lobe shapes and the batch calls, for
//! RGB and grey records, f16 and f32 storage, a parameter axis, LOD masks and blur, and the
//! shipped tables.

mod common;

use common::*;
use fiberlut::{Directions, Lobe, LobeMask, Lod, Lut, Material, Query, Rgb};

fn bits(c: Rgb) -> [u32; 3] {
    c.0.map(f32::to_bits)
}

/// Every query result of `a` (in place) and `b` (widened) agrees bit for bit on `n` random
/// queries, some of them non-finite or outside the table's θi range.
fn same(a: &Material, b: &Material, q: &Query, n: usize, seed: u64) {
    let pi = std::f32::consts::PI;
    let mut r = Rng(seed);
    let (mut ti, mut to, mut phi) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..n {
        let mut x = [
            (r.f32() - 0.5) * 3.3,
            (r.f32() - 0.5) * pi,
            (r.f32() - 0.5) * 7.0,
        ];
        if k % 29 == 3 {
            x[k % 3] = f32::INFINITY;
        }
        ti.push(x[0]);
        to.push(x[1]);
        phi.push(x[2]);
        let u = r.u3();
        assert_eq!(
            bits(a.eval(q, x[0], x[1], x[2]).total),
            bits(b.eval(q, x[0], x[1], x[2]).total),
            "eval at {x:?}"
        );
        let ea = a.eval(q, x[0], x[1], x[2]);
        let eb = b.eval(q, x[0], x[1], x[2]);
        for l in 0..4 {
            assert_eq!(bits(ea.lobes[l]), bits(eb.lobes[l]), "lobe {l} at {x:?}");
        }
        assert_eq!(
            a.pdf(q, x[0], x[1], x[2]).to_bits(),
            b.pdf(q, x[0], x[1], x[2]).to_bits(),
            "pdf at {x:?}"
        );
        assert_eq!(
            format!("{:?}", a.sample(q, x[0], u)),
            format!("{:?}", b.sample(q, x[0], u)),
            "sample at θi {} u {u:?}",
            x[0]
        );
        assert_eq!(
            format!("{:?}", a.lobe_shapes(q, x[0], x[2])),
            format!("{:?}", b.lobe_shapes(q, x[0], x[2])),
            "lobe shapes at {x:?}"
        );
    }
    let d = Directions {
        theta_i: &ti,
        theta_o: &to,
        phi: &phi,
    };
    let (mut ea, mut eb) = (vec![Rgb::zero(); n], vec![Rgb::zero(); n]);
    a.eval_batch(q, d, &mut ea);
    b.eval_batch(q, d, &mut eb);
    let (mut pa, mut pb) = (vec![0.0f32; n], vec![0.0f32; n]);
    a.pdf_batch(q, d, &mut pa);
    b.pdf_batch(q, d, &mut pb);
    for k in 0..n {
        assert_eq!(bits(ea[k]), bits(eb[k]), "eval_batch {k}");
        assert_eq!(pa[k].to_bits(), pb[k].to_bits(), "pdf_batch {k}");
    }
}

fn check_table(bytes: &[u8], seed: u64) {
    let lut = Lut::from_bytes(bytes).unwrap();
    let mut wide = lut.clone();
    let added = wide.widen();
    for (a, b) in lut.materials().iter().zip(wide.materials()) {
        assert!(!a.is_widened());
        assert_eq!(
            b.is_widened(),
            a.representation() == fiberlut::Representation::Lobe
        );
        let blur = Lod {
            lobes: LobeMask::only(Lobe::R).with(Lobe::Trt),
            blur: 0.05,
        };
        for lod in [Lod::FULL, blur] {
            for params in [&[][..], &[0.2f32][..]] {
                same(a, b, &Query { params, lod }, 300, seed);
            }
        }
    }
    // A second widen allocates nothing.
    assert_eq!(wide.widen(), 0);
    if lut.materials()[0].representation() == fiberlut::Representation::Lobe {
        assert!(added > 0);
    }
}

#[test]
fn widened_tables_match_in_place_bit_for_bit() {
    let grey = TestModel {
        sigma_a: [0.3; 3],
        ..TestModel::rough()
    };
    let tables = [
        lobe_table("a", TestModel::narrow()),
        lobe_table("grey", grey),
        lobe_table_linear_partial(TestModel::rough()),
        lobe_table_beta_axis(TestModel::rough()),
        lobe_table_beta_axis(grey),
        dense_table(TestModel::rough(), true, true),
    ];
    let mut greys = 0;
    for (i, t) in tables.iter().enumerate() {
        let lut = Lut::from_bytes(t.as_bytes()).unwrap();
        greys += (lut.materials()[0].meta().color_channels == 1) as usize;
        check_table(t.as_bytes(), 7 + i as u64);
    }
    assert!(greys >= 2, "the grey records are covered");
}

#[test]
fn widened_shipped_tables_match_in_place_bit_for_bit() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../luts/default");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let path = e.unwrap().path();
        if path.extension().is_some_and(|x| x == "flut") {
            let bytes = fiberlut::AlignedBytes::copy_from(&std::fs::read(&path).unwrap());
            check_table(bytes.as_bytes(), 100 + n);
            n += 1;
        }
    }
    assert!(n >= 4, "shipped tables in {}", dir.display());
}
