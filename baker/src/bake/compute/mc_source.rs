//! Tables from the Monte Carlo ground truth (docs/theory.md §2.6).
//!
//! One simulation per (parameter node, θi node) row, run as its 64 path batches (the work
//! units of [`super::units`], their sums ([`McSums`]) reduced in batch order by
//! [`super::parts`]), with φ bins laid out so that every table node gets its own bin centred
//! on it: the simulation uses 2(n_φ − 1) half-width bins over [0, π], and node j collects
//! half-bins 2j − 1 and 2j (the end nodes one half-bin each). Lobe form: per node, N_p is the bin's albedo per unit φ and (θcone, v) the exact moment
//! fit of its sin-moments (the "MC-fitted" lobes). Dense form: S_p per (sin θo, φ) node is the
//! histogram value of the bin centred on it, built the same way in sin θo.
//!
//! Node values are bin averages, which differ from point values by O(Δ²) curvature; the
//! statistical noise of each node is reported by the simulation (docs/mc.md).

use fiberlut::longitudinal::fit_moments;
use fiberlut::Rgb;

use crate::bake::manifest::Representation;
use crate::bake::plan::Job;
use crate::bake::types::{NodeValues, Res};
use crate::mc::{add3, add4, hist_values, phi_bins, McConfig, PhiBin};
use crate::model::LobeParams;

/// The Monte Carlo sums a table needs from a run (a projection of [`crate::mc::Tally`]).
#[derive(Clone, Debug, PartialEq)]
pub enum McSums {
    /// Lobe form: the φ sums (layout of `Tally::phi_w` and `Tally::phi_m`).
    Lobe {
        phi_w: Vec<[f64; 3]>,
        phi_m: Vec<[f64; 4]>,
    },
    /// Dense form: the histogram sums (layout of `Tally::hist`).
    Dense { hist: Vec<[f64; 3]> },
}

impl McSums {
    pub(super) fn of(t: crate::mc::Tally, representation: Representation) -> McSums {
        match representation {
            Representation::Lobe => McSums::Lobe {
                phi_w: t.phi_w,
                phi_m: t.phi_m,
            },
            Representation::Dense => McSums::Dense { hist: t.hist },
        }
    }

    /// Sums of the same layout, all zero.
    pub(super) fn zero_like(&self) -> McSums {
        match self {
            McSums::Lobe { phi_w, phi_m } => McSums::Lobe {
                phi_w: vec![[0.0; 3]; phi_w.len()],
                phi_m: vec![[0.0; 4]; phi_m.len()],
            },
            McSums::Dense { hist } => McSums::Dense {
                hist: vec![[0.0; 3]; hist.len()],
            },
        }
    }

    /// self += o, element by element (the additions of `Tally::add`); false when the layouts
    /// differ.
    pub(super) fn add(&mut self, o: &McSums) -> bool {
        match (self, o) {
            (
                McSums::Lobe { phi_w, phi_m },
                McSums::Lobe {
                    phi_w: w2,
                    phi_m: m2,
                },
            ) if phi_w.len() == w2.len() && phi_m.len() == m2.len() => {
                for (a, b) in phi_w.iter_mut().zip(w2) {
                    add3(a, b);
                }
                for (a, b) in phi_m.iter_mut().zip(m2) {
                    add4(a, b);
                }
                true
            }
            (McSums::Dense { hist }, McSums::Dense { hist: h2 }) if hist.len() == h2.len() => {
                for (a, b) in hist.iter_mut().zip(h2) {
                    add3(a, b);
                }
                true
            }
            _ => false,
        }
    }
}

/// Largest |θi| simulated, radians (89.5°). A beam exactly along the axis meets the fiber at
/// zero projected width, where S is only defined as a limit; the ±90° nodes take the values of
/// ±89.5°.
pub const THETA_I_MAX: f64 = 89.5 * core::f64::consts::PI / 180.0;

/// Histogram bins in sin θo for the lobe form (only moments are used; the histogram is a
/// by-product).
const LOBE_BINS_SIN: usize = 16;

/// Half-width bins `2j − 1` and `2j` of a node j (clamped at the ends).
fn node_bins(j: usize, n_nodes: usize) -> impl Iterator<Item = usize> {
    let n_bins = 2 * (n_nodes - 1);
    [2 * j as isize - 1, 2 * j as isize]
        .into_iter()
        .filter(move |&b| b >= 0 && (b as usize) < n_bins)
        .map(|b| b as usize)
}

/// The simulation of row (`combo`, θi) at resolution `res`: lobe form, [`LOBE_BINS_SIN`] ×
/// 2(n_φ − 1) bins; dense form, 2(n_θo − 1) × 2(n_φ − 1) bins.
pub fn row_config(job: &Job, combo: &[usize], theta_i: f64, res: Res) -> McConfig {
    let mut cfg = McConfig::new(
        theta_i.clamp(-THETA_I_MAX, THETA_I_MAX),
        job.params_at(combo),
        job.paths,
    );
    cfg.seed = job.seed;
    cfg.scattering = job.scattering.unwrap_or_default();
    let bins_sin = match job.representation {
        Representation::Lobe => LOBE_BINS_SIN,
        Representation::Dense => 2 * (res.theta_o - 1),
    };
    cfg.bins_theta_o = bins_sin;
    cfg.bins_phi = 2 * (res.phi - 1);
    cfg
}

