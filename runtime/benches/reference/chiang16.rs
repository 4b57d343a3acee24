//! The speed reference of the runtime benchmarks: the Chiang et al. 2016 near-field hair model
//! ("A Practical and Controllable Hair and Fur Model for Production Path Tracing") in `f32`,
//! written the way a production renderer evaluates it: every call recomputes the attenuations
//! A_p (Fresnel and absorption), the three tilted longitudinal lobes M_p with the modified
//! Bessel function I₀, the trimmed logistic N_p and the residual lobe. It is not a fiberlut
//! model (the baker's `chiang16` is the accurate f64 one); it exists to measure the cost of
//! the analytic BSDF a table lookup replaces.
//!
//! Conventions: θc is the camera-side longitudinal angle, θl the light-side one, φ the
//! relative azimuth φl − φc, h ∈ (−1, 1) the offset across the fiber, fixed per instance as
//! a renderer fixes it per shading point. The value returned is the BSDF f (1/sr) of the
//! paper, i.e. S / |cos θl|.
//!
//! Paper equations used (numbers as in the paper):
//! * longitudinal variance v from β_m: v = (0.726 β_m + 0.812 β_m² + 3.7 β_m²⁰)², with v/4
//!   for TT and 4v for TRT and the residual;
//! * logistic scale s = √(π/8)(0.265 β_n + 1.194 β_n² + 5.372 β_n²²);
//! * M_p(θc, θl) = csch(1/v)/(2v) · exp(sin θc sin θl / v) · I₀(cos θc cos θl / v) (d'Eon et
//!   al. 2011), with the cuticle tilt applied to θc: 2α for R, −α for TT, −4α for TRT; for
//!   v ≤ 0.1 in log form, ln I₀(x) − (sin θc sin θl)/v − 1/v + ln(1/(2v)) + ln 2 … with the
//!   series I₀(x) = Σ (x²/4)^i/(i!)² (10 terms) or its large-x asymptote;
//! * A₀ = F, A₁ = (1 − F)² T, A₂ = A₁ T F, residual A₃ = A₂ T F / (1 − T F), with F the
//!   dielectric Fresnel at cos θc cos γc, T = exp(−σa · 2 cos γt / cos θt), η' =
//!   √(η² − sin²θc)/cos θc, sin γt = h/η';
//! * N_p(φ) = trimmed logistic of φ − Φ_p on [−π, π], Φ_p = 2pγt − 2γc + pπ;
//! * residual lobe M₃ A₃ / (2π).
//!
//! Sampling (the paper's importance sampling): pick p by the mean-channel A_p, draw the
//! longitudinal lobe with cos ψ = 1 + v ln(u + (1 − u) e^{−2/v}) around the tilted mirror
//! direction and a uniform angle about it, draw φ − Φ_p from the trimmed logistic by its
//! inverse CDF (uniform for the residual), then evaluate f and the mixture pdf at the sample.

// Per-channel loops index several arrays at once.
#![allow(clippy::needless_range_loop)]

use std::f32::consts::PI;

#[derive(Clone, Copy, Debug)]
pub struct Chiang16Ref {
    h: f32,
    gamma_c: f32,
    eta: f32,
    sigma_a: [f32; 3],
    v: [f32; 4],
    s: f32,
    /// sin and cos of 2^k α for k = 0, 1, 2.
    sin2k_a: [f32; 3],
    cos2k_a: [f32; 3],
}

#[derive(Clone, Copy, Debug)]
pub struct RefSample {
    pub theta_l: f32,
    pub phi: f32,
    pub f: [f32; 3],
    pub pdf: f32,
}

fn i0(x: f32) -> f32 {
    let x2_4 = x * x * 0.25;
    let mut sum = 1.0f32;
    let mut term = 1.0f32;
    for i in 1..10 {
        let fi = i as f32;
        term *= x2_4 / (fi * fi);
        sum += term;
    }
    sum
}

fn ln_i0(x: f32) -> f32 {
    if x > 12.0 {
        x + 0.5 * (-(2.0 * PI).ln() + (1.0 / x).ln() + 1.0 / (8.0 * x))
    } else {
        i0(x).ln()
    }
}

