//! Absorption coefficient σa inside the fiber, per unit fiber radius, RGB.

use fiberlut::Rgb;

/// Eumelanin absorption per unit concentration (pbrt-v4 `SigmaAFromConcentration`, after
/// d'Eon et al. 2011), per unit radius, RGB.
pub const EUMELANIN_SIGMA_A: [f64; 3] = [0.419, 0.697, 1.37];
/// Pheomelanin absorption per unit concentration, as above.
pub const PHEOMELANIN_SIGMA_A: [f64; 3] = [0.187, 0.4, 1.05];

/// σa = c_eu (0.419, 0.697, 1.37) + c_ph (0.187, 0.4, 1.05) (docs/conventions.md).
pub fn sigma_a_from_melanin(eumelanin: f64, pheomelanin: f64) -> Rgb<f64> {
    Rgb(core::array::from_fn(|c| {
        eumelanin * EUMELANIN_SIGMA_A[c] + pheomelanin * PHEOMELANIN_SIGMA_A[c]
    }))
}

/// Smallest colour channel accepted by [`sigma_a_from_color`]: ln 0 is −∞, and 1e-5 already
/// means σa ≈ 3.8 per radius (Moonray and Cycles ports clamp the same way).
pub const COLOR_MIN: f64 = 1e-5;

/// Invert Chiang et al. 2016's multiple-scattering fit: the σa whose fiber "looks like"
/// colour `c` (each channel in (0, 1]) at azimuthal roughness `beta_n` (pbrt-v4
/// `SigmaAFromReflectance`):
///
///   σa = (ln c / (5.969 − 0.215 βn + 2.532 βn² − 10.73 βn³ + 5.574 βn⁴ + 0.245 βn⁵))².
///
/// Channels are clamped to [`COLOR_MIN`, 1].
pub fn sigma_a_from_color(color: Rgb<f64>, beta_n: f64) -> Rgb<f64> {
    let b = beta_n;
    let d = 5.969 - 0.215 * b + 2.532 * b * b - 10.73 * b.powi(3)
        + 5.574 * b.powi(4)
        + 0.245 * b.powi(5);
    color.map(|c| {
        let l = c.clamp(COLOR_MIN, 1.0).ln() / d;
        l * l
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn color_inversion_reference() {
        // docs/theory.md §5.5 at βn = 0.3.
        let s = sigma_a_from_color(Rgb::new(0.1, 0.5, 0.9), 0.3);
        assert!((s.0[0] - 0.15290954).abs() < 1e-7);
        assert!((s.0[1] - 0.013856519).abs() < 1e-8);
        assert!((s.0[2] - 0.00032015404).abs() < 1e-10);
    }

    #[test]
    fn melanin() {
        let s = sigma_a_from_melanin(1.3, 0.2);
        assert!((s.0[0] - (1.3 * 0.419 + 0.2 * 0.187)).abs() < 1e-15);
    }
}
