//! `chiang16`: Chiang, Bitterli, Tappan & Burley 2016, "A Practical and Controllable Hair and
//! Fur Model for Production Path Tracing", exactly as pbrt-v4's `HairBxDF` implements it
//! (physics.md §2.4), in the project's energy form and conventions.
//!
//! Near field, at offset h (camera side, as in pbrt):
//!
//!   S(ωi → ωo; h) = Σ_{p=0}^{2} M_p(θo | θc,p, v_p) A_p(h) N_p(φ − Φ_p(h))
//!                  + M_3(θo | −θi, v_3) A_3(h) / (2π),
//!
//! * `M_p` is d'Eon's longitudinal lobe (d'Eon et al. 2011, Eq. 7) in cone form,
//!   [`fiberlut::longitudinal::mc`]; d'Eon's M(θ_light, θ′_cam; v) is `mc(θ_light, −θ′_cam, v)`.
//! * `v_p`: v₀ = (0.726 β_m + 0.812 β_m² + 3.7 β_m²⁰)², v₁ = v₀/4, v₂ = v₃ = 4v₀
//!   (Chiang et al. 2016, Eq. 7; pbrt-v4 `HairBxDF::HairBxDF`), see [`longitudinal_variances`].
//! * `A_p`: Fresnel and absorption of the smooth path with the closed-form residual p ≥ 3
//!   (Chiang et al. 2016, Eq. 6), [`crate::physics::attenuation::attenuations`], evaluated
//!   for the camera ray θi.
//! * `N_p`: the trimmed logistic of scale s = √(π/8)(0.265 β_n + 1.194 β_n² + 5.372 β_n²²)
//!   (Chiang et al. 2016, Eqs. 8–11), [`crate::physics::azimuthal::trimmed_logistic`], centred
//!   on Φ_p(h) = 2pγt − 2γi + pπ; the residual is uniform, N = 1/(2π).
//! * Scale tilt: pbrt-v4 rotates the camera angle before evaluating M_p, by 2α, −α, −4α
//!   (R, TT, TRT) in our sign convention, and takes |cos θ′| when the rotation crosses a pole.
//!   The cone of M_p is θc,p = −θ′_p, so R peaks at θo = −θi − 2α (toward the root for α > 0).
//!
//! Directions (contract.md §2, last paragraph): ωi (θi) is the CAMERA direction and ωo (θo)
//! the LIGHT direction, φ = φ_light − φ_camera. The far field averages the near field over
//! h ∈ [−1, 1] (see [`Chiang16::new`]).
//!
//! # Conversion to and from pbrt-v4's `HairBxDF`
//!
//! pbrt-v4's `HairBxDF::f(wo, wi)` works in the BSDF's local frame: the fiber tangent is local
//! +x, sin θ = ω.x, φ = atan2(ω.z, ω.y), `wo` is the camera direction, `wi` the light
//! direction, φ = φ_i − φ_o, and h is its constructor argument. With our fiber axis u = pbrt's
//! local +x:
//!
//! | ours | pbrt-v4 |
//! |---|---|
//! | θi (camera) | asin(wo.x) |
//! | θo (light) | asin(wi.x) |
//! | φ = φ_light − φ_camera | atan2(wi.z, wi.y) − atan2(wo.z, wo.y) (pbrt's `phi`), wrapped |
//! | h | h (same sign: both put the R lobe at φ = −2 arcsin h) |
//! | α (radians) | **−**Radians(alpha): pbrt-v4 rotates θ_cam by −2α_pbrt for R, so its R peak is θ_light = −θ_cam + 2α_pbrt (toward +x); ours is −θi − 2α |
//! | S (energy form) | f(wo, wi) · \|wi.z\| (pbrt divides by the ribbon-normal cosine \|cos θ(wi)\|, which the integrator multiplies back) |
//!
//! β_m, β_n, η and σa are the same numbers. pbrt-v3 and Cycles rotate the light angle instead
//! and would need α_pbrt-v3 = +α (physics.md §2.4). With [`I0Approx::Pbrt`] our near field
//! reproduces pbrt-v4's formulas to ~5e-5 relative: pbrt writes ln 2 as 0.6931 and drops
//! e^{−2/v} (≤ 2e-9) in its v ≤ 0.1 branch; with [`I0Approx::Accurate`] the lobes differ
//! from pbrt's by exactly pbrt's I₀ error (−2% near a = κ cos θ cos θ′ = 12, physics.md §4.1).

use core::f64::consts::PI;

use fiberlut::longitudinal::{self, V_MAX, V_MIN};
use fiberlut::{wrap_angle, Angles, FiberParams, Rgb};

use crate::model::baseline::{
    integrate_sphere, pbrt_log_i0, validate, LobeShape, ModelError, OffsetRule,
};
use crate::model::{FiberModel, LobeAlbedo, LobeValue, Scattering};
use crate::physics::attenuation::attenuations;
use crate::physics::azimuthal::trimmed_logistic;
use crate::physics::geometry::Entry;

/// Smallest logistic scale used: s(β_n = 0) = 0 would make ℓ(0; s) = 0/0 (pbrt-v3#219's
/// analogue for N). At s = 1e-6 the lobe is 1e-6 rad wide, far below any table's resolution.
pub const S_MIN: f64 = 1e-6;

