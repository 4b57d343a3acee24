//! Exactness, χ², furnace, consistency and LOD checks of the runtime sampler on baked
//! tables (the test plan is in docs/runtime.md, "Tests").

mod common;

use common::*;
use fiberlut::{Lobe, LobeMask, Lod, Lut, Material, Query};

fn tables() -> Vec<(&'static str, fiberlut::AlignedBytes)> {
    vec![
        ("narrow", lobe_table("narrow", TestModel::narrow())),
        ("rough", lobe_table("rough", TestModel::rough())),
        ("beta_axis", lobe_table_beta_axis(TestModel::narrow())),
        ("dense", dense_table(TestModel::rough(), false, false)),
        (
            "dense_beta_mirror",
            dense_table(
                TestModel {
                    alpha: 0.0,
                    ..TestModel::rough()
                },
                true,
                true,
            ),
        ),
    ]
}

/// Per sample: mean(weight) = mean(albedo) to 1e-4; pdf and value agree with pdf()/eval().
fn check_exact(name: &str, mat: &Material, q: &Query, n: usize, seed: u64) {
    let mut rng = Rng(seed);
    let mut worst = 0.0f64;
    let mut none = 0;
    for i in 0..n {
        // θi uniform in sin θi, plus the grazing 0.99·90° every 10th sample.
        let ti = if i % 10 == 0 {
            0.99 * core::f32::consts::FRAC_PI_2 * if i % 20 == 0 { 1.0 } else { -1.0 }
        } else {
            (2.0 * rng.f32() - 1.0).asin()
        };
        let a = mat.albedo(q, ti).total.mean();
        let Some(s) = mat.sample(q, ti, rng.u3()) else {
            none += 1;
            continue;
        };
        let r = (s.weight.mean() / a - 1.0).abs() as f64;
        worst = worst.max(r);
        assert!(
            r <= 1e-4,
            "{name}: θi {ti}: weight {:?} vs albedo {a}: {s:?}",
            s.weight
        );
        let p = mat.pdf(q, ti, s.theta_o, s.phi);
        assert!(
            (p - s.pdf).abs() <= 1e-5 * p,
            "{name}: pdf {p} vs {}",
            s.pdf
        );
        let e = mat.eval(q, ti, s.theta_o, s.phi).total;
        assert!(
            (e.mean() - s.value.mean()).abs() <= 1e-5 * e.mean(),
            "{name}: value"
        );
    }
    assert!(none <= n / 10_000, "{name}: {none} failed samples");
    eprintln!("{name}: exactness worst |w/A − 1| = {worst:.2e} over {n} samples");
}

/// The χ² tables plus a linear-warp, partial-θi-range, two-lobe table.
fn more_tables() -> Vec<(&'static str, fiberlut::AlignedBytes)> {
    let mut t = tables();
    t.push((
        "linear_partial",
        lobe_table_linear_partial(TestModel::narrow()),
    ));
    t
}

#[test]
fn exact_weights_all_tables() {
    for (name, bytes) in more_tables() {
        let lut = Lut::from_bytes(bytes.as_bytes()).unwrap();
        let mat = &lut.materials()[0];
        let params = [0.21f32];
        let q = Query {
            params: &params,
            lod: Lod::FULL,
        };
        check_exact(name, mat, &q, 100_000, 7);
    }
}

#[test]
fn exact_weights_grey_per_channel() {
    // σa = 0 and grey lobes: every channel's weight equals that channel's albedo.
    let m = TestModel {
        sigma_a: [0.0; 3],
        ..TestModel::narrow()
    };
    let bytes = lobe_table("grey", m);
    let lut = Lut::from_bytes(bytes.as_bytes()).unwrap();
    let mat = &lut.materials()[0];
    let q = Query::FULL;
    let mut rng = Rng(3);
    for _ in 0..100_000 {
        let ti = (2.0 * rng.f32() - 1.0).asin();
        let a = mat.albedo(&q, ti).total;
        let s = mat.sample(&q, ti, rng.u3()).unwrap();
        for c in 0..3 {
            assert!(
                (s.weight.0[c] / a.0[c] - 1.0).abs() <= 1e-4,
                "{s:?} vs {a:?}"
            );
        }
    }
}

