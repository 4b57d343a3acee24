//! Stress checks: the properties every analytic model and every baked table must
//! hold over the whole input domain, its exact boundaries included. `fiberlut stress` and the
//! property tests (baker/tests/properties.rs) share these checks.
//!
//! Properties checked, per call:
//! - no NaN, no ±∞, no negative value (per lobe and total, every channel), pdf or albedo;
//! - pdf > 0 wherever the mean-channel value is > 0 (tables: the sampler must be able to
//!   reach every direction that scatters);
//! - a sample evaluates to its own reported value and pdf, and its weight's channel mean is
//!   the mean albedo (tables; relative tolerance [`SAMPLE_TOLERANCE`], f32 rounding);
//! - φ symmetry S(θi, θo, φ) = S(θi, θo, −φ) (relative tolerance [`SYMMETRY_TOLERANCE`] for
//!   the f64 models, [`SAMPLE_TOLERANCE`] for tables);
//! - directional albedo ≤ 1 + [`ALBEDO_TOLERANCE`] per channel.
//!
//! Inputs: every combination of the exact-boundary values ([`theta_extremes`],
//! [`phi_extremes`], [`U_EXTREMES`]) first, then `count` random points whose coordinates are
//! each an extreme with probability ¼ and uniform over their range otherwise. Point k's
//! random numbers depend only on (seed, k), and chunks are merged in index order, so a report
//! is identical for any thread count.

// `!(x <= tol)` is deliberate throughout: it is true for NaN, which must count as a failure.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod checks;
mod inputs;
mod report;

use checks::*;
pub use checks::{check_albedo, check_point, check_sample};
use inputs::*;
pub use inputs::{phi_extremes, theta_extremes, U_EXTREMES};
use report::*;
pub use report::{Case, StressReport};

use fiberlut::rng::SplitMix64;
use fiberlut::{Angles, Material, Query};
use rayon::prelude::*;

use crate::model::FiberModel;
use crate::scatter::{self, Precision, Scatter};

/// Relative tolerance of value/pdf reproduction and of table symmetry (f32 rounding of a
/// few dozen operations).
pub const SAMPLE_TOLERANCE: f64 = 1e-4;
/// Relative tolerance of the f64 models' φ symmetry. The models integrate over the offset h
/// (and deon14 sums wrapped Gaussians) in an order that differs between φ and −φ, so ±φ
/// agree to rounding of those sums: up to 1.7e-8 relative was seen (deon14, β = 1e-4), far
/// below what any table stores (f16: 5e-4).
pub const SYMMETRY_TOLERANCE: f64 = 1e-6;
/// Largest accepted excess of a directional albedo over 1.
pub const ALBEDO_TOLERANCE: f64 = 1e-4;

const HALF_PI: f64 = core::f64::consts::FRAC_PI_2;
const PI: f64 = core::f64::consts::PI;
/// Options of one stress run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StressOptions {
    /// Random points (each: one evaluation and, for tables, one sample), after the extremes.
    pub count: u64,
    pub seed: u64,
}

impl Default for StressOptions {
    fn default() -> Self {
        StressOptions {
            count: 100_000,
            seed: 1,
        }
    }
}

// ---------------------------------------------------------------------------------------
// Drivers.

/// Point k's random coordinates: each an extreme with probability ¼, else uniform.
struct Draw {
    stream: SplitMix64,
}

impl Draw {
    fn new(seed: u64, k: u64) -> Draw {
        // Decorrelate neighbouring indices: the SplitMix64 increment applied k times is not
        // enough on its own (consecutive states would overlap), so mix (seed, k) first.
        let mut s = seed ^ 0x5851_F42D_4C95_7F2D;
        let mut mix = |x: u64| {
            s = (s ^ x).wrapping_mul(fiberlut::rng::GAMMA);
            s ^= s >> 29;
        };
        mix(k);
        mix(k.rotate_left(32));
        Draw {
            stream: SplitMix64::new(s),
        }
    }
    fn uniform(&mut self) -> f64 {
        self.stream.next_f64()
    }
    fn pick<T: Copy>(&mut self, extremes: &[T], lo: f64, hi: f64, f: impl Fn(f64) -> T) -> T {
        if self.uniform() < 0.25 {
            let i = (self.uniform() * extremes.len() as f64) as usize;
            extremes[i.min(extremes.len() - 1)]
        } else {
            f(lo + (hi - lo) * self.uniform())
        }
    }
}

/// Random points per parallel chunk.
const CHUNK: u64 = 1024;
/// Every this many random points also check the albedo.
const ALBEDO_EVERY: u64 = 64;
/// Analytic models: every this many random points also check the albedo (a quadrature
/// albedo costs up to ~10⁵ evaluations).
const MODEL_ALBEDO_EVERY: u64 = 4096;

fn run_chunks(count: u64, f: impl Fn(u64, u64) -> StressReport + Sync) -> StressReport {
    let chunks: Vec<(u64, u64)> = (0..count.div_ceil(CHUNK))
        .map(|c| (c * CHUNK, ((c + 1) * CHUNK).min(count)))
        .collect();
    let parts: Vec<StressReport> = chunks.par_iter().map(|&(a, b)| f(a, b)).collect();
    let mut r = StressReport::default();
    for p in parts {
        r.merge(p);
    }
    r
}

/// Stress one material of a table at the parameter values `params` (axis order).
pub fn stress_table(mat: &Material, params: &[f32], opts: &StressOptions) -> StressReport {
    let table = scatter::Table {
        material: mat,
        query: Query {
            params,
            lod: fiberlut::Lod::FULL,
        },
    };
    stress(&table, opts, ALBEDO_EVERY)
}

