//! Property checks written once against [`FiberModel`], for every model's tests.

use fiberlut::rng::SplitMix64;
use fiberlut::{Angles, Rgb};

use crate::model::FiberModel;

/// Mirror symmetry S(θi, θo, φ) = S(θi, θo, −φ) of a circular fiber, per lobe and channel,
/// at `count` random configurations drawn from `seed` (θi, θo ∈ ±1.55, φ ∈ ±3.1), to
/// `rel` relative.
pub(crate) fn assert_mirror_symmetric(m: &dyn FiberModel, seed: u64, count: usize, rel: f64) {
    let mut rng = SplitMix64::new(seed);
    for _ in 0..count {
        let (ti, to, phi) = (
            (rng.next_f64() - 0.5) * 3.1,
            (rng.next_f64() - 0.5) * 3.1,
            (rng.next_f64() - 0.5) * 6.2,
        );
        let x = m.eval(&Angles::new(ti, to, phi).unwrap());
        let y = m.eval(&Angles::new(ti, to, -phi).unwrap());
        for l in 0..4 {
            for c in 0..3 {
                let (u, w) = (x.lobes[l].value.0[c], y.lobes[l].value.0[c]);
                assert!(
                    (u - w).abs() <= rel * u.abs() + 1e-300,
                    "{} lobe {l} at ({ti}, {to}, ±{phi}): {u} vs {w}",
                    m.name()
                );
            }
        }
    }
}

/// The largest |W − 1| over the channels of the total albedo W = Σ_p albedo_p(θi).
pub(crate) fn furnace_error(m: &dyn FiberModel, theta_i: f64) -> f64 {
    let tot = m.albedo(theta_i).iter().fold(Rgb::zero(), |x, y| x + *y);
    tot.0.iter().map(|c| (c - 1.0).abs()).fold(0.0, f64::max)
}