#[test]
fn pdf_and_eval_integrate_to_albedo() {
    for (name, bytes) in more_tables() {
        let lut = Lut::from_bytes(bytes.as_bytes()).unwrap();
        let mat = &lut.materials()[0];
        let params = [0.33f32];
        let q = Query {
            params: &params,
            lod: Lod::FULL,
        };
        for ti in THETA_I {
            let ip = integrate_sphere(mat, &q, ti, |to, phi| mat.pdf(&q, ti, to, phi) as f64);
            let a = mat.albedo(&q, ti).total;
            assert!((ip - 1.0).abs() < 1e-3, "{name} θi {ti}: ∫pdf = {ip}");
            let ie = integrate_sphere3(mat, &q, ti, |to, phi| mat.eval(&q, ti, to, phi).total.0);
            for c in 0..3 {
                let ie = ie[c];
                let r = ie / a.0[c] as f64 - 1.0;
                assert!(
                    r.abs() < 1e-3,
                    "{name} θi {ti} ch {c}: ∫S = {ie} vs {}",
                    a.0[c]
                );
            }
        }
    }
}

#[test]
fn chi2_sampler_matches_pdf() {
    let ts = tables();
    let tests = ts.len() * THETA_I.len() + 2;
    // α = 0.01 with Šidák correction over every χ² test in this function.
    let alpha = 1.0 - (1.0f64 - 0.01).powf(1.0 / tests as f64);
    let mut seed = 100;
    let mut run = |name: &str, mat: &Material, q: &Query, ti: f32| {
        seed += 1;
        let r = chi2_test(mat, q, ti, 1_000_000, seed);
        eprintln!("χ² {name} θi {ti}: {r:?}");
        assert!((r.pdf_integral - 1.0).abs() < 2e-3, "{name} θi {ti}: {r:?}");
        assert_eq!(r.bad_zero_cells, 0, "{name} θi {ti}: {r:?}");
        assert!(
            r.p_value >= alpha,
            "{name} θi {ti}: p = {} < {alpha}: {r:?}",
            r.p_value
        );
    };
    for (name, bytes) in &ts {
        let lut = Lut::from_bytes(bytes.as_bytes()).unwrap();
        let mat = &lut.materials()[0];
        let params = [0.4f32];
        let q = Query {
            params: &params,
            lod: Lod::FULL,
        };
        for ti in THETA_I {
            run(name, mat, &q, ti);
        }
    }
    // LOD: dropped lobes (isotropic residual) and blur.
    let bytes = &ts[0].1;
    let lut = Lut::from_bytes(bytes.as_bytes()).unwrap();
    let mat = &lut.materials()[0];
    let q = Query {
        params: &[],
        lod: Lod {
            lobes: LobeMask::only(Lobe::R).with(Lobe::Trt),
            blur: 2f32.to_radians(),
        },
    };
    run("narrow lod r+trt blur 2°", mat, &q, 0.7);
    run(
        "narrow lod r+trt blur 2°",
        mat,
        &q,
        0.99 * core::f32::consts::FRAC_PI_2,
    );
}

#[test]
fn chi2_detects_a_wrong_pdf() {
    // The harness must reject a sampler that does not match the pdf: sample one table and
    // test against another's pdf (same lobes, different roughness).
    let a = lobe_table("a", TestModel::rough());
    let b = lobe_table(
        "b",
        TestModel {
            beta: 0.5,
            ..TestModel::rough()
        },
    );
    let (la, lb) = (
        Lut::from_bytes(a.as_bytes()).unwrap(),
        Lut::from_bytes(b.as_bytes()).unwrap(),
    );
    let (ma, mb) = (&la.materials()[0], &lb.materials()[0]);
    let q = Query::FULL;
    let (nx, nphi, n) = (80, 160, 1_000_000);
    let prob = cell_probabilities(mb, &q, 0.7, nx, nphi);
    let mut obs = vec![0u64; nx * nphi];
    let mut rng = Rng(5);
    for _ in 0..n {
        let s = ma.sample(&q, 0.7, rng.u3()).unwrap();
        let xb = (((s.theta_o.sin() as f64 + 1.0) * 0.5 * nx as f64) as usize).min(nx - 1);
        let pb = (((s.phi as f64 + std::f64::consts::PI) / std::f64::consts::TAU * nphi as f64)
            as usize)
            .min(nphi - 1);
        obs[xb * nphi + pb] += 1;
    }
    let chi2: f64 = prob
        .iter()
        .zip(&obs)
        .filter(|(p, _)| **p * n as f64 >= 5.0)
        .map(|(p, o)| (*o as f64 - p * n as f64).powi(2) / (p * n as f64))
        .sum();
    let dof = prob.iter().filter(|p| **p * n as f64 >= 5.0).count() - 1;
    let p = gamma_q(dof as f64 / 2.0, chi2 / 2.0);
    assert!(p < 1e-6, "χ² failed to tell β = 0.6 from β = 0.5: p = {p}");
}

