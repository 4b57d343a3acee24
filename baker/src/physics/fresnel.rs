//! Exact unpolarized Fresnel reflectance of a smooth dielectric interface.

/// Fresnel reflectance for light arriving with cosine `cos_i` (to the interface normal, on the
/// incident side) at an interface of relative index `eta` = n_transmitted / n_incident.
///
/// F = ½ (r_s² + r_p²), with r_s = (c − η c_t)/(c + η c_t) and r_p = (η c − c_t)/(η c + c_t)
/// (Born & Wolf §1.5.2; docs/theory.md §3.2). Returns 1 under total internal reflection
/// (sin² θt = (1 − c²)/η² ≥ 1). `cos_i` is clamped to [0, 1]: the reflectance of a grazing
/// ray is its limit, 1.
pub fn fresnel_dielectric(cos_i: f64, eta: f64) -> f64 {
    let c = cos_i.clamp(0.0, 1.0);
    let sin2_t = (1.0 - c * c) / (eta * eta);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let ct = (1.0 - sin2_t).sqrt();
    let rs = (c - eta * ct) / (c + eta * ct);
    let rp = (eta * c - ct) / (eta * c + ct);
    0.5 * (rs * rs + rp * rp)
}

/// Cosine of the refracted ray for incidence cosine `cos_i` and relative index `eta`, or
/// `None` under total internal reflection (Snell's law, η sin θt = sin θi).
pub fn refracted_cos(cos_i: f64, eta: f64) -> Option<f64> {
    let c = cos_i.clamp(0.0, 1.0);
    let sin2_t = (1.0 - c * c) / (eta * eta);
    (sin2_t < 1.0).then(|| (1.0 - sin2_t).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_values() {
        // docs/theory.md §5.4.
        assert!((fresnel_dielectric(1.0, 1.55) - 0.0465205690).abs() < 1e-10);
        assert!((fresnel_dielectric(0.5, 1.55) - 0.0973437404).abs() < 1e-10);
        assert_eq!(fresnel_dielectric(0.0, 1.55), 1.0);
        // TIR from inside: critical cos = sqrt(1 − 1/η²).
        let crit = (1.0 - 1.0 / (1.55f64 * 1.55)).sqrt();
        assert_eq!(fresnel_dielectric(crit * 0.99, 1.0 / 1.55), 1.0);
        assert!(fresnel_dielectric(crit * 1.01, 1.0 / 1.55) < 1.0);
    }

    #[test]
    fn reciprocal_across_interface() {
        // F is the same seen from either side of the interface for the same pair of rays.
        for k in 1..100 {
            let ci = k as f64 / 100.0;
            let ct = refracted_cos(ci, 1.55).unwrap();
            let a = fresnel_dielectric(ci, 1.55);
            let b = fresnel_dielectric(ct, 1.0 / 1.55);
            assert!((a - b).abs() < 1e-12, "{ci}: {a} vs {b}");
        }
    }
}
