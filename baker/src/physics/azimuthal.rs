//! Normalized azimuthal distributions on the circle: the wrapped Gaussian (d'Eon 2011) and
//! the trimmed logistic (Chiang 2016). Angles in radians; densities per radian.

use core::f64::consts::PI;

use fiberlut::wrap_angle;

/// Wrapped Gaussian D(φ; σ) = Σ_k g(φ − 2πk; σ), normalized on (−π, π] (d'Eon et al. 2011,
/// Eq. 13). For σ < 1.5 the image sum is used with every image whose Gaussian tail could
/// exceed 1e-17 of the peak; for wider σ, the equivalent Fourier (theta-function) series
/// (1/2π)(1 + 2 Σ_n e^{−n²σ²/2} cos nφ), which converges fast there (docs/theory.md §4.5).
pub fn wrapped_gaussian(phi: f64, sigma: f64) -> f64 {
    WrappedGaussian::new(sigma).eval(phi)
}

/// [`wrapped_gaussian`] of one width σ (radians), with what depends on σ alone computed once.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WrappedGaussian {
    sigma: f64,
    /// Images −kmax..=kmax of the image sum (σ < 1.5).
    kmax: i32,
    /// 1/(σ√(2π)).
    norm: f64,
    /// σ².
    sigma2: f64,
}

impl WrappedGaussian {
    pub fn new(sigma: f64) -> WrappedGaussian {
        WrappedGaussian {
            sigma,
            // Images beyond |x − 2πk| > 8.9σ contribute < e^{−39.6} relative.
            kmax: ((8.9 * sigma + PI) / (2.0 * PI)).ceil() as i32,
            norm: 1.0 / (sigma * (2.0 * PI).sqrt()),
            sigma2: sigma * sigma,
        }
    }

    /// D(φ; σ), per radian.
    pub fn eval(&self, phi: f64) -> f64 {
        let (x, sigma) = (wrap_angle(phi), self.sigma);
        if sigma < 1.5 {
            // The exponent −(x − 2πk)²/2σ² of image k.
            let arg = |k: i32| {
                let d = x - 2.0 * PI * k as f64;
                -0.5 * d * d / self.sigma2
            };
            let (a0, c) = (arg(0), arg(0).exp());
            // Where every other image is below e^{−45} of a normal k = 0 term c, the (at most
            // 6) of them sum to less than half an ulp of c, so the image sum rounds to c
            // exactly.
            if c >= f64::MIN_POSITIVE && (1..=self.kmax).all(|k| arg(k).max(arg(-k)) < a0 - 45.0) {
                return c * self.norm;
            }
            let mut s = 0.0;
            for k in -self.kmax..=self.kmax {
                s += if k == 0 { c } else { arg(k).exp() };
            }
            s * self.norm
        } else {
            let mut s = 1.0;
            let mut n = 1.0;
            loop {
                let t = (-0.5 * n * n * sigma * sigma).exp();
                if t < 1e-18 {
                    break;
                }
                s += 2.0 * t * (n * x).cos();
                n += 1.0;
            }
            s / (2.0 * PI)
        }
    }
}

/// ⌊x⌋ of a finite x with |x| < 2⁶³.
fn floor_i(x: f64) -> i64 {
    let t = x as i64;
    t - i64::from(x < t as f64)
}

/// Adds x_k to the k-th item of `out` (k = 1, 2, …), x_k = x_{k−1} r_{k−1}, r_k = r_{k−1} q
/// from x_0, r_0 (q ≤ 1, r_0 ≤ 1: a Gaussian's values walking away from its peak). Four
/// interleaved lanes, each advanced by x_{k+4} = x_k R_k, R_k = r_k r_{k+1} r_{k+2} r_{k+3},
/// R_{k+4} = R_k q¹⁶ (`q16`), so that the products do not wait on one another; stops where all
/// four lanes are 0 (they only decrease).
fn walk<'a>(mut out: impl Iterator<Item = &'a mut f64>, x0: f64, r0: f64, q: f64, q16: f64) {
    // r_0 … r_7 and x_1 … x_4.
    let mut r = [r0; 8];
    for k in 1..8 {
        r[k] = r[k - 1] * q;
    }
    let mut x = [x0; 4];
    let mut prev = x0;
    for l in 0..4 {
        prev *= r[l];
        x[l] = prev;
        match out.next() {
            Some(o) => *o += prev,
            None => return,
        }
    }
    // Lane l holds x_{l+1}; its factor R_{l+1} = r_{l+1} r_{l+2} r_{l+3} r_{l+4}.
    let mut f: [f64; 4] = core::array::from_fn(|l| r[l + 1] * r[l + 2] * r[l + 3] * r[l + 4]);
    loop {
        for l in 0..4 {
            x[l] *= f[l];
            f[l] *= q16;
            match out.next() {
                Some(o) => *o += x[l],
                None => return,
            }
        }
        if x == [0.0; 4] {
            return;
        }
    }
}

