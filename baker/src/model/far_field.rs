//! The far field of a near-field model: the average of its h-resolved scattering over the
//! offset h ∈ [−1, 1] (docs/theory.md §1.2).
//!
//! A near-field model here factors as
//!
//!   S(θi, θo, φ; h) = Σ_p M_p(θo; θi) · a_p(h; θi, θo, φ),
//!
//! with the longitudinal lobe M_p independent of h and the azimuthal factor
//! a_p = A_p(h) N_p(φ − Φ_p(h)) (attenuation times azimuthal detector, per radian of φ).
//! The far field is then S̄ = Σ_p M_p · ½∫₋₁¹ a_p dh: the h-integral acts on a_p alone. Each
//! model implements [`NearField`] (its own physics); the averaging, the albedo by
//! h-integration of per-h albedos, and the reuse of one h-integral along a θo row live here,
//! once.

use fiberlut::{Angles, Rgb};

use fiberlut::longitudinal::V_MIN;

use crate::model::baseline::{integrate_sphere, LobeShape, OffsetRule};
use crate::model::chiang16::tilted_cone;
use crate::model::{LobeAlbedo, LobeValue, Scattering};

/// Gauss–Legendre nodes in γ (one panel) of the h-average of per-h albedos in
/// [`far_field_albedo`]. The per-h albedo Σ_p A_p(h)·∫∫M_p N_p is smooth in γ = arcsin h, but
/// A_p of the high orders rises steeply near the silhouette (f → 1); measured on chiang16's
/// residual at θ = 0, σa = 0.5 (its worst lobe): 16 nodes err by 2.5e-4, 32 nodes by 1e-9
/// relative (composite rules with the same count do worse: the single panel clusters its
/// nodes at the silhouette).
pub const ALBEDO_OFFSET_NODES: usize = 32;

/// (θc, v, M_p(θo)) of each lobe: the cone and variance the lobe reports, and the value of
/// its longitudinal factor.
pub type Longitudinal = [(f64, f64, f64); 4];

/// A model resolved by the offset h, in the factored form of the module docs.
pub trait NearField: Send + Sync {
    /// The h-independent longitudinal factor of every lobe at (θi, θo).
    fn longitudinal(&self, theta_i: f64, theta_o: f64) -> Longitudinal;
    /// The azimuthal factor a_p(h; θi, θo, φ) of every lobe, RGB, per radian of φ.
    fn azimuthal(&self, h: f64, theta_i: f64, theta_o: f64, phi: f64) -> [Rgb<f64>; 4];
    /// Whether [`NearField::azimuthal`] reads θo. When it does not, one h-integral serves
    /// every θo of a (θi, φ) row ([`FarFieldRow`]).
    const AZIMUTHAL_READS_THETA_O: bool;
    /// Per-lobe albedo ∫ S(·; h) dωo of the near field at offset `h`.
    fn albedo_at(&self, theta_i: f64, h: f64) -> LobeAlbedo;
}

/// S per lobe from the longitudinal factors and the (near- or far-field) azimuthal factors:
/// S_p = M_p · a_p.
pub fn pack(lon: Longitudinal, n: [Rgb<f64>; 4]) -> Scattering {
    let mut out = Scattering::default();
    for (p, l) in out.lobes.iter_mut().enumerate() {
        let (c, v, m) = lon[p];
        *l = LobeValue {
            value: n[p] * m,
            cone: Some(c),
            variance: Some(v),
        };
    }
    out
}

/// The near field at offset `h`: S_p = M_p · a_p(h).
pub fn near_field_eval<M: NearField>(model: &M, a: &Angles<f64>, h: f64) -> Scattering {
    let lon = model.longitudinal(a.theta_i, a.theta_o);
    pack(lon, model.azimuthal(h, a.theta_i, a.theta_o, a.phi))
}

/// ā_p = ½∫₋₁¹ a_p dh by the nodes of `rule` (weights summing to 1).
pub fn average_azimuthal<M: NearField>(
    model: &M,
    rule: &OffsetRule,
    theta_i: f64,
    theta_o: f64,
    phi: f64,
) -> [Rgb<f64>; 4] {
    let mut n = [Rgb::zero(); 4];
    for &(h, w) in &rule.nodes {
        for (acc, x) in n.iter_mut().zip(model.azimuthal(h, theta_i, theta_o, phi)) {
            *acc += x * w;
        }
    }
    n
}

