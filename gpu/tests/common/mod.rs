//! Shared by the GPU tests: the device (or a skip), deterministic points, and the comparison
//! of GPU results against the CPU runtime (docs/engines.md, "GPU test").
#![allow(dead_code)]

use fiberlut::builder::{AxisSpec, LobeNode, LutBuilder, MaterialSpec, NodePoint};
use fiberlut::format::{AxisRole, Dtype, Provenance, Warp};
use fiberlut::{AlignedBytes, Lobe, LobeMask, Lod, Material, Query, Rgb};
use fiberlut_wgpu::{Evaluator, Gpu, GpuError, GpuMaterial, GpuPoint, GpuSample};

/// Points per table and LOD (10^5).
pub const POINTS: usize = 100_000;
/// 1e-3 relative where a value is above 1e-4 of its peak.
pub const REL_TOL: f64 = 1e-3;
pub const PEAK_FRACTION: f32 = 1e-4;

/// The shipped tables (luts/default).
pub const SHIPPED: [&str; 6] = [
    "dark_brown",
    "blonde",
    "red",
    "light_fur",
    "brown_textured",
    "mc_medium_brown",
];

/// The two LODs every shipped table is compared at.
pub fn shipped_lods() -> [(&'static str, Lod); 2] {
    [
        ("full", Lod::FULL),
        (
            "R+TT, blur 0.05",
            Lod {
                lobes: LobeMask::only(Lobe::R).with(Lobe::Tt),
                blur: 0.05,
            },
        ),
    ]
}

/// The device, or `None` after printing why the test is skipped. Fails in CI.
pub fn gpu_or_skip() -> Option<Gpu> {
    match Gpu::new() {
        Ok(g) => {
            println!("GPU adapter: {}", g.describe());
            Some(g)
        }
        Err(e @ GpuError::NoAdapter(_)) => {
            let required = std::env::var_os("FIBERLUT_REQUIRE_GPU").is_some_and(|v| v != "0")
                || std::env::var_os("CI").is_some();
            if required {
                panic!(
                    "GPU test required (FIBERLUT_REQUIRE_GPU or CI is set) but {e}. \
                     .ci/run installs mesa-vulkan-drivers for this."
                );
            }
            eprintln!("SKIPPED: GPU comparison not run: {e}");
            None
        }
        Err(e) => panic!("{e}"),
    }
}

/// The SplitMix64 stream of `fiberlut::rng`, for the test points.
pub struct Rng {
    stream: fiberlut::rng::SplitMix64,
}

/// The stream started at `seed`.
#[allow(non_snake_case)]
pub fn Rng(seed: u64) -> Rng {
    Rng {
        stream: fiberlut::rng::SplitMix64::new(seed),
    }
}

impl Rng {
    /// Uniform in [0, 1).
    fn f32(&mut self) -> f32 {
        self.stream.next_f32()
    }
    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.f32()
    }
}

/// The (lo, hi) of each parameter axis of `m`, in axis order.
pub fn param_ranges(m: &Material) -> Vec<(f32, f32)> {
    m.meta()
        .axes
        .iter()
        .filter(|a| a.role == AxisRole::Param)
        .map(|a| (a.lo as f32, a.hi as f32))
        .collect()
}

/// `POINTS` points: half uniform (θi and φ a little beyond their ranges, to exercise the
/// clamp and the wrap; parameters 10% beyond their axes), half drawn by the CPU importance
/// sampler so the lobe peaks are well covered.
pub fn points(m: &Material, seed: u64) -> Vec<GpuPoint> {
    let mut rng = Rng(seed);
    let axes = param_ranges(m);
    let mut out = Vec::with_capacity(POINTS);
    while out.len() < POINTS {
        let mut params = [0.0f32; 4];
        for (p, &(lo, hi)) in params.iter_mut().zip(&axes) {
            let d = 0.1 * (hi - lo);
            *p = rng.range(lo - d, hi + d);
        }
        let theta_i = rng.range(-1.6, 1.6);
        let (theta_o, phi) = if out.len() % 2 == 0 {
            {
                let hp = core::f32::consts::FRAC_PI_2;
                (rng.range(-hp, hp), rng.range(-4.0, 4.0))
            }
        } else {
            let q = Query {
                params: &params[..axes.len()],
                lod: Lod::FULL,
            };
            match m.sample(&q, theta_i, [rng.f32(), rng.f32(), rng.f32()]) {
                Some(s) => (s.theta_o, s.phi),
                None => continue,
            }
        };
        out.push(GpuPoint {
            theta_i,
            theta_o,
            phi,
            reserved: 0.0,
            params,
        });
    }
    out
}

