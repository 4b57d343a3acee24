//! `chiang16`: Chiang, Bitterli, Tappan & Burley 2016, "A Practical and Controllable Hair and
//! Fur Model for Production Path Tracing", exactly as pbrt-v4's `HairBxDF` implements it
//! (docs/theory.md §2.4), in the project's energy form and conventions.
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
//! Directions (docs/cli.md, "Directions of non-reciprocal models"): ωi (θi) is the CAMERA direction and ωo (θo)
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
//! and would need α_pbrt-v3 = +α (docs/theory.md §2.4). With [`I0Approx::Pbrt`] our near field
//! reproduces pbrt-v4's formulas to ~5e-5 relative: pbrt writes ln 2 as 0.6931 and drops
//! e^{−2/v} (≤ 2e-9) in its v ≤ 0.1 branch; with [`I0Approx::Accurate`] the lobes differ
//! from pbrt's by exactly pbrt's I₀ error (−2% near a = κ cos θ cos θ′ = 12, docs/theory.md §4.1).

use core::f64::consts::PI;

use crate::FiberParams;
use fiberlut::longitudinal::{self, V_MAX, V_MIN};
use fiberlut::Rgb;

use crate::model::baseline::ModelError;
use crate::model::far_field::{
    graded_albedo_at, phi_lobes, Longitudinal, NearField, NearFieldBase, SmoothTerms,
};
use crate::model::LobeAlbedo;
use crate::physics::azimuthal::trimmed_logistic;
use crate::physics::geometry::Entry;
use crate::physics::truncated_i0::truncated_ln_i0;

/// Smallest logistic scale used: s(β_n = 0) = 0 would make ℓ(0; s) = 0/0 (pbrt-v3#219's
/// analogue for N). At s = 1e-6 the lobe is 1e-6 rad wide, far below any table's resolution.
pub const S_MIN: f64 = 1e-6;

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
    /// pbrt's approximation: the 10-term series below x = 12 and the one-term asymptotic form
    /// above ([`truncated_ln_i0`]). For comparisons with pbrt's own values only.
    Pbrt,
}