/// M_p from the camera-side (tilted) angle and the light-side angle, variance v.
fn m_p(cos_c: f32, sin_c: f32, cos_l: f32, sin_l: f32, v: f32) -> f32 {
    let a = cos_c * cos_l / v;
    let b = sin_c * sin_l / v;
    if v <= 0.1 {
        (ln_i0(a) - b - 1.0 / v + std::f32::consts::LN_2 + (1.0 / (2.0 * v)).ln()).exp()
    } else {
        ((-b).exp() * i0(a)) / ((1.0 / v).sinh() * 2.0 * v)
    }
}

fn logistic(x: f32, s: f32) -> f32 {
    let e = (-x.abs() / s).exp();
    e / (s * (1.0 + e) * (1.0 + e))
}

fn logistic_cdf(x: f32, s: f32) -> f32 {
    1.0 / (1.0 + (-x / s).exp())
}

fn trimmed_logistic(x: f32, s: f32) -> f32 {
    logistic(x, s) / (logistic_cdf(PI, s) - logistic_cdf(-PI, s))
}

fn sample_trimmed_logistic(u: f32, s: f32) -> f32 {
    let k = logistic_cdf(PI, s) - logistic_cdf(-PI, s);
    let x = -s * (1.0 / (u * k + logistic_cdf(-PI, s)) - 1.0).ln();
    x.clamp(-PI, PI)
}

/// Dielectric Fresnel reflectance for unpolarized light at incidence cosine `cos_i`.
fn fresnel(cos_i: f32, eta: f32) -> f32 {
    let cos_i = cos_i.clamp(0.0, 1.0);
    let sin_t = (1.0 - cos_i * cos_i).max(0.0).sqrt() / eta;
    if sin_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin_t * sin_t).max(0.0).sqrt();
    let rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    let rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    0.5 * (rs * rs + rp * rp)
}

fn wrap(mut x: f32) -> f32 {
    while x > PI {
        x -= 2.0 * PI;
    }
    while x < -PI {
        x += 2.0 * PI;
    }
    x
}

/// Per-call geometry: attenuations per lobe (RGB) and γt.
struct Geometry {
    sin_c: f32,
    cos_c: f32,
    gamma_t: f32,
    ap: [[f32; 3]; 4],
}

impl Chiang16Ref {
    pub fn new(h: f32, eta: f32, sigma_a: [f32; 3], beta_m: f32, beta_n: f32, alpha: f32) -> Self {
        let v0 = (0.726 * beta_m + 0.812 * beta_m * beta_m + 3.7 * beta_m.powi(20)).powi(2);
        let s = (PI / 8.0).sqrt()
            * (0.265 * beta_n + 1.194 * beta_n * beta_n + 5.372 * beta_n.powi(22));
        let mut sin2k_a = [0.0; 3];
        let mut cos2k_a = [0.0; 3];
        for k in 0..3 {
            let (s, c) = (alpha * (1 << k) as f32).sin_cos();
            sin2k_a[k] = s;
            cos2k_a[k] = c;
        }
        Chiang16Ref {
            h,
            gamma_c: h.asin(),
            eta,
            sigma_a,
            v: [v0, 0.25 * v0, 4.0 * v0, 4.0 * v0],
            s,
            sin2k_a,
            cos2k_a,
        }
    }

    fn geometry(&self, theta_c: f32) -> Geometry {
        let (sin_c, cos_c) = theta_c.sin_cos();
        let sin_t = sin_c / self.eta;
        let cos_t = (1.0 - sin_t * sin_t).max(0.0).sqrt();
        let etap = (self.eta * self.eta - sin_c * sin_c).max(0.0).sqrt() / cos_c;
        let sin_gt = self.h / etap;
        let cos_gt = (1.0 - sin_gt * sin_gt).max(0.0).sqrt();
        let gamma_t = sin_gt.clamp(-1.0, 1.0).asin();
        let path = 2.0 * cos_gt / cos_t;
        let t = self.sigma_a.map(|s| (-s * path).exp());
        let cos_gc = (1.0 - self.h * self.h).max(0.0).sqrt();
        let f = fresnel(cos_c * cos_gc, self.eta);
        let a0 = [f; 3];
        let a1 = t.map(|t| (1.0 - f) * (1.0 - f) * t);
        let a2 = [0, 1, 2].map(|c| a1[c] * t[c] * f);
        let a3 = [0, 1, 2].map(|c| a2[c] * t[c] * f / (1.0 - t[c] * f));
        Geometry {
            sin_c,
            cos_c,
            gamma_t,
            ap: [a0, a1, a2, a3],
        }
    }

