//! Tests of `deon14` (docs/models.md, deon14 "Tests").
// Lobe loops index several parallel per-lobe arrays at once.
#![allow(clippy::needless_range_loop)]

use super::*;
use crate::model::tests::{assert_albedo_close, PHYSICS_5_4};
use crate::physics::fresnel::fresnel_dielectric;
use crate::physics::geometry::{bravais_index, dphi_dh};
use crate::physics::quadrature::GaussLegendre;
use fiberlut::rng::SplitMix64;

const DEG: f64 = PI / 180.0;

fn params(eta: f64, beta: f64, alpha_deg: f64, sigma_a: f64) -> FiberParams {
    FiberParams {
        eta,
        beta,
        alpha: alpha_deg * DEG,
        sigma_a: Rgb::splat(sigma_a),
        ..FiberParams::default()
    }
}

fn model(eta: f64, beta: f64, alpha_deg: f64, sigma_a: f64) -> Deon14 {
    Deon14::new(params(eta, beta, alpha_deg, sigma_a)).unwrap()
}

// ---------------------------------------------------------------------------------------
// An exact smooth-path tracer, independent of the model's formulas: 3-D vector Snell and
// mirror reflection on a unit cylinder along u = z, with an explicit microfacet normal at
// every interface, m = normalize(n + ε t + δ u) (n the outward macro normal, t = u × n the
// in-plane tangent; δ = tan α is an exact tilt by α toward +u).
// ---------------------------------------------------------------------------------------

type V3 = [f64; 3];
fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn scale(a: V3, s: f64) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}
fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn normalize(a: V3) -> V3 {
    scale(a, 1.0 / dot(a, a).sqrt())
}
fn reflect(d: V3, m: V3) -> V3 {
    add(d, scale(m, -2.0 * dot(d, m)))
}
/// Refract direction `d` through a surface with unit normal `nu` on the incident side
/// (nu · d < 0), relative index `r` = n_t/n_i; None under TIR.
fn refract(d: V3, nu: V3, r: f64) -> Option<V3> {
    let w = scale(d, -1.0);
    let c = dot(w, nu);
    let k = 1.0 - (1.0 - c * c) / (r * r);
    (k >= 0.0).then(|| add(scale(w, -1.0 / r), scale(nu, c / r - k.sqrt())))
}

/// Exit (sin θo, φo) of the order-p smooth path entering at offset h, with per-interface
/// axial slopes `delta` and in-plane slopes `eps` (p = 0: R; 1: TT; 2: TRT; 3: TRRT).
fn trace(theta_i: f64, h: f64, eta: f64, p: usize, delta: &[f64], eps: &[f64]) -> (f64, f64) {
    let mut d = [-theta_i.cos(), 0.0, -theta_i.sin()];
    let mut pos = [(1.0 - h * h).sqrt(), -h];
    let last = interfaces(p) - 1;
    for j in 0..=last {
        let n = [pos[0], pos[1], 0.0];
        let t = [-pos[1], pos[0], 0.0];
        let m = normalize(add(add(n, scale(t, eps[j])), [0.0, 0.0, delta[j]]));
        if p == 0 {
            d = reflect(d, m);
        } else if j == 0 {
            d = refract(d, m, eta).expect("entry never has TIR");
        } else if j < last {
            d = reflect(d, m);
        } else {
            d = refract(d, scale(m, -1.0), 1.0 / eta).expect("TIR on exit");
        }
        if j < last {
            let dp = [d[0], d[1]];
            let l = -2.0 * (pos[0] * dp[0] + pos[1] * dp[1]) / (dp[0] * dp[0] + dp[1] * dp[1]);
            let q = [pos[0] + l * dp[0], pos[1] + l * dp[1]];
            let r = (q[0] * q[0] + q[1] * q[1]).sqrt();
            pos = [q[0] / r, q[1] / r];
        }
    }
    (d[2], d[1].atan2(d[0]))
}

#[test]
fn tracer_reproduces_smooth_geometry() {
    // Unperturbed: sin θo = −sin θi and φo = Φ_p(h) (docs/theory.md §1.1).
    for &ti in &[0.0, 0.3, -1.0, 1.3] {
        for &h in &[-0.9, -0.2, 0.0, 0.5, 0.95] {
            for p in 0..3 {
                let (s, phi) = trace(ti, h, 1.55, p, &[0.0; 4], &[0.0; 4]);
                let e = Entry::new(h, 1.55, ti);
                assert!((s + ti.sin()).abs() < 1e-12);
                assert!(
                    wrap_angle(phi - e.phi(p as u32)).abs() < 1e-11,
                    "p={p} h={h}"
                );
            }
        }
    }
}

