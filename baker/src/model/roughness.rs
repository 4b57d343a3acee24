//! The one mapping from the Beckmann roughness β of the Monte Carlo and deon14 to the pbrt-v4
//! user roughnesses (β_m, β_n) that the separable models (marschner03, deon11, chiang16)
//! read. Every comparison of the project (the report, the rendered panels) uses it.
//!
//! * β_m solves v_R(β_m) = β²: the separable R variance (pbrt-v4's map, shared by the three,
//!   [`longitudinal_variances`]) equals the seed's φ-dependent R variance
//!   v_R(φ) = 2β² cos²(φ/2) averaged uniformly over φ (docs/models.md, "R: the published
//!   lobe"). A separable lobe cannot follow the φ dependence; the average is its best single
//!   value to first order (the report's width fits to the Monte Carlo land within 0.85–1.4 β²).
//! * β_n solves π² s(β_n)²/3 = 2β²: the variance of chiang16's logistic of scale s
//!   ([`logistic_scale`]) equals that of the seed's R azimuthal kernel, a wrapped Gaussian of
//!   width √2 β (the logistic-to-Gaussian variance match deon11 uses).
//!
//! Both maps increase monotonically on (0, 1] and are solved by bisection to f64 resolution;
//! a β beyond what β = 1 reaches maps to 1, the models' upper limit (a deliberate clamp).

use crate::FiberParams;

use super::chiang16::{logistic_scale, longitudinal_variances};

/// (β_m, β_n) for the Beckmann β (module docs).
pub fn pbrt_from_beckmann(beta: f64) -> (f64, f64) {
    let solve = |f: &dyn Fn(f64) -> f64, target: f64| {
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        if f(hi) <= target {
            return hi;
        }
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if f(mid) < target {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    };
    let beta_m = solve(&|b| longitudinal_variances(b)[0], beta * beta);
    let pi2 = core::f64::consts::PI * core::f64::consts::PI;
    let beta_n = solve(
        &|b| pi2 * logistic_scale(b).powi(2) / 3.0,
        2.0 * beta * beta,
    );
    (beta_m, beta_n)
}

/// `p` with `beta_m`, `beta_n` set from its `beta` by [`pbrt_from_beckmann`].
pub fn separable_params(p: &FiberParams) -> FiberParams {
    let (beta_m, beta_n) = pbrt_from_beckmann(p.beta);
    FiberParams {
        beta_m,
        beta_n,
        ..*p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverts_both_maps() {
        let pi2 = core::f64::consts::PI.powi(2);
        for beta in [0.02, 0.05, 0.1, 0.15, 0.3] {
            let (bm, bn) = pbrt_from_beckmann(beta);
            let v = longitudinal_variances(bm)[0];
            assert!((v / (beta * beta) - 1.0).abs() < 1e-9, "{beta}: {v}");
            let s = logistic_scale(bn);
            assert!((pi2 * s * s / 3.0 / (2.0 * beta * beta) - 1.0).abs() < 1e-9);
        }
        assert_eq!(
            pbrt_from_beckmann(50.0),
            (1.0, 1.0),
            "clamped at the models' limit"
        );
    }
}
