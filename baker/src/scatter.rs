//! One scattering interface over the analytic models and the baked tables, in the fiber
//! frame (after pbrt's `BxDF` and Mitsuba's `BSDF`): [`Scatter`] evaluates S and its
//! directional albedo, and hands out a [`Sampler`] where the source has one.
//!
//! Every value is the energy-form S of docs/conventions.md, 1/sr, linear RGB per lobe, at
//! [`Angles`] in radians ([`fiberlut::conventions`]); the directional albedo is
//! ρ_p(θi) = ∫_{−π/2}^{π/2} ∫_{−π}^{π} S_p(θi, θo, φ) cos θo dφ dθo (dimensionless). A sample
//! draws ωo with density pdf(ωo) per steradian; its weight is S/pdf, whose channel mean is the
//! mean of ρ(θi) for the exact table samplers.
//!
//! [`Model`] is an analytic [`FiberModel`] (f64, no sampler), [`Table`] a runtime [`Material`]
//! at one [`Query`] (f32, widened exactly); [`Precision`] lets a consumer recombine a
//! source's numbers (a channel mean, a printed value) as the source itself would.

use fiberlut::conventions::angles_from_world;
use fiberlut::{Angles, Material, Query, Rgb};

use crate::model::{FiberModel, LobeParams, LobeValue, Scattering};

/// The arithmetic of a source's numbers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Precision {
    /// The analytic models: f64 throughout.
    F64,
    /// The runtime tables: f32 values, widened exactly to f64.
    F32,
}

impl Precision {
    /// `x` rounded to the source's precision.
    pub fn round(self, x: f64) -> f64 {
        match self {
            Precision::F64 => x,
            Precision::F32 => x as f32 as f64,
        }
    }
    /// The channel mean (r + g + b)/3, computed in the source's precision.
    pub fn mean(self, c: Rgb<f64>) -> f64 {
        match self {
            Precision::F64 => c.mean(),
            Precision::F32 => Rgb(c.0.map(|x| x as f32)).mean() as f64,
        }
    }
    /// `{:?}` of the three channels, as numbers of the source's precision.
    pub fn show(self, c: Rgb<f64>) -> String {
        match self {
            Precision::F64 => format!("{:?}", c.0),
            Precision::F32 => format!("{:?}", c.0.map(|x| x as f32)),
        }
    }
    /// `{}` of one number of the source's precision.
    pub fn show_num(self, x: f64) -> String {
        match self {
            Precision::F64 => format!("{x}"),
            Precision::F32 => format!("{}", x as f32),
        }
    }
}

/// S at one configuration, per lobe (indexed by [`fiberlut::Lobe::index`]).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Eval {
    /// S_p with the lobe's cone angle and variance where the source reports them.
    pub lobes: [LobeValue; 4],
    /// The isotropic residual that carries lobes a table's LOD drops; `None` for sources
    /// without one (the analytic models).
    pub isotropic: Option<Rgb<f64>>,
    /// Σ_p S_p (plus the residual), as the source sums it.
    pub total: Rgb<f64>,
}

impl From<Scattering> for Eval {
    fn from(s: Scattering) -> Eval {
        Eval {
            lobes: s.lobes,
            isotropic: None,
            total: s.total(),
        }
    }
}

/// Directional albedo ρ_p(θi) per lobe (indexed by [`fiberlut::Lobe::index`]), dimensionless.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Albedo {
    pub lobes: [Rgb<f64>; 4],
    /// The albedo of the lobes a table's LOD drops; `None` where the source has none.
    pub isotropic: Option<Rgb<f64>>,
    /// Σ_p ρ_p (plus the residual), as the source sums it.
    pub total: Rgb<f64>,
}

/// One importance sample of ωo at a fixed θi.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Outgoing longitudinal angle, radians.
    pub theta_o: f64,
    /// Relative azimuth in (−π, π], radians.
    pub phi: f64,
    /// Density per steradian.
    pub pdf: f64,
    /// S at the sample, 1/sr.
    pub value: Rgb<f64>,
    /// value / pdf.
    pub weight: Rgb<f64>,
}

/// Importance sampling of a [`Scatter`]: pdf and sample of ωo given θi.
pub trait Sampler: Sync {
    /// The density per steradian that [`Sampler::sample`] draws `a.theta_o`, `a.phi` with.
    fn pdf(&self, a: &Angles<f64>) -> f64;
    /// A direction drawn from `u` ∈ [0, 1]³; `None` where nothing scatters at θi.
    fn sample(&self, theta_i: f64, u: [f32; 3]) -> Option<Sample>;
}

