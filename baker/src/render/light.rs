//! The lights: one point light and an environment, in linear RGB.

use glam::Vec3A;

/// An isotropic point light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointLight {
    pub position: Vec3A,
    /// Radiant intensity, RGB, power per steradian (scene units: the irradiance at distance
    /// d facing the light is intensity / d²).
    pub intensity: Vec3A,
}

impl PointLight {
    /// Direction to the light from `p` (unit), the distance, and the incident irradiance
    /// I/d² on a surface facing it.
    pub fn incident(&self, p: Vec3A) -> (Vec3A, f32, Vec3A) {
        let to = self.position - p;
        let d2 = to.length_squared().max(1e-12); // deliberate: a point on the light is 1e-6 away
        let d = d2.sqrt();
        (to / d, d, self.intensity / d2)
    }
}

/// A sky: radiance L(ω) that blends from `ground` (ω straight down) through `horizon`
/// (ω horizontal) to `zenith` (ω straight up), linearly in ω·up on each half. It is the same
/// function for every panel; a constant environment is `Sky::constant`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sky {
    pub zenith: Vec3A,
    pub horizon: Vec3A,
    pub ground: Vec3A,
}

impl Sky {
    /// L(ω) = c for every direction.
    pub fn constant(c: Vec3A) -> Sky {
        Sky {
            zenith: c,
            horizon: c,
            ground: c,
        }
    }

    /// Radiance arriving from direction `w` (unit; y is up), RGB.
    pub fn radiance(&self, w: Vec3A) -> Vec3A {
        let y = w.y.clamp(-1.0, 1.0);
        if y >= 0.0 {
            self.horizon.lerp(self.zenith, y)
        } else {
            self.horizon.lerp(self.ground, -y)
        }
    }
}
