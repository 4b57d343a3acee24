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
