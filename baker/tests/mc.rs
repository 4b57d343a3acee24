//! Tests of the Monte Carlo ground truth (docs/theory.md §3.9). Every comparison is
//! against an independent reference (the shared smooth-fiber physics, the seed's closed forms)
//! or a symmetry the simulation does not build in, with tolerances in standard errors.

// Channel loops index several RGB arrays at once; an index reads better than zips here.
#![allow(clippy::needless_range_loop)]

use fiberlut::{Lobe, Rgb};
use fiberlut_bake::mc::fit::fit_lobe;
use fiberlut_bake::mc::path::{Cause, Projection, Scattering};
use fiberlut_bake::mc::{json::to_json, simulate, McConfig, McResult};
use fiberlut_bake::physics::attenuation::attenuations;
use fiberlut_bake::physics::fresnel::fresnel_dielectric;
use fiberlut_bake::physics::geometry::Entry;
use fiberlut_bake::physics::quadrature::GaussLegendre;
use fiberlut_bake::FiberParams;

const ETA: f64 = 1.55;

fn params(beta: f64, alpha_deg: f64, sigma_a: [f64; 3]) -> FiberParams {
    FiberParams {
        eta: ETA,
        beta,
        alpha: alpha_deg.to_radians(),
        sigma_a: Rgb(sigma_a),
        ..FiberParams::default()
    }
}

/// A run in the default mode (multiple scattering on the microsurface).
fn run(
    theta_deg: f64,
    p: FiberParams,
    paths: u64,
    bins_theta_o: usize,
    bins_phi: usize,
) -> McResult {
    run_in(
        Scattering::Multiple,
        theta_deg,
        p,
        paths,
        bins_theta_o,
        bins_phi,
    )
}

/// A run with single scattering on the microsurface.
fn run_single(
    theta_deg: f64,
    p: FiberParams,
    paths: u64,
    bins_theta_o: usize,
    bins_phi: usize,
) -> McResult {
    run_in(
        Scattering::Single,
        theta_deg,
        p,
        paths,
        bins_theta_o,
        bins_phi,
    )
}

fn run_in(
    scattering: Scattering,
    theta_deg: f64,
    p: FiberParams,
    paths: u64,
    bins_theta_o: usize,
    bins_phi: usize,
) -> McResult {
    let mut cfg = McConfig::new(theta_deg.to_radians(), p, paths);
    cfg.bins_theta_o = bins_theta_o;
    cfg.bins_phi = bins_phi;
    cfg.scattering = scattering;
    simulate(&cfg, &|_| {}).expect("valid configuration")
}

/// ½∫A_p dh of the smooth fiber from the shared physics (docs/theory.md §1.5), by composite
/// Gauss–Legendre in γ (h = sin γ, dh = cos γ dγ; smooth in γ up to the silhouette).
fn smooth_energies(theta: f64, sigma_a: [f64; 3]) -> [[f64; 3]; 4] {
    let gl = GaussLegendre::new(48);
    let mut e = [[0.0; 3]; 4];
    let panels = 16;
    let hp = core::f64::consts::FRAC_PI_2;
    for k in 0..panels {
        let a = -hp + 2.0 * hp * k as f64 / panels as f64;
        let b = a + 2.0 * hp / panels as f64;
        for (g, w) in gl.mapped(a, b) {
            let ap = attenuations(&Entry::new(libm::sin(g), ETA, theta), ETA, Rgb(sigma_a));
            for p in 0..4 {
                for c in 0..3 {
                    e[p][c] += 0.5 * w * libm::cos(g) * ap[p].0[c];
                }
            }
        }
    }
    e
}

#[test]
fn smooth_reference_reproduces_physics_table() {
    // docs/theory.md §5.4 (σa = 0 and 0.5 columns).
    let rows = [
        (0.0, 0.0, [0.0749553, 0.861791, 0.0556718, 0.00758185]),
        (30.0, 0.0, [0.0861808, 0.842768, 0.0614188, 0.00963236]),
        (60.0, 0.0, [0.173474, 0.697349, 0.102011, 0.0271664]),
        (30.0, 0.5, [0.0861808, 0.310927, 0.00894786, 0.00050728]),
    ];
    for (t, s, want) in rows {
        let e = smooth_energies(f64::to_radians(t), [s; 3]);
        for p in 0..4 {
            assert!(
                (e[p][0] - want[p]).abs() < 2e-6 * want[p].max(0.01) * 100.0,
                "θ={t} σ={s} p={p}: {} vs {}",
                e[p][0],
                want[p]
            );
        }
    }
}

