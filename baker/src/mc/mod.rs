//! The Monte Carlo ground truth: light in an explicit rough dielectric cylinder
//! (docs/theory.md §3).
//!
//! * [`path`]: the tracer (one path; docs/theory.md §3.2). Its interfaces are, by default, the
//!   Smith microsurface random walk of [`walk`] (multiple scattering, Heitz et al. 2016, with the
//!   visible-normal sampler of [`vndf`]), or single scattering on the interface of
//!   [`microfacet`] (Beckmann D·cos sampling, separable Smith masking, Walter's weight;
//!   docs/theory.md §3.3).
//! * [`simulate`]: N paths at one θi, in parallel and bit-identical for any thread count: a
//!   counter-based RNG ([`rng`]) keyed by (seed, θi, path index), 64 fixed batches reduced in
//!   batch order (rayon's reduction order is not fixed, so the batches are summed in order).
//! * [`McResult`]: per-lobe albedo with batch-means standard errors, per-φ-bin moments and
//!   per-lobe 2-D histograms of S (docs/theory.md §3.5); [`fit`] turns the moments into lobe
//!   parameters (N_p, θcone_p, v_p) (docs/theory.md §2.5.5); [`json`] and [`exr_out`] write them.
//!
//! Weights and tallies are RGB: one path, three channel throughputs (absorption is the only
//! colour-dependent factor). The φ-moment tallies weight each exit by the *mean of RGB* of its
//! throughput.

pub mod exr_out;
pub mod fit;
pub mod json;
pub mod microfacet;
pub mod path;
pub mod rng;
pub mod vndf;
pub mod walk;

use crate::FiberParams;
use fiberlut::{InvalidInput, Lobe};
use rayon::prelude::*;

use path::{trace, Cause, Projection, Scattering, Scene};
use rng::PathRng;

/// Number of batches for the batch-means standard errors (docs/theory.md §3.5 asks for ≥ 32).
pub const BATCHES: usize = 64;
/// Largest accepted number of bins along one histogram axis.
pub const MAX_BINS: usize = 4096;

/// Errors of the Monte Carlo library. Every message names the offending parameter.
#[derive(Debug, thiserror::Error)]
pub enum McError {
    #[error(transparent)]
    Invalid(#[from] InvalidInput),
    #[error("invalid paths: {0} (must be at least {BATCHES}, one per batch)")]
    Paths(u64),
    #[error("invalid {name}: {value} (must lie in [1, {MAX_BINS}])")]
    Bins { name: &'static str, value: usize },
    #[error("cannot write {path}: {message}")]
    Write { path: String, message: String },
}

/// One Monte Carlo run: the fiber, θi and the sampling/binning resolution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct McConfig {
    /// Incidence angle θi, radians, |θi| ≤ π/2.
    pub theta_i: f64,
    /// The fiber; the simulation reads `eta`, `beta` (Beckmann rms slope), `alpha` (radians,
    /// > 0 toward the root) and `sigma_a` (per unit radius).
    pub params: FiberParams,
    /// Number of paths N (≥ [`BATCHES`]).
    pub paths: u64,
    /// Seed of the counter-based RNG.
    pub seed: u64,
    /// Histogram bins in sin θo over [−1, 1] (equal solid angle).
    pub bins_theta_o: usize,
    /// Bins in the folded azimuth |φ| over [0, π].
    pub bins_phi: usize,
    /// Which normal measures the power an interface intercepts ([`Projection`]; default
    /// `Macro`, the geometry of docs/theory.md §3.1).
    pub projection: Projection,
    /// Multiple (default) or single scattering on the microsurface ([`Scattering`]).
    pub scattering: Scattering,
}

impl McConfig {
    /// The defaults of the command line: 64 bins in sin θo, 36 in φ (5°), seed 1.
    pub fn new(theta_i: f64, params: FiberParams, paths: u64) -> McConfig {
        McConfig {
            theta_i,
            params,
            paths,
            seed: 1,
            bins_theta_o: 64,
            bins_phi: 36,
            projection: Projection::Macro,
            scattering: Scattering::Multiple,
        }
    }

