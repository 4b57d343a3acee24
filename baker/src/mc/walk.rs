//! Multiple scattering on a rough dielectric interface: the random walk on the Smith
//! microsurface of Heitz, Hanika, d'Eon, Dachsbacher 2016, "Multiple-scattering microfacet
//! BSDFs with the Smith model" (the dielectric case), written for a local frame whose z axis is
//! the mesonormal ν on the incident side.
//!
//! The microsurface is a random height field with Smith's statistics: Beckmann slopes of rms
//! β, heights uncorrelated with slopes, height distribution P₁ with CDF C₁. A ray is described
//! by its direction and its height, here by ℓ = ln C₁(h) ≤ 0 (ℓ = 0 above every facet). The
//! result does not depend on P₁ (Heitz et al., §4), which only has to be symmetric so that the
//! surface seen from the lower medium has the same statistics with h → −h: C₁(−h) = 1 − C₁(h).
//!
//! One step, for a ray travelling in direction d at height ℓ, with E ~ Exp(1) and Λ = Λ(|d_z|)
//! the Beckmann Smith Λ (microfacet.rs):
//! * **Next height** (Heitz et al., Eq. 18 and its downward counterpart). Upward (d_z > 0) the
//!   probability of no intersection up to height h' is (C₁(h)/C₁(h'))^Λ, so the next
//!   intersection is at ℓ' = ℓ + E/Λ and the ray leaves when ℓ' ≥ 0 (probability
//!   C₁(h)^Λ = G₁(d, h)). Downward the exponent is 1 + Λ: ℓ' = ℓ − E/(1 + Λ), always an
//!   intersection.
//! * **Phase function** (Heitz et al., Eq. 21, dielectric): a facet m ~ D_ω(m), the visible
//!   normals of ω = −d (vndf.rs); reflection with probability F(ω·m), else refraction (exact
//!   dielectric Fresnel, TIR included). Sampling is exact, so the path weight stays 1.
//! * **Crossing the interface**: a refraction moves the ray into the other medium; the frame is
//!   flipped (z → −z), the height becomes ℓ ← ln(1 − e^ℓ) and η_rel ← 1/η_rel.
//!
//! The walk ends when the ray leaves the microsurface upward in the frame of its medium: a
//! reflection if that is the incident medium, a transmission otherwise. Every ray leaves with
//! probability 1 (energy is conserved exactly); [`MAX_EVENTS`] bounds the walk.

use super::microfacet::{basis, reflect, refract, smith_lambda, V3};
use super::rng::PathRng;
use super::vndf::{exp1, sample_visible};
use crate::physics::fresnel::{fresnel_dielectric, refracted_cos};

/// Largest number of scattering events on the microsurface of one interface; a walk that
/// would need more is abandoned and its energy is booked as lost.
pub const MAX_EVENTS: u32 = 256;

/// The outcome of one walk.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scatter {
    /// Left on the incident side (a reflection), direction in the frame given.
    Reflected(V3),
    /// Left on the other side (a transmission).
    Transmitted(V3),
    /// More than [`MAX_EVENTS`] events.
    Cap,
}

/// Scatter the unit direction `w_in` (pointing away from the surface, w_in·ν ≥ 0) on the
/// rough interface about the unit normal `nu` (toward the incident side), rms slope `beta`,
/// relative index `eta` = n_t/n_i. Directions are in the caller's frame.
#[inline]
pub fn scatter(w_in: V3, nu: V3, beta: f64, eta: f64, rng: &mut PathRng) -> Scatter {
    let (t1, t2) = basis(nu);
    let wi = V3(w_in.dot(t1), w_in.dot(t2), w_in.dot(nu));
    let back = |d: V3| t1.scale(d.0).plus(t2.scale(d.1)).plus(nu.scale(d.2));
    match walk_local(wi, beta, eta, rng) {
        Scatter::Reflected(d) => Scatter::Reflected(back(d)),
        Scatter::Transmitted(d) => Scatter::Transmitted(back(d)),
        Scatter::Cap => Scatter::Cap,
    }
}

