//! Stress checks of baked tables through the runtime (f32).
// `!(x <= tol)` is deliberate throughout: it is true for NaN, which must count as a failure.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use fiberlut::{Material, Query};

use super::*;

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

pub(super) fn check_table_point_at(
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

pub(super) fn check_table_sample_at(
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

pub(super) fn check_table_albedo_at(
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