/// β → 0: every lobe's albedo matches ½∫A_p dh within 3 standard errors (docs/theory.md §3.9.1),
/// in every RGB channel, with absorption at θi = 0 (§3.9.6).
#[test]
fn smooth_limit_lobe_albedos() {
    let cases = [
        (0.0, [0.0; 3]),
        (30.0, [0.0; 3]),
        (60.0, [0.0; 3]),
        (0.0, [0.0, 0.5, 2.0]),
    ];
    for (t, s) in cases {
        let r = run(t, params(1e-4, 0.0, s), 1_000_000, 8, 8);
        let want = smooth_energies(f64::to_radians(t), s);
        for l in Lobe::ALL {
            let a = r.lobe(l);
            for c in 0..3 {
                let (got, se, w) = (a.albedo[c], a.stderr[c], want[l.index()][c]);
                assert!(se > 0.0 || w < 1e-9, "θ={t} {l} c={c}: zero stderr");
                assert!(
                    (got - w).abs() <= 3.0 * se,
                    "θi={t} σa={s:?} {l}[{c}]: MC {got} ± {se} vs smooth {w}"
                );
            }
        }
    }
}

/// β → 0: the R azimuthal distribution is ¼cos(φ/2) F(η, cos θi cos(φ/2)) (docs/theory.md §1.5).
/// Each bin within 4σ, and χ² over the bins below the 0.1% critical value.
#[test]
fn smooth_limit_r_azimuthal_distribution() {
    for t in [0.0f64, 30.0, 60.0] {
        let ti = t.to_radians();
        let r = run(t, params(1e-4, 0.0, [0.0; 3]), 1_000_000, 8, 24);
        let gl = GaussLegendre::new(16);
        let mut chi2 = 0.0;
        for f in fit_lobe(&r, Lobe::R) {
            let f = f.expect("every R bin is reached");
            let want = gl.integrate(f.phi_lo, f.phi_hi, |phi| {
                let c = libm::cos(0.5 * phi);
                0.25 * c * fresnel_dielectric(libm::cos(ti) * c, ETA)
            }) / (f.phi_hi - f.phi_lo);
            let z = (f.n.mean() - want) / f.n_stderr;
            assert!(
                z.abs() < 4.0,
                "θi={t} φ∈[{:.1},{:.1}]°: N_R {} vs {want} (z = {z:.2})",
                f.phi_lo.to_degrees(),
                f.phi_hi.to_degrees(),
                f.n.mean()
            );
            chi2 += z * z;
        }
        // χ²(24 dof) at p = 0.001 is 51.18.
        assert!(chi2 < 51.18, "θi={t}: χ² = {chi2}");
    }
}

