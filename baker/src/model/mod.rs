//! The analytic fiber models behind one trait.
//!
//! Every model returns per-lobe RGB values of S in the energy form of docs/conventions.md
//! (1/sr; ∫ S cos θo dθo dφ is the albedo), plus each lobe's longitudinal cone angle and
//! variance where the model has them. Angles are radians and follow
//! [`fiberlut::conventions`]; no model redefines an angle.

pub mod baseline;
#[cfg(test)]
mod checks;
pub mod chiang16;
pub mod deon11;
pub mod deon14;
pub mod far_field;
pub mod marschner03;
pub mod registry;
pub mod roughness;

use crate::FiberParams;
use fiberlut::{Angles, InvalidInput, Lobe, Rgb};

use crate::physics::quadrature::GaussLegendre;

/// Why a model could not be built. The message names the parameter.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// A field of [`FiberParams`] failed [`FiberParams::validate`].
    #[error("invalid {}: {} ({})", .0.name, .0.value, .0.requirement)]
    Param(InvalidInput),
    /// The near-field offset h is not a finite number in [−1, 1].
    #[error("invalid h: {0} (must be finite and lie in [-1, 1])")]
    Offset(f64),
    /// `--h` was given for a model without a near field.
    #[error("model {model} has no near field; drop --h (every model is far field without it)")]
    NoNearField { model: &'static str },
}

impl ModelError {
    /// The name of the offending parameter (`eta`, `beta_m`, …, `h`).
    pub fn parameter(&self) -> &'static str {
        match self {
            ModelError::Param(e) => e.name,
            ModelError::Offset(_) | ModelError::NoNearField { .. } => "h",
        }
    }
}

impl From<InvalidInput> for ModelError {
    fn from(e: InvalidInput) -> Self {
        ModelError::Param(e)
    }
}

/// One lobe's contribution at one configuration.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct LobeValue {
    /// S_p, 1/sr, RGB.
    pub value: Rgb<f64>,
    /// Longitudinal cone angle θc of the lobe's M_c, radians, where the model has one.
    pub cone: Option<f64>,
    /// Variance v of the lobe's M_c, radians², where the model has one.
    pub variance: Option<f64>,
}

/// All lobes at one configuration, indexed by [`Lobe::index`].
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Scattering {
    pub lobes: [LobeValue; 4],
}

impl Scattering {
    /// S_p = N_p · M_c(θo | θcone_p, v_p) of each lobe in the lobe form (docs/theory.md
    /// §2.5), with θo clamped to [−π/2, π/2]; 1/sr, RGB.
    pub fn from_lobe_params(lp: &[LobeParams; 4], theta_o: f64) -> Scattering {
        let theta_o = theta_o.clamp(-core::f64::consts::FRAC_PI_2, core::f64::consts::FRAC_PI_2);
        Scattering {
            lobes: lp.map(|q| LobeValue {
                value: q.n * fiberlut::longitudinal::mc(theta_o, q.cone, q.v),
                cone: Some(q.cone),
                variance: Some(q.v),
            }),
        }
    }

    pub fn lobe(&self, l: Lobe) -> &LobeValue {
        &self.lobes[l.index()]
    }
    /// Σ_p S_p.
    pub fn total(&self) -> Rgb<f64> {
        self.lobes.iter().fold(Rgb::zero(), |a, l| a + l.value)
    }
}

/// One lobe in the non-separable lobe form at one (θi, φ): S_p(θo) = `n` · M_c(θo | `cone`, `v`)
/// (docs/theory.md §2.5). These are exactly the quantities a lobe-form table stores per node.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct LobeParams {
    /// Azimuthal density N_p(θi, φ), per radian of φ, RGB. ∫_{−π}^{π} N_p dφ is the lobe's
    /// albedo.
    pub n: Rgb<f64>,
    /// Cone angle θcone_p of the longitudinal lobe, radians, in [−π/2, π/2].
    pub cone: f64,
    /// Variance v_p of the longitudinal lobe M_c, radians².
    pub v: f64,
}