#[test]
fn chain_coefficients_match_finite_differences() {
    // Every axial coefficient c_j and in-plane coefficient a_j of Chain against central
    // differences of the exact tracer. A wrong sign or factor in any one fails.
    let e = 1e-6;
    let mut checked = 0;
    for &eta in &[1.55, 1.2, 2.5] {
        for &ti in &[0.0, 0.3, -0.6, 1.0] {
            for &h in &[-0.7, 0.0, 0.35, 0.8] {
                let ch = Chain::new(ti, f64::asin(h), eta);
                for p in 0..4 {
                    for j in 0..interfaces(p) {
                        let mut dp = [0.0; 4];
                        let mut dm = [0.0; 4];
                        dp[j] = e;
                        dm[j] = -e;
                        let fd = (trace(ti, h, eta, p, &dp, &[0.0; 4]).0
                            - trace(ti, h, eta, p, &dm, &[0.0; 4]).0)
                            / (2.0 * e);
                        assert!(
                            (fd - ch.c[p][j]).abs() < 1e-6 * (1.0 + fd.abs()),
                            "axial η={eta} θi={ti} h={h} p={p} j={j}: fd {fd} vs {}",
                            ch.c[p][j]
                        );
                        if p < 3 {
                            let fd = wrap_angle(
                                trace(ti, h, eta, p, &[0.0; 4], &dp).1
                                    - trace(ti, h, eta, p, &[0.0; 4], &dm).1,
                            ) / (2.0 * e);
                            assert!(
                                (fd - ch.a[p][j]).abs() < 1e-6 * (1.0 + fd.abs()),
                                "in-plane η={eta} θi={ti} h={h} p={p} j={j}: fd {fd} vs {}",
                                ch.a[p][j]
                            );
                        }
                        checked += 1;
                    }
                }
            }
        }
    }
    assert_eq!(checked, 3 * 4 * 4 * (1 + 2 + 3 + 4));
    // dΦ/dγi = 2pk − 2 against the shared geometry's dΦ/dh · dh/dγ.
    for &(ti, h) in &[(0.3, 0.4), (1.1, -0.6)] {
        let ch = Chain::new(ti, f64::asin(h), 1.55);
        for p in 0..3u32 {
            let want = dphi_dh(p, h, 1.55, ti) * (1.0 - h * h).sqrt();
            assert!((ch.dphi_dgamma[p as usize] - want).abs() < 1e-12);
        }
    }
}

#[test]
fn tilt_shifts_first_order_vs_exact_tracer() {
    // docs/theory.md §5.6 tilt table: lean +3° toward +u (contract alpha = −3°), θi = 0.3,
    // η = 1.55, exact θo + θi per h for R, TT, TRT.
    let table = [
        (0.0, [0.10472, -0.06326, -0.23958]),
        (0.4, [0.0962, -0.06686, -0.23784]),
        (0.8, [0.0639, -0.0843, -0.2405]),
    ];
    let ti = 0.3;
    let lean3 = 3.0 * DEG;
    for &(h, want) in &table {
        for sign in [1.0, -1.0] {
            let h = sign * h;
            let ch = Chain::new(ti, f64::asin(h), 1.55);
            for p in 0..3 {
                // The tracer is exact; it must reproduce the independent table.
                let exact = |lean: f64| {
                    trace(ti, h, 1.55, p, &[f64::tan(lean); 4], &[0.0; 4])
                        .0
                        .asin()
                        + ti
                };
                assert!(
                    (exact(lean3) - want[p]).abs() < 1.5e-4,
                    "tracer h={h} p={p}: {} vs table {}",
                    exact(lean3),
                    want[p]
                );
                // First order: the error is of second order in the lean, below 2α² at 3°
                // (measured ≤ 1.5α²) and at 0.3° (measured ≤ 0.33α²). A 5% error in any
                // first-order coefficient would exceed 2α² at 0.3° by 10×.
                let fo = |lean: f64| ch.cone(p, ti, lean) + ti;
                for lean in [lean3, 0.1 * lean3] {
                    let e = (fo(lean) - exact(lean)).abs();
                    assert!(e < 2.0 * lean * lean, "h={h} p={p} lean={lean}: error {e}");
                }
            }
        }
    }
    // The seed's R cone at the exit azimuth of the tilted mirror: the "talk formula" column.
    let m = model(1.55, 0.1, -3.0, 0.0);
    for &(h, want) in &[(0.0, 0.10472), (0.4, 0.0964), (0.8, 0.0648)] {
        let (_, phi) = trace(ti, h, 1.55, 0, &[lean3.tan(); 4], &[0.0; 4]);
        let got = m.lobe_params(ti, phi)[0].cone + ti;
        assert!((got - want).abs() < 6e-5, "h={h}: {got} vs {want}");
    }
}

