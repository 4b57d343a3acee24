//! The WGSL evaluator against the CPU runtime (docs/engines.md, "GPU test").
//!
//! * `shader_validates_without_a_device`: naga parses and validates fiberlut.wgsl and the
//!   bindings are the documented ones. Needs no adapter; runs in every test run.
//! * `gpu_matches_cpu_*`: 10^5 random points per table and LOD, evaluated by the shader on
//!   the first Vulkan adapter (lavapipe in CI) and by `fiberlut::Material::eval`/`pdf`;
//!   every value above 1e-4 of its peak (per lobe and channel, the residual, the total and
//!   the pdf) must agree to 1e-3 relative.
//! * `gpu_sampling_matches_cpu_*`: 10^5 (θi, u) per table and LOD sampled by the shader's
//!   `flut_sample` and by `fiberlut::Material::sample`: the same lobe and the same validity,
//!   (θo, φ) within 1e-4 rad, the weight within 1e-4 relative per channel and the pdf within
//!   1e-3 relative. Without an adapter the tests fail when
//!   `FIBERLUT_REQUIRE_GPU` or `CI` is set (`.ci/run` sets FIBERLUT_REQUIRE_GPU=1) and skip
//!   with a message otherwise.

mod common;

use common::*;
use fiberlut::{AlignedBytes, Lobe, LobeMask, Lod, Lut, Query, Rgb};
use fiberlut_wgpu::{validate_shader, Entry, Evaluator, GpuMaterial, GpuPoint};

#[test]
fn shader_validates_without_a_device() {
    let module = match validate_shader() {
        Ok(m) => m,
        Err(e) => panic!("{e}"),
    };
    let entries: Vec<&str> = module
        .entry_points
        .iter()
        .map(|e| e.name.as_str())
        .collect();
    assert!(
        entries.contains(&fiberlut_wgpu::ENTRY_EVAL_ALL),
        "{entries:?}"
    );
    assert!(
        entries.contains(&fiberlut_wgpu::ENTRY_EVAL_TOTAL),
        "{entries:?}"
    );
    assert!(
        entries.contains(&fiberlut_wgpu::ENTRY_SAMPLE_ALL),
        "{entries:?}"
    );
    // The documented group-0 bindings (docs/engines.md, "Bindings").
    let mut bindings: Vec<(u32, u32, String)> = module
        .global_variables
        .iter()
        .filter_map(|(_, v)| {
            let b = v.binding.as_ref()?;
            Some((b.group, b.binding, v.name.clone().unwrap_or_default()))
        })
        .collect();
    bindings.sort();
    let want: Vec<(u32, u32, String)> = [
        (0, 0, "flut_material"),
        (0, 1, "flut_table"),
        (0, 2, "flut_sigma"),
        (0, 3, "flut_albedo"),
        (0, 4, "flut_cdf"),
        (0, 5, "flut_xcdf"),
        (1, 0, "flut_harness"),
        (1, 1, "flut_points"),
        (1, 2, "flut_results"),
    ]
    .into_iter()
    .map(|(g, b, n)| (g, b, n.to_string()))
    .collect();
    assert_eq!(bindings, want);
    // The uniform block is the runtime's 64 words.
    let (_, var) = module
        .global_variables
        .iter()
        .find(|(_, v)| v.name.as_deref() == Some("flut_material"))
        .unwrap();
    let size = module.types[var.ty].inner.size(module.to_ctx());
    assert_eq!(size as usize, 4 * fiberlut::lut::gpu_layout::UNIFORM_WORDS);
    println!("naga validated fiberlut.wgsl: entry points {entries:?}, uniform {size} bytes");
}

#[test]
fn gpu_matches_cpu_on_shipped_tables() {
    let Some(gpu) = gpu_or_skip() else { return };
    let ev = Evaluator::new(&gpu.device);
    let runs = check_shipped(&gpu, &ev, "WGSL");
    assert_all(&runs);
}

#[test]
fn gpu_matches_cpu_on_synthetic_tables() {
    let Some(gpu) = gpu_or_skip() else { return };
    let ev = Evaluator::new(&gpu.device);
    let bytes = AlignedBytes::copy_from(&synthetic());
    let lut = Lut::from_bytes(bytes.as_bytes()).unwrap();
    assert_eq!(
        lut.material("grey_mirror").unwrap().meta().color_channels,
        1
    );
    let lods = [
        ("full", Lod::FULL),
        (
            "TT only",
            Lod {
                lobes: LobeMask::only(Lobe::Tt),
                blur: 0.0,
            },
        ),
    ];
    let mut runs = Vec::new();
    for (t, m) in lut.materials().iter().enumerate() {
        for (k, (lod_name, lod)) in lods.iter().enumerate() {
            let label = format!("synthetic/{} [{lod_name}]", m.name());
            runs.push((
                label.clone(),
                check_material(&gpu, &ev, &label, m, *lod, 77 + 10 * t as u64 + k as u64),
            ));
        }
    }
    assert_all(&runs);
}