#[test]
fn sampled_white_furnace() {
    // σa = 0 with a residual topping the closure up to 1. The sampled estimate of ∫ S dω
    // must match albedo() (per-sample exactness makes that deterministic) and 1 up to the
    // table's interpolation error: within 1% (pbrt) at 129 φ nodes. At the default 33 φ
    // nodes the deviation is the bake error of this closure, printed for the record.
    for phi_nodes in [33u32, 129] {
        for beta in [0.03, 0.3, 0.6] {
            let m = TestModel {
                beta,
                sigma_a: [0.0; 3],
                white: true,
                ..TestModel::narrow()
            };
            let bytes = lobe_table_res("white", m, phi_nodes);
            let lut = Lut::from_bytes(bytes.as_bytes()).unwrap();
            let mat = &lut.materials()[0];
            let q = Query::FULL;
            let mut rng = Rng(11);
            for ti in THETA_I {
                let n = 20_000;
                let mut sum = 0.0f64;
                for _ in 0..n {
                    sum += mat.sample(&q, ti, rng.u3()).unwrap().weight.mean() as f64;
                }
                let est = sum / n as f64;
                let a = mat.albedo(&q, ti).total.mean() as f64;
                assert!(
                    (est - a).abs() < 1e-4 * a,
                    "β {beta} θi {ti}: {est} vs albedo {a}"
                );
                eprintln!("furnace φ nodes {phi_nodes} β {beta} θi {ti}: {est:.5}");
                if phi_nodes == 129 {
                    assert!((est - 1.0).abs() < 0.01, "β {beta} θi {ti}: furnace {est}");
                }
            }
        }
    }
}

#[test]
fn uniform_white_furnace_and_consistency() {
    // Uniform-sphere estimates of ∫ S dω and ∫ S Li dω versus the importance-sampled ones
    // (pbrt SamplingConsistency: σa = 0.25, Li = cos²; here Li = (ω·a)² = cos²θo cos²φ).
    let m = TestModel {
        beta: 0.3,
        sigma_a: [0.25; 3],
        ..TestModel::rough()
    };
    for (name, bytes) in [
        ("lobe", lobe_table("c", m)),
        ("dense", dense_table(m, false, false)),
    ] {
        let lut = Lut::from_bytes(bytes.as_bytes()).unwrap();
        let mat = &lut.materials()[0];
        let q = Query::FULL;
        let li = |to: f32, phi: f32| (to.cos() * phi.cos()).powi(2) as f64;
        let mut rng = Rng(21);
        for ti in THETA_I {
            let n = 200_000;
            let (mut imp, mut uni, mut fur) = (0.0f64, 0.0f64, 0.0f64);
            for _ in 0..n {
                let s = mat.sample(&q, ti, rng.u3()).unwrap();
                imp += s.weight.mean() as f64 * li(s.theta_o, s.phi);
                let to = (2.0 * rng.f32() - 1.0).asin();
                let phi = std::f32::consts::PI * (2.0 * rng.f32() - 1.0);
                let e = mat.eval(&q, ti, to, phi).total.mean() as f64 * 4.0 * std::f64::consts::PI;
                uni += e * li(to, phi);
                fur += e;
            }
            let (imp, uni, fur) = (imp / n as f64, uni / n as f64, fur / n as f64);
            assert!(
                (imp - uni).abs() / uni < 0.05,
                "{name} θi {ti}: imp {imp} uni {uni}"
            );
            let a = mat.albedo(&q, ti).total.mean() as f64;
            assert!(
                (fur - a).abs() / a < 0.05,
                "{name} θi {ti}: uniform furnace {fur} vs {a}"
            );
        }
    }
}

