//! d'Eon's longitudinal lobe in cone form, M_c(θo | θc, v), its exact sin-moments, the
//! moment fit, and exact sampling.
//!
//! M_c is the θo-marginal of a von Mises–Fisher lobe of concentration κ = 1/v whose mean
//! lies on the cone of longitudinal angle θc, averaged over the cone (d'Eon et al. 2011,
//! Eq. 7, with θi replaced by −θc; docs/theory.md §2.2.1):
//!
//!   M_c(θo | θc, v) = κ / (2 sinh κ) · exp(κ sin θc sin θo) · I₀(κ cos θc cos θo),
//!
//! normalized so that ∫_{−π/2}^{π/2} M_c cos θo dθo = 1 for every θc and v. Units: per unit
//! (cos θo dθo), i.e. per unit sin θo.
//!
//! Everything here is generic over [`Real`]: the baker evaluates it in f64, the runtime in f32.

use crate::real::Real;

/// Smallest variance the formulas accept (radians²). Narrower lobes are clamped to this:
/// at v = 1e-10 the lobe is 1e-5 rad wide, far below any table's resolution, and κ = 1e10
/// keeps every intermediate finite in f32.
pub const V_MIN: f64 = 1e-10;
/// Largest variance the formulas accept. Above it M_c equals ½ (uniform in sin θo) to
/// within 1e-12, and the clamp keeps κ = 1/v away from 0, where ln κ − ln(1 − e^{−2κ}) is 0/0.
pub const V_MAX: f64 = 1e12;

#[inline]
fn kappa<T: Real>(v: T) -> T {
    T::ONE / v.clamp_to(T::from_f64(V_MIN), T::from_f64(V_MAX))
}

/// ln M_c(θo | θc, v) in the stable, branch-free log form (docs/theory.md §2.2.1):
///
///   ln M_c = −2κ sin²((θo − θc)/2) + ln I₀e(κ cos θc cos θo) + ln κ − ln(1 − e^{−2κ}).
///
/// Writing 1 − cos(θo − θc) as 2 sin²(·/2) avoids the cancellation of three terms of size κ
/// at the lobe peak (docs/theory.md §4.2). Angles in radians, θ ∈ [−π/2, π/2]; v in radians².
#[inline]
pub fn ln_mc<T: Real>(theta_o: T, theta_c: T, v: T) -> T {
    let k = kappa(v);
    let s = ((theta_o - theta_c) * T::HALF).sin();
    // cos θ ≥ 0 on [−π/2, π/2]; the clamp removes rounding just below zero at ±π/2.
    let a = k * theta_c.cos().max(T::ZERO) * theta_o.cos().max(T::ZERO);
    -T::TWO * k * s * s + a.ln_i0e() + k.ln() - (-(-T::TWO * k).exp_m1()).ln()
}

/// M_c(θo | θc, v), per unit sin θo (see [`ln_mc`]).
#[inline]
pub fn mc<T: Real>(theta_o: T, theta_c: T, v: T) -> T {
    ln_mc(theta_o, theta_c, v).exp()
}

/// The Langevin function A(κ) = coth κ − 1/κ, the mean resultant length of a vMF lobe.
pub fn langevin<T: Real>(k: T) -> T {
    if k < T::from_f64(1e-3) {
        // A(κ) = κ/3 − κ³/45 + 2κ⁵/945 − …; the direct form cancels catastrophically here.
        let k2 = k * k;
        k * (T::ONE / T::from_f64(3.0) - k2 / T::from_f64(45.0)
            + T::TWO * k2 * k2 / T::from_f64(945.0))
    } else {
        // coth κ = (1 + e^{−2κ}) / (1 − e^{−2κ}), with 1 − e^{−2κ} = −expm1(−2κ).
        let e = (-T::TWO * k).exp();
        (T::ONE + e) / (-(-T::TWO * k).exp_m1()) - T::ONE / k
    }
}

/// Exact first sin-moment of M_c: E[sin θo] = A(κ) sin θc (docs/theory.md §2.2.1).
pub fn mean_sin<T: Real>(theta_c: T, v: T) -> T {
    langevin(kappa(v)) * theta_c.sin()
}