/// Gauss–Legendre nodes in γ (one panel) of the h-average used by [`FiberModel::albedo`] of
/// the far field. The per-h albedo Σ_p A_p(h)·∫∫M_p N_p is smooth in γ = arcsin h, but A_p of
/// the high orders rises steeply near the silhouette (f → 1); measured on the residual at
/// θ = 0, σa = 0.5 (the worst lobe of physics.md §5.4): 16 nodes err by 2.5e-4, 32 nodes by
/// 1e-9 relative (composite rules with the same count do worse: the single panel clusters its
/// nodes at the silhouette). `tests::lobe_energies_match_physics_5_4` and
/// `tests::albedo_matches_generic_quadrature` check it.
pub const ALBEDO_OFFSET_NODES: usize = 32;

/// Minimum γ panels of the far-field rule: the trimmed logistic's kink at the antipode limits
/// wide lobes to algebraic convergence (see [`Chiang16::new`]).
pub const KINK_MIN_PANELS: usize = 32;

/// Longitudinal variances [v_R, v_TT, v_TRT, v_res] from pbrt-v4's user roughness β_m:
/// v₀ = (0.726 β_m + 0.812 β_m² + 3.7 β_m²⁰)², v₁ = v₀/4, v₂ = v₃ = 4 v₀ (Chiang et al. 2016,
/// Eq. 7; pbrt-v4). β_m = 0 gives v = 0, which [`longitudinal::mc`] clamps to `V_MIN`.
pub fn longitudinal_variances(beta_m: f64) -> [f64; 4] {
    let b = beta_m;
    let v0 = (0.726 * b + 0.812 * b * b + 3.7 * b.powi(20)).powi(2);
    [v0, 0.25 * v0, 4.0 * v0, 4.0 * v0]
}

/// Logistic scale s = √(π/8)(0.265 β_n + 1.194 β_n² + 5.372 β_n²²) (Chiang et al. 2016,
/// Eq. 8; pbrt-v4), floored at [`S_MIN`].
pub fn logistic_scale(beta_n: f64) -> f64 {
    let b = beta_n;
    ((PI / 8.0).sqrt() * (0.265 * b + 1.194 * b * b + 5.372 * b.powi(22))).max(S_MIN)
}

/// Which ln I₀ the longitudinal lobes use.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum I0Approx {
    /// The accurate f64 ln I₀e of [`fiberlut::bessel::ln_i0e`] (default).
    #[default]
    Accurate,
    /// pbrt's 10-term series below x = 12 and one-term asymptotic above
    /// ([`crate::model::baseline::pbrt_log_i0`]). For cross-checking against pbrt only.
    Pbrt,
}

/// ln M_c(θo | θc, v) (physics.md §2.2.1) with the chosen ln I₀. `Accurate` is
/// [`longitudinal::ln_mc`]; `Pbrt` is the same stable log form with ln I₀e(a) replaced by
/// pbrt's ln I₀(a) − a.
pub fn ln_m(theta_o: f64, theta_c: f64, v: f64, i0: I0Approx) -> f64 {
    match i0 {
        I0Approx::Accurate => longitudinal::ln_mc(theta_o, theta_c, v),
        I0Approx::Pbrt => {
            let k = 1.0 / v.clamp(V_MIN, V_MAX);
            let s = (0.5 * (theta_o - theta_c)).sin();
            let a = k * theta_c.cos().max(0.0) * theta_o.cos().max(0.0);
            -2.0 * k * s * s + (pbrt_log_i0(a) - a) + k.ln() - (-(-2.0 * k).exp_m1()).ln()
        }
    }
}

/// Cone θc,p of lobe p after pbrt-v4's tilt rotation of the camera angle θi (module docs):
/// θ′ = θi + k_p α with k = (2, −1, −4, 0) for (R, TT, TRT, res); |cos θ′| is taken as pbrt
/// does, i.e. θ′ is reflected at the pole; θc = −θ′.
pub fn tilted_cone(theta_i: f64, p: usize, alpha: f64) -> f64 {
    let k = [2.0, -1.0, -4.0, 0.0][p.min(3)];
    let (s, c) = (theta_i + k * alpha).sin_cos();
    -s.atan2(c.abs())
}

/// The Chiang et al. 2016 / pbrt-v4 hair model, near field (given h) or far field.
#[derive(Clone, Debug)]
pub struct Chiang16 {
    params: FiberParams,
    v: [f64; 4],
    s: f64,
    h: Option<f64>,
    i0: I0Approx,
    rule: OffsetRule,
}

impl Chiang16 {
    /// The far field: S = ½∫₋₁¹ S(h) dh, by composite Gauss–Legendre in γ = arcsin h
    /// ([`OffsetRule::for_width`] with the logistic scale s: panels of width πs/2 in γ, 8
    /// points each, [`KINK_MIN_PANELS`] to 256 panels; e.g. 672 nodes at β_n = 0.1, 256 at
    /// β_n ≥ 0.35). Measured pointwise relative error (against 4× the panels, where
    /// S > 1e-3): 8e-10 at β_n = 0.1, 1.2e-7 at 0.3, 8e-8 at 0.5, 4e-6 at 0.8, 1.1e-5 at 0.9,
    /// 1.4e-6 at 1. The wide lobes converge only algebraically because pbrt's trimmed
    /// logistic of the wrapped offset has a kink at Δφ = ±π, whose position in h moves with
    /// φ; see `tests::far_field_rule_converged`. Below s ≈ 0.0078 (β_n ≲ 0.04) the cap of
    /// 256 panels under-resolves the far field pointwise (the albedo route is unaffected).
    pub fn new(params: FiberParams) -> Result<Chiang16, ModelError> {
        validate(&params, None)?;
        let s = logistic_scale(params.beta_n);
        Ok(Chiang16 {
            params,
            v: longitudinal_variances(params.beta_m),
            s,
            h: None,
            i0: I0Approx::Accurate,
            rule: OffsetRule::for_width(s, KINK_MIN_PANELS),
        })
    }

