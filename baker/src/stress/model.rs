//! Stress checks of the analytic models (f64).
// `!(x <= tol)` is deliberate throughout: it is true for NaN, which must count as a failure.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use fiberlut::{Angles, Rgb};

use crate::model::FiberModel;

use super::*;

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

pub(super) fn check_model_point_at(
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

pub(super) fn check_model_albedo_at(
    model: &dyn FiberModel,
    theta_i: f64,
    r: &mut StressReport,
    order: u64,
) {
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

pub(super) fn check_albedo_total(r: &mut StressReport, at: &At, total: [f64; 3]) {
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