impl WrappedGaussian {
    /// [`WrappedGaussian::eval`] on the uniform grid `phis` (φ_j = φ_0 + jΔ), with what depends
    /// on σ and Δ alone computed once ([`GaussianGrid::eval`]).
    pub fn grid<'a>(&'a self, phis: &'a [f64]) -> GaussianGrid<'a> {
        let n = phis.len();
        let step = if n < 2 {
            0.0
        } else {
            (phis[n - 1] - phis[0]) / (n - 1) as f64
        };
        let q = (-step * step / self.sigma2).exp();
        GaussianGrid {
            kernel: self,
            phis,
            step,
            q,
            q16: q.powi(16),
            reach: ((2 * self.kmax + 1) as f64 * PI).min((PI * PI + 90.0 * self.sigma2).sqrt()),
        }
    }
}

/// A [`WrappedGaussian`] on the nodes of a uniform grid ([`WrappedGaussian::grid`]).
#[derive(Clone, Copy, Debug)]
pub struct GaussianGrid<'a> {
    kernel: &'a WrappedGaussian,
    phis: &'a [f64],
    /// Δ = (φ_{n−1} − φ_0)/(n − 1).
    step: f64,
    /// e^{−Δ²/σ²}, the ratio of consecutive r_j.
    q: f64,
    /// q¹⁶.
    q16: f64,
    /// The distance from an image within which it is summed: min((2k_max + 1)π, √(π² + 90σ²)).
    reach: f64,
}

impl GaussianGrid<'_> {
    /// D(φ_j − c; σ) at every node φ_j, into `out`. For σ < 1.5, the image sum of
    /// [`WrappedGaussian::eval`] (images c + 2πm within (2k_max + 1)π of φ_j, those of its wrapped
    /// x and |k| ≤ k_max) less the images farther than √(π² + 90σ²): the nearest image is within π,
    /// so each of those is below e^{−45} of it and the (at most 6) of them do not change the
    /// rounded sum. Each image's g_j = e^{−u_j²/2σ²}, u_j = φ_j − c − 2πm, by the recurrence
    ///   g_{j+1} = g_j r_j,  r_j = e^{−(2u_jΔ + Δ²)/2σ²},  r_{j+1} = r_j e^{−Δ²/σ²}
    /// (and its mirror toward smaller j), started by `exp` at the node nearest the image's peak so
    /// that every step moves away from it (g only decreases; an underflow to 0 is final), four
    /// nodes apart in four interleaved lanes ([`walk`]). Each step rounds twice; over n nodes the
    /// relative error is below n²ε (1 + u²/2σ²) (ε = 2⁻⁵³; `exp` itself is accurate to ε (1 +
    /// u²/2σ²) at an argument rounded to ε). For σ ≥ 1.5, and for grids of fewer than two nodes,
    /// [`WrappedGaussian::eval`] at each node.
    pub fn eval(&self, c: f64, out: &mut [f64]) {
        let (g, phis, step) = (self.kernel, self.phis, self.step);
        let n = phis.len();
        assert_eq!(out.len(), n);
        if g.sigma >= 1.5 || n < 2 {
            for (o, &phi) in out.iter_mut().zip(phis) {
                *o = g.eval(phi - c);
            }
            return;
        }
        out.fill(0.0);
        let (phi0, reach, q) = (phis[0], self.reach, self.q);
        let last = (n - 1) as i64;
        let m_lo = -floor_i((c + reach - phi0) / (2.0 * PI));
        let m_hi = floor_i((phis[n - 1] - c + reach) / (2.0 * PI));
        for m in m_lo..=m_hi {
            let centre = c + 2.0 * PI * m as f64;
            // Nodes within `reach` of the image.
            let ja = (-floor_i((reach + phi0 - centre) / step)).max(0);
            let jb = floor_i((centre + reach - phi0) / step).min(last);
            if ja > jb {
                continue;
            }
            // The node nearest the peak, within [ja, jb].
            let jp = floor_i((centre - phi0) / step + 0.5).clamp(ja, jb) as usize;
            let (ja, jb) = (ja as usize, jb as usize);
            let u = phis[jp] - centre;
            let gp = (-0.5 * u * u / g.sigma2).exp();
            out[jp] += gp;
            if jp < jb {
                // Toward larger j: r = e^{−(2uΔ + Δ²)/2σ²}.
                let r = (-(u + 0.5 * step) * step / g.sigma2).exp();
                walk(out[jp + 1..=jb].iter_mut(), gp, r, q, self.q16);
            }
            if ja < jp {
                // Toward smaller j: s = e^{−(−2uΔ + Δ²)/2σ²}.
                let s = ((u - 0.5 * step) * step / g.sigma2).exp();
                walk(out[ja..jp].iter_mut().rev(), gp, s, q, self.q16);
            }
        }
        for o in out.iter_mut() {
            *o *= g.norm;
        }
    }
}