/// Lobe-form node values of one lobe from one run: N per unit φ (over the full circle) and the
/// moment-fitted cone and variance per φ node.
fn lobe_nodes(bins: &[PhiBin], n_phi: usize, theta_i: f64) -> Vec<LobeParams> {
    let mut out: Vec<Option<LobeParams>> = (0..n_phi)
        .map(|j| {
            let (mut w, mut wrgb, mut s1, mut s2, mut width) = (0.0, [0.0; 3], 0.0, 0.0, 0.0);
            for b in node_bins(j, n_phi) {
                let bin = &bins[b];
                width += bin.phi_hi - bin.phi_lo;
                for c in 0..3 {
                    wrgb[c] += bin.weight_rgb[c];
                }
                if let (Some(m1), Some(m2)) = (bin.mean_sin, bin.mean_sin2) {
                    w += bin.weight;
                    s1 += bin.weight * m1;
                    s2 += bin.weight * m2;
                }
            }
            // The folded bin holds ±φ: per unit φ over the circle, divide by twice its width.
            let n = Rgb(wrgb.map(|x| x / (2.0 * width)));
            (w > 0.0).then(|| {
                let f = fit_moments(s1 / w, s2 / w);
                LobeParams {
                    n,
                    cone: f.theta_c,
                    v: f.v,
                }
            })
        })
        .collect();
    // Nodes no path reached carry N = 0; give them the nearest fitted shape (or the specular
    // cone) so the interpolated shapes stay sensible next to them.
    let fallback = LobeParams {
        n: Rgb::zero(),
        cone: -theta_i.clamp(-THETA_I_MAX, THETA_I_MAX),
        v: 0.1,
    };
    let filled: Vec<LobeParams> = (0..n_phi)
        .map(|j| {
            out[j].unwrap_or_else(|| {
                let near = (1..n_phi).find_map(|d| {
                    let a = j.checked_sub(d).and_then(|k| out[k]);
                    let b = (j + d < n_phi).then(|| out[j + d]).flatten();
                    a.or(b)
                });
                LobeParams {
                    n: Rgb::zero(),
                    ..near.unwrap_or(fallback)
                }
            })
        })
        .collect();
    out.clear();
    filled
}

/// The node values of one row from the sums of all its batches, reduced in batch order
/// (`paths` paths): lobe form, per φ node every lobe's N and moment-fitted (θcone, v); dense
/// form, per (θo, φ) node the mean of the four histogram half-bins around it.
pub fn row_values(
    representation: Representation,
    sums: &McSums,
    theta_i: f64,
    res: Res,
    paths: u64,
) -> NodeValues {
    let nf = paths as f64;
    match sums {
        McSums::Lobe { phi_w, phi_m } => {
            debug_assert_eq!(representation, Representation::Lobe);
            let bins = phi_bins(phi_w, phi_m, 2 * (res.phi - 1), nf);
            let per: [Vec<LobeParams>; 4] =
                core::array::from_fn(|l| lobe_nodes(&bins[l], res.phi, theta_i));
            NodeValues::Lobe(
                (0..res.phi)
                    .map(|j| core::array::from_fn(|l| per[l][j]))
                    .collect(),
            )
        }
        McSums::Dense { hist } => {
            debug_assert_eq!(representation, Representation::Dense);
            let (bs, bp) = (2 * (res.theta_o - 1), 2 * (res.phi - 1));
            let s = hist_values(hist, bs, bp, nf);
            let mut v = Vec::with_capacity(res.theta_o * res.phi);
            for k in 0..res.theta_o {
                for j in 0..res.phi {
                    // Average of the histogram bins centred on node (k, j), by area.
                    let mut acc = [Rgb::zero(); 4];
                    let mut n = 0.0;
                    for kb in node_bins(k, res.theta_o) {
                        for jb in node_bins(j, res.phi) {
                            n += 1.0;
                            for (l, a) in acc.iter_mut().enumerate() {
                                *a += Rgb(s[l][kb * bp + jb]);
                            }
                        }
                    }
                    v.push(acc.map(|a| a * (1.0 / n)));
                }
            }
            NodeValues::Dense(v)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn node_bins_cover_each_half_bin_once() {
        let n = 5;
        let mut seen = vec![0; 2 * (n - 1)];
        for j in 0..n {
            for b in node_bins(j, n) {
                seen[b] += 1;
            }
        }
        assert!(seen.iter().all(|&s| s == 1));
        assert_eq!(node_bins(0, n).collect::<Vec<_>>(), vec![0]);
        assert_eq!(node_bins(4, n).collect::<Vec<_>>(), vec![7]);
    }
}
