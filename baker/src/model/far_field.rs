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

use core::cell::RefCell;
use core::f64::consts::PI;
use std::collections::HashMap;
use std::rc::Rc;

use fiberlut::longitudinal::V_MIN;
use fiberlut::{wrap_angle, Angles, Rgb};

use crate::model::baseline::{integrate_sphere, validate, LobeShape, ModelError, OffsetRule};
use crate::model::chiang16::{longitudinal_variances, tilted_cone};
use crate::model::{
    pointwise_row, FiberModel, LobeAlbedo, LobeValue, PointwiseThetaI, Scattering, ThetaIRow,
};
use crate::physics::attenuation::attenuations;
use crate::physics::geometry::Entry;
use crate::FiberParams;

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

/// What a near-field model here is built from besides its own options: the parameters,
/// the longitudinal variances of Chiang et al. 2016, Eq. 7 ([`longitudinal_variances`]), the
/// width of the azimuthal detector N_p and the offset (or the far field's h-rule).
#[derive(Clone, Debug)]
pub struct NearFieldBase {
    pub params: FiberParams,
    /// [v_R, v_TT, v_TRT, v_res], radians².
    pub v: [f64; 4],
    /// Width of N_p in φ, radians (a logistic scale or a Gaussian standard deviation).
    pub width: f64,
    /// The near-field offset h ∈ [−1, 1]; `None` for the far field.
    pub h: Option<f64>,
    /// The nodes of ½∫₋₁¹ · dh: [`OffsetRule::for_width`] of `width` in the far field, the
    /// single node h = 0 (unused) in the near field.
    pub rule: OffsetRule,
}

impl NearFieldBase {
    /// The far field of validated `params`: detector width `width(β_n)`, radians, and the
    /// h-rule [`OffsetRule::for_width`] with at least `min_panels` γ panels.
    pub fn far_field(
        params: FiberParams,
        width: fn(f64) -> f64,
        min_panels: usize,
    ) -> Result<NearFieldBase, ModelError> {
        validate(&params, None)?;
        let width = width(params.beta_n);
        Ok(NearFieldBase {
            params,
            v: longitudinal_variances(params.beta_m),
            width,
            h: None,
            rule: OffsetRule::for_width(width, min_panels),
        })
    }

    /// The near field at offset `h` ∈ [−1, 1] (validated).
    pub fn near_field(
        params: FiberParams,
        width: fn(f64) -> f64,
        h: f64,
    ) -> Result<NearFieldBase, ModelError> {
        validate(&params, Some(h))?;
        let mut b = NearFieldBase::far_field(params, width, 1)?;
        b.h = Some(h);
        b.rule = OffsetRule::new(1, 1);
        Ok(b)
    }
}