/// The largest relative difference among the values compared, and where.
#[derive(Default)]
pub struct Worst {
    pub compared: usize,
    pub rel: f64,
    pub at: String,
}

/// Compare one quantity over all points: values above `PEAK_FRACTION` of the CPU peak must
/// agree to `REL_TOL`; a quantity that is zero everywhere on the CPU must be zero on the GPU.
pub fn compare(worst: &mut Worst, what: &str, cpu: &[f32], gpu: &[f32], pts: &[GpuPoint]) {
    let peak = cpu.iter().fold(0.0f32, |a, &b| a.max(b));
    for (i, (&c, &g)) in cpu.iter().zip(gpu).enumerate() {
        let p = pts[i];
        let at = || {
            format!(
                "{what} at θi {} θo {} φ {} params {:?}: CPU {c:e} GPU {g:e} (peak {peak:e})",
                p.theta_i, p.theta_o, p.phi, p.params
            )
        };
        // A non-finite GPU value, or a value where the CPU has none at all (a lobe not
        // stored or dropped), is an infinite difference.
        if !g.is_finite() || (peak == 0.0 && g != 0.0) {
            worst.compared += 1;
            worst.rel = f64::INFINITY;
            worst.at = at();
            return;
        }
        if peak > 0.0 && c > PEAK_FRACTION * peak {
            worst.compared += 1;
            let rel = ((g as f64) - (c as f64)).abs() / c as f64;
            if rel > worst.rel {
                worst.rel = rel;
                worst.at = at();
            }
        }
    }
}

/// Evaluate `m` at `POINTS` points on both sides for `lod`; return the worst difference.
pub fn check_material(
    gpu: &Gpu,
    ev: &Evaluator,
    label: &str,
    m: &Material,
    lod: Lod,
    seed: u64,
) -> Worst {
    check_lods(gpu, ev, label, m, (lod, lod), seed)
}

/// [`check_material`] with the CPU at `lods.0` and the GPU at `lods.1`.
pub fn check_lods(
    gpu: &Gpu,
    ev: &Evaluator,
    label: &str,
    m: &Material,
    lods: (Lod, Lod),
    seed: u64,
) -> Worst {
    let lod = lods.0;
    let gm = GpuMaterial::upload(&gpu.device, &gpu.queue, &ev.material_layout, m)
        .unwrap_or_else(|e| panic!("{label}: {e}"));
    let pts = points(m, seed);
    let got = ev
        .eval(gpu, &gm, &pts, lods.1)
        .unwrap_or_else(|e| panic!("{label}: {e}"));
    let n_params = param_ranges(m).len();
    let cpu: Vec<(fiberlut::Eval, f32)> = pts
        .iter()
        .map(|p| {
            let q = Query {
                params: &p.params[..n_params],
                lod,
            };
            (
                m.eval(&q, p.theta_i, p.theta_o, p.phi),
                m.pdf(&q, p.theta_i, p.theta_o, p.phi),
            )
        })
        .collect();
    let mut worst = Worst::default();
    let chan = |v: &dyn Fn(usize) -> Rgb, c: usize| -> Vec<f32> {
        (0..pts.len()).map(|i| v(i).0[c]).collect()
    };
    for c in 0..3 {
        for l in Lobe::ALL {
            let what = format!("{label} lobe {l} channel {c}");
            let a = chan(&|i| cpu[i].0.lobes[l.index()], c);
            let b = chan(&|i| got[i].lobes[l.index()], c);
            compare(&mut worst, &what, &a, &b, &pts);
        }
        let a = chan(&|i| cpu[i].0.isotropic, c);
        let b = chan(&|i| got[i].isotropic, c);
        compare(&mut worst, &format!("{label} residual {c}"), &a, &b, &pts);
        let a = chan(&|i| cpu[i].0.total, c);
        let b = chan(&|i| got[i].total, c);
        compare(&mut worst, &format!("{label} total {c}"), &a, &b, &pts);
    }
    let a: Vec<f32> = cpu.iter().map(|e| e.1).collect();
    let b: Vec<f32> = got.iter().map(|e| e.pdf).collect();
    compare(&mut worst, &format!("{label} pdf"), &a, &b, &pts);
    println!(
        "{label}: {} points, {} values compared, largest relative difference {:.3e}\n    ({})",
        pts.len(),
        worst.compared,
        worst.rel,
        worst.at
    );
    worst
}

