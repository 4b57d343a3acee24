//! Load test: one shared table evaluated and sampled from 2 threads at once
//! gives bit-identical results to 1 thread. The runtime is `Sync` with no interior mutability
//! on the hot path, so this must hold exactly. The CI-sized run makes 10⁶ calls; the 10⁸-call
//! run is `#[ignore]`d (`cargo test --release -p fiberlut --test load -- --ignored`).

mod common;

use common::*;
use fiberlut::{Lut, Material, Query};

// Compile-time: tables and materials can be shared between threads.
const _: () = {
    const fn assert_send_sync<T: Send + Sync>() {}
    assert_send_sync::<Lut<'static>>();
    assert_send_sync::<Material<'static>>();
    assert_send_sync::<fiberlut::AlignedBytes>();
};

/// FNV-1a over the result bits of calls `a..b`: call k evaluates (even k) or samples (odd k)
/// at inputs that depend only on k.
fn digest(m: &Material, a: u64, b: u64) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut mix = |x: u32| {
        h ^= x as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    };
    let q = Query::FULL;
    for k in a..b {
        let mut r = Rng(k.wrapping_mul(fiberlut::rng::GAMMA));
        let ti = (r.f32() - 0.5) * core::f32::consts::PI;
        if k % 2 == 0 {
            let to = (r.f32() - 0.5) * core::f32::consts::PI;
            let phi = (r.f32() - 0.5) * 2.0 * core::f32::consts::PI;
            let e = m.eval(&q, ti, to, phi);
            for c in e.total.0 {
                mix(c.to_bits());
            }
        } else if let Some(s) = m.sample(&q, ti, r.u3()) {
            mix(s.theta_o.to_bits());
            mix(s.phi.to_bits());
            mix(s.pdf.to_bits());
        }
    }
    h
}

fn run(calls: u64) {
    let t = lobe_table("load", TestModel::rough());
    let lut = Lut::from_bytes(t.as_bytes()).unwrap();
    let m = &lut.materials()[0];
    let half = calls / 2;
    let t0 = std::time::Instant::now();
    let one = (digest(m, 0, half), digest(m, half, calls));
    let t1 = t0.elapsed();
    let t0 = std::time::Instant::now();
    let two = std::thread::scope(|s| {
        let a = s.spawn(|| digest(m, 0, half));
        let b = s.spawn(|| digest(m, half, calls));
        (a.join().unwrap(), b.join().unwrap())
    });
    let t2 = t0.elapsed();
    eprintln!(
        "{calls} calls: 1 thread {:.2} s, 2 threads {:.2} s, digests {:016x} {:016x}",
        t1.as_secs_f64(),
        t2.as_secs_f64(),
        one.0,
        one.1
    );
    assert_eq!(one, two, "2 threads differ from 1 thread");
}

#[test]
fn two_threads_match_one_thread() {
    run(1_000_000);
}

#[test]
#[ignore = "10^8 calls: about a minute in release (docs/reliability.md)"]
fn two_threads_match_one_thread_1e8() {
    run(100_000_000);
}
