//! Accuracy of a baked table against its source, at random points that are not nodes.
//!
//! The figure is the S-weighted RMS of the relative error of the total (mean of RGB) of the
//! table T against its source S,
//!
//!   ε² = ∫ (T − S)² / S̄ dω / ∫ S dω,   S̄ = (S + T)/2,
//!
//! i.e. the relative error (T − S)/S squared and averaged over directions distributed ∝ S,
//! with S̄ in the denominator so that points where one of the two vanishes count finitely.
//! (An unweighted L2 norm ∫ (T − S)² would be dominated by the near-singular forward R
//! spike, whose ∫ S² diverges logarithmically as v_R → 0 at φ → π.) It is estimated over
//! random θi (uniform in sin θi) and random parameter values, with directions drawn from the
//! defensive mixture q = ½ p_T + ½/(4π) of the table's own sampler and the uniform sphere
//! (so regions where the table is too dark are still visited), each term weighted by 1/q.

use fiberlut::rng::SplitMix64;
use fiberlut::{Lod, Lut, Query};

use crate::bake::manifest::Source;
use crate::bake::plan::Job;
use crate::model::registry::{build, ModelOptions};

/// The held-out comparison of one table.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct HeldOut {
    /// ε (a fraction, not percent) as defined in the module docs; `None` where the source has no pointwise values
    /// (the Monte Carlo: compare against its histograms in the report instead).
    pub relative_l2: Option<f64>,
    /// Directions used.
    pub points: usize,
    /// The estimator's sums (∫ (T − S)²/S̄ dω, ∫ S dω), for pooling estimates.
    pub sums: (f64, f64),
}

impl HeldOut {
    /// The estimate from the pooled sums of several independent runs.
    pub fn pooled(runs: &[HeldOut]) -> HeldOut {
        let (n, d) = runs
            .iter()
            .fold((0.0, 0.0), |a, h| (a.0 + h.sums.0, a.1 + h.sums.1));
        let any = runs.iter().any(|h| h.relative_l2.is_some());
        HeldOut {
            relative_l2: (any && d > 0.0).then(|| (n / d).sqrt()),
            points: runs.iter().map(|h| h.points).sum(),
            sums: (n, d),
        }
    }
}

/// Directions per held-out estimate.
pub const HELD_OUT_POINTS: usize = 4096;

/// Measure ε of the single-material `.flut` in `bytes` against `job`'s source with
/// [`HELD_OUT_POINTS`] directions.
pub fn held_out_error(job: &Job, bytes: &[u8], seed: u64) -> HeldOut {
    held_out_error_n(job, bytes, seed, HELD_OUT_POINTS)
}

/// The error a bake claims for a table: four independent held-out runs of `points`
/// directions, pooled.
pub fn pooled_error(job: &Job, bytes: &[u8], points: usize) -> HeldOut {
    let runs: Vec<HeldOut> = (0..4u64)
        .map(|k| held_out_error_n(job, bytes, 0x5eed + k, points))
        .collect();
    HeldOut::pooled(&runs)
}

/// [`held_out_error`] with `points` directions.
pub fn held_out_error_n(job: &Job, bytes: &[u8], seed: u64, points: usize) -> HeldOut {
    let Source::Analytic(kind) = job.source else {
        return HeldOut::default();
    };
    let Ok(lut) = Lut::from_bytes(bytes) else {
        return HeldOut::default();
    };
    let Some(mat) = lut.materials().first() else {
        return HeldOut::default();
    };
    let mut st = SplitMix64::new(seed);
    let (mut num, mut den) = (0.0f64, 0.0f64);
    let mut used = 0;
    let fixed_model = if job.axes.is_empty() {
        build(kind, &job.base, ModelOptions::default()).ok()
    } else {
        None
    };
    for _ in 0..points {
        let theta_i = (2.0 * st.next_f64() - 1.0).asin();
        let (idx_values, table_values): (Vec<f64>, Vec<f32>) = job
            .axes
            .iter()
            .map(|a| {
                let v = a.lo + (a.hi - a.lo) * st.next_f64();
                (
                    v,
                    if a.name == "alpha" {
                        v.to_radians() as f32
                    } else {
                        v as f32
                    },
                )
            })
            .unzip();
        let q = Query {
            params: &table_values,
            lod: Lod::FULL,
        };
        let (theta_o, phi) = if st.next_f64() < 0.5 {
            let u = [
                st.next_f64() as f32,
                st.next_f64() as f32,
                st.next_f64() as f32,
            ];
            match mat.sample(&q, theta_i as f32, u) {
                Some(s) => (s.theta_o as f64, s.phi as f64),
                None => continue,
            }
        } else {
            (
                (2.0 * st.next_f64() - 1.0).asin(),
                (2.0 * st.next_f64() - 1.0) * core::f64::consts::PI,
            )
        };
        let p_t = mat.pdf(&q, theta_i as f32, theta_o as f32, phi as f32) as f64;
        let qd = 0.5 * p_t + 0.5 / (4.0 * core::f64::consts::PI);
        let t = mat
            .eval(&q, theta_i as f32, theta_o as f32, phi as f32)
            .total
            .mean() as f64;
        let angles = fiberlut::Angles {
            theta_i,
            theta_o,
            phi,
        };
        let s = match &fixed_model {
            Some(m) => m.eval(&angles).total().mean(),
            None => {
                let values: Vec<(&str, f64)> = job
                    .axes
                    .iter()
                    .zip(&idx_values)
                    .map(|(a, v)| (a.name, *v))
                    .collect();
                let p = job.params_with(&values);
                match build(kind, &p, ModelOptions::default()) {
                    Ok(m) => m.eval(&angles).total().mean(),
                    Err(_) => continue,
                }
            }
        };
        let mean = 0.5 * (s + t);
        if mean > 0.0 {
            num += (t - s) * (t - s) / mean / qd;
        }
        den += s / qd;
        used += 1;
    }
    HeldOut {
        relative_l2: (den > 0.0).then(|| (num / den).sqrt()),
        points: used,
        sums: (num, den),
    }
}