/// Stress an analytic model (f64): values, lobe shapes, symmetry, albedo. Models have no
/// sampler; their samples are checked through baked tables.
pub fn stress_model(model: &dyn FiberModel, opts: &StressOptions) -> StressReport {
    stress(&scatter::Model(model), opts, MODEL_ALBEDO_EVERY)
}

/// Every exact-boundary (θi, θo, φ) triple and, with a sampler, every u triple at every θi;
/// then `opts.count` random points (each also sampled where the source samples), checking
/// the albedo at every `albedo_every`-th. Angles are rounded to the source's precision (f32
/// boundary values include the one-ulp-inside ones, [`f32_extremes`]).
fn stress(s: &dyn Scatter, opts: &StressOptions, albedo_every: u64) -> StressReport {
    let (th, ph): (Vec<f64>, Vec<f64>) = match s.precision() {
        Precision::F64 => (theta_extremes().to_vec(), phi_extremes().to_vec()),
        Precision::F32 => {
            let widen = |v: Vec<f32>| v.into_iter().map(f64::from).collect();
            (
                widen(f32_extremes(&theta_extremes())),
                widen(f32_extremes(&phi_extremes())),
            )
        }
    };
    let theta = |x: f64| match s.precision() {
        Precision::F64 => x,
        Precision::F32 => (x as f32).clamp(-HALF_PI as f32, HALF_PI as f32) as f64,
    };
    let sampler = s.sampler();
    let at = |theta_i, theta_o, phi| Angles {
        theta_i,
        theta_o,
        phi,
    };
    let mut r = StressReport::default();
    let mut order = 0u64;
    for &ti in &th {
        check_albedo_at(s, ti, &mut r, order);
        for &to in &th {
            for &p in &ph {
                check_point_at(s, at(ti, to, p), &mut r, order);
                order += 1;
            }
        }
        if let Some(sm) = sampler {
            for &u0 in &U_EXTREMES {
                for &u1 in &U_EXTREMES {
                    for &u2 in &U_EXTREMES {
                        check_sample_at(s, sm, ti, [u0, u1, u2], &mut r, order);
                        order += 1;
                    }
                }
            }
        }
    }
    let base = order;
    let random = run_chunks(opts.count, |a, b| {
        let mut r = StressReport::default();
        for k in a..b {
            let mut d = Draw::new(opts.seed, k);
            let ti = d.pick(&th, -HALF_PI, HALF_PI, theta);
            let to = d.pick(&th, -HALF_PI, HALF_PI, theta);
            let p = d.pick(&ph, -PI, PI, |x| s.precision().round(x));
            check_point_at(s, at(ti, to, p), &mut r, base + k);
            if let Some(sm) = sampler {
                let u = [0; 3].map(|_| d.pick(&U_EXTREMES, 0.0, 1.0, |x| x as f32));
                check_sample_at(s, sm, ti, u, &mut r, base + k);
            }
            if k % albedo_every == 0 {
                check_albedo_at(s, ti, &mut r, base + k);
            }
        }
        r
    });
    r.merge(random);
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extremes_are_exact() {
        let t = theta_extremes();
        assert_eq!(t[4], HALF_PI);
        assert!(t[3] < HALF_PI && t[3].to_bits() + 1 == HALF_PI.to_bits());
        let f = f32_extremes(&t);
        // ±(π/2 as f32), one f32 ulp inside each, and the f64 one-ulp-inside values, which
        // round to the same f32 as π/2: 5 distinct values.
        assert_eq!(f.len(), 5, "{f:?}");
        assert!(f.contains(&f32_inside(HALF_PI as f32)));
        assert_eq!(U_EXTREMES[1], 1.0 - f32::EPSILON / 2.0);
        // 1 − 2⁻²⁴ is the f32 just below 1.
        assert_eq!(f32::from_bits(1.0f32.to_bits() - 1), U_EXTREMES[1]);
    }

    #[test]
    fn a_bad_value_is_counted_and_named() {
        let mut r = StressReport::default();
        let at = At::new(0, 0.5);
        assert!(!check_number(&mut r, &at, "x", f64::NAN, true));
        assert!(!check_number(&mut r, &at, "y", -1.0, true));
        assert!(!check_number(&mut r, &at, "z", f64::INFINITY, false));
        assert!(check_number(&mut r, &at, "w", -1.0, false));
        assert_eq!((r.nan, r.negative, r.inf, r.failures()), (1, 1, 1, 3));
        assert_eq!(r.worst.len(), 3);
        assert!(r.worst.iter().any(|c| c.detail.contains("x is NaN")));
    }

    #[test]
    fn reports_do_not_depend_on_chunking() {
        let a = run_chunks(3000, |a, b| {
            let mut r = StressReport::default();
            for k in a..b {
                let mut d = Draw::new(7, k);
                let x = d.uniform();
                let at = At::new(k, x);
                check_number(&mut r, &at, "x", if x < 0.01 { -x } else { x }, true);
            }
            r
        });
        let mut b = StressReport::default();
        for k in 0..3000 {
            let mut d = Draw::new(7, k);
            let x = d.uniform();
            let at = At::new(k, x);
            check_number(&mut b, &at, "x", if x < 0.01 { -x } else { x }, true);
        }
        assert!(a.negative > 0);
        assert_eq!(a, b);
    }
}
