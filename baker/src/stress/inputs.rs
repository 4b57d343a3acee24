//! The inputs of the stress checks: exact-boundary values and the random point generator.

use super::*;

/// The largest f64 below positive `x`.
pub(super) fn below(x: f64) -> f64 {
    f64::from_bits(x.to_bits() - 1)
}

/// Exact-boundary longitudinal angles, radians: ±π/2, one ulp inside each, 0.
pub fn theta_extremes() -> [f64; 5] {
    [-HALF_PI, -below(HALF_PI), 0.0, below(HALF_PI), HALF_PI]
}

/// Exact-boundary relative azimuths, radians: 0, −0, ±π, one ulp inside ±π.
pub fn phi_extremes() -> [f64; 6] {
    [0.0, -0.0, PI, -PI, below(PI), -below(PI)]
}

/// The same angles rounded to f32, plus the f32 one-ulp-inside values (the f32 nearest π/2
/// lies above π/2, so rounding alone does not give a value inside the domain).
pub(super) fn f32_extremes(x: &[f64]) -> Vec<f32> {
    let mut v: Vec<f32> = Vec::new();
    for &a in x {
        let f = a as f32;
        for g in [f, if f != 0.0 { f32_inside(f) } else { f }] {
            if !v.iter().any(|&w| w.to_bits() == g.to_bits()) {
                v.push(g);
            }
        }
    }
    v
}

/// The f32 one ulp closer to zero than `x` (x ≠ 0).
pub(super) fn f32_inside(x: f32) -> f32 {
    f32::from_bits(x.to_bits() - 1)
}

/// Exact-boundary uniform numbers for the sampler: 0, 1 − ulp, 1 (the sampler documents
/// [0, 1) and must clamp 1).
pub const U_EXTREMES: [f32; 3] = [0.0, 1.0 - f32::EPSILON / 2.0, 1.0];
