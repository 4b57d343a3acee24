//! Shared numerics of the three analytic baseline models (`chiang16`, `deon11`,
//! `marschner03`): the parameter error type, the h-average rule, graded composite
//! Gauss–Legendre rules that resolve narrow lobes, the albedo quadrature of a per-h
//! integrand.
//!
//! Nothing here is physics: the formulas live in [`crate::physics`] and in
//! [`fiberlut::longitudinal`].

use core::f64::consts::{FRAC_PI_2, PI};

use crate::FiberParams;
use fiberlut::{wrap_angle, Rgb};

use crate::model::{LobeAlbedo, Scattering};
use crate::physics::quadrature::GaussLegendre;

pub use super::ModelError;

/// Validate the parameters (docs/conventions.md) and, if given, a near-field offset.
pub fn validate(params: &FiberParams, h: Option<f64>) -> Result<(), ModelError> {
    params.validate()?;
    if let Some(h) = h {
        if !(h.is_finite() && (-1.0..=1.0).contains(&h)) {
            return Err(ModelError::Offset(h));
        }
    }
    Ok(())
}

/// Nodes of the far-field average ½∫₋₁¹ g(h) dh, written in γ = arcsin h:
///
///   ½∫₋₁¹ g(h) dh = ½∫_{−π/2}^{π/2} g(sin γ) cos γ dγ.
///
/// In γ the exit azimuth Φ_p is analytic with |dΦ_p/dγ| ≤ 2 (for η′ > 1), whereas in h it
/// has square-root singularities at h = ±1 (the silhouette), so Gauss–Legendre converges
/// geometrically in γ and only algebraically in h. Each entry is (h, weight) with the weights
/// summing to 1 (the ½ and the Jacobian cos γ included).
#[derive(Clone, Debug)]
pub struct OffsetRule {
    pub nodes: Vec<(f64, f64)>,
}

impl OffsetRule {
    /// `panels` equal panels in γ with `order`-point Gauss–Legendre each.
    pub fn new(panels: usize, order: usize) -> OffsetRule {
        let gl = GaussLegendre::new(order);
        let panels = panels.max(1);
        let w = PI / panels as f64;
        let mut nodes = Vec::with_capacity(panels * order);
        for k in 0..panels {
            let a = -FRAC_PI_2 + k as f64 * w;
            for (g, wg) in gl.mapped(a, a + w) {
                nodes.push((g.sin(), 0.5 * wg * g.cos()));
            }
        }
        OffsetRule { nodes }
    }

    /// The rule that resolves an azimuthal detector of width `width` (radians in φ; the
    /// logistic scale s, or the Gaussian σ): panels of width π·width/2 in γ, 8 points each,
    /// between `min_panels` and [`MAX_OFFSET_PANELS`] panels.
    ///
    /// Justification: |dΦ_p/dγ| ≤ 2, so in γ the detector is at least width/2 wide; the
    /// logistic ℓ(x; s) ∝ sech²(x/2s) has its nearest complex poles at distance πs, i.e. ≥ πs/2
    /// in γ. With panels of half-width πs/4 the Bernstein ellipse parameter is ρ ≥ 2 + √5,
    /// so 8-point Gauss–Legendre has relative error ~ρ^{−16} ≈ 1e-10 per panel. The Gaussian
    /// is entire and converges faster still. The cap keeps β_n → 0 finite and affordable:
    /// below width ≈ 0.0078 rad (β_n ≲ 0.04) the far field is under-resolved pointwise (the
    /// albedo routes, which integrate per h, are not affected).
    pub fn for_width(width: f64, min_panels: usize) -> OffsetRule {
        let w = width.max(1e-12);
        let panels = (2.0 / w)
            .ceil()
            .clamp(min_panels as f64, MAX_OFFSET_PANELS as f64) as usize;
        OffsetRule::new(panels, 8)
    }
}

/// Upper bound on the γ panels of [`OffsetRule::for_width`] (2048 nodes).
pub const MAX_OFFSET_PANELS: usize = 256;