/// The trimmed logistic of scale s on [−π, π] (Chiang et al. 2016, Eq. 11; pbrt-v4
/// `TrimmedLogistic`):
///   ℓ(x; s) = e^{−|x|/s} / (s (1 + e^{−|x|/s})²),  normalized by L(π) − L(−π) = tanh(π/(2s)).
/// `x` is wrapped to (−π, π] first. The form in e^{−|x|/s} cannot overflow.
pub fn trimmed_logistic(x: f64, s: f64) -> f64 {
    let x = wrap_angle(x).abs();
    let y = (-x / s).exp();
    let l = y / (s * (1.0 + y) * (1.0 + y));
    l / (PI / (2.0 * s)).tanh()
}

/// Logistic CDF L(x; s) = 1/(1 + e^{−x/s}), written so that it never overflows.
fn logistic_cdf(x: f64, s: f64) -> f64 {
    if x >= 0.0 {
        1.0 / (1.0 + (-x / s).exp())
    } else {
        let e = (x / s).exp();
        e / (1.0 + e)
    }
}

/// Invert the trimmed-logistic CDF: x = −s ln(1/(ξ (L(π) − L(−π)) + L(−π)) − 1) (pbrt-v4
/// `SampleTrimmedLogistic`), clamped to [−π, π] against rounding at ξ ∈ {0, 1}.
pub fn sample_trimmed_logistic(xi: f64, s: f64) -> f64 {
    let lo = logistic_cdf(-PI, s);
    let hi = logistic_cdf(PI, s);
    let q = xi.clamp(0.0, 1.0) * (hi - lo) + lo;
    // ln(1/q − 1) = ln((1−q)/q); q ∈ [lo, hi] ⊂ (0, 1) unless s is tiny.
    let x = -s * ((1.0 - q) / q).ln();
    if x.is_nan() {
        0.0
    } else {
        x.clamp(-PI, PI)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The nearest-image shortcut returns exactly the full image sum Σ_k e^{−(x−2πk)²/2σ²}
    /// (k = −kmax..=kmax, in that order) times 1/(σ√(2π)).
    #[test]
    fn nearest_image_is_the_image_sum_bit_for_bit() {
        for &sigma in &[1e-3, 0.05, 0.2126, 0.35, 0.7, 1.2, 1.499] {
            let kmax = ((8.9 * sigma + PI) / (2.0 * PI)).ceil() as i32;
            for i in 0..=4000 {
                let x = -PI + 2.0 * PI * i as f64 / 4000.0;
                let mut s = 0.0;
                for k in -kmax..=kmax {
                    let d = x - 2.0 * PI * k as f64;
                    s += (-0.5 * d * d / (sigma * sigma)).exp();
                }
                let want = s * (1.0 / (sigma * (2.0 * PI).sqrt()));
                let got = wrapped_gaussian(x, sigma);
                assert_eq!(got.to_bits(), want.to_bits(), "σ={sigma} x={x}");
            }
        }
    }

    /// The grid evaluation [`GaussianGrid::eval`] agrees with [`WrappedGaussian::eval`] node by
    /// node within n²ε (1 + ln(D(0)/D)) relative (n nodes, ε = 2⁻⁵³), plus the spread 8ε (|c| +
    /// 2π)|x|/σ² that rounding the offset x = φ − c by either route implies (where D exceeds 1e-280
    /// of its peak D(0)), on grids of 65 and 257 nodes over [0, π] and 33 over [−π, π], for centres
    /// over several periods and σ on both branches.
    #[test]
    fn grid_matches_pointwise() {
        for &(lo, hi, n) in &[(0.0, PI, 65), (0.0, PI, 257), (-PI, PI, 33)] {
            let phis: Vec<f64> = (0..n)
                .map(|j| lo + (hi - lo) * j as f64 / (n - 1) as f64)
                .collect();
            let mut out = vec![0.0; n];
            for &sigma in &[0.004, 0.05, 0.2126, 0.7, 1.499, 2.0] {
                let g = WrappedGaussian::new(sigma);
                let peak = g.eval(0.0);
                for i in 0..=400 {
                    let c = -9.0 + 18.0 * i as f64 / 400.0;
                    g.grid(&phis).eval(c, &mut out);
                    for (j, &phi) in phis.iter().enumerate() {
                        let want = g.eval(phi - c);
                        let err = (out[j] - want).abs();
                        let x = fiberlut::wrap_angle(phi - c).abs();
                        let spread =
                            8.0 * f64::EPSILON * (c.abs() + 2.0 * PI) * x / (sigma * sigma);
                        let grid = (n * n) as f64 * f64::EPSILON / 2.0;
                        let tol = want * (grid * (1.0 + (peak / want).ln()) + spread);
                        assert!(
                            err <= tol || want < 1e-280 * peak && err < 1e-280 * peak,
                            "σ={sigma} c={c} φ={phi}: {} vs {want}",
                            out[j]
                        );
                    }
                }
            }
        }
    }

    fn integrate(f: impl Fn(f64) -> f64) -> f64 {
        let n = 200_000;
        let h = 2.0 * PI / n as f64;
        (0..n).map(|i| f(-PI + (i as f64 + 0.5) * h)).sum::<f64>() * h
    }

    #[test]
    fn normalized() {
        for &s in &[0.01, 0.1, 0.5, 1.0, 1.49, 1.51, 3.0, 10.0] {
            let n = integrate(|x| wrapped_gaussian(x + 0.3, s));
            assert!((n - 1.0).abs() < 1e-9, "gauss σ={s}: {n}");
        }
        // Chiang's s over the βn range (docs/theory.md §5.5), s(1) = 4.28.
        for &s in &[0.0240887, 0.11716, 0.27009, 0.484193, 1.08704, 4.28069] {
            let n = integrate(|x| trimmed_logistic(x, s));
            assert!((n - 1.0).abs() < 1e-8, "logistic s={s}: {n}");
        }
    }

    #[test]
    fn gaussian_branches_agree() {
        for k in 0..50 {
            let x = -PI + k as f64 * 0.13;
            let a = wrapped_gaussian(x, 1.5 - 1e-12);
            let b = wrapped_gaussian(x, 1.5);
            assert!((a - b).abs() < 1e-12);
        }
    }

    #[test]
    fn logistic_sampling_inverts_cdf() {
        let s = 0.3;
        // CDF by quadrature of the pdf from −π to x must equal ξ.
        for k in 1..20 {
            let xi = k as f64 / 20.0;
            let x = sample_trimmed_logistic(xi, s);
            let n = 20_000;
            let h = (x + PI) / n as f64;
            let cdf: f64 = (0..n)
                .map(|i| trimmed_logistic(-PI + (i as f64 + 0.5) * h, s))
                .sum::<f64>()
                * h;
            assert!((cdf - xi).abs() < 1e-7, "{xi}: {cdf}");
        }
        assert!(sample_trimmed_logistic(0.0, 1e-4).is_finite());
        assert!(sample_trimmed_logistic(1.0, 1e-4).is_finite());
        assert!(trimmed_logistic(1.0, 1e-4).is_finite());
    }
}
