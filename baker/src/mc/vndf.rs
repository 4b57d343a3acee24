//! The distribution of visible Beckmann normals (Heitz & d'Eon 2014, "Importance Sampling
//! Microfacet-Based BSDFs using the Distribution of Visible Normals"), for a direction ω on
//! either side of the mean plane: D_ω(m) = ⟨ω·m⟩ D(m) / ∫ ⟨ω·m'⟩ D(m') dm'.
//!
//! In slope space (m ∝ (−x, −y, 1)) with the x axis along ω's azimuth and slopes stretched to
//! unit roughness (x̃ = x/β, ỹ = y/β), ⟨ω·m⟩ D(m) dm ∝ (a − x̃)⁺ e^{−x̃²−ỹ²} dx̃ dỹ with
//! a = cos θω / (β sin θω) (signed: a < 0 for ω below the mean plane). So ỹ ~ N(0, ½) and x̃
//! has the density
//!
//!   p_a(x̃) = (a − x̃)⁺ e^{−x̃²} / Z(a),  Z(a) = a (√π/2) erfc(−a) + ½ e^{−a²}.
//!
//! Sampling is exact, by rejection (no Newton inversion, no fitted approximations):
//! * a ≥ 0: envelope (a + |x̃|) e^{−x̃²} of mass a√π + 1, a mixture of N(0, ½) and a signed
//!   Rayleigh variable; accept with (a − x̃)⁺/(a + |x̃|). The accept rate is Z(a)/(a√π + 1) ≥ ½.
//! * a < 0: with t = a − x̃ > 0 and b = −a, the density is ∝ e^{−b²} · t e^{−2bt} · e^{−t²}:
//!   for b ≤ 1/√2 propose t from t e^{−t²} (Rayleigh) and accept with e^{−2bt}; otherwise
//!   propose t ~ Gamma(2, 2b) and accept with e^{−t²} (the better of the two; their
//!   accept rates differ by the factor 2b²).
//!
//! There is no inversion (`invert`) here: the random walk only samples.

use super::microfacet::V3;
use super::rng::PathRng;

const SQRT_PI: f64 = 1.772_453_850_905_516;

/// Above this a the rejection step accepts with probability 1 − O(|x̃|/a) < 1e-12 for any
/// x̃ a Gaussian can produce in f64, and a = ∞ (ω along the normal, or β = 0) would give
/// ∞/∞: the x̃ proposal is returned as is.
const A_HUGE: f64 = 1e13;

/// An exponential variable E ~ Exp(1): −ln(1 − ξ), with 1 − ξ ∈ (0, 1], so E ∈ [0, 37].
#[inline(always)]
pub fn exp1(rng: &mut PathRng) -> f64 {
    -libm::log(1.0 - rng.uniform())
}

/// Two independent N(0, ½) variables (Box–Muller with r² = E ~ Exp(1)).
#[inline(always)]
fn normal_pair(rng: &mut PathRng) -> (f64, f64) {
    let r = exp1(rng).sqrt();
    let (s, c) = libm::sincos(core::f64::consts::TAU * rng.uniform());
    (r * c, r * s)
}

/// Z(a) = ∫ (a − x)⁺ e^{−x²} dx = a (√π/2) erfc(−a) + ½ e^{−a²}.
pub fn z_norm(a: f64) -> f64 {
    a * (0.5 * SQRT_PI) * libm::erfc(-a) + 0.5 * libm::exp(-a * a)
}

/// The density p_a(x̃) of the stretched visible slope along ω's azimuth.
pub fn pdf_slope(a: f64, x: f64) -> f64 {
    (a - x).max(0.0) * libm::exp(-x * x) / z_norm(a)
}

/// A stretched visible slope x̃ ~ p_a.
#[inline]
pub fn sample_slope(a: f64, rng: &mut PathRng) -> f64 {
    if a >= 0.0 {
        if a > A_HUGE {
            return normal_pair(rng).0;
        }
        let k = a * SQRT_PI;
        loop {
            let x = if rng.uniform() * (k + 1.0) < k {
                normal_pair(rng).0
            } else {
                // Signed Rayleigh: density |x| e^{−x²} over ℝ.
                let r = exp1(rng).sqrt();
                if rng.uniform() < 0.5 {
                    r
                } else {
                    -r
                }
            };
            if rng.uniform() * (a + x.abs()) < a - x {
                return x;
            }
        }
    }
    let b = -a;
    loop {
        let t = if b <= core::f64::consts::FRAC_1_SQRT_2 {
            let t = exp1(rng).sqrt();
            if rng.uniform() >= libm::exp(-2.0 * b * t) {
                continue;
            }
            t
        } else {
            // Gamma(2, 2b): the sum of two Exp(2b).
            let t = (exp1(rng) + exp1(rng)) / (2.0 * b);
            if rng.uniform() >= libm::exp(-t * t) {
                continue;
            }
            t
        };
        return a - t;
    }
}

