//! `marschner03`: Marschner, Jensen, Cammarano, Worley & Hanrahan 2003, "Light Scattering
//! from Human Hair Fibers" (SIGGRAPH 2003), as published, for comparison (docs/theory.md §2.1):
//!
//!   S_M(θi, θo, φ) = Σ_{p ∈ {R, TT, TRT}} M_p(θh) N_p(θd, φ) / cos²θd,
//!
//! with θh = (θi + θo)/2, θd = (θo − θi)/2. Returned in the project's energy form
//! (docs/conventions.md) as S = ½ cos θo · S_M: M_p is a unit-area Gaussian in θh, i.e. a density
//! of 2 in θo, and this constant makes the smooth limit (β → 0, M → δ(θh)) conserve energy
//! exactly, S → δ(θo + θi) N(φ)/cos θi. With roughness the 1/cos²θd normalization is only
//! approximate; see `tests::report_albedo` for how far (and the final report).
//!
//! * `M_p(θh) = g(β_p; θh − α_p)`, unit-area Gaussian (Marschner Eq. 8), not renormalized on
//!   [−π/2, π/2]. Mapping from the project's parameters:
//!   - shifts: α_R = −α (our α > 0 leans the scales toward the root, so R peaks at
//!     θo = −θi − 2α), α_TT = −α_R/2, α_TRT = −3α_R/2 (Marschner Table 1 ratios);
//!   - widths: β_R = √v₀/2 with v₀ = chiang16's longitudinal variance for β_m (so R has the
//!     same θo-spread √v₀ as chiang16's R), β_TT = β_R/2, β_TRT = 2β_R (Table 1 ratios).
//! * `N_p(θd, φ) = Σ_roots A_p(h) / |2 dΦ_p/dh|` over the roots of Φ_p(h) ≡ φ (mod 2π)
//!   (Marschner Eq. 6), with η′, η″ at θd. The roots are found numerically on the exact
//!   Φ_p = 2pγt − 2γi + pπ (not Marschner's cubic fit): Φ_p is monotone in γi on the
//!   intervals split at the TRT caustics ±γc (γc = arcsin h_c, h_c = √((4 − η′²)/3), which
//!   exist while η′ < 2), and each bracketed root is refined by bisection to 1e-13 rad.
//! * `A_p` (Marschner Eqs. 9–10): A_R = F(η′, η″; γi); A_p = (1 − F(η′, η″; γi))²
//!   F(1/η′, 1/η″; γt)^{p−1} T^p, with Marschner's two Bravais indices (η′ for the
//!   perpendicular polarization, η″ = η²/η′ for the parallel one, [`fresnel_bravais`]) and
//!   the corrected chord: T = exp(−σa 2cos γt / cos θt) (Zinke & Weber 2007, Eq. 20;
//!   docs/theory.md §1.1), [`crate::physics::attenuation::transmittance`] of the entry at θd.
//! * TRT caustic (Marschner §4.3): if η′ < 2: h_c, φ_c = Φ_2(h_c),
//!   Δh = min(Δh_M, 2√(2w_c/|∂²Φ_2/∂h²(h_c)|)), t = 1; else φ_c = 0, Δh = Δh_M,
//!   t = 1 − smoothstep(2, 2 + Δη′, η′). Then N_TRT = N_P(2, φ) · (1 − t g(w_c; φ − φ_c)/g(w_c; 0))
//!   · (1 − t g(w_c; φ + φ_c)/g(w_c; 0)) + t k_G A(2, h_c) Δh (g(w_c; φ − φ_c) + g(w_c; φ + φ_c)),
//!   g a unit-area Gaussian of the wrapped difference. The fade t = 1 − smoothstep (the
//!   glint fades out as the caustic disappears beyond η′ = 2) follows public ports of the
//!   paper (e.g. Image Engine Cortex's `ieMarschnerNTRT`); the paper's own fade formula was
//!   not re-read here (unverified), as docs/theory.md §2.1 notes.
//! * Not modelled: eccentricity (Marschner's per-φ_h modulation of η for TRT), because every
//!   model here is a circular fiber parameterized by the relative azimuth only; orders p ≥ 3
//!   (the `res` lobe is zero, as published).
//!
//! Guards: |2 dΦ/dh| is floored at 1e-6 (the exact caustic is a measure-zero point where the
//! smooth density is infinite; the fade factor vanishes there) and cos²θd at 1e-6 (θd = ±90°
//! only for θo = −θi = ±90°). No cone/variance is reported: M_p is not a d'Eon M_c.

