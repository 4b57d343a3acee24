//! Comparing anything that has pointwise values (an analytic model, a baked table) with the
//! Monte Carlo's histograms, bin by bin.
//!
//! The Monte Carlo estimates the bin average of S over each (sin θo, |φ|) cell
//! (`McResult::hist`, 1/sr, with the standard error `hist_stderr` of its mean-of-RGB value).
//! A pointwise S is reduced to the same bin averages by a 3 × 3 Gauss–Legendre rule in
//! (sin θo, φ) per cell (exact for polynomials of degree 5 in each variable), so that both
//! sides are averages over the same cells and a lobe narrower than a bin is not misjudged.
//!
//! The error figure is the S-weighted relative L2 norm of `bake::compute::verify` on the bin grid,
//!
//!   ε² = Σ_b Ω_b [(X_b − Ŝ_b)² − σ_b²] / S̄_b  /  Σ_b Ω_b Ŝ_b,   S̄_b = (X_b + Ŝ_b)/2,
//!
//! with the Monte Carlo's own noise σ_b² subtracted, since E[(X − Ŝ)²] = (X − S)² + σ² for an
//! unbiased Ŝ: without it two perfect models would differ only by how noisy the reference
//! is. The subtraction is exact in expectation up to the S̄_b weight's own dependence on Ŝ_b.
//! ε is clamped at 0 when the debiased sum is negative (the difference is within the noise);
//! `noise` reports the size of what was subtracted, √(Σ Ω σ²/S̄ / Σ Ω Ŝ).

use fiberlut::{Angles, Lobe};
use rayon::prelude::*;

use crate::mc::McResult;

/// Mean-of-RGB bin averages of S per lobe on an MC histogram grid, indexed by
/// [`Lobe::index`], then `k * bins_phi + j` as in [`McResult::hist`].
pub type BinValues = [Vec<f64>; 4];

/// Gauss–Legendre nodes and weights on [−1, 1], 3 points.
pub const GL3: [(f64, f64); 3] = [
    (-0.774_596_669_241_483_4, 5.0 / 9.0),
    (0.0, 8.0 / 9.0),
    (0.774_596_669_241_483_4, 5.0 / 9.0),
];

/// Bin averages of `f(θi, θo, φ)` (mean-of-RGB S per lobe, 1/sr) over the cells of `mc`'s
/// histogram grid. Rows are computed in parallel and collected in order (deterministic).
pub fn bin_average<F>(mc: &McResult, f: F) -> BinValues
where
    F: Fn(&Angles<f64>) -> [f64; 4] + Sync,
{
    let (kk, ll) = (mc.config.bins_theta_o, mc.config.bins_phi);
    let theta_i = mc.config.theta_i;
    let rows: Vec<Vec<[f64; 4]>> = (0..kk)
        .into_par_iter()
        .map(|k| {
            let (sa, sb) = mc.sin_edges(k);
            (0..ll)
                .map(|j| {
                    let (pa, pb) = mc.phi_edges(j);
                    let mut acc = [0.0; 4];
                    for (xs, ws) in GL3 {
                        let s = 0.5 * (sa + sb) + 0.5 * (sb - sa) * xs;
                        for (xp, wp) in GL3 {
                            let phi = 0.5 * (pa + pb) + 0.5 * (pb - pa) * xp;
                            let a = Angles {
                                theta_i,
                                theta_o: s.asin(),
                                phi,
                            };
                            let v = f(&a);
                            for p in 0..4 {
                                acc[p] += 0.25 * ws * wp * v[p];
                            }
                        }
                    }
                    acc
                })
                .collect()
        })
        .collect();
    core::array::from_fn(|p| rows.iter().flatten().map(|v| v[p]).collect())
}

/// The Monte Carlo's mean-of-RGB histogram of one lobe, or of the sum of all four
/// (`None`), with its per-bin variance σ² (lobes' errors added in quadrature).
pub fn mc_values(mc: &McResult, lobe: Option<Lobe>) -> (Vec<f64>, Vec<f64>) {
    let lobes: Vec<usize> = match lobe {
        Some(l) => vec![l.index()],
        None => (0..4).collect(),
    };
    let n = mc.hist[0].len();
    let mut s = vec![0.0; n];
    let mut var = vec![0.0; n];
    for &p in &lobes {
        for b in 0..n {
            let h = mc.hist[p][b];
            s[b] += (h[0] + h[1] + h[2]) / 3.0;
            var[b] += mc.hist_stderr[p][b] * mc.hist_stderr[p][b];
        }
    }
    (s, var)
}

/// One lobe (or the sum, `None`) of [`BinValues`].
pub fn select(values: &BinValues, lobe: Option<Lobe>) -> Vec<f64> {
    match lobe {
        Some(l) => values[l.index()].clone(),
        None => (0..values[0].len())
            .map(|b| values.iter().map(|v| v[b]).sum())
            .collect(),
    }
}

/// Per φ bin j of one lobe's bin averages `values[k * L + j]`: the marginal
/// N_j = Σ_k X_kj Δs (= ∫ S cos θo dθo, per radian of φ) and the sin-moments
/// m1 = Σ_k X_kj Δs s̄_k / N_j, m2 = Σ_k X_kj Δs (s̄_k² + Δs²/12) / N_j of a density constant
/// within each cell (s̄_k the cell centre); `None` where the lobe is empty.
pub fn bin_moments(mc: &McResult, values: &[f64]) -> Vec<Option<(f64, f64, f64)>> {
    let (kk, ll) = (mc.config.bins_theta_o, mc.config.bins_phi);
    let ds = 2.0 / kk as f64;
    (0..ll)
        .map(|j| {
            let (mut n, mut m1, mut m2) = (0.0, 0.0, 0.0);
            for k in 0..kk {
                let (sa, sb) = mc.sin_edges(k);
                let c = 0.5 * (sa + sb);
                let w = values[k * ll + j] * ds;
                n += w;
                m1 += w * c;
                m2 += w * (c * c + ds * ds / 12.0);
            }
            (n > 0.0).then(|| (n, m1 / n, m2 / n))
        })
        .collect()
}

