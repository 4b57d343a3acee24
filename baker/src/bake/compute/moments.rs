//! Lobe form from any model: per lobe, the θo-marginal N_p(θi, φ) and the (θcone_p, v_p)
//! whose M_c reproduces the lobe's first two sin-moments exactly (docs/theory.md §2.5.5).
//!
//! For a model whose lobes are already N·M_c (deon14, and chiang16 without tilt) this
//! recovers its parameters exactly; for any other model it is the moment-matched
//! non-separable approximation the runtime's lobe form can hold.

use fiberlut::longitudinal::fit_moments;
use fiberlut::Rgb;

use crate::model::{FiberModel, LobeParams, Scattering};
use crate::physics::quadrature::adaptive_gk15;

/// One lobe's marginal and moments at one (θi, φ).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LobeMoments {
    /// N_p = ∫ S_p cos θo dθo, RGB, per radian of φ.
    pub n: Rgb<f64>,
    /// E[sin θo] under S_p cos θo dθo, weighted by the mean of the RGB channels.
    pub mean_sin: f64,
    /// E[sin² θo], likewise.
    pub mean_sin2: f64,
}

/// Marginal and sin-moments of every lobe of `model` at (θi, φ), by adaptive Gauss–Kronrod
/// quadrature over θo ∈ [−π/2, π/2] (64 initial panels, relative tolerance 1e-9).
pub fn lobe_moments<M: FiberModel + ?Sized>(model: &M, theta_i: f64, phi: f64) -> [LobeMoments; 4] {
    row_moments(&*model.theta_o_row(theta_i, phi), theta_i)
}

/// [`lobe_moments`] of the θo row `row` = S(θi, ·, φ).
fn row_moments(row: &dyn Fn(f64) -> Scattering, theta_i: f64) -> [LobeMoments; 4] {
    let h = core::f64::consts::FRAC_PI_2;
    // Per lobe: 3 channels of N, then the mean-weighted sin and sin² moments.
    let v = adaptive_gk15::<20>(
        |theta_o| {
            let s = row(theta_o);
            let (sin_o, cos_o) = (theta_o.sin(), theta_o.cos().max(0.0));
            let mut out = [0.0; 20];
            for (p, l) in s.lobes.iter().enumerate() {
                for c in 0..3 {
                    out[5 * p + c] = l.value.0[c] * cos_o;
                }
                let w = l.value.mean() * cos_o;
                out[5 * p + 3] = w * sin_o;
                out[5 * p + 4] = w * sin_o * sin_o;
            }
            out
        },
        -h,
        h,
        64,
        1e-300,
        1e-9,
        20_000,
    );
    core::array::from_fn(|p| {
        let n = Rgb([v[5 * p], v[5 * p + 1], v[5 * p + 2]]);
        let w = n.mean();
        // An empty lobe has no moments; report the backscatter cone, which
        // `fit` turns into a harmless lobe (it is multiplied by N = 0).
        let (m1, m2) = if w > 0.0 {
            (v[5 * p + 3] / w, v[5 * p + 4] / w)
        } else {
            (-theta_i.sin(), theta_i.sin().powi(2))
        };
        LobeMoments {
            n,
            mean_sin: m1,
            mean_sin2: m2,
        }
    })
}

/// The M_c that reproduces the moments exactly (docs/theory.md §2.5.5).
pub fn fit(m: &LobeMoments) -> LobeParams {
    let f = fit_moments(m.mean_sin, m.mean_sin2);
    LobeParams {
        n: m.n,
        cone: f.theta_c,
        v: f.v,
    }
}

/// The lobe form of any model at (θi, φ): its own parameters where it has them, otherwise
/// the moment match of each lobe.
pub fn lobe_form<M: FiberModel + ?Sized>(model: &M, theta_i: f64, phi: f64) -> [LobeParams; 4] {
    model
        .lobe_params(theta_i, phi)
        .unwrap_or_else(|| lobe_moments(model, theta_i, phi).map(|m| fit(&m)))
}