pub fn shipped(name: &str) -> AlignedBytes {
    let path = format!("{}/../luts/default/{name}.flut", env!("CARGO_MANIFEST_DIR"));
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    AlignedBytes::copy_from(&bytes)
}

/// Assert every run stayed within the tolerance, after printing all of them.
pub fn assert_all(runs: &[(String, Worst)]) {
    let total: usize = runs.iter().map(|r| r.1.compared).sum();
    let worst = runs
        .iter()
        .max_by(|a, b| a.1.rel.total_cmp(&b.1.rel))
        .unwrap();
    println!(
        "overall: {} runs of {POINTS} points, {total} values compared, largest relative \
         difference {:.3e} ({})",
        runs.len(),
        worst.1.rel,
        worst.0
    );
    for (label, w) in runs {
        assert!(w.compared > 0, "{label}: nothing compared");
        assert!(
            w.rel <= REL_TOL,
            "{label}: relative difference {:.3e} > {REL_TOL:e}: {}",
            w.rel,
            w.at
        );
    }
}

/// Tables the shipped ones do not cover: the dense form, grey records, the θi mirror, a sin
/// θi warp, f32 storage, two parameter axes, and every lobe dropped but one.
pub fn synthetic() -> Vec<u8> {
    let mut b = LutBuilder::new(Provenance {
        baker: "fiberlut-wgpu tests".into(),
        input_hash: "synthetic".into(),
    });
    // Dense, RGB, one parameter axis, sin-warped θi, f32.
    let mut d = MaterialSpec::new("dense", "analytic-test");
    d.theta_i = AxisSpec {
        name: "theta_i".into(),
        warp: Warp::Sin,
        lo: -1.4,
        hi: 1.5,
        nodes: 12,
    };
    d.theta_o_nodes = 24;
    d.phi_nodes = 17;
    d.dtype = Dtype::F32;
    d.param_axes = vec![AxisSpec::param("roughness", 0.1, 0.4, 3)];
    b.add_dense_material(&d, |p: &NodePoint| {
        let base = |k: f64| {
            let g = (-(p.theta_o + p.theta_i).powi(2) / (0.05 + p.params[0])).exp();
            (0.2 + k) * g * (1.0 + 0.5 * p.phi.cos()) + 0.01 * k
        };
        [
            Rgb([base(1.0), base(0.8), base(0.5)]),
            Rgb([base(0.3), base(0.2), base(0.1)]),
            Rgb([base(0.5), base(0.4), base(0.35)]),
            Rgb([base(0.05), base(0.04), base(0.03)]),
        ]
    })
    .unwrap();
    // Lobe form, grey, mirrored θi ≥ 0 (sin warp), two parameter axes, f32, narrow lobes.
    let mut l = MaterialSpec::new("grey_mirror", "analytic-test");
    l.theta_i = AxisSpec {
        name: "theta_i".into(),
        warp: Warp::Sin,
        lo: 0.0,
        hi: core::f64::consts::FRAC_PI_2,
        nodes: 20,
    };
    l.theta_i_mirror = true;
    l.phi_nodes = 25;
    l.dtype = Dtype::F32;
    l.lobes = LobeMask::only(Lobe::R).with(Lobe::Tt).with(Lobe::Trt);
    l.param_axes = vec![
        AxisSpec::param("width", 0.002, 0.3, 4),
        AxisSpec::param("shift", -0.1, 0.1, 2),
    ];
    b.add_lobe_material(&l, |p: &NodePoint| {
        let (w, sh) = (p.params[0], p.params[1]);
        let node = |n: f64, shift: f64, width: f64| LobeNode {
            n: Rgb::splat(n * (1.2 + p.phi.cos())),
            theta_cone: (-p.theta_i + shift)
                .clamp(-core::f64::consts::FRAC_PI_2, core::f64::consts::FRAC_PI_2),
            v: width * width,
        };
        [
            node(0.1, sh, w),
            node(0.6, -0.5 * sh, 2.0 * w),
            node(0.2, 1.5 * sh, 1.5 * w),
            LobeNode::default(),
        ]
    })
    .unwrap();
    b.to_bytes().unwrap()
}