    /// Check every field (docs/conventions.md); the error names the parameter.
    pub fn validate(&self) -> Result<(), McError> {
        if !self.theta_i.is_finite()
            || self.theta_i.abs() > core::f64::consts::FRAC_PI_2 * (1.0 + 1e-15)
        {
            return Err(InvalidInput {
                name: "theta_i",
                value: self.theta_i,
                requirement: "must be finite with |theta_i| <= 90 degrees",
            }
            .into());
        }
        self.params.validate()?;
        if self.paths < BATCHES as u64 {
            return Err(McError::Paths(self.paths));
        }
        for (name, value) in [
            ("bins_theta_o", self.bins_theta_o),
            ("bins_phi", self.bins_phi),
        ] {
            if value == 0 || value > MAX_BINS {
                return Err(McError::Bins { name, value });
            }
        }
        Ok(())
    }
}

/// Albedo of one lobe with its batch-means standard error, RGB.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct LobeAlbedo {
    pub albedo: [f64; 3],
    pub stderr: [f64; 3],
}

/// The tallies of one φ bin of one lobe (φ folded to [0, π]).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct PhiBin {
    /// Bin edges, radians.
    pub phi_lo: f64,
    pub phi_hi: f64,
    /// The lobe's albedo that falls in the bin, RGB: (1/N) Σ w.
    pub weight_rgb: [f64; 3],
    /// The same with each exit weighted by the mean of its RGB throughput.
    pub weight: f64,
    /// Standard error of `weight` (paths are i.i.d.: √((⟨x²⟩ − ⟨x⟩²)/N)).
    pub weight_stderr: f64,
    /// Weighted means of sin θo and sin² θo (mean-of-RGB weights); `None` for an empty bin.
    pub mean_sin: Option<f64>,
    pub mean_sin2: Option<f64>,
}

/// Everything one run measured.
#[derive(Clone, Debug, PartialEq)]
pub struct McResult {
    pub config: McConfig,
    /// Per lobe, indexed by [`Lobe::index`].
    pub lobes: [LobeAlbedo; 4],
    /// Energy lost (single scattering: masking, back-facing scales, the segment cap; multiple
    /// scattering: the caps), with its stderr, RGB.
    pub lost: [f64; 3],
    pub lost_stderr: [f64; 3],
    /// `lost` split by what ended the paths, indexed by [`Cause`] as usize, RGB; the
    /// remainder `lost − Σ lost_by_cause` is the weight complement (docs/mc.md).
    pub lost_by_cause: [[f64; 3]; Cause::COUNT],
    /// Per lobe, `bins_phi` φ bins.
    pub phi: [Vec<PhiBin>; 4],
    /// Per lobe, S (1/sr, RGB) per (sin θo, φ) bin, row-major with `k * bins_phi + j` for the
    /// k-th sin θo bin (from sin θo = −1 upward) and the j-th φ bin.
    pub hist: [Vec<[f64; 3]>; 4],
    /// Per lobe, the standard error of the mean-of-RGB S per bin.
    pub hist_stderr: [Vec<f64>; 4],
}

impl McResult {
    /// Edges [sin θa, sin θb] of sin θo bin k.
    pub fn sin_edges(&self, k: usize) -> (f64, f64) {
        let kk = self.config.bins_theta_o as f64;
        (-1.0 + 2.0 * k as f64 / kk, -1.0 + 2.0 * (k + 1) as f64 / kk)
    }
    /// Edges of φ bin j, radians.
    pub fn phi_edges(&self, j: usize) -> (f64, f64) {
        let l = self.config.bins_phi as f64;
        let pi = core::f64::consts::PI;
        (pi * j as f64 / l, pi * (j + 1) as f64 / l)
    }
    /// Exact solid angle of a (sin θo, |φ|) bin: Δsin θ · Δφ, doubled because the folded bin
    /// holds both +φ and −φ (docs/theory.md §3.5).
    pub fn bin_solid_angle(&self) -> f64 {
        2.0 * (2.0 / self.config.bins_theta_o as f64)
            * (core::f64::consts::PI / self.config.bins_phi as f64)
    }
    /// Σ_p albedo_p, RGB.
    pub fn total_albedo(&self) -> [f64; 3] {
        let mut t = [0.0; 3];
        for l in &self.lobes {
            for (x, a) in t.iter_mut().zip(l.albedo) {
                *x += a;
            }
        }
        t
    }
    pub fn lobe(&self, l: Lobe) -> &LobeAlbedo {
        &self.lobes[l.index()]
    }
}

#[inline(always)]
fn bin_index(s: f64, phi_abs: f64, k: usize, l: usize) -> (usize, usize) {
    let kb = (((s + 1.0) * 0.5 * k as f64) as usize).min(k - 1);
    let jb = ((phi_abs * (l as f64 / core::f64::consts::PI)) as usize).min(l - 1);
    (kb, jb)
}

