//! The lobe form: S_p = N_p(θi, φ) · M_c(θo | θcone_p(θi, φ), v_p(θi, φ)), with the record
//! (N…, Δ = θcone + θi_node, σ = √v) interpolated multilinearly over the outer nodes and
//! linearly in φ; evaluation of M_c and exact sampling of |φ| and θo.

use super::block::{Block, Blocks};
use super::fast;
use super::grid::{Corners, Point, HALF_PI};
use super::{Material, INV_4PI};
use crate::conventions::Rgb;
use crate::distrib::PiecewiseLinear1D;
use crate::longitudinal::{V_MAX, V_MIN};
use crate::query::{Eval, Lod};
use crate::real::Real;

const QUARTER_PI: f32 = core::f32::consts::FRAC_PI_4;

const PI: f32 = core::f32::consts::PI;

/// M_c(θo | θc, v) in f32 (d'Eon et al. 2011, Eq. 7, in cone form; docs/runtime.md): the
/// formula and I₀ polynomials of [`crate::longitudinal::mc`] (Abramowitz & Stegun
/// 9.8.1/9.8.2), written in linear rather than log form,
///
///   M_c = κ / (1 − e^{−2κ}) · e^{−2κ sin²((θo − θc)/2)} · e^{−a} I₀(a),
///   κ = 1/v, a = κ cos θc cos θo,
///
/// with one [`fast::exp`] for the two exponentials, the normalization's correction dropped
/// where it is below f32 resolution (κ > 9, e^{−18} = 1.5e-8) and taken from
/// [`fast::one_minus_exp_neg`] (a second exponential, for 0.175 < κ ≤ 9 only) otherwise.
/// (A branch-free form that computes both sides of each choice and selects runs more
/// instructions: the compiler does not map it onto SIMD lanes.)
/// θo, θc ∈ [−π/2, π/2], so sin and cos are the polynomials of [`fast::sin_cos`]; `cos_o` is
/// max(cos θo, 0), computed once per query.
#[inline(always)]
pub(super) fn mc(theta_o: f32, cos_o: f32, theta_c: f32, v: f32) -> f32 {
    // v is clamped to the range of the shared lobe (V_MIN keeps κ finite).
    let v = v.clamp_to(V_MIN as f32, V_MAX as f32);
    let k = 1.0 / v;
    let s = fast::sin((theta_o - theta_c) * 0.5);
    let a = k * fast::cos(theta_c).max(0.0) * cos_o;
    let norm = if k > 9.0 {
        k
    } else {
        k / fast::one_minus_exp_neg(2.0 * k)
    };
    let e = -2.0 * k * s * s;
    if a <= 3.75 {
        norm * fast::exp(e - a) * (1.0 + crate::bessel::i0_minus_one_small_f32(a))
    } else {
        norm * fast::exp(e) * crate::bessel::sqrt_x_i0e_large_f32(a) / libm::sqrtf(a)
    }
}

/// θo drawn from M_c(· | θc, v) exactly (the inverse CDF of [`crate::longitudinal::sample`],
/// d'Eon et al. 2013): the cosine of the angle ψ to the cone axis from
/// w = 1 − cos ψ = −v ln(1 + (1 − u₁)(e^{−2/v} − 1)), the rotation about the axis from u₂,
/// and sin θo = cos ψ sin θc + sin ψ cos ρ cos θc. Only cos ρ enters, and ρ = πu₂ has the
/// same cos ρ distribution as a uniform angle over the full circle.
///
/// θo is not taken as asin(sin θo): near the poles that loses the lobe (asin(1 − 6e-8) is
/// 3.5e-4 from π/2, far outside a cone of width 1e-5). Instead the distance to the nearer
/// pole, d = 1 ∓ sin θo, is formed without cancellation from 1 ∓ sin θc = 2 sin²(π/4 ∓ θc/2)
/// and w, and θo = ±(π/2 − 2 asin √(d/2)) (an asin argument ≤ 1/√2). The log and the asin
/// are [`fast::log1p`] and [`fast::asin`], as the rest are the polynomials of [`fast`]: the
/// shader evaluates the same operations.
#[inline]
pub(super) fn sample_cone(theta_c: f32, v: f32, u1: f32, u2: f32) -> f32 {
    let v = v.clamp_to(V_MIN as f32, V_MAX as f32);
    let u1 = u1.clamp_to(0.0, 1.0);
    let inner = fast::log1p(-(1.0 - u1) * fast::one_minus_exp_neg(2.0 / v));
    // w ∈ [0, 2] up to rounding.
    let w = (-v * inner).clamp_to(0.0, 2.0);
    let sin_psi = (w * (2.0 - w)).safe_sqrt();
    let theta_c = theta_c.clamp_to(-HALF_PI, HALF_PI);
    let (s_c, c_c) = fast::sin_cos(theta_c);
    // cos(πu₂) = sin(π/2 − πu₂), an argument in [−π/2, π/2].
    let cos_rho = fast::sin(HALF_PI - PI * u2.clamp_to(0.0, 1.0));
    let t = sin_psi * cos_rho * c_c.max(0.0);
    // sin θo = sin θc − w sin θc + t; its distances to +1 and −1, each without cancellation
    // (π/4 ∓ θc/2 ∈ [0, π/2]).
    let g_n = fast::sin(QUARTER_PI - 0.5 * theta_c);
    let g_s = fast::sin(QUARTER_PI + 0.5 * theta_c);
    let to_north = 2.0 * g_n * g_n + w * s_c - t;
    let to_south = 2.0 * g_s * g_s - w * s_c + t;
    let (d, sign) = if to_north <= to_south {
        (to_north, 1.0)
    } else {
        (to_south, -1.0)
    };
    // d ∈ [0, 1] up to rounding: the nearer pole is at most 90° away.
    let half = (0.5 * d.clamp_to(0.0, 1.0)).safe_sqrt();
    sign * (HALF_PI - 2.0 * fast::asin(half))
}