#[test]
fn lod_preserves_albedo() {
    let bytes = lobe_table("narrow", TestModel::narrow());
    let lut = Lut::from_bytes(bytes.as_bytes()).unwrap();
    let mat = &lut.materials()[0];
    let dbytes = dense_table(TestModel::rough(), false, false);
    let dlut = Lut::from_bytes(dbytes.as_bytes()).unwrap();
    let dmat = &dlut.materials()[0];
    let full = Query::FULL;
    let check = |mat: &Material, lod: Lod, ti: f32| {
        let q = Query { params: &[], lod };
        let a = mat.albedo(&full, ti).total;
        let al = mat.albedo(&q, ti);
        let ie = integrate_sphere3(mat, &q, ti, |to, phi| mat.eval(&q, ti, to, phi).total.0);
        for c in 0..3 {
            let ie = ie[c];
            let r = ie / a.0[c] as f64 - 1.0;
            assert!(
                r.abs() < 1e-3,
                "{lod:?} θi {ti} ch {c}: ∫S = {ie} vs {}",
                a.0[c]
            );
            assert!((al.total.0[c] / a.0[c] - 1.0).abs() < 1e-6);
        }
        // The per-lobe split: kept lobes unchanged, dropped ones in the residual.
        let mut sum = al.isotropic;
        for l in Lobe::ALL {
            sum += al.lobes[l.index()];
            if !lod.lobes.contains(l) {
                assert_eq!(al.lobes[l.index()], fiberlut::Rgb::zero());
            }
        }
        assert!((sum.mean() / a.mean() - 1.0).abs() < 1e-6);
    };
    for ti in [0.4f32, 0.99 * core::f32::consts::FRAC_PI_2] {
        for blur in [0.0, 2f32.to_radians(), 10f32.to_radians()] {
            for mask in all_masks() {
                check(mat, Lod { lobes: mask, blur }, ti);
            }
        }
        for mask in [LobeMask::NONE, LobeMask::only(Lobe::Tt), LobeMask(0b0101)] {
            check(
                dmat,
                Lod {
                    lobes: mask,
                    blur: 0.0,
                },
                ti,
            );
        }
    }
}

#[test]
fn lod_sampling_is_exact() {
    let bytes = lobe_table("narrow", TestModel::narrow());
    let lut = Lut::from_bytes(bytes.as_bytes()).unwrap();
    let mat = &lut.materials()[0];
    for lod in [
        Lod {
            lobes: LobeMask::NONE,
            blur: 0.0,
        },
        Lod {
            lobes: LobeMask::only(Lobe::R),
            blur: 10f32.to_radians(),
        },
        Lod {
            lobes: LobeMask(0b1010),
            blur: 2f32.to_radians(),
        },
    ] {
        let q = Query { params: &[], lod };
        check_exact("lod", mat, &q, 20_000, 9);
        // Samples come only from kept lobes or the residual.
        let mut rng = Rng(1);
        for _ in 0..1000 {
            let s = mat.sample(&q, 0.3, rng.u3()).unwrap();
            match s.lobe {
                Some(l) => assert!(lod.lobes.contains(l)),
                None => assert_ne!(lod.lobes, LobeMask::ALL),
            }
        }
    }
}

#[test]
fn blur_widens_lobes() {
    let bytes = lobe_table("narrow", TestModel::narrow());
    let lut = Lut::from_bytes(bytes.as_bytes()).unwrap();
    let mat = &lut.materials()[0];
    let b = 10f32.to_radians();
    let q0 = Query::FULL;
    let q1 = Query {
        params: &[],
        lod: Lod {
            lobes: LobeMask::ALL,
            blur: b,
        },
    };
    let s0 = mat.lobe_shapes(&q0, 0.3, 0.2)[0].unwrap();
    let s1 = mat.lobe_shapes(&q1, 0.3, 0.2)[0].unwrap();
    assert!((s1.v - (s0.v + b * b)).abs() < 1e-6);
    // The R peak value drops when widened.
    let e0 = mat.eval(&q0, 0.3, s0.theta_cone, 0.2).lobes[0].mean();
    let e1 = mat.eval(&q1, 0.3, s0.theta_cone, 0.2).lobes[0].mean();
    assert!(e1 < 0.5 * e0, "{e0} {e1}");
}