/// Raw sums of one batch (or of the whole run), all in path order.
///
/// Public so that the baker can split a run into its batches (sharded bakes) and reduce them
/// later with [`Tally::add`] in batch order, exactly as [`simulate`] does.
#[derive(Clone, Debug, PartialEq)]
pub struct Tally {
    pub albedo: [[f64; 3]; 4],
    pub lost: [f64; 3],
    pub lost_by_cause: [[f64; 3]; Cause::COUNT],
    /// Per lobe × φ bin: Σw (RGB), Σw̄, Σw̄², Σw̄ s, Σw̄ s² (w̄ = mean of RGB).
    pub phi_w: Vec<[f64; 3]>,
    pub phi_m: Vec<[f64; 4]>,
    /// Per lobe × sin θo bin × φ bin: Σw (RGB) and Σw̄².
    pub hist: Vec<[f64; 3]>,
    pub hist_sq: Vec<f64>,
}

impl Tally {
    /// Zero sums for `k` sin θo bins and `l` φ bins.
    pub fn new(k: usize, l: usize) -> Tally {
        Tally {
            albedo: [[0.0; 3]; 4],
            lost: [0.0; 3],
            lost_by_cause: [[0.0; 3]; Cause::COUNT],
            phi_w: vec![[0.0; 3]; 4 * l],
            phi_m: vec![[0.0; 4]; 4 * l],
            hist: vec![[0.0; 3]; 4 * k * l],
            hist_sq: vec![0.0; 4 * k * l],
        }
    }

    /// Add another tally of the same layout, element by element.
    pub fn add(&mut self, o: &Tally) {
        for (a, b) in self.albedo.iter_mut().zip(&o.albedo) {
            add3(a, b);
        }
        add3(&mut self.lost, &o.lost);
        for (a, b) in self.lost_by_cause.iter_mut().zip(&o.lost_by_cause) {
            add3(a, b);
        }
        for (a, b) in self.phi_w.iter_mut().zip(&o.phi_w) {
            add3(a, b);
        }
        for (a, b) in self.phi_m.iter_mut().zip(&o.phi_m) {
            add4(a, b);
        }
        for (a, b) in self.hist.iter_mut().zip(&o.hist) {
            add3(a, b);
        }
        for (a, b) in self.hist_sq.iter_mut().zip(&o.hist_sq) {
            *a += b;
        }
    }
}

/// a += b per channel (the one addition every reduction of tallies uses).
#[inline]
pub fn add3(a: &mut [f64; 3], b: &[f64; 3]) {
    for c in 0..3 {
        a[c] += b[c];
    }
}

/// a += b per component.
#[inline]
pub fn add4(a: &mut [f64; 4], b: &[f64; 4]) {
    for c in 0..4 {
        a[c] += b[c];
    }
}

/// Paths between two progress reports inside a batch.
const PROGRESS_STRIDE: u64 = 1 << 16;

fn run_batch(
    scene: &Scene,
    cfg: &McConfig,
    theta_bits: u64,
    range: core::ops::Range<u64>,
    progress: &(dyn Fn(u64) + Sync),
) -> Tally {
    let (kk, ll) = (cfg.bins_theta_o, cfg.bins_phi);
    let mut t = Tally::new(kk, ll);
    let mut since = 0u64;
    for i in range {
        let mut rng = PathRng::new(cfg.seed, theta_bits, i);
        // h ~ U[−1, 1) (docs/theory.md §3.1).
        let h = 2.0 * rng.uniform() - 1.0;
        let o = trace(scene, h, &mut rng);
        for c in 0..3 {
            t.lost[c] += o.lost[c];
        }
        if let Some((cause, w)) = o.terminated {
            for (a, x) in t.lost_by_cause[cause as usize].iter_mut().zip(w) {
                *a += x;
            }
        }
        if let Some((p, wo)) = o.exit {
            let l = Lobe::from_segments(p).index();
            let wbar = (o.w[0] + o.w[1] + o.w[2]) * (1.0 / 3.0);
            let s = wo.2.clamp(-1.0, 1.0);
            let phi = libm::atan2(wo.1, wo.0).abs();
            let (kb, jb) = bin_index(s, phi, kk, ll);
            let pi = l * ll + jb;
            let hi = (l * kk + kb) * ll + jb;
            for c in 0..3 {
                t.albedo[l][c] += o.w[c];
                t.phi_w[pi][c] += o.w[c];
                t.hist[hi][c] += o.w[c];
            }
            let m = &mut t.phi_m[pi];
            m[0] += wbar;
            m[1] += wbar * wbar;
            m[2] += wbar * s;
            m[3] += wbar * s * s;
            t.hist_sq[hi] += wbar * wbar;
        }
        since += 1;
        if since == PROGRESS_STRIDE {
            progress(since);
            since = 0;
        }
    }
    if since > 0 {
        progress(since);
    }
    t
}

