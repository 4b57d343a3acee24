//! The truncated-series approximation of the modified Bessel function I₀ that pbrt's hair
//! model uses (Chiang et al. 2016 as implemented in pbrt-v3/v4; its documented formula, see
//! docs/theory.md §4.1). The baker's models use the accurate
//! [`fiberlut::bessel`]; this approximation exists only so that our Chiang 2016 near field
//! can be compared with values computed by pbrt itself (baker/tests/pbrt_golden.rs).
//!
//! * I₀(x) ≈ Σ_{i=0}^{9} t_i with t_0 = 1, t_i = t_{i−1} · (x/2)² / i², the first ten terms
//!   of I₀(x) = Σ (x/2)^{2i} / (i!)². Relative error 3e-7 at x = 5, −0.32% at x = 10, −2% at
//!   x = 12.
//! * ln I₀(x) ≈ x + ½(−ln 2π − ln x + 1/(8x)) for x > 12 (the first asymptotic term, with a
//!   coefficient of 1/(8x) inside the ½ where the exact expansion has 1/(8x) outside it), else
//!   the logarithm of the series.

use core::f64::consts::PI;

/// Number of series terms.
const TERMS: u32 = 10;

/// Threshold above which [`truncated_ln_i0`] switches to the asymptotic form.
const ASYMPTOTIC_FROM: f64 = 12.0;

/// I₀(x) by the first ten terms of its power series (module docs).
pub fn truncated_i0(x: f64) -> f64 {
    let q = 0.25 * x * x;
    let mut term = 1.0;
    let mut sum = 1.0;
    for i in 1..TERMS {
        let k = f64::from(i);
        term *= q / (k * k);
        sum += term;
    }
    sum
}

/// ln I₀(x): the one-term asymptotic form above x = 12, else ln [`truncated_i0`] (module
/// docs).
pub fn truncated_ln_i0(x: f64) -> f64 {
    if x > ASYMPTOTIC_FROM {
        x + 0.5 * (1.0 / (8.0 * x) - (2.0 * PI).ln() - x.ln())
    } else {
        truncated_i0(x).ln()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against exact values (docs/theory.md §5.2): the series is 0.32% low at
    /// x = 10, the asymptotic ln I₀ 3.3e-3 low at x = 20, and both exact at small x.
    #[test]
    fn matches_reference_values() {
        let exact10 = 2815.71662847;
        assert!(((truncated_i0(10.0) - exact10) / exact10 + 3.2e-3).abs() < 1e-4);
        assert!((truncated_ln_i0(20.0) - 17.5896104282 + 3.3e-3).abs() < 1e-4);
        assert!((truncated_ln_i0(1.0) - 0.235914358507).abs() < 1e-10);
        assert_eq!(truncated_i0(0.0), 1.0);
    }
}
