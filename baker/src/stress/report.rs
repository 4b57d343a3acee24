//! What the stress checks found: cases, counts and the helpers that record them.
// `!(x <= tol)` is deliberate throughout: it is true for NaN, which must count as a failure.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use std::collections::BTreeMap;

use serde::Serialize;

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

    pub(super) fn fail(&mut self, order: u64, case: Case) {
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

    pub(super) fn keep_worst(&mut self, order: u64, case: Case) {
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

pub(super) fn deg(x: f64) -> f64 {
    x.to_degrees()
}

/// Where a check happened, for its [`Case`].
#[derive(Clone, Copy, Debug)]
pub(super) struct At {
    pub(super) order: u64,
    pub(super) theta_i: f64,
    pub(super) theta_o: Option<f64>,
    pub(super) phi: Option<f64>,
    pub(super) u: Option<[f32; 3]>,
}

impl At {
    /// At θi alone (radians), for the `order`-th check.
    pub(super) fn new(order: u64, theta_i: f64) -> At {
        At {
            order,
            theta_i,
            theta_o: None,
            phi: None,
            u: None,
        }
    }
    pub(super) fn case(&self, kind: &'static str, error: f64, detail: String) -> Case {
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
pub(super) fn check_number(
    r: &mut StressReport,
    at: &At,
    what: &str,
    x: f64,
    nonneg: bool,
) -> bool {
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

pub(super) fn check_rgb(r: &mut StressReport, at: &At, what: &str, c: [f64; 3]) -> bool {
    let mut ok = true;
    for (k, x) in c.into_iter().enumerate() {
        ok &= check_number(r, at, &format!("{what}[{k}]"), x, true);
    }
    ok
}

/// |a − b| / max(|a|, |b|), 0 when both are 0.
pub(super) fn rel(a: f64, b: f64) -> f64 {
    let m = a.abs().max(b.abs());
    if m == 0.0 {
        0.0
    } else {
        (a - b).abs() / m
    }
}

pub(super) fn rel_rgb(a: [f64; 3], b: [f64; 3]) -> f64 {
    // Relative to the largest channel, so a channel near zero does not dominate.
    let m = a.iter().chain(&b).fold(0.0f64, |m, x| m.max(x.abs()));
    if m == 0.0 {
        return 0.0;
    }
    (0..3).map(|k| (a[k] - b[k]).abs() / m).fold(0.0, f64::max)
}

pub(super) const LOBE_NAMES: [&str; 4] = ["r", "tt", "trt", "res"];
