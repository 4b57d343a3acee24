//! Stress checks (issue 7): the properties every analytic model and every baked table must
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

use std::collections::BTreeMap;

use fiberlut::{Angles, Material, Query, Rgb};
use rayon::prelude::*;
use serde::Serialize;

use crate::model::FiberModel;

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

/// The largest f64 below positive `x`.
fn below(x: f64) -> f64 {
    f64::from_bits(x.to_bits() - 1)
}

/// Exact-boundary longitudinal angles, radians: ±π/2, one ulp inside each, 0.
pub fn theta_extremes() -> [f64; 5] {
    [-HALF_PI, -below(HALF_PI), 0.0, below(HALF_PI), HALF_PI]
}

/// Exact-boundary relative azimuths, radians: 0, −0, ±π, one ulp inside ±π.
pub fn phi_extremes() -> [f64; 6] {
    [0.0, -0.0, PI, -PI, below(PI), -below(PI)]
}

/// The same angles rounded to f32, plus the f32 one-ulp-inside values (the f32 nearest π/2
/// lies above π/2, so rounding alone does not give a value inside the domain).
fn f32_extremes(x: &[f64]) -> Vec<f32> {
    let mut v: Vec<f32> = Vec::new();
    for &a in x {
        let f = a as f32;
        for g in [f, if f != 0.0 { f32_inside(f) } else { f }] {
            if !v.iter().any(|&w| w.to_bits() == g.to_bits()) {
                v.push(g);
            }
        }
    }
    v
}

/// The f32 one ulp closer to zero than `x` (x ≠ 0).
fn f32_inside(x: f32) -> f32 {
    f32::from_bits(x.to_bits() - 1)
}

/// Exact-boundary uniform numbers for the sampler: 0, 1 − ulp, 1 (the sampler documents
/// [0, 1) and must clamp 1).
pub const U_EXTREMES: [f32; 3] = [0.0, 1.0 - f32::EPSILON / 2.0, 1.0];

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

/// One failing (or, for mismatches, worst) case, angles in degrees.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Case {
    /// Which property: `nan`, `inf`, `negative`, `pdf_zero`, `pdf_mismatch`, `symmetry`,
    /// `albedo`, `sample_failed`.
    pub kind: &'static str,
    pub theta_i: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub theta_o: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub phi: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub u: Option<[f32; 3]>,
    /// Size of the violation (relative error, excess albedo, or the offending value).
    pub error: f64,
    /// What was wrong, in words.
    pub detail: String,
}

/// Counts of every property violation, and the worst case of each kind.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct StressReport {
    pub evaluations: u64,
    pub samples: u64,
    pub albedos: u64,
    pub nan: u64,
    pub inf: u64,
    pub negative: u64,
    /// Value > 0 but pdf = 0.
    pub pdf_zero: u64,
    /// A sample whose value, pdf or weight is not reproduced.
    pub pdf_mismatch: u64,
    pub symmetry: u64,
    /// Albedo above 1 + ALBEDO_TOLERANCE.
    pub albedo: u64,
    /// No sample although the albedo is positive.
    pub sample_failed: u64,
    /// Largest relative error of a sample's value, pdf or weight reproduction seen (pass or
    /// fail).
    pub max_sample_error: f64,
    /// Largest albedo channel seen.
    pub max_albedo: f64,
    /// Largest relative φ-symmetry error seen (pass or fail).
    pub max_symmetry_error: f64,
    /// The worst case of each failing kind.
    #[serde(skip)]
    worst_by_kind: BTreeMap<&'static str, (u64, Case)>,
    pub worst: Vec<Case>,
}

impl StressReport {
    /// Total property violations.
    pub fn failures(&self) -> u64 {
        self.nan
            + self.inf
            + self.negative
            + self.pdf_zero
            + self.pdf_mismatch
            + self.symmetry
            + self.albedo
            + self.sample_failed
    }