/// ln M_c(θo | θc, v) (docs/theory.md §2.2.1) with the chosen ln I₀.
/// `Accurate` is [`longitudinal::ln_mc`]; `Pbrt` is the same stable log form with ln I₀e(a)
/// replaced by the truncated ln I₀(a) − a.
pub fn ln_m(theta_o: f64, theta_c: f64, v: f64, i0: I0Approx) -> f64 {
    match i0 {
        I0Approx::Accurate => longitudinal::ln_mc(theta_o, theta_c, v),
        I0Approx::Pbrt => {
            let k = 1.0 / v.clamp(V_MIN, V_MAX);
            let s = (0.5 * (theta_o - theta_c)).sin();
            let a = k * theta_c.cos().max(0.0) * theta_o.cos().max(0.0);
            -2.0 * k * s * s + (truncated_ln_i0(a) - a) + k.ln() - (-(-2.0 * k).exp_m1()).ln()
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

/// The Chiang et al. 2016 / pbrt-v4 hair model, near field (given h) or far field; the
/// detector width [`NearFieldBase::width`] is the logistic scale s.
#[derive(Clone, Debug)]
pub struct Chiang16 {
    pub(crate) base: NearFieldBase,
    i0: I0Approx,
}

impl Chiang16 {
    /// The far field: S = ½∫₋₁¹ S(h) dh, by composite Gauss–Legendre in γ = arcsin h
    /// (`OffsetRule::for_width` with the logistic scale s: panels of width πs/2 in γ, 8
    /// points each, [`KINK_MIN_PANELS`] to 256 panels; e.g. 672 nodes at β_n = 0.1, 256 at
    /// β_n ≥ 0.35). Measured pointwise relative error (against 4× the panels, where
    /// S > 1e-3): 8e-10 at β_n = 0.1, 1.2e-7 at 0.3, 8e-8 at 0.5, 4e-6 at 0.8, 1.1e-5 at 0.9,
    /// 1.4e-6 at 1. The wide lobes converge only algebraically because pbrt's trimmed
    /// logistic of the wrapped offset has a kink at Δφ = ±π, whose position in h moves with
    /// φ; see `far_field::tests::h_rule_converged`. Below s ≈ 0.0078 (β_n ≲ 0.04) the cap of
    /// 256 panels under-resolves the far field pointwise (the albedo route is unaffected).
    pub fn new(params: FiberParams) -> Result<Chiang16, ModelError> {
        let base = NearFieldBase::far_field(params, logistic_scale, KINK_MIN_PANELS)?;
        Ok(Chiang16 {
            base,
            i0: I0Approx::Accurate,
        })
    }

    /// The near field at offset h ∈ [−1, 1] (pbrt-v4's `HairBxDF(h, …)`).
    pub fn near_field(params: FiberParams, h: f64) -> Result<Chiang16, ModelError> {
        let base = NearFieldBase::near_field(params, logistic_scale, h)?;
        Ok(Chiang16 {
            base,
            i0: I0Approx::Accurate,
        })
    }

    /// Use `i0` for ln I₀ in the longitudinal lobes.
    pub fn with_i0(mut self, i0: I0Approx) -> Chiang16 {
        self.i0 = i0;
        self
    }
}

impl NearField for Chiang16 {
    const NAME: &'static str = "chiang16";

    fn base(&self) -> &NearFieldBase {
        &self.base
    }

    /// (θc, v, M_p(θo)) per lobe; M does not depend on h or φ in this model.
    fn longitudinal(&self, theta_i: f64, theta_o: f64) -> Longitudinal {
        core::array::from_fn(|p| {
            let c = tilted_cone(theta_i, p, self.base.params.alpha);
            let v = self.base.v[p];
            (c, v, ln_m(theta_o, c, v, self.i0).exp())
        })
    }

    /// The smooth fiber entered on the camera side at θi (a_p does not read θo).
    fn offset_terms(&self, h: f64, theta_i: f64, _theta_o: f64) -> SmoothTerms {
        SmoothTerms::new(&self.base.params, h, theta_i)
    }

    /// A_p(h) ℓ(φ − Φ_p(h); s) with the trimmed logistic of scale s; the residual is uniform
    /// in φ.
    fn azimuthal_at(&self, t: &SmoothTerms, phi: f64) -> [Rgb<f64>; 4] {
        t.azimuthal(phi, |x| trimmed_logistic(x, self.base.width))
    }

    const AZIMUTHAL_READS_THETA_O: bool = false;

    /// Per-lobe albedo ∫∫ S(θi, θo, φ; h) cos θo dθo dφ of the near field at `h`, by the
    /// graded quadrature of [`graded_albedo_at`]: φ panels around Φ_p(h) at s.
    fn albedo_at(&self, theta_i: f64, h: f64) -> LobeAlbedo {
        let e = Entry::new(h, self.base.params.eta, theta_i);
        let lobes = phi_lobes(&e, self.base.width, 30.0);
        graded_albedo_at(self, theta_i, h, |_| lobes.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::checks::furnace_error;
    use crate::model::far_field::tests::{furnace_cases, params, BETAS, FURNACE_THETA_DEG};
    use crate::model::tests::{tilted, PHYSICS_5_4};
    use crate::model::FiberModel;
    use fiberlut::rng::SplitMix64;
    use fiberlut::Angles;

    /// The k-th prime base radical inverse of `a` (pbrt's `RadicalInverse(baseIndex, a)`).
    fn radical_inverse(base_index: usize, mut a: u64) -> f64 {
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
    fn uniform_sphere(u0: f64, u1: f64) -> [f64; 3] {
        let z = 1.0 - 2.0 * u0;
        let r = (1.0 - z * z).max(0.0).sqrt();
        let p = 2.0 * PI * u1;
        [r * p.cos(), r * p.sin(), z]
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

    /// Far-field per-lobe albedo against every row of docs/theory.md §5.4 (Chiang A_p, exact
    /// chord), which also checks the residual and the absorption path.
    #[test]
    fn lobe_energies_match_physics_5_4() {
        for (t, sa, want) in PHYSICS_5_4 {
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

    /// white furnace of the far field, σa = 0, α = 0, θi ∈ {0, 30, 60, 85}°,
    /// β_m, β_n ∈ {0.1, …, 0.9}: total albedo = 1 ± 1e-3 (quadrature of the near-field eval,
    /// per h, then over h).
    #[test]
    fn white_furnace_far_field() {
        use rayon::prelude::*;
        let worst = furnace_cases(&BETAS, &FURNACE_THETA_DEG)
            .par_iter()
            .map(|&(bm, bn, t)| {
                let m = Chiang16::new(params(bm, bn)).unwrap();
                (furnace_error(&m, t.to_radians()), bm, bn, t)
            })
            .collect::<Vec<_>>();
        for &(err, bm, bn, t) in &worst {
            assert!(err < 1e-3, "β_m={bm} β_n={bn} θi={t}°: |W−1| = {err}");
        }
        let w = worst.iter().map(|x| x.0).fold(0.0, f64::max);
        eprintln!("chiang16 far-field furnace: max |W − 1| = {w:.3e}");
    }

    /// White furnace of the near field by Monte Carlo over h and the light direction (the
    /// set-up of pbrt's `WhiteFurnace` hair test): h and ωo from radical inverses (bases 3, 5,
    /// 7), one camera direction ωi uniform on the sphere, σa = 0, α = 0; the estimate
    /// Σ S / (N/4π) of the albedo lies in [0.95, 1.05].
    #[test]
    fn near_field_white_furnace_sampled() {
        let mut rng = SplitMix64::new(2024);
        let wo = uniform_sphere(rng.next_f64(), rng.next_f64());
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

    /// At the silhouette, h = −1 (β_m = β_n = 0.1, σa = 0, fixed directions), every lobe is
    /// finite and non-negative (the configuration of pbrt's `HOnTheEdge` test).
    #[test]
    fn h_on_the_edge_is_finite() {
        let wo = [0.54986966, 0.03359017, 0.83457476];
        let wi = [-0.37383357, -0.91920084, 0.12376696];
        let m = Chiang16::near_field(params(0.1, 0.1), -1.0).unwrap();
        let a = fiberlut::angles_from_world([1.0, 0.0, 0.0], wo, wi).unwrap();
        let s = m.eval(&a);
        for l in &s.lobes {
            assert!(l.value.is_finite() && l.value.0.iter().all(|&x| x >= 0.0));
        }
    }

    /// With the accurate I₀ each lobe differs from the `I0Approx::Pbrt` lobe by exactly the
    /// truncated series' error: per lobe the ratio is exp(ln I₀(a) − truncated ln I₀(a)).
    #[test]
    fn i0_choice_changes_lobes_by_the_series_error() {
        let mut rng = SplitMix64::new(99);
        for _ in 0..400 {
            let p = FiberParams {
                eta: 1.2 + rng.next_f64(),
                beta_m: 0.05 + 0.95 * rng.next_f64(),
                beta_n: 0.05 + 0.95 * rng.next_f64(),
                alpha: (rng.next_f64() - 0.5) * 0.3,
                sigma_a: Rgb([3.0 * rng.next_f64(), rng.next_f64(), 0.0]),
                ..FiberParams::default()
            };
            let h = 2.0 * rng.next_f64() - 1.0;
            let ti = (rng.next_f64() - 0.5) * 3.1;
            let to = -ti + 0.3 * (rng.next_f64() - 0.5);
            let a = Angles::new(ti, to.clamp(-1.57, 1.57), (rng.next_f64() - 0.5) * 6.2).unwrap();
            let ours = Chiang16::near_field(p, h).unwrap();
            let sp = ours.clone().with_i0(I0Approx::Pbrt).eval(&a);
            let sa = ours.eval(&a);
            for p in 0..4 {
                let (x, y) = (sa.lobes[p].value.0[0], sp.lobes[p].value.0[0]);
                if y < 1e-280 {
                    continue;
                }
                let c = sa.lobes[p].cone.unwrap();
                let k = 1.0 / ours.base.v[p].max(V_MIN);
                let arg = k * c.cos().max(0.0) * a.theta_o.cos().max(0.0);
                let want = (fiberlut::bessel::ln_i0(arg) - truncated_ln_i0(arg)).exp();
                assert!(
                    (x / y - want).abs() < 1e-9 * want,
                    "lobe {p}: {} vs {want}",
                    x / y
                );
            }
        }
    }

    /// with α > 0 the R peak moves to θo ≈ −θi − 2α (toward the root).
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

    /// S(φ) = S(−φ) in the far field (with tilt and absorption); the near field
    /// maps h → −h.
    #[test]
    fn mirror_symmetry() {
        let mut rng = SplitMix64::new(3);
        let far = Chiang16::new(tilted(params(0.25, 0.35))).unwrap();
        for _ in 0..50 {
            let (ti, to, phi) = (
                (rng.next_f64() - 0.5) * 3.1,
                (rng.next_f64() - 0.5) * 3.1,
                (rng.next_f64() - 0.5) * 6.2,
            );
            let h = 2.0 * rng.next_f64() - 1.0;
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