/// [`lobe_form`] at every φ of `phis` (the uniform φ axis of a table) at one θi, through the
/// model's [`FiberModel::theta_i_row`], which may share work across the φ (and then agrees with
/// [`lobe_form`] within the rounding it documents).
pub fn lobe_form_row<M: FiberModel + ?Sized>(
    model: &M,
    theta_i: f64,
    phis: &[f64],
) -> Vec<[LobeParams; 4]> {
    let rows = model.theta_i_row(theta_i, phis);
    phis.iter()
        .enumerate()
        .map(|(j, &phi)| {
            model
                .lobe_params(theta_i, phi)
                .unwrap_or_else(|| row_moments(&*rows.theta_o_row(j), theta_i).map(|m| fit(&m)))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::deon14::Deon14;
    use crate::model::tests::assert_albedo_close;
    use crate::model::{LobeValue, Scattering};
    use crate::physics::quadrature::GaussLegendre;
    use crate::FiberParams;
    use fiberlut::longitudinal::mc;
    use fiberlut::Angles;
    use std::f64::consts::PI;

    /// A model that is exactly N_p(φ)·M_c(θo | θc_p(θi, φ), v_p(θi, φ)).
    struct Synthetic(FiberParams);
    impl Synthetic {
        fn lobe(p: usize, ti: f64, phi: f64) -> (f64, f64, f64) {
            let n = 0.1 + 0.05 * p as f64 + 0.02 * phi.cos();
            let tc = -ti + 0.03 * (p as f64 - 1.0) + 0.01 * phi;
            let v = (0.002 + 0.01 * p as f64) * (1.0 + 0.5 * (phi / 2.0).cos());
            (n, tc.clamp(-1.5, 1.5), v)
        }
    }
    impl FiberModel for Synthetic {
        fn name(&self) -> &'static str {
            "synthetic"
        }
        fn params(&self) -> &FiberParams {
            &self.0
        }
        fn eval(&self, a: &Angles<f64>) -> Scattering {
            let mut s = Scattering::default();
            for p in 0..4 {
                let (n, tc, v) = Self::lobe(p, a.theta_i, a.phi);
                s.lobes[p] = LobeValue {
                    value: Rgb::new(n, 0.5 * n, 0.25 * n) * mc(a.theta_o, tc, v),
                    cone: Some(tc),
                    variance: Some(v),
                };
            }
            s
        }
    }

    #[test]
    fn recovers_exact_lobe_parameters() {
        let m = Synthetic(FiberParams::default());
        for &ti in &[0.0, 0.5, 1.2, 1.5] {
            for &phi in &[0.0, 1.0, 2.5, core::f64::consts::PI] {
                let mo = lobe_moments(&m, ti, phi);
                for p in 0..4 {
                    let (n, tc, v) = Synthetic::lobe(p, ti, phi);
                    let f = fit(&mo[p]);
                    assert!(
                        (f.n.0[0] - n).abs() < 1e-9 * n,
                        "N p={p} θi={ti} φ={phi}: {} vs {n}",
                        f.n.0[0]
                    );
                    assert!((f.n.0[2] - 0.25 * n).abs() < 1e-9 * n);
                    assert!(
                        (f.cone - tc).abs() < 1e-6,
                        "cone p={p} θi={ti} φ={phi}: {} vs {tc}",
                        f.cone
                    );
                    assert!(
                        (f.v - v).abs() < 1e-5 * v,
                        "v p={p} θi={ti} φ={phi}: {} vs {v}",
                        f.v
                    );
                }
            }
        }
    }

    /// deon14's closed-form albedo against the quadrature of this module's θo moments.
    #[test]
    fn albedo_override_matches_integrate_albedo() {
        // Quadrature of eval against the override: per φ node, the θo-integral of S cos θo by
        // adaptive Gauss–Kronrod (which resolves the R lobe even where √v_R → 0 near φ = π), then
        // Gauss–Legendre panels over φ ∈ [0, π], doubled for φ < 0.
        let m = Deon14::new(FiberParams {
            beta: 0.3,
            sigma_a: Rgb::new(0.2, 0.5, 1.0),
            ..FiberParams::default()
        })
        .unwrap();
        let gl = GaussLegendre::new(8);
        for &ti in &[0.2, 0.9] {
            let mut q = [Rgb::<f64>::zero(); 4];
            let panels = 48;
            for k in 0..panels {
                let (a, b) = (
                    PI * k as f64 / panels as f64,
                    PI * (k + 1) as f64 / panels as f64,
                );
                for (phi, w) in gl.mapped(a, b) {
                    let mo = lobe_moments(&m, ti, phi);
                    for p in 0..4 {
                        q[p] += mo[p].n * (2.0 * w);
                    }
                }
            }
            let ex = m.albedo(ti);
            let worst = (0..12)
                .map(|i| (q[i / 3].0[i % 3] - ex[i / 3].0[i % 3]).abs())
                .fold(0.0, f64::max);
            println!("quadrature of eval vs override at θi={ti}: max abs diff {worst:.2e}");
            assert_albedo_close(&q, &ex, |_| 2e-4, &format!("θi={ti}"));
        }
    }
}