#[test]
fn gpu_sampling_matches_cpu_on_shipped_tables() {
    let Some(gpu) = gpu_or_skip() else { return };
    let ev = Evaluator::new(&gpu.device);
    let runs = check_sampling_shipped(&gpu, &ev, "WGSL");
    assert_sampling(&runs);
}

#[test]
fn gpu_sampling_matches_cpu_on_synthetic_tables() {
    let Some(gpu) = gpu_or_skip() else { return };
    let ev = Evaluator::new(&gpu.device);
    let bytes = AlignedBytes::copy_from(&synthetic());
    let lut = Lut::from_bytes(bytes.as_bytes()).unwrap();
    let lods = [
        ("full", Lod::FULL),
        (
            "TT only, blur 0.02",
            Lod {
                lobes: LobeMask::only(Lobe::Tt),
                blur: 0.02,
            },
        ),
    ];
    let mut runs = Vec::new();
    for (t, m) in lut.materials().iter().enumerate() {
        for (k, (lod_name, lod)) in lods.iter().enumerate() {
            let label = format!("synthetic sample/{} [{lod_name}]", m.name());
            let seed = 177 + 10 * t as u64 + k as u64;
            runs.push((
                label.clone(),
                check_sampling(&gpu, &ev, &label, m, *lod, seed),
            ));
        }
    }
    // The residual of dropped lobes is sampled too (uniform on the sphere).
    assert!(runs.iter().any(|r| r.1.samples > 0));
    assert_sampling(&runs);
}

#[test]
fn gpu_world_sampling_builds_the_frame_of_the_cpu() {
    // flut_sample_world: ωo must be the direction of its own (θo, φ) in the frame (u, a, b) of
    // Material::sample_world (a the unit normal-plane part of ωi, b = u × a), built here in f64
    // from the same ωi bits; its weight must be the CPU's (the mean channel is the albedo).
    // The sampled (θo, φ) themselves are not gated against the CPU's world sampler: θi comes
    // from asin(u·ωi/|ωi|), which the two sides round differently in the last bit, and a
    // sample of a mixture component with a small node weight moves with θi (printed below).
    let Some(gpu) = gpu_or_skip() else { return };
    let ev = Evaluator::new(&gpu.device);
    for name in ["dark_brown", "blonde", "light_fur"] {
        let bytes = shipped(name);
        let lut = Lut::from_bytes(bytes.as_bytes()).unwrap();
        let m = &lut.materials()[0];
        let gm = GpuMaterial::upload(&gpu.device, &gpu.queue, &ev.material_layout, m).unwrap();
        let pts: Vec<GpuPoint> = sample_points(m, 31)
            .iter()
            .map(|p| {
                let (s, c) = p.theta_i.sin_cos();
                // ωi not normalized, and off the x-z plane.
                let wi = [2.0 * c, 0.3 * c, 2.0 * s, 0.0];
                GpuPoint::sample(p.theta_i, [p.theta_o, p.phi, p.reserved], wi)
            })
            .collect();
        let batch = ev.batch(&gpu, &pts, Lod::FULL, Entry::SampleWorld).unwrap();
        ev.dispatch(&gpu, &gm, &batch, true).unwrap();
        let v = ev.read(&gpu, &batch).unwrap();
        let (mut frame, mut weight, mut end_to_end, mut n) = (0.0f64, 0.0f64, 0.0f64, 0);
        for (i, p) in pts.iter().enumerate() {
            let o = 12 * i;
            let wi = [p.params[0], p.params[1], p.params[2]];
            let u = [p.theta_o, p.phi, p.reserved];
            let c = m.sample_world(&Query::FULL, [0.0, 0.0, 1.0], wi, u);
            assert_eq!(
                c.is_some(),
                v[o + 7] == 1.0,
                "{name}: validity differs at {p:?}"
            );
            let Some(c) = c else { continue };
            n += 1;
            // The frame in f64: u = z, a = (wi.x, wi.y, 0)/|…|, b = u × a = (−a.y, a.x, 0).
            let (ax, ay) = (wi[0] as f64, wi[1] as f64);
            let na = (ax * ax + ay * ay).sqrt();
            let (ax, ay) = (ax / na, ay / na);
            let (to, phi) = (v[o + 8] as f64, v[o + 9] as f64);
            let want = [
                to.cos() * (phi.cos() * ax - phi.sin() * ay),
                to.cos() * (phi.cos() * ay + phi.sin() * ax),
                to.sin(),
            ];
            for k in 0..3 {
                frame = frame.max((v[o + k] as f64 - want[k]).abs());
                end_to_end = end_to_end.max((v[o + k] - c.wo[k]).abs() as f64);
            }
            let mean_g = (v[o + 4] + v[o + 5] + v[o + 6]) as f64 / 3.0;
            let mean_c = c.sample.weight.mean() as f64;
            weight = weight.max((mean_g - mean_c).abs() / mean_c);
        }
        println!(
            "{name}: {n} world samples; ωo against its own (θo, φ) in the CPU's frame {frame:.3e}; \
             mean weight against the CPU's {weight:.3e}; ωo against the CPU's world sample \
             {end_to_end:.3e} (not gated)"
        );
        assert!(n > 90_000, "{name}: {n} samples");
        assert!(frame <= 1e-5, "{name}: frame {frame:e}");
        assert!(weight <= 1e-4, "{name}: mean weight {weight:e}");
    }
}