/// `run(label, material, lod, seed)` on every material of every shipped table at both LODs
/// of [`shipped_lods`]; labels start with `what`, seeds with `seed_base`.
pub fn shipped_runs<T>(
    what: &str,
    seed_base: u64,
    mut run: impl FnMut(&str, &Material, Lod, u64) -> T,
) -> Vec<(String, T)> {
    let mut runs = Vec::new();
    for (t, name) in SHIPPED.iter().enumerate() {
        let bytes = shipped(name);
        let lut = fiberlut::Lut::from_bytes(bytes.as_bytes()).unwrap();
        for m in lut.materials() {
            for (k, (lod_name, lod)) in shipped_lods().iter().enumerate() {
                let label = format!("{what} {name}/{} [{lod_name}]", m.name());
                let seed = seed_base + 10 * t as u64 + k as u64;
                let r = run(&label, m, *lod, seed);
                runs.push((label, r));
            }
        }
    }
    runs
}

/// Every shipped table at both LODs, on `ev`'s pipelines; labels start with `language`.
pub fn check_shipped(gpu: &Gpu, ev: &Evaluator, language: &str) -> Vec<(String, Worst)> {
    shipped_runs(language, 1000, |label, m, lod, seed| {
        check_material(gpu, ev, label, m, lod, seed)
    })
}

/// Sampling tolerances (docs/engines.md, "GPU test"): θo and φ to 1e-4 rad; the weight to
/// 1e-4 relative per channel, against the CPU sample's weight and against the CPU's
/// value/pdf at the GPU's direction; the pdf at the sampled direction as the evaluation
/// (`REL_TOL`).
pub const ANGLE_TOL: f64 = 1e-4;
pub const WEIGHT_TOL: f64 = 1e-4;

/// The largest differences between GPU and CPU samples, and where.
#[derive(Default)]
pub struct SampleWorst {
    pub samples: usize,
    /// Samples where one side returned none and the other a direction, or the lobes differ.
    pub mismatched: usize,
    /// Largest |Δθo| or |Δφ| (rad).
    pub angle: f64,
    /// Largest relative difference of a weight channel from the CPU's at the GPU's direction.
    pub weight: f64,
    /// Largest relative difference of a weight channel from the CPU sample's own weight: besides
    /// the arithmetic, this holds how the weight changes over the difference of the directions,
    /// which next to a near-δ lobe (σ = 1e-5 rad) is steep.
    pub weight_raw: f64,
    /// Largest relative difference of the pdf from the CPU's at the GPU's direction.
    pub pdf: f64,
    pub at: String,
}

impl SampleWorst {
    fn note(&mut self, what: &str, d: f64, field: fn(&mut SampleWorst) -> &mut f64, at: &str) {
        let d = if d.is_nan() { f64::INFINITY } else { d };
        let slot = field(self);
        if d > *slot {
            *slot = d;
            self.at = format!("{what} {d:.3e} at {at}");
        }
    }

    pub fn within(&self) -> bool {
        self.samples > 0
            && self.mismatched == 0
            && self.angle <= ANGLE_TOL
            && self.weight <= WEIGHT_TOL
            && self.weight_raw <= WEIGHT_TOL
            && self.pdf <= REL_TOL
    }
}

/// |a − b| / |a| (0 when equal).
fn rel_diff(a: f64, b: f64) -> f64 {
    if a == b {
        0.0
    } else {
        (a - b).abs() / a.abs()
    }
}

/// `POINTS` (θi, u, params) for the sampler: θi a little beyond [−π/2, π/2] and parameters
/// 10% beyond their axes (the clamps), u uniform in [0, 1).
pub fn sample_points(m: &Material, seed: u64) -> Vec<GpuPoint> {
    let mut rng = Rng(seed);
    let axes = param_ranges(m);
    (0..POINTS)
        .map(|_| {
            let mut params = [0.0f32; 4];
            for (p, &(lo, hi)) in params.iter_mut().zip(&axes) {
                let d = 0.1 * (hi - lo);
                *p = rng.range(lo - d, hi + d);
            }
            let theta_i = rng.range(-1.6, 1.6);
            GpuPoint::sample(theta_i, [rng.f32(), rng.f32(), rng.f32()], params)
        })
        .collect()
}

