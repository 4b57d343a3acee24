//! The project's conventions, defined once (docs/conventions.md; docs/conventions.md).
//!
//! * Fiber frame: `u` is the unit fiber axis, root → tip. A direction's longitudinal angle
//!   θ ∈ [−π/2, π/2] is measured from the normal plane, sin θ = ω·u (positive toward the tip).
//! * Relative azimuth φ = φo − φi wrapped to (−π, π]. φ = 0 is backscatter, |φ| = π is
//!   forward scattering.
//! * ωi is the incident direction slot (toward the light, or toward the camera for
//!   non-reciprocal models); ωo the scattered direction.
//! * S is the BCSDF in energy form (1/sr): ∫ S dωo = ∫∫ S cos θo dθo dφ is the albedo.
//! * Lobes: R (p = 0), TT (p = 1), TRT (p = 2), Res (p ≥ 3).
//! * Library angles are radians; the command line uses degrees.

use core::fmt;
use core::ops::{Add, AddAssign, Mul};

use crate::real::Real;

/// One scattering lobe, by the number p of internal path segments.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Lobe {
    /// p = 0, surface reflection.
    R = 0,
    /// p = 1, transmission through the fiber.
    Tt = 1,
    /// p = 2, one internal reflection.
    Trt = 2,
    /// p ≥ 3, every further internal path.
    Res = 3,
}

impl Lobe {
    /// All lobes in order of p.
    pub const ALL: [Lobe; 4] = [Lobe::R, Lobe::Tt, Lobe::Trt, Lobe::Res];

    /// The name used on the command line, in JSON and in files: `r`, `tt`, `trt`, `res`.
    pub const fn name(self) -> &'static str {
        match self {
            Lobe::R => "r",
            Lobe::Tt => "tt",
            Lobe::Trt => "trt",
            Lobe::Res => "res",
        }
    }

    /// Parse a lobe name as written by [`Lobe::name`].
    pub fn from_name(s: &str) -> Option<Lobe> {
        Lobe::ALL.into_iter().find(|l| l.name() == s)
    }

    /// The lobe of a path with `p` internal segments.
    pub const fn from_segments(p: u32) -> Lobe {
        match p {
            0 => Lobe::R,
            1 => Lobe::Tt,
            2 => Lobe::Trt,
            _ => Lobe::Res,
        }
    }

    /// Index 0..4, the same as p for p < 3.
    pub const fn index(self) -> usize {
        self as usize
    }
}

impl fmt::Display for Lobe {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A set of lobes, as a bit mask over [`Lobe::index`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct LobeMask(pub u8);

impl LobeMask {
    pub const ALL: LobeMask = LobeMask(0b1111);
    pub const NONE: LobeMask = LobeMask(0);
    pub const fn only(l: Lobe) -> LobeMask {
        LobeMask(1 << l as u8)
    }
    pub const fn contains(self, l: Lobe) -> bool {
        self.0 & (1 << l as u8) != 0
    }
    pub const fn with(self, l: Lobe) -> LobeMask {
        LobeMask(self.0 | (1 << l as u8))
    }
}

/// An RGB triple (linear, the renderer's working primaries).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Rgb<T = f32>(pub [T; 3]);

impl<T: Real> Rgb<T> {
    pub const fn new(r: T, g: T, b: T) -> Self {
        Rgb([r, g, b])
    }
    pub fn splat(x: T) -> Self {
        Rgb([x, x, x])
    }
    pub fn zero() -> Self {
        Rgb([T::ZERO; 3])
    }
    pub fn map(self, f: impl Fn(T) -> T) -> Self {
        Rgb([f(self.0[0]), f(self.0[1]), f(self.0[2])])
    }
    pub fn zip(self, o: Self, f: impl Fn(T, T) -> T) -> Self {
        Rgb([
            f(self.0[0], o.0[0]),
            f(self.0[1], o.0[1]),
            f(self.0[2], o.0[2]),
        ])
    }
    /// Arithmetic mean of the channels.
    pub fn mean(self) -> T {
        (self.0[0] + self.0[1] + self.0[2]) / T::from_f64(3.0)
    }
    pub fn max_channel(self) -> T {
        self.0[0].max(self.0[1]).max(self.0[2])
    }
    pub fn is_finite(self) -> bool {
        self.0.iter().all(|c| c.is_finite())
    }
}

impl<T: Real> Add for Rgb<T> {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        self.zip(o, |a, b| a + b)
    }
}
impl<T: Real> AddAssign for Rgb<T> {
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}
impl<T: Real> Mul for Rgb<T> {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        self.zip(o, |a, b| a * b)
    }
}
impl<T: Real> Mul<T> for Rgb<T> {
    type Output = Self;
    fn mul(self, s: T) -> Self {
        self.map(|a| a * s)
    }
}