#[test]
fn tilt_signs() {
    // Contract: alpha > 0 (normals toward the root) moves R toward the root (θo more
    // negative) and TT/TRT toward the tip (docs/models.md "TT and TRT: cone and variance").
    for &ti in &[-0.5, 0.0, 0.3, 1.0] {
        let flat = model(1.55, 0.1, 0.0, 0.0);
        let tilted = model(1.55, 0.1, 3.0, 0.0);
        for &phi in &[0.0, 0.6, 1.5, 2.5, PI] {
            let (f, t) = (flat.lobe_params(ti, phi), tilted.lobe_params(ti, phi));
            assert!((f[0].cone + ti).abs() < 1e-12, "untilted R cone is −θi");
            if phi < 3.0 {
                assert!(t[0].cone < f[0].cone - 1e-3, "R θi={ti} φ={phi}");
            } else {
                // At φ = π the mirror normal is at γ = 90°, where the tilt acts only through
                // sin² a (sin θ = sin θi (1 − 2 sin² a)): no first-order shift.
                let a2 = (3.0 * DEG).powi(2);
                let bound = 2.5 * a2 * (1.0 + f64::tan(ti).abs());
                assert!((t[0].cone - f[0].cone).abs() < bound, "R θi={ti} φ={phi}");
            }
            if phi > 1.5 {
                assert!(t[1].cone > f[1].cone + 1e-3, "TT θi={ti} φ={phi}");
            }
            assert!(t[2].cone > f[2].cone + 1e-3, "TRT θi={ti} φ={phi}");
            assert!(t[3].cone > f[3].cone + 1e-3, "res θi={ti}");
            // TRT shifts more than TT (factor ≈ (2η−1)/(η−1) at h = 0).
            if phi > 2.5 {
                assert!(t[2].cone - f[2].cone > t[1].cone - f[1].cone);
            }
        }
    }
    // θi = 0, φ = 0: R cone is exactly −2 alpha (docs/conventions.md).
    let m = model(1.55, 0.1, 2.0, 0.0);
    assert!((m.lobe_params(0.0, 0.0)[0].cone + 4.0 * DEG).abs() < 1e-12);
}

#[test]
fn r_lobe_equals_seed_closed_forms() {
    let mut rng = SplitMix64::new(20140810);
    for _ in 0..10_000 {
        let ti = (rng.next_f64() - 0.5) * PI;
        let phi = (rng.next_f64() * 2.0 - 1.0) * PI;
        let beta = rng.next_f64();
        let alpha = (rng.next_f64() * 2.0 - 1.0) * 15.0 * DEG;
        let m = Deon14::new(FiberParams {
            beta,
            alpha,
            ..FiberParams::default()
        })
        .unwrap();
        let lp = m.lobe_params(ti, phi)[0];
        // The seed, restated: a = −alpha.
        let a = -alpha;
        let s = ti.sin()
            - 2.0 * a.sin() * ((phi / 2.0).cos() * a.cos() * ti.cos() + a.sin() * ti.sin());
        let cone = -s.asin();
        let sqrt_v = 2f64.sqrt() * beta * (phi / 2.0).cos();
        // The documented floor (binds only within 7e-6 rad of φ = π).
        let v = (sqrt_v * sqrt_v).max(v_floor(beta));
        assert!(
            (lp.cone - cone).abs() < 1e-12,
            "θi={ti} φ={phi}: {} vs {cone}",
            lp.cone
        );
        // Compared as widths: 1e-12 relative, plus the rounding of cos(φ/2) near its zero at
        // φ = π (an absolute error of ~1e-16 in φ/2 times the slope √2 β).
        assert!(
            (lp.v.sqrt() - v.sqrt()).abs() <= 1e-12 * v.sqrt() + 1e-15 * beta,
            "θi={ti} φ={phi} β={beta}: {} vs {v}",
            lp.v
        );
    }
}

#[test]
fn reference_r_values_of_theory_5_6() {
    // Table at α = −3° in the sign of docs/theory.md §5.6 (normals toward +u) = contract alpha = +3°;
    // β = 0.1, θi = 20°.
    let m = model(1.55, 0.1, 3.0, 0.0);
    let rows = [
        (0.0, -0.453786, 0.141421),
        (90.0, -0.422018, 0.100000),
        (150.0, -0.374244, 0.036603),
        (180.0, -0.347073, 0.0),
    ];
    for (phi, cone, sv) in rows {
        let lp = m.lobe_params(20.0 * DEG, phi * DEG)[0];
        assert!((lp.cone - cone).abs() < 1e-6, "φ={phi}: {}", lp.cone);
        if phi < 180.0 {
            assert!((lp.v.sqrt() - sv).abs() < 1e-6, "φ={phi}: {}", lp.v.sqrt());
        } else {
            // Floored at φ = π.
            assert!(
                (lp.v - v_floor(0.1)).abs() < 1e-20,
                "φ=180: {}",
                lp.v.sqrt()
            );
        }
    }
    // φ = 0 is exactly −θi + 2α in the table's sign.
    assert!((m.lobe_params(20.0 * DEG, 0.0)[0].cone - (-20.0 - 6.0) * DEG).abs() < 1e-12);
}

