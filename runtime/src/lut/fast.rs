//! Branch-free f32 elementary functions for the evaluation hot path, on the argument ranges
//! the runtime needs. Plain arithmetic and bit operations (no calls, no tables), so they
//! inline, and loops over them vectorize. Accuracy is stated per function and checked
//! against libm in the tests below; every bound is far below the table's own error.

/// sin x and cos x for |x| ≤ π/2 (the angles of the fiber frame): Taylor polynomials in x²
/// to x¹¹ and x¹² evaluated by Horner's rule; truncation error below x¹³/13! ≤ 5.7e-8 and
/// x¹⁴/14! ≤ 6.4e-9 at the ends of the range, so both agree with libm to within a few ulp
/// of 1 (absolute) and sin keeps its relative accuracy near 0.
#[inline(always)]
pub fn sin_cos(x: f32) -> (f32, f32) {
    let x2 = x * x;
    let s = x
        * (1.0
            + x2 * (-1.0 / 6.0
                + x2 * (1.0 / 120.0
                    + x2 * (-1.0 / 5040.0 + x2 * (1.0 / 362_880.0 + x2 * (-1.0 / 39_916_800.0))))));
    let c = 1.0
        + x2 * (-0.5
            + x2 * (1.0 / 24.0
                + x2 * (-1.0 / 720.0
                    + x2 * (1.0 / 40_320.0
                        + x2 * (-1.0 / 3_628_800.0 + x2 * (1.0 / 479_001_600.0))))));
    (s, c)
}

/// sin x for |x| ≤ π/2 (see [`sin_cos`]).
#[inline(always)]
pub fn sin(x: f32) -> f32 {
    sin_cos(x).0
}

/// cos x for |x| ≤ π/2 (see [`sin_cos`]).
#[inline(always)]
pub fn cos(x: f32) -> f32 {
    sin_cos(x).1
}

/// e^x for x ≤ 88 (every exponent of M_c is ≤ 0): x = n ln 2 + r with n = round(x / ln 2)
/// and |r| ≤ ln 2 / 2 (Cody–Waite, ln 2 split in two parts so n ln 2 is exact), e^r by its
/// Taylor polynomial to r⁷ (truncation ≤ 0.347⁸/8! = 5e-9), and 2ⁿ assembled in the exponent
/// bits. Relative error about 2 ulp. Below −87.3 (where e^x < 2⁻¹²⁶) it returns 0, and NaN
/// gives 0.
#[inline(always)]
pub fn exp(x: f32) -> f32 {
    const LOG2_E: f32 = core::f32::consts::LOG2_E;
    const LN2_HI: f32 = 0.693_145_75; // 0x3f317200: exact in 16 bits, so n·LN2_HI is exact
    const LN2_LO: f32 = 1.428_606_8e-6; // ln 2 − LN2_HI
    const MAGIC: f32 = 12_582_912.0; // 1.5·2²³: adding it rounds to an integer
                                     // The ordered comparison is false for NaN, which then takes the zero branch below.
    let in_range = x > -87.3;
    let x = if x < 88.0 { x } else { 88.0 };
    let x = if in_range { x } else { 0.0 };
    let nf = (x * LOG2_E + MAGIC) - MAGIC;
    let r = (x - nf * LN2_HI) - nf * LN2_LO;
    let p = 1.0
        + r * (1.0
            + r * (0.5
                + r * (1.0 / 6.0
                    + r * (1.0 / 24.0
                        + r * (1.0 / 120.0 + r * (1.0 / 720.0 + r * (1.0 / 5040.0)))))));
    // nf ∈ [−126, 127], so the biased exponent is in [1, 254].
    let scale = f32::from_bits((((nf as i32) + 127) as u32) << 23);
    if in_range {
        p * scale
    } else {
        0.0
    }
}