/// A model resolved by the offset h, in the factored form of the module docs. Every such
/// model is a [`FiberModel`]: its near field at [`NearFieldBase::h`], else the far field.
pub trait NearField: Send + Sync {
    /// The name used on the command line and in manifests.
    const NAME: &'static str;
    /// Parameters, variances, detector width and offset.
    fn base(&self) -> &NearFieldBase;
    /// The h-independent longitudinal factor of every lobe at (θi, θo).
    fn longitudinal(&self, theta_i: f64, theta_o: f64) -> Longitudinal;
    /// The φ-independent factors of a_p at offset h and (θi, θo): the attenuations A_p(h) and
    /// the exit azimuths Φ_p(h) of the smooth fiber the model enters.
    fn offset_terms(&self, h: f64, theta_i: f64, theta_o: f64) -> SmoothTerms;
    /// The azimuthal factor a_p at φ from the factors `t` of [`NearField::offset_terms`], RGB,
    /// per radian of φ.
    fn azimuthal_at(&self, t: &SmoothTerms, phi: f64) -> [Rgb<f64>; 4];
    /// acc_j,p += a_p(φ_j) · w for every lobe p and every φ_j of the uniform grid `phis`
    /// (φ_j = φ_0 + jΔ), from the factors `t` of [`NearField::offset_terms`];
    /// `scratch` is working space of any length. By default [`NearField::azimuthal_at`] at
    /// each φ_j, with the operations of the pointwise h-sum ([`average_azimuthal`]); a model
    /// that evaluates the grid faster states how closely it agrees.
    fn add_azimuthal_grid(
        &self,
        t: &SmoothTerms,
        phis: &[f64],
        w: f64,
        acc: &mut [[Rgb<f64>; 4]],
        scratch: &mut Vec<f64>,
    ) {
        let _ = scratch;
        for (a, &phi) in acc.iter_mut().zip(phis) {
            for (s, x) in a.iter_mut().zip(self.azimuthal_at(t, phi)) {
                *s += x * w;
            }
        }
    }
    /// The azimuthal factor a_p(h; θi, θo, φ) of every lobe, RGB, per radian of φ.
    fn azimuthal(&self, h: f64, theta_i: f64, theta_o: f64, phi: f64) -> [Rgb<f64>; 4] {
        self.azimuthal_at(&self.offset_terms(h, theta_i, theta_o), phi)
    }
    /// Whether [`NearField::azimuthal`] reads θo. When it does not, one h-integral serves
    /// every θo of a (θi, φ) row ([`FarFieldRow`]).
    const AZIMUTHAL_READS_THETA_O: bool;
    /// Per-lobe albedo ∫ S(·; h) dωo of the near field at offset `h`.
    fn albedo_at(&self, theta_i: f64, h: f64) -> LobeAlbedo;
    /// The near field at offset `h` (whatever the model's own offset): S_p = M_p · a_p(h).
    fn eval_at(&self, a: &Angles<f64>, h: f64) -> Scattering {
        let lon = self.longitudinal(a.theta_i, a.theta_o);
        pack(lon, self.azimuthal(h, a.theta_i, a.theta_o, a.phi))
    }
}

impl<M: NearField> FiberModel for M {
    fn name(&self) -> &'static str {
        M::NAME
    }

    fn params(&self) -> &FiberParams {
        &self.base().params
    }

    /// The near field at the model's offset, else the far field S̄_p = M_p · ā_p.
    fn eval(&self, a: &Angles<f64>) -> Scattering {
        match self.base().h {
            Some(h) => self.eval_at(a, h),
            None => FarFieldRow::new(self, a.theta_i, a.phi).eval(a.theta_o),
        }
    }

    /// The far field shares one h-average along the row where the azimuthal factor does
    /// not read θo.
    fn theta_o_row<'a>(&'a self, theta_i: f64, phi: f64) -> Box<dyn Fn(f64) -> Scattering + 'a> {
        match self.base().h {
            Some(_) => pointwise_row(self, theta_i, phi),
            None => {
                let row = FarFieldRow::new(self, theta_i, phi);
                Box::new(move |theta_o| row.eval(theta_o))
            }
        }
    }

    /// The far field computes [`NearField::offset_terms`] once per (θo, h node) of the θi row
    /// and the h-averages at every φ of `phis` from them ([`FarFieldThetaI`]).
    fn theta_i_row<'a>(&'a self, theta_i: f64, phis: &'a [f64]) -> Box<dyn ThetaIRow + 'a> {
        match self.base().h {
            Some(_) => Box::new(PointwiseThetaI::new(self, theta_i, phis)),
            None => Box::new(FarFieldThetaI::new(self, theta_i, phis)),
        }
    }

    /// Near field: [`NearField::albedo_at`]. Far field: [`far_field_albedo`].
    fn albedo(&self, theta_i: f64) -> LobeAlbedo {
        match self.base().h {
            Some(h) => self.albedo_at(theta_i, h),
            None => far_field_albedo(self, theta_i),
        }
    }
}

