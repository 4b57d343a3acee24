//! The file format: round trip, metadata, corrupted and hostile files.

mod common;

use common::*;
use fiberlut::builder::{LobeNode, LutBuilder, MaterialSpec, NodePoint};
use fiberlut::format::HEADER_LEN;
use fiberlut::{AlignedBytes, LoadError, Lobe, LobeMask, Lut, Query, Rgb};

fn small_table() -> Vec<u8> {
    let mut spec = MaterialSpec::new("small", "analytic-test");
    spec.theta_i.nodes = 3;
    spec.phi_nodes = 3;
    spec.lobes = LobeMask::only(Lobe::R).with(Lobe::Tt);
    let m = TestModel::narrow();
    let mut b = LutBuilder::new(provenance());
    b.add_lobe_material(&spec, |p: &NodePoint| m.lobes(p.theta_i, p.phi, m.beta))
        .unwrap();
    b.to_bytes().unwrap()
}

fn load(bytes: &[u8]) -> Result<(), LoadError> {
    let a = AlignedBytes::copy_from(bytes);
    let lut = Lut::from_bytes(a.as_bytes())?;
    // Whatever loads must evaluate and sample without panicking.
    let q = Query::FULL;
    for m in lut.materials() {
        let e = m.eval(&q, 0.3, -0.2, 1.0);
        assert!(e.total.is_finite());
        let _ = m.sample(&q, 0.3, [0.5, 0.5, 0.5]);
        let _ = m.albedo(&q, -1.5);
    }
    Ok(())
}

#[test]
fn round_trip_metadata() {
    let bytes = small_table();
    load(&bytes).unwrap();
    let a = AlignedBytes::copy_from(&bytes);
    let lut = Lut::from_bytes(a.as_bytes()).unwrap();
    let m = &lut.materials()[0];
    assert_eq!(m.name(), "small");
    assert_eq!(m.meta().model, "analytic-test");
    assert_eq!(m.lobes(), LobeMask::only(Lobe::R).with(Lobe::Tt));
    assert_eq!(m.meta().axes.len(), 2);
    assert_eq!(lut.metadata().provenance.baker, "fiberlut tests");
    assert_eq!(lut.file_len(), bytes.len());
    assert_eq!(m.table_bytes(), 2 * 3 * 3 * 5 * 2);
    assert!(lut.material("small").is_some() && lut.material("nope").is_none());
    // Arrays are 64-byte aligned in the file.
    assert_eq!(field(&bytes, Field::PayloadOffset) % 64, 0);
}

#[test]
fn views_are_zero_copy() {
    // The material's values come from the buffer: changing the buffer (and fixing the
    // checksum) changes what eval returns.
    let bytes = small_table();
    let e0 = {
        let a = AlignedBytes::copy_from(&bytes);
        let lut = Lut::from_bytes(a.as_bytes()).unwrap();
        lut.materials()[0].eval(&Query::FULL, 0.0, 0.0, 0.0).total
    };
    let po = field(&bytes, Field::PayloadOffset);
    // Double N_R (f16 at element 0..3 of every record): set the sign-less exponent +1.
    let mut buf = bytes.clone();
    for rec in 0..9 {
        for c in 0..3 {
            let o = po + (rec * 5 + c) * 2;
            let v = half::f16::from_le_bytes([buf[o], buf[o + 1]]);
            let w = half::f16::from_f32(v.to_f32() * 2.0).to_le_bytes();
            buf[o] = w[0];
            buf[o + 1] = w[1];
        }
    }
    let ph = fnv1a64(&buf[po..]);
    set_field(&mut buf, Field::PayloadHash, ph);
    rehash_header(&mut buf);
    let a = AlignedBytes::copy_from(&buf);
    let lut = Lut::from_bytes(a.as_bytes()).unwrap();
    let e1 = lut.materials()[0].eval(&Query::FULL, 0.0, 0.0, 0.0).total;
    assert!(e1.mean() > e0.mean() * 1.2, "{e0:?} {e1:?}");
}

#[test]
fn every_truncation_fails() {
    let bytes = small_table();
    for n in 0..bytes.len() {
        let r = load(&bytes[..n]);
        assert!(r.is_err(), "truncation to {n} bytes loaded");
    }
    let mut longer = bytes.clone();
    longer.push(0);
    assert!(matches!(
        load(&longer),
        Err(LoadError::LengthMismatch { .. })
    ));
}

#[test]
fn every_bit_flip_fails() {
    let bytes = small_table();
    // Header, metadata and padding, and the payload too.
    for i in 0..bytes.len() {
        for bit in 0..8 {
            let mut b = bytes.clone();
            b[i] ^= 1 << bit;
            let r = load(&b);
            assert!(r.is_err(), "flip of byte {i} bit {bit} loaded");
            let msg = r.unwrap_err().to_string();
            assert!(!msg.is_empty());
        }
    }
}

#[test]
fn rehashed_mutations_never_panic() {
    // Hostile files with valid checksums: every metadata byte replaced by several values,
    // and payload values replaced by NaN, ∞, negatives and huge numbers. Each must either
    // load (and then evaluate without panicking) or give a LoadError.
    let bytes = small_table();
    let (mo, me) = (HEADER_LEN, HEADER_LEN + field(&bytes, Field::MetadataLen));
    let mut loaded = 0;
    let mut rejected = 0;
    for i in mo..me {
        for v in [
            0u8,
            1,
            2,
            0x7f,
            0x80,
            0xff,
            bytes[i] ^ 1,
            bytes[i].wrapping_add(1),
        ] {
            let mut b = bytes.clone();
            b[i] = v;
            rehash(&mut b);
            match load(&b) {
                Ok(()) => loaded += 1,
                Err(_) => rejected += 1,
            }
        }
    }
    let po = field(&bytes, Field::PayloadOffset);
    for i in (po..bytes.len()).step_by(2) {
        for v in [0x7e00u16, 0x7c00, 0xfc00, 0xbc00, 0x7bff, 0x0001] {
            let mut b = bytes.clone();
            b[i..i + 2].copy_from_slice(&v.to_le_bytes());
            rehash(&mut b);
            match load(&b) {
                Ok(()) => loaded += 1,
                Err(_) => rejected += 1,
            }
        }
    }
    assert!(
        rejected > 0 && loaded > 0,
        "loaded {loaded} rejected {rejected}"
    );
    eprintln!("rehashed mutations: {loaded} loaded, {rejected} rejected, none panicked");
}