/// Per-lobe directional albedo ∫ S_p dωo, RGB, indexed by [`Lobe::index`].
pub type LobeAlbedo = [Rgb<f64>; 4];

/// A fiber scattering model evaluated in the fiber frame.
pub trait FiberModel: Send + Sync {
    /// The name used on the command line and in manifests (`deon14`, …).
    fn name(&self) -> &'static str;
    /// The resolved parameters the model was built with.
    fn params(&self) -> &FiberParams;
    /// S per lobe at `a` (validated angles, radians).
    fn eval(&self, a: &Angles<f64>) -> Scattering;
    /// Per-lobe directional albedo at θi by quadrature of [`FiberModel::eval`].
    /// Models override this where a cheaper exact route exists (it must agree with the
    /// quadrature; tests check that).
    fn albedo(&self, theta_i: f64) -> LobeAlbedo {
        integrate_albedo(self, theta_i, &AlbedoQuadrature::default())
    }
    /// The model's own lobe-form parameters at (θi, φ), for models built as N·M_c (deon14).
    /// `None` for models that are not; the baker then moment-matches them
    /// ([`crate::bake::compute::moments`]).
    fn lobe_params(&self, _theta_i: f64, _phi: f64) -> Option<[LobeParams; 4]> {
        None
    }
    /// S along θo at one (θi, φ), for the baker's moment integrals, which walk such rows.
    /// Models that can share work along a row override it; the values equal
    /// [`FiberModel::eval`]'s.
    fn theta_o_row<'a>(&'a self, theta_i: f64, phi: f64) -> Box<dyn Fn(f64) -> Scattering + 'a> {
        pointwise_row(self, theta_i, phi)
    }
    /// The θo rows of every φ of `phis` at one θi, for the baker's moment integrals over a θi
    /// row of nodes. Models that can share work across the φ of a row override it; its rows
    /// equal [`FiberModel::theta_o_row`]'s within rounding (the override says how closely).
    fn theta_i_row<'a>(&'a self, theta_i: f64, phis: &'a [f64]) -> Box<dyn ThetaIRow + 'a> {
        Box::new(PointwiseThetaI::new(self, theta_i, phis))
    }
}

/// The S(θo) rows of one θi, one per φ of a list ([`FiberModel::theta_i_row`]).
pub trait ThetaIRow {
    /// S along θo at this θi and the list's `j`-th φ.
    fn theta_o_row(&self, j: usize) -> Box<dyn Fn(f64) -> Scattering + '_>;
}

/// [`FiberModel::theta_i_row`] by the model's [`FiberModel::theta_o_row`] at each φ.
pub struct PointwiseThetaI<'a, M: ?Sized> {
    model: &'a M,
    theta_i: f64,
    phis: &'a [f64],
}

impl<'a, M: FiberModel + ?Sized> PointwiseThetaI<'a, M> {
    pub fn new(model: &'a M, theta_i: f64, phis: &'a [f64]) -> Self {
        PointwiseThetaI {
            model,
            theta_i,
            phis,
        }
    }
}

impl<M: FiberModel + ?Sized> ThetaIRow for PointwiseThetaI<'_, M> {
    fn theta_o_row(&self, j: usize) -> Box<dyn Fn(f64) -> Scattering + '_> {
        self.model.theta_o_row(self.theta_i, self.phis[j])
    }
}

/// [`FiberModel::theta_o_row`] by one [`FiberModel::eval`] per θo.
pub fn pointwise_row<'a, M: FiberModel + ?Sized>(
    model: &'a M,
    theta_i: f64,
    phi: f64,
) -> Box<dyn Fn(f64) -> Scattering + 'a> {
    Box::new(move |theta_o| {
        model.eval(&Angles {
            theta_i,
            theta_o,
            phi,
        })
    })
}

/// Resolution of [`integrate_albedo`]: composite Gauss–Legendre panels in sin θo over [−1, 1]
/// and in φ over [0, π] (doubled by the mirror symmetry φ ↔ −φ).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AlbedoQuadrature {
    pub panels_sin_theta: usize,
    pub panels_phi: usize,
    /// Points per panel.
    pub order: usize,
}