/// A microfacet normal m ~ D_ω(m) about the local normal (0, 0, 1), for a unit ω on either
/// side of the mean plane (ω not straight down, where no facet is visible), Beckmann rms slope
/// `beta` > 0. Returns m (unit, m.z > 0); ω·m > 0 up to rounding.
#[inline]
pub fn sample_visible(om: V3, beta: f64, rng: &mut PathRng) -> V3 {
    let sin = (om.0 * om.0 + om.1 * om.1).sqrt();
    let (cphi, sphi) = if sin > 0.0 {
        (om.0 / sin, om.1 / sin)
    } else {
        (1.0, 0.0)
    };
    // sin = 0 gives a = ±∞: D cos θm about the normal (ω up), or the far tail (ω down).
    let a = om.2 / (beta * sin);
    let xt = sample_slope(a, rng);
    let (_, yt) = normal_pair(rng);
    let (x, y) = (beta * xt, beta * yt);
    let sx = cphi * x - sphi * y;
    let sy = sphi * x + cphi * y;
    let inv = 1.0 / (1.0 + sx * sx + sy * sy).sqrt();
    V3(-sx * inv, -sy * inv, inv)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mc::microfacet::{sample_beckmann, smith_lambda};
    use crate::physics::quadrature::GaussLegendre;

    /// Z(a) against quadrature of (a − x)⁺ e^{−x²}, and Z(a) = √π cos θ (1 + Λ) / (β sin θ)
    /// for ω above the plane: the projected area ∫⟨ω·m⟩D dm = cos θω (1 + Λ) is
    /// β sin θω Z(a)/√π in stretched slope space.
    #[test]
    fn normalization() {
        let gl = GaussLegendre::new(64);
        for a in [-2.5, -0.7, -0.1, 0.0, 0.3, 1.0, 3.0] {
            let q: f64 = (0..40)
                .map(|k| {
                    let lo = a - 12.0 + 12.0 * k as f64 / 40.0;
                    gl.integrate(lo, lo + 0.3, |x| (a - x).max(0.0) * libm::exp(-x * x))
                })
                .sum();
            let z = z_norm(a);
            assert!(
                (q - z).abs() < 1e-12 * z.max(1e-300) + 1e-15,
                "a={a}: {q} vs {z}"
            );
        }
        let beta = 0.4;
        for theta in [0.3f64, 1.0, 1.4] {
            let (s, c) = (libm::sin(theta), libm::cos(theta));
            let a = c / (beta * s);
            let want = c * (1.0 + smith_lambda(c, beta)) / (beta * s) * SQRT_PI;
            assert!((z_norm(a) - want).abs() < 1e-12 * want, "θ={theta}");
        }
    }

    /// The slope sampler against its density: 40 bins, each within 4σ, for a on both sides.
    #[test]
    fn slope_sampler_matches_density() {
        let gl = GaussLegendre::new(16);
        for a in [-1.5, -0.4, 0.0, 0.5, 2.0] {
            let (lo, hi) = (a - 4.0, a);
            let nb = 40;
            let mut counts = vec![0u64; nb];
            let n = 200_000u64;
            let mut rng = PathRng::new(11, 0, 0);
            let mut outside = 0u64;
            for _ in 0..n {
                let x = sample_slope(a, &mut rng);
                assert!(x <= a);
                let k = ((x - lo) / (hi - lo) * nb as f64).floor();
                if k < 0.0 {
                    outside += 1;
                } else {
                    counts[(k as usize).min(nb - 1)] += 1;
                }
            }
            let mut total_p = 0.0;
            for (k, &cnt) in counts.iter().enumerate() {
                let (b0, b1) = (
                    lo + (hi - lo) * k as f64 / nb as f64,
                    lo + (hi - lo) * (k + 1) as f64 / nb as f64,
                );
                let p = gl.integrate(b0, b1, |x| pdf_slope(a, x));
                total_p += p;
                let want = p * n as f64;
                let z = (cnt as f64 - want) / want.max(1.0).sqrt();
                assert!(z.abs() < 4.0, "a={a} bin {k}: {cnt} vs {want:.1}");
            }
            let want = (1.0 - total_p) * n as f64;
            assert!((outside as f64 - want).abs() < 4.0 * want.max(1.0).sqrt() + 1.0);
        }
    }

    /// E_{m ~ D_ω}[g(m)] equals E_{m ~ D cos}[g(m) ⟨ω·m⟩ / (cos θm ∫⟨ω·m⟩D)] for a test
    /// function g, here g = m.x (the mean visible tilt): the sampler against Option A.
    #[test]
    fn visible_normals_against_weighted_d_cos() {
        let beta = 0.5;
        let nu = V3(0.0, 0.0, 1.0);
        for theta in [0.4f64, 1.2, 1.9] {
            let om = V3(libm::sin(theta), 0.0, libm::cos(theta));
            let n = 400_000;
            let mut rng = PathRng::new(12, 1, 0);
            let (mut s, mut s2) = (0.0, 0.0);
            for _ in 0..n {
                let m = sample_visible(om, beta, &mut rng);
                assert!(om.dot(m) > -1e-12);
                s += m.0;
                s2 += m.0 * m.0;
            }
            let mean = s / n as f64;
            let se = ((s2 / n as f64 - mean * mean) / n as f64).sqrt();
            let (mut num, mut den, mut q2) = (0.0, 0.0, 0.0);
            for _ in 0..n {
                let (m, cm) = sample_beckmann(nu, beta, rng.uniform(), rng.uniform());
                let wgt = om.dot(m).max(0.0) / cm;
                num += wgt * m.0;
                den += wgt;
                q2 += (wgt * m.0).powi(2);
            }
            let want = num / den;
            let se2 =
                ((q2 / n as f64 - (num / n as f64).powi(2)) / n as f64).sqrt() / (den / n as f64);
            let tol = 4.0 * (se * se + se2 * se2).sqrt();
            assert!(
                (mean - want).abs() < tol,
                "θ={theta}: {mean} vs {want} ± {tol}"
            );
        }
    }
}