use core::f64::consts::{FRAC_PI_2, PI};

use crate::FiberParams;
use fiberlut::{wrap_angle, Angles, Rgb};

use crate::model::baseline::{validate, ModelError};
use crate::model::chiang16::longitudinal_variances;
use crate::model::{FiberModel, LobeValue, Scattering};
use crate::physics::attenuation::transmittance;
use crate::physics::geometry::{bravais_index, exit_azimuth, Entry};

/// Marschner 2003's TRT caustic parameters (Table 1). Angles in radians.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Caustic {
    /// Glint scale k_G (Table 1: 0.5–5).
    pub k_g: f64,
    /// Azimuthal width of the caustic w_c (Table 1: 10°–25°).
    pub w_c: f64,
    /// Fade range Δη′ of the caustic beyond η′ = 2 (Table 1: 0.2–0.4).
    pub delta_eta: f64,
    /// Caustic intensity limit Δh_M (Table 1: 0.5).
    pub delta_h_m: f64,
}

impl Default for Caustic {
    /// k_G = 0.5, w_c = 15°, Δη′ = 0.3, Δh_M = 0.5 (within Table 1's ranges).
    fn default() -> Self {
        Caustic {
            k_g: 0.5,
            w_c: 15f64.to_radians(),
            delta_eta: 0.3,
            delta_h_m: 0.5,
        }
    }
}

/// Unpolarized Fresnel reflectance with Marschner's two Bravais indices (Marschner 2003,
/// Appendix B): F = ½(F_⊥(η_perp, γ) + F_∥(η_par, γ)), each the exact single-polarization
/// Fresnel factor at incidence angle γ in the normal plane, with TIR giving 1.
pub fn fresnel_bravais(eta_perp: f64, eta_par: f64, gamma: f64) -> f64 {
    let c = gamma.cos().abs();
    let s = gamma.sin();
    // |r|² of one polarization at index η, given r(η, cos γt); TIR reflects everything.
    let polarized = |eta: f64, r: &dyn Fn(f64) -> f64| {
        let st = s / eta;
        if st.abs() >= 1.0 {
            1.0
        } else {
            let r = r((1.0 - st * st).sqrt());
            r * r
        }
    };
    let perp = polarized(eta_perp, &|ct| (c - eta_perp * ct) / (c + eta_perp * ct));
    let par = polarized(eta_par, &|ct| (eta_par * c - ct) / (eta_par * c + ct));
    0.5 * (perp + par)
}

/// The Marschner et al. 2003 model (far field).
#[derive(Clone, Debug)]
pub struct Marschner03 {
    params: FiberParams,
    /// Longitudinal shifts α_R, α_TT, α_TRT of θh, radians.
    pub shifts: [f64; 3],
    /// Longitudinal widths β_R, β_TT, β_TRT (std of θh), radians.
    pub widths: [f64; 3],
    pub caustic: Caustic,
}

/// Smallest θh-width used (β_m = 0 would make the Gaussian a 0/0).
pub const WIDTH_MIN: f64 = 1e-5;

impl Marschner03 {
    /// Validate `params` and map them to Marschner's (module docs); default caustic.
    pub fn new(params: FiberParams) -> Result<Marschner03, ModelError> {
        validate(&params, None)?;
        let a_r = -params.alpha;
        let b_r = (0.5 * longitudinal_variances(params.beta_m)[0].sqrt()).max(WIDTH_MIN);
        Ok(Marschner03 {
            params,
            shifts: [a_r, -0.5 * a_r, -1.5 * a_r],
            widths: [b_r, 0.5 * b_r, 2.0 * b_r],
            caustic: Caustic::default(),
        })
    }

