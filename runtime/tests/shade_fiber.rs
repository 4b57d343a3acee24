//! The glam example `examples/shade_fiber.rs`: run it, and check what its `shade` returns
//! against the runtime's fiber-frame calls.

#[path = "../examples/shade_fiber.rs"]
mod example;

use example::{scene, shade};
use fiberlut::{angles_from_world, include_flut, Lut, Query};
use glam::{Quat, Vec3};

fn table() -> Lut<'static> {
    Lut::from_bytes(include_flut!("../../luts/default/dark_brown.flut")).unwrap()
}

#[test]
fn example_runs() {
    example::main();
}

#[test]
fn shade_matches_fiber_frame_calls() {
    let lut = table();
    let m = &lut.materials()[0];
    let (t, wi, wo) = scene();
    let light = Vec3::new(1.0, 2.0, 3.0);
    let sh = shade(m, t, wi, wo, light, 0.5, [0.3, 0.7, 0.2]).unwrap();
    // The same S as eval at the fiber-frame angles of the three vectors (same code path).
    let a = angles_from_world(t.to_array(), wi.to_array(), wo.to_array()).unwrap();
    let e = m.eval(&Query::FULL, a.theta_i, a.theta_o, a.phi);
    assert_eq!(sh.s.to_array(), e.total.0);
    // The camera sits near the R cone: the R lobe dominates and S is a highlight.
    assert!(e.lobes[0].0[0] > 0.5 * e.total.0[0], "{e:?}");
    let off = m.eval(&Query::FULL, a.theta_i, 0.6, a.phi).total;
    assert!(
        sh.s.max_element() > 10.0 * off.max_channel(),
        "the camera sees the highlight: S {} vs {off:?} off the cone",
        sh.s
    );
    assert_eq!(sh.radiance, sh.s * light * 0.5);
    // The sample: a unit direction whose pdf, evaluated back in world space, matches.
    let (wo2, weight, pdf, _) = sh.sampled.unwrap();
    assert!((wo2.length() - 1.0).abs() < 1e-5);
    let p = m.pdf_vec3(&Query::FULL, t, wi, wo2).unwrap();
    // The world-space round trip (angles → vector → angles) moves θo, φ by ~1e-7 rad, which
    // moves a narrow lobe's density by about that much relative to its width (√v ≈ 0.1).
    assert!(
        (p / pdf - 1.0).abs() < 1e-4,
        "pdf {pdf} vs {p} back from world space"
    );
    let e2 = m.eval_vec3(&Query::FULL, t, wi, wo2).unwrap();
    let value = Vec3::from_array(e2.total.0);
    assert!((weight * pdf - value).abs().max_element() < 1e-4 * value.max_element());
}

#[test]
fn shading_is_rotation_invariant() {
    // S depends only on the directions relative to the fiber: rotating the whole
    // configuration changes nothing beyond f32 rounding.
    let lut = table();
    let m = &lut.materials()[0];
    let (t, wi, wo) = scene();
    let base = shade(m, t, wi, wo, Vec3::ONE, 1.0, [0.5; 3]).unwrap().s;
    let mut worst = 0.0f32;
    for k in 0..50 {
        let r = Quat::from_axis_angle(
            Vec3::new(k as f32 * 0.3 - 7.0, 1.0, (k as f32).sin()).normalize(),
            k as f32 * 0.61,
        );
        let s = shade(m, r * t, r * wi, r * wo, Vec3::ONE, 1.0, [0.5; 3])
            .unwrap()
            .s;
        worst = worst.max(((s - base).abs() / base).max_element());
    }
    eprintln!("worst relative change of S under rotation: {worst:.2e}");
    assert!(worst < 1e-4, "{worst}");
}
