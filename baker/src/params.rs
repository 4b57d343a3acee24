//! The material parameters of a fiber as the baker's models and the Monte Carlo read them
//! (docs/conventions.md, "Parameters"). Tables record them as [`Param`] lists.

use fiberlut::format::Param;
use fiberlut::{InvalidInput, Rgb};

/// Resolved material parameters of a fiber, in library units (radians, per unit radius).
///
/// Which fields a model reads: `eta`, `alpha` and `sigma_a` always; `beta` (Beckmann rms
/// slope) for `deon14` and the Monte Carlo; `beta_m`, `beta_n` (pbrt-v4's user roughness) for
/// `chiang16`, `deon11` and `marschner03`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FiberParams {
    /// Refractive index of the fiber, > 1.
    pub eta: f64,
    /// Beckmann roughness: rms slope of the microfacets (docs/conventions.md).
    pub beta: f64,
    /// Longitudinal roughness in pbrt-v4's user convention, [0, 1].
    pub beta_m: f64,
    /// Azimuthal roughness in pbrt-v4's user convention, [0, 1].
    pub beta_n: f64,
    /// Cuticle tilt, radians, positive when the scale normals lean toward the root
    /// (so R shifts toward the root: the R cone at θi = 0, φ = 0 is θo = −2α).
    pub alpha: f64,
    /// Absorption coefficient per unit fiber radius, RGB, ≥ 0.
    pub sigma_a: Rgb<f64>,
}

impl Default for FiberParams {
    /// η = 1.55, β = 0.1, βm = βn = 0.3 (pbrt-v4's defaults), α = 2°, σa = 0.
    fn default() -> Self {
        FiberParams {
            eta: 1.55,
            beta: 0.1,
            beta_m: 0.3,
            beta_n: 0.3,
            alpha: 2.0f64.to_radians(),
            sigma_a: Rgb::zero(),
        }
    }
}

/// Largest accepted |alpha|, radians (30°; real cuticles tilt 2–4°, the property tests go to 15°).
pub const ALPHA_MAX: f64 = core::f64::consts::PI / 6.0;

impl FiberParams {
    /// Check every field against docs/conventions.md; the error names the parameter.
    pub fn validate(&self) -> Result<(), InvalidInput> {
        let check = |name: &'static str, v: f64, ok: bool, requirement: &'static str| {
            if v.is_finite() && ok {
                Ok(())
            } else {
                Err(InvalidInput {
                    name,
                    value: v,
                    requirement,
                })
            }
        };
        check(
            "eta",
            self.eta,
            self.eta > 1.0,
            "must be a finite number greater than 1",
        )?;
        check(
            "beta",
            self.beta,
            self.beta >= 0.0,
            "must be finite and non-negative",
        )?;
        check(
            "beta_m",
            self.beta_m,
            (0.0..=1.0).contains(&self.beta_m),
            "must lie in [0, 1]",
        )?;
        check(
            "beta_n",
            self.beta_n,
            (0.0..=1.0).contains(&self.beta_n),
            "must lie in [0, 1]",
        )?;
        check(
            "alpha",
            self.alpha,
            self.alpha.abs() <= ALPHA_MAX,
            "must be finite with |alpha| <= 30 degrees",
        )?;
        for s in self.sigma_a.0 {
            check(
                "sigma_a",
                s,
                s >= 0.0,
                "every channel must be finite and non-negative",
            )?;
        }
        Ok(())
    }
}

impl FiberParams {
    /// The resolved parameters as a table records them (angles in radians, as the library
    /// uses).
    pub fn to_params(&self) -> Vec<Param> {
        vec![
            Param::new("eta", &[self.eta]),
            Param::new("beta", &[self.beta]),
            Param::new("beta_m", &[self.beta_m]),
            Param::new("beta_n", &[self.beta_n]),
            Param::new("alpha", &[self.alpha]),
            Param::new("sigma_a", &self.sigma_a.0),
        ]
    }
}