#[test]
fn sampling_comparison_detects_a_wrong_lod() {
    // A GPU sampled with TT dropped must disagree with the CPU's full-LOD samples.
    let Some(gpu) = gpu_or_skip() else { return };
    let ev = Evaluator::new(&gpu.device);
    let bytes = shipped("dark_brown");
    let lut = Lut::from_bytes(bytes.as_bytes()).unwrap();
    let m = &lut.materials()[0];
    let gm = GpuMaterial::upload(&gpu.device, &gpu.queue, &ev.material_layout, m).unwrap();
    let pts = sample_points(m, 9);
    let no_tt = Lod {
        lobes: LobeMask(LobeMask::ALL.0 & !LobeMask::only(Lobe::Tt).0),
        blur: 0.0,
    };
    let got = ev.sample(&gpu, &gm, &pts[..1000], no_tt).unwrap();
    let differ = pts[..1000]
        .iter()
        .zip(&got)
        .filter(|(p, g)| {
            let c = m.sample(&Query::FULL, p.theta_i, [p.theta_o, p.phi, p.reserved]);
            match (c, g) {
                (Some(c), Some(g)) => c.lobe != g.lobe || (c.theta_o - g.theta_o).abs() > 1e-3,
                _ => true,
            }
        })
        .count();
    assert!(differ > 100, "{differ} of 1000 samples differ");
}

#[test]
fn non_finite_input_gives_zero() {
    let Some(gpu) = gpu_or_skip() else { return };
    let ev = Evaluator::new(&gpu.device);
    let bytes = shipped("dark_brown");
    let lut = Lut::from_bytes(bytes.as_bytes()).unwrap();
    let m = &lut.materials()[0];
    let gm = GpuMaterial::upload(&gpu.device, &gpu.queue, &ev.material_layout, m).unwrap();
    let p = |ti: f32, to: f32, phi: f32| GpuPoint {
        theta_i: ti,
        theta_o: to,
        phi,
        ..Default::default()
    };
    let pts = [
        p(f32::NAN, 0.1, 0.2),
        p(0.1, f32::INFINITY, 0.2),
        p(0.1, 0.2, f32::NEG_INFINITY),
        p(0.3, -0.3, 0.0),
    ];
    let got = ev.eval(&gpu, &gm, &pts, Lod::FULL).unwrap();
    for e in &got[..3] {
        assert_eq!(e.total, Rgb::zero());
        assert_eq!(e.pdf, 0.0);
    }
    assert!(got[3].total.0[0] > 0.0);
}

#[test]
fn comparison_detects_a_wrong_lod() {
    // The comparison is not blind: a GPU evaluated with a 0.01 rad blur that the CPU does not
    // apply, or with TT dropped, must fail the tolerance by far.
    let Some(gpu) = gpu_or_skip() else { return };
    let ev = Evaluator::new(&gpu.device);
    let bytes = shipped("dark_brown");
    let lut = Lut::from_bytes(bytes.as_bytes()).unwrap();
    let m = &lut.materials()[0];
    let blur = Lod {
        lobes: LobeMask::ALL,
        blur: 0.01,
    };
    let w = check_lods(&gpu, &ev, "wrong blur", m, (Lod::FULL, blur), 5);
    assert!(w.rel > 100.0 * REL_TOL, "{:.3e}", w.rel);
    let no_tt = Lod {
        lobes: LobeMask(LobeMask::ALL.0 & !LobeMask::only(Lobe::Tt).0),
        blur: 0.0,
    };
    let w = check_lods(&gpu, &ev, "wrong mask", m, (Lod::FULL, no_tt), 6);
    assert!(w.rel > 100.0 * REL_TOL, "{:.3e}", w.rel);
}