/// A fiber scattering function in the fiber frame.
pub trait Scatter: Sync {
    /// The arithmetic of the returned numbers.
    fn precision(&self) -> Precision;
    /// S per lobe at `a` (radians).
    fn eval(&self, a: &Angles<f64>) -> Eval;
    /// ρ_p(θi) per lobe.
    fn albedo(&self, theta_i: f64) -> Albedo;
    /// The lobe-form parameters S_p = N_p · M_c(θo | cone, v) at (θi, φ), where the source is
    /// built that way and reports them (the deon14 model).
    fn lobe_params(&self, _theta_i: f64, _phi: f64) -> Option<[LobeParams; 4]> {
        None
    }
    /// The source's importance sampler; `None` for the analytic models (they are sampled
    /// through their baked tables).
    fn sampler(&self) -> Option<&dyn Sampler> {
        None
    }
    /// Total S(ω_view → ω_light) from world-space unit vectors, what a renderer calls: `u` the
    /// fiber tangent (root → tip), `w_view` (toward the camera or the previous path vertex) and
    /// `w_light` pointing away from the fiber. The view direction takes the ωi slot: for a
    /// reciprocal BCSDF S_M, S(ω_view → ω_light) = S_M cos θ_light, exactly the integrand of
    /// L(ω_view) = ∫ S_M L(ω) cos θ dω, as in chiang16 (ωi = camera) and pbrt-v4's f·|cos|; the
    /// fixed direction of a shading point in the θi slot lets deon14 pay its θi setup once
    /// per shading point. Zero for a degenerate configuration (a zero or non-finite vector).
    fn eval_world(&self, u: [f32; 3], w_view: [f32; 3], w_light: [f32; 3]) -> Rgb<f64> {
        let f64s = |v: [f32; 3]| v.map(f64::from);
        let Some(a) = angles_from_world(f64s(u), f64s(w_view), f64s(w_light)) else {
            return Rgb::zero();
        };
        // angles_from_world's atan2 may return −π exactly; Angles::new wraps it into (−π, π].
        match Angles::new(a.theta_i, a.theta_o, a.phi) {
            Ok(a) => self.eval(&a).total,
            Err(_) => Rgb::zero(),
        }
    }
}

/// An analytic model as a [`Scatter`].
#[derive(Clone, Copy)]
pub struct Model<'m>(pub &'m dyn FiberModel);

impl Scatter for Model<'_> {
    fn precision(&self) -> Precision {
        Precision::F64
    }
    fn eval(&self, a: &Angles<f64>) -> Eval {
        self.0.eval(a).into()
    }
    fn albedo(&self, theta_i: f64) -> Albedo {
        let lobes = self.0.albedo(theta_i);
        Albedo {
            lobes,
            isotropic: None,
            total: lobes.iter().fold(Rgb::zero(), |s, x| s + *x),
        }
    }
    fn lobe_params(&self, theta_i: f64, phi: f64) -> Option<[LobeParams; 4]> {
        self.0.lobe_params(theta_i, phi)
    }
}

/// One material of a runtime table at one query (parameter values and LOD), evaluated and
/// sampled by the runtime in f32.
#[derive(Clone, Copy)]
pub struct Table<'a> {
    pub material: &'a Material<'a>,
    pub query: Query<'a>,
}

impl<'a> Table<'a> {
    /// `material` at full LOD and no parameter values.
    pub fn full(material: &'a Material<'a>) -> Table<'a> {
        Table {
            material,
            query: Query::FULL,
        }
    }
}

fn widen(c: Rgb) -> Rgb<f64> {
    Rgb(c.0.map(f64::from))
}

impl Scatter for Table<'_> {
    fn precision(&self) -> Precision {
        Precision::F32
    }
    fn eval(&self, a: &Angles<f64>) -> Eval {
        let (ti, to, phi) = (a.theta_i as f32, a.theta_o as f32, a.phi as f32);
        let e = self.material.eval(&self.query, ti, to, phi);
        let value = |v| LobeValue {
            value: widen(v),
            ..LobeValue::default()
        };
        let (isotropic, total) = (Some(widen(e.isotropic)), widen(e.total));
        Eval {
            lobes: e.lobes.map(value),
            isotropic,
            total,
        }
    }
    fn albedo(&self, theta_i: f64) -> Albedo {
        let e = self.material.albedo(&self.query, theta_i as f32);
        let (isotropic, total) = (Some(widen(e.isotropic)), widen(e.total));
        Albedo {
            lobes: e.lobes.map(widen),
            isotropic,
            total,
        }
    }
    fn sampler(&self) -> Option<&dyn Sampler> {
        Some(self)
    }
    fn eval_world(&self, u: [f32; 3], w_view: [f32; 3], w_light: [f32; 3]) -> Rgb<f64> {
        self.material
            .eval_world(&self.query, u, w_view, w_light)
            .map_or(Rgb::zero(), |e| widen(e.total))
    }
}

impl Sampler for Table<'_> {
    fn pdf(&self, a: &Angles<f64>) -> f64 {
        let (ti, to, phi) = (a.theta_i as f32, a.theta_o as f32, a.phi as f32);
        self.material.pdf(&self.query, ti, to, phi) as f64
    }
    fn sample(&self, theta_i: f64, u: [f32; 3]) -> Option<Sample> {
        let s = self.material.sample(&self.query, theta_i as f32, u)?;
        Some(Sample {
            theta_o: s.theta_o as f64,
            phi: s.phi as f64,
            pdf: s.pdf as f64,
            value: widen(s.value),
            weight: widen(s.weight),
        })
    }
}

/// Mean-of-RGB S per lobe, the isotropic residual of dropped lobes counted as `res`, each
/// mean in the source's precision: the per-lobe values the report bins.
pub fn lobe_means<S: Scatter>(s: S) -> impl Fn(&Angles<f64>) -> [f64; 4] + Sync {
    move |a| {
        let p = s.precision();
        let e = s.eval(a);
        let mut v: [f64; 4] = core::array::from_fn(|l| p.mean(e.lobes[l].value));
        if let Some(iso) = e.isotropic {
            v[3] += p.mean(iso);
        }
        v
    }
}