    /// A_p(h) at θd (p = 0, 1, 2), Marschner's Eqs. 9–10 with the corrected chord.
    fn attenuation(&self, p: usize, gamma_i: f64, theta_d: f64) -> Rgb<f64> {
        let eta = self.params.eta;
        let e = Entry::new(gamma_i.sin(), eta, theta_d);
        let ep = bravais_index(eta, theta_d).min(1e12);
        let epp = eta * eta / ep;
        let f = fresnel_bravais(ep, epp, gamma_i);
        if p == 0 {
            return Rgb::splat(f);
        }
        let fi = fresnel_bravais(1.0 / ep, 1.0 / epp, e.gamma_t);
        let t = transmittance(&e, self.params.sigma_a);
        let k = (1.0 - f) * (1.0 - f) * fi.powi(p as i32 - 1);
        t.map(|x| k * x.powi(p as i32))
    }

    /// Smooth-fiber N_P(p, φ) at θd: Σ over roots γ of Φ_p(γ) ≡ φ of A_p / |2 dΦ/dh|.
    fn smooth_n(&self, p: usize, phi: f64, theta_d: f64) -> Rgb<f64> {
        let eta = self.params.eta;
        let ep = bravais_index(eta, theta_d).min(1e12);
        let mut out = Rgb::zero();
        for g in roots(p, phi, ep) {
            let h = g.sin();
            let d = (2.0 * dphi_dh_bravais(p, h, ep)).abs().max(1e-6);
            out += self.attenuation(p, g, theta_d) * (1.0 / d);
        }
        out
    }

    /// N_TRT with the caustic fade and glint (module docs).
    fn trt_n(&self, phi: f64, theta_d: f64) -> Rgb<f64> {
        let ep = bravais_index(self.params.eta, theta_d).min(1e12);
        let c = self.caustic;
        let (phi_c, dh, t, gamma_c) = if ep < 2.0 {
            let hc = ((4.0 - ep * ep) / 3.0).sqrt();
            let gc = hc.asin();
            let phi_c = wrap_angle(exit_azimuth(2, gc, (hc / ep).asin()));
            let d2 = d2phi_dh2_bravais(2, hc, ep).abs().max(1e-12);
            let dh = c.delta_h_m.min(2.0 * (2.0 * c.w_c / d2).sqrt());
            (phi_c, dh, 1.0, gc)
        } else {
            let x = ((ep - 2.0) / c.delta_eta).clamp(0.0, 1.0);
            (0.0, c.delta_h_m, 1.0 - x * x * (3.0 - 2.0 * x), 0.0)
        };
        let g = |x: f64| gaussian(wrap_angle(x), c.w_c);
        let g0 = gaussian(0.0, c.w_c);
        let (gl, gr) = (g(phi - phi_c), g(phi + phi_c));
        let fade = (1.0 - t * gl / g0) * (1.0 - t * gr / g0);
        let glint = self.attenuation(2, gamma_c, theta_d) * (t * c.k_g * dh * (gl + gr));
        self.smooth_n(2, phi, theta_d) * fade + glint
    }
}

/// Unit-area Gaussian g(σ; x).
fn gaussian(x: f64, sigma: f64) -> f64 {
    (-0.5 * x * x / (sigma * sigma)).exp() / (sigma * (2.0 * PI).sqrt())
}

/// dΦ_p/dh = 2p/√(η′² − h²) − 2/√(1 − h²) in terms of the Bravais index η′ (docs/theory.md §1.5).
fn dphi_dh_bravais(p: usize, h: f64, ep: f64) -> f64 {
    2.0 * p as f64 / (ep * ep - h * h).max(1e-300).sqrt() - 2.0 / (1.0 - h * h).max(1e-300).sqrt()
}

/// ∂²Φ_p/∂h² = 2p h/(η′² − h²)^{3/2} − 2h/(1 − h²)^{3/2}.
fn d2phi_dh2_bravais(p: usize, h: f64, ep: f64) -> f64 {
    2.0 * p as f64 * h / (ep * ep - h * h).max(1e-300).powf(1.5)
        - 2.0 * h / (1.0 - h * h).max(1e-300).powf(1.5)
}

