//! The rough interface of the Monte Carlo: Beckmann microfacets with Smith masking
//! (docs/theory.md §3.3), and the small vector algebra the tracer needs.
//!
//! Choices (docs/theory.md §3.3, §3.7):
//! * **Sampling**: Option A, m ∝ D(m) cos θm about the mesonormal ν:
//!   tan²θm = −β² ln(1 − ξ₁), φm = 2πξ₂ (exact inversion of the Beckmann D·cos CDF).
//! * **Masking**: the *separable* Smith form G₂(ωin, ωout, m) = G₁(ωin, m) G₁(ωout, m) with the
//!   exact Beckmann Λ (f64 erfc, not Walter's rational fit), on every interface.
//! * **Weight** (Walter et al. 2007, Eq. 41): g = |ωin·m| G₂ / (|ωin·ν| |m·ν|), the same for a
//!   reflection and a refraction; Fresnel is applied by choosing the event with probability F.
//!   Power (particle) tracing carries no η² radiance factors (docs/theory.md §3.2).

/// A 3-vector in the fiber frame (a, b, u) of docs/theory.md §1.1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct V3(pub f64, pub f64, pub f64);

impl V3 {
    #[inline(always)]
    pub fn dot(self, o: V3) -> f64 {
        self.0 * o.0 + self.1 * o.1 + self.2 * o.2
    }
    #[inline(always)]
    pub fn scale(self, s: f64) -> V3 {
        V3(self.0 * s, self.1 * s, self.2 * s)
    }
    #[inline(always)]
    pub fn plus(self, o: V3) -> V3 {
        V3(self.0 + o.0, self.1 + o.1, self.2 + o.2)
    }
    #[inline(always)]
    pub fn flip(self) -> V3 {
        V3(-self.0, -self.1, -self.2)
    }
}

/// An orthonormal pair (t₁, t₂) completing the unit vector `n` to a right-handed frame
/// (Duff et al. 2017, "Building an Orthonormal Basis, Revisited", Listing 3). Branch-free
/// apart from the sign, and exact to rounding for every unit `n`.
#[inline(always)]
pub fn basis(n: V3) -> (V3, V3) {
    let sign = 1.0f64.copysign(n.2);
    let a = -1.0 / (sign + n.2);
    let b = n.0 * n.1 * a;
    (
        V3(1.0 + sign * n.0 * n.0 * a, sign * b, -sign * n.0),
        V3(b, sign + n.1 * n.1 * a, -n.1),
    )
}

/// Draw a microfacet normal m about the unit normal `nu` with density D(m)(m·ν) (Beckmann,
/// rms slope `beta`), from two uniforms. Returns (m, m·ν).
///
/// The Beckmann slope density is P₂₂ = exp(−tan²θ/β²)/(πβ²); D(m) cos θm dω_m = P₂₂ d²slope,
/// whose radial CDF is 1 − exp(−tan²θm/β²), inverted as tan²θm = −β² ln(1 − ξ₁).
/// β = 0 gives m = ν exactly (the smooth interface).
#[inline(always)]
pub fn sample_beckmann(nu: V3, beta: f64, xi1: f64, xi2: f64) -> (V3, f64) {
    // 1 − ξ₁ ∈ (0, 1]: the log is finite.
    let tan2 = -beta * beta * libm::log(1.0 - xi1);
    let cos_m = 1.0 / (1.0 + tan2).sqrt();
    let sin_m = tan2.sqrt() * cos_m;
    let (s, c) = libm::sincos(core::f64::consts::TAU * xi2);
    let (t1, t2) = basis(nu);
    let m = t1
        .scale(sin_m * c)
        .plus(t2.scale(sin_m * s))
        .plus(nu.scale(cos_m));
    (m, cos_m)
}

/// Smith's Λ for the Beckmann distribution (Walter et al. 2007, Eq. 27 with the exact erf):
///
///   Λ(ω) = (erf(a) − 1)/2 + e^{−a²}/(2a√π),  a = 1/(β tan θω) = cos θω / (β sin θω),
///
/// written as ½(e^{−a²}/(a√π) − erfc(a)) so that the small tail at large a keeps its relative
/// accuracy. `cos_w` = |ω·ν| ∈ [0, 1]. For a ≥ 6.5, Λ < 1e-21, below f64 resolution of 1 + Λ,
/// and 0 is returned (as for β = 0).
#[inline(always)]
pub fn smith_lambda(cos_w: f64, beta: f64) -> f64 {
    let c = cos_w.min(1.0);
    let s = (1.0 - c * c).max(0.0).sqrt();
    if beta * s * 6.5 <= c {
        return 0.0;
    }
    if c <= 0.0 {
        return f64::INFINITY;
    }
    let a = c / (beta * s);
    const INV_SQRT_PI: f64 = 0.564_189_583_547_756_3;
    0.5 * (libm::exp(-a * a) * INV_SQRT_PI / a - libm::erfc(a))
}