/// Wrap an angle to (−π, π] with a floor-based formula (docs/theory.md §4.5): no loops, so ±∞
/// and NaN cannot hang it (they give NaN, which validation rejects upstream).
#[inline]
pub fn wrap_angle<T: Real>(x: T) -> T {
    // Angles already in (−π, π] are returned unchanged. The formula below is not the
    // identity there: its two roundings moved e.g. f32 3.0 to 3.0000002 and π − 1 ulp to
    // π − 2 ulp, but not the mirrored −φ, so S(φ) ≠ S(−φ) near steep lobe edges (found by
    // baker/tests/properties.rs: a factor 3 at φ = ±(π − 1 ulp) on a marschner03 table).
    if x > -T::PI && x <= T::PI {
        return x;
    }
    let two_pi = T::TWO * T::PI;
    // y ∈ [0, 2π): then map to (−π, π].
    let y = x + T::PI - two_pi * ((x + T::PI) / two_pi).floor();
    let w = y - T::PI;
    if w <= -T::PI {
        w + two_pi
    } else {
        w
    }
}

/// A scattering configuration in the fiber frame: θi, θo ∈ [−π/2, π/2] and φ ∈ (−π, π],
/// all in radians.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Angles<T = f32> {
    pub theta_i: T,
    pub theta_o: T,
    pub phi: T,
}

/// A convention violated by an input value.
#[derive(Clone, Debug, PartialEq)]
pub struct InvalidInput {
    /// The parameter's name as used on the command line (`theta_i`, `eta`, …).
    pub name: &'static str,
    /// The offending value, in the unit the library API takes.
    pub value: f64,
    /// What the value must satisfy.
    pub requirement: &'static str,
}

impl fmt::Display for InvalidInput {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "invalid {}: {} ({})",
            self.name, self.value, self.requirement
        )
    }
}

#[cfg(feature = "std")]
impl std::error::Error for InvalidInput {}

impl<T: Real> Angles<T> {
    /// Validate θi, θo (finite, |θ| ≤ π/2) and wrap φ (finite) into (−π, π].
    pub fn new(theta_i: T, theta_o: T, phi: T) -> Result<Self, InvalidInput> {
        let half_pi = T::HALF * T::PI;
        for (name, t) in [("theta_i", theta_i), ("theta_o", theta_o)] {
            if !t.is_finite() {
                return Err(InvalidInput {
                    name,
                    value: t.to_f64(),
                    requirement: "must be finite",
                });
            }
            // Allow rounding of π/2 itself (f32(π/2) is slightly above the true value).
            if t.abs() > half_pi * (T::ONE + T::EPSILON) {
                return Err(InvalidInput {
                    name,
                    value: t.to_f64(),
                    requirement: "|theta| must be at most 90 degrees",
                });
            }
        }
        if !phi.is_finite() {
            return Err(InvalidInput {
                name: "phi",
                value: phi.to_f64(),
                requirement: "must be finite",
            });
        }
        Ok(Angles {
            theta_i: theta_i.clamp_to(-half_pi, half_pi),
            theta_o: theta_o.clamp_to(-half_pi, half_pi),
            phi: wrap_angle(phi),
        })
    }

    /// The same configuration with φ replaced by |φ| (mirror symmetry, docs/theory.md §1.4a).
    pub fn folded(self) -> Self {
        Angles {
            phi: self.phi.abs(),
            ..self
        }
    }
}