/// ∫∫ S_p cos θo dθo dφ by quadrature of [`FiberModel::eval`], per lobe (RGB mean): φ by
/// composite Gauss–Legendre over [0, π] (doubled by symmetry), θo by Gauss–Legendre panels
/// refined around every lobe's cone at that φ, so lobes of any width are resolved.
fn albedo_by_eval(m: &Deon14, ti: f64, phi_panels: usize) -> [f64; 4] {
    let gl8 = GaussLegendre::new(8);
    let gl6 = GaussLegendre::new(6);
    let mut out = [0.0; 4];
    let dphi = PI / phi_panels as f64;
    let mut edges = Vec::new();
    for j in 0..phi_panels {
        for (phi, wp) in gl8.mapped(j as f64 * dphi, (j + 1) as f64 * dphi) {
            let lp = m.lobe_params(ti, phi);
            edges.clear();
            for k in 0..=64 {
                edges.push(-FRAC_PI_2 + k as f64 * PI / 64.0);
            }
            for q in &lp {
                let w = q.v.sqrt();
                for k in -12..=12 {
                    let e = q.cone + 0.75 * k as f64 * w;
                    if e.abs() < FRAC_PI_2 {
                        edges.push(e);
                    }
                }
            }
            edges.sort_by(f64::total_cmp);
            for win in edges.windows(2) {
                if win[1] - win[0] < 1e-14 {
                    continue;
                }
                for (to, wt) in gl6.mapped(win[0], win[1]) {
                    let s = m.eval(&Angles {
                        theta_i: ti,
                        theta_o: to,
                        phi,
                    });
                    for p in 0..4 {
                        out[p] += 2.0 * wp * wt * to.cos() * s.lobes[p].value.mean();
                    }
                }
            }
        }
    }
    out
}

const FURNACE_THETA: [f64; 4] = [0.0, 30.0, 60.0, 85.0];
const FURNACE_BETA: [f64; 4] = [0.02, 0.1, 0.3, 0.6];

#[test]
fn white_furnace_by_quadrature_of_eval() {
    let mut worst = 0.0f64;
    for &beta in &FURNACE_BETA {
        for &td in &FURNACE_THETA {
            let m = model(1.55, beta, 2.0, 0.0);
            let ti = td * DEG;
            let e = albedo_by_eval(&m, ti, 128);
            let total: f64 = e.iter().sum();
            worst = worst.max((total - 1.0).abs());
            assert!(
                (total - 1.0).abs() < 1e-3,
                "β={beta} θi={td}: {total} {e:?}"
            );
            // Each lobe's quadrature matches the exact ∫ N_p dφ.
            let exact = m.albedo(ti);
            for p in 0..4 {
                let x = exact[p].mean();
                assert!(
                    (e[p] - x).abs() < 1e-4,
                    "β={beta} θi={td} p={p}: {} vs {x}",
                    e[p]
                );
            }
        }
    }
    println!("white furnace by quadrature of eval: max |W − 1| = {worst:.3e}");
}

#[test]
fn white_furnace_exact_albedo() {
    // The override: Σ_p ∫ N_p dφ = ½ ∫ Σ_p A_p dh = 1 at σa = 0, for any tilt and index.
    for &beta in &FURNACE_BETA {
        for &td in &FURNACE_THETA {
            for &(eta, alpha) in &[(1.55, 2.0), (1.55, -7.0), (1.2, 10.0), (3.0, 0.0)] {
                for sign in [1.0, -1.0] {
                    let m = model(eta, beta, alpha, 0.0);
                    let a = m.albedo(sign * td * DEG);
                    let total = a.iter().fold(Rgb::zero(), |s, x| s + *x);
                    for c in total.0 {
                        assert!((c - 1.0).abs() < 1e-12, "β={beta} θi={td} η={eta}: {c}");
                    }
                }
            }
        }
    }
    // Absorption lowers TT, TRT and res but not R.
    let m0 = model(1.55, 0.2, 2.0, 0.0).albedo(0.4);
    let m1 = Deon14::new(FiberParams {
        beta: 0.2,
        sigma_a: Rgb::new(0.1, 0.5, 2.0),
        ..FiberParams::default()
    })
    .unwrap()
    .albedo(0.4);
    assert_eq!(m0[0], m1[0]);
    for p in 1..4 {
        assert!(m1[p].0[0] < m0[p].0[0] && m1[p].0[2] < m1[p].0[1] && m1[p].0[1] < m1[p].0[0]);
    }
}

#[test]
fn albedo_override_matches_phi_quadrature_of_n() {
    // ∫ N_p dφ by fine composite Gauss–Legendre in φ of lobe_params against the override.
    let gl = GaussLegendre::new(8);
    for &(beta, td, alpha, sa) in &[
        (0.02, 30.0, 2.0, 0.0),
        (0.1, 0.0, -3.0, 0.7),
        (0.3, 70.0, 5.0, 2.0),
        (0.6, 85.0, 2.0, 0.0),
    ] {
        let m = model(1.55, beta, alpha, sa);
        let ti = td * DEG;
        let mut q = [Rgb::zero(); 4];
        let panels = 512;
        for j in 0..panels {
            let a = -PI + 2.0 * PI * j as f64 / panels as f64;
            for (phi, w) in gl.mapped(a, a + 2.0 * PI / panels as f64) {
                let lp = m.lobe_params(ti, phi);
                for p in 0..4 {
                    q[p] += lp[p].n * w;
                }
            }
        }
        let what = format!("β={beta} θi={td}");
        assert_albedo_close(&q, &m.albedo(ti), |_| 1e-9, &what);
    }
}