impl Default for AlbedoQuadrature {
    fn default() -> Self {
        AlbedoQuadrature {
            panels_sin_theta: 96,
            panels_phi: 64,
            order: 8,
        }
    }
}

/// ∫∫ S_p(θi, θo, φ) d(sin θo) dφ over the sphere, per lobe (docs/conventions.md), by composite
/// Gauss–Legendre quadrature in (sin θo, φ).
pub fn integrate_albedo<M: FiberModel + ?Sized>(
    model: &M,
    theta_i: f64,
    q: &AlbedoQuadrature,
) -> LobeAlbedo {
    let gl = GaussLegendre::new(q.order);
    let mut out = [Rgb::zero(); 4];
    let ds = 2.0 / q.panels_sin_theta as f64;
    let dphi = core::f64::consts::PI / q.panels_phi as f64;
    for i in 0..q.panels_sin_theta {
        let s0 = -1.0 + i as f64 * ds;
        for (s, ws) in gl.mapped(s0, s0 + ds) {
            let theta_o = s.clamp(-1.0, 1.0).asin();
            for j in 0..q.panels_phi {
                let p0 = j as f64 * dphi;
                for (phi, wp) in gl.mapped(p0, p0 + dphi) {
                    let sc = model.eval(&Angles {
                        theta_i,
                        theta_o,
                        phi,
                    });
                    for (o, l) in out.iter_mut().zip(sc.lobes.iter()) {
                        *o += l.value * (2.0 * ws * wp);
                    }
                }
            }
        }
    }
    out
}

/// Test support shared by the models' tests.
#[cfg(test)]
pub(crate) mod tests {
    use super::LobeAlbedo;
    use crate::FiberParams;
    use fiberlut::Rgb;

    /// The smooth-fiber lobe energies Ē_p = ½∫A_p dh of docs/theory.md §5.4 at η = 1.55:
    /// (θi in degrees, σa in 1/radius, [R, TT, TRT, res]).
    pub(crate) const PHYSICS_5_4: [(f64, f64, [f64; 4]); 5] = [
        (0.0, 0.0, [0.0749553, 0.861791, 0.0556718, 0.00758185]),
        (0.0, 0.5, [0.0749553, 0.339976, 0.00933369, 0.000520989]),
        (30.0, 0.0, [0.0861808, 0.842768, 0.0614188, 0.00963236]),
        (60.0, 0.5, [0.173474, 0.214214, 0.00985449, 0.000654019]),
        (80.0, 0.0, [0.489683, 0.273045, 0.123120, 0.114152]),
    ];

    /// η = 1.55, σa = 0, α = 0 and the given roughness.
    pub(crate) fn params(beta_m: f64, beta_n: f64) -> FiberParams {
        FiberParams {
            eta: 1.55,
            beta_m,
            beta_n,
            alpha: 0.0,
            sigma_a: Rgb::zero(),
            ..FiberParams::default()
        }
    }

    /// `p` with the tilt α = 4° and the absorption σa = (0.2, 0.6, 1.4) 1/radius of the
    /// symmetry tests.
    pub(crate) fn tilted(p: FiberParams) -> FiberParams {
        FiberParams {
            alpha: 4f64.to_radians(),
            sigma_a: Rgb::new(0.2, 0.6, 1.4),
            ..p
        }
    }

    /// Every lobe and channel of `got` lies within `tol(want)` of `want` (strictly).
    pub(crate) fn assert_albedo_close(
        got: &LobeAlbedo,
        want: &LobeAlbedo,
        tol: impl Fn(f64) -> f64,
        what: &str,
    ) {
        for p in 0..4 {
            for c in 0..3 {
                let (a, b) = (got[p].0[c], want[p].0[c]);
                assert!((a - b).abs() < tol(b), "{what} lobe {p} ch {c}: {a} vs {b}");
            }
        }
    }
}
