//! The modified Bessel function of the first kind, order zero, in the forms the
//! longitudinal lobe needs: exponentially scaled, I₀e(x) = e^{−x} I₀(x), and its logarithm.
//!
//! The `f64` versions are accurate to about 1e-15 relative on [0, ∞) (tested to 1e-12 over
//! [0, 1e6] in `tests`), using
//! * the power series I₀(x) = Σ_k (x²/4)^k / (k!)² (Abramowitz & Stegun 9.6.12) for x < 20,
//!   where every term is positive, so there is no cancellation;
//! * the asymptotic series I₀(x) ≈ e^x/√(2πx) · Σ_k [(2k−1)!!]² / (k! (8x)^k)
//!   (A&S 9.7.1) for x ≥ 20, summed to its smallest term (≈ e^{−2x} < 1e-17).
//!
//! The 10-term series with the one-term asymptotic tail used by pbrt, Cycles and Tungsten is
//! 2% wrong near x = 12 (docs/theory.md §4.1); it is deliberately not used here.
//!
//! The `f32` versions use the Abramowitz & Stegun 9.8.1/9.8.2 polynomials (relative error
//! below 5e-7, which is below f32 resolution of the quantities built from them).

/// Switch point between the power series and the asymptotic series (see module docs).
const SERIES_LIMIT: f64 = 20.0;

/// Σ_{k≥1} (x²/4)^k/(k!)² = I₀(x) − 1, summed until the terms stop contributing.
fn series_minus_one(x: f64) -> f64 {
    let q = 0.25 * x * x;
    let mut term: f64 = 1.0;
    let mut sum: f64 = 0.0;
    let mut k = 1.0;
    // At x < 20 the terms peak near k ≈ x/2 and fall below 1e-17 of the sum well before k = 80.
    while k < 200.0 {
        term *= q / (k * k);
        sum += term;
        if term <= sum * 1e-17 {
            break;
        }
        k += 1.0;
    }
    sum
}

/// Σ_{k≥1} [(2k−1)!!]²/(k! (8x)^k), the asymptotic correction, summed to its smallest term.
fn asymptotic_minus_one(x: f64) -> f64 {
    let mut term: f64 = 1.0;
    let mut sum: f64 = 0.0;
    let mut k = 1.0;
    while k < 200.0 {
        let next = term * (2.0 * k - 1.0) * (2.0 * k - 1.0) / (8.0 * k * x);
        // The series is asymptotic: stop at its smallest term.
        if next >= term || next.abs() <= sum.abs() * 1e-17 {
            sum += next;
            break;
        }
        term = next;
        sum += term;
        k += 1.0;
    }
    sum
}

/// ln I₀e(x) = ln(e^{−|x|} I₀(|x|)) (I₀ is even). Finite for every finite x; NaN propagates.
pub fn ln_i0e(x: f64) -> f64 {
    let x = x.abs();
    if x < SERIES_LIMIT {
        libm::log1p(series_minus_one(x)) - x
    } else if x.is_finite() {
        -0.5 * libm::log(2.0 * core::f64::consts::PI * x) + libm::log1p(asymptotic_minus_one(x))
    } else {
        // ln I₀e(x) → −½ ln(2πx) → −∞ as x → ∞; callers never pass ∞ (κ and cos are finite).
        f64::NEG_INFINITY
    }
}

/// I₀e(x) = e^{−|x|} I₀(|x|).
pub fn i0e(x: f64) -> f64 {
    libm::exp(ln_i0e(x))
}

/// ln I₀(x) = |x| + ln I₀e(x).
pub fn ln_i0(x: f64) -> f64 {
    x.abs() + ln_i0e(x)
}

/// I₀(x); overflows to +∞ for |x| ≳ 713, as the true value does in f64.
pub fn i0(x: f64) -> f64 {
    let x = x.abs();
    if x < SERIES_LIMIT {
        1.0 + series_minus_one(x)
    } else {
        libm::exp(ln_i0(x))
    }
}

/// I₀(x) − 1 for 0 ≤ x ≤ 3.75 in f32: t²(3.5156229 + t²(3.0899424 + …)), t = x/3.75
/// (Abramowitz & Stegun 9.8.1; error below 1.6e-7 relative to I₀).
#[inline]
pub fn i0_minus_one_small_f32(x: f32) -> f32 {
    let t = x / 3.75;
    let t2 = t * t;
    t2 * (3.515_622_9
        + t2 * (3.089_942_4
            + t2 * (1.206_749_2 + t2 * (0.265_973_2 + t2 * (0.036_076_8 + t2 * 0.004_581_3)))))
}

