//! Smooth-cylinder geometry: the Bravais index, the refracted offset angle, the exit azimuth
//! Φ_p(h) and the internal chord (docs/theory.md §1.1, §1.5). The fiber radius is 1.

/// In-plane (Bravais) index η′(θ) = √(η² − sin²θ) / cos θ (Bravais 1845; docs/theory.md §1.1).
/// Infinite at cos θ = 0; prefer [`sin_gamma_t`], which never divides by cos θ.
pub fn bravais_index(eta: f64, theta: f64) -> f64 {
    let s = theta.sin();
    (eta * eta - s * s).sqrt() / theta.cos()
}

/// sin γt = h / η′ in the stable form h cos θ / √(η² − sin²θ) (Cycles; docs/theory.md §1.1),
/// finite for every θ including ±π/2 (where it is 0).
pub fn sin_gamma_t(h: f64, eta: f64, theta: f64) -> f64 {
    let s = theta.sin();
    h * theta.cos().max(0.0) / (eta * eta - s * s).sqrt()
}

/// The geometry of one smooth entry at offset h, for a ray of longitudinal angle θ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Entry {
    /// Offset in [−1, 1].
    pub h: f64,
    /// γi = arcsin h.
    pub gamma_i: f64,
    /// γt = arcsin(h/η′).
    pub gamma_t: f64,
    /// cos θt with sin θt = sin θ / η (longitudinal refraction).
    pub cos_theta_t: f64,
    /// 3-D incidence cosine on the smooth surface, cos θ cos γi (docs/theory.md §1.1).
    pub cos_incidence: f64,
}

impl Entry {
    /// Geometry of the entry at offset `h` (clamped to [−1, 1]: beyond it the ray misses).
    pub fn new(h: f64, eta: f64, theta: f64) -> Entry {
        let h = h.clamp(-1.0, 1.0);
        let gamma_i = h.asin();
        let gamma_t = sin_gamma_t(h, eta, theta).clamp(-1.0, 1.0).asin();
        let sin_t = theta.sin() / eta;
        let cos_theta_t = (1.0 - sin_t * sin_t).max(0.0).sqrt();
        Entry {
            h,
            gamma_i,
            gamma_t,
            cos_theta_t,
            cos_incidence: theta.cos().max(0.0) * gamma_i.cos(),
        }
    }

    /// Length of one internal chord, ℓ = 2 cos γt / cos θt (Zinke & Weber 2007, Eq. 20; the
    /// 2(1 + cos 2γt) printed by Marschner 2003 is wrong, docs/theory.md §1.1).
    /// cos θt ≥ √(1 − 1/η²) > 0 for η > 1, so this never divides by zero.
    pub fn chord(&self) -> f64 {
        2.0 * self.gamma_t.cos() / self.cos_theta_t
    }

    /// Exit azimuth of the smooth p-th order path, Φ_p(h) = 2p γt − 2γi + pπ (not wrapped)
    /// (Marschner 2003; pbrt-v4 `Phi`).
    pub fn phi(&self, p: u32) -> f64 {
        exit_azimuth(p, self.gamma_i, self.gamma_t)
    }
}

/// Φ_p = 2p γt − 2γi + pπ (not wrapped).
pub fn exit_azimuth(p: u32, gamma_i: f64, gamma_t: f64) -> f64 {
    let p = p as f64;
    2.0 * p * gamma_t - 2.0 * gamma_i + p * core::f64::consts::PI
}

/// dΦ_p/dh = 2p/√(η′² − h²) − 2/√(1 − h²) (docs/theory.md §1.5), in the form
/// 2p cos θ/√(η² − sin²θ − h² cos²θ) − 2/√(1 − h²) that stays finite at cos θ = 0.
/// Infinite at |h| = 1 (the silhouette), as the true derivative is.
pub fn dphi_dh(p: u32, h: f64, eta: f64, theta: f64) -> f64 {
    let (s, c) = (theta.sin(), theta.cos().max(0.0));
    let inner = (eta * eta - s * s - h * h * c * c).max(0.0).sqrt();
    let t = if p == 0 {
        0.0
    } else {
        2.0 * p as f64 * c / inner
    };
    t - 2.0 / (1.0 - h * h).max(0.0).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stable_sin_gamma_t_matches_bravais() {
        for &t in &[0.0, 0.3, 1.0, 1.5] {
            for &h in &[-0.9, 0.0, 0.4, 1.0] {
                let a = sin_gamma_t(h, 1.55, t);
                let b = h / bravais_index(1.55, t);
                assert!((a - b).abs() < 1e-12);
            }
        }
        assert_eq!(
            sin_gamma_t(1.0, 1.55, core::f64::consts::FRAC_PI_2),
            0.0f64.max(sin_gamma_t(1.0, 1.55, core::f64::consts::FRAC_PI_2))
        );
        assert!(sin_gamma_t(1.0, 1.0 + 1e-9, core::f64::consts::FRAC_PI_2).is_finite());
    }

    #[test]
    fn derivative_matches_finite_difference() {
        for p in 0..3 {
            for &h in &[-0.8, -0.1, 0.3, 0.7] {
                let e = 1e-6;
                let f = |h| Entry::new(h, 1.55, 0.4).phi(p);
                let fd = (f(h + e) - f(h - e)) / (2.0 * e);
                assert!((fd - dphi_dh(p, h, 1.55, 0.4)).abs() < 1e-6);
            }
        }
    }
}