/// 1 − e^{−x} for x ≥ 0 without cancellation: below x = 0.35 its alternating Taylor series
/// x − x²/2 + … to x⁸ (truncation ≤ 0.35⁹/9! = 2.2e-10 relative), above 1 − [`exp`]`(−x)`
/// (there e^{−x} ≤ 0.71, so the difference loses under 2 bits).
#[inline(always)]
pub fn one_minus_exp_neg(x: f32) -> f32 {
    let series = x
        * (1.0
            - x * (0.5
                - x * (1.0 / 6.0
                    - x * (1.0 / 24.0
                        - x * (1.0 / 120.0
                            - x * (1.0 / 720.0 - x * (1.0 / 5040.0 - x * (1.0 / 40_320.0))))))));
    if x < 0.35 {
        series
    } else {
        1.0 - exp(-x)
    }
}

/// The polynomial Σ_k c_k t^k by Horner's rule, c_0 + t (c_1 + t (c_2 + … + t c_{N−1})),
/// innermost first: the operations of the nested expression, in its order.
#[inline(always)]
fn horner<const N: usize>(t: f32, c: &[f32; N]) -> f32 {
    let mut p = c[N - 1];
    for &ck in c[..N - 1].iter().rev() {
        p = ck + t * p;
    }
    p
}

/// asin x for |x| ≤ ½ by its Taylor series to x²¹ (truncation below 3e-9 relative at the
/// ends of the range).
#[inline(always)]
fn asin_small(x: f32) -> f32 {
    const C: [f32; 11] = [
        1.0,
        1.0 / 6.0,
        3.0 / 40.0,
        5.0 / 112.0,
        35.0 / 1152.0,
        63.0 / 2816.0,
        231.0 / 13312.0,
        143.0 / 10240.0,
        6435.0 / 557_056.0,
        12155.0 / 1_245_184.0,
        46189.0 / 5_505_024.0,
    ];
    x * horner(x * x, &C)
}

/// asin x for x clamped to [−1, 1], to a few ulp: [`asin_small`] on [−½, ½], and above
/// asin x = π/2 − 2 asin √((1 − x)/2), where 1 − x is exact. The shader evaluates the same
/// operations (`flut_asin`), so sampled directions agree with the GPU's to the last bits.
#[inline]
pub fn asin(x: f32) -> f32 {
    let x = if x.is_nan() { -1.0 } else { x.clamp(-1.0, 1.0) };
    let a = x.abs();
    if a <= 0.5 {
        return asin_small(x);
    }
    let r = core::f32::consts::FRAC_PI_2 - 2.0 * asin_small(libm::sqrtf(0.5 * (1.0 - a)));
    if x < 0.0 {
        -r
    } else {
        r
    }
}

/// ln(1 + x) for |x| ≤ ½ as 2 atanh z, z = x/(2 + x) ∈ [−⅓, ⅕], by the atanh series to z¹⁹
/// (truncation below 1e-9 relative).
#[inline(always)]
fn log1p_small(x: f32) -> f32 {
    const C: [f32; 10] = [
        1.0,
        1.0 / 3.0,
        1.0 / 5.0,
        1.0 / 7.0,
        1.0 / 9.0,
        1.0 / 11.0,
        1.0 / 13.0,
        1.0 / 15.0,
        1.0 / 17.0,
        1.0 / 19.0,
    ];
    let z = x / (2.0 + x);
    2.0 * z * horner(z * z, &C)
}