/// Measured error of N_p, θcone_p and v_p against a 4096-node reference, per node count.
/// Run: cargo test -p fiberlut-bake --lib model::deon14::tests::measure_node_error -- --ignored --nocapture
#[test]
#[ignore]
fn measure_node_error() {
    let phis: Vec<f64> = (0..=360).map(|k| -PI + k as f64 * PI / 180.0).collect();
    for &nodes in &[64, 128, 192, 256, 384, 512] {
        let mut worst = [[0.0f64; 3]; 3];
        for &beta in &[0.02, 0.05, 0.1, 0.3] {
            for &ti in &[0.0, 0.5, 1.2] {
                let p = params(1.55, beta, 2.0, 0.0);
                let m = Deon14::with_options(p, Deon14Options { nodes }).unwrap();
                let r = Deon14::with_options(p, Deon14Options { nodes: 4096 }).unwrap();
                let got: Vec<_> = phis.iter().map(|&f| m.lobe_params(ti, f)).collect();
                let want: Vec<_> = phis.iter().map(|&f| r.lobe_params(ti, f)).collect();
                for l in 0..3 {
                    let peak = want.iter().map(|x| x[l].n.0[0]).fold(0.0, f64::max);
                    for (g, w) in got.iter().zip(&want) {
                        let (g, w) = (g[l], w[l]);
                        worst[l][0] = worst[l][0].max((g.n.0[0] - w.n.0[0]).abs() / peak);
                        if w.n.0[0] > 1e-2 * peak {
                            worst[l][1] = worst[l][1].max((g.cone - w.cone).abs());
                            worst[l][2] = worst[l][2].max((g.v - w.v).abs() / w.v);
                        }
                    }
                }
            }
        }
        println!(
            "{:4} nodes: |ΔN|/peak R {:.1e} TT {:.1e} TRT {:.1e}; |Δcone| TT {:.1e} TRT {:.1e}; |Δv|/v TT {:.1e} TRT {:.1e}",
            nodes, worst[0][0], worst[1][0], worst[2][0], worst[1][1], worst[2][1], worst[1][2], worst[2][2]
        );
    }
}

/// Timing of lobe_params (new φ, cached θi), of a new θi (slice build) and of eval.
/// Run: cargo test -p fiberlut-bake --lib model::deon14::tests::measure_timing -- --ignored --nocapture
#[test]
#[ignore]
fn measure_timing() {
    for &beta in &[0.02, 0.1, 0.3] {
        let m = model(1.55, beta, 2.0, 0.5);
        let n = 20_000;
        let t0 = std::time::Instant::now();
        let mut acc = 0.0;
        for k in 0..n {
            acc += m.lobe_params(0.4, -PI + 2.0 * PI * k as f64 / n as f64)[1].cone;
        }
        let per_phi = t0.elapsed().as_secs_f64() / n as f64;
        let t0 = std::time::Instant::now();
        for k in 0..2000 {
            acc += m.lobe_params(-1.5 + 3.0 * k as f64 / 2000.0, 0.3)[1].cone;
        }
        let per_theta = t0.elapsed().as_secs_f64() / 2000.0;
        let t0 = std::time::Instant::now();
        for k in 0..n {
            let a = Angles {
                theta_i: 0.4,
                theta_o: -1.5 + 3.0 * k as f64 / n as f64,
                phi: 0.3,
            };
            acc += m.eval(&a).total().0[0];
        }
        let per_eval = t0.elapsed().as_secs_f64() / n as f64;
        println!("β={beta}: lobe_params new φ {:.2} µs, new θi {:.2} µs, eval (cached φ) {:.3} µs ({acc:.1})",
            per_phi * 1e6, per_theta * 1e6, per_eval * 1e6);
    }
}

#[test]
fn lobe_energies_match_smooth_reference_physics_5_4() {
    // deon14's lobe albedos are the smooth-fiber Ē_p = ½∫A_p dh at every β (the roughness
    // only redistributes energy in φ and θo); docs/theory.md §5.4 table, η = 1.55.
    // Midpoint rule in γi, n = 256: Euler–Maclaurin error (Δ²/24)|g′(π/2) − g′(−π/2)| with
    // g = A_p cos γ, |g′| ≤ 1 at the ends, i.e. ≤ Δ²/12 = 1.25e-5 absolute; plus the table's
    // 6 significant digits.
    let dg = PI / 256.0;
    let mut worst = 0.0f64;
    for (td, sa, want) in PHYSICS_5_4 {
        let a = model(1.55, 0.1, 0.0, sa).albedo(td * DEG);
        for p in 0..4 {
            let err = (a[p].0[0] - want[p]).abs();
            worst = worst.max(err / want[p]);
            assert!(
                err < dg * dg / 12.0 + 1e-6 * want[p],
                "θ={td} σa={sa} p={p}: {} vs {}",
                a[p].0[0],
                want[p]
            );
        }
    }
    println!("lobe energies vs docs/theory.md §5.4: max relative error {worst:.2e}");
}

/// The root h ∈ [lo, hi] of Φ_p(h) = φ + 2π [p = 2] (unwrapped: Φ_1 ∈ (0, 2π) and
/// Φ_2 ∈ (π, 3π) for the cases used), by bisection (Φ_p monotone there).
fn root(p: u32, ti: f64, phi: f64, lo: f64, hi: f64) -> f64 {
    let target = if p == 2 { phi + 2.0 * PI } else { phi };
    let f = |h: f64| Entry::new(h, 1.55, ti).phi(p) - target;
    let (mut a, mut b) = (lo, hi);
    assert!(f(a) * f(b) < 0.0, "no root in [{lo}, {hi}]");
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if f(a) * f(m) <= 0.0 {
            b = m;
        } else {
            a = m;
        }
    }
    0.5 * (a + b)
}