/// The walk in the local frame (z = ν): `wi` points away from the surface on the z > 0 side.
#[inline]
pub fn walk_local(wi: V3, beta: f64, eta: f64, rng: &mut PathRng) -> Scatter {
    walk_counted(wi, beta, eta, rng).0
}

/// [`walk_local`] with the number of scattering events it took.
#[inline(always)]
pub fn walk_counted(wi: V3, beta: f64, eta: f64, rng: &mut PathRng) -> (Scatter, u32) {
    if beta == 0.0 {
        // The smooth interface: one event on m = ν.
        let c = wi.2.max(0.0);
        let f = fresnel_dielectric(c, eta);
        let xi = rng.uniform();
        let out = match refracted_cos(c, eta) {
            Some(ct) if xi >= f => Scatter::Transmitted(refract(wi, V3(0.0, 0.0, 1.0), c, ct, eta)),
            _ => Scatter::Reflected(reflect(wi, V3(0.0, 0.0, 1.0), c)),
        };
        return (out, 1);
    }
    // Travel direction in the frame of the current medium (z toward that medium), its height
    // ℓ = ln C₁(h), and whether that medium is the lower (transmitted) one.
    let mut d = wi.flip();
    let mut ell = 0.0f64;
    let mut lower = false;
    let mut eta_side = eta;
    for k in 0..MAX_EVENTS {
        let e = exp1(rng);
        let lam = smith_lambda(d.2.abs(), beta);
        if d.2 > 0.0 {
            // Λ = 0 (steep upward): E/Λ = ∞, the ray leaves. Λ = ∞ (grazing): it intersects
            // where it is.
            ell += e / lam;
            if ell >= 0.0 {
                let out = if lower {
                    Scatter::Transmitted(V3(d.0, d.1, -d.2))
                } else {
                    Scatter::Reflected(d)
                };
                return (out, k);
            }
        } else {
            ell -= e / (1.0 + lam);
        }
        let om = d.flip();
        let m = sample_visible(om, beta, rng);
        // ω·m > 0 by construction; rounding can leave it at −1e-17, taken as grazing.
        let c = om.dot(m).clamp(0.0, 1.0);
        let f = fresnel_dielectric(c, eta_side);
        let xi = rng.uniform();
        match refracted_cos(c, eta_side) {
            Some(ct) if xi >= f => {
                let t = refract(om, m, c, ct, eta_side);
                d = V3(t.0, t.1, -t.2);
                lower = !lower;
                eta_side = 1.0 / eta_side;
                // C₁(−h) = 1 − C₁(h). At ℓ = 0 (C₁ = 1) the other side's C₁ is 0; it is kept
                // at the smallest normal f64 so that ℓ stays finite (a height below every
                // facet to 1e-308, never reached by a sampled height in practice).
                ell = libm::log((-libm::expm1(ell)).max(f64::MIN_POSITIVE));
            }
            _ => d = reflect(om, m, c),
        }
    }
    (Scatter::Cap, MAX_EVENTS)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mc::microfacet::sample_beckmann;

    fn dir(theta: f64) -> V3 {
        V3(libm::sin(theta), 0.0, libm::cos(theta))
    }

    /// Every walk ends on the side its label names, with a unit direction, and none reaches
    /// the event cap at these roughnesses (energy is conserved exactly).
    #[test]
    fn walk_conserves_energy_and_sides() {
        for &(beta, eta) in &[(0.1, 1.55), (0.5, 1.55), (1.0, 1.0 / 1.55), (0.8, 1.55)] {
            for theta in [0.0f64, 0.8, 1.4, 1.55] {
                let wi = dir(theta);
                let mut rng = PathRng::new(21, theta.to_bits(), 0);
                for _ in 0..20_000 {
                    match walk_local(wi, beta, eta, &mut rng) {
                        Scatter::Reflected(d) => {
                            assert!(d.2 > 0.0 && (d.dot(d) - 1.0).abs() < 1e-12)
                        }
                        Scatter::Transmitted(d) => {
                            assert!(d.2 < 0.0 && (d.dot(d) - 1.0).abs() < 1e-12)
                        }
                        Scatter::Cap => panic!("β={beta} θ={theta}: event cap"),
                    }
                }
            }
        }
    }

    /// The single-scattering part of the walk is the height-correlated Smith BSDF:
    /// P(one event, reflected) = E_{m∼D cos}[F ⟨ωi·m⟩/(cos θi cos θm) · 1/(1 + Λi + Λo)] and
    /// P(one event, transmitted) = E[(1 − F) ⟨ωi·m⟩/(cos θi cos θm) B(1 + Λi, 1 + Λo)]
    /// (Heitz et al. 2016: the visible normals carry 1/(1 + Λi), the first height has density
    /// (1 + Λi) c^Λi in c = C₁(h), and the escape below is (1 − c)^Λo, so ∫₀¹ gives
    /// (1 + Λi) B(1 + Λi, 1 + Λo)). The walk
    /// is counted by its events; the reference uses Option A sampling (microfacet.rs), an
    /// independent sampler of the facets.
    #[test]
    fn single_event_part_is_height_correlated_smith() {
        let beta = 0.6;
        let eta = 1.55;
        let nu = V3(0.0, 0.0, 1.0);
        let beta_fn =
            |x: f64, y: f64| libm::exp(libm::lgamma(x) + libm::lgamma(y) - libm::lgamma(x + y));
        for theta in [0.5f64, 1.3] {
            let wi = dir(theta);
            let ci = wi.2;
            let li = smith_lambda(ci, beta);
            let n = 400_000;
            let mut rng = PathRng::new(22, 0, 0);
            let (mut r1, mut t1) = (0u64, 0u64);
            for _ in 0..n {
                match walk_counted(wi, beta, eta, &mut rng) {
                    (Scatter::Reflected(_), 1) => r1 += 1,
                    (Scatter::Transmitted(_), 1) => t1 += 1,
                    _ => {}
                }
            }
            let (mut rs, mut rs2, mut ts, mut ts2) = (0.0, 0.0, 0.0, 0.0);
            for _ in 0..n {
                let (m, cm) = sample_beckmann(nu, beta, rng.uniform(), rng.uniform());
                let c = wi.dot(m);
                if c <= 0.0 {
                    continue;
                }
                let g = c / (ci * cm);
                let f = fresnel_dielectric(c, eta);
                let r = reflect(wi, m, c);
                if r.2 > 0.0 {
                    let x = f * g / (1.0 + li + smith_lambda(r.2, beta));
                    rs += x;
                    rs2 += x * x;
                }
                if let Some(ct) = refracted_cos(c, eta) {
                    let t = refract(wi, m, c, ct, eta);
                    if t.2 < 0.0 {
                        let lo = smith_lambda(-t.2, beta);
                        let x = (1.0 - f) * g * beta_fn(1.0 + li, 1.0 + lo);
                        ts += x;
                        ts2 += x * x;
                    }
                }
            }
            let nf = n as f64;
            for (name, count, s, s2) in [("R", r1, rs, rs2), ("T", t1, ts, ts2)] {
                let p = count as f64 / nf;
                let want = s / nf;
                let se = (p * (1.0 - p) / nf + (s2 / nf - want * want) / nf).sqrt();
                assert!(
                    (p - want).abs() < 4.0 * se,
                    "θ={theta} {name}: walk {p} vs {want} ± {se}"
                );
            }
        }
    }

    /// Reflection at one event uses the walk's own code path: the fraction of walks with a
    /// single event approaches 1 as β → 0, and at β = 0 the walk is the smooth Fresnel split.
    #[test]
    fn smooth_limit() {
        let wi = dir(0.7);
        let f = fresnel_dielectric(wi.2, 1.55);
        let mut rng = PathRng::new(23, 0, 0);
        let n = 200_000;
        let mut refl = 0;
        for _ in 0..n {
            match walk_local(wi, 1e-6, 1.55, &mut rng) {
                Scatter::Reflected(d) => {
                    assert!((d.0 + wi.0).abs() < 1e-4 && (d.2 - wi.2).abs() < 1e-4);
                    refl += 1;
                }
                Scatter::Transmitted(_) => {}
                Scatter::Cap => panic!("cap"),
            }
        }
        let p = refl as f64 / n as f64;
        assert!(
            (p - f).abs() < 4.0 * (f * (1.0 - f) / n as f64).sqrt(),
            "{p} vs {f}"
        );
    }
}