/// ln(1 + x) for x ≥ −1, to a few ulp: [`log1p_small`] for |x| ≤ ½; elsewhere y = 1 + x
/// (exact for x ∈ [−1, −½]) split into 2ᵉ·m with m ∈ [√½, √2) from its bits, and
/// ln y = e ln 2 + ln(1 + (m − 1)) (m − 1 exact). −∞ at x = −1. Integer and rounded
/// arithmetic only, which the shader evaluates operation for operation (`flut_log1p`), so
/// sampled cones agree with the GPU's to the last bits.
#[inline]
pub fn log1p(x: f32) -> f32 {
    if x.abs() <= 0.5 {
        return log1p_small(x);
    }
    let y = 1.0 + x;
    if !(y > 0.0) {
        return f32::NEG_INFINITY;
    }
    let bits = y.to_bits();
    let mut e = ((bits >> 23) & 0xff) as i32 - 127;
    let mut m = f32::from_bits((bits & 0x007f_ffff) | (127 << 23));
    if m > core::f32::consts::SQRT_2 {
        m *= 0.5;
        e += 1;
    }
    e as f32 * core::f32::consts::LN_2 + log1p_small(m - 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sin_cos_match_libm() {
        let mut worst = (0.0f64, 0.0f64);
        for k in -10_000..=10_000 {
            let x = k as f32 * (core::f32::consts::FRAC_PI_2 / 10_000.0);
            let (s, c) = sin_cos(x);
            let (es, ec) = (libm::sin(x as f64), libm::cos(x as f64));
            let ds = (s as f64 - es).abs() / es.abs().max(1e-30);
            let dc = (c as f64 - ec).abs();
            worst = (
                worst.0.max(if x == 0.0 { 0.0 } else { ds }),
                worst.1.max(dc),
            );
        }
        assert!(worst.0 < 3e-7 && worst.1 < 2e-7, "{worst:?}");
    }

    #[test]
    fn exp_matches_libm() {
        let mut worst = 0.0f64;
        // Below x ≈ −87 the results are subnormal and lose relative precision (irrelevant
        // for M_c, where such values are 40 orders below the peak).
        for k in -85_000..=87_900 {
            let x = k as f32 * 1e-3;
            let e = libm::exp(x as f64);
            let r = (exp(x) as f64 - e).abs() / e;
            if r > 4e-7 {
                panic!("x {x}: {} vs {e}", exp(x));
            }
            worst = worst.max(r);
        }
        assert!(worst < 4e-7, "{worst}");
        assert_eq!(exp(-100.0), 0.0);
        assert_eq!(exp(f32::NEG_INFINITY), 0.0);
        assert_eq!(exp(f32::NAN), 0.0);
        assert!(exp(1000.0).is_finite());
    }

    #[test]
    fn one_minus_exp_neg_matches_libm() {
        let mut worst = 0.0f64;
        for k in 0..=40_000 {
            let x = (k as f32 * 1e-3).max(1e-12) * if k < 100 { 1e-6 } else { 1.0 };
            let e = -libm::expm1(-(x as f64));
            worst = worst.max((one_minus_exp_neg(x) as f64 - e).abs() / e);
        }
        assert!(worst < 4e-7, "{worst}");
    }

    #[test]
    fn asin_and_log1p_match_libm() {
        let mut worst = (0.0f64, 0.0f64);
        for k in -20_000..=20_000 {
            let x = k as f32 / 20_000.0;
            let e = libm::asin(x as f64);
            let d = (asin(x) as f64 - e).abs() / e.abs().max(1e-30);
            worst.0 = worst.0.max(if x == 0.0 { 0.0 } else { d });
        }
        for k in -10_000i32..=40_000 {
            // x from −0.99 to 4 (y = 1 + x normal), and tiny arguments either side of 0.
            let x = if k.abs() < 100 {
                k as f32 * 1e-9
            } else {
                k as f32 * 9.9e-5
            };
            let e = libm::log1p(x as f64);
            let d = (log1p(x) as f64 - e).abs() / e.abs().max(1e-30);
            worst.1 = worst.1.max(if x == 0.0 { 0.0 } else { d });
        }
        assert!(worst.0 < 4e-7 && worst.1 < 4e-7, "{worst:?}");
        assert_eq!(asin(2.0), core::f32::consts::FRAC_PI_2);
        assert_eq!(asin(f32::NAN), -core::f32::consts::FRAC_PI_2);
        assert_eq!(log1p(-1.0), f32::NEG_INFINITY);
        let tiny = log1p(-1.0 + 6e-8) as f64;
        assert!(
            (tiny - libm::log((6e-8f32 - 1.0 + 1.0) as f64)).abs() < 1e-5,
            "{tiny}"
        );
    }
}