    /// The near field at offset h ∈ [−1, 1] (pbrt-v4's `HairBxDF(h, …)`).
    pub fn near_field(params: FiberParams, h: f64) -> Result<Chiang16, ModelError> {
        validate(&params, Some(h))?;
        let mut m = Chiang16::new(params)?;
        m.h = Some(h);
        m.rule = OffsetRule::new(1, 1);
        Ok(m)
    }

    /// Use `i0` for ln I₀ in the longitudinal lobes.
    pub fn with_i0(mut self, i0: I0Approx) -> Chiang16 {
        self.i0 = i0;
        self
    }

    /// The near-field offset, `None` for the far field.
    pub fn offset(&self) -> Option<f64> {
        self.h
    }

    /// [v_R, v_TT, v_TRT, v_res].
    pub fn variances(&self) -> [f64; 4] {
        self.v
    }

    /// The logistic scale s.
    pub fn logistic_scale(&self) -> f64 {
        self.s
    }

    /// The far-field h-rule: (h, weight) with weights summing to 1.
    pub fn offset_rule(&self) -> &OffsetRule {
        &self.rule
    }

    /// (θc, v, M_p(θo)) per lobe; M does not depend on h or φ in this model.
    fn longitudinal(&self, theta_i: f64, theta_o: f64) -> [(f64, f64, f64); 4] {
        core::array::from_fn(|p| {
            let c = tilted_cone(theta_i, p, self.params.alpha);
            let v = self.v[p];
            (c, v, ln_m(theta_o, c, v, self.i0).exp())
        })
    }

    /// The near-field S at offset `h` (whatever this model's own offset), per lobe.
    pub fn eval_at(&self, a: &Angles<f64>, h: f64) -> Scattering {
        let eta = self.params.eta;
        let lon = self.longitudinal(a.theta_i, a.theta_o);
        let e = Entry::new(h, eta, a.theta_i);
        let ap = attenuations(&e, eta, self.params.sigma_a);
        let mut out = Scattering::default();
        for (p, l) in out.lobes.iter_mut().enumerate() {
            let (c, v, m) = lon[p];
            let n = if p < 3 {
                trimmed_logistic(a.phi - e.phi(p as u32), self.s)
            } else {
                1.0 / (2.0 * PI)
            };
            *l = LobeValue {
                value: ap[p] * (m * n),
                cone: Some(c),
                variance: Some(v),
            };
        }
        out
    }

    /// The far field: M_p(θo) · ½∫ A_p(h) N_p(φ − Φ_p(h)) dh (M_p does not depend on h).
    fn eval_far(&self, a: &Angles<f64>) -> Scattering {
        let eta = self.params.eta;
        let lon = self.longitudinal(a.theta_i, a.theta_o);
        let mut nbar = [Rgb::zero(); 4];
        for &(h, w) in &self.rule.nodes {
            let e = Entry::new(h, eta, a.theta_i);
            let ap = attenuations(&e, eta, self.params.sigma_a);
            for p in 0..3 {
                nbar[p] += ap[p] * (w * trimmed_logistic(a.phi - e.phi(p as u32), self.s));
            }
            nbar[3] += ap[3] * (w / (2.0 * PI));
        }
        let mut out = Scattering::default();
        for (p, l) in out.lobes.iter_mut().enumerate() {
            let (c, v, m) = lon[p];
            *l = LobeValue {
                value: nbar[p] * m,
                cone: Some(c),
                variance: Some(v),
            };
        }
        out
    }

    /// Per-lobe albedo ∫∫ S(θi, θo, φ; h) cos θo dθo dφ of the near field at `h`, by the
    /// graded iterated quadrature of [`integrate_sphere`] applied to [`Chiang16::eval_at`]:
    /// θo panels graded around every lobe's cone θc,p at √v_p, φ panels around Φ_p(h) at s.
    pub fn albedo_at(&self, theta_i: f64, h: f64) -> LobeAlbedo {
        let e = Entry::new(h, self.params.eta, theta_i);
        let theta_lobes: Vec<LobeShape> = (0..4)
            .map(|p| LobeShape {
                center: tilted_cone(theta_i, p, self.params.alpha),
                scale: self.v[p].max(V_MIN).sqrt(),
                reach: 10.0,
            })
            .collect();
        let phi_lobes: Vec<LobeShape> = (0..3)
            .map(|p| LobeShape {
                center: wrap_angle(e.phi(p)),
                scale: self.s,
                reach: 30.0,
            })
            .collect();
        integrate_sphere(
            &theta_lobes,
            |_| phi_lobes.clone(),
            |theta_o, phi| {
                self.eval_at(
                    &Angles {
                        theta_i,
                        theta_o,
                        phi,
                    },
                    h,
                )
            },
        )
    }
}

