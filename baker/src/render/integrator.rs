//! The estimator shared by every panel: next-event estimation of the point light and the
//! environment at every fiber vertex, plus a fixed number of fiber-to-fiber bounces.
//!
//! At a vertex x with view direction ω_v (toward the camera or the previous vertex), tangent
//! u and visibility V (a shadow ray from the fiber's axis that ignores the fiber's own pieces
//! around x, since the far-field S already contains the fiber's self-occlusion):
//!
//!   L(x, ω_v) ≈ S(ω_v → ω_l) V(ω_l) I/d²                                    (point light)
//!             + (4π/K) Σ_k S(ω_v → ω_k) V(ω_k) L_env(ω_k),  ω_k uniform on the sphere
//!             + 4π S(ω_v → ω_b) L(x_b, −ω_b),               ω_b uniform, x_b its first hit.
//!
//! A bounce ray that escapes adds nothing: the environment is counted by the K samples, so
//! nothing is counted twice. The path stops after `bounces` bounces (no Russian roulette).
//! Every direction is drawn without looking at S (no BSDF sampling, no MIS), so all four
//! panels use the same estimator with the same random numbers: the paths are geometrically
//! identical across panels and only their weights differ. This is unbiased up to the bounce
//! truncation, which is the same for every panel.

use glam::Vec3A;

use super::bvh::{Bvh, Skip};
use super::camera::Camera;
use super::image::Image;
use super::light::{PointLight, Sky};
use super::scene::Scene;
use crate::mc::rng::PathRng;
use crate::scatter::Scatter;
use rayon::prelude::*;

const FOUR_PI: f32 = 4.0 * core::f32::consts::PI;

/// The lights of one view.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lighting {
    pub point: PointLight,
    pub sky: Sky,
}

/// Estimator settings, identical for every panel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Estimator {
    pub samples_per_pixel: u32,
    /// Environment directions per vertex (K above).
    pub env_samples: u32,
    /// Fiber-to-fiber bounces after the first hit.
    pub bounces: u32,
    pub seed: u64,
}

/// Everything a render needs besides the scattering function.
pub struct Integrator<'a> {
    pub scene: &'a Scene,
    pub bvh: &'a Bvh,
    pub camera: Camera,
    pub lighting: Lighting,
    pub estimator: Estimator,
}

/// A uniform direction on the unit sphere from two uniform numbers (z = 1 − 2u₁,
/// φ = 2π u₂); density 1/(4π).
#[inline]
pub fn uniform_sphere(u1: f32, u2: f32) -> Vec3A {
    let z = 1.0 - 2.0 * u1;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let (s, c) = (2.0 * core::f32::consts::PI * u2).sin_cos();
    Vec3A::new(r * c, r * s, z)
}

/// S(ω_view → ω_light) of `bsdf` at a vertex with tangent `u` ([`Scatter::eval_world`]).
#[inline]
fn eval(bsdf: &dyn Scatter, u: Vec3A, w_view: Vec3A, w_light: Vec3A) -> Vec3A {
    let s = bsdf
        .eval_world(u.to_array(), w_view.to_array(), w_light.to_array())
        .0;
    Vec3A::new(s[0] as f32, s[1] as f32, s[2] as f32)
}

#[inline]
fn uniform(rng: &mut PathRng) -> f32 {
    // 24 random bits: exactly representable, in [0, 1).
    rng.uniform_f32()
}

impl Integrator<'_> {
    /// Radiance along the camera ray (eye, d).
    pub fn radiance(&self, bsdf: &dyn Scatter, d: Vec3A, rng: &mut PathRng) -> Vec3A {
        let segs = &self.scene.segments;
        let Some(mut hit) = self
            .bvh
            .closest(segs, self.camera.eye(), d, 0.0, f32::INFINITY, None)
        else {
            return self.lighting.sky.radiance(d);
        };
        let mut dir = d;
        let mut beta = Vec3A::ONE;
        let mut l = Vec3A::ZERO;
        let env_w = FOUR_PI / self.estimator.env_samples.max(1) as f32;
        for depth in 0..=self.estimator.bounces {
            let seg = &segs[hit.segment as usize];
            let x = seg.axis_point(hit.hit.s);
            let u = seg.tangent(hit.hit.s);
            let wv = -dir;
            let skip = Some(Skip {
                fiber: seg.fiber,
                index: seg.index,
            });
            // Point light.
            let (wl, dist, e) = self.lighting.point.incident(x);
            if !self.bvh.occluded(segs, x, wl, 0.0, dist, skip) {
                l += beta * eval(bsdf, u, wv, wl) * e;
            }
            // Environment.
            for _ in 0..self.estimator.env_samples {
                let w = uniform_sphere(uniform(rng), uniform(rng));
                if !self.bvh.occluded(segs, x, w, 0.0, f32::INFINITY, skip) {
                    l += beta * eval(bsdf, u, wv, w) * self.lighting.sky.radiance(w) * env_w;
                }
            }
            if depth == self.estimator.bounces {
                break;
            }
            let wb = uniform_sphere(uniform(rng), uniform(rng));
            let Some(next) = self.bvh.closest(segs, x, wb, 0.0, f32::INFINITY, skip) else {
                break;
            };
            beta *= eval(bsdf, u, wv, wb) * FOUR_PI;
            if beta.max_element() <= 0.0 {
                break;
            }
            hit = next;
            dir = wb;
        }
        l
    }

    /// The image of `bsdf`: pixel (i, j) averages `samples_per_pixel` radiance samples at
    /// uniformly jittered positions. Sample k of pixel p draws its random numbers from the
    /// stream keyed by (seed, p, k) alone, and rows are computed in parallel and collected in
    /// order, so the image is bit-identical for any thread count.
    pub fn render(&self, bsdf: &dyn Scatter, width: u32, height: u32, exposure: f32) -> Image {
        let spp = self.estimator.samples_per_pixel.max(1);
        let rows: Vec<Vec<[f32; 3]>> = (0..height)
            .into_par_iter()
            .map(|y| {
                (0..width)
                    .map(|x| {
                        let p = y as u64 * width as u64 + x as u64;
                        let mut sum = Vec3A::ZERO;
                        for k in 0..spp {
                            let mut rng = PathRng::new(self.estimator.seed, p, k as u64);
                            let (jx, jy) = (uniform(&mut rng), uniform(&mut rng));
                            let d = self.camera.direction(x as f32 + jx, y as f32 + jy);
                            sum += self.radiance(bsdf, d, &mut rng);
                        }
                        (sum / spp as f32).to_array()
                    })
                    .collect()
            })
            .collect();
        Image {
            width,
            height,
            pixels: rows.into_iter().flatten().collect(),
            exposure,
        }
    }
}