    fn fail(&mut self, order: u64, case: Case) {
        let counter = match case.kind {
            "nan" => &mut self.nan,
            "inf" => &mut self.inf,
            "negative" => &mut self.negative,
            "pdf_zero" => &mut self.pdf_zero,
            "pdf_mismatch" => &mut self.pdf_mismatch,
            "symmetry" => &mut self.symmetry,
            "albedo" => &mut self.albedo,
            _ => &mut self.sample_failed,
        };
        *counter += 1;
        self.keep_worst(order, case);
    }

    fn keep_worst(&mut self, order: u64, case: Case) {
        let replace = match self.worst_by_kind.get(case.kind) {
            None => true,
            // Larger error wins; at equal error the earlier point (deterministic).
            Some((o, c)) => case.error > c.error || (case.error == c.error && order < *o),
        };
        if replace {
            self.worst_by_kind.insert(case.kind, (order, case));
        }
        self.worst = self
            .worst_by_kind
            .values()
            .map(|(_, c)| c.clone())
            .collect();
    }

    /// Add another report's counts (a later chunk).
    pub fn merge(&mut self, o: StressReport) {
        self.evaluations += o.evaluations;
        self.samples += o.samples;
        self.albedos += o.albedos;
        self.nan += o.nan;
        self.inf += o.inf;
        self.negative += o.negative;
        self.pdf_zero += o.pdf_zero;
        self.pdf_mismatch += o.pdf_mismatch;
        self.symmetry += o.symmetry;
        self.albedo += o.albedo;
        self.sample_failed += o.sample_failed;
        self.max_sample_error = self.max_sample_error.max(o.max_sample_error);
        self.max_albedo = self.max_albedo.max(o.max_albedo);
        self.max_symmetry_error = self.max_symmetry_error.max(o.max_symmetry_error);
        for (_, (order, c)) in o.worst_by_kind {
            self.keep_worst(order, c);
        }
    }

    /// One line per failing kind, for messages.
    pub fn summary(&self) -> String {
        let mut s = format!(
            "{} evaluations, {} samples, {} albedos: {} failures (nan {}, inf {}, negative {}, \
             pdf_zero {}, pdf_mismatch {}, symmetry {}, albedo {}, sample_failed {}); \
             max sample error {:.3e}, max symmetry error {:.3e}, max albedo {:.6}",
            self.evaluations,
            self.samples,
            self.albedos,
            self.failures(),
            self.nan,
            self.inf,
            self.negative,
            self.pdf_zero,
            self.pdf_mismatch,
            self.symmetry,
            self.albedo,
            self.sample_failed,
            self.max_sample_error,
            self.max_symmetry_error,
            self.max_albedo
        );
        for c in &self.worst {
            s.push_str(&format!("\n  worst {}: {}", c.kind, c.detail));
        }
        s
    }
}

fn deg(x: f64) -> f64 {
    x.to_degrees()
}

/// Where a check happened, for its [`Case`].
#[derive(Clone, Copy, Debug)]
struct At {
    order: u64,
    theta_i: f64,
    theta_o: Option<f64>,
    phi: Option<f64>,
    u: Option<[f32; 3]>,
}

impl At {
    fn case(&self, kind: &'static str, error: f64, detail: String) -> Case {
        Case {
            kind,
            theta_i: deg(self.theta_i),
            theta_o: self.theta_o.map(deg),
            phi: self.phi.map(deg),
            u: self.u,
            error,
            detail: format!(
                "{detail} at theta_i = {}°{}{}{}",
                deg(self.theta_i),
                self.theta_o
                    .map_or(String::new(), |t| format!(", theta_o = {}°", deg(t))),
                self.phi
                    .map_or(String::new(), |p| format!(", phi = {}°", deg(p))),
                self.u.map_or(String::new(), |u| format!(", u = {u:?}")),
            ),
        }
    }
}

/// Check one number: finite and (when `nonneg`) not negative.
fn check_number(r: &mut StressReport, at: &At, what: &str, x: f64, nonneg: bool) -> bool {
    if x.is_nan() {
        r.fail(at.order, at.case("nan", 1.0, format!("{what} is NaN")));
        false
    } else if x.is_infinite() {
        r.fail(at.order, at.case("inf", 1.0, format!("{what} is {x}")));
        false
    } else if nonneg && x < 0.0 {
        r.fail(at.order, at.case("negative", -x, format!("{what} = {x:e}")));
        false
    } else {
        true
    }
}

