//! Attenuation A_p(h) of the smooth-fiber path of order p (docs/theory.md §1.5, §2.4).

use fiberlut::Rgb;

use super::fresnel::fresnel_dielectric;
use super::geometry::Entry;

/// Per-lobe attenuations [A_R, A_TT, A_TRT, A_res] of one smooth entry, RGB.
///
/// With f = F(η, cos θ cos γi) and T = exp(−σa ℓ), ℓ = 2 cos γt / cos θt:
/// A₀ = f, A₁ = (1 − f)² T, A₂ = (1 − f)² f T², and the residual of all p ≥ 3 in closed form,
/// A₃₊ = Σ_{p≥3} (1 − f)² f^{p−1} T^p = (1 − f)² f² T³ / (1 − f T) (Chiang et al. 2016, Eq. 6;
/// pbrt-v4 `Ap`). Internal Fresnel factors equal the external f (docs/theory.md §1.5).
///
/// 1 − fT is evaluated as (1 − f) + f(1 − T) with 1 − T = −expm1(−σa ℓ), so the residual
/// is exact at σa = 0, where it equals (1 − f) f², and is 0 (not 0/0) at f = 1, T = 1.
pub fn attenuations(entry: &Entry, eta: f64, sigma_a: Rgb<f64>) -> [Rgb<f64>; 4] {
    let f = fresnel_dielectric(entry.cos_incidence, eta);
    let l = entry.chord();
    let mut a = [Rgb::zero(); 4];
    a[0] = Rgb::splat(f);
    for c in 0..3 {
        let x = sigma_a.0[c] * l;
        let t = (-x).exp();
        let one_minus_t = -(-x).exp_m1();
        let g = (1.0 - f) * (1.0 - f);
        a[1].0[c] = g * t;
        a[2].0[c] = g * f * t * t;
        let denom = (1.0 - f) + f * one_minus_t;
        // (1−f)²/denom ≤ (1−f): bounded; denom = 0 only when f = 1, where (1−f)² = 0 too.
        a[3].0[c] = if denom > 0.0 {
            g / denom * f * f * t * t * t
        } else {
            0.0
        };
    }
    a
}

/// Transmittance of one internal chord, T = exp(−σa ℓ).
pub fn transmittance(entry: &Entry, sigma_a: Rgb<f64>) -> Rgb<f64> {
    let l = entry.chord();
    sigma_a.map(|s| (-s * l).exp())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_values_physics_5_4() {
        let a = attenuations(&Entry::new(0.0, 1.55, 0.0), 1.55, Rgb::zero());
        let want = [0.046520569, 0.90912303, 0.04229292, 0.0020634852];
        for p in 0..4 {
            assert!((a[p].0[0] - want[p]).abs() < 1e-8, "p={p}: {}", a[p].0[0]);
        }
        let a = attenuations(&Entry::new(0.5, 1.55, 0.3), 1.55, Rgb::splat(0.5));
        let want = [0.049426616, 0.34350039, 0.0064542244, 0.00012359438];
        for p in 0..4 {
            assert!(
                (a[p].0[1] - want[p]).abs() < 1e-8 * want[p].max(1e-3) * 1e3,
                "p={p}: {}",
                a[p].0[1]
            );
        }
    }

    #[test]
    fn sums_to_one_without_absorption() {
        for k in 0..=100 {
            let h = -1.0 + 0.02 * k as f64;
            for &t in &[0.0, 0.7, 1.5, core::f64::consts::FRAC_PI_2] {
                let a = attenuations(&Entry::new(h, 1.55, t), 1.55, Rgb::zero());
                let s: f64 = a.iter().map(|x| x.0[0]).sum();
                assert!((s - 1.0).abs() < 1e-14, "h={h} θ={t}: {s}");
            }
        }
    }
}