/// The φ-independent factors of the azimuthal factor a_p of the smooth fiber entered at one
/// offset h with longitudinal angle θ ([`SmoothTerms::azimuthal`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmoothTerms {
    /// A_p(h) of [`attenuations`], RGB, [R, TT, TRT, res].
    pub a: [Rgb<f64>; 4],
    /// Φ_p(h) of R, TT, TRT ([`Entry::phi`]), radians, not wrapped.
    pub phi: [f64; 3],
}

impl SmoothTerms {
    /// The factors of the smooth fiber entered at offset `h` with longitudinal angle `theta`
    /// ([`Entry::new`]), with the η and σa of `params`.
    pub fn new(params: &FiberParams, h: f64, theta: f64) -> SmoothTerms {
        let e = Entry::new(h, params.eta, theta);
        SmoothTerms {
            a: attenuations(&e, params.eta, params.sigma_a),
            phi: [0, 1, 2].map(|p| e.phi(p)),
        }
    }

    /// a_p = A_p D(φ − Φ_p) for p < 3 with the detector `detector(Δφ)` per radian, and
    /// A_3/(2π) for the residual; RGB, per radian of φ.
    pub fn azimuthal(&self, phi: f64, detector: impl Fn(f64) -> f64) -> [Rgb<f64>; 4] {
        core::array::from_fn(|p| {
            if p < 3 {
                self.a[p] * detector(phi - self.phi[p])
            } else {
                self.a[3] * (1.0 / (2.0 * PI))
            }
        })
    }
}