#[test]
fn small_beta_limit_widths() {
    // α = 0, β → 0: the mixture collapses onto the root h(φ), and v_TT → β² (cos γi −
    // η′ cos γt)², v_TRT → β² [(cos γi − η′ cos γt)² + 2 η′² cos² γt] (docs/models.md "TT and TRT: cone and variance"),
    // written here from the Bravais index, independently of Chain.
    // The mixture averages v_k(h) over an h-window of width ∝ β (wide near the silhouette,
    // where 1/k is large): the error is O(β²), 2.4e-3 at β = 0.005 for TRT near its edge.
    // β = 0.001 and 2048 nodes (so the resolution floor stays below the physical width).
    let beta = 0.001;
    let m =
        Deon14::with_options(params(1.55, beta, 0.0, 0.0), Deon14Options { nodes: 2048 }).unwrap();
    let cases = [
        (1u32, 0.3, PI),
        (1, 0.3, 2.5),
        (1, 0.3, 2.0),
        (1, 1.0, 2.2),
        (2, 60.0 * DEG, 0.5),
        (2, 60.0 * DEG, 1.2),
        (2, 60.0 * DEG, -0.8),
    ];
    for (p, ti, phi) in cases {
        let h = if phi == PI {
            0.0
        } else {
            root(p, ti, phi, -0.999999, 0.999999)
        };
        let ep = bravais_index(1.55, ti);
        let gi = h.asin();
        let gt = (h / ep).asin();
        let k = gi.cos() - ep * gt.cos();
        let want = if p == 1 {
            beta * beta * k * k
        } else {
            beta * beta * (k * k + 2.0 * ep * ep * gt.cos().powi(2))
        };
        let got = m.lobe_params(ti, phi)[p as usize].v;
        let rel = (got - want).abs() / want;
        assert!(
            rel < 1e-3,
            "p={p} θi={ti} φ={phi}: v {got} vs {want} ({rel:.1e})"
        );
        // And the cone stays on −θi.
        assert!((m.lobe_params(ti, phi)[p as usize].cone + ti).abs() < 1e-12);
    }
    // The R width is the seed's for every β.
    assert!(
        (m.lobe_params(0.3, 1.0)[0].v - 2.0 * beta * beta * 0.5f64.cos().powi(2)).abs() < 1e-15
    );
}

#[test]
fn small_beta_limit_azimuthal_densities() {
    // β → 0: N_R → ¼ |cos(φ/2)| F(η, cos θi |cos(φ/2)|) (docs/theory.md §1.5) and
    // N_TT → ½ A_TT(h)/|Φ′(h)| at the single root.
    let m = model(1.55, 0.005, 0.0, 0.3);
    for &ti in &[0.0f64, 0.4, 1.1] {
        for &phi in &[0.0f64, 0.7, -1.5, 2.4] {
            let c = (0.5 * phi).cos().abs();
            let want = 0.25 * c * fresnel_dielectric(ti.cos() * c, 1.55);
            let got = m.lobe_params(ti, phi)[0].n.0[0];
            assert!(
                (got - want).abs() < 1e-3 * want,
                "R θi={ti} φ={phi}: {got} vs {want}"
            );
        }
        for &phi in &[2.0, 2.6, 3.0] {
            if ti > 1.0 && phi < 2.1 {
                continue;
            }
            let h = root(1, ti, phi, 0.0, 0.999999);
            let e = Entry::new(h, 1.55, ti);
            let a = attenuations(&e, 1.55, Rgb::splat(0.3))[1].0[0];
            let want = 0.5 * a / dphi_dh(1, h, 1.55, ti).abs();
            let got = m.lobe_params(ti, phi)[1].n.0[0];
            assert!(
                (got - want).abs() < 1e-3 * want,
                "TT θi={ti} φ={phi}: {got} vs {want}"
            );
        }
    }
}

#[test]
fn mirror_symmetry_phi() {
    for &(beta, alpha, sa) in &[(0.02, 2.0, 0.0), (0.3, -8.0, 0.7), (0.9, 10.0, 5.0)] {
        let m = model(1.55, beta, alpha, sa);
        for &ti in &[-1.2, 0.0, 0.5, 1.4] {
            for k in 0..=24 {
                let phi = k as f64 * PI / 24.0;
                let (a, b) = (m.lobe_params(ti, phi), m.lobe_params(ti, -phi));
                for p in 0..4 {
                    for c in 0..3 {
                        let (x, y) = (a[p].n.0[c], b[p].n.0[c]);
                        assert!(
                            (x - y).abs() <= 1e-12 * x.abs().max(1e-300),
                            "N p={p} φ={phi}"
                        );
                    }
                    assert!((a[p].cone - b[p].cone).abs() < 1e-12, "cone p={p} φ={phi}");
                    assert!((a[p].v - b[p].v).abs() <= 1e-12 * a[p].v, "v p={p} φ={phi}");
                }
            }
        }
    }
}

