//! The scattering functions the integrator calls: one trait over the analytic models (f64)
//! and the runtime tables (f32).
//!
//! Every implementation returns the energy-form S of docs/conventions.md with the direction
//! toward the viewer (camera, or the previous path vertex) in the ωi slot and the direction
//! toward the light in the ωo slot. For a reciprocal BCSDF S_M this is
//! S(ω_view → ω_light) = S_M cos θ_light, exactly the integrand of the rendering equation
//! L(ω_view) = ∫ S_M L(ω) cos θ dω = ∫ S(ω_view → ω) L(ω) dω; it is also the convention of
//! chiang16 (ωi = camera, ωo = light; docs/models.md) and pbrt-v4's f·|cos|. It puts the
//! fixed direction of a shading point in the θi slot, so the deon14 model pays its θi node
//! setup once per shading point (docs/models.md, numerics).

use fiberlut::conventions::angles_from_world;
use fiberlut::{Angles, Material, Query};
use glam::Vec3A;

use crate::model::FiberModel;

/// A fiber scattering function in world space.
pub trait FiberBsdf: Sync {
    /// S(ω_view → ω_light) in energy form, 1/sr, linear RGB. `u` is the fiber tangent
    /// (root → tip); `w_view` and `w_light` point away from the fiber; all three are unit.
    /// Zero when the configuration is degenerate (a zero or non-finite vector).
    fn eval(&self, u: Vec3A, w_view: Vec3A, w_light: Vec3A) -> Vec3A;
}

/// An analytic model from [`crate::model`], evaluated in f64.
pub struct AnalyticBsdf<'m> {
    pub model: &'m dyn FiberModel,
}

fn f64s(v: Vec3A) -> [f64; 3] {
    [v.x as f64, v.y as f64, v.z as f64]
}

impl FiberBsdf for AnalyticBsdf<'_> {
    fn eval(&self, u: Vec3A, w_view: Vec3A, w_light: Vec3A) -> Vec3A {
        let Some(a) = angles_from_world(f64s(u), f64s(w_view), f64s(w_light)) else {
            return Vec3A::ZERO;
        };
        // angles_from_world's atan2 may return −π exactly; Angles::new wraps it into (−π, π].
        let Ok(a) = Angles::new(a.theta_i, a.theta_o, a.phi) else {
            return Vec3A::ZERO;
        };
        let s = self.model.eval(&a).total().0;
        Vec3A::new(s[0] as f32, s[1] as f32, s[2] as f32)
    }
}

/// A runtime table (`fiberlut::Material`), evaluated in f32 at full LOD.
pub struct TableBsdf<'a> {
    pub material: &'a Material<'a>,
}

impl FiberBsdf for TableBsdf<'_> {
    fn eval(&self, u: Vec3A, w_view: Vec3A, w_light: Vec3A) -> Vec3A {
        match self.material.eval_world(
            &Query::FULL,
            u.to_array(),
            w_view.to_array(),
            w_light.to_array(),
        ) {
            Some(e) => Vec3A::from_array(e.total.0),
            None => Vec3A::ZERO,
        }
    }
}
