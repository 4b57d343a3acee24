//! The stress checks of one point, one sample and one albedo, written once against
//! [`Scatter`]: f64 models and f32 tables alike, each in its own [`Precision`].

use fiberlut::Angles;

use crate::scatter::{Precision, Sampler, Scatter};

use super::*;

/// Check `s` at one (θi, θo, φ), radians: finite non-negative lobe values (and the
/// isotropic residual and total where the source reports them), finite cones and
/// non-negative variances, the source's lobe-form parameters where it has them, a finite
/// non-negative pdf that is > 0 where S is (sources with a sampler), and φ symmetry.
pub fn check_point(s: &dyn Scatter, a: Angles<f64>, r: &mut StressReport) {
    check_point_at(s, a, r, 0)
}

pub(super) fn check_point_at(s: &dyn Scatter, a: Angles<f64>, r: &mut StressReport, order: u64) {
    let p = s.precision();
    let at = At {
        theta_o: Some(a.theta_o),
        phi: Some(a.phi),
        ..At::new(order, a.theta_i)
    };
    let e = s.eval(&a);
    let pdf = s.sampler().map(|sm| sm.pdf(&a));
    r.evaluations += 1;
    let mut ok = true;
    for (l, name) in e.lobes.iter().zip(LOBE_NAMES) {
        ok &= check_rgb(r, &at, &format!("S_{name}"), l.value.0);
        if let Some(c) = l.cone {
            ok &= check_number(r, &at, &format!("cone_{name}"), c, false);
        }
        if let Some(v) = l.variance {
            ok &= check_number(r, &at, &format!("variance_{name}"), v, true);
        }
    }
    if let Some(iso) = e.isotropic {
        ok &= check_rgb(r, &at, "S_isotropic", iso.0);
        ok &= check_rgb(r, &at, "S_total", e.total.0);
    }
    if let Some(pdf) = pdf {
        ok &= check_number(r, &at, "pdf", pdf, true);
    }
    if let Some(lp) = s.lobe_params(a.theta_i, a.phi) {
        for (l, name) in lp.iter().zip(LOBE_NAMES) {
            ok &= check_rgb(r, &at, &format!("N_{name}"), l.n.0);
            ok &= check_number(r, &at, &format!("lobe-form cone_{name}"), l.cone, false);
            ok &= check_number(r, &at, &format!("lobe-form v_{name}"), l.v, true);
        }
    }
    if !ok {
        return;
    }
    let mean = p.mean(e.total);
    if let Some(pdf) = pdf.filter(|_| mean > 0.0) {
        if !(pdf > 0.0) {
            r.fail(
                order,
                at.case(
                    "pdf_zero",
                    mean,
                    format!("S = {} > 0 but pdf = {}", p.show(e.total), p.show_num(pdf)),
                ),
            );
        }
    }
    let m = s.eval(&Angles { phi: -a.phi, ..a });
    let err = rel_rgb(e.total.0, m.total.0);
    r.max_symmetry_error = r.max_symmetry_error.max(err);
    let tolerance = match p {
        Precision::F64 => SYMMETRY_TOLERANCE,
        Precision::F32 => SAMPLE_TOLERANCE,
    };
    if !(err <= tolerance) {
        r.fail(
            order,
            at.case(
                "symmetry",
                err,
                format!(
                    "S(phi) = {} but S(-phi) = {} (relative difference {err:.3e})",
                    p.show(e.total),
                    p.show(m.total)
                ),
            ),
        );
    }
}

/// Check one sample of `s` at θi (radians): a finite direction in the domain with a positive
/// pdf, whose value and pdf `eval` and `pdf` reproduce and whose weight's mean is the mean
/// albedo. A missing sample is a failure when the albedo is positive. Nothing to check (and
/// nothing counted) for a source without a sampler.
pub fn check_sample(s: &dyn Scatter, theta_i: f64, u: [f32; 3], r: &mut StressReport) {
    if let Some(sm) = s.sampler() {
        check_sample_at(s, sm, theta_i, u, r, 0)
    }
}

