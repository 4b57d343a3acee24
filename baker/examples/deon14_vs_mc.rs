//! deon14's first-order TT and TRT lobes against the Monte Carlo moment fit (docs/models.md,
//! "deon14 measured against the Monte Carlo").
//!
//! `cargo run --release -p fiberlut-bake --example deon14_vs_mc [-- PATHS [ALPHA [THETA_I BETA]]]`
//! prints the markdown table: for θi ∈ {0°, 30°, 60°, 80°} × β ∈ {0.05, 0.1, 0.2, 0.4}
//! (η = 1.55, alpha = ALPHA degrees, default 2°, σa = 0), per lobe, in how many of the resolved 10° φ bins deon14's cone and variance are
//! within 10% of the MC's. A bin is resolved when the MC's N_p there has a relative standard
//! error under 5%. Both sides are compared as the M_c fitted to the bin's sin-moments: deon14's
//! lobes are mixed over 8 φ points across the bin, weighted by its N_p, like the MC's exits.
//! "Cone within 10%" means |Δθcone| ≤ 0.1·√v_MC (10% of the MC lobe's width: a relative
//! error of the angle itself is meaningless near θcone = 0); "variance within 10%" means
//! |v_deon14/v_MC − 1| ≤ 0.1. With THETA_I (degrees) and BETA it prints, for that one point,
//! every φ bin of TT and TRT instead: N_p, cone and √v of both.

use fiberlut::longitudinal::{fit_moments, mean_sin, mean_sin2};
use fiberlut::Lobe;
use fiberlut_bake::mc::fit::fit_lobe;
use fiberlut_bake::mc::{simulate, McConfig};
use fiberlut_bake::model::deon14::Deon14;
use fiberlut_bake::FiberParams;

struct Count {
    bins: usize,
    cone_ok: usize,
    v_ok: usize,
    worst_cone: f64,
    v_lo: f64,
    v_hi: f64,
}

fn main() {
    let arg = |i: usize| std::env::args().nth(i).and_then(|s| s.parse::<f64>().ok());
    let paths = arg(1).map_or(2_000_000, |p| p as u64);
    let alpha = arg(2).unwrap_or(2.0).to_radians();
    if let (Some(t), Some(b)) = (arg(3), arg(4)) {
        detail(paths, alpha, t, b);
        return;
    }
    println!(
        "| θi | β | TT cone | TT variance | TRT cone | TRT variance |\n|---|---|---|---|---|---|"
    );
    for theta_deg in [0.0f64, 30.0, 60.0, 80.0] {
        for beta in [0.05, 0.1, 0.2, 0.4] {
            let params = FiberParams {
                beta,
                alpha,
                ..FiberParams::default()
            };
            let theta_i = theta_deg.to_radians();
            let mut cfg = McConfig::new(theta_i, params, paths);
            cfg.bins_phi = 18;
            let mc = simulate(&cfg, &|_| {}).expect("valid");
            let model = Deon14::new(params).expect("valid");
            let mut cells = Vec::new();
            for lobe in [Lobe::Tt, Lobe::Trt] {
                let mut c = Count {
                    bins: 0,
                    cone_ok: 0,
                    v_ok: 0,
                    worst_cone: 0.0,
                    v_lo: f64::INFINITY,
                    v_hi: 0.0,
                };
                for f in fit_lobe(&mc, lobe).into_iter().flatten() {
                    let n = f.n.mean();
                    if f.clamped || n <= 0.0 || f.n_stderr > 0.05 * n {
                        continue;
                    }
                    let Some((_, d)) = deon14_in_bin(&model, theta_i, lobe, f.phi_lo, f.phi_hi)
                    else {
                        continue;
                    };
                    c.bins += 1;
                    let dc = (d.theta_c - f.cone).abs() / f.v.sqrt();
                    let rv = d.v / f.v;
                    c.worst_cone = c.worst_cone.max(dc);
                    c.v_lo = c.v_lo.min(rv);
                    c.v_hi = c.v_hi.max(rv);
                    c.cone_ok += usize::from(dc <= 0.1);
                    c.v_ok += usize::from((rv - 1.0).abs() <= 0.1);
                }
                let yes = |k: usize, n: usize| {
                    if n == 0 {
                        "no resolved bin".to_string()
                    } else if k == n {
                        format!("**yes** ({k}/{n})")
                    } else if k == 0 {
                        format!("no (0/{n})")
                    } else {
                        format!("partly ({k}/{n})")
                    }
                };
                cells.push(format!(
                    "{}, worst {:.2}·√v",
                    yes(c.cone_ok, c.bins),
                    c.worst_cone
                ));
                cells.push(format!(
                    "{}, v ratio {:.2}–{:.2}",
                    yes(c.v_ok, c.bins),
                    c.v_lo,
                    c.v_hi
                ));
            }
            println!(
                "| {theta_deg:.0}° | {beta} | {} | {} | {} | {} |",
                cells[0], cells[1], cells[2], cells[3]
            );
        }
    }
}

/// deon14's lobe over the φ bin [lo, hi]: its N_p (mean over 8 points, mean of RGB) and the M_c
/// fitted to its N_p-weighted sin-moments; `None` where N_p vanishes over the bin.
fn deon14_in_bin(
    model: &Deon14,
    theta_i: f64,
    lobe: Lobe,
    lo: f64,
    hi: f64,
) -> Option<(f64, fiberlut::longitudinal::ConeFit)> {
    let (mut w, mut s1, mut s2) = (0.0, 0.0, 0.0);
    for k in 0..8 {
        let phi = lo + (hi - lo) * (k as f64 + 0.5) / 8.0;
        let lp = model.lobe_params(theta_i, phi)[lobe.index()];
        let nw = lp.n.mean();
        w += nw;
        s1 += nw * mean_sin(lp.cone, lp.v);
        s2 += nw * mean_sin2(lp.cone, lp.v);
    }
    (w > 0.0).then(|| (w / 8.0, fit_moments(s1 / w, s2 / w)))
}

/// Every φ bin of TT and TRT at one (θi, β).
fn detail(paths: u64, alpha: f64, theta_deg: f64, beta: f64) {
    let params = FiberParams {
        beta,
        alpha,
        ..FiberParams::default()
    };
    let theta_i = theta_deg.to_radians();
    let mut cfg = McConfig::new(theta_i, params, paths);
    cfg.bins_phi = 18;
    let mc = simulate(&cfg, &|_| {}).expect("valid");
    let model = Deon14::new(params).expect("valid");
    println!(
        "theta_i = {theta_deg}°, beta = {beta}, alpha = {:.3}°, {paths} paths",
        alpha.to_degrees()
    );
    println!("lobe  phi (deg)   N_mc ± se          N_d14    cone_mc  cone_d14   sd_mc   sd_d14");
    for lobe in [Lobe::Tt, Lobe::Trt] {
        for f in fit_lobe(&mc, lobe).into_iter().flatten() {
            let Some((n, d)) = deon14_in_bin(&model, theta_i, lobe, f.phi_lo, f.phi_hi) else {
                continue;
            };
            println!(
                "{:<4} {:>4.0}-{:<4.0} {:.5} ± {:.5}  {:.5}  {:>7.2}°  {:>7.2}°  {:.4}  {:.4}",
                lobe.name(),
                f.phi_lo.to_degrees(),
                f.phi_hi.to_degrees(),
                f.n.mean(),
                f.n_stderr,
                n,
                f.cone.to_degrees(),
                d.theta_c.to_degrees(),
                f.v.sqrt(),
                d.v.sqrt()
            );
        }
    }
}