#[test]
fn bad_values_are_rejected() {
    let bytes = small_table();
    let po = field(&bytes, Field::PayloadOffset);
    for (elem, v, what) in [
        (0usize, f32::NAN, "not finite"),
        (1, -1.0, "negative"),
        (3, 4.0, "cone offset"),
        (4, 2000.0, "sigma"),
    ] {
        let mut b = bytes.clone();
        let o = po + elem * 2;
        b[o..o + 2].copy_from_slice(&half::f16::from_f32(v).to_le_bytes());
        rehash(&mut b);
        let e = load(&b).unwrap_err();
        assert!(matches!(e, LoadError::BadValue { .. }), "{e}");
        assert!(e.to_string().contains(what), "{e}");
    }
}

#[test]
fn misaligned_buffer_is_an_error() {
    let bytes = small_table();
    let buf = AlignedBytes::copy_from(&[vec![0u8], bytes.clone()].concat());
    let e = Lut::from_bytes(&buf.as_bytes()[1..]).unwrap_err();
    assert!(matches!(e, LoadError::Misaligned { .. }), "{e}");
    assert!(e.to_string().contains("aligned"));
}

#[test]
fn builder_rejects_bad_values() {
    let spec = MaterialSpec::new("bad", "x");
    let mut b = LutBuilder::new(provenance());
    let r = b.add_lobe_material(&spec, |_| {
        [LobeNode {
            n: Rgb::new(-1.0, 0.0, 0.0),
            theta_cone: 0.0,
            v: 0.1,
        }; 4]
    });
    assert!(r.is_err());
    let r = b.add_dense_material(&spec, |_| [Rgb::new(f64::NAN, 0.0, 0.0); 4]);
    assert!(r.is_err());
    assert!(b.to_bytes().is_err(), "no materials");
}

#[test]
fn multi_material_file() {
    let m = TestModel::rough();
    let mut b = LutBuilder::new(provenance());
    let s1 = MaterialSpec::new("one", "analytic-test");
    let mut s2 = MaterialSpec::new("two", "analytic-test");
    s2.theta_o_nodes = 8;
    s2.theta_i.nodes = 4;
    s2.phi_nodes = 5;
    b.add_lobe_material(&s1, |p| m.lobes(p.theta_i, p.phi, m.beta))
        .unwrap();
    b.add_dense_material(&s2, |p| m.s(p.theta_i, p.theta_o, p.phi, m.beta))
        .unwrap();
    let a = b.to_aligned().unwrap();
    let lut = Lut::from_bytes(a.as_bytes()).unwrap();
    assert_eq!(lut.materials().len(), 2);
    assert_eq!(
        lut.materials()[1].representation(),
        fiberlut::Representation::Dense
    );
    let one = lut.material("one").unwrap();
    // 4 lobes × 64 θi × 65 φ × 5 channels × 2 bytes: 166,400 bytes (docs/performance.md
    // reports the trade-off of size with accuracy).
    assert_eq!(one.table_bytes(), 4 * 64 * 65 * 5 * 2);
    eprintln!(
        "default lobe-form material: {} bytes of table, file {} bytes",
        one.table_bytes(),
        lut.file_len()
    );
}

/// The committed fixture, embedded 64-byte aligned.
static GOLDEN: &[u8] = fiberlut::include_flut!("data/small.flut");

#[test]
fn writer_is_reproducible_and_include_flut_loads() {
    // The builder's bytes are a pure function of the spec and closure (no timestamps, no
    // hash-map order): they equal the committed fixture. Regenerate it after a deliberate
    // format change with FIBERLUT_BLESS=1 (and bump the format version).
    let bytes = small_table();
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    if std::env::var_os("FIBERLUT_BLESS").is_some() {
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("small.flut"), &bytes).unwrap();
        return;
    }
    assert!(
        bytes == GOLDEN,
        "builder output differs from tests/data/small.flut"
    );
    // include_flut! data is aligned, so it loads in place.
    assert_eq!(GOLDEN.as_ptr() as usize % 64, 0);
    let lut = Lut::from_bytes(GOLDEN).unwrap();
    assert_eq!(lut.materials()[0].name(), "small");
}

#[test]
fn overflowing_integrals_are_rejected() {
    // Finite f32 values whose φ integral overflows f32.
    let mut spec = MaterialSpec::new("big", "x");
    spec.dtype = fiberlut::format::Dtype::F32;
    spec.theta_i.nodes = 2;
    spec.phi_nodes = 3;
    spec.lobes = LobeMask::only(Lobe::R);
    let mut b = LutBuilder::new(provenance());
    b.add_lobe_material(&spec, |_| {
        [LobeNode {
            n: Rgb::splat(3.0e38),
            theta_cone: 0.0,
            v: 0.1,
        }; 4]
    })
    .unwrap();
    match b.to_bytes() {
        Err(fiberlut::builder::BuildError::Verify(e)) => {
            assert!(e.to_string().contains("overflow"), "{e}")
        }
        other => panic!("expected a verify error, got {other:?}"),
    }
}
