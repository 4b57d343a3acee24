//! A pinhole camera.

use glam::Vec3A;

/// A pinhole camera at `eye` looking at `target`, with a vertical field of view.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    eye: Vec3A,
    /// Unit view direction and the image-plane axes, scaled so that the image spans
    /// [−1, 1] vertically at unit distance: `right` has length tan(fov/2)·aspect, `up`
    /// tan(fov/2).
    forward: Vec3A,
    right: Vec3A,
    up: Vec3A,
    width: u32,
    height: u32,
}

impl Camera {
    /// `fov_y` in radians; `width` × `height` pixels (both ≥ 1).
    pub fn look_at(
        eye: Vec3A,
        target: Vec3A,
        up: Vec3A,
        fov_y: f32,
        width: u32,
        height: u32,
    ) -> Camera {
        let forward = (target - eye).normalize();
        let right = forward.cross(up).normalize();
        let true_up = right.cross(forward);
        let h = (0.5 * fov_y).tan();
        let aspect = width.max(1) as f32 / height.max(1) as f32;
        Camera {
            eye,
            forward,
            right: right * (h * aspect),
            up: true_up * h,
            width: width.max(1),
            height: height.max(1),
        }
    }

    pub fn eye(&self) -> Vec3A {
        self.eye
    }

    /// The unit direction through image position (x, y) in pixels, x to the right and y
    /// downward from the top-left corner (pixel (i, j) covers [i, i+1) × [j, j+1)).
    pub fn direction(&self, x: f32, y: f32) -> Vec3A {
        let sx = 2.0 * x / self.width as f32 - 1.0;
        let sy = 1.0 - 2.0 * y / self.height as f32;
        (self.forward + self.right * sx + self.up * sy).normalize()
    }
}