impl FiberModel for Chiang16 {
    fn name(&self) -> &'static str {
        "chiang16"
    }

    fn params(&self) -> &FiberParams {
        &self.params
    }

    fn eval(&self, a: &Angles<f64>) -> Scattering {
        match self.h {
            Some(h) => self.eval_at(a, h),
            None => self.eval_far(a),
        }
    }

    /// Near field: [`Chiang16::albedo_at`]. Far field: the h-average of the near-field
    /// albedos, ½∫ albedo_at(θi, h) dh, with [`ALBEDO_OFFSET_NODES`] Gauss–Legendre nodes in
    /// γ. By linearity this is the albedo of the far field (the h-integral is moved
    /// outermost); the per-h albedo is smooth in h, so it needs far fewer h nodes than the
    /// pointwise far field, whose integrand in h is as narrow as the logistic. Only h > 0 is
    /// integrated, doubled: the near field's mirror symmetry S(h, φ) = S(−h, −φ) makes the
    /// per-h albedo even in h.
    fn albedo(&self, theta_i: f64) -> LobeAlbedo {
        match self.h {
            Some(h) => self.albedo_at(theta_i, h),
            None => {
                // S(h, φ) = S(−h, −φ) exactly, so albedo_at(θi, h) = albedo_at(θi, −h): use
                // the nodes with h > 0 twice (the rule is symmetric, with an even count).
                let mut out = [Rgb::zero(); 4];
                for &(h, w) in &OffsetRule::new(1, ALBEDO_OFFSET_NODES).nodes {
                    if h > 0.0 {
                        let a = self.albedo_at(theta_i, h);
                        for (o, x) in out.iter_mut().zip(a) {
                            *o += x * (2.0 * w);
                        }
                    }
                }
                out
            }
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::model::{integrate_albedo, AlbedoQuadrature};

    pub(crate) const BETAS: [f64; 5] = [0.1, 0.3, 0.5, 0.7, 0.9];
    pub(crate) const FURNACE_THETA_DEG: [f64; 4] = [0.0, 30.0, 60.0, 85.0];

    fn params(beta_m: f64, beta_n: f64) -> FiberParams {
        FiberParams {
            eta: 1.55,
            beta_m,
            beta_n,
            alpha: 0.0,
            sigma_a: Rgb::zero(),
            ..FiberParams::default()
        }
    }

    /// The k-th prime base radical inverse of `a` (pbrt's `RadicalInverse(baseIndex, a)`).
    pub(crate) fn radical_inverse(base_index: usize, mut a: u64) -> f64 {
        let base = [2u64, 3, 5, 7, 11, 13, 17, 19][base_index];
        let inv = 1.0 / base as f64;
        let (mut rev, mut mult) = (0u64, 1.0);
        while a > 0 {
            let next = a / base;
            rev = rev * base + (a - next * base);
            mult *= inv;
            a = next;
        }
        (rev as f64 * mult).min(1.0 - f64::EPSILON / 2.0)
    }

    /// pbrt's `SampleUniformSphere`.
    pub(crate) fn uniform_sphere(u0: f64, u1: f64) -> [f64; 3] {
        let z = 1.0 - 2.0 * u0;
        let r = (1.0 - z * z).max(0.0).sqrt();
        let p = 2.0 * PI * u1;
        [r * p.cos(), r * p.sin(), z]
    }

    /// A tiny deterministic generator (SplitMix64) for random test inputs.
    pub(crate) struct Rng(pub u64);
    impl Rng {
        pub(crate) fn next(&mut self) -> f64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    #[test]
    fn mappings_match_physics_5_5() {
        let table = [
            (0.1, 0.00651572, 0.0240887),
            (0.3, 0.0846112, 0.117160),
            (0.5, 0.320360, 0.270090),
            (0.7, 0.826340, 0.484193),
            (0.9, 3.10096, 1.08704),
            (1.0, 27.4366, 4.28069),
        ];
        for (b, v0, s) in table {
            let v = longitudinal_variances(b);
            assert!((v[0] - v0).abs() < 1e-5 * v0, "v0({b}) = {}", v[0]);
            assert_eq!([v[1], v[2], v[3]], [v[0] / 4.0, 4.0 * v[0], 4.0 * v[0]]);
            assert!((logistic_scale(b) - s).abs() < 1e-5 * s, "s({b})");
        }
        assert_eq!(logistic_scale(0.0), S_MIN);
    }

    /// Far-field per-lobe albedo against physics.md §5.4 (Chiang A_p, exact chord), which
    /// also checks the residual and the absorption path.
    #[test]
    fn lobe_energies_match_physics_5_4() {
        let rows = [
            (0.0, 0.5, [0.0749553, 0.339976, 0.00933369, 0.000520989]),
            (60.0, 0.5, [0.173474, 0.214214, 0.00985449, 0.000654019]),
            (80.0, 0.0, [0.489683, 0.273045, 0.123120, 0.114152]),
        ];
        for (t, sa, want) in rows {
            let mut p = params(0.3, 0.3);
            p.sigma_a = Rgb::splat(sa);
            let a = Chiang16::new(p).unwrap().albedo(f64::to_radians(t));
            for l in 0..4 {
                let got = a[l].0[0];
                assert!(
                    (got - want[l]).abs() < 6e-6 * want[l],
                    "θ={t} σa={sa} lobe {l}: {got} vs {}",
                    want[l]
                );
            }
        }
    }

    /// Acceptance: white furnace of the far field, σa = 0, α = 0, θi ∈ {0, 30, 60, 85}°,
    /// β_m, β_n ∈ {0.1, …, 0.9}: total albedo = 1 ± 1e-3 (quadrature of the near-field eval,
    /// per h, then over h).
    #[test]
    fn white_furnace_far_field() {
        use rayon::prelude::*;
        let mut cases = Vec::new();
        for &bm in &BETAS {
            for &bn in &BETAS {
                for &t in &FURNACE_THETA_DEG {
                    cases.push((bm, bn, t));
                }
            }
        }
        let worst = cases
            .par_iter()
            .map(|&(bm, bn, t)| {
                let m = Chiang16::new(params(bm, bn)).unwrap();
                let a = m.albedo(t.to_radians());
                let tot = a.iter().fold(Rgb::zero(), |x, y| x + *y);
                let err = tot.0.iter().map(|c| (c - 1.0).abs()).fold(0.0, f64::max);
                (err, bm, bn, t)
            })
            .collect::<Vec<_>>();
        for &(err, bm, bn, t) in &worst {
            assert!(err < 1e-3, "β_m={bm} β_n={bn} θi={t}°: |W−1| = {err}");
        }
        let w = worst.iter().map(|x| x.0).fold(0.0, f64::max);
        eprintln!("chiang16 far-field furnace: max |W − 1| = {w:.3e}");
    }

    /// The albedo override agrees with the trait's generic quadrature of the far-field eval.
    #[test]
    fn albedo_matches_generic_quadrature() {
        let mut p = params(0.7, 0.7);
        p.sigma_a = Rgb::new(0.0, 0.3, 1.0);
        p.alpha = 3f64.to_radians();
        let m = Chiang16::new(p).unwrap();
        let t = 0.5;
        let fast = m.albedo(t);
        let q = AlbedoQuadrature {
            panels_sin_theta: 48,
            panels_phi: 24,
            order: 8,
        };
        let slow = integrate_albedo(&m, t, &q);
        for l in 0..4 {
            for c in 0..3 {
                let (a, b) = (fast[l].0[c], slow[l].0[c]);
                assert!(
                    (a - b).abs() < 1e-6 * b.max(1e-3),
                    "lobe {l} ch {c}: {a} vs {b}"
                );
            }
        }
    }

    /// The far field is the h-average of the near field, and its h-rule is converged to the
    /// documented accuracy (measured against 4× the panels).
    #[test]
    fn far_field_rule_converged() {
        let mut rng = Rng(7);
        for &(bn, tol) in &[(0.1, 5e-9), (0.3, 5e-7), (0.8, 2e-5), (0.9, 3e-5)] {
            let mut p = params(0.2, bn);
            p.sigma_a = Rgb::new(0.1, 0.5, 2.0);
            p.alpha = 2f64.to_radians();
            let m = Chiang16::new(p).unwrap();
            let mut fine = m.clone();
            fine.rule = OffsetRule::new(4 * m.rule.nodes.len() / 8, 8);
            for _ in 0..100 {
                let a = Angles::new(
                    (rng.next() - 0.5) * 3.0,
                    (rng.next() - 0.5) * 3.0,
                    (rng.next() - 0.5) * 6.2,
                )
                .unwrap();
                let (x, y) = (m.eval(&a), fine.eval(&a));
                let avg = m
                    .rule
                    .nodes
                    .iter()
                    .fold(Rgb::zero(), |s, &(h, w)| s + m.eval_at(&a, h).total() * w);
                for c in 0..3 {
                    let (u, v, z) = (x.total().0[c], y.total().0[c], avg.0[c]);
                    // Relative where S matters (> 1e-3; peaks are O(1)), absolute below.
                    assert!(
                        (u - v).abs() <= tol * v.abs().max(1e-3),
                        "β_n={bn}: {u} vs {v}"
                    );
                    assert!((u - z).abs() <= 1e-12 * z.abs() + 1e-15);
                }
            }
        }
    }

    /// Port of pbrt-v4 `Hair.WhiteFurnace` (peer-tests.md §2a) on the near field: h and ωi
    /// from radical inverses (bases 1–3; base 0 picks the wavelength, unused in RGB), one
    /// ωo uniform on the sphere, σa = 0, α = 0; Σ f|cos θi| / (N/4π) ∈ [0.95, 1.05].
    /// Here f|cos θi| is our S with ωo(pbrt) = our camera ωi and ωi(pbrt) = our light ωo.
    #[test]
    fn pbrt_white_furnace_port() {
        let mut rng = Rng(2024);
        let wo = uniform_sphere(rng.next(), rng.next());
        for &bm in &BETAS {
            for &bn in &BETAS {
                let n: u64 = if bm < 0.5 || bn < 0.5 {
                    100_000
                } else {
                    20_000
                };
                let m = Chiang16::new(params(bm, bn)).unwrap();
                let mut sum = 0.0;
                for i in 0..n {
                    let h = (-1.0 + 2.0 * radical_inverse(1, i)).clamp(-0.999999, 0.999999);
                    let wi = uniform_sphere(radical_inverse(2, i), radical_inverse(3, i));
                    let a = fiberlut::angles_from_world([1.0, 0.0, 0.0], wo, wi).unwrap();
                    sum += m.eval_at(&a, h).total().mean();
                }
                let avg = sum / (n as f64 / (4.0 * PI));
                assert!((0.95..=1.05).contains(&avg), "β_m={bm} β_n={bn}: {avg}");
            }
        }
    }

    /// Port of pbrt-v4 `Hair.HOnTheEdge`: h = −1, β_m = β_n = 0.1, σa = 0, fixed directions.
    #[test]
    fn pbrt_h_on_the_edge_port() {
        let wo = [0.54986966, 0.03359017, 0.83457476];
        let wi = [-0.37383357, -0.91920084, 0.12376696];
        let m = Chiang16::near_field(params(0.1, 0.1), -1.0).unwrap();
        let a = fiberlut::angles_from_world([1.0, 0.0, 0.0], wo, wi).unwrap();
        let s = m.eval(&a);
        for l in &s.lobes {
            assert!(l.value.is_finite() && l.value.0.iter().all(|&x| x >= 0.0));
        }
        // And it agrees with the independent transcription of pbrt-v4 there, up to the
        // residual lobe: pbrt's cos γ = √(1 − h²) is exactly 0 at h = −1, so f = 1 and
        // A_res = 0, while our Entry's cos(arcsin(−1)) = 6e-17 leaves A_res ≈ 2.5e-16.
        let f = pbrt_v4::f(-1.0, 1.55, [0.0; 3], 0.1, 0.1, 0.0, wo, wi);
        let want = f[0] * wi[2].abs();
        let got = m.clone().with_i0(I0Approx::Pbrt).eval(&a).total().0[0];
        assert!((got - want).abs() <= 1e-4 * want + 1e-15, "{got} vs {want}");
    }

    /// An independent transcription of pbrt-v4's `HairBxDF::f` (src/pbrt/bxdfs.{h,cpp}) in
    /// pbrt's own frame (sin θ = ω.x, φ = atan2(ω.z, ω.y), tilt applied to the camera
    /// direction `wo` as v4 does), in f64, for cross-checking only.
    pub(crate) mod pbrt_v4 {
        use core::f64::consts::PI;

        fn sqr(x: f64) -> f64 {
            x * x
        }
        fn safe_sqrt(x: f64) -> f64 {
            x.max(0.0).sqrt()
        }
        fn safe_asin(x: f64) -> f64 {
            x.clamp(-1.0, 1.0).asin()
        }
        fn i0(x: f64) -> f64 {
            let (mut val, mut x2i, mut ifact, mut i4) = (0.0, 1.0, 1i64, 1i64);
            for i in 0..10 {
                if i > 1 {
                    ifact *= i;
                }
                val += x2i / (i4 as f64 * sqr(ifact as f64));
                x2i *= x * x;
                i4 *= 4;
            }
            val
        }
        fn log_i0(x: f64) -> f64 {
            if x > 12.0 {
                x + 0.5 * (-(2.0 * PI).ln() + (1.0 / x).ln() + 1.0 / (8.0 * x))
            } else {
                i0(x).ln()
            }
        }
        // pbrt's literal 0.6931 for ln 2 is part of what is being transcribed.
        #[allow(clippy::approx_constant)]
        fn mp(cos_ti: f64, cos_to: f64, sin_ti: f64, sin_to: f64, v: f64) -> f64 {
            let a = cos_ti * cos_to / v;
            let b = sin_ti * sin_to / v;
            if v <= 0.1 {
                (log_i0(a) - b - 1.0 / v + 0.6931 + (1.0 / (2.0 * v)).ln()).exp()
            } else {
                ((-b).exp() * i0(a)) / ((1.0 / v).sinh() * 2.0 * v)
            }
        }
        fn fr_dielectric(cos_ti: f64, mut eta: f64) -> f64 {
            let mut c = cos_ti.clamp(-1.0, 1.0);
            if c < 0.0 {
                eta = 1.0 / eta;
                c = -c;
            }
            let sin2_tt = (1.0 - c * c) / (eta * eta);
            if sin2_tt >= 1.0 {
                return 1.0;
            }
            let ct = safe_sqrt(1.0 - sin2_tt);
            let r_parl = (eta * c - ct) / (eta * c + ct);
            let r_perp = (c - eta * ct) / (c + eta * ct);
            (r_parl * r_parl + r_perp * r_perp) / 2.0
        }
        fn ap(cos_to: f64, eta: f64, h: f64, t: f64) -> [f64; 4] {
            let cos_go = safe_sqrt(1.0 - h * h);
            let f = fr_dielectric(cos_to * cos_go, eta);
            let mut a = [0.0; 4];
            a[0] = f;
            a[1] = sqr(1.0 - f) * t;
            a[2] = a[1] * t * f;
            if 1.0 - t * f != 0.0 {
                a[3] = a[2] * f * t / (1.0 - t * f);
            }
            a
        }
        fn phi_p(p: i32, gamma_o: f64, gamma_t: f64) -> f64 {
            2.0 * p as f64 * gamma_t - 2.0 * gamma_o + p as f64 * PI
        }
        fn logistic(x: f64, s: f64) -> f64 {
            let x = x.abs();
            (-x / s).exp() / (s * sqr(1.0 + (-x / s).exp()))
        }
        fn logistic_cdf(x: f64, s: f64) -> f64 {
            1.0 / (1.0 + (-x / s).exp())
        }
        fn np(phi: f64, p: i32, s: f64, gamma_o: f64, gamma_t: f64) -> f64 {
            let mut dphi = phi - phi_p(p, gamma_o, gamma_t);
            while dphi > PI {
                dphi -= 2.0 * PI;
            }
            while dphi < -PI {
                dphi += 2.0 * PI;
            }
            logistic(dphi, s) / (logistic_cdf(PI, s) - logistic_cdf(-PI, s))
        }

        /// `HairBxDF(h, eta, sigma_a, beta_m, beta_n, alpha_degrees).f(wo, wi)` per channel.
        #[allow(clippy::too_many_arguments)]
        pub(crate) fn f(
            h: f64,
            eta: f64,
            sigma_a: [f64; 3],
            beta_m: f64,
            beta_n: f64,
            alpha_deg: f64,
            wo: [f64; 3],
            wi: [f64; 3],
        ) -> [f64; 3] {
            // Constructor.
            let mut v = [0.0; 4];
            v[0] = sqr(0.726 * beta_m + 0.812 * sqr(beta_m) + 3.7 * beta_m.powi(20));
            v[1] = 0.25 * v[0];
            v[2] = 4.0 * v[0];
            v[3] = v[2];
            let s = 0.626657069 * (0.265 * beta_n + 1.194 * sqr(beta_n) + 5.372 * beta_n.powi(22));
            let mut sin2k = [0.0; 3];
            let mut cos2k = [0.0; 3];
            sin2k[0] = alpha_deg.to_radians().sin();
            cos2k[0] = safe_sqrt(1.0 - sqr(sin2k[0]));
            for i in 1..3 {
                sin2k[i] = 2.0 * cos2k[i - 1] * sin2k[i - 1];
                cos2k[i] = sqr(cos2k[i - 1]) - sqr(sin2k[i - 1]);
            }
            let gamma_o = safe_asin(h);
            // f().
            let sin_to = wo[0];
            let cos_to = safe_sqrt(1.0 - sqr(sin_to));
            let phi_o = wo[2].atan2(wo[1]);
            let sin_ti = wi[0];
            let cos_ti = safe_sqrt(1.0 - sqr(sin_ti));
            let phi_i = wi[2].atan2(wi[1]);
            let sin_tt = sin_to / eta;
            let cos_tt = safe_sqrt(1.0 - sqr(sin_tt));
            let etap = safe_sqrt(eta * eta - sqr(sin_to)) / cos_to;
            let sin_gt = h / etap;
            let cos_gt = safe_sqrt(1.0 - sqr(sin_gt));
            let gamma_t = safe_asin(sin_gt);
            let phi = phi_i - phi_o;
            let mut out = [0.0; 3];
            for (c, o) in out.iter_mut().enumerate() {
                let t = (-sigma_a[c] * (2.0 * cos_gt / cos_tt)).exp();
                let a = ap(cos_to, eta, h, t);
                let mut fsum = 0.0;
                for p in 0..3 {
                    let (sin_tpo, cos_tpo) = match p {
                        0 => (
                            sin_to * cos2k[1] - cos_to * sin2k[1],
                            cos_to * cos2k[1] + sin_to * sin2k[1],
                        ),
                        1 => (
                            sin_to * cos2k[0] + cos_to * sin2k[0],
                            cos_to * cos2k[0] - sin_to * sin2k[0],
                        ),
                        _ => (
                            sin_to * cos2k[2] + cos_to * sin2k[2],
                            cos_to * cos2k[2] - sin_to * sin2k[2],
                        ),
                    };
                    let cos_tpo = cos_tpo.abs();
                    fsum += mp(cos_ti, cos_tpo, sin_ti, sin_tpo, v[p])
                        * a[p]
                        * np(phi, p as i32, s, gamma_o, gamma_t);
                }
                fsum += mp(cos_ti, cos_to, sin_ti, sin_to, v[3]) * a[3] / (2.0 * PI);
                if wi[2].abs() > 0.0 {
                    fsum /= wi[2].abs();
                }
                *o = fsum;
            }
            out
        }
    }

    /// Acceptance: our near field with `I0Approx::Pbrt` equals the pbrt-v4 transcription to
    /// 1e-4 relative at random inputs, after the frame/tilt conversion of the module docs;
    /// with the accurate I₀ each lobe differs by exactly pbrt's I₀ error.
    #[test]
    fn matches_pbrt_v4_transcription() {
        let mut rng = Rng(99);
        let mut worst = 0.0f64;
        let mut compared = 0;
        for _ in 0..4000 {
            let beta_m = 0.05 + 0.95 * rng.next();
            let beta_n = 0.05 + 0.95 * rng.next();
            let eta = 1.2 + rng.next();
            let alpha_deg = (rng.next() - 0.5) * 20.0;
            let sigma_a = [3.0 * rng.next(), rng.next(), 0.0];
            let h = 2.0 * rng.next() - 1.0;
            let wo = uniform_sphere(rng.next(), rng.next());
            // Half of the light directions near the R/TT/TRT peaks, where the values matter.
            let wi = if rng.next() < 0.5 {
                uniform_sphere(rng.next(), rng.next())
            } else {
                let t = -wo[0].asin() + 0.3 * (rng.next() - 0.5);
                let p = wo[2].atan2(wo[1]) + 2.0 * PI * rng.next();
                [t.sin(), t.cos() * p.cos(), t.cos() * p.sin()]
            };
            if wi[2].abs() < 1e-3 {
                continue;
            }
            let f = pbrt_v4::f(h, eta, sigma_a, beta_m, beta_n, alpha_deg, wo, wi);
            let p = FiberParams {
                eta,
                beta_m,
                beta_n,
                alpha: -alpha_deg.to_radians(),
                sigma_a: Rgb(sigma_a),
                ..FiberParams::default()
            };
            let a = fiberlut::angles_from_world([1.0, 0.0, 0.0], wo, wi).unwrap();
            let ours = Chiang16::near_field(p, h).unwrap();
            let sp = ours.clone().with_i0(I0Approx::Pbrt).eval(&a);
            let sa = ours.eval(&a);
            for (c, fc) in f.iter().enumerate() {
                let want = fc * wi[2].abs();
                if want < 1e-280 {
                    continue;
                }
                let got = sp.total().0[c];
                let rel = (got - want).abs() / want;
                worst = worst.max(rel);
                compared += 1;
                assert!(
                    rel < 1e-4,
                    "{got} vs pbrt {want} (β_m={beta_m}, β_n={beta_n})"
                );
            }
            // Accurate vs pbrt I₀: per lobe the ratio is exp(ln I₀(a) − pbrtLogI₀(a)).
            for p in 0..4 {
                let (x, y) = (sa.lobes[p].value.0[0], sp.lobes[p].value.0[0]);
                if y < 1e-280 {
                    continue;
                }
                let c = sa.lobes[p].cone.unwrap();
                let k = 1.0 / ours.v[p].max(V_MIN);
                let arg = k * c.cos().max(0.0) * a.theta_o.cos().max(0.0);
                let want = (fiberlut::bessel::ln_i0(arg) - pbrt_log_i0(arg)).exp();
                assert!(
                    (x / y - want).abs() < 1e-9 * want,
                    "lobe {p}: {} vs {want}",
                    x / y
                );
            }
        }
        assert!(compared > 5000);
        eprintln!("chiang16 vs pbrt-v4 transcription: max rel diff {worst:.2e} over {compared}");
    }

    /// Acceptance: with α > 0 the R peak moves to θo ≈ −θi − 2α (toward the root).
    #[test]
    fn tilt_moves_r_peak_toward_root() {
        for &(ti, alpha) in &[(30.0f64, 5.0f64), (0.0, 3.0), (-20.0, 8.0)] {
            let argmax = |alpha: f64| {
                let mut p = params(0.1, 0.3);
                p.alpha = alpha.to_radians();
                let m = Chiang16::new(p).unwrap();
                let (mut best, mut at) = (0.0, 0.0);
                for k in 0..=1800 {
                    let to = -90.0 + 0.1 * k as f64;
                    let a = Angles::new(ti.to_radians(), to.to_radians(), 0.0).unwrap();
                    let s = m.eval(&a);
                    let r = s.lobes[0].value.0[0];
                    if r > best {
                        (best, at) = (r, to);
                    }
                    assert!(
                        (s.lobes[0].cone.unwrap() - (-ti - 2.0 * alpha).to_radians()).abs() < 1e-12
                    );
                }
                at
            };
            let (tilted, flat) = (argmax(alpha), argmax(0.0));
            assert!(
                (tilted - (-ti - 2.0 * alpha)).abs() <= 0.5,
                "θi={ti}: peak {tilted}"
            );
            assert!((flat + ti).abs() <= 0.5);
            assert!(tilted < flat - 1.5 * alpha);
        }
    }

    /// Acceptance: S(φ) = S(−φ) in the far field (with tilt and absorption); the near field
    /// maps h → −h.
    #[test]
    fn mirror_symmetry() {
        let mut rng = Rng(3);
        let mut p = params(0.25, 0.35);
        p.alpha = 4f64.to_radians();
        p.sigma_a = Rgb::new(0.2, 0.6, 1.4);
        let far = Chiang16::new(p).unwrap();
        for _ in 0..50 {
            let (ti, to, phi) = (
                (rng.next() - 0.5) * 3.1,
                (rng.next() - 0.5) * 3.1,
                (rng.next() - 0.5) * 6.2,
            );
            let h = 2.0 * rng.next() - 1.0;
            let a = Angles::new(ti, to, phi).unwrap();
            let b = Angles::new(ti, to, -phi).unwrap();
            for l in 0..4 {
                let (x, y) = (far.eval(&a).lobes[l].value, far.eval(&b).lobes[l].value);
                let (u, w) = (
                    far.eval_at(&a, h).lobes[l].value,
                    far.eval_at(&b, -h).lobes[l].value,
                );
                for c in 0..3 {
                    assert!((x.0[c] - y.0[c]).abs() <= 1e-12 * x.0[c].abs() + 1e-300);
                    assert!((u.0[c] - w.0[c]).abs() <= 1e-12 * u.0[c].abs() + 1e-300);
                }
            }
        }
    }
}
