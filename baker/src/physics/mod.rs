//! Shared fiber physics, written once, in f64. Every model and the Monte Carlo use these;
//! none re-derives them. Each function cites the equation it implements.
pub mod absorption;
pub mod attenuation;
pub mod azimuthal;
pub mod fresnel;
pub mod geometry;
pub mod quadrature;
pub mod truncated_i0;

pub use fiberlut::bessel;
pub use fiberlut::longitudinal;