fn check_rgb(r: &mut StressReport, at: &At, what: &str, c: [f64; 3]) -> bool {
    let mut ok = true;
    for (k, x) in c.into_iter().enumerate() {
        ok &= check_number(r, at, &format!("{what}[{k}]"), x, true);
    }
    ok
}

fn rgb64(c: Rgb) -> [f64; 3] {
    c.0.map(f64::from)
}

/// |a − b| / max(|a|, |b|), 0 when both are 0.
fn rel(a: f64, b: f64) -> f64 {
    let m = a.abs().max(b.abs());
    if m == 0.0 {
        0.0
    } else {
        (a - b).abs() / m
    }
}

fn rel_rgb(a: [f64; 3], b: [f64; 3]) -> f64 {
    // Relative to the largest channel, so a channel near zero does not dominate.
    let m = a.iter().chain(&b).fold(0.0f64, |m, x| m.max(x.abs()));
    if m == 0.0 {
        return 0.0;
    }
    (0..3).map(|k| (a[k] - b[k]).abs() / m).fold(0.0, f64::max)
}

const LOBE_NAMES: [&str; 4] = ["r", "tt", "trt", "res"];

// ---------------------------------------------------------------------------------------
// Analytic models (f64).

/// Check an analytic model at one (θi, θo, φ): finite non-negative lobe values, finite cones
/// and non-negative variances, and φ symmetry. The model's own lobe-form parameters too
/// where it has them.
pub fn check_model_point(
    model: &dyn FiberModel,
    theta_i: f64,
    theta_o: f64,
    phi: f64,
    r: &mut StressReport,
) {
    check_model_point_at(model, theta_i, theta_o, phi, r, 0)
}

fn check_model_point_at(
    model: &dyn FiberModel,
    theta_i: f64,
    theta_o: f64,
    phi: f64,
    r: &mut StressReport,
    order: u64,
) {
    let at = At {
        order,
        theta_i,
        theta_o: Some(theta_o),
        phi: Some(phi),
        u: None,
    };
    let a = Angles {
        theta_i,
        theta_o,
        phi,
    };
    let s = model.eval(&a);
    r.evaluations += 1;
    let mut ok = true;
    for (l, name) in s.lobes.iter().zip(LOBE_NAMES) {
        ok &= check_rgb(r, &at, &format!("S_{name}"), l.value.0);
        if let Some(c) = l.cone {
            ok &= check_number(r, &at, &format!("cone_{name}"), c, false);
        }
        if let Some(v) = l.variance {
            ok &= check_number(r, &at, &format!("variance_{name}"), v, true);
        }
    }
    if let Some(lp) = model.lobe_params(theta_i, phi) {
        for (l, name) in lp.iter().zip(LOBE_NAMES) {
            ok &= check_rgb(r, &at, &format!("N_{name}"), l.n.0);
            ok &= check_number(r, &at, &format!("lobe-form cone_{name}"), l.cone, false);
            ok &= check_number(r, &at, &format!("lobe-form v_{name}"), l.v, true);
        }
    }
    if ok {
        let m = model.eval(&Angles { phi: -phi, ..a });
        let e = rel_rgb(s.total().0, m.total().0);
        r.max_symmetry_error = r.max_symmetry_error.max(e);
        if !(e <= SYMMETRY_TOLERANCE) {
            r.fail(
                order,
                at.case(
                    "symmetry",
                    e,
                    format!(
                        "S(phi) = {:?} but S(-phi) = {:?} (relative difference {e:.3e})",
                        s.total().0,
                        m.total().0
                    ),
                ),
            );
        }
    }
}

/// Check an analytic model's directional albedo at θi: finite, non-negative, ≤ 1 + tolerance.
pub fn check_model_albedo(model: &dyn FiberModel, theta_i: f64, r: &mut StressReport) {
    check_model_albedo_at(model, theta_i, r, 0)
}