/// √x e^{−x} I₀(x) for x ≥ 3.75 in f32, with t = 3.75/x (Abramowitz & Stegun 9.8.2; error
/// below 1.9e-7 absolute, about 5e-7 relative).
#[inline]
pub fn sqrt_x_i0e_large_f32(x: f32) -> f32 {
    let t = 3.75 / x;
    0.398_942_28
        + t * (0.013_285_92
            + t * (0.002_253_19
                + t * (-0.001_575_65
                    + t * (0.009_162_81
                        + t * (-0.020_577_06
                            + t * (0.026_355_37 + t * (-0.016_476_33 + t * 0.003_923_77)))))))
}

/// ln I₀e(x) in f32 from Abramowitz & Stegun 9.8.1 (|x| ≤ 3.75) and 9.8.2 (|x| > 3.75).
pub fn ln_i0e_f32(x: f32) -> f32 {
    let x = libm::fabsf(x);
    if x <= 3.75 {
        libm::log1pf(i0_minus_one_small_f32(x)) - x
    } else if x.is_finite() {
        libm::logf(sqrt_x_i0e_large_f32(x)) - 0.5 * libm::logf(x)
    } else {
        f32::NEG_INFINITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// I₀e(x) = (1/π) ∫₀^π e^{x(cos t − 1)} dt by the trapezoidal rule, which converges
    /// geometrically for this smooth periodic integrand: an independent reference.
    fn i0e_trapezoid(x: f64, n: usize) -> f64 {
        let h = core::f64::consts::PI / n as f64;
        let mut s = 0.5 * (1.0 + libm::exp(-2.0 * x));
        for k in 1..n {
            // cos t − 1 = −2 sin²(t/2), so the exponent has no cancellation at large x.
            let st = libm::sin(0.5 * k as f64 * h);
            s += libm::exp(-2.0 * x * st * st);
        }
        s * h / core::f64::consts::PI
    }

    #[test]
    fn reference_values_physics_5_2() {
        // (x, I0(x), ln I0(x)) computed with mpmath (docs/theory.md §5.2).
        let rows = [
            (1.0, 1.26606587775, 0.235914358507),
            (5.0, 27.2398718236, 3.30468177582),
            (10.0, 2815.71662847, 7.94297208312),
            (12.0, 18948.9253493, 9.84950249910),
            (12.01, 19131.2135036, 9.85907649501),
            (20.0, 4.35582825596e7, 17.5896104282),
            (100.0, 1.07375170713e42, 96.7797326899),
        ];
        for (x, i0_ref, ln_ref) in rows {
            let rel = (i0(x) - i0_ref).abs() / i0_ref;
            assert!(rel < 1e-10, "I0({x}) rel err {rel}");
            let err = (ln_i0(x) - ln_ref).abs();
            assert!(err < 1e-10, "ln I0({x}) abs err {err}");
        }
    }

    #[test]
    fn i0e_matches_trapezoid_to_1e12_over_0_to_1e6() {
        let mut x: f64 = 0.0;
        let mut xs = vec![0.0, 1e-8, 1e-3, 0.5];
        while x < 1e6 {
            x = if x < 1.0 { 1.0 } else { x * 1.37 };
            xs.push(x.min(1e6));
        }
        xs.extend([11.999, 12.0, 12.001, 19.999, 20.0, 20.001]);
        for x in xs {
            let x: f64 = x;
            // The peak of the integrand has width ~1/√x; 40√x + 400 nodes resolve it.
            let n = (40.0 * x.sqrt()) as usize + 400;
            let reference = i0e_trapezoid(x, n);
            let rel = (i0e(x) - reference).abs() / reference;
            assert!(rel < 1e-12, "i0e({x}) rel err {rel}");
            let ln_rel =
                (ln_i0e(x) - libm::log(reference)).abs() / libm::log(reference).abs().max(1.0);
            assert!(ln_rel < 1e-12, "ln_i0e({x}) rel err {ln_rel}");
        }
    }

    #[test]
    fn continuity_at_series_limit() {
        let a = ln_i0e(SERIES_LIMIT - 1e-12);
        let b = ln_i0e(SERIES_LIMIT);
        assert!((a - b).abs() < 1e-13, "{a} vs {b}");
    }

    #[test]
    fn f32_version_is_close() {
        for k in 0..2000 {
            let x = k as f64 * 0.05;
            let e = ln_i0e(x);
            let f = ln_i0e_f32(x as f32) as f64;
            // e^{ln} relative error ≈ absolute error of ln.
            assert!((e - f).abs() < 1e-6, "x={x}: {e} vs {f}");
        }
        assert!(ln_i0e_f32(1e30).is_finite());
    }
}