pub(super) fn check_sample_at(
    s: &dyn Scatter,
    sm: &dyn Sampler,
    theta_i: f64,
    u: [f32; 3],
    r: &mut StressReport,
    order: u64,
) {
    let p = s.precision();
    let mut at = At {
        u: Some(u),
        ..At::new(order, theta_i)
    };
    r.samples += 1;
    let albedo = s.albedo(theta_i).total;
    let albedo_mean = p.mean(albedo);
    let Some(x) = sm.sample(theta_i, u) else {
        if albedo_mean > 0.0 {
            r.fail(
                order,
                at.case(
                    "sample_failed",
                    albedo_mean,
                    format!("no sample although the albedo is {}", p.show(albedo)),
                ),
            );
        }
        return;
    };
    at.theta_o = Some(x.theta_o);
    at.phi = Some(x.phi);
    let mut ok = check_number(r, &at, "sample theta_o", x.theta_o, false);
    ok &= check_number(r, &at, "sample phi", x.phi, false);
    ok &= check_number(r, &at, "sample pdf", x.pdf, true);
    ok &= check_rgb(r, &at, "sample value", x.value.0);
    ok &= check_rgb(r, &at, "sample weight", x.weight.0);
    if !ok {
        return;
    }
    let mut bad = Vec::new();
    if x.theta_o.abs() > p.round(HALF_PI) || x.phi.abs() > p.round(PI) {
        bad.push(format!(
            "sample direction theta_o = {}, phi = {} (radians) is outside the domain",
            p.show_num(x.theta_o),
            p.show_num(x.phi)
        ));
    }
    if !(x.pdf > 0.0) {
        bad.push(format!("sample pdf is {}", p.show_num(x.pdf)));
    }
    let a = Angles {
        theta_i,
        theta_o: x.theta_o,
        phi: x.phi,
    };
    let e = s.eval(&a).total;
    let pdf = sm.pdf(&a);
    let weight_mean = p.mean(x.weight);
    let e_value = rel_rgb(e.0, x.value.0);
    let e_pdf = rel(pdf, x.pdf);
    let e_weight = rel(weight_mean, albedo_mean);
    let worst = e_value.max(e_pdf).max(e_weight);
    r.max_sample_error = r.max_sample_error.max(worst);
    if !(worst <= SAMPLE_TOLERANCE) {
        bad.push(format!(
            "sample value {}, pdf {}, weight mean {} but eval {}, pdf {}, albedo mean {} \
             (relative errors {e_value:.2e}, {e_pdf:.2e}, {e_weight:.2e})",
            p.show(x.value),
            p.show_num(x.pdf),
            p.show_num(weight_mean),
            p.show(e),
            p.show_num(pdf),
            p.show_num(albedo_mean)
        ));
    }
    if !bad.is_empty() {
        r.fail(
            order,
            at.case("pdf_mismatch", worst.max(1e-300), bad.join("; ")),
        );
    }
}

/// Check the directional albedo of `s` at θi (radians): finite, non-negative, ≤ 1 +
/// [`ALBEDO_TOLERANCE`] per channel.
pub fn check_albedo(s: &dyn Scatter, theta_i: f64, r: &mut StressReport) {
    check_albedo_at(s, theta_i, r, 0)
}

pub(super) fn check_albedo_at(s: &dyn Scatter, theta_i: f64, r: &mut StressReport, order: u64) {
    let at = At::new(order, theta_i);
    let a = s.albedo(theta_i);
    r.albedos += 1;
    let mut ok = true;
    for (l, name) in a.lobes.iter().zip(LOBE_NAMES) {
        ok &= check_rgb(r, &at, &format!("albedo_{name}"), l.0);
    }
    if a.isotropic.is_some() {
        ok &= check_rgb(r, &at, "albedo_total", a.total.0);
    }
    if !ok {
        return;
    }
    let m = a.total.0.iter().fold(0.0f64, |m, &x| m.max(x));
    r.max_albedo = r.max_albedo.max(m);
    if m > 1.0 + ALBEDO_TOLERANCE {
        r.fail(
            order,
            at.case(
                "albedo",
                m - 1.0,
                format!("directional albedo {:?} exceeds 1", a.total.0),
            ),
        );
    }
}