/// Sample `m` at `POINTS` (θi, u) on both sides at `lod` and compare sample by sample.
pub fn check_sampling(
    gpu: &Gpu,
    ev: &Evaluator,
    label: &str,
    m: &Material,
    lod: Lod,
    seed: u64,
) -> SampleWorst {
    let gm = GpuMaterial::upload(&gpu.device, &gpu.queue, &ev.material_layout, m)
        .unwrap_or_else(|e| panic!("{label}: {e}"));
    let pts = sample_points(m, seed);
    let got = ev
        .sample(gpu, &gm, &pts, lod)
        .unwrap_or_else(|e| panic!("{label}: {e}"));
    compare_samples(label, m, lod, &pts, &got)
}

/// The GPU's samples `got` of `pts` against the CPU's, sample by sample.
pub fn compare_samples(
    label: &str,
    m: &Material,
    lod: Lod,
    pts: &[GpuPoint],
    got: &[Option<GpuSample>],
) -> SampleWorst {
    let n_params = param_ranges(m).len();
    let mut w = SampleWorst::default();
    for (p, g) in pts.iter().zip(got) {
        let q = Query {
            params: &p.params[..n_params],
            lod,
        };
        let u = [p.theta_o, p.phi, p.reserved];
        let c = m.sample(&q, p.theta_i, u);
        w.samples += 1;
        let at = format!(
            "θi {} u {u:?} params {:?}: CPU {c:?} GPU {g:?}",
            p.theta_i, p.params
        );
        let (c, g) = match (c, g) {
            (None, None) => continue,
            (Some(c), Some(g)) if c.lobe == g.lobe => (c, *g),
            _ => {
                if w.mismatched == 0 {
                    w.at = format!("mismatch at {at}");
                }
                w.mismatched += 1;
                continue;
            }
        };
        w.note(
            "θo",
            (g.theta_o as f64 - c.theta_o as f64).abs(),
            |w| &mut w.angle,
            &at,
        );
        let dphi = fiberlut::wrap_angle(g.phi - c.phi) as f64;
        w.note("φ", dphi.abs(), |w| &mut w.angle, &at);
        // The CPU's value and density at the GPU's own direction: a narrow lobe's pdf changes
        // by far more than 1e-3 over the 1e-4 rad the directions may differ.
        let e = m.eval(&q, p.theta_i, g.theta_o, g.phi).total;
        let cpu_pdf = m.pdf(&q, p.theta_i, g.theta_o, g.phi) as f64;
        for ch in 0..3 {
            let here = e.0[ch] as f64 / cpu_pdf;
            let gw = g.weight.0[ch] as f64;
            w.note("weight", rel_diff(here, gw), |w| &mut w.weight, &at);
            let raw = rel_diff(c.weight.0[ch] as f64, gw);
            w.note("weight (raw)", raw, |w| &mut w.weight_raw, &at);
        }
        w.note("pdf", rel_diff(cpu_pdf, g.pdf as f64), |w| &mut w.pdf, &at);
    }
    println!(
        "{label}: {} samples, {} mismatched; largest |Δθo|, |Δφ| {:.3e} rad, weight {:.3e} \
         relative at the same direction ({:.3e} against the CPU sample's), pdf {:.3e} relative\n    \
         ({})",
        w.samples, w.mismatched, w.angle, w.weight, w.weight_raw, w.pdf, w.at
    );
    w
}

/// [`check_sampling`] on every shipped table at both LODs.
pub fn check_sampling_shipped(
    gpu: &Gpu,
    ev: &Evaluator,
    language: &str,
) -> Vec<(String, SampleWorst)> {
    shipped_runs(
        &format!("{language} sample"),
        5000,
        |label, m, lod, seed| check_sampling(gpu, ev, label, m, lod, seed),
    )
}

/// Assert every sampling run stayed within the tolerances, after printing all of them.
pub fn assert_sampling(runs: &[(String, SampleWorst)]) {
    let total: usize = runs.iter().map(|r| r.1.samples).sum();
    println!("overall: {} sampling runs, {total} samples", runs.len());
    for (label, w) in runs {
        assert!(
            w.within(),
            "{label}: {} mismatched, angle {:.3e}, weight {:.3e} ({:.3e}), pdf {:.3e}: {}",
            w.mismatched,
            w.angle,
            w.weight,
            w.weight_raw,
            w.pdf,
            w.at
        );
    }
}
