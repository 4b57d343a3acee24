//! The C ABI called from Rust: concurrent use of one table from several threads, and the
//! cases the shipped tables cannot produce (a zero-albedo material, a name C cannot hold).

use std::ffi::CStr;
use std::ptr;

use fiberlut::builder::{LobeNode, LutBuilder, MaterialSpec, NodePoint};
use fiberlut::format::Provenance;
use fiberlut::{AlignedBytes, Lut, Query, Rgb};
use fiberlut_capi::*;

fn load(bytes: &[u8]) -> Result<*mut FiberlutLut, String> {
    let mut lut = ptr::null_mut();
    let mut err = ptr::null_mut();
    // SAFETY: valid slice and out-pointers.
    let s = unsafe { fiberlut_load(bytes.as_ptr(), bytes.len(), &mut lut, &mut err) };
    if s == FIBERLUT_OK {
        Ok(lut)
    } else {
        // SAFETY: err came from fiberlut_load; the message is read before it is freed.
        let msg = unsafe { CStr::from_ptr(fiberlut_error_message(err)) }
            .to_string_lossy()
            .into_owned();
        // SAFETY: as above, freed once.
        unsafe { fiberlut_error_free(err) };
        Err(msg)
    }
}

fn one_lobe_table(name: &str, n: f64) -> Vec<u8> {
    let mut spec = MaterialSpec::new(name, "analytic-test");
    spec.lobes = fiberlut::LobeMask::only(fiberlut::Lobe::R);
    let mut b = LutBuilder::new(Provenance::default());
    b.add_lobe_material(&spec, |p: &NodePoint| {
        let node = LobeNode {
            n: Rgb::splat(n),
            theta_cone: -p.theta_i,
            v: 0.01,
        };
        [node; 4]
    })
    .unwrap();
    b.to_bytes().unwrap()
}

#[test]
fn handles_are_send_and_sync() {
    fn check<T: Send + Sync>() {}
    check::<FiberlutLut>();
    check::<FiberlutMaterial>();
    check::<FiberlutError>();
}

#[test]
fn concurrent_eval_and_sample_from_threads() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../luts/default/brown_textured.flut"
    );
    let bytes = std::fs::read(path).unwrap();
    let lut = load(&bytes).unwrap();
    let aligned = AlignedBytes::copy_from(&bytes);
    let reference = Lut::from_bytes(aligned.as_bytes()).unwrap();
    let rm = &reference.materials()[0];
    // SAFETY: `lut` is live until fiberlut_free below, after every thread has joined.
    let table: &FiberlutLut = unsafe { &*lut };
    let params = [0.2f32];
    let rq = Query {
        params: &params,
        ..Query::FULL
    };
    let mismatches: usize = std::thread::scope(|s| {
        let workers: Vec<_> = (0..4)
            .map(|t| {
                let rq = &rq;
                let params = &params;
                s.spawn(move || {
                    let cq = &FiberlutQuery {
                        params: params.as_ptr(),
                        param_count: 1,
                        lobe_mask: FIBERLUT_LOBES_ALL,
                        blur: 0.0,
                    };
                    // SAFETY: `table` is live for the whole scope.
                    let m = unsafe { fiberlut_material_at(table, 0) };
                    let mut bad = 0;
                    for i in 0..2000 {
                        let x = (i * 4 + t) as f32;
                        let (ti, to, phi) = ((x * 0.37).sin(), (x * 0.71).cos(), x * 0.13);
                        let mut e = FiberlutEval::default();
                        // SAFETY: live material, valid query and output.
                        let st = unsafe { fiberlut_eval(m, cq, ti, to, phi, &mut e) };
                        let want: FiberlutEval = rm.eval(rq, ti, to, phi).into();
                        bad += usize::from(st != FIBERLUT_OK || e != want);
                        let u = [
                            (x * 0.618).fract(),
                            (x * 0.414).fract(),
                            (x * 0.732).fract(),
                        ];
                        let mut smp = FiberlutSample::default();
                        // SAFETY: as above; `u` holds 3 floats.
                        let st = unsafe { fiberlut_sample(m, cq, ti, u.as_ptr(), &mut smp) };
                        let want = rm.sample(rq, ti, u).map(FiberlutSample::from);
                        bad += usize::from(st != FIBERLUT_OK || Some(smp) != want);
                    }
                    bad
                })
            })
            .collect();
        workers.into_iter().map(|w| w.join().unwrap()).sum()
    });
    // SAFETY: from fiberlut_load, freed once, no handle used afterwards.
    unsafe { fiberlut_free(lut) };
    assert_eq!(mismatches, 0);
}

