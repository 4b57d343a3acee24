//! The corrupted-file suite: every case must give a `LoadError` whose
//! message names the problem, and none may panic. format.rs holds the original truncation,
//! bit-flip and hostile-edit tests; this file checks that each error *names* its cause, adds
//! absurd declared sizes, a future version and wrong magic with valid checksums, and prints
//! the tallies recorded in docs/reliability.md. alloc.rs bounds the memory of the same files.

mod common;

use common::*;
use fiberlut::format::HEADER_LEN;
use fiberlut::{AlignedBytes, LoadError, Lut, Query};

fn load(bytes: &[u8]) -> Result<(), LoadError> {
    let a = AlignedBytes::copy_from(bytes);
    let lut = Lut::from_bytes(a.as_bytes())?;
    for m in lut.materials() {
        assert!(m.eval(&Query::FULL, 0.2, 0.1, 1.0).total.is_finite());
    }
    Ok(())
}

/// Tally of one family of corrupted files.
struct Tally {
    name: &'static str,
    tried: usize,
    named: usize,
    wrong: Vec<String>,
}

impl Tally {
    fn new(name: &'static str) -> Tally {
        Tally {
            name,
            tried: 0,
            named: 0,
            wrong: Vec::new(),
        }
    }
    /// The file must fail with a message containing `expect`.
    fn check(&mut self, what: &str, bytes: &[u8], expect: &str) {
        self.tried += 1;
        match load(bytes) {
            Ok(()) => self.wrong.push(format!("{what}: loaded")),
            Err(e) if e.to_string().contains(expect) => self.named += 1,
            Err(e) => self
                .wrong
                .push(format!("{what}: '{e}' does not name '{expect}'")),
        }
    }
    fn finish(self) {
        eprintln!(
            "corrupted files, {}: {} tried, {} rejected with a named error",
            self.name, self.tried, self.named
        );
        assert!(
            self.wrong.is_empty(),
            "{}: {} of {} wrong, first: {:?}",
            self.name,
            self.wrong.len(),
            self.tried,
            &self.wrong[..self.wrong.len().min(5)]
        );
    }
}

#[test]
fn truncations_name_the_truncation() {
    let (_, _, bytes) = small_parts();
    let mut t = Tally::new("truncation at every byte offset");
    for n in 0..bytes.len() {
        let expect = if n < HEADER_LEN {
            "too short"
        } else {
            "truncated"
        };
        t.check(&format!("{n} bytes"), &bytes[..n], expect);
    }
    t.finish();
}

#[test]
fn header_and_metadata_flips_name_their_part() {
    let (_, _, bytes) = small_parts();
    let md_end = HEADER_LEN + field(&bytes, Field::MetadataLen);
    let mut t = Tally::new("single-bit flips of header, metadata and padding");
    for i in 0..field(&bytes, Field::PayloadOffset) {
        let expect = match i {
            0..8 => "bad magic",
            8..HEADER_LEN => "header checksum",
            _ if i < md_end => "metadata checksum",
            _ => "padding",
        };
        for bit in 0..8 {
            let mut b = bytes.clone();
            b[i] ^= 1 << bit;
            t.check(&format!("byte {i} bit {bit}"), &b, expect);
        }
    }
    t.finish();
}

#[test]
fn random_payload_flips_are_caught_by_the_checksum() {
    let (_, _, bytes) = small_parts();
    let po = field(&bytes, Field::PayloadOffset);
    let mut rng = Rng(0xf1a9);
    let mut t = Tally::new("random payload flips (1 to 8 bits)");
    for k in 0..4000 {
        let mut b = bytes.clone();
        let flips = 1 + (rng.next_u64() % 8) as usize;
        for _ in 0..flips {
            let i = po + (rng.next_u64() as usize) % (bytes.len() - po);
            b[i] ^= 1 << (rng.next_u64() % 8);
        }
        if b == bytes {
            continue; // two flips cancelled
        }
        t.check(&format!("case {k}"), &b, "payload checksum");
    }
    t.finish();
}

