//! The WGSL evaluator against the CPU runtime (docs/engines.md, "GPU test").
//!
//! * `shader_validates_without_a_device`: naga parses and validates fiberlut.wgsl and the
//!   bindings are the documented ones. Needs no adapter; runs in every test run.
//! * `gpu_matches_cpu_*`: 10^5 random points per table and LOD, evaluated by the shader on
//!   the first Vulkan adapter (lavapipe in CI) and by `fiberlut::Material::eval`/`pdf`;
//!   every value above 1e-4 of its peak (per lobe and channel, the residual, the total and
//!   the pdf) must agree to 1e-3 relative. Without an adapter the tests fail when
//!   `FIBERLUT_REQUIRE_GPU` or `CI` is set (`.ci/run` sets FIBERLUT_REQUIRE_GPU=1) and skip
//!   with a message otherwise.

mod common;

use common::*;
use fiberlut::{AlignedBytes, Lobe, LobeMask, Lod, Lut, Rgb};
use fiberlut_wgpu::{validate_shader, Evaluator, GpuMaterial, GpuPoint};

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