#[test]
fn zero_albedo_material_gives_no_sample() {
    let lut = load(&one_lobe_table("black", 0.0)).unwrap();
    // SAFETY: live table; the name is NUL-terminated.
    let m = unsafe { fiberlut_material_find(lut, c"black".as_ptr()) };
    assert!(!m.is_null());
    let mut s = FiberlutSample {
        pdf: 7.0,
        ..Default::default()
    };
    let u = [0.5f32; 3];
    // SAFETY: live material, NULL query (full), valid `u` and output.
    let st = unsafe { fiberlut_sample(m, ptr::null(), 0.3, u.as_ptr(), &mut s) };
    assert_eq!(st, FIBERLUT_NO_SAMPLE);
    assert_eq!(s, FiberlutSample::default());
    let mut wo = [1.0f32; 3];
    let (t, wi) = ([0.0f32, 0.0, 1.0], [1.0f32, 0.0, 0.3]);
    // SAFETY: as above; every vector holds 3 floats.
    let st = unsafe {
        fiberlut_sample_world(
            m,
            ptr::null(),
            t.as_ptr(),
            wi.as_ptr(),
            u.as_ptr(),
            wo.as_mut_ptr(),
            &mut s,
        )
    };
    assert_eq!(st, FIBERLUT_NO_SAMPLE);
    assert_eq!(wo, [0.0; 3]);
    // The same table with N > 0 samples.
    let lut2 = load(&one_lobe_table("grey", 0.1)).unwrap();
    // SAFETY: live table.
    let m2 = unsafe { fiberlut_material_at(lut2, 0) };
    // SAFETY: as above.
    let st = unsafe { fiberlut_sample(m2, ptr::null(), 0.3, u.as_ptr(), &mut s) };
    assert_eq!(st, FIBERLUT_OK);
    assert!(s.pdf > 0.0 && s.lobe == 0);
    // SAFETY: from fiberlut_load, each freed once.
    unsafe {
        fiberlut_free(lut);
        fiberlut_free(lut2);
    }
}

#[test]
fn material_name_with_nul_is_a_load_error() {
    let err = load(&one_lobe_table("bad\0name", 0.1)).unwrap_err();
    assert!(err.contains("NUL"), "{err}");
    // The Rust runtime itself accepts the file (its names are not C strings).
    let bytes = AlignedBytes::copy_from(&one_lobe_table("bad\0name", 0.1));
    assert_eq!(
        Lut::from_bytes(bytes.as_bytes()).unwrap().materials()[0].name(),
        "bad\0name"
    );
}

#[test]
fn widened_table_gives_the_same_results() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../luts/default/blonde.flut");
    let bytes = std::fs::read(path).unwrap();
    let lut = load(&bytes).unwrap();
    // SAFETY: live table, not shared with anyone.
    let added = unsafe { fiberlut_widen(lut) };
    assert_eq!(
        added,
        64 * 65 * 80,
        "one 80-byte block per (θi node, φ node)"
    );
    // SAFETY: as above; the copy exists, so nothing more is allocated.
    assert_eq!(unsafe { fiberlut_widen(lut) }, 0);
    // SAFETY: NULL is accepted.
    assert_eq!(unsafe { fiberlut_widen(ptr::null_mut()) }, 0);
    let aligned = AlignedBytes::copy_from(&bytes);
    let reference = Lut::from_bytes(aligned.as_bytes()).unwrap();
    let rm = &reference.materials()[0];
    // SAFETY: live table.
    let m = unsafe { fiberlut_material_at(lut, 0) };
    let mut mismatches = 0;
    for i in 0..3000 {
        let x = i as f32;
        let (ti, to, phi) = ((x * 0.37).sin(), (x * 0.71).cos(), x * 0.13);
        let mut e = FiberlutEval::default();
        // SAFETY: live material, NULL query (full), valid output.
        let st = unsafe { fiberlut_eval(m, ptr::null(), ti, to, phi, &mut e) };
        let want: FiberlutEval = rm.eval(&Query::FULL, ti, to, phi).into();
        mismatches += usize::from(st != FIBERLUT_OK || e != want);
        let mut pdf = 0.0f32;
        // SAFETY: as above.
        let st = unsafe { fiberlut_pdf(m, ptr::null(), ti, to, phi, &mut pdf) };
        let want = rm.pdf(&Query::FULL, ti, to, phi);
        mismatches += usize::from(st != FIBERLUT_OK || pdf.to_bits() != want.to_bits());
        let u = [
            (x * 0.618).fract(),
            (x * 0.414).fract(),
            (x * 0.732).fract(),
        ];
        let mut smp = FiberlutSample::default();
        // SAFETY: as above; `u` holds 3 floats.
        let st = unsafe { fiberlut_sample(m, ptr::null(), ti, u.as_ptr(), &mut smp) };
        let want = rm.sample(&Query::FULL, ti, u).map(FiberlutSample::from);
        mismatches += usize::from(st != FIBERLUT_OK || Some(smp) != want);
    }
    // SAFETY: from fiberlut_load, freed once, no handle used afterwards.
    unsafe { fiberlut_free(lut) };
    assert_eq!(mismatches, 0);
}