/// ε of `x` against the Monte Carlo bins `(s, var)` (module docs), noise-debiased.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct McError {
    /// ε after subtracting the Monte Carlo's noise (a fraction); 0 when within the noise.
    pub relative_l2: f64,
    /// ε before the subtraction.
    pub raw: f64,
    /// The noise level subtracted, in the same units.
    pub noise: f64,
    /// Σ Ω Ŝ: the lobe's albedo in the Monte Carlo (mean of RGB).
    pub mc_albedo: f64,
    /// Σ Ω X: the same for `x`.
    pub albedo: f64,
}

/// ε of `x` against `(s, var)` on a grid of cells of solid angle `omega` each (module docs).
pub fn relative_l2(x: &[f64], s: &[f64], var: &[f64], omega: f64) -> McError {
    let (mut num, mut noise, mut den, mut ax) = (0.0, 0.0, 0.0, 0.0);
    for b in 0..s.len() {
        den += omega * s[b];
        ax += omega * x[b];
        let mean = 0.5 * (x[b] + s[b]);
        // A cell where both vanish carries no information; skipping it is exact.
        if mean <= 0.0 {
            continue;
        }
        let d = x[b] - s[b];
        num += omega * d * d / mean;
        noise += omega * var[b] / mean;
    }
    let ratio = |n: f64| {
        if den > 0.0 {
            (n.max(0.0) / den).sqrt()
        } else {
            0.0
        }
    };
    McError {
        relative_l2: ratio(num - noise),
        raw: ratio(num),
        noise: ratio(noise),
        mc_albedo: den,
        albedo: ax,
    }
}

/// Per-bin z-scores (X − Ŝ)/σ of `x` against the Monte Carlo.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct ZScores {
    /// Bins with a measured error (σ > 0: at least two paths landed there).
    pub bins: usize,
    /// Of those, how many have |z| > 3.
    pub beyond_3_sigma: usize,
    /// `beyond_3_sigma / bins` (0.0027 expected if `x` were the exact bin averages and the
    /// errors Gaussian).
    pub fraction: f64,
    /// Bins where the Monte Carlo saw nothing (σ = 0) but `x` holds more than 1% of the
    /// largest bin value.
    pub empty_but_lit: usize,
    pub max_abs_z: f64,
}

pub fn z_scores(x: &[f64], s: &[f64], var: &[f64]) -> ZScores {
    let peak = s.iter().cloned().fold(0.0, f64::max);
    let (mut bins, mut beyond, mut empty, mut max_z) = (0, 0, 0, 0.0f64);
    for b in 0..s.len() {
        if var[b] > 0.0 {
            let z = (x[b] - s[b]) / var[b].sqrt();
            bins += 1;
            beyond += usize::from(z.abs() > 3.0);
            max_z = max_z.max(z.abs());
        } else if x[b] > 0.01 * peak {
            empty += 1;
        }
    }
    ZScores {
        bins,
        beyond_3_sigma: beyond,
        fraction: if bins > 0 {
            beyond as f64 / bins as f64
        } else {
            0.0
        },
        empty_but_lit: empty,
        max_abs_z: max_z,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn error_is_zero_for_identical_and_grows_with_difference() {
        let s = vec![1.0, 2.0, 0.0, 4.0];
        let var = vec![0.0; 4];
        assert_eq!(relative_l2(&s, &s, &var, 0.1).relative_l2, 0.0);
        let x: Vec<f64> = s.iter().map(|v| v * 1.1).collect();
        let e = relative_l2(&x, &s, &var, 0.1).relative_l2;
        // (0.1 s)² / (1.05 s) summed over S-weights: ε² = 0.01/1.05.
        assert!((e - (0.01f64 / 1.05).sqrt()).abs() < 1e-12, "{e}");
    }

    #[test]
    fn noise_subtraction_removes_the_expected_noise() {
        // Ŝ = S + noise with known σ: the raw error is the noise level, the debiased one ≈ 0.
        let n = 20_000;
        let mut st = fiberlut::rng::SplitMix64::new(7);
        let truth: Vec<f64> = (0..n).map(|b| 1.0 + (b % 7) as f64).collect();
        let sigma = 0.05;
        let s: Vec<f64> = truth
            .iter()
            .map(|t| {
                // Box–Muller from two uniforms.
                let u1 = st.next_f64().max(1e-300);
                let u2 = st.next_f64();
                t + sigma * (-2.0 * u1.ln()).sqrt() * (2.0 * core::f64::consts::PI * u2).cos()
            })
            .collect();
        let var = vec![sigma * sigma; n];
        let e = relative_l2(&truth, &s, &var, 1.0);
        assert!(e.raw > 0.01, "{e:?}");
        assert!(e.relative_l2 < 0.2 * e.raw, "{e:?}");
        let z = z_scores(&truth, &s, &var);
        assert!((z.fraction - 0.0027).abs() < 0.0015, "{z:?}");
    }
}