/// Header files with valid checksums: wrong magic, future version, endianness, absurd sizes.
#[test]
fn hostile_headers_name_the_field() {
    let (_, _, bytes) = small_parts();
    let mut t = Tally::new("hostile headers with valid checksums");
    let edit = |f: &dyn Fn(&mut Vec<u8>)| {
        let mut b = bytes.clone();
        f(&mut b);
        rehash_header(&mut b);
        b
    };
    let put32 = |b: &mut Vec<u8>, o: usize, v: u32| b[o..o + 4].copy_from_slice(&v.to_le_bytes());
    let put64 = |b: &mut Vec<u8>, o: usize, v: u64| b[o..o + 8].copy_from_slice(&v.to_le_bytes());
    t.check(
        "wrong magic",
        &edit(&|b| b[..8].copy_from_slice(b"FIBERLUX")),
        "bad magic",
    );
    t.check(
        "magic of another format",
        &edit(&|b| b[..8].copy_from_slice(b"\x76\x2f\x31\x01\x02\0\0\0")),
        "bad magic",
    );
    for v in [0u32, 2, 3, 255, u32::MAX] {
        t.check(
            &format!("version {v}"),
            &edit(&|b| put32(b, 8, v)),
            &format!("unsupported format version {v}"),
        );
    }
    t.check(
        "big-endian tag",
        &edit(&|b| b[12..16].copy_from_slice(&0x0A0B_0C0Du32.to_be_bytes())),
        "endianness",
    );
    t.check(
        "header length 81",
        &edit(&|b| put32(b, 16, 81)),
        "header length",
    );
    for n in [0u32, 4097, u32::MAX] {
        t.check(
            &format!("material count {n}"),
            &edit(&|b| put32(b, 20, n)),
            "material count",
        );
    }
    for (what, off, v, expect) in [
        (
            "metadata offset 2^40",
            24,
            1u64 << 40,
            "metadata does not start",
        ),
        ("metadata length 2^40", 32, 1 << 40, "metadata length"),
        ("metadata length 0", 32, 0, "metadata length"),
        ("metadata length u64::MAX", 32, u64::MAX, "metadata length"),
        ("payload offset 2^40", 40, 1 << 40, "payload offset"),
        ("payload offset u64::MAX", 40, u64::MAX, "payload offset"),
        ("payload length 2^40", 48, 1 << 40, "truncated"),
        ("payload length u64::MAX", 48, u64::MAX, "truncated"),
    ] {
        t.check(what, &edit(&|b| put64(b, off, v)), expect);
    }
    t.finish();
}