    /// (sin, cos) of the camera angle tilted for lobe p (0 R, 1 TT, 2 TRT, 3 residual).
    fn tilted(&self, g: &Geometry, p: usize) -> (f32, f32) {
        let (sc, cc) = (g.sin_c, g.cos_c);
        let (s, c) = match p {
            0 => (
                sc * self.cos2k_a[1] - cc * self.sin2k_a[1],
                cc * self.cos2k_a[1] + sc * self.sin2k_a[1],
            ),
            1 => (
                sc * self.cos2k_a[0] + cc * self.sin2k_a[0],
                cc * self.cos2k_a[0] - sc * self.sin2k_a[0],
            ),
            2 => (
                sc * self.cos2k_a[2] + cc * self.sin2k_a[2],
                cc * self.cos2k_a[2] - sc * self.sin2k_a[2],
            ),
            _ => (sc, cc),
        };
        (s, c.abs())
    }

    fn phi_p(&self, p: usize, gamma_t: f32) -> f32 {
        let p = p as f32;
        2.0 * p * gamma_t - 2.0 * self.gamma_c + p * PI
    }

    /// f(θc → θl, φ) per channel and the sampling pdf there.
    fn f_pdf(&self, g: &Geometry, theta_l: f32, phi: f32) -> ([f32; 3], f32) {
        let (sin_l, cos_l) = theta_l.sin_cos();
        let mut f = [0.0f32; 3];
        let wsum: f32 = g.ap.iter().map(|a| a[0] + a[1] + a[2]).sum();
        let mut pdf = 0.0f32;
        for p in 0..3 {
            let (s, c) = self.tilted(g, p);
            let m = m_p(c, s, cos_l, sin_l, self.v[p]);
            let n = trimmed_logistic(wrap(phi - self.phi_p(p, g.gamma_t)), self.s);
            for ch in 0..3 {
                f[ch] += m * g.ap[p][ch] * n;
            }
            pdf += m * (g.ap[p][0] + g.ap[p][1] + g.ap[p][2]) / wsum * n;
        }
        let m = m_p(g.cos_c, g.sin_c, cos_l, sin_l, self.v[3]);
        for ch in 0..3 {
            f[ch] += m * g.ap[3][ch] / (2.0 * PI);
        }
        pdf += m * (g.ap[3][0] + g.ap[3][1] + g.ap[3][2]) / wsum / (2.0 * PI);
        let inv = if cos_l.abs() > 0.0 {
            1.0 / cos_l.abs()
        } else {
            0.0
        };
        (f.map(|x| x * inv), pdf)
    }

    /// The BSDF f (1/sr) for camera angle θc, light angle θl, relative azimuth φ.
    pub fn eval(&self, theta_c: f32, theta_l: f32, phi: f32) -> [f32; 3] {
        let g = self.geometry(theta_c);
        self.f_pdf(&g, theta_l, phi).0
    }

    /// Importance-sample the light direction; `u` are four uniform numbers in [0, 1).
    pub fn sample(&self, theta_c: f32, u: [f32; 4]) -> Option<RefSample> {
        let g = self.geometry(theta_c);
        let w: [f32; 4] = g.ap.map(|a| a[0] + a[1] + a[2]);
        let total = w[0] + w[1] + w[2] + w[3];
        if total.is_nan() || total <= 0.0 {
            return None;
        }
        let mut target = u[0] * total;
        let mut p = 3;
        for (i, wi) in w.iter().enumerate().take(3) {
            if target < *wi {
                p = i;
                break;
            }
            target -= wi;
        }
        // Longitudinal: cos ψ about the tilted mirror direction −θc'.
        let v = self.v[p];
        let u1 = u[1].max(1e-5);
        let cos_psi = 1.0 + v * (u1 + (1.0 - u1) * (-2.0 / v).exp()).ln();
        let sin_psi = (1.0 - cos_psi * cos_psi).max(0.0).sqrt();
        let cos_rot = (2.0 * PI * u[2]).cos();
        let (s, c) = self.tilted(&g, p);
        let sin_l = -cos_psi * s + sin_psi * cos_rot * c;
        let theta_l = sin_l.clamp(-1.0, 1.0).asin();
        let dphi = if p < 3 {
            self.phi_p(p, g.gamma_t) + sample_trimmed_logistic(u[3], self.s)
        } else {
            2.0 * PI * u[3]
        };
        let phi = wrap(dphi);
        let (f, pdf) = self.f_pdf(&g, theta_l, phi);
        Some(RefSample {
            theta_l,
            phi,
            f,
            pdf,
        })
    }
}
