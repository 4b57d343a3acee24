//! The `chiang16` near field against values computed by pbrt-v3 itself
//! (tests/data/pbrt_hair_golden.csv, see tests/data/README.md for its origin).
//!
//! pbrt's frame (the CSV header): the fiber axis is local +x, sin θ = ω.x,
//! φ = atan2(ω.z, ω.y); `wo` is the camera direction, `wi` the light direction, the model's
//! φ = φ_i − φ_o, and the scale tilt rotates the camera's θ by −2α_pbrt for R. In our
//! conventions (docs/conventions.md) that is θi = asin(wo.x) (camera), θo = asin(wi.x)
//! (light), φ = φ_i − φ_o wrapped, α = −α_pbrt, and our S is pbrt's f · |wi.z| (the CSV's
//! `f_times_abscos` columns). Our model uses pbrt's own I₀ approximation here
//! ([`I0Approx::Pbrt`], written from its documented formula).
//!
//! What the doubles allow: the file holds pbrt's double-precision results printed to 17
//! digits, so rounding in the data is far below every tolerance here. What remains are the
//! formula differences we do not copy: pbrt normalises M_p for v ≤ 0.1 with the literal
//! 0.6931 for ln 2 (a factor 1 − 4.7e-5) and drops e^{−2/v} there, and its roughness
//! constants are single-precision literals (0.726f = 0.72600001…, a relative change of ~1e-8
//! in v that M_p amplifies by up to 1/v). So rows whose lobes all have v > 0.1 agree to
//! 1e-6 relative, and every row to 1e-4.

use std::f64::consts::PI;

use fiberlut::{Angles, Rgb};
use fiberlut_bake::model::chiang16::{longitudinal_variances, Chiang16, I0Approx};
use fiberlut_bake::model::FiberModel;
use fiberlut_bake::FiberParams;

const GOLDEN: &str = include_str!("data/pbrt_hair_golden.csv");

/// Smallest pbrt value compared relatively: below it (deep in a lobe's tail, down to 1e-300)
/// the comparison is absolute.
const TINY: f64 = 1e-200;

#[test]
fn chiang16_near_field_matches_pbrt_v3() {
    let mut lines = GOLDEN.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (ch, ceta, cbm, cbn, calpha) = (
        col("h"),
        col("eta"),
        col("beta_m"),
        col("beta_n"),
        col("alpha_deg"),
    );
    let csa = col("sigma_a_r");
    let (cwo, cwi) = (col("wo_x"), col("wi_x"));
    let cs = col("f_times_abscos_r");
    let (mut rows, mut worst, mut worst_wide) = (0, 0.0f64, 0.0f64);
    for line in lines {
        let x: Vec<f64> = line.split(',').map(|v| v.parse().unwrap()).collect();
        let params = FiberParams {
            eta: x[ceta],
            beta_m: x[cbm],
            beta_n: x[cbn],
            alpha: -x[calpha].to_radians(),
            sigma_a: Rgb([x[csa], x[csa + 1], x[csa + 2]]),
            ..FiberParams::default()
        };
        let (wo, wi) = (&x[cwo..cwo + 3], &x[cwi..cwi + 3]);
        // pbrt takes sin θ = ω.x of the unnormalised (float-rounded) directions as given.
        let mut phi = wi[2].atan2(wi[1]) - wo[2].atan2(wo[1]);
        if phi > PI {
            phi -= 2.0 * PI;
        } else if phi <= -PI {
            phi += 2.0 * PI;
        }
        let a = Angles::new(wo[0].asin(), wi[0].asin(), phi).unwrap();
        let s = Chiang16::near_field(params, x[ch])
            .unwrap()
            .with_i0(I0Approx::Pbrt)
            .eval(&a)
            .total();
        let wide = longitudinal_variances(params.beta_m)
            .iter()
            .all(|&v| v > 0.1);
        for c in 0..3 {
            let (got, want) = (s.0[c], x[cs + c]);
            let err = if want > TINY {
                (got - want).abs() / want
            } else {
                (got - want).abs() / TINY
            };
            worst = worst.max(err);
            if wide {
                worst_wide = worst_wide.max(err);
            }
            let tol = if wide { 1e-6 } else { 1e-4 };
            assert!(
                err <= tol,
                "row {rows} channel {c}: ours {got} vs pbrt {want} (rel {err:.2e})"
            );
        }
        rows += 1;
    }
    assert_eq!(rows, 1000);
    eprintln!(
        "chiang16 vs pbrt-v3: max rel {worst:.2e}; rows with every v > 0.1: {worst_wide:.2e}"
    );
}