/// Metadata edits re-encoded with valid checksums: absurd axis and array sizes, bad enums,
/// inconsistent counts, non-finite bounds.
#[test]
fn hostile_metadata_names_the_problem() {
    use fiberlut::format::{Dtype, Metadata, Representation};
    let (meta, payload, _) = small_parts();
    let mut t = Tally::new("re-encoded hostile metadata");
    let mut case = |what: &str, f: &dyn Fn(&mut Metadata), expect: &str| {
        let mut m = meta.clone();
        f(&mut m);
        t.check(what, &rebuild(&m, &payload), expect);
    };
    for n in [0u32, 1 << 17, u32::MAX] {
        case(
            &format!("phi axis of {n} nodes"),
            &|m| m.materials[0].axes.last_mut().unwrap().nodes = n,
            "axis node count",
        );
        case(
            &format!("theta_i axis of {n} nodes"),
            &|m| m.materials[0].axes[0].nodes = n,
            "axis node count",
        );
    }
    // 2^16 nodes is allowed per axis; with the other axes the table no longer matches.
    case(
        "phi axis of 2^16 nodes",
        &|m| m.materials[0].axes.last_mut().unwrap().nodes = 1 << 16,
        "array length does not match",
    );
    for len in [1u64 << 40, u64::MAX, 0] {
        case(
            &format!("array length {len}"),
            &|m| m.materials[0].array.len = len,
            "array length does not match",
        );
    }
    for off in [1u64 << 40, u64::MAX - 63, 64] {
        case(
            &format!("array offset {off}"),
            &|m| m.materials[0].array.offset = off,
            "array",
        );
    }
    case(
        "array offset 3",
        &|m| m.materials[0].array.offset = 3,
        "multiple of 64",
    );
    case(
        "dtype f32 over f16 data",
        &|m| m.materials[0].array.dtype = Dtype::F32,
        "array",
    );
    case(
        "dense representation over lobe data",
        &|m| m.materials[0].representation = Representation::Dense,
        "axes",
    );
    case("no lobes", &|m| m.materials[0].lobes.clear(), "lobes");
    case(
        "lobe index 9",
        &|m| m.materials[0].lobes = vec![0, 9],
        "lobe",
    );
    case(
        "lobes not increasing",
        &|m| m.materials[0].lobes = vec![1, 0],
        "lobe",
    );
    case(
        "2 colour channels",
        &|m| m.materials[0].color_channels = 2,
        "color_channels",
    );
    case("no axes", &|m| m.materials[0].axes.clear(), "axes");
    case(
        "NaN axis bound",
        &|m| m.materials[0].axes[0].lo = f64::NAN,
        "axis bounds must be finite",
    );
    case(
        "infinite axis bound",
        &|m| m.materials[0].axes[0].hi = f64::INFINITY,
        "axis bounds must be finite",
    );
    case(
        "reversed axis",
        &|m| {
            let a = &mut m.materials[0].axes[0];
            core::mem::swap(&mut a.lo, &mut a.hi);
        },
        "lo < hi",
    );
    case(
        "theta_i axis beyond 90 degrees",
        &|m| m.materials[0].axes[0].hi = 2.0,
        "theta_i axis",
    );
    case(
        "phi axis over [0, 2pi]",
        &|m| m.materials[0].axes.last_mut().unwrap().hi = 6.3,
        "phi axis",
    );
    case(
        "two materials declared, one stored",
        &|m| {
            let x = m.materials[0].clone();
            m.materials.push(x);
            m.materials[1].array.offset = 1 << 30;
        },
        "array",
    );
    case("no materials", &|m| m.materials.clear(), "material count");
    t.finish();
}

/// Stored values outside their range, with valid checksums: NaN, ±∞, negative N, cone
/// offsets and widths out of range (f16 payload elements; record = N r, g, b, cone, σ).
#[test]
fn bad_table_values_name_the_value() {
    let (meta, payload, _) = small_parts();
    let mut t = Tally::new("NaN, infinite and negative table values");
    // Elements of the array (the payload may end in alignment padding, which holds no value).
    let n = meta.materials[0].array.len as usize;
    assert_eq!(meta.materials[0].array.offset, 0);
    let mut rng = Rng(7);
    for k in 0..200 {
        let rec = (rng.next_u64() as usize) % (n / 5);
        let (field, v, expect) = match k % 7 {
            0 => (rng.next_u64() as usize % 5, f32::NAN, "not finite"),
            1 => (rng.next_u64() as usize % 5, f32::INFINITY, "not finite"),
            2 => (rng.next_u64() as usize % 5, f32::NEG_INFINITY, "not finite"),
            3 => (rng.next_u64() as usize % 3, -1.0, "negative"),
            4 => (rng.next_u64() as usize % 3, -6.0e-8, "negative"),
            5 => (3, 4.0, "cone offset"),
            _ => (4, -0.5, "sigma"),
        };
        let i = (rec * 5 + field) * 2;
        let mut p = payload.clone();
        p[i..i + 2].copy_from_slice(&half::f16::from_f32(v).to_le_bytes());
        t.check(
            &format!("element {} = {v}", i / 2),
            &rebuild(&meta, &p),
            expect,
        );
    }
    t.finish();
}