/// Exact second sin-moment of M_c: E[sin² θo] = A/κ + (1 − 3A/κ) sin² θc.
pub fn mean_sin2<T: Real>(theta_c: T, v: T) -> T {
    let k = kappa(v);
    let r = langevin(k) / k;
    let s = theta_c.sin();
    r + (T::ONE - T::from_f64(3.0) * r) * s * s
}

/// The lobe parameters whose M_c reproduces two sin-moments exactly (docs/theory.md §2.5.5).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConeFit {
    /// Cone angle θc, radians.
    pub theta_c: f64,
    /// Variance v = 1/κ, radians².
    pub v: f64,
    /// True when the moments lay outside what any M_c can produce and the nearest
    /// admissible lobe was returned instead.
    pub clamped: bool,
}

/// Solve A/κ + (1 − 3A/κ)(m₁/A)² = m₂ for κ by bisection on ln κ, then
/// sin θc = m₁/A(κ) (docs/theory.md §2.5.5).
///
/// `m1` = E[sin θo] and `m2` = E[sin² θo] of a distribution on [−1, 1]. Moments that no M_c
/// can reproduce (m₂ < m₁² by rounding, or a spread wider than the uniform one) give the
/// nearest admissible lobe with `clamped = true`.
pub fn fit_moments(m1: f64, m2: f64) -> ConeFit {
    let m1 = m1.clamp(-1.0, 1.0);
    let m2 = m2.clamp(m1 * m1, 1.0);
    let g = |k: f64| {
        let a = langevin(k);
        let s = m1 / a;
        a / k + (1.0 - 3.0 * a / k) * s * s
    };
    // Admissible κ satisfy A(κ) ≥ |m₁| (so |sin θc| ≤ 1). A is increasing; find κ_lo.
    let k_hi = 1.0 / V_MIN;
    let mut k_lo = 1.0 / V_MAX;
    if m1.abs() > 0.0 {
        if langevin(k_hi) <= m1.abs() {
            return ConeFit {
                theta_c: m1.signum() * core::f64::consts::FRAC_PI_2,
                v: V_MIN,
                clamped: true,
            };
        }
        let (mut lo, mut hi) = (libm::log(k_lo), libm::log(k_hi));
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if langevin(libm::exp(mid)) < m1.abs() {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        k_lo = libm::exp(hi);
    }
    // g decreases from g(κ_lo) (widest admissible lobe) to m₁² (κ → ∞).
    let (g_lo, g_hi) = (g(k_lo), g(k_hi));
    let (k, clamped) = if m2 >= g_lo {
        (k_lo, m2 > g_lo * (1.0 + 1e-12))
    } else if m2 <= g_hi {
        (k_hi, m2 < g_hi * (1.0 - 1e-12))
    } else {
        let (mut lo, mut hi) = (libm::log(k_lo), libm::log(k_hi));
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if g(libm::exp(mid)) > m2 {
                lo = mid;
            } else {
                hi = mid;
            }
            if hi - lo < 1e-15 {
                break;
            }
        }
        (libm::exp(0.5 * (lo + hi)), false)
    };
    let s = (m1 / langevin(k)).clamp(-1.0, 1.0);
    ConeFit {
        theta_c: libm::asin(s),
        v: 1.0 / k,
        clamped,
    }
}