fn check_model_albedo_at(model: &dyn FiberModel, theta_i: f64, r: &mut StressReport, order: u64) {
    let at = At {
        order,
        theta_i,
        theta_o: None,
        phi: None,
        u: None,
    };
    let a = model.albedo(theta_i);
    r.albedos += 1;
    let mut ok = true;
    for (l, name) in a.iter().zip(LOBE_NAMES) {
        ok &= check_rgb(r, &at, &format!("albedo_{name}"), l.0);
    }
    if ok {
        let total = a.iter().fold(Rgb::<f64>::zero(), |s, x| s + *x).0;
        check_albedo_total(r, &at, total);
    }
}

fn check_albedo_total(r: &mut StressReport, at: &At, total: [f64; 3]) {
    let m = total.iter().fold(0.0f64, |m, &x| m.max(x));
    r.max_albedo = r.max_albedo.max(m);
    if m > 1.0 + ALBEDO_TOLERANCE {
        r.fail(
            at.order,
            at.case(
                "albedo",
                m - 1.0,
                format!("directional albedo {total:?} exceeds 1"),
            ),
        );
    }
}

// ---------------------------------------------------------------------------------------
// Baked tables (the runtime, f32).

/// Check a table at one (θi, θo, φ): finite non-negative values and pdf, pdf > 0 where the
/// value is, φ symmetry.
pub fn check_table_point(
    mat: &Material,
    q: &Query,
    theta_i: f32,
    theta_o: f32,
    phi: f32,
    r: &mut StressReport,
) {
    check_table_point_at(mat, q, theta_i, theta_o, phi, r, 0)
}

fn check_table_point_at(
    mat: &Material,
    q: &Query,
    theta_i: f32,
    theta_o: f32,
    phi: f32,
    r: &mut StressReport,
    order: u64,
) {
    let at = At {
        order,
        theta_i: theta_i as f64,
        theta_o: Some(theta_o as f64),
        phi: Some(phi as f64),
        u: None,
    };
    let e = mat.eval(q, theta_i, theta_o, phi);
    let pdf = mat.pdf(q, theta_i, theta_o, phi);
    r.evaluations += 1;
    let mut ok = true;
    for (l, name) in e.lobes.iter().zip(LOBE_NAMES) {
        ok &= check_rgb(r, &at, &format!("S_{name}"), rgb64(*l));
    }
    ok &= check_rgb(r, &at, "S_isotropic", rgb64(e.isotropic));
    ok &= check_rgb(r, &at, "S_total", rgb64(e.total));
    ok &= check_number(r, &at, "pdf", pdf as f64, true);
    if !ok {
        return;
    }
    if e.total.mean() > 0.0 && !(pdf > 0.0) {
        r.fail(
            order,
            at.case(
                "pdf_zero",
                e.total.mean() as f64,
                format!("S = {:?} > 0 but pdf = {pdf}", e.total.0),
            ),
        );
    }
    let m = mat.eval(q, theta_i, theta_o, -phi);
    let err = rel_rgb(rgb64(e.total), rgb64(m.total));
    r.max_symmetry_error = r.max_symmetry_error.max(err);
    if !(err <= SAMPLE_TOLERANCE) {
        r.fail(
            order,
            at.case(
                "symmetry",
                err,
                format!("S(phi) = {:?} but S(-phi) = {:?}", e.total.0, m.total.0),
            ),
        );
    }
}

/// Check one sample of a table at θi: a finite direction in the domain with a positive pdf,
/// whose value and pdf `eval` and `pdf` reproduce and whose weight's mean is the mean albedo.
/// A missing sample is a failure when the albedo is positive.
pub fn check_table_sample(
    mat: &Material,
    q: &Query,
    theta_i: f32,
    u: [f32; 3],
    r: &mut StressReport,
) {
    check_table_sample_at(mat, q, theta_i, u, r, 0)
}