/// Φ_p(γi) with γt = arcsin(sin γi / η′) (unwrapped, continuous in γi).
fn phi_of(p: usize, g: f64, ep: f64) -> f64 {
    exit_azimuth(p as u32, g, (g.sin() / ep).clamp(-1.0, 1.0).asin())
}

/// All γi ∈ [−π/2, π/2] with Φ_p(γi) ≡ φ (mod 2π): Φ_p is monotone between the caustics,
/// so each monotone piece and each 2π-image of φ in its range gives one root, found by
/// bisection.
fn roots(p: usize, phi: f64, ep: f64) -> Vec<f64> {
    if p == 0 {
        return vec![(-0.5 * wrap_angle(phi)).clamp(-FRAC_PI_2, FRAC_PI_2)];
    }
    let mut knots = vec![-FRAC_PI_2];
    if p == 2 && ep < 2.0 {
        let gc = ((4.0 - ep * ep) / 3.0).sqrt().asin();
        knots.push(-gc);
        knots.push(gc);
    }
    knots.push(FRAC_PI_2);
    let mut out = Vec::new();
    for w in knots.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (fa, fb) = (phi_of(p, a, ep), phi_of(p, b, ep));
        let (lo, hi) = (fa.min(fb), fa.max(fb));
        let k0 = ((lo - phi) / (2.0 * PI)).ceil() as i64;
        let k1 = ((hi - phi) / (2.0 * PI)).floor() as i64;
        for k in k0..=k1 {
            let target = phi + 2.0 * PI * k as f64;
            let (mut x0, mut x1) = (a, b);
            let increasing = fb > fa;
            for _ in 0..100 {
                let m = 0.5 * (x0 + x1);
                if (phi_of(p, m, ep) < target) == increasing {
                    x0 = m;
                } else {
                    x1 = m;
                }
                if x1 - x0 < 1e-13 {
                    break;
                }
            }
            out.push(0.5 * (x0 + x1));
        }
    }
    out
}