impl Material<'_> {
    /// The interpolated blocks and cone inputs (θcone, v) of every slot at a point (v with
    /// the LOD blur). Lanes of dropped and absent slots are evaluated but never used.
    #[inline(always)]
    pub(super) fn lobe_inputs<B: Blocks>(
        &self,
        src: &B,
        lod: &Lod,
        p: &Point,
    ) -> (Block, [f32; 4], [f32; 4]) {
        let blur2 = lod.blur2();
        let r = src.interpolate(&p.corners, p.pj, p.pt);
        let tc = r.0[3];
        let var = r.0[4].map(|sigma| sigma * sigma + blur2);
        (r, tc, var)
    }

    /// S and the sampling density at a point of a lobe-form table. The four M_c are
    /// evaluated as one fixed-width loop (the compiler maps it onto SIMD lanes).
    #[inline(always)]
    pub(super) fn eval_lobe<B: Blocks>(&self, src: &B, lod: &Lod, p: &Point) -> (Eval, f32) {
        let (r, tc, var) = self.lobe_inputs(src, lod, p);
        let cos_o = fast::cos(p.theta_o).max(0.0);
        let mut m = [0.0f32; 4];
        for s in 0..4 {
            m[s] = mc(p.theta_o, cos_o, tc[s], var[s]);
        }
        self.accumulate_lobe(lod, &p.corners, &r, &m)
    }

    /// Per-lobe values N·M_c, the LOD residual and the pdf from the interpolated block and
    /// the M_c values.
    #[inline(always)]
    pub(super) fn accumulate_lobe(
        &self,
        lod: &Lod,
        c: &Corners,
        r: &Block,
        m: &[f32; 4],
    ) -> (Eval, f32) {
        let mut e = Eval::default();
        let mut dropped = Rgb::zero();
        let mut kept_mean = 0.0f32;
        for (s, &ms) in m.iter().enumerate().take(self.n_slots) {
            let lobe = self.slot_lobe[s];
            if !lod.lobes.contains(lobe) {
                dropped += self.slot_albedo(s, c);
                continue;
            }
            kept_mean += r.mean(s) * ms;
            let v = Rgb([r.0[0][s] * ms, r.0[1][s] * ms, r.0[2][s] * ms]);
            e.lobes[lobe.index()] = v;
            e.total += v;
        }
        self.finish(e, dropped, kept_mean, self.total_weight(c))
    }

    /// |φ| from the piecewise-linear N̄ of slot s at outer node k, θo from M_c at the
    /// interpolated (θcone, v). `ur` ∈ [0, 1) is the rescaled lobe-choice number: its half
    /// selects the sign (by the caller) and its rescaled rest drives the cone radius.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(super) fn sample_lobe<B: Blocks>(
        &self,
        src: &B,
        s: usize,
        k: usize,
        c: &Corners,
        ur: f32,
        u1: f32,
        u2: f32,
        lod: &Lod,
    ) -> (f32, f32) {
        let nphi = self.phi.n;
        let sk = s * self.n_outer + k;
        let cdf = &self.cdf[sk * nphi..(sk + 1) * nphi];
        let d = PiecewiseLinear1D {
            n: nphi,
            h: self.phi.step,
            f: |j: usize| src.mean(s, k, j),
            cum: |j: usize| cdf[j],
        };
        let (_, _, x) = d.sample(u1);
        let phi_abs = x.clamp_to(0.0, PI);
        let (pj, pt) = self.phi.locate(phi_abs);
        let r = src.interpolate_slot(s, c, pj, pt);
        let var = r[4] * r[4] + lod.blur2();
        let u_rad = if ur < 0.5 { 2.0 * ur } else { 2.0 * ur - 1.0 };
        (phi_abs, sample_cone(r[3], var, u_rad, u2))
    }

    /// The residual, the pdf, and the total from the per-lobe sums of an evaluation.
    #[inline(always)]
    pub(super) fn finish(
        &self,
        mut e: Eval,
        dropped: Rgb,
        kept_mean: f32,
        total_weight: f32,
    ) -> (Eval, f32) {
        e.isotropic = dropped * INV_4PI;
        e.total += e.isotropic;
        let num = kept_mean + dropped.mean() * INV_4PI;
        let pdf = if total_weight > 0.0 {
            num / total_weight
        } else {
            0.0
        };
        (e, pdf)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::longitudinal;

    /// Narrow cones at and next to the poles: every sample lies within a few σ of the cone,
    /// where M_c is positive (a sample of θo = asin(sin θo) lands 3.5e-4 from a cone at
    /// 1.5707963 and has M_c = 0 there, for σ = 1e-5).
    #[test]
    fn sample_cone_keeps_narrow_polar_lobes() {
        // The f32 just below π/2 (1.5707963), 6e-6 below it, and 0.8e-3 below it.
        let below = f32::from_bits(HALF_PI.to_bits() - 1);
        for &tc in &[
            HALF_PI,
            below,
            HALF_PI - 6e-6,
            HALF_PI - 8e-4,
            -HALF_PI,
            -below,
            -(HALF_PI - 8e-4),
        ] {
            for &v in &[1e-10f32, 1e-8, 1e-6] {
                let sigma = v.sqrt();
                for i in 0..64 {
                    for j in 0..16 {
                        let u1 = (i as f32 + 0.5) / 64.0;
                        let u2 = (j as f32 + 0.5) / 16.0;
                        let to = sample_cone(tc, v, u1, u2);
                        assert!(
                            (to - tc).abs() <= 8.0 * sigma + 3e-7,
                            "θc {tc} v {v} u ({u1}, {u2}): θo {to}"
                        );
                        let m = mc(to, libm::cosf(to).max(0.0), tc, v);
                        assert!(m > 0.0, "θc {tc} v {v} u ({u1}, {u2}): M_c(θo {to}) = {m}");
                    }
                }
            }
        }
    }

    #[test]
    fn mc_matches_longitudinal_mc() {
        let mut worst = 0.0f64;
        for &v in &[
            1e-10f32, 1e-6, 1e-4, 1e-3, 0.01, 0.05, 0.1, 0.11, 0.3, 1.0, 3.0, 30.0, 1e12,
        ] {
            for ic in -20..=20 {
                let tc = ic as f32 * 0.078;
                for io in -40..=40 {
                    let to = (io as f32 * 0.0393).clamp_to(-HALF_PI, HALF_PI);
                    let a = longitudinal::mc(to as f64, tc as f64, v as f64);
                    let b = mc(to, libm::cosf(to).max(0.0), tc, v) as f64;
                    let scale = a.max(1e-3 * longitudinal::mc(tc as f64, tc as f64, v as f64));
                    let r = (a - b).abs() / scale;
                    worst = worst.max(r);
                    assert!(r < 2e-5, "v {v} θc {tc} θo {to}: {a} vs {b}");
                }
            }
        }
        assert!(worst > 0.0);
        eprintln!("mc worst relative deviation {worst:.2e}");
    }

    #[test]
    fn sample_cone_matches_longitudinal_sample() {
        // Same u₁ gives the same cone radius; the rotation maps differ (πu₂ here, 2πu₂
        // there) but agree at u₂ = 0. At u₁ → 0 the sample is the antipode of the cone
        // axis, where sin ψ = √(w(2 − w)) amplifies the f32 rounding of w ≈ 2, so the
        // endpoints are left out.
        for &v in &[1e-4f32, 0.01, 0.3, 3.0, 100.0] {
            for ic in -8..=8 {
                let tc = ic as f32 * 0.19;
                for iu in 1..20 {
                    let u1 = iu as f32 / 20.0;
                    let a = longitudinal::sample(tc, v, u1, 0.0);
                    let b = sample_cone(tc, v, u1, 0.0);
                    assert!((a - b).abs() < 2e-4, "v {v} θc {tc} u {u1}: {a} vs {b}");
                }
            }
        }
    }
}