/// Smith's G₁ = 1/(1 + Λ) for a direction on the correct side of both m and ν (the χ⁺ factor
/// of docs/theory.md §3.3 is checked by the caller).
#[inline(always)]
pub fn smith_g1(cos_w: f64, beta: f64) -> f64 {
    1.0 / (1.0 + smith_lambda(cos_w, beta))
}

/// Mirror reflection of `w` (pointing away from the surface) about `m`: 2(w·m)m − w.
#[inline(always)]
pub fn reflect(w: V3, m: V3, c: f64) -> V3 {
    m.scale(2.0 * c).plus(w.flip())
}

/// Refraction of `w` (pointing away from the surface, on m's side, c = w·m > 0) through a
/// facet m with relative index `eta` = n_t/n_i, given the transmitted cosine `ct`:
/// ω_t = −w/η + (c/η − c_t) m (docs/theory.md §3.2).
#[inline(always)]
pub fn refract(w: V3, m: V3, c: f64, ct: f64, eta: f64) -> V3 {
    let inv = 1.0 / eta;
    w.scale(-inv).plus(m.scale(c * inv - ct))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mc::rng::PathRng;

    #[test]
    fn basis_is_orthonormal() {
        for &n in &[
            V3(0.0, 0.0, 1.0),
            V3(0.0, 0.0, -1.0),
            V3(0.6, 0.0, 0.8),
            V3(0.48, -0.6, -0.64),
        ] {
            let (a, b) = basis(n);
            for (x, y) in [(a, b), (a, n), (b, n)] {
                assert!(x.dot(y).abs() < 1e-15);
            }
            assert!((a.dot(a) - 1.0).abs() < 1e-15 && (b.dot(b) - 1.0).abs() < 1e-15);
        }
    }

    /// ∫ D(m) ⟨ω·m⟩ dm = (ω·ν)(1 + Λ(ω)) (docs/theory.md §3.7): with m ∝ D cos θm this is
    /// E[⟨ω·m⟩/cos θm] = cos θω (1 + Λ). It checks the sampler and Λ against each other.
    #[test]
    fn projected_area_identity() {
        let nu = V3(0.0, 0.0, 1.0);
        for &(beta, theta) in &[(0.1, 1.3), (0.3, 1.0), (0.3, 1.4), (0.5, 0.6)] {
            let w = V3(libm::sin(theta), 0.0, libm::cos(theta));
            let mut rng = PathRng::new(9, 0, 0);
            let n = 400_000;
            let (mut s, mut s2) = (0.0, 0.0);
            for _ in 0..n {
                let (m, cm) = sample_beckmann(nu, beta, rng.uniform(), rng.uniform());
                let x = w.dot(m).max(0.0) / cm;
                s += x;
                s2 += x * x;
            }
            let mean = s / n as f64;
            let se = ((s2 / n as f64 - mean * mean) / n as f64).sqrt();
            let want = libm::cos(theta) * (1.0 + smith_lambda(libm::cos(theta), beta));
            assert!(
                (mean - want).abs() < 4.0 * se,
                "β={beta} θ={theta}: {mean} vs {want} ± {se}"
            );
        }
    }

    #[test]
    fn lambda_limits() {
        assert_eq!(smith_lambda(1.0, 0.3), 0.0);
        assert_eq!(smith_lambda(0.5, 0.0), 0.0);
        assert_eq!(smith_g1(0.0, 0.1), 0.0);
        // a = 1 (β tan θ = 1): Λ = (erf(1) − 1)/2 + e^{−1}/(2√π) = 0.025127270830006.
        let c = 1.0 / (1.0f64 + 0.01).sqrt(); // tan θ = 0.1, β = 10
        let l = smith_lambda(c, 10.0);
        assert!((l - 0.025_127_270_830_006).abs() < 1e-12, "{l}");
    }

    #[test]
    fn refraction_obeys_snell() {
        let m = V3(0.0, 0.0, 1.0);
        let w = V3(0.6, 0.0, 0.8);
        let eta = 1.5;
        let c = w.dot(m);
        let ct = crate::physics::fresnel::refracted_cos(c, eta).unwrap();
        let t = refract(w, m, c, ct, eta);
        assert!((t.dot(t) - 1.0).abs() < 1e-14);
        assert!((t.0 * eta + 0.6).abs() < 1e-14 && (t.2 + ct).abs() < 1e-14);
    }
}
