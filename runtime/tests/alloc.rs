//! Loading never allocates more than a small multiple of the file size, also for hostile
//! files with valid checksums (a counting global allocator measures the peak). postcard
//! ignores a sequence length larger than the remaining input when preallocating, and the
//! loader sizes every derived table from counts already checked against the array lengths.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use common::*;
use fiberlut::format::HEADER_LEN;
use fiberlut::{AlignedBytes, Lut};

struct Counting;
static CUR: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let c = CUR.fetch_add(l.size(), Ordering::SeqCst) + l.size();
        PEAK.fetch_max(c, Ordering::SeqCst);
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        CUR.fetch_sub(l.size(), Ordering::SeqCst);
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static A: Counting = Counting;

/// Peak bytes allocated during one load (above what was live before).
fn load_peak(b: &AlignedBytes) -> (usize, bool) {
    let base = CUR.load(Ordering::SeqCst);
    PEAK.store(base, Ordering::SeqCst);
    let ok = Lut::from_bytes(b.as_bytes()).is_ok();
    (PEAK.load(Ordering::SeqCst) - base, ok)
}

#[test]
fn allocation_is_bounded_by_file_size() {
    // One test function only: the counter is global, and tests in one binary run in parallel.
    let good = lobe_table("a", TestModel::rough());
    let (peak, ok) = load_peak(&good);
    assert!(ok);
    let len = good.len();
    eprintln!("valid {len}-byte file: peak {peak} bytes during load");
    assert!(peak <= 2 * len + 4096, "{peak} for {len}");

    // Hostile metadata: every byte of the metadata set to 0xff / 0x80 (huge varint lengths)
    // with valid checksums.
    let mut spec = fiberlut::builder::MaterialSpec::new("s", "m");
    spec.theta_i.nodes = 3;
    spec.phi_nodes = 3;
    let m = TestModel::narrow();
    let mut bld = fiberlut::builder::LutBuilder::new(provenance());
    bld.add_lobe_material(&spec, |p| m.lobes(p.theta_i, p.phi, m.beta))
        .unwrap();
    let small = bld.to_bytes().unwrap();
    let ml = field(&small, Field::MetadataLen);
    let mut worst = 0usize;
    for i in HEADER_LEN..HEADER_LEN + ml {
        for v in [0xffu8, 0x80, 0x7f] {
            let mut b = small.clone();
            b[i] = v;
            if i + 1 < HEADER_LEN + ml {
                b[i + 1] = 0xff;
            }
            rehash(&mut b);
            let a = AlignedBytes::copy_from(&b);
            let (peak, _) = load_peak(&a);
            worst = worst.max(peak);
        }
    }
    eprintln!(
        "hostile {}-byte files: worst peak {worst} bytes during load",
        small.len()
    );
    assert!(
        worst <= 64 * small.len(),
        "peak {worst} for a {}-byte file",
        small.len()
    );

    // Absurd declared sizes with valid checksums (corrupt.rs checks their messages): axes
    // of 2^16 to 2^32 − 1 nodes, arrays of 2^40 elements, header lengths of 2^40.
    let (meta, payload, _) = small_parts();
    let mut files: Vec<Vec<u8>> = Vec::new();
    for n in [1u32 << 16, 1 << 17, u32::MAX] {
        for axis in [0usize, 1] {
            let mut m = meta.clone();
            m.materials[0].axes[axis].nodes = n;
            files.push(rebuild(&m, &payload));
        }
    }
    for len in [1u64 << 40, u64::MAX] {
        let mut m = meta.clone();
        m.materials[0].array.len = len;
        files.push(rebuild(&m, &payload));
    }
    for (off, v) in [(32usize, 1u64 << 40), (48, 1 << 40), (40, u64::MAX)] {
        let mut b = small.clone();
        b[off..off + 8].copy_from_slice(&v.to_le_bytes());
        rehash_header(&mut b);
        files.push(b);
    }
    let mut worst_absurd = 0usize;
    for f in &files {
        let a = AlignedBytes::copy_from(f);
        let (peak, ok) = load_peak(&a);
        assert!(!ok);
        assert!(
            peak <= 64 * f.len(),
            "peak {peak} for a {}-byte file",
            f.len()
        );
        worst_absurd = worst_absurd.max(peak);
    }
    eprintln!(
        "{} absurd-size files: worst peak {worst_absurd} bytes during load",
        files.len()
    );
}