fn check_table_sample_at(
    mat: &Material,
    q: &Query,
    theta_i: f32,
    u: [f32; 3],
    r: &mut StressReport,
    order: u64,
) {
    let mut at = At {
        order,
        theta_i: theta_i as f64,
        theta_o: None,
        phi: None,
        u: Some(u),
    };
    r.samples += 1;
    let albedo = mat.albedo(q, theta_i).total;
    let Some(s) = mat.sample(q, theta_i, u) else {
        if albedo.mean() > 0.0 {
            r.fail(
                order,
                at.case(
                    "sample_failed",
                    albedo.mean() as f64,
                    format!("no sample although the albedo is {:?}", albedo.0),
                ),
            );
        }
        return;
    };
    at.theta_o = Some(s.theta_o as f64);
    at.phi = Some(s.phi as f64);
    let mut ok = check_number(r, &at, "sample theta_o", s.theta_o as f64, false);
    ok &= check_number(r, &at, "sample phi", s.phi as f64, false);
    ok &= check_number(r, &at, "sample pdf", s.pdf as f64, true);
    ok &= check_rgb(r, &at, "sample value", rgb64(s.value));
    ok &= check_rgb(r, &at, "sample weight", rgb64(s.weight));
    if !ok {
        return;
    }
    let mut bad = Vec::new();
    if s.theta_o.abs() > HALF_PI as f32 || s.phi.abs() > PI as f32 {
        bad.push(format!(
            "sample direction theta_o = {}, phi = {} (radians) is outside the domain",
            s.theta_o, s.phi
        ));
    }
    if !(s.pdf > 0.0) {
        bad.push(format!("sample pdf is {}", s.pdf));
    }
    let e = mat.eval(q, theta_i, s.theta_o, s.phi).total;
    let pdf = mat.pdf(q, theta_i, s.theta_o, s.phi);
    let e_value = rel_rgb(rgb64(e), rgb64(s.value));
    let e_pdf = rel(pdf as f64, s.pdf as f64);
    let e_weight = rel(s.weight.mean() as f64, albedo.mean() as f64);
    let worst = e_value.max(e_pdf).max(e_weight);
    r.max_sample_error = r.max_sample_error.max(worst);
    if !(worst <= SAMPLE_TOLERANCE) {
        bad.push(format!(
            "sample value {:?}, pdf {}, weight mean {} but eval {:?}, pdf {}, albedo mean {} \
             (relative errors {e_value:.2e}, {e_pdf:.2e}, {e_weight:.2e})",
            s.value.0,
            s.pdf,
            s.weight.mean(),
            e.0,
            pdf,
            albedo.mean()
        ));
    }
    if !bad.is_empty() {
        r.fail(
            order,
            at.case("pdf_mismatch", worst.max(1e-300), bad.join("; ")),
        );
    }
}

/// Check a table's directional albedo at θi.
pub fn check_table_albedo(mat: &Material, q: &Query, theta_i: f32, r: &mut StressReport) {
    check_table_albedo_at(mat, q, theta_i, r, 0)
}

fn check_table_albedo_at(
    mat: &Material,
    q: &Query,
    theta_i: f32,
    r: &mut StressReport,
    order: u64,
) {
    let at = At {
        order,
        theta_i: theta_i as f64,
        theta_o: None,
        phi: None,
        u: None,
    };
    let a = mat.albedo(q, theta_i);
    r.albedos += 1;
    let mut ok = true;
    for (l, name) in a.lobes.iter().zip(LOBE_NAMES) {
        ok &= check_rgb(r, &at, &format!("albedo_{name}"), rgb64(*l));
    }
    ok &= check_rgb(r, &at, "albedo_total", rgb64(a.total));
    if ok {
        check_albedo_total(r, &at, rgb64(a.total));
    }
}

// ---------------------------------------------------------------------------------------
// Drivers.

/// Point k's random coordinates: each an extreme with probability ¼, else uniform.
struct Draw {
    state: u64,
}