/// Single scattering: Σ albedo + lost = 1 to 1e-12 for σa = 0 everywhere, and lost ≤ 5%
/// wherever the single-scattering Smith model keeps it so: β ≤ 0.1 for θi ≤ 60°, β = 0.2 for θi ≤ 30°.
/// (At β = 0.2 the loss is 6.6% at θi = 45° and 10.9% at θi = 60°: internal TIR trapping
/// followed by masked internal reflections; see docs/mc.md.)
#[test]
fn energy_accounting_single_scattering() {
    for beta in [0.05, 0.1, 0.2] {
        for t in [0.0, 30.0, 60.0] {
            for alpha in [0.0, 3.0] {
                let r = run_single(t, params(beta, alpha, [0.0; 3]), 100_000, 8, 8);
                let tot = r.total_albedo();
                for c in 0..3 {
                    assert!(
                        (tot[c] + r.lost[c] - 1.0).abs() < 1e-12,
                        "β={beta} θi={t} α={alpha}: {} + {} - 1 = {:e}",
                        tot[c],
                        r.lost[c],
                        tot[c] + r.lost[c] - 1.0
                    );
                    assert!(
                        r.lost[c] > 0.0,
                        "β={beta} θi={t}: masking must lose something"
                    );
                    // Without tilt, the tilt-only causes cannot occur (docs/mc.md).
                    if alpha == 0.0 {
                        for cause in [
                            Cause::BackFacingScale,
                            Cause::ReEntering,
                            Cause::InconsistentChord,
                        ] {
                            assert_eq!(r.lost_by_cause[cause as usize][c], 0.0, "{cause:?}");
                        }
                    }
                    let parts: f64 = r.lost_by_cause.iter().map(|x| x[c]).sum();
                    assert!(parts > 0.0 && parts.is_finite());
                    if beta <= 0.1 || t <= 30.0 {
                        assert!(
                            r.lost[c] <= 0.05,
                            "β={beta} θi={t} α={alpha}: lost {}",
                            r.lost[c]
                        );
                    }
                }
            }
        }
    }
    // Projection::Meso books the risers' share 1 − ρ as lost: the identity still holds.
    for t in [-40.0, 0.0, 60.0] {
        for scattering in [Scattering::Single, Scattering::Multiple] {
            let mut cfg = McConfig::new(f64::to_radians(t), params(0.2, 3.0, [0.0; 3]), 50_000);
            cfg.projection = Projection::Meso;
            cfg.scattering = scattering;
            let r = simulate(&cfg, &|_| {}).unwrap();
            assert!(
                (r.total_albedo()[0] + r.lost[0] - 1.0).abs() < 1e-12,
                "meso θi={t} {scattering:?}"
            );
        }
    }
    // With absorption the books no longer close: the absorbed energy is neither.
    let r = run_single(30.0, params(0.1, 2.0, [0.0, 0.3, 1.0]), 100_000, 8, 8);
    let tot = r.total_albedo();
    assert!((tot[0] + r.lost[0] - 1.0).abs() < 1e-12);
    assert!(tot[0] > tot[1] + 0.05 && tot[1] > tot[2] + 0.05, "{tot:?}");
}

/// The β, θi (degrees) and alpha (degrees) of the white-furnace grid.
const FURNACE_BETA: [f64; 6] = [0.05, 0.1, 0.2, 0.3, 0.5, 0.8];
const FURNACE_THETA: [f64; 4] = [0.0, 30.0, 60.0, 80.0];
const FURNACE_ALPHA: [f64; 2] = [0.0, 3.0];

/// Where the tilted fiber traps light: with alpha = 3°, β ≤ 0.1 and θi ≤ 30°, internal rays
/// drift toward the fiber axis (each reflection off the tilted mesonormal adds to their axial
/// component) faster than the roughness walk brings them back, and stay trapped by total
/// internal reflection past `path::MAX_SEGMENTS_MULTIPLE` segments (docs/mc.md, "Multiple
/// scattering").
fn tilt_trap(beta: f64, theta_deg: f64, alpha_deg: f64) -> bool {
    alpha_deg != 0.0 && beta <= 0.1 && theta_deg <= 30.0
}

/// White furnace of the default mode (σa = 0): Σ albedo + lost = 1 to 1e-12 on the whole
/// grid, and lost ≤ 0.1% everywhere except the tilt trap ([`tilt_trap`], kept in
/// `white_furnace_tilt_trap`). With the walk every path carries weight 1 or is lost whole
/// (caps only), so `lost` is a binomial fraction: 20 000 paths resolve 0.1% to ±0.022% (1σ),
/// and a true loss of 0.2% fails with probability 1 − 1e-5.
#[test]
fn white_furnace_multiple_scattering() {
    furnace(|b, t, a| !tilt_trap(b, t, a));
}

/// The corner of the furnace grid where the tilted geometry traps light: lost is 0.2–2.6%
/// (20 000 paths, all of it `segment_cap`), so this FAILS; kept so that the discrepancy stays
/// visible and re-checkable (`cargo test -p fiberlut-bake --test mc -- --ignored`).
#[test]
#[ignore = "known discrepancy: light trapped by the tilt at alpha = 3 deg, beta <= 0.1, theta_i <= 30 deg"]
fn white_furnace_tilt_trap() {
    furnace(tilt_trap);
}