/// The far field S̄_p = M_p · ā_p.
pub fn far_field_eval<M: NearField>(model: &M, rule: &OffsetRule, a: &Angles<f64>) -> Scattering {
    let lon = model.longitudinal(a.theta_i, a.theta_o);
    pack(
        lon,
        average_azimuthal(model, rule, a.theta_i, a.theta_o, a.phi),
    )
}

/// The per-h albedo of a near field whose longitudinal lobes are d'Eon's M_c on the tilted
/// cones of [`tilted_cone`] with variances `v`, by the graded iterated quadrature of
/// [`integrate_sphere`] applied to [`near_field_eval`]: θo panels graded around every lobe's
/// cone θc,p at √v_p, φ panels around the azimuthal lobes that `phi_lobes(θo)` names.
pub fn graded_albedo_at<M: NearField>(
    model: &M,
    theta_i: f64,
    h: f64,
    (alpha, v): (f64, [f64; 4]),
    phi_lobes: impl FnMut(f64) -> Vec<LobeShape>,
) -> LobeAlbedo {
    let theta_lobes: Vec<LobeShape> = (0..4)
        .map(|p| LobeShape {
            center: tilted_cone(theta_i, p, alpha),
            scale: v[p].max(V_MIN).sqrt(),
            reach: 10.0,
        })
        .collect();
    integrate_sphere(&theta_lobes, phi_lobes, |theta_o, phi| {
        near_field_eval(
            model,
            &Angles {
                theta_i,
                theta_o,
                phi,
            },
            h,
        )
    })
}

/// The far-field albedo ½∫₋₁¹ albedo_at(θi, h) dh with [`ALBEDO_OFFSET_NODES`]
/// Gauss–Legendre nodes in γ. By linearity this is the albedo of the far field with the
/// h-integral moved outermost; the per-h albedo is smooth in h, so it needs far fewer h nodes
/// than the pointwise far field, whose integrand in h is as narrow as the azimuthal detector.
/// Only h > 0 is integrated, doubled: the near field's mirror symmetry S(h, φ) = S(−h, −φ)
/// makes the per-h albedo even in h (the rule is symmetric, with an even count).
pub fn far_field_albedo<M: NearField>(model: &M, theta_i: f64) -> LobeAlbedo {
    let mut out = [Rgb::zero(); 4];
    for &(h, w) in &OffsetRule::new(1, ALBEDO_OFFSET_NODES).nodes {
        if h > 0.0 {
            for (o, x) in out.iter_mut().zip(model.albedo_at(theta_i, h)) {
                *o += x * (2.0 * w);
            }
        }
    }
    out
}

/// The far field along θo at one (θi, φ). For a model whose azimuthal factor does not read
/// θo the h-average is computed once here and every θo costs one longitudinal evaluation;
/// the values equal [`far_field_eval`]'s bit for bit.
pub struct FarFieldRow<'a, M: NearField> {
    model: &'a M,
    rule: &'a OffsetRule,
    theta_i: f64,
    phi: f64,
    /// ā_p, when it does not depend on θo.
    shared: Option<[Rgb<f64>; 4]>,
}

impl<'a, M: NearField> FarFieldRow<'a, M> {
    pub fn new(model: &'a M, rule: &'a OffsetRule, theta_i: f64, phi: f64) -> Self {
        let shared = (!M::AZIMUTHAL_READS_THETA_O)
            .then(|| average_azimuthal(model, rule, theta_i, 0.0, phi));
        FarFieldRow {
            model,
            rule,
            theta_i,
            phi,
            shared,
        }
    }

    /// S̄ at (θi, θo, φ).
    pub fn eval(&self, theta_o: f64) -> Scattering {
        let n = self.shared.unwrap_or_else(|| {
            average_azimuthal(self.model, self.rule, self.theta_i, theta_o, self.phi)
        });
        pack(self.model.longitudinal(self.theta_i, theta_o), n)
    }
}