impl Draw {
    fn new(seed: u64, k: u64) -> Draw {
        // Decorrelate neighbouring indices: the SplitMix64 increment applied k times is not
        // enough on its own (consecutive states would overlap), so mix (seed, k) first.
        let mut s = seed ^ 0x5851_F42D_4C95_7F2D;
        let mut mix = |x: u64| {
            s = (s ^ x).wrapping_mul(0x9E37_79B9_7F4A_7C15);
            s ^= s >> 29;
        };
        mix(k);
        mix(k.rotate_left(32));
        Draw { state: s }
    }
    fn uniform(&mut self) -> f64 {
        crate::bake::verify::uniform(&mut self.state)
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
    let q = Query {
        params,
        lod: fiberlut::Lod::FULL,
    };
    let th = f32_extremes(&theta_extremes());
    let ph = f32_extremes(&phi_extremes());
    // Exhaustive extremes: every (θi, θo, φ) triple, every u triple at every θi.
    let mut r = StressReport::default();
    let mut order = 0u64;
    for &ti in &th {
        check_table_albedo_at(mat, &q, ti, &mut r, order);
        for &to in &th {
            for &p in &ph {
                check_table_point_at(mat, &q, ti, to, p, &mut r, order);
                order += 1;
            }
        }
        for &u0 in &U_EXTREMES {
            for &u1 in &U_EXTREMES {
                for &u2 in &U_EXTREMES {
                    check_table_sample_at(mat, &q, ti, [u0, u1, u2], &mut r, order);
                    order += 1;
                }
            }
        }
    }
    let base = order;
    let hp = HALF_PI as f32;
    let random = run_chunks(opts.count, |a, b| {
        let mut r = StressReport::default();
        for k in a..b {
            let mut d = Draw::new(opts.seed, k);
            let ti = d.pick(&th, -HALF_PI, HALF_PI, |x| (x as f32).clamp(-hp, hp));
            let to = d.pick(&th, -HALF_PI, HALF_PI, |x| (x as f32).clamp(-hp, hp));
            let p = d.pick(&ph, -PI, PI, |x| x as f32);
            let u = [0; 3].map(|_| d.pick(&U_EXTREMES, 0.0, 1.0, |x| x as f32));
            check_table_point_at(mat, &q, ti, to, p, &mut r, base + k);
            check_table_sample_at(mat, &q, ti, u, &mut r, base + k);
            if k % ALBEDO_EVERY == 0 {
                check_table_albedo_at(mat, &q, ti, &mut r, base + k);
            }
        }
        r
    });
    r.merge(random);
    r
}

/// Stress an analytic model (f64): values, lobe shapes, symmetry, albedo. Models have no
/// sampler; their samples are checked through baked tables.
pub fn stress_model(model: &dyn FiberModel, opts: &StressOptions) -> StressReport {
    let th = theta_extremes();
    let ph = phi_extremes();
    let mut r = StressReport::default();
    let mut order = 0u64;
    for &ti in &th {
        check_model_albedo_at(model, ti, &mut r, order);
        for &to in &th {
            for &p in &ph {
                check_model_point_at(model, ti, to, p, &mut r, order);
                order += 1;
            }
        }
    }
    let base = order;
    let random = run_chunks(opts.count, |a, b| {
        let mut r = StressReport::default();
        for k in a..b {
            let mut d = Draw::new(opts.seed, k);
            let ti = d.pick(&th, -HALF_PI, HALF_PI, |x| x);
            let to = d.pick(&th, -HALF_PI, HALF_PI, |x| x);
            let p = d.pick(&ph, -PI, PI, |x| x);
            check_model_point_at(model, ti, to, p, &mut r, base + k);
            if k % MODEL_ALBEDO_EVERY == 0 {
                check_model_albedo_at(model, ti, &mut r, base + k);
            }
        }
        r
    });
    r.merge(random);
    r
}

pub use crate::bake::inline::{model_table, TableForm};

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
        let at = At {
            order: 0,
            theta_i: 0.5,
            theta_o: None,
            phi: None,
            u: None,
        };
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
                let at = At {
                    order: k,
                    theta_i: x,
                    theta_o: None,
                    phi: None,
                    u: None,
                };
                check_number(&mut r, &at, "x", if x < 0.01 { -x } else { x }, true);
            }
            r
        });
        let mut b = StressReport::default();
        for k in 0..3000 {
            let mut d = Draw::new(7, k);
            let x = d.uniform();
            let at = At {
                order: k,
                theta_i: x,
                theta_o: None,
                phi: None,
                u: None,
            };
            check_number(&mut b, &at, "x", if x < 0.01 { -x } else { x }, true);
        }
        assert!(a.negative > 0);
        assert_eq!(a, b);
    }
}