#[test]
fn robust_on_extreme_grid() {
    let half = FRAC_PI_2;
    let thetas = [-half, -0.7, 0.0, 0.7, half];
    let phis = [0.0, PI / 2.0, -PI / 2.0, PI, -PI];
    let mut evals = 0;
    for &eta in &[1.01, 1.55, 3.0] {
        for &beta in &[0.0, 1e-3, 0.3, 1.0] {
            for &alpha in &[-10.0, 0.0, 10.0] {
                for &sa in &[0.0, 1e3] {
                    let m = model(eta, beta, alpha, sa);
                    for &ti in &thetas {
                        let al = m.albedo(ti);
                        for x in al {
                            assert!(
                                x.is_finite()
                                    && x.0.iter().all(|&c| (0.0..=1.0 + 1e-12).contains(&c))
                            );
                        }
                        for &phi in &phis {
                            let lp = m.lobe_params(ti, phi);
                            for q in lp {
                                assert!(q.n.is_finite() && q.n.0.iter().all(|&c| c >= 0.0));
                                assert!(q.cone.is_finite() && q.cone.abs() <= half);
                                assert!(q.v.is_finite() && q.v > 0.0);
                            }
                            for &to in &thetas {
                                let s = m.eval(&Angles::new(ti, to, phi).unwrap());
                                for l in s.lobes {
                                    assert!(
                                        l.value.is_finite() && l.value.0.iter().all(|&c| c >= 0.0),
                                        "η={eta} β={beta} α={alpha} σa={sa} θi={ti} θo={to} φ={phi}: {l:?}"
                                    );
                                }
                                evals += 1;
                            }
                        }
                    }
                }
            }
        }
    }
    assert_eq!(evals, 3 * 4 * 3 * 2 * 5 * 5 * 5);
    // β = 0 (a smooth fiber) is legal and stays finite.
    let m = model(1.55, 0.0, 2.0, 0.0);
    let s = m.eval(&Angles::new(0.3, -0.3, 1.0).unwrap());
    assert!(s.total().is_finite());
}

#[test]
fn invalid_parameters_are_named() {
    let base = FiberParams::default();
    let cases: [(FiberParams, &str); 7] = [
        (FiberParams { eta: 1.0, ..base }, "eta"),
        (
            FiberParams {
                eta: f64::NAN,
                ..base
            },
            "eta",
        ),
        (FiberParams { beta: -0.1, ..base }, "beta"),
        (
            FiberParams {
                beta: f64::INFINITY,
                ..base
            },
            "beta",
        ),
        (
            FiberParams {
                alpha: f64::NAN,
                ..base
            },
            "alpha",
        ),
        (
            FiberParams {
                alpha: 40.0 * DEG,
                ..base
            },
            "alpha",
        ),
        (
            FiberParams {
                sigma_a: Rgb::new(0.1, -1.0, 0.0),
                ..base
            },
            "sigma_a",
        ),
    ];
    for (p, name) in cases {
        let e = Deon14::new(p).unwrap_err();
        assert_eq!(e.name, name);
        assert!(e.to_string().contains(name));
    }
    assert!(Deon14::new(base).is_ok());
}

#[test]
fn fast_kernel_equals_wrapped_gaussian() {
    for &sigma in &[1e-4, 0.01, 0.1, 0.3, 0.35, 0.5, 2.0, f64::INFINITY] {
        // The model calls it only within 8.9σ of the node (farther nodes are skipped).
        for k in 0..=100 {
            let d = (k as f64 * PI / 100.0).min(8.9 * sigma);
            let (a, b) = (azimuthal_kernel(d, sigma), wrapped_gaussian(d, sigma));
            // Equal up to rounding of the exponent (−d²/2σ² is computed differently).
            let z = d / sigma;
            let peak = 1.0 / (sigma * (2.0 * PI).sqrt());
            assert!(
                (a - b).abs() <= 1e-13 * (1.0 + z * z) * b + 1e-17 * peak,
                "σ={sigma} d={d}: {a} vs {b}"
            );
        }
    }
}

#[test]
fn residual_lobe() {
    // Uniform in φ with ∫ N_res dφ = Ē_res; cone on −θi without tilt, shifted toward the tip
    // by alpha > 0 (the p = 3 chain), width growing with β.
    let m = model(1.55, 0.2, 0.0, 0.0);
    let ti = 0.5;
    let a = m.albedo(ti)[3];
    let r0 = m.lobe_params(ti, 0.0)[3];
    let r1 = m.lobe_params(ti, 2.0)[3];
    assert_eq!(r0, r1);
    assert!((r0.n.0[0] * 2.0 * PI - a.0[0]).abs() < 1e-15);
    assert!((r0.cone + ti).abs() < 1e-12);
    let wide = model(1.55, 0.4, 0.0, 0.0).lobe_params(ti, 0.0)[3];
    assert!((wide.v / r0.v - 4.0).abs() < 1e-9, "v ∝ β²");
    let tilted = model(1.55, 0.2, 3.0, 0.0).lobe_params(ti, 0.0)[3];
    assert!(tilted.cone > r0.cone + 0.1);
}