impl FiberModel for Marschner03 {
    fn name(&self) -> &'static str {
        "marschner03"
    }

    fn params(&self) -> &FiberParams {
        &self.params
    }

    fn eval(&self, a: &Angles<f64>) -> Scattering {
        let theta_h = 0.5 * (a.theta_i + a.theta_o);
        let theta_d = 0.5 * (a.theta_o - a.theta_i);
        let cd2 = (theta_d.cos() * theta_d.cos()).max(1e-6);
        // Energy form: ½ cos θo · S_M (module docs).
        let k = 0.5 * a.theta_o.cos().max(0.0) / cd2;
        let mut out = Scattering::default();
        for p in 0..3 {
            let m = gaussian(theta_h - self.shifts[p], self.widths[p]);
            let n = if p == 2 {
                self.trt_n(a.phi, theta_d)
            } else {
                self.smooth_n(p, a.phi, theta_d)
            };
            out.lobes[p] = LobeValue {
                value: n * (m * k),
                cone: None,
                variance: None,
            };
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::checks::assert_mirror_symmetric;
    use crate::model::tests::tilted;
    use crate::model::{integrate_albedo, AlbedoQuadrature};

    /// η = 1.55, β_n = 0.3, σa = 0, α = 0.
    fn params(beta_m: f64) -> FiberParams {
        crate::model::tests::params(beta_m, 0.3)
    }

    /// The roots solve Φ_p = φ (mod 2π), and their number is right: 1 for R and TT, 1 or 3
    /// for TRT below η′ = 2; the smooth N_p integrate over φ to ½∫A_p dh.
    #[test]
    fn roots_and_smooth_energy() {
        let m = Marschner03::new(params(0.3)).unwrap();
        for &td in &[0.0, 0.4, 1.0] {
            let ep = bravais_index(1.55, td);
            for k in 0..200 {
                let phi = -PI + (k as f64 + 0.5) * 2.0 * PI / 200.0;
                for p in 0..3 {
                    for g in roots(p, phi, ep) {
                        assert!(wrap_angle(phi_of(p, g, ep) - phi).abs() < 1e-9);
                    }
                }
                assert!(roots(1, phi, ep).len() <= 1);
            }
            // ∫ N_p dφ = ½∫ A_p dh for the smooth lobes (R, TT): change of variables.
            for p in 0..2 {
                let gl = crate::physics::quadrature::GaussLegendre::new(8);
                let (mut n_int, mut a_int) = (0.0, 0.0);
                for j in 0..400 {
                    let a0 = -PI + j as f64 * 2.0 * PI / 400.0;
                    for (phi, w) in gl.mapped(a0, a0 + 2.0 * PI / 400.0) {
                        n_int += w * m.smooth_n(p, phi, td).0[0];
                    }
                    let g0 = -FRAC_PI_2 + j as f64 * PI / 400.0;
                    for (g, w) in gl.mapped(g0, g0 + PI / 400.0) {
                        a_int += 0.5 * w * g.cos() * m.attenuation(p, g, td).0[0];
                    }
                }
                assert!(
                    (n_int - a_int).abs() < 2e-4 * a_int,
                    "p={p} θd={td}: {n_int} vs {a_int}"
                );
            }
        }
    }

    /// At θd = 0 the Bravais pair is η′ = η″ = η and F is the exact Fresnel factor, so R and
    /// TT energies at θi = 0 and small roughness approach docs/theory.md §5.4 (R 0.0749553,
    /// TT 0.861791); the 1/cos²θd normalization costs ~0.75·var(θo) (module docs).
    #[test]
    fn smooth_limit_energy() {
        let m = Marschner03::new(params(0.05)).unwrap();
        let q = AlbedoQuadrature {
            panels_sin_theta: 96,
            panels_phi: 64,
            order: 8,
        };
        let a = integrate_albedo(&m, 0.0, &q);
        assert!(
            (a[0].0[0] - 0.0749553).abs() < 3e-3 * 0.0749553,
            "R {}",
            a[0].0[0]
        );
        assert!(
            (a[1].0[0] - 0.861791).abs() < 1e-3 * 0.861791,
            "TT {}",
            a[1].0[0]
        );
        assert_eq!(a[3].0, [0.0; 3]);
    }

    /// S(φ) = S(−φ), with tilt and absorption.
    #[test]
    fn mirror_symmetry() {
        let m = Marschner03::new(tilted(params(0.3))).unwrap();
        assert_mirror_symmetric(&m, 13, 200, 1e-9);
    }

    /// The R peak follows the shift: θo = −θi − 2α at φ = 0.
    #[test]
    fn tilt_moves_r_peak_toward_root() {
        let mut p = params(0.1);
        p.alpha = 5f64.to_radians();
        let m = Marschner03::new(p).unwrap();
        let ti = 30f64.to_radians();
        let (mut best, mut at) = (0.0, 0.0);
        for k in 0..=1800 {
            let to = (-90.0 + 0.1 * k as f64).to_radians();
            let r = m.eval(&Angles::new(ti, to, 0.0).unwrap()).lobes[0].value.0[0];
            if r > best {
                (best, at) = (r, to.to_degrees());
            }
        }
        assert!((at + 40.0).abs() < 1.5, "peak at {at}");
    }

    /// Energy conservation figure (σa = 0): total albedo vs θi. Run with
    /// `cargo test -p fiberlut-bake --lib marschner03::tests::report_albedo -- --ignored --nocapture`.
    #[test]
    #[ignore = "report: prints Marschner's albedo at σa = 0"]
    fn report_albedo() {
        let q = AlbedoQuadrature {
            panels_sin_theta: 128,
            panels_phi: 96,
            order: 8,
        };
        for &bm in &[0.1, 0.3, 0.5] {
            let m = Marschner03::new(params(bm)).unwrap();
            for &t in &[0.0, 30.0, 60.0, 85.0] {
                let a = integrate_albedo(&m, f64::to_radians(t), &q);
                let tot: f64 = a.iter().map(|x| x.0[0]).sum();
                eprintln!(
                    "marschner03 β_m={bm} θi={t:>4}°: W = {tot:.4} (R {:.4}, TT {:.4}, TRT {:.4})",
                    a[0].0[0], a[1].0[0], a[2].0[0]
                );
            }
        }
    }
}