#[test]
fn world_space_helpers_agree() {
    let bytes = lobe_table("narrow", TestModel::narrow());
    let lut = Lut::from_bytes(bytes.as_bytes()).unwrap();
    let mat = &lut.materials()[0];
    let q = Query::FULL;
    let mut rng = Rng(77);
    for _ in 0..2000 {
        let r = |rng: &mut Rng| {
            [
                2.0 * rng.f32() - 1.0,
                2.0 * rng.f32() - 1.0,
                2.0 * rng.f32() - 1.0,
            ]
        };
        let (u, wi) = (r(&mut rng), r(&mut rng));
        let ws = mat.sample_world(&q, u, wi, rng.u3()).unwrap();
        let n = ws.wo.iter().map(|x| x * x).sum::<f32>().sqrt();
        assert!((n - 1.0).abs() < 1e-5);
        let a = fiberlut::angles_from_world(u, wi, ws.wo).unwrap();
        assert!((a.theta_o - ws.sample.theta_o).abs() < 2e-3, "{a:?} {ws:?}");
        let dphi = fiberlut::wrap_angle(a.phi - ws.sample.phi).abs();
        assert!(dphi < 2e-3 / a.theta_o.cos().max(1e-3), "{a:?} {ws:?}");
        let e = mat.eval_world(&q, u, wi, ws.wo).unwrap();
        let e2 = mat.eval(&q, a.theta_i, a.theta_o, a.phi);
        assert_eq!(e, e2);
        let p = mat.pdf_world(&q, u, wi, ws.wo).unwrap();
        assert!(p > 0.0);
    }
    assert!(mat
        .eval_world(&q, [0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
        .is_none());
}

#[test]
fn mirror_symmetry_of_mirrored_table() {
    let bytes = dense_table(
        TestModel {
            alpha: 0.0,
            ..TestModel::rough()
        },
        false,
        true,
    );
    let lut = Lut::from_bytes(bytes.as_bytes()).unwrap();
    let mat = &lut.materials()[0];
    let q = Query::FULL;
    for (ti, to, phi) in [
        (0.3f32, -0.2f32, 1.0f32),
        (-0.7, 0.5, -2.0),
        (1.2, -1.1, 3.0),
    ] {
        let a = mat.eval(&q, ti, to, phi).total;
        let b = mat.eval(&q, -ti, -to, -phi).total;
        for c in 0..3 {
            assert!((a.0[c] - b.0[c]).abs() <= 1e-6 * a.0[c], "{a:?} {b:?}");
        }
        assert!(a.mean() > 0.0);
    }
}

#[test]
fn table_reproduces_closure_at_nodes() {
    // At θi, φ nodes the lobe-form eval is N·M_c of the closure, up to f16 rounding.
    let m = TestModel::rough();
    let bytes = lobe_table("rough", m);
    let lut = Lut::from_bytes(bytes.as_bytes()).unwrap();
    let mat = &lut.materials()[0];
    let spec = fiberlut::builder::MaterialSpec::new("x", "y");
    let q = Query::FULL;
    for i in [3usize, 10, 20, 28] {
        for j in [1usize, 8, 16, 30] {
            let ti = spec.theta_i.node(i);
            let phi = spec.phi_axis().node(j);
            let l = m.lobes(ti, phi, m.beta);
            for to in [-1.0f64, -0.3, 0.2, 0.9] {
                let want: f64 = l
                    .iter()
                    .map(|l| l.n.0[1] * fiberlut::longitudinal::mc(to, l.theta_cone, l.v))
                    .sum();
                let got = mat.eval(&q, ti as f32, to as f32, phi as f32).total.0[1] as f64;
                assert!(
                    (got - want).abs() <= 5e-3 * want + 1e-6,
                    "θi {ti} φ {phi} θo {to}: {got} vs {want}"
                );
            }
        }
    }
}

#[cfg(feature = "glam")]
#[test]
fn glam_helpers_agree() {
    let bytes = lobe_table("narrow", TestModel::narrow());
    let lut = Lut::from_bytes(bytes.as_bytes()).unwrap();
    let mat = &lut.materials()[0];
    let q = Query::FULL;
    let (u, wi) = (
        glam::Vec3::new(0.1, 1.0, 0.2),
        glam::Vec3::new(1.0, 0.3, -0.2),
    );
    let s = mat.sample_vec3(&q, u, wi, [0.3, 0.6, 0.9]).unwrap();
    let wo = glam::Vec3::from_array(s.wo);
    assert_eq!(
        mat.eval_vec3(&q, u, wi, wo),
        mat.eval_world(&q, u.to_array(), wi.to_array(), s.wo)
    );
    assert!(mat.pdf_vec3(&q, u, wi, wo).unwrap() > 0.0);
}