#[test]
fn first_order_widths_match_sampled_slopes_through_exact_tracer() {
    // Gaussian slopes of variance β²/2 (Beckmann's per-axis slope variance) at every
    // interface, pushed through the exact tracer. In-plane slopes alone: the sd of φo must
    // match Chain's σ_φ (the width of D). Axial slopes alone: the sd of sin θo must match
    // √v · cos θi (the lobe variance). Small β, so first order holds.
    let mut rng = SplitMix64::new(7);
    let mut gauss = move || {
        let (u1, u2) = (rng.next_f64().max(1e-300), rng.next_f64());
        (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
    };
    let beta = 0.004;
    let s = beta / 2f64.sqrt();
    let n = 20_000;
    let mut sample = |ti: f64, h: f64, p: usize, axial: bool, in_plane: bool| {
        let (sin0, phi0) = trace(ti, h, 1.55, p, &[0.0; 4], &[0.0; 4]);
        let (mut m_phi, mut m_sin) = (0.0, 0.0);
        for _ in 0..n {
            let d: Vec<f64> = (0..4)
                .map(|_| if axial { s * gauss() } else { 0.0 })
                .collect();
            let e: Vec<f64> = (0..4)
                .map(|_| if in_plane { s * gauss() } else { 0.0 })
                .collect();
            let (so, po) = trace(ti, h, 1.55, p, &d, &e);
            m_phi += wrap_angle(po - phi0).powi(2);
            m_sin += (so - sin0).powi(2);
        }
        ((m_phi / n as f64).sqrt(), (m_sin / n as f64).sqrt())
    };
    for &(ti, h) in &[(0.3, 0.0), (0.3, 0.5), (1.0, -0.4)] {
        let ch = Chain::new(ti, f64::asin(h), 1.55);
        for p in 0..3usize {
            let (sd_phi, sd_sin0) = sample(ti, h, p, false, true);
            let (_, sd_sin) = sample(ti, h, p, true, false);
            let want_phi = ch.sigma_phi(p, beta);
            let want_sin = if p == 0 {
                2f64.sqrt() * beta * ti.cos() * f64::asin(h).cos()
            } else {
                ch.variance(p, ti, beta).sqrt() * ti.cos()
            };
            // Sampling error of an sd from 20 000 samples: 0.5%; allow 3%.
            assert!(
                (sd_phi / want_phi - 1.0).abs() < 0.03,
                "φ θi={ti} h={h} p={p}: {sd_phi} vs {want_phi}"
            );
            assert!(
                (sd_sin / want_sin - 1.0).abs() < 0.03,
                "sin θi={ti} h={h} p={p}: {sd_sin} vs {want_sin}"
            );
            // In-plane slopes leave sin θo unchanged (Bravais: normals ⊥ u keep d·u ratios).
            assert!(sd_sin0 < 1e-3 * want_sin, "θi={ti} h={h} p={p}: {sd_sin0}");
        }
    }
    // What D's width leaves out: axial slopes also turn the azimuth (by 2δ tan θi sin γ for R),
    // so the full first-order azimuthal sd of R is √2 β √(1 + tan²θi sin²γ). Pinned here
    // (docs/models.md, deon14 "Validity"): 18% wider than σ_φ at θi = 1, h = −0.4.
    for &(ti, h) in &[(0.3, 0.5), (1.0, -0.4)] {
        let (sd_phi, _) = sample(ti, h, 0, true, true);
        let want = 2f64.sqrt() * beta * (1.0 + (ti.tan() * h).powi(2)).sqrt();
        assert!(
            (sd_phi / want - 1.0).abs() < 0.03,
            "R full θi={ti} h={h}: {sd_phi} vs {want}"
        );
    }
    // The R azimuthal width is the seed's √2 β (a mirror doubles the in-plane slope).
    assert!((Chain::new(0.7, 0.3, 1.55).sigma_phi(0, 0.1) - 2f64.sqrt() * 0.1).abs() < 1e-15);
}

#[test]
fn widths_agree_with_independent_rough_cylinder_mc() {
    // docs/theory.md §5.6: microfacet MC at η = 1.55, β = 0.08, θi = 0.3, alpha = 0, θ-sd per φ
    // bin, ±2% noise on widths. The model's √v (first order, mixed over h) must agree to 4%.
    let m = model(1.55, 0.08, 0.0, 0.0);
    // Per lobe p: (φ, MC √v).
    let rows: [(usize, &[(f64, f64)]); 3] = [
        (0, &[(0.13, 0.112), (1.44, 0.085), (2.49, 0.036)]),
        (1, &[(3.01, 0.0480), (2.49, 0.057), (1.96, 0.073)]),
        (2, &[(0.13, 0.176)]),
    ];
    for (p, row) in rows {
        for &(phi, mc) in row {
            let got = m.lobe_params(0.3, phi)[p].v.sqrt();
            assert!(
                (got / mc - 1.0).abs() < 0.04,
                "p={p} φ={phi}: √v {got} vs MC {mc}"
            );
        }
    }
}
