//! Lobe parameters from the Monte Carlo: per φ bin, (N_p, θcone_p, v_p) by exact moment
//! matching of d'Eon's M_c (docs/theory.md §2.5.5). This is the API the baker uses to turn a run
//! into lobe tables.

use fiberlut::longitudinal::fit_moments;
use fiberlut::{Lobe, Rgb};

use super::McResult;

/// The fitted lobe in one φ bin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhiFit {
    /// Bin edges in the folded azimuth |φ|, radians.
    pub phi_lo: f64,
    pub phi_hi: f64,
    /// N_p(θi, φ) per unit φ over the full circle (−π, π], RGB: W/(N · 2Δφ), the folded bin
    /// holding both ±φ; so ∫_{−π}^{π} N_p dφ = Ē_p (docs/theory.md §2.5.5 step 2).
    pub n: Rgb<f64>,
    /// Standard error of the mean of RGB of `n`.
    pub n_stderr: f64,
    /// Cone angle θcone, radians, and variance v, radians², of the M_c whose first two
    /// sin-moments equal the bin's (mean-of-RGB weights).
    pub cone: f64,
    pub v: f64,
    /// True when the bin's moments lay outside what M_c can produce (typically a bin with a
    /// single exit) and the nearest admissible lobe was returned.
    pub clamped: bool,
}

/// The moment fit of every φ bin of one lobe; `None` for a bin no path reached.
pub fn fit_lobe(result: &McResult, lobe: Lobe) -> Vec<Option<PhiFit>> {
    result.phi[lobe.index()]
        .iter()
        .map(|b| {
            let (m1, m2) = (b.mean_sin?, b.mean_sin2?);
            let fit = fit_moments(m1, m2);
            let dphi2 = 2.0 * (b.phi_hi - b.phi_lo);
            Some(PhiFit {
                phi_lo: b.phi_lo,
                phi_hi: b.phi_hi,
                n: Rgb(b.weight_rgb.map(|w| w / dphi2)),
                n_stderr: b.weight_stderr / dphi2,
                cone: fit.theta_c,
                v: fit.v,
                clamped: fit.clamped,
            })
        })
        .collect()
}

/// [`fit_lobe`] for all four lobes, indexed by [`Lobe::index`].
pub fn fit_all(result: &McResult) -> [Vec<Option<PhiFit>>; 4] {
    core::array::from_fn(|l| fit_lobe(result, Lobe::ALL[l]))
}
