//! The EXR import path rejects images over its size budget before reading pixels, without
//! allocating for them (a crafted 817-byte EXR once made the exr crate allocate 3.5 GB). A counting allocator measures the peak during `read_exr`.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use fiberlut_bake::io::exr::{read_exr, write_exr, ExrError, Part};
use half::f16;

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

fn peak_of<T>(f: impl FnOnce() -> T) -> (T, usize) {
    let base = CUR.load(Ordering::SeqCst);
    PEAK.store(base, Ordering::SeqCst);
    let r = f();
    (r, PEAK.load(Ordering::SeqCst).saturating_sub(base))
}

/// Overwrite the four i32 of a box2i attribute `name` (xMin, yMin, xMax, yMax).
fn set_box(bytes: &mut [u8], name: &str, v: [i32; 4]) {
    let key = [name.as_bytes(), b"\0box2i\0"].concat();
    let at = bytes
        .windows(key.len())
        .position(|w| w == key.as_slice())
        .unwrap_or_else(|| panic!("no {name} attribute"));
    let o = at + key.len() + 4; // skip the attribute size
    for (k, x) in v.iter().enumerate() {
        bytes[o + 4 * k..o + 4 * k + 4].copy_from_slice(&x.to_le_bytes());
    }
}

/// Overwrite the i32 attribute `name`, if present.
fn set_int(bytes: &mut [u8], name: &str, v: i32) -> bool {
    let key = [name.as_bytes(), b"\0int\0"].concat();
    let Some(at) = bytes.windows(key.len()).position(|w| w == key.as_slice()) else {
        return false;
    };
    let o = at + key.len() + 4;
    bytes[o..o + 4].copy_from_slice(&v.to_le_bytes());
    true
}

#[test]
fn oversized_images_are_rejected_before_their_pixels() {
    // One test function: the allocation counter is global.
    let dir = std::env::temp_dir().join(format!("fiberlut-exr-budget-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("t.exr");
    let part = Part {
        name: "r".into(),
        width: 4,
        height: 2,
        channels: vec![("N.R".into(), vec![f16::from_f32(0.5); 8])],
    };
    write_exr(&path, &[part], "{}").unwrap();
    let good = std::fs::read(&path).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    let (r, _) = peak_of(|| read_exr(&good, 1 << 20));
    assert!(r.is_ok(), "{r:?}");

    let (mut tried, mut over) = (0, 0);
    for (w, h) in [
        (4096i32, 4096i32),
        (1 << 16, 1 << 12),
        (1 << 20, 1 << 20),
        (1 << 30, 1),
        (1, 1 << 30),
        (i32::MAX - 1, i32::MAX - 1),
    ] {
        let mut b = good.clone();
        set_box(&mut b, "dataWindow", [0, 0, w - 1, h - 1]);
        set_box(&mut b, "displayWindow", [0, 0, w - 1, h - 1]);
        // Keep the header self-consistent (ZIP16: 16 lines per chunk) so that the size,
        // not the chunk count, is what stands out.
        set_int(&mut b, "chunkCount", ((h as i64 + 15) / 16) as i32);
        let (r, peak) = peak_of(|| read_exr(&b, 1 << 24));
        tried += 1;
        match r {
            Err(ExrError::OverBudget { bytes, budget }) => {
                over += 1;
                assert!(bytes > budget);
                let msg = read_exr(&b, 1 << 24).unwrap_err().to_string();
                assert!(msg.contains("over the budget"), "{msg}");
            }
            // The exr crate may reject such a header itself (e.g. coordinates out of range):
            // also fine, as long as it is an error and cheap.
            Err(e) => eprintln!("{w}x{h}: rejected by the exr crate: {e}"),
            Ok(_) => panic!("{w}x{h} image was read"),
        }
        assert!(
            peak < 1 << 20,
            "{w}x{h}: {peak} bytes allocated for a {}-byte file",
            b.len()
        );
        eprintln!("{w}x{h} declared in {} bytes: peak {peak} bytes", b.len());
    }
    assert_eq!(tried, 6);
    assert!(over >= 1, "no case reached the budget check");
    eprintln!("{tried} oversized EXR headers: {over} over budget, all rejected");
}
