//! The procedural scene: a hanging lock of fibers, each a smooth curve tessellated into short
//! straight cylinders of radius r (the fiber's geometry), with the shading tangent taken from
//! the curve.
//!
//! Units are arbitrary scene units (the lock is about 2.3 units long); the fiber radius is
//! [`LockParams::radius`]. Every fiber is a pure function of (scene seed, fiber index), so the
//! scene is identical on every run and thread count.

use glam::Vec3A;

use crate::mc::rng::PathRng;

/// One straight piece of a fiber: a cylinder from `p0` to `p1` (no caps; consecutive pieces
/// share their end points).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    pub p0: Vec3A,
    pub p1: Vec3A,
    /// Unit curve tangents (root → tip) at `p0` and `p1`.
    pub t0: Vec3A,
    pub t1: Vec3A,
    /// Cylinder radius, scene units.
    pub radius: f32,
    /// Which fiber, and which piece along it (0 at the root).
    pub fiber: u32,
    pub index: u32,
}

/// A ray–segment intersection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SegmentHit {
    /// Ray parameter of the entry point.
    pub t: f32,
    /// Axial position of the hit, 0 at `p0` and 1 at `p1`.
    pub s: f32,
}

impl Segment {
    /// Axis-aligned bounds (the end points grown by the radius).
    pub fn bounds(&self) -> (Vec3A, Vec3A) {
        let r = Vec3A::splat(self.radius);
        (self.p0.min(self.p1) - r, self.p0.max(self.p1) + r)
    }

    /// First intersection of the ray o + t·d with the cylinder's side, t ∈ (t_min, t_max).
    ///
    /// With a = (p1 − p0)/L, the parts of w = o − p0 and d orthogonal to a are w⊥, d⊥ and the
    /// side is |w⊥ + t d⊥| = r. Writing t = t_c + Δ with t_c = −(w⊥·d⊥)/|d⊥|² (closest
    /// approach) gives Δ = ±√((r² − q)/|d⊥|²), q = |w⊥ + t_c d⊥|². Computing q from the vector
    /// at t_c, rather than as the difference B² − 4AC, avoids the cancellation that would
    /// swamp r² ≪ |w|² in f32. A root counts when its axial coordinate (w + t d)·a lies in
    /// [0, L].
    pub fn intersect(&self, o: Vec3A, d: Vec3A, t_min: f32, t_max: f32) -> Option<SegmentHit> {
        let axis = self.p1 - self.p0;
        let len = axis.length();
        if len.is_nan() || len <= 0.0 {
            return None;
        }
        let a = axis / len;
        let w = o - self.p0;
        let w_perp = w - a * w.dot(a);
        let d_perp = d - a * d.dot(a);
        let dd = d_perp.length_squared();
        if dd.is_nan() || dd <= 0.0 {
            // Ray parallel to the axis: it never crosses the side.
            return None;
        }
        let t_c = -w_perp.dot(d_perp) / dd;
        let q = (w_perp + d_perp * t_c).length_squared();
        let r2 = self.radius * self.radius;
        if q > r2 {
            return None;
        }
        let delta = ((r2 - q) / dd).sqrt();
        for t in [t_c - delta, t_c + delta] {
            if t > t_min && t < t_max {
                let s = (w + d * t).dot(a);
                if (0.0..=len).contains(&s) {
                    return Some(SegmentHit { t, s: s / len });
                }
            }
        }
        None
    }

    /// The point on the axis at axial position `s` ∈ [0, 1].
    pub fn axis_point(&self, s: f32) -> Vec3A {
        self.p0.lerp(self.p1, s)
    }

    /// The shading tangent at `s`: the curve tangents at the two ends, interpolated and
    /// normalized (root → tip).
    pub fn tangent(&self, s: f32) -> Vec3A {
        self.t0.lerp(self.t1, s).normalize_or(self.p1 - self.p0)
    }
}

/// Shape of the procedural lock.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LockParams {
    pub fibers: u32,
    /// Straight pieces per fiber.
    pub segments_per_fiber: u32,
    /// Fiber radius, scene units.
    pub radius: f32,
    pub seed: u64,
}