/// Offsets, in units of a lobe's scale, at which [`graded_breaks`] places breakpoints on each
/// side of a lobe's centre: 1, 2, 3, then ×1.5.
fn steps(limit: f64) -> impl Iterator<Item = f64> {
    let mut x = 0.0;
    core::iter::from_fn(move || {
        x = if x < 3.0 { x + 1.0 } else { x * 1.5 };
        (x <= limit).then_some(x)
    })
}

/// A lobe as seen by the quadrature: where it peaks and how wide it is there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LobeShape {
    pub center: f64,
    /// Scale (σ of a Gaussian-like lobe, s of a logistic), > 0.
    pub scale: f64,
    /// How many scales out the lobe still matters (e.g. 10 for a Gaussian, 40 for e^{−|x|/s}).
    pub reach: f64,
}

/// Breakpoints of a composite rule on [lo, hi] graded around each lobe: at the centre and at
/// centre ± scale·{1, 2, 3, 4.5, 6.75, …} up to `reach` scales, so every panel near a lobe is
/// at most half as wide as its distance from the centre (plus one scale). Concentric lobes
/// share the grading of the narrowest one. With `periodic`, breakpoints wrap onto
/// (−π, π] (the φ domain). Panels longer than (hi − lo)/8 are split.
pub fn graded_breaks(lo: f64, hi: f64, lobes: &[LobeShape], periodic: bool) -> Vec<f64> {
    let span = hi - lo;
    let mut b = vec![lo, hi];
    let mut lobes: Vec<LobeShape> = lobes
        .iter()
        .copied()
        .filter(|l| l.center.is_finite() && l.scale.is_finite() && l.scale > 0.0)
        .collect();
    lobes.sort_by(|a, b| a.scale.total_cmp(&b.scale));
    let mut kept: Vec<LobeShape> = Vec::new();
    for l in lobes {
        // A wider lobe at (nearly) the same centre is covered by the narrower one's grading,
        // extended to the wider lobe's reach (the geometric steps make that cheap).
        let near = kept.iter_mut().find(|k| {
            let d = if periodic {
                wrap_angle(l.center - k.center).abs()
            } else {
                (l.center - k.center).abs()
            };
            d <= 0.25 * k.scale
        });
        match near {
            Some(k) => k.reach = k.reach.max(l.reach * l.scale / k.scale),
            None => kept.push(l),
        }
    }
    let mut push = |x: f64| {
        let x = if periodic { wrap_angle(x) } else { x };
        if x > lo && x < hi {
            b.push(x);
        }
    };
    for l in &kept {
        push(l.center);
        if periodic {
            // A density of the wrapped offset (the trimmed logistic) has a kink there.
            push(l.center + PI);
        }
        let limit = l.reach.min(span / l.scale);
        for k in steps(limit) {
            push(l.center + k * l.scale);
            push(l.center - k * l.scale);
        }
    }
    b.sort_by(f64::total_cmp);
    b.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * span);
    // Split long panels so that broad features (residual lobes, far tails) are resolved.
    let max_w = span / 8.0;
    let mut out = Vec::with_capacity(b.len() * 2);
    for w in b.windows(2) {
        let n = ((w[1] - w[0]) / max_w).ceil().max(1.0) as usize;
        for k in 0..n {
            out.push(w[0] + (w[1] - w[0]) * k as f64 / n as f64);
        }
    }
    out.push(hi);
    out
}

/// Composite Gauss–Legendre nodes (x, w) over consecutive breakpoints.
pub fn composite(breaks: &[f64], gl: &GaussLegendre) -> Vec<(f64, f64)> {
    let mut v = Vec::with_capacity(breaks.len() * gl.nodes.len());
    for w in breaks.windows(2) {
        v.extend(gl.mapped(w[0], w[1]));
    }
    v
}

/// Points per panel of the graded rules.
pub const GRADED_ORDER: usize = 5;