/// Angles of a pair of world-space directions about a fiber tangent (docs/conventions.md).
///
/// `u` is the fiber axis (root → tip), `wi` and `wo` the two directions pointing away from the
/// fiber; none needs to be normalized. A direction along the axis has an undefined azimuth,
/// taken as 0 (atan2(0, 0) = 0), consistently for both directions.
pub fn angles_from_world<T: Real>(u: [T; 3], wi: [T; 3], wo: [T; 3]) -> Option<Angles<T>> {
    let dot = |a: [T; 3], b: [T; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let norm = |a: [T; 3]| dot(a, a).sqrt();
    let (nu, ni, no) = (norm(u), norm(wi), norm(wo));
    if !(nu > T::ZERO && ni > T::ZERO && no > T::ZERO)
        || !(nu.is_finite() && ni.is_finite() && no.is_finite())
    {
        return None;
    }
    let u = [u[0] / nu, u[1] / nu, u[2] / nu];
    let sin_i = (dot(u, wi) / ni).clamp_to(-T::ONE, T::ONE);
    let sin_o = (dot(u, wo) / no).clamp_to(-T::ONE, T::ONE);
    // Normal-plane parts; φ is the angle between them, signed about u.
    let pi_ = [
        wi[0] - u[0] * sin_i * ni,
        wi[1] - u[1] * sin_i * ni,
        wi[2] - u[2] * sin_i * ni,
    ];
    let po = [
        wo[0] - u[0] * sin_o * no,
        wo[1] - u[1] * sin_o * no,
        wo[2] - u[2] * sin_o * no,
    ];
    let cross = [
        pi_[1] * po[2] - pi_[2] * po[1],
        pi_[2] * po[0] - pi_[0] * po[2],
        pi_[0] * po[1] - pi_[1] * po[0],
    ];
    let phi = dot(cross, u).atan2(dot(pi_, po));
    Some(Angles {
        theta_i: sin_i.asin(),
        theta_o: sin_o.asin(),
        phi,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_is_half_open() {
        let pi = core::f64::consts::PI;
        assert_eq!(wrap_angle(pi), pi);
        assert!((wrap_angle(-pi) - pi).abs() < 1e-15);
        assert!((wrap_angle(3.0 * pi) - pi).abs() < 1e-12);
        assert!((wrap_angle(0.5 + 8.0 * pi) - 0.5).abs() < 1e-12);
        assert!(wrap_angle(f64::INFINITY).is_nan());
        for k in -1000..1000 {
            let w = wrap_angle(k as f64 * 0.37);
            assert!(w > -pi && w <= pi);
        }
        // The identity inside (−π, π], bit for bit, and so mirror-symmetric.
        let p32 = core::f32::consts::PI;
        for x in [3.0f32, f32::from_bits(p32.to_bits() - 1), 1e-30, 0.5, p32] {
            assert_eq!(wrap_angle(x).to_bits(), x.to_bits(), "{x}");
            if x != p32 {
                assert_eq!(wrap_angle(-x).to_bits(), (-x).to_bits(), "{x}");
            }
        }
        assert_eq!(wrap_angle(-p32), p32);
    }

    #[test]
    fn angles_validate_and_name_parameter() {
        let e = Angles::new(2.0f64, 0.0, 0.0).unwrap_err();
        assert_eq!(e.name, "theta_i");
        let e = Angles::new(0.0f64, f64::NAN, 0.0).unwrap_err();
        assert_eq!(e.name, "theta_o");
        let e = Angles::new(0.0f64, 0.0, f64::INFINITY).unwrap_err();
        assert_eq!(e.name, "phi");
        let a = Angles::new(core::f32::consts::FRAC_PI_2, 0.0, 7.0).unwrap();
        assert!(a.phi <= core::f32::consts::PI);
    }

    #[test]
    fn world_angles() {
        // u = z; wi in the x–z plane; wo rotated by +90° about u.
        let u = [0.0, 0.0, 1.0f64];
        let s = libm::sin(0.3);
        let c = libm::cos(0.3);
        let a = angles_from_world(u, [c, 0.0, s], [0.0, c, -s]).unwrap();
        assert!((a.theta_i - 0.3).abs() < 1e-12 && (a.theta_o + 0.3).abs() < 1e-12);
        assert!((a.phi - core::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!(angles_from_world(u, [0.0; 3], [1.0, 0.0, 0.0]).is_none());
    }
}