/// Batch-means standard error of a mean over unequal batches: the batch totals X_b over n_b
/// paths, N = Σ n_b. se² = B/(B−1) · Σ (X_b − n_b X/N)² / N².
fn batch_stderr(totals: &[f64], sizes: &[u64]) -> f64 {
    let n: f64 = sizes.iter().map(|&s| s as f64).sum();
    let x: f64 = totals.iter().sum();
    let b = totals.len() as f64;
    let ss: f64 = totals
        .iter()
        .zip(sizes)
        .map(|(&xb, &nb)| {
            let d = xb - nb as f64 * x / n;
            d * d
        })
        .sum();
    (b / (b - 1.0) * ss).sqrt() / n
}

/// Path index bounds of the [`BATCHES`] batches of a run of `paths` paths: batch b holds the
/// paths [bounds\[b\], bounds\[b + 1\]), b_k = ⌊N k / B⌋.
pub fn batch_bounds(paths: u64) -> Vec<u64> {
    (0..=BATCHES as u64)
        .map(|b| ((paths as u128 * b as u128) / BATCHES as u128) as u64)
        .collect()
}

/// One validated configuration ready to run batch by batch: [`simulate`] runs every batch and
/// reduces them in batch order; the baker's sharded bakes run some batches here and reduce
/// them elsewhere, in the same order, with [`Tally::add`].
pub struct Simulation {
    cfg: McConfig,
    scene: Scene,
    theta_bits: u64,
    bounds: Vec<u64>,
}

impl Simulation {
    /// Validate `cfg` and set up its scene and batches.
    pub fn new(cfg: &McConfig) -> Result<Simulation, McError> {
        cfg.validate()?;
        let p = &cfg.params;
        let scene = Scene {
            projection: cfg.projection,
            scattering: cfg.scattering,
            ..Scene::new(p.eta, p.beta, p.alpha, p.sigma_a.0, cfg.theta_i)
        };
        Ok(Simulation {
            cfg: *cfg,
            scene,
            theta_bits: cfg.theta_i.to_bits(),
            bounds: batch_bounds(cfg.paths),
        })
    }

    /// The sums of batch `b` (< [`BATCHES`]), in path order. `progress` as in [`simulate`].
    pub fn batch(&self, b: usize, progress: &(dyn Fn(u64) + Sync)) -> Tally {
        run_batch(
            &self.scene,
            &self.cfg,
            self.theta_bits,
            self.bounds[b]..self.bounds[b + 1],
            progress,
        )
    }

    /// Paths of every batch.
    pub fn batch_sizes(&self) -> Vec<u64> {
        self.bounds.windows(2).map(|w| w[1] - w[0]).collect()
    }

    /// The result from the sums of all batches (`total`, reduced in batch order) and the
    /// per-batch lobe and lost totals `per_batch[b] = [albedo_R, albedo_TT, albedo_TRT,
    /// albedo_res, lost]` (for the batch-means standard errors).
    pub fn result(&self, total: &Tally, per_batch: &[[[f64; 3]; 5]]) -> McResult {
        let cfg = &self.cfg;
        let sizes = self.batch_sizes();
        let (kk, ll) = (cfg.bins_theta_o, cfg.bins_phi);
        let nf = cfg.paths as f64;
        let stderr_of = |idx: usize, c: usize| {
            let v: Vec<f64> = per_batch.iter().map(|r| r[idx][c]).collect();
            batch_stderr(&v, &sizes)
        };
        let mut lobes = [LobeAlbedo::default(); 4];
        for (li, lobe) in lobes.iter_mut().enumerate() {
            for c in 0..3 {
                lobe.albedo[c] = total.albedo[li][c] / nf;
                lobe.stderr[c] = stderr_of(li, c);
            }
        }
        let lost = total.lost.map(|x| x / nf);
        let lost_stderr = [stderr_of(4, 0), stderr_of(4, 1), stderr_of(4, 2)];
        let omega = bin_solid_angle(kk, ll);
        let hist_stderr: [Vec<f64>; 4] = core::array::from_fn(|l| {
            let range = l * kk * ll..(l + 1) * kk * ll;
            total.hist[range.clone()]
                .iter()
                .zip(&total.hist_sq[range])
                .map(|(w, &sq)| mean_se((w[0] + w[1] + w[2]) / 3.0, sq, nf) / omega)
                .collect()
        });
        McResult {
            config: *cfg,
            lobes,
            lost,
            lost_stderr,
            lost_by_cause: total.lost_by_cause.map(|x| x.map(|v| v / nf)),
            phi: phi_bins(&total.phi_w, &total.phi_m, ll, nf),
            hist: hist_values(&total.hist, kk, ll, nf),
            hist_stderr,
        }
    }
}