fn furnace(select: impl Fn(f64, f64, f64) -> bool) {
    let mut failures = Vec::new();
    for beta in FURNACE_BETA {
        for t in FURNACE_THETA {
            for alpha in FURNACE_ALPHA {
                if !select(beta, t, alpha) {
                    continue;
                }
                let r = run(t, params(beta, alpha, [0.0; 3]), 20_000, 4, 4);
                let tot = r.total_albedo()[0];
                assert!(
                    (tot + r.lost[0] - 1.0).abs() < 1e-12,
                    "β={beta} θi={t} α={alpha}: {tot} + {} ≠ 1",
                    r.lost[0]
                );
                if r.lost[0] > 1e-3 {
                    let causes: Vec<String> = Cause::ALL
                        .iter()
                        .filter(|&&c| r.lost_by_cause[c as usize][0] != 0.0)
                        .map(|&c| format!("{}={:.5}", c.name(), r.lost_by_cause[c as usize][0]))
                        .collect();
                    failures.push(format!(
                        "β={beta} θi={t} α={alpha}: lost {:.5} ({})",
                        r.lost[0],
                        causes.join(", ")
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "lost > 0.1%:\n{}", failures.join("\n"));
}

/// The furnace table of docs/mc.md, single against multiple scattering, 1e6 paths per cell:
/// `cargo test --release -p fiberlut-bake --test mc furnace_table -- --ignored --nocapture`.
#[test]
#[ignore = "prints the docs/mc.md furnace table (about 100 M paths)"]
fn furnace_table() {
    println!("| alpha | β | mode | θi = 0° | 30° | 60° | 80° |");
    println!("|---|---|---|---|---|---|---|");
    for alpha in FURNACE_ALPHA {
        for beta in FURNACE_BETA {
            for scattering in [Scattering::Single, Scattering::Multiple] {
                let cells: Vec<String> = FURNACE_THETA
                    .iter()
                    .map(|&t| {
                        let r = run_in(
                            scattering,
                            t,
                            params(beta, alpha, [0.0; 3]),
                            1_000_000,
                            4,
                            4,
                        );
                        format!("{:.5} ± {:.5}", r.lost[0], r.lost_stderr[0])
                    })
                    .collect();
                println!(
                    "| {alpha}° | {beta} | {} | {} |",
                    scattering.name(),
                    cells.join(" | ")
                );
            }
        }
    }
}

/// Uniform average of f over [a, b] (for bin averages of the seed's closed forms).
fn bin_avg(a: f64, b: f64, f: impl Fn(f64) -> f64) -> f64 {
    GaussLegendre::new(8).integrate(a, b, f) / (b - a)
}

/// The seed's R lobe at β = 0.1: √v_R = √2 β cos(φ/2) within 5% for φ < 150° (default mode),
/// and with alpha = 3° the fitted cone of single scattering follows the talk's formula within
/// 0.3° (docs/theory.md §2.5.1).
#[test]
fn seed_r_lobe_width_and_tilted_cone() {
    let beta = 0.1;
    for t in [0.0f64, 30.0] {
        let ti = t.to_radians();
        let r = run(t, params(beta, 0.0, [0.0; 3]), 3_000_000, 8, 18);
        for f in fit_lobe(&r, Lobe::R).into_iter().flatten() {
            if f.phi_hi > 150f64.to_radians() + 1e-9 {
                continue;
            }
            let want = bin_avg(f.phi_lo, f.phi_hi, |p| {
                2.0 * beta * beta * libm::cos(0.5 * p).powi(2)
            })
            .sqrt();
            let got = f.v.sqrt();
            assert!(
                (got / want - 1.0).abs() < 0.05,
                "θi={t} φ∈[{:.0},{:.0}]°: √v_R {got} vs {want}",
                f.phi_lo.to_degrees(),
                f.phi_hi.to_degrees()
            );
        }
        let alpha = 3f64.to_radians();
        let a = -alpha;
        // The talk's formula itself is off the exact tilted mirror by up to −0.17° here (it takes
        // the reflected azimuth as 2γ); with roughness the MC sits ≈ 0.25° below it near
        // φ ≈ 90°–140° at θi = 30°, so the cone noise must be well under 0.05°.
        // Single scattering: the talk's cone is a single-reflection formula, and 10M tilted
        // paths in the default mode spend most of their time in the tilt trap (docs/mc.md).
        let r = run_single(t, params(beta, 3.0, [0.0; 3]), 10_000_000, 8, 18);
        for f in fit_lobe(&r, Lobe::R).into_iter().flatten() {
            if f.phi_hi > 150f64.to_radians() + 1e-9 {
                continue;
            }
            let want = bin_avg(f.phi_lo, f.phi_hi, |p| {
                -libm::asin(
                    libm::sin(ti)
                        - 2.0
                            * libm::sin(a)
                            * (libm::cos(0.5 * p) * libm::cos(a) * libm::cos(ti)
                                + libm::sin(a) * libm::sin(ti)),
                )
            });
            assert!(
                (f.cone - want).abs().to_degrees() < 0.3,
                "θi={t} φ∈[{:.0},{:.0}]°: cone_R {:.3}° vs {:.3}°",
                f.phi_lo.to_degrees(),
                f.phi_hi.to_degrees(),
                f.cone.to_degrees(),
                want.to_degrees()
            );
        }
    }
}

/// Weighted mean of sin θo of one lobe over all φ.
fn lobe_mean_sin(r: &McResult, l: Lobe) -> (f64, f64) {
    let (mut w, mut s) = (0.0, 0.0);
    for b in &r.phi[l.index()] {
        if let Some(m) = b.mean_sin {
            w += b.weight;
            s += b.weight * m;
        }
    }
    (s / w, w)
}

/// alpha > 0 leans the scales toward the root: R moves toward the root (θo decreases) and
/// TT, TRT toward the tip (docs/theory.md §2.5.2, docs/conventions.md), by about the first-order
/// amounts 2α, 2(η−1)α and 2(2η−1)α at θi = 0.
#[test]
fn tilt_signs() {
    let alpha = 3.0f64;
    for t in [0.0, 30.0] {
        let flat = run(t, params(0.1, 0.0, [0.0; 3]), 400_000, 8, 18);
        let tilt = run(t, params(0.1, alpha, [0.0; 3]), 400_000, 8, 18);
        let d = |l| lobe_mean_sin(&tilt, l).0 - lobe_mean_sin(&flat, l).0;
        let a = alpha.to_radians() * libm::cos(f64::to_radians(t));
        let (dr, dtt, dtrt) = (d(Lobe::R), d(Lobe::Tt), d(Lobe::Trt));
        assert!(
            dr < -a,
            "θi={t}: R shift {dr} (want about −2α cos θi = {})",
            -2.0 * a
        );
        assert!(
            dtt > 0.3 * a,
            "θi={t}: TT shift {dtt} (want about +2(η−1)α cos θi)"
        );
        assert!(
            dtrt > 2.0 * a,
            "θi={t}: TRT shift {dtrt} (want about +2(2η−1)α cos θi)"
        );
    }
}

/// Reciprocity S(θi → θo, φ)/cos θo = S(θo → θi, φ)/cos θi per lobe (docs/theory.md §1.4c),
/// for the untilted fiber. The points sit at centres of bins uniform in sin θ so that both
/// runs read symmetric bins. (With tilt, the tilted-mesonormal-on-a-smooth-cylinder geometry of
/// docs/theory.md §3.1 is *not* exactly reciprocal: uniform h weights the entry by ωi·n, the facets
/// by ωi·n_a; see docs/mc.md and `reciprocity_with_tilt`.)
#[test]
fn reciprocity() {
    reciprocity_at(0.0, Projection::Macro);
}

/// With `Projection::Meso` (every interface weight times (ωin·n_a)/(ωin·n)) the tilted fiber is
/// reciprocal too: the same pairs and bins as `reciprocity_with_tilt`, which fails for `Macro`.
#[test]
fn reciprocity_with_tilt_meso_projection() {
    reciprocity_at(2.0, Projection::Meso);
}

/// docs/theory.md §1.4c claims reciprocity for any α. With alpha = 2° this simulator measures a
/// violation in R of the size of the first-order factor (ωi·n)(ωo·n_a)/((ωo·n)(ωi·n_a)) ≈ 1.04
/// at the second pair: kept, ignored, as the record of that discrepancy.
#[test]
#[ignore = "known discrepancy: the docs/theory.md §3.1 geometry is not reciprocal for alpha != 0"]
fn reciprocity_with_tilt() {
    reciprocity_at(2.0, Projection::Macro);
}

fn reciprocity_at(alpha: f64, projection: Projection) {
    let (k, l) = (20usize, 9usize);
    // sin θ at bin centres: −1 + (j + ½)·2/k.
    let centre = |j: usize| libm::asin(-1.0 + (j as f64 + 0.5) * 2.0 / k as f64);
    // (sin 0.15, sin −0.35) and (sin 0.45, sin −0.55): θo lies about one lobe width from the
    // cone −θi, near the lobes' inflection, so the finite bins bias both directions by < 1%.
    let pairs = [(11usize, 6usize), (14, 4)];
    let p = params(0.3, alpha, [0.0; 3]);
    let mut checked = 0;
    let mut failures = Vec::new();
    for (ja, jb) in pairs {
        let (ta, tb) = (centre(ja), centre(jb));
        let run_p = |t: f64| {
            let mut cfg = McConfig::new(t, p, 4_000_000);
            cfg.bins_theta_o = k;
            cfg.bins_phi = l;
            cfg.projection = projection;
            simulate(&cfg, &|_| {}).expect("valid configuration")
        };
        let (fwd, rev) = (run_p(ta), run_p(tb));
        for (lobe, phis) in [
            (Lobe::R, [1usize, 4]),
            (Lobe::Tt, [7, 8]),
            (Lobe::Trt, [0, 1]),
        ] {
            for jp in phis {
                let i_f = jb * l + jp;
                let i_r = ja * l + jp;
                let x = fwd.hist[lobe.index()][i_f][0] / libm::cos(tb);
                let sx = fwd.hist_stderr[lobe.index()][i_f] / libm::cos(tb);
                let y = rev.hist[lobe.index()][i_r][0] / libm::cos(ta);
                let sy = rev.hist_stderr[lobe.index()][i_r] / libm::cos(ta);
                let s = (sx * sx + sy * sy).sqrt();
                let what = format!(
                    "{lobe} θ=({:.2}°, {:.2}°) φ bin {jp}: S/cosθo {x:.6} vs reverse {y:.6}, \
                     ratio {:.4} ± {:.4} (z = {:.2})",
                    ta.to_degrees(),
                    tb.to_degrees(),
                    x / y,
                    s / y,
                    (x - y) / s
                );
                eprintln!("{what}");
                assert!(s < 0.05 * x, "{what}: too noisy");
                if (x - y).abs() >= 3.5 * s {
                    failures.push(what);
                }
                checked += 1;
            }
        }
    }
    assert!(
        failures.is_empty(),
        "not reciprocal within 3.5σ:\n{}",
        failures.join("\n")
    );
    assert_eq!(checked, 12);
}

/// The JSON (seconds aside) is bit-identical on one and on two threads.
#[test]
fn deterministic_across_thread_counts() {
    let mut cfg = McConfig::new(0.4, params(0.15, 2.0, [0.1, 0.2, 0.4]), 200_003);
    cfg.bins_phi = 12;
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let three = rayon::ThreadPoolBuilder::new()
        .num_threads(3)
        .build()
        .unwrap();
    let a = one.install(|| simulate(&cfg, &|_| {}).unwrap());
    let b = three.install(|| simulate(&cfg, &|_| {}).unwrap());
    assert_eq!(to_json(&a, 0.0), to_json(&b, 0.0));
    assert_eq!(a, b);
    cfg.seed = 2;
    let c = one.install(|| simulate(&cfg, &|_| {}).unwrap());
    assert_ne!(a.lobes, c.lobes, "the seed must matter");
}

/// Single scattering against the independent rough-cylinder MC of docs/theory.md §5.6 (θi = 0.3
/// rad, α = 0, separable Smith, Option A weights, 1e5 paths, "noise roughly ±0.001 on energies"): per-lobe energies
/// and W within 3·√(0.001² + se²). Only β where its cap (p ≤ 30) cannot matter: at β = 0.08
/// and 0.2, 0.2–0.5% of the energy exits after 30–64 segments here (TIR trapping), which the
/// reference counted as lost. This is the test that sees the exit masking G₁(ωo).
#[test]
fn matches_independent_rough_mc_of_theory_5_6() {
    let rows = [
        (0.02, [0.0771, 0.8529, 0.0553, 0.0120], 0.9973),
        (0.4, [0.0611, 0.6548, 0.0394, 0.1112], 0.8666),
    ];
    for (beta, lobes, w) in rows {
        let r = run_single(
            0.3f64.to_degrees(),
            params(beta, 0.0, [0.0; 3]),
            1_000_000,
            8,
            8,
        );
        for l in Lobe::ALL {
            let a = r.lobe(l);
            let tol = 3.0 * (1e-6 + a.stderr[0] * a.stderr[0]).sqrt();
            assert!(
                (a.albedo[0] - lobes[l.index()]).abs() <= tol,
                "β={beta} {l}: {} vs {} (tol {tol})",
                a.albedo[0],
                lobes[l.index()]
            );
        }
        let tot = r.total_albedo()[0];
        let tol = 3.0 * (1e-6 + r.lost_stderr[0] * r.lost_stderr[0]).sqrt();
        assert!((tot - w).abs() <= tol, "β={beta}: W {tot} vs {w}");
    }
}

/// Single scattering: TT and TRT widths against the independent MC of docs/theory.md §5.6 (β = 0.08, θi = 0.3 rad,
/// α = 0; "±2% on widths"): fitted √v within 3·√(0.02² + own relative noise²) (≈ 6%).
#[test]
fn tt_trt_widths_match_independent_mc_of_theory_5_6() {
    let r = run_single(
        0.3f64.to_degrees(),
        params(0.08, 0.0, [0.0; 3]),
        2_000_000,
        8,
        36,
    );
    // (lobe, φ bin of 5°, reference width): φ = 3.01, 2.49, 1.96 rad for TT, 0.13 for TRT.
    let rows = [
        (Lobe::Tt, 34usize, 0.0480),
        (Lobe::Tt, 28, 0.057),
        (Lobe::Tt, 22, 0.073),
        (Lobe::Trt, 1, 0.176),
    ];
    for (lobe, j, want) in rows {
        let fits = fit_lobe(&r, lobe);
        let f = fits[j].expect("bin reached");
        let got = f.v.sqrt();
        // Relative noise of a width from n effective samples is 1/√(2n); the bin's weight over
        // its standard error is √n.
        let sqrt_n = r.phi[lobe.index()][j].weight / r.phi[lobe.index()][j].weight_stderr;
        let own = 1.0 / (sqrt_n * 2f64.sqrt());
        let tol = 3.0 * (0.02f64.powi(2) + own * own).sqrt();
        assert!(
            (got / want - 1.0).abs() <= tol,
            "{lobe} φ bin {j}: √v {got} vs {want} (tol {tol})"
        );
    }
}

/// The histograms hold S (1/sr): Σ S·Ω_B over the bins is the lobe's albedo, and the φ
/// moments' weights sum to its mean-of-RGB albedo.
#[test]
fn histograms_are_normalized_by_exact_solid_angle() {
    let r = run(25.0, params(0.2, 2.0, [0.2, 0.5, 1.0]), 100_000, 16, 10);
    let omega = r.bin_solid_angle();
    assert!((omega - 2.0 * (2.0 / 16.0) * (core::f64::consts::PI / 10.0)).abs() < 1e-15);
    for l in Lobe::ALL {
        for c in 0..3 {
            let s: f64 = r.hist[l.index()].iter().map(|v| v[c] * omega).sum();
            let a = r.lobe(l).albedo[c];
            assert!(
                (s - a).abs() <= 1e-12 * a.max(1e-300),
                "{l}[{c}]: {s} vs {a}"
            );
        }
        let w: f64 = r.phi[l.index()].iter().map(|b| b.weight).sum();
        let mean = r.lobe(l).albedo.iter().sum::<f64>() / 3.0;
        assert!((w - mean).abs() <= 1e-12, "{l}: {w} vs {mean}");
    }
}

/// The default scene's Monte Carlo material, baked in-process exactly as `fiberlut bake` bakes
/// it, against fresh, independent Monte Carlo runs (seed 11, 4M paths, the report's 64 × 36
/// grid) at θi = 0°, 30°, 60°, 80° and at the midpoint of the node interval around each: per
/// θi the bins beyond 3σ (0.27% expected for a table equal to the truth), ε and the MC noise
/// level of `report::histcmp`, and the bake time.
///
/// `cargo test --release -p fiberlut-bake --test mc mc_table_against_fresh_mc -- --ignored
/// --nocapture` (env `MC_TABLE_MANIFEST` for another manifest, `MC_TABLE_PATHS` for the
/// fresh runs' paths).
#[test]
#[ignore = "about 40 M Monte Carlo paths and one table bake; prints a table"]
fn mc_table_against_fresh_mc() {
    use fiberlut::Lut;
    use fiberlut_bake::bake::compute::{compute, units};
    use fiberlut_bake::bake::{manifest::Manifest, plan::plan, table::build_flut};
    use fiberlut_bake::report::histcmp::{bin_average, mc_values, relative_l2, select, z_scores};
    use fiberlut_bake::scatter::{lobe_means, Table};

    let path = std::env::var("MC_TABLE_MANIFEST").unwrap_or_else(|_| {
        concat!(env!("CARGO_MANIFEST_DIR"), "/../luts/default.toml").to_string()
    });
    let fresh_paths: u64 = std::env::var("MC_TABLE_PATHS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(4_000_000);
    let text = std::fs::read_to_string(&path).expect("manifest");
    let m = Manifest::parse(&text, &path).expect("manifest parses");
    let jobs = plan(&m, &text, &path).expect("manifest plans");
    let job = jobs
        .iter()
        .find(|j| matches!(j.source, fiberlut_bake::bake::manifest::Source::Mc))
        .expect("an MC material");
    let res = units::fixed_res(job).expect("a fixed resolution");
    let start = std::time::Instant::now();
    let t = compute(job, res).expect("bake");
    let bytes = build_flut(&t, "").expect("flut");
    let bake_s = start.elapsed().as_secs_f64();
    let lut = Lut::from_bytes(bytes.as_bytes()).expect("loads");
    let mat = &lut.materials()[0];
    println!(
        "material {}: {} θi nodes × {} φ nodes, {} paths per θi node, baked in {bake_s:.1} s on {} threads",
        job.name,
        res.theta_i,
        res.phi,
        job.paths,
        rayon::current_num_threads()
    );
    // θi nodes are uniform over [−90°, 90°].
    let step = 180.0 / (res.theta_i - 1) as f64;
    let node_below = |t: f64| -90.0 + step * ((t + 90.0) / step).floor();
    let mut thetas = Vec::new();
    for t in [0.0f64, 30.0, 60.0, 80.0] {
        thetas.push(t);
        // The midpoint of the node interval holding t (the next one where t is that midpoint).
        let mid = node_below(t) + 0.5 * step;
        thetas.push(if (mid - t).abs() < 1e-6 {
            mid + step
        } else {
            mid
        });
    }
    println!("| θi | bins beyond 3σ | ε | MC noise | ε / noise | table albedo | MC albedo |");
    println!("|---|---|---|---|---|---|---|");
    for t in thetas {
        let mut cfg = McConfig::new(t.to_radians(), job.base, fresh_paths);
        cfg.seed = 11;
        cfg.bins_theta_o = 64;
        cfg.bins_phi = 36;
        cfg.scattering = job.scattering.unwrap_or_default();
        let mc = simulate(&cfg, &|_| {}).expect("valid");
        let tv = bin_average(&mc, lobe_means(Table::full(mat)));
        let (s, var) = mc_values(&mc, None);
        let x = select(&tv, None);
        let e = relative_l2(&x, &s, &var, mc.bin_solid_angle());
        let z = z_scores(&x, &s, &var);
        println!(
            "| {t:.3}° | {} of {} ({:.2}%) | {:.3}% | {:.3}% | {:.2} | {:.4} | {:.4} |",
            z.beyond_3_sigma,
            z.bins,
            100.0 * z.fraction,
            100.0 * e.relative_l2,
            100.0 * e.noise,
            e.relative_l2 / e.noise,
            e.albedo,
            e.mc_albedo
        );
    }
}