/// ∫_{−π/2}^{π/2} ∫_{−π}^{π} f(θo, φ) cos θo dφ dθo per lobe, by an iterated composite
/// Gauss–Legendre rule: θo panels graded around `theta_lobes`, and for each θo node φ panels
/// graded around `phi_lobes(θo)` (which may depend on θo, as deon11's θd-dependent
/// azimuthal lobes do). This is a plain quadrature of `f`; the lobe shapes only tell it
/// where to put its nodes.
pub fn integrate_sphere(
    theta_lobes: &[LobeShape],
    mut phi_lobes: impl FnMut(f64) -> Vec<LobeShape>,
    mut f: impl FnMut(f64, f64) -> Scattering,
) -> LobeAlbedo {
    let gl = GaussLegendre::new(GRADED_ORDER);
    let theta_rule = composite(
        &graded_breaks(-FRAC_PI_2, FRAC_PI_2, theta_lobes, false),
        &gl,
    );
    let mut out = [Rgb::zero(); 4];
    for (t, wt) in theta_rule {
        let phi_rule = composite(&graded_breaks(-PI, PI, &phi_lobes(t), true), &gl);
        let w0 = wt * t.cos();
        for (p, wp) in phi_rule {
            let s = f(t, p);
            for (o, l) in out.iter_mut().zip(s.lobes.iter()) {
                *o += l.value * (w0 * wp);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use fiberlut::longitudinal::mc;

    #[test]
    fn offset_rule_weights_and_symmetry() {
        for r in [OffsetRule::new(1, 16), OffsetRule::for_width(0.024, 4)] {
            let s: f64 = r.nodes.iter().map(|n| n.1).sum();
            assert!((s - 1.0).abs() < 1e-12, "{s}");
            let n = r.nodes.len();
            for k in 0..n {
                assert!((r.nodes[k].0 + r.nodes[n - 1 - k].0).abs() < 1e-15);
            }
            // ½∫ h² dh = 1/3.
            let m2: f64 = r.nodes.iter().map(|n| n.0 * n.0 * n.1).sum();
            assert!((m2 - 1.0 / 3.0).abs() < 1e-12, "{m2}");
        }
        assert_eq!(
            OffsetRule::for_width(0.0, 4).nodes.len(),
            MAX_OFFSET_PANELS * 8
        );
    }

    /// The graded θ rule integrates narrow M_c lobes, including near the poles, to 1e-8.
    #[test]
    fn graded_rule_resolves_narrow_lobes() {
        let gl = GaussLegendre::new(GRADED_ORDER);
        for &v in &[1e-6f64, 1.6e-3, 6.5e-3, 0.08, 1.0, 100.0] {
            for &c in &[0.0, -0.5, 1.2, -1.4835, FRAC_PI_2 - 1e-4] {
                let sd = v.sqrt();
                let lobes = [LobeShape {
                    center: c,
                    scale: sd,
                    reach: 12.0,
                }];
                let rule = composite(&graded_breaks(-FRAC_PI_2, FRAC_PI_2, &lobes, false), &gl);
                let i: f64 = rule.iter().map(|&(t, w)| w * t.cos() * mc(t, c, v)).sum();
                assert!(
                    (i - 1.0).abs() < 1e-8,
                    "v={v} c={c}: {i} ({} nodes)",
                    rule.len()
                );
            }
        }
    }

    #[test]
    fn graded_rule_resolves_logistic_on_the_circle() {
        use crate::physics::azimuthal::trimmed_logistic;
        let gl = GaussLegendre::new(GRADED_ORDER);
        for &s in &[1e-4, 0.024, 0.117, 1.087, 4.28] {
            for &c in &[0.0, 3.1, 1e-5 - PI, 1.0] {
                let lobes = [LobeShape {
                    center: c,
                    scale: s,
                    reach: 40.0,
                }];
                let rule = composite(&graded_breaks(-PI, PI, &lobes, true), &gl);
                let i: f64 = rule
                    .iter()
                    .map(|&(p, w)| w * trimmed_logistic(p - c, s))
                    .sum();
                assert!((i - 1.0).abs() < 1e-7, "s={s} c={c}: {i}");
            }
        }
    }

    #[test]
    fn error_names_parameter() {
        let p = FiberParams {
            eta: 0.9,
            ..FiberParams::default()
        };
        let e = validate(&p, None).unwrap_err();
        assert_eq!(e.parameter(), "eta");
        assert!(e.to_string().contains("eta"));
        let e = validate(&FiberParams::default(), Some(1.5)).unwrap_err();
        assert_eq!(e.parameter(), "h");
        assert!(e.to_string().contains("invalid h"));
    }

    /// no NaN/Inf (and no negative value) from any model on a grid of extreme
    /// but valid inputs: θ = ±90°, φ ∈ {0, ±180°}, β_m, β_n ∈ {1e-3, 1}, |α| up to 10°,
    /// η ∈ {1.01, 3}, σa ∈ {0, 1e3}; chiang16 also in the near field at h ∈ {−1, 0, 1}.
    #[test]
    fn robustness_extreme_inputs() {
        use crate::model::chiang16::Chiang16;
        use crate::model::deon11::Deon11;
        use crate::model::marschner03::Marschner03;
        use crate::model::FiberModel;
        let thetas = [-90.0f64, -45.0, 0.0, 30.0, 90.0];
        let phis = [0.0f64, 90.0, 180.0, -180.0];
        let mut checked = 0usize;
        for &bm in &[1e-3, 1.0] {
            for &bn in &[1e-3, 1.0] {
                for &al in &[0.0f64, 10.0, -10.0] {
                    for &eta in &[1.01, 3.0] {
                        for &sa in &[0.0, 1e3] {
                            let p = FiberParams {
                                eta,
                                beta_m: bm,
                                beta_n: bn,
                                alpha: al.to_radians(),
                                sigma_a: Rgb::new(sa, 0.5 * sa, 0.0),
                                ..FiberParams::default()
                            };
                            let mut models: Vec<Box<dyn FiberModel>> = vec![
                                Box::new(Chiang16::new(p).unwrap()),
                                Box::new(Deon11::new(p).unwrap()),
                                Box::new(Marschner03::new(p).unwrap()),
                            ];
                            for h in [-1.0, 0.0, 1.0] {
                                models.push(Box::new(Chiang16::near_field(p, h).unwrap()));
                            }
                            for m in &models {
                                for &ti in &thetas {
                                    for &to in &thetas {
                                        for &ph in &phis {
                                            let a = fiberlut::Angles::new(
                                                ti.to_radians(),
                                                to.to_radians(),
                                                ph.to_radians(),
                                            )
                                            .unwrap();
                                            let s = m.eval(&a);
                                            for l in &s.lobes {
                                                let ok = l.value.is_finite()
                                                    && l.value.0.iter().all(|&x| x >= 0.0)
                                                    && l.cone.is_none_or(f64::is_finite)
                                                    && l.variance.is_none_or(f64::is_finite);
                                                assert!(
                                                    ok,
                                                    "{} {p:?} θi={ti} θo={to} φ={ph}: {l:?}",
                                                    m.name()
                                                );
                                            }
                                            checked += 1;
                                        }
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
        assert_eq!(checked, 48 * 6 * 100);
    }

    /// invalid parameters give an error naming the parameter, for every model.
    #[test]
    fn invalid_params_are_named() {
        use crate::model::chiang16::Chiang16;
        use crate::model::deon11::Deon11;
        use crate::model::marschner03::Marschner03;
        let d = FiberParams::default();
        let bad: [(&str, FiberParams); 7] = [
            ("eta", FiberParams { eta: 1.0, ..d }),
            ("eta", FiberParams { eta: f64::NAN, ..d }),
            ("beta_m", FiberParams { beta_m: -0.1, ..d }),
            (
                "beta_n",
                FiberParams {
                    beta_n: f64::INFINITY,
                    ..d
                },
            ),
            ("beta_n", FiberParams { beta_n: 1.5, ..d }),
            ("alpha", FiberParams { alpha: 1.0, ..d }),
            (
                "sigma_a",
                FiberParams {
                    sigma_a: Rgb::new(0.1, -1.0, 0.0),
                    ..d
                },
            ),
        ];
        for (name, p) in bad {
            let errs = [
                Chiang16::new(p).unwrap_err(),
                Chiang16::near_field(p, 0.0).unwrap_err(),
                Deon11::new(p).unwrap_err(),
                Marschner03::new(p).unwrap_err(),
            ];
            for e in errs {
                assert_eq!(e.parameter(), name);
                assert!(e.to_string().contains(name), "{e}");
            }
        }
        for h in [1.0 + 1e-12, -2.0, f64::NAN, f64::INFINITY] {
            let e = Chiang16::near_field(d, h).unwrap_err();
            assert_eq!(e.parameter(), "h");
        }
        assert!(Chiang16::near_field(d, -1.0).is_ok());
    }
}