impl Default for LockParams {
    /// 600 fibers of 48 pieces, radius 0.004.
    fn default() -> Self {
        LockParams {
            fibers: 600,
            segments_per_fiber: 48,
            radius: 0.004,
            seed: 0x10c4,
        }
    }
}

/// Every fiber of the scene, as segments.
#[derive(Clone, Debug)]
pub struct Scene {
    pub segments: Vec<Segment>,
}

/// One fiber's centre curve c(t), t ∈ [0, 1] from root to tip, and its derivative.
struct Curve {
    x0: f64,
    z0: f64,
    length: f64,
    amp: f64,
    freq: f64,
    phase: f64,
}

impl Curve {
    /// c(t) = (x0 (1 − 0.35 t) + A sin(2π f t + φ0) + 0.12 sin(1.3 π t),
    ///         1.15 − ℓ t,
    ///         z0 (1 − 0.3 t) + 0.6 A cos(2π f t + 1.7 φ0) − 0.25 t²):
    /// roots spread over a band that narrows toward the tips, each fiber waving with its own
    /// amplitude, frequency and phase, the whole lock swaying and curling back a little.
    fn eval(&self, t: f64) -> ([f64; 3], [f64; 3]) {
        use core::f64::consts::PI;
        let w = 2.0 * PI * self.freq;
        let a1 = w * t + self.phase;
        let a2 = w * t + 1.7 * self.phase;
        let p = [
            self.x0 * (1.0 - 0.35 * t) + self.amp * a1.sin() + 0.12 * (1.3 * PI * t).sin(),
            1.15 - self.length * t,
            self.z0 * (1.0 - 0.3 * t) + 0.6 * self.amp * a2.cos() - 0.25 * t * t,
        ];
        let dp = [
            -0.35 * self.x0 + self.amp * w * a1.cos() + 0.12 * 1.3 * PI * (1.3 * PI * t).cos(),
            -self.length,
            -0.3 * self.z0 - 0.6 * self.amp * w * a2.sin() - 0.5 * t,
        ];
        (p, dp)
    }
}

fn v3(p: [f64; 3]) -> Vec3A {
    Vec3A::new(p[0] as f32, p[1] as f32, p[2] as f32)
}

impl Scene {
    /// The hanging lock of `p.fibers` fibers (see [`Curve::eval`] for its shape).
    pub fn lock(p: &LockParams) -> Scene {
        let n = p.segments_per_fiber.max(1);
        let mut segments = Vec::with_capacity((p.fibers * n) as usize);
        for f in 0..p.fibers {
            let mut rng = PathRng::new(p.seed, 0x5ce9e, f as u64);
            // Neighbouring fibers wave nearly in phase, as in a combed lock, so the
            // highlights gather into bands across the lock.
            let curve = Curve {
                x0: (rng.uniform() - 0.5) * 2.0,
                z0: (rng.uniform() - 0.5) * 0.3,
                length: 2.1 + 0.25 * rng.uniform(),
                amp: 0.07 + 0.02 * rng.uniform(),
                freq: 1.6 + 0.15 * rng.uniform(),
                phase: 0.5 * rng.uniform(),
            };
            let pts: Vec<(Vec3A, Vec3A)> = (0..=n)
                .map(|k| {
                    let (c, dc) = curve.eval(k as f64 / n as f64);
                    (v3(c), v3(dc).normalize())
                })
                .collect();
            for k in 0..n as usize {
                segments.push(Segment {
                    p0: pts[k].0,
                    p1: pts[k + 1].0,
                    t0: pts[k].1,
                    t1: pts[k + 1].1,
                    radius: p.radius,
                    fiber: f,
                    index: k as u32,
                });
            }
        }
        Scene { segments }
    }

    /// Bounds of the whole scene.
    pub fn bounds(&self) -> (Vec3A, Vec3A) {
        self.segments.iter().fold(
            (Vec3A::splat(f32::INFINITY), Vec3A::splat(f32::NEG_INFINITY)),
            |(lo, hi), s| {
                let (a, b) = s.bounds();
                (lo.min(a), hi.max(b))
            },
        )
    }
}
