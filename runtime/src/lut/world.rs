//! World-space entry points: directions about the fiber tangent converted to the fiber
//! frame ([`crate::conventions::angles_from_world`]) and back, and the glam wrappers.

use super::Material;
use crate::query::{Eval, Query, WorldSample};
use crate::real::Real;

impl Material<'_> {
    /// [`Material::eval`] for world-space directions: fiber tangent `u` (root → tip), `wi`
    /// and `wo` pointing away from the fiber (need not be normalized). `None` when a vector
    /// is zero or not finite.
    pub fn eval_world(&self, q: &Query, u: [f32; 3], wi: [f32; 3], wo: [f32; 3]) -> Option<Eval> {
        let a = crate::conventions::angles_from_world(u, wi, wo)?;
        Some(self.eval(q, a.theta_i, a.theta_o, a.phi))
    }

    /// [`Material::pdf`] for world-space directions.
    pub fn pdf_world(&self, q: &Query, u: [f32; 3], wi: [f32; 3], wo: [f32; 3]) -> Option<f32> {
        let a = crate::conventions::angles_from_world(u, wi, wo)?;
        Some(self.pdf(q, a.theta_i, a.theta_o, a.phi))
    }

    /// [`Material::sample`] for a world-space `wi` about tangent `u`; returns the unit ωo.
    pub fn sample_world(
        &self,
        q: &Query,
        u: [f32; 3],
        wi: [f32; 3],
        rnd: [f32; 3],
    ) -> Option<WorldSample> {
        let dot = |a: [f32; 3], b: [f32; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        let nu = dot(u, u).sqrt();
        let ni = dot(wi, wi).sqrt();
        if !(nu > 0.0 && ni > 0.0 && nu.is_finite() && ni.is_finite()) {
            return None;
        }
        let uu = u.map(|x| x / nu);
        let sin_i = (dot(uu, wi) / ni).clamp_to(-1.0, 1.0);
        let mut a = [
            wi[0] - uu[0] * sin_i * ni,
            wi[1] - uu[1] * sin_i * ni,
            wi[2] - uu[2] * sin_i * ni,
        ];
        let na = dot(a, a).sqrt();
        if na > 1e-12 * ni {
            a = a.map(|x| x / na);
        } else {
            // ωi along the axis: any normal direction (φ is undefined there).
            let t = if uu[0].abs() < 0.9 {
                [1.0, 0.0, 0.0]
            } else {
                [0.0, 1.0, 0.0]
            };
            let d = dot(t, uu);
            let p = [t[0] - d * uu[0], t[1] - d * uu[1], t[2] - d * uu[2]];
            let np = dot(p, p).sqrt();
            a = p.map(|x| x / np);
        }
        let b = [
            uu[1] * a[2] - uu[2] * a[1],
            uu[2] * a[0] - uu[0] * a[2],
            uu[0] * a[1] - uu[1] * a[0],
        ];
        let s = self.sample(q, sin_i.asin(), rnd)?;
        let (st, ct) = s.theta_o.sin_cos();
        let (sp, cp) = s.phi.sin_cos();
        let wo = [
            ct * (cp * a[0] + sp * b[0]) + st * uu[0],
            ct * (cp * a[1] + sp * b[1]) + st * uu[1],
            ct * (cp * a[2] + sp * b[2]) + st * uu[2],
        ];
        Some(WorldSample { wo, sample: s })
    }
}

#[cfg(feature = "glam")]
impl Material<'_> {
    /// [`Material::eval_world`] with glam vectors.
    pub fn eval_vec3(
        &self,
        q: &Query,
        u: glam::Vec3,
        wi: glam::Vec3,
        wo: glam::Vec3,
    ) -> Option<Eval> {
        self.eval_world(q, u.to_array(), wi.to_array(), wo.to_array())
    }

    /// [`Material::pdf_world`] with glam vectors.
    pub fn pdf_vec3(
        &self,
        q: &Query,
        u: glam::Vec3,
        wi: glam::Vec3,
        wo: glam::Vec3,
    ) -> Option<f32> {
        self.pdf_world(q, u.to_array(), wi.to_array(), wo.to_array())
    }

    /// [`Material::sample_world`] with glam vectors; `wo` of the result converts with
    /// `glam::Vec3::from_array`.
    pub fn sample_vec3(
        &self,
        q: &Query,
        u: glam::Vec3,
        wi: glam::Vec3,
        rnd: [f32; 3],
    ) -> Option<WorldSample> {
        self.sample_world(q, u.to_array(), wi.to_array(), rnd)
    }
}
