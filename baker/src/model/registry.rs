//! Model names (docs/conventions.md) and their construction from resolved parameters.

use crate::FiberParams;

use super::FiberModel;

/// The analytic models, by their command-line and manifest names.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ModelKind {
    Marschner03,
    Deon11,
    Chiang16,
    Deon14,
}

impl ModelKind {
    pub const ALL: [ModelKind; 4] = [
        ModelKind::Marschner03,
        ModelKind::Deon11,
        ModelKind::Chiang16,
        ModelKind::Deon14,
    ];

    pub const fn name(self) -> &'static str {
        match self {
            ModelKind::Marschner03 => "marschner03",
            ModelKind::Deon11 => "deon11",
            ModelKind::Chiang16 => "chiang16",
            ModelKind::Deon14 => "deon14",
        }
    }

    pub fn from_name(s: &str) -> Option<ModelKind> {
        ModelKind::ALL.into_iter().find(|k| k.name() == s)
    }

    /// The roughness parameters the model reads (besides eta, alpha and sigma_a, which every
    /// model reads).
    pub const fn roughness_params(self) -> &'static [&'static str] {
        match self {
            ModelKind::Deon14 => &["beta"],
            _ => &["beta_m", "beta_n"],
        }
    }
}

/// How a model is built beyond its material parameters.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ModelOptions {
    /// Evaluate the near field at this offset h ∈ [−1, 1] (models with a near field only);
    /// `None` is the far field, averaged over h.
    pub h: Option<f64>,
}

pub use super::ModelError;

/// Build a model from validated parameters (the error names the parameter).
pub fn build(
    kind: ModelKind,
    params: &FiberParams,
    options: ModelOptions,
) -> Result<Box<dyn FiberModel>, ModelError> {
    params.validate()?;
    Ok(match (kind, options.h) {
        (ModelKind::Chiang16, Some(h)) => {
            Box::new(super::chiang16::Chiang16::near_field(*params, h)?)
        }
        (_, Some(h)) if !h.is_finite() || !(-1.0..=1.0).contains(&h) => {
            return Err(ModelError::Offset(h))
        }
        (_, Some(_)) => return Err(ModelError::NoNearField { model: kind.name() }),
        (ModelKind::Chiang16, None) => Box::new(super::chiang16::Chiang16::new(*params)?),
        (ModelKind::Deon11, None) => Box::new(super::deon11::Deon11::new(*params)?),
        (ModelKind::Marschner03, None) => Box::new(super::marschner03::Marschner03::new(*params)?),
        (ModelKind::Deon14, None) => Box::new(super::deon14::Deon14::new(*params)?),
    })
}
