//! The runtime's query and result types: where to evaluate ([`Query`], [`Lod`]) and what a
//! call returns ([`Eval`], which is also the shape of an albedo, [`Sample`], [`LobeShape`],
//! [`WorldSample`]). Units: radians, and 1/sr for values of S.

use crate::conventions::{LobeMask, Rgb};

/// Level of detail: which lobes to keep and how much to widen them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lod {
    /// Lobes evaluated and sampled as stored. The albedo of every other stored lobe is folded
    /// into an isotropic residual A/(4π), so ∫ S dωo is unchanged.
    pub lobes: LobeMask,
    /// Extra longitudinal width, radians: every lobe's variance becomes v + blur² (lobe form;
    /// albedo is unchanged because M_c is normalized for every v). Ignored by dense tables,
    /// which store values rather than widths.
    pub blur: f32,
}

impl Lod {
    /// Every lobe, no blur.
    pub const FULL: Lod = Lod {
        lobes: LobeMask::ALL,
        blur: 0.0,
    };

    /// blur², with the blur clamped to [0, 1000] rad (NaN counts as 0): the widest
    /// meaningful lobe is far narrower, and the clamp keeps v + blur² finite.
    #[inline]
    pub(crate) fn blur2(&self) -> f32 {
        let b = crate::real::Real::clamp_to(self.blur, 0.0, 1e3);
        b * b
    }
}

impl Default for Lod {
    fn default() -> Self {
        Lod::FULL
    }
}

/// Where in a material's parameter space, and at which LOD, to evaluate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Query<'p> {
    /// Values of the extra parameter axes, in axis order. Missing or non-finite values mean
    /// the axis' lower end; values outside an axis are clamped to it; extra values are ignored.
    pub params: &'p [f32],
    pub lod: Lod,
}

impl Query<'static> {
    /// No parameters, full LOD.
    pub const FULL: Query<'static> = Query {
        params: &[],
        lod: Lod::FULL,
    };
}

impl Default for Query<'static> {
    fn default() -> Self {
        Query::FULL
    }
}

/// A per-lobe quantity and its total: S at one configuration (1/sr, from
/// [`crate::Material::eval`]) or the directional albedo ∫ S dωo at one θi (from
/// [`crate::Material::albedo`], where `total` is the same for every LOD).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Eval {
    /// Indexed by [`crate::Lobe::index`]; zero for lobes not stored or not in the LOD mask.
    pub lobes: [Rgb; 4],
    /// The isotropic residual that carries the lobes the LOD drops (for an albedo: their
    /// albedo).
    pub isotropic: Rgb,
    /// Sum of `lobes` and `isotropic`.
    pub total: Rgb,
}

/// Directional albedo ∫ S dωo at one θi: the same shape as [`Eval`].
pub type Albedo = Eval;

/// One importance sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Outgoing longitudinal angle, radians.
    pub theta_o: f32,
    /// Relative azimuth in (−π, π], radians.
    pub phi: f32,
    /// The lobe that produced the sample; `None` for the isotropic LOD residual.
    pub lobe: Option<crate::Lobe>,
    /// Density per steradian (the value [`crate::Material::pdf`] returns there).
    pub pdf: f32,
    /// S at the sample (all kept lobes plus the residual), 1/sr.
    pub value: Rgb,
    /// value / pdf; its channel mean equals the mean of the albedo's `total`.
    pub weight: Rgb,
}

/// One lobe's interpolated parameters at (θi, φ): S = n · M_c(θo | theta_cone, v).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LobeShape {
    /// N (RGB), per radian of φ.
    pub n: Rgb,
    /// Cone angle, radians.
    pub theta_cone: f32,
    /// Variance of M_c, radians².
    pub v: f32,
}

/// A sample with its world-space direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorldSample {
    /// Unit outgoing direction.
    pub wo: [f32; 3],
    pub sample: Sample,
}