/// Draw θo from M_c(· | θc, v) exactly, by the vMF construction with the stable inversion of
/// Jakob (2012) (docs/theory.md §2.3). `u1, u2 ∈ [0, 1]`.
///
/// With w = 1 − cos ψ = −v ln(1 + (1 − u₁)(e^{−2/v} − 1)) the angle ψ from the lobe's mean is
/// vMF-distributed; the mean sits on the cone at an azimuth 2πu₂ around the cone's axis:
///   sin θo = cos ψ sin θc + sin ψ cos(2πu₂) cos θc.
/// The density of sin θo is exactly M_c.
#[inline]
pub fn sample<T: Real>(theta_c: T, v: T, u1: T, u2: T) -> T {
    let v = v.clamp_to(T::from_f64(V_MIN), T::from_f64(V_MAX));
    let u1 = u1.clamp_to(T::ZERO, T::ONE);
    // ln(u₁ + (1−u₁)e^{−2/v}) written as ln_1p((1−u₁)·expm1(−2/v)): accurate for every v.
    let inner = ((T::ONE - u1) * (-T::TWO / v).exp_m1()).ln_1p();
    // inner = −∞ only when u₁ = 0 and e^{−2/v} underflows, an event of probability
    // e^{−2/v} < 1e-38; clamping w to [0, 2] maps it to the antipode, keeping the sampler total.
    let w = (-v * inner).clamp_to(T::ZERO, T::TWO);
    let cos_psi = T::ONE - w;
    let sin_psi = (w * (T::TWO - w)).safe_sqrt();
    let (s_c, c_c) = theta_c.sin_cos();
    let sin_o = cos_psi * s_c + sin_psi * (T::TWO * T::PI * u2).cos() * c_c.max(T::ZERO);
    sin_o.safe_asin()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ∫ f(θo) cos θo dθo by composite Gauss–Legendre in θo, with panels refined around the
    /// cone so narrow lobes (also near the poles) are resolved.
    fn integrate_sin(f: impl Fn(f64) -> f64, center: f64, width: f64) -> f64 {
        // 5-point Gauss–Legendre nodes and weights on [−1, 1].
        const X: [f64; 5] = [
            0.0,
            0.538_469_310_105_683_1,
            -0.538_469_310_105_683_1,
            0.906_179_845_938_664,
            -0.906_179_845_938_664,
        ];
        const W: [f64; 5] = [
            0.568_888_888_888_888_9,
            0.478_628_670_499_366_5,
            0.478_628_670_499_366_5,
            0.236_926_885_056_189_1,
            0.236_926_885_056_189_1,
        ];
        let h_pi = core::f64::consts::FRAC_PI_2;
        let mut edges = vec![-h_pi, h_pi];
        for k in -400..=400 {
            let e = center + k as f64 * width * 0.05;
            if e > -h_pi && e < h_pi {
                edges.push(e);
            }
        }
        for k in 1..314 {
            edges.push(-h_pi + k as f64 * 0.01);
        }
        edges.sort_by(f64::total_cmp);
        let mut sum = 0.0;
        for w in edges.windows(2) {
            let (a, b) = (w[0], w[1]);
            let (m, h) = (0.5 * (a + b), 0.5 * (b - a));
            for i in 0..5 {
                let t = m + h * X[i];
                sum += W[i] * h * f(t) * libm::cos(t);
            }
        }
        sum
    }

    #[test]
    fn reference_values_physics_5_3() {
        // (θi, θo, v, M) with the cone at θc = −θi (docs/theory.md §5.3).
        let rows = [
            (0.0, 0.0, 0.01, 3.99443793),
            (0.3, -0.3, 0.01, 4.181689775),
            (0.3, -0.2, 0.01, 2.505074724),
            (0.5, -0.5, 0.1, 1.462879045),
            (0.5, 0.2, 0.1, 0.1315512457),
            (1.2, -1.2, 0.05, 5.247657302),
            (0.3, -0.3, 1.0, 0.5661206486),
            (0.3, 0.9, 4.0, 0.4695822453),
            (0.0, 0.0, 1e-4, 39.89472675),
        ];
        for (ti, to, v, m) in rows {
            let got = mc(to, -ti, v);
            assert!(
                (got - m).abs() / m < 1e-8,
                "M({ti},{to},{v}) = {got}, want {m}"
            );
        }
    }

    #[test]
    fn normalized_and_moments_exact() {
        for &v in &[1e-5, 1e-4, 1e-3, 1e-2, 0.0794, 0.1, 1.0, 10.0] {
            for &deg in &[-89.0, -60.0, -30.0, 0.0, 17.0, 45.0, 75.0, 89.0] {
                let tc = f64::to_radians(deg);
                let w = libm::sqrt(v);
                let n = integrate_sin(|t| mc(t, tc, v), tc, w);
                assert!((n - 1.0).abs() < 1e-9, "norm v={v} θc={deg}: {n}");
                let m1 = integrate_sin(|t| mc(t, tc, v) * libm::sin(t), tc, w);
                let m2 = integrate_sin(|t| mc(t, tc, v) * libm::sin(t).powi(2), tc, w);
                assert!(
                    (m1 - mean_sin(tc, v)).abs() < 1e-9,
                    "m1 v={v} θc={deg}: {m1} vs {}",
                    mean_sin(tc, v)
                );
                assert!(
                    (m2 - mean_sin2(tc, v)).abs() < 1e-9,
                    "m2 v={v} θc={deg}: {m2} vs {}",
                    mean_sin2(tc, v)
                );
            }
        }
        // docs/theory.md §5.3: θi = 1.0, v = 0.0794.
        assert!((mean_sin(-1.0, 0.0794) - -0.77465819).abs() < 1e-8);
        assert!((mean_sin2(-1.0, 0.0794) - 0.62589782).abs() < 1e-8);
    }

    #[test]
    fn fit_inverts_moments() {
        for &v in &[1e-6, 1e-4, 0.01, 0.1, 1.0, 5.0] {
            for &deg in &[-85.0, -40.0, 0.0, 10.0, 60.0, 88.0] {
                let tc = f64::to_radians(deg);
                let fit = fit_moments(mean_sin(tc, v), mean_sin2(tc, v));
                assert!(!fit.clamped);
                assert!((fit.theta_c - tc).abs() < 1e-6, "θc {deg} v {v}: {fit:?}");
                assert!((fit.v - v).abs() / v < 1e-5, "v {v} θc {deg}: {fit:?}");
            }
        }
        let f = fit_moments(0.3, 0.01); // m₂ < m₁²: inadmissible
        assert!(f.theta_c.is_finite() && f.v.is_finite());
    }

    #[test]
    fn f32_matches_f64() {
        for &v in &[1e-4f64, 0.01, 0.3, 3.0] {
            for k in -20..=20 {
                let to = k as f64 * 0.075;
                let a = mc(to, -0.4, v);
                let b = mc(to as f32, -0.4f32, v as f32) as f64;
                assert!(
                    (a - b).abs() <= 2e-5 * a.max(1e-3 / libm::sqrt(v)),
                    "v={v} θo={to}: {a} vs {b}"
                );
            }
        }
    }

    #[test]
    fn extremes_are_finite() {
        for &v in &[0.0f64, 1e-300, 1e-12, 1e30, f64::MAX] {
            for &t in &[
                -core::f64::consts::FRAC_PI_2,
                0.0,
                core::f64::consts::FRAC_PI_2,
            ] {
                for &c in &[
                    -core::f64::consts::FRAC_PI_2,
                    0.3,
                    core::f64::consts::FRAC_PI_2,
                ] {
                    let m = mc(t, c, v);
                    assert!(m.is_finite() && m >= 0.0, "mc({t},{c},{v}) = {m}");
                    let m32 = mc(t as f32, c as f32, v as f32);
                    assert!(m32.is_finite() && m32 >= 0.0, "mc32({t},{c},{v}) = {m32}");
                    for &u in &[0.0, 0.5, 1.0] {
                        assert!(sample(c, v, u, u).is_finite());
                        assert!(sample(c as f32, v as f32, u as f32, u as f32).is_finite());
                    }
                }
            }
        }
    }

    #[test]
    fn sampling_reproduces_moments() {
        // Deterministic stratified u so the test cannot flake.
        let (tc, v) = (-0.7f64, 0.05f64);
        let n = 400;
        let (mut s1, mut s2) = (0.0, 0.0);
        for i in 0..n {
            for j in 0..n {
                let t = sample(
                    tc,
                    v,
                    (i as f64 + 0.5) / n as f64,
                    (j as f64 + 0.5) / n as f64,
                );
                s1 += libm::sin(t);
                s2 += libm::sin(t).powi(2);
            }
        }
        let nn = (n * n) as f64;
        assert!((s1 / nn - mean_sin(tc, v)).abs() < 1e-4);
        assert!((s2 / nn - mean_sin2(tc, v)).abs() < 1e-4);
    }
}