/// Standard error of a mean of N i.i.d. values from their sum and sum of squares:
/// √((⟨x²⟩ − ⟨x⟩²)/N).
fn mean_se(sum: f64, sum_sq: f64, nf: f64) -> f64 {
    ((sum_sq / nf - (sum / nf).powi(2)).max(0.0) / nf).sqrt()
}

/// Solid angle of a folded histogram bin, Ω_B = 2 · (2/K) · (π/L) (docs/theory.md §3.5).
fn bin_solid_angle(kk: usize, ll: usize) -> f64 {
    2.0 * (2.0 / kk as f64) * (core::f64::consts::PI / ll as f64)
}

/// The per-lobe φ bins from the φ sums of a run of `nf` paths (layout of [`Tally::phi_w`] and
/// [`Tally::phi_m`], `ll` bins per lobe).
pub fn phi_bins(phi_w: &[[f64; 3]], phi_m: &[[f64; 4]], ll: usize, nf: f64) -> [Vec<PhiBin>; 4] {
    let pi = core::f64::consts::PI;
    core::array::from_fn(|l| {
        (0..ll)
            .map(|j| {
                let w = phi_w[l * ll + j];
                let m = phi_m[l * ll + j];
                let nonempty = m[0] > 0.0;
                PhiBin {
                    phi_lo: pi * j as f64 / ll as f64,
                    phi_hi: pi * (j + 1) as f64 / ll as f64,
                    weight_rgb: w.map(|x| x / nf),
                    weight: m[0] / nf,
                    weight_stderr: mean_se(m[0], m[1], nf),
                    mean_sin: nonempty.then(|| m[2] / m[0]),
                    mean_sin2: nonempty.then(|| m[3] / m[0]),
                }
            })
            .collect()
    })
}

/// Per lobe, S = (1/N) Σ w / Ω_B per (sin θo, φ) bin (docs/theory.md §3.5), from the histogram
/// sums of a run of `nf` paths (layout of [`Tally::hist`]).
pub fn hist_values(hist: &[[f64; 3]], kk: usize, ll: usize, nf: f64) -> [Vec<[f64; 3]>; 4] {
    let omega = bin_solid_angle(kk, ll);
    core::array::from_fn(|l| {
        hist[l * kk * ll..(l + 1) * kk * ll]
            .iter()
            .map(|w| w.map(|x| x / (nf * omega)))
            .collect()
    })
}

/// Run the simulation on the current rayon pool. `progress` is called with counts of
/// completed paths (from worker threads; their sum reaches `paths`).
///
/// The result is bit-identical for every thread count: path i always draws the same random
/// numbers, each batch is summed in path order by one task, and the batches are summed in
/// batch order (they are processed in waves of at most one batch per thread, which bounds
/// memory without changing that order).
pub fn simulate(cfg: &McConfig, progress: &(dyn Fn(u64) + Sync)) -> Result<McResult, McError> {
    let sim = Simulation::new(cfg)?;
    let (kk, ll) = (cfg.bins_theta_o, cfg.bins_phi);
    let mut total = Tally::new(kk, ll);
    // Per-batch totals for the standard errors: 4 lobes + lost, RGB.
    let mut per_batch: Vec<[[f64; 3]; 5]> = Vec::with_capacity(BATCHES);
    let wave = rayon::current_num_threads().max(1);
    let ids: Vec<usize> = (0..BATCHES).collect();
    for group in ids.chunks(wave) {
        let tallies: Vec<Tally> = group.par_iter().map(|&b| sim.batch(b, progress)).collect();
        for t in &tallies {
            total.add(t);
            let mut row = [[0.0; 3]; 5];
            row[..4].copy_from_slice(&t.albedo);
            row[4] = t.lost;
            per_batch.push(row);
        }
    }
    Ok(sim.result(&total, &per_batch))
}
