//! The analytic fiber models behind one trait.
//!
//! Every model returns per-lobe RGB values of S in the energy form of contract.md §1
//! (1/sr; ∫ S cos θo dθo dφ is the albedo), plus each lobe's longitudinal cone angle and
//! variance where the model has them. Angles are radians and follow
//! [`fiberlut::conventions`]; no model redefines an angle.

pub mod baseline;
pub mod chiang16;
pub mod deon11;
pub mod marschner03;

use fiberlut::{Angles, FiberParams, Lobe, Rgb};

use crate::physics::quadrature::GaussLegendre;

pub mod deon14;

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
    pub fn lobe(&self, l: Lobe) -> &LobeValue {
        &self.lobes[l.index()]
    }
    /// Σ_p S_p.
    pub fn total(&self) -> Rgb<f64> {
        self.lobes.iter().fold(Rgb::zero(), |a, l| a + l.value)
    }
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

/// ∫∫ S_p(θi, θo, φ) d(sin θo) dφ over the sphere, per lobe (contract.md §1), by composite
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