/// The φ-lobes of R, TT and TRT for [`graded_albedo_at`]: centred on Φ_p(h) of `e`, of
/// width `scale` radians, reaching `reach` widths.
pub fn phi_lobes(e: &Entry, scale: f64, reach: f64) -> Vec<LobeShape> {
    (0..3)
        .map(|p| LobeShape {
            center: wrap_angle(e.phi(p)),
            scale,
            reach,
        })
        .collect()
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

/// ā_p = ½∫₋₁¹ a_p dh by the nodes of `rule` (weights summing to 1).
pub fn average_azimuthal<M: NearField>(
    model: &M,
    rule: &OffsetRule,
    theta_i: f64,
    theta_o: f64,
    phi: f64,
) -> [Rgb<f64>; 4] {
    h_sum(rule, |k| {
        model.azimuthal(rule.nodes[k].0, theta_i, theta_o, phi)
    })
}

/// Σ_k w_k a(k) over the nodes (h_k, w_k) of `rule`, in node order.
fn h_sum(rule: &OffsetRule, a: impl Fn(usize) -> [Rgb<f64>; 4]) -> [Rgb<f64>; 4] {
    let mut n = [Rgb::zero(); 4];
    for (k, &(_, w)) in rule.nodes.iter().enumerate() {
        for (acc, x) in n.iter_mut().zip(a(k)) {
            *acc += x * w;
        }
    }
    n
}

/// The per-h albedo of a near field whose longitudinal lobes are d'Eon's M_c on the tilted
/// cones of [`tilted_cone`] with the variances of [`NearFieldBase::v`], by the graded
/// iterated quadrature of [`integrate_sphere`] applied to [`NearField::eval_at`]: θo panels
/// graded around every lobe's cone θc,p at √v_p, φ panels around the azimuthal lobes that
/// `phi_lobes(θo)` names.
pub fn graded_albedo_at<M: NearField>(
    model: &M,
    theta_i: f64,
    h: f64,
    phi_lobes: impl FnMut(f64) -> Vec<LobeShape>,
) -> LobeAlbedo {
    let b = model.base();
    let theta_lobes: Vec<LobeShape> = (0..4)
        .map(|p| LobeShape {
            center: tilted_cone(theta_i, p, b.params.alpha),
            scale: b.v[p].max(V_MIN).sqrt(),
            reach: 10.0,
        })
        .collect();
    integrate_sphere(&theta_lobes, phi_lobes, |theta_o, phi| {
        let a = Angles {
            theta_i,
            theta_o,
            phi,
        };
        model.eval_at(&a, h)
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

/// The far field S̄_p = M_p · ā_p along θo at one (θi, φ). For a model whose azimuthal
/// factor does not read θo the h-average is computed once here and every θo costs one
/// longitudinal evaluation.
pub struct FarFieldRow<'a, M: NearField> {
    model: &'a M,
    rule: &'a OffsetRule,
    theta_i: f64,
    phi: f64,
    /// ā_p, when it does not depend on θo.
    shared: Option<[Rgb<f64>; 4]>,
}

impl<'a, M: NearField> FarFieldRow<'a, M> {
    /// The row of `model`'s far field, by its rule [`NearFieldBase::rule`].
    pub fn new(model: &'a M, theta_i: f64, phi: f64) -> Self {
        let rule = &model.base().rule;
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

/// ā_p of every lobe at every φ of a grid, RGB, per radian of φ.
type GridAverages = Rc<[[Rgb<f64>; 4]]>;

/// The far field's θo rows of one θi at the φ of a uniform grid: at each θo (once for the
/// whole row where a_p does not read θo), [`NearField::offset_terms`] at every h node of the
/// rule and ā_p(φ_j) = Σ_k w_k a_p(h_k; φ_j) at every φ_j by [`NearField::add_azimuthal_grid`]
/// (h nodes in rule order); a row's S̄_p = M_p · ā_p(φ_j). With the default
/// [`NearField::add_azimuthal_grid`] the values are [`FarFieldRow::eval`]'s bit for bit;
/// otherwise they agree as closely as the model's grid evaluation does.
pub struct FarFieldThetaI<'a, M: NearField> {
    model: &'a M,
    theta_i: f64,
    phis: &'a [f64],
    /// ā_p at every φ of `phis`, keyed by the bits of θo (0.0 where a_p does not read θo).
    averages: RefCell<HashMap<u64, GridAverages>>,
    /// Working space of [`NearField::add_azimuthal_grid`].
    scratch: RefCell<Vec<f64>>,
}

impl<'a, M: NearField> FarFieldThetaI<'a, M> {
    /// The θi row of `model`'s far field at the φ of `phis`, by its rule
    /// [`NearFieldBase::rule`].
    pub fn new(model: &'a M, theta_i: f64, phis: &'a [f64]) -> Self {
        FarFieldThetaI {
            model,
            theta_i,
            phis,
            averages: RefCell::new(HashMap::new()),
            scratch: RefCell::new(Vec::new()),
        }
    }

    /// ā_p(φ_j) = Σ_k w_k a_p(h_k; θo, φ_j) at every φ_j, computed on first use.
    fn averages_at(&self, theta_o: f64) -> GridAverages {
        let theta_o = if M::AZIMUTHAL_READS_THETA_O {
            theta_o
        } else {
            0.0
        };
        if let Some(v) = self.averages.borrow().get(&theta_o.to_bits()) {
            return v.clone();
        }
        let mut acc = vec![[Rgb::zero(); 4]; self.phis.len()];
        let mut scratch = self.scratch.borrow_mut();
        for &(h, w) in &self.model.base().rule.nodes {
            let t = self.model.offset_terms(h, self.theta_i, theta_o);
            self.model
                .add_azimuthal_grid(&t, self.phis, w, &mut acc, &mut scratch);
        }
        let v: GridAverages = acc.into();
        self.averages
            .borrow_mut()
            .insert(theta_o.to_bits(), v.clone());
        v
    }
}

impl<M: NearField> ThetaIRow for FarFieldThetaI<'_, M> {
    fn theta_o_row(&self, j: usize) -> Box<dyn Fn(f64) -> Scattering + '_> {
        let lon = move |theta_o| self.model.longitudinal(self.theta_i, theta_o);
        if M::AZIMUTHAL_READS_THETA_O {
            Box::new(move |theta_o| pack(lon(theta_o), self.averages_at(theta_o)[j]))
        } else {
            let n = self.averages_at(0.0)[j];
            Box::new(move |theta_o| pack(lon(theta_o), n))
        }
    }
}

/// Test support shared by the near-field models' tests.
#[cfg(test)]
pub(crate) mod tests {
    use core::f64::consts::PI;

    use fiberlut::rng::SplitMix64;
    use fiberlut::{Angles, Rgb};

    use super::NearField;
    use crate::model::baseline::OffsetRule;
    use crate::model::chiang16::Chiang16;
    use crate::model::deon11::Deon11;
    use crate::model::tests::assert_albedo_close;
    pub(crate) use crate::model::tests::params;
    use crate::model::{integrate_albedo, AlbedoQuadrature, FiberModel};
    use crate::FiberParams;

    /// The roughness grid of the white-furnace tests.
    pub(crate) const BETAS: [f64; 5] = [0.1, 0.3, 0.5, 0.7, 0.9];
    /// The incidence angles θi of the white-furnace tests, degrees.
    pub(crate) const FURNACE_THETA_DEG: [f64; 4] = [0.0, 30.0, 60.0, 85.0];

    /// (β_m, β_n, θi in degrees) for β_m over [`BETAS`] and the given β_n and θi.
    pub(crate) fn furnace_cases(beta_n: &[f64], theta_deg: &[f64]) -> Vec<(f64, f64, f64)> {
        let mut cases = Vec::new();
        for &bm in &BETAS {
            for &bn in beta_n {
                for &t in theta_deg {
                    cases.push((bm, bn, t));
                }
            }
        }
        cases
    }

    /// The albedo route against [`integrate_albedo`] at θi = 0.5 (48 sin θo panels,
    /// `panels_phi` φ panels, 8 points each) with β_m, β_n = 0.7, σa = (0, 0.3, 1) and
    /// α = 3°: every lobe and channel within `rel` relative of max(quadrature, 1e-3).
    pub(crate) fn assert_albedo_matches_quadrature<M: FiberModel>(
        new: impl Fn(FiberParams) -> M,
        beta_m: f64,
        panels_phi: usize,
        rel: f64,
    ) {
        let mut p = params(beta_m, 0.7);
        p.sigma_a = Rgb::new(0.0, 0.3, 1.0);
        p.alpha = 3f64.to_radians();
        let m = new(p);
        let q = AlbedoQuadrature {
            panels_sin_theta: 48,
            panels_phi,
            order: 8,
        };
        let slow = integrate_albedo(&m, 0.5, &q);
        assert_albedo_close(&m.albedo(0.5), &slow, |b| rel * b.max(1e-3), "");
    }

    /// The far field's h-rule is converged and is the h-average of [`NearField::eval_at`]:
    /// for each (β_n, tolerance) of `cases`, at β_m = 0.2, σa = (0.1, 0.5, 2), α = 2°, and
    /// 100 random directions drawn from `seed`, the total S agrees within the tolerance
    /// (relative where S > 1e-3, absolute below) with the rule of 4× the panels (`rule_of`
    /// gives a model's rule to refine), and within 1e-12 relative with the explicit average.
    pub(crate) fn assert_h_rule_converged<M: NearField + Clone>(
        seed: u64,
        cases: &[(f64, f64)],
        new: impl Fn(FiberParams) -> M,
        rule_of: impl Fn(&mut M) -> &mut OffsetRule,
    ) {
        let mut rng = SplitMix64::new(seed);
        for &(bn, tol) in cases {
            let mut p = params(0.2, bn);
            p.sigma_a = Rgb::new(0.1, 0.5, 2.0);
            p.alpha = 2f64.to_radians();
            let m = new(p);
            let mut fine = m.clone();
            let nodes = m.base().rule.nodes.len();
            *rule_of(&mut fine) = OffsetRule::new(4 * nodes / 8, 8);
            for _ in 0..100 {
                let a = Angles::new(
                    (rng.next_f64() - 0.5) * 3.0,
                    (rng.next_f64() - 0.5) * 3.0,
                    (rng.next_f64() - 0.5) * 6.2,
                )
                .unwrap();
                let (x, y) = (m.eval(&a).total(), fine.eval(&a).total());
                let avg = m
                    .base()
                    .rule
                    .nodes
                    .iter()
                    .fold(Rgb::zero(), |s, &(h, w)| s + m.eval_at(&a, h).total() * w);
                for c in 0..3 {
                    let (u, v, z) = (x.0[c], y.0[c], avg.0[c]);
                    assert!(
                        (u - v).abs() <= tol * v.abs().max(1e-3),
                        "β_n={bn}: {u} vs {v}"
                    );
                    assert!((u - z).abs() <= 1e-12 * z.abs() + 1e-15);
                }
            }
        }
    }

    /// The θi rows on a uniform φ grid, which share the offset terms across φ, equal the
    /// pointwise far field: chiang16's bit for bit, deon11's (Gaussian by recurrence along φ)
    /// within 1e-12 relative of each lobe's largest channel (tilt, absorption, every lobe).
    #[test]
    fn theta_i_row_matches_eval() {
        let mut p = params(0.3, 0.4);
        p.sigma_a = Rgb::new(0.1, 0.5, 2.0);
        p.alpha = 2f64.to_radians();
        let models: [(Box<dyn FiberModel>, f64); 2] = [
            (Box::new(Chiang16::new(p).unwrap()), 0.0),
            (Box::new(Deon11::new(p).unwrap()), 1e-12),
        ];
        let phis: Vec<f64> = (0..65).map(|j| PI * j as f64 / 64.0).collect();
        for (m, rel) in &models {
            for &ti in &[-1.2, 0.0, 0.7] {
                let rows = m.theta_i_row(ti, &phis);
                for &j in &[0, 1, 23, 50, 64] {
                    let row = rows.theta_o_row(j);
                    for &to in &[-1.5, -0.2, 0.0, 0.9, 0.7, -0.2] {
                        let a = Angles::new(ti, to, phis[j]).unwrap();
                        let (got, want) = (row(to), m.eval(&a));
                        if *rel == 0.0 {
                            assert_eq!(got, want, "{} θi={ti} j={j} θo={to}", m.name());
                        }
                        for (g, w) in got.lobes.iter().zip(&want.lobes) {
                            assert_eq!((g.cone, g.variance), (w.cone, w.variance));
                            let scale = w.value.0.iter().fold(0.0f64, |x, y| x.max(y.abs()));
                            for c in 0..3 {
                                let e = (g.value.0[c] - w.value.0[c]).abs();
                                assert!(
                                    e <= rel * scale,
                                    "{} θi={ti} j={j} θo={to}: {g:?} vs {w:?}",
                                    m.name()
                                );
                            }
                        }
                    }
                }
            }
        }
    }

    /// The albedo routes agree with the trait's generic quadrature of the far-field eval.
    #[test]
    fn albedo_matches_generic_quadrature() {
        assert_albedo_matches_quadrature(|p| Chiang16::new(p).unwrap(), 0.7, 24, 1e-6);
        assert_albedo_matches_quadrature(|p| Deon11::new(p).unwrap(), 0.6, 16, 1e-5);
    }

    /// The far fields are the h-averages of their near fields, and their h-rules are
    /// converged to the accuracy their constructors document (against 4× the panels).
    #[test]
    fn h_rule_converged() {
        let chiang16 = [(0.1, 5e-9), (0.3, 5e-7), (0.8, 2e-5), (0.9, 3e-5)];
        let new = |p| Chiang16::new(p).unwrap();
        assert_h_rule_converged(7, &chiang16, new, |m| &mut m.base.rule);
        let deon11 = [(0.1, 2e-8), (0.3, 2e-8), (0.8, 2e-8)];
        let new = |p| Deon11::new(p).unwrap();
        assert_h_rule_converged(11, &deon11, new, |m| &mut m.base.rule);
    }
}
