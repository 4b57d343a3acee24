//! Tests of the CPU fiber renderer (baker/src/render, docs/render.md).

use fiberlut::{Lut, Query, Rgb};
use fiberlut_bake::mc::rng::PathRng;
use fiberlut_bake::model::registry::{build, ModelKind, ModelOptions};
use fiberlut_bake::render::bvh::{Bvh, Skip};
use fiberlut_bake::render::camera::Camera;
use fiberlut_bake::render::integrator::{uniform_sphere, Estimator, Integrator, Lighting};
use fiberlut_bake::render::light::{PointLight, Sky};
use fiberlut_bake::render::scene::{LockParams, Scene, Segment};
use fiberlut_bake::render::{
    bake_deon14_table, chiang16_roughness, composite, read_table, render_views, table_params,
    Image, RenderConfig, RenderError,
};
use fiberlut_bake::scatter::{Model, Scatter, Table};
use fiberlut_bake::FiberParams;
use glam::Vec3A;

fn seg(p0: Vec3A, p1: Vec3A, r: f32) -> Segment {
    let t = (p1 - p0).normalize();
    Segment {
        p0,
        p1,
        t0: t,
        t1: t,
        radius: r,
        fiber: 0,
        index: 0,
    }
}

fn u(rng: &mut PathRng) -> f32 {
    rng.uniform() as f32
}

#[test]
fn ray_cylinder_intersection() {
    let s = seg(Vec3A::new(-1.0, 0.0, 0.0), Vec3A::new(1.0, 0.0, 0.0), 0.1);
    let down = Vec3A::new(0.0, 0.0, -1.0);
    // Head-on through the axis: the entry point is r before the axis.
    let h = s
        .intersect(Vec3A::new(0.3, 0.0, 5.0), down, 0.0, 100.0)
        .unwrap();
    assert!(
        (h.t - 4.9).abs() < 1e-5 && (h.s - 0.65).abs() < 1e-6,
        "{h:?}"
    );
    // Offset by y = 0.05: t = 5 − √(r² − y²).
    let h = s
        .intersect(Vec3A::new(0.3, 0.05, 5.0), down, 0.0, 100.0)
        .unwrap();
    assert!(
        (h.t - (5.0 - (0.01f32 - 0.0025).sqrt())).abs() < 1e-5,
        "{h:?}"
    );
    // Misses: beside the cylinder, beyond its end, behind the origin, past t_max.
    assert!(s
        .intersect(Vec3A::new(0.3, 0.11, 5.0), down, 0.0, 100.0)
        .is_none());
    assert!(s
        .intersect(Vec3A::new(1.2, 0.0, 5.0), down, 0.0, 100.0)
        .is_none());
    assert!(s
        .intersect(Vec3A::new(0.3, 0.0, 5.0), -down, 0.0, 100.0)
        .is_none());
    assert!(s
        .intersect(Vec3A::new(0.3, 0.0, 5.0), down, 0.0, 4.8)
        .is_none());
    // From inside (on the axis): the exit point.
    let h = s
        .intersect(Vec3A::new(0.3, 0.0, 0.0), down, 0.0, 100.0)
        .unwrap();
    assert!((h.t - 0.1).abs() < 1e-6);
    // Parallel to the axis: no hit.
    assert!(s
        .intersect(Vec3A::new(-5.0, 0.05, 0.0), Vec3A::X, 0.0, 100.0)
        .is_none());
    // Random oblique rays of a thin fiber away from the origin, against the roots of the
    // infinite cylinder solved independently in f64 (|w + t d − ((w + t d)·a) a|² = r²). The
    // side is open at the ends (segments chain; no caps), so a ray entering through an end
    // reports its exit through the side.
    let thin = seg(
        Vec3A::new(0.2, -0.7, 0.1),
        Vec3A::new(0.25, -0.6, 0.12),
        0.004,
    );
    let mut rng = PathRng::new(3, 0, 0);
    let (mut hits, mut misses) = (0, 0);
    let f = |v: Vec3A| [v.x as f64, v.y as f64, v.z as f64];
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    for _ in 0..4000 {
        let target = thin.axis_point(u(&mut rng) * 1.2 - 0.1)
            + Vec3A::new(u(&mut rng) - 0.5, u(&mut rng) - 0.5, u(&mut rng) - 0.5) * 0.012;
        let o = target + uniform_sphere(u(&mut rng), u(&mut rng)) * 4.0;
        let d = (target - o).normalize();
        let (p0, ax, o64, d64) = (f(thin.p0), f(thin.p1 - thin.p0), f(o), f(d));
        let len = dot(ax, ax).sqrt();
        let a = ax.map(|x| x / len);
        let w = [o64[0] - p0[0], o64[1] - p0[1], o64[2] - p0[2]];
        let (wa, da) = (dot(w, a), dot(d64, a));
        let wp: [f64; 3] = core::array::from_fn(|k| w[k] - wa * a[k]);
        let dp: [f64; 3] = core::array::from_fn(|k| d64[k] - da * a[k]);
        let (qa, qb, qc) = (dot(dp, dp), 2.0 * dot(wp, dp), dot(wp, wp) - 1.6e-5);
        let disc = qb * qb - 4.0 * qa * qc;
        let roots: Vec<f64> = if disc >= 0.0 {
            [
                (-qb - disc.sqrt()) / (2.0 * qa),
                (-qb + disc.sqrt()) / (2.0 * qa),
            ]
            .into_iter()
            .filter(|&t| t > 0.0 && t < 10.0 && (0.0..=len).contains(&(wa + t * da)))
            .collect()
        } else {
            vec![]
        };
        match (thin.intersect(o, d, 0.0, 10.0), roots.first()) {
            (Some(h), Some(&t)) => {
                hits += 1;
                assert!((h.t as f64 - t).abs() < 2e-5, "{} vs {t}", h.t);
                assert!((h.s as f64 - (wa + t * da) / len).abs() < 1e-3);
            }
            (None, None) => misses += 1,
            // A grazing ray may flip between hit and miss within rounding.
            (h, t) => assert!(disc.abs() < 1e-9 * qb * qb, "{h:?} vs {t:?}"),
        }
    }
    assert!(hits > 500 && misses > 500, "{hits} hits, {misses} misses");
}

#[test]
fn bvh_matches_brute_force() {
    let scene = Scene::lock(&LockParams {
        fibers: 60,
        segments_per_fiber: 24,
        ..LockParams::default()
    });
    let bvh = Bvh::build(&scene);
    let segs = &scene.segments;
    let (lo, hi) = scene.bounds();
    let mut rng = PathRng::new(9, 0, 0);
    let mut hits = 0;
    for i in 0..3000 {
        let r3 = |rng: &mut PathRng| Vec3A::new(u(rng), u(rng), u(rng));
        let target = lo + (hi - lo) * r3(&mut rng);
        let o = if i % 2 == 0 {
            target + uniform_sphere(u(&mut rng), u(&mut rng)) * 3.0
        } else {
            lo + (hi - lo) * r3(&mut rng)
        };
        let d = (target - o).normalize_or(Vec3A::X);
        let t_max = if i % 3 == 0 { 1.5 } else { f32::INFINITY };
        let skip = (i % 5 == 0).then(|| Skip {
            fiber: segs[i % segs.len()].fiber,
            index: segs[i % segs.len()].index,
        });
        let brute = segs
            .iter()
            .enumerate()
            .filter(|(_, s)| !skip.is_some_and(|k| k.skips(s)))
            .filter_map(|(k, s)| s.intersect(o, d, 0.0, t_max).map(|h| (k as u32, h)))
            .min_by(|a, b| a.1.t.total_cmp(&b.1.t));
        let fast = bvh.closest(segs, o, d, 0.0, t_max, skip);
        match (brute, fast) {
            (None, None) => {}
            (Some((k, h)), Some(f)) => {
                hits += 1;
                assert_eq!(h.t, f.hit.t, "ray {i}");
                assert_eq!(segs[k as usize].p0, segs[f.segment as usize].p0);
            }
            other => panic!("ray {i}: brute force {:?}, BVH {:?}", other.0, other.1),
        }
        assert_eq!(
            bvh.occluded(segs, o, d, 0.0, t_max, skip),
            brute.is_some(),
            "ray {i}"
        );
    }
    assert!(hits > 300, "only {hits} hits");
}

/// Mean and standard error of the radiance of one camera ray hitting an isolated fiber in a
/// constant environment, over `n` calls of `env` uniform directions each.
fn furnace_radiance(bsdf: &dyn Scatter, tilt: f32, n: u64, env: u32) -> ([f64; 3], [f64; 3]) {
    // A 40-unit fiber through the origin, tilted by `tilt` toward the camera (+z): the
    // camera direction then has θ = tilt. Nothing else in the scene, so nothing occludes.
    let axis = Vec3A::new(0.0, -tilt.cos(), tilt.sin());
    let scene = Scene {
        segments: vec![seg(axis * -20.0, axis * 20.0, 0.01)],
    };
    let bvh = Bvh::build(&scene);
    let integ = Integrator {
        scene: &scene,
        bvh: &bvh,
        camera: Camera::look_at(Vec3A::new(0.0, 0.0, 5.0), Vec3A::ZERO, Vec3A::Y, 0.5, 8, 8),
        lighting: Lighting {
            point: PointLight {
                position: Vec3A::new(0.0, 0.0, 1e3),
                intensity: Vec3A::ZERO,
            },
            sky: Sky::constant(Vec3A::splat(2.0)),
        },
        estimator: Estimator {
            samples_per_pixel: 1,
            env_samples: env,
            bounces: 2,
            seed: 5,
        },
    };
    let d = Vec3A::new(0.0, 0.0, -1.0);
    let (mut s1, mut s2) = ([0.0f64; 3], [0.0f64; 3]);
    for k in 0..n {
        let mut rng = PathRng::new(5, 0, k);
        let l = integ.radiance(bsdf, d, &mut rng).to_array();
        for c in 0..3 {
            s1[c] += l[c] as f64;
            s2[c] += (l[c] as f64).powi(2);
        }
    }
    let mean = s1.map(|x| x / n as f64);
    let se = core::array::from_fn(|c| ((s2[c] / n as f64 - mean[c].powi(2)) / n as f64).sqrt());
    (mean, se)
}

fn check_furnace(what: &str, got: ([f64; 3], [f64; 3]), expected: [f64; 3]) {
    let (mean, se) = got;
    for c in 0..3 {
        eprintln!(
            "{what} channel {c}: {:.4} ± {:.4}, expected {:.4}",
            mean[c], se[c], expected[c]
        );
        assert!(
            (mean[c] - expected[c]).abs() < 4.0 * se[c] + 1e-4 * expected[c],
            "{what} channel {c}: {} ± {} vs {}",
            mean[c],
            se[c],
            expected[c]
        );
        // The check must be able to fail: the noise is small against the signal.
        assert!(se[c] < 0.02 * expected[c], "{what}: too noisy to judge");
    }
}

#[test]
fn white_furnace_isolated_fiber() {
    // A deon14 table with σa = 0 (albedo 1) and the MC table (σa > 0, coloured): the fiber's
    // radiance is L_env · albedo(θ_camera) in the camera slot, for tilts where the two slot
    // conventions would differ.
    let tilt = 0.6f32;
    let lenv = 2.0;
    let p0 = FiberParams {
        beta: 0.15,
        sigma_a: Rgb::zero(),
        ..FiberParams::default()
    };
    let (bytes, _) = bake_deon14_table(&p0).unwrap();
    let lut = Lut::from_bytes(bytes.as_bytes()).unwrap();
    let m = &lut.materials()[0];
    let a = m.albedo(&Query::FULL, tilt).total.0;
    assert!((a[0] - 1.0).abs() < 1e-3, "table albedo {a:?}");
    let got = furnace_radiance(&Table::full(m), tilt, 4000, 16);
    check_furnace("deon14 table, sigma_a 0", got, a.map(|x| lenv * x as f64));

    let mc_bytes = read_table(&RenderConfig::default_mc_table()).unwrap();
    let mc_lut = Lut::from_bytes(mc_bytes.as_bytes()).unwrap();
    let mc = &mc_lut.materials()[0];
    let a = mc.albedo(&Query::FULL, tilt).total.0;
    let got = furnace_radiance(&Table::full(mc), tilt, 4000, 16);
    check_furnace("MC table", got, a.map(|x| lenv * x as f64));

    // The analytic deon14 with the MC table's absorption: its own albedo.
    let p = table_params(&mc.meta().params, std::path::Path::new("mc")).unwrap();
    let model = build(ModelKind::Deon14, &p, ModelOptions::default()).unwrap();
    let a = model
        .albedo(tilt as f64)
        .iter()
        .fold(Rgb::zero(), |s, x| s + *x)
        .0;
    let got = furnace_radiance(&Model(model.as_ref()), tilt, 4000, 16);
    check_furnace("deon14 analytic", got, a.map(|x| lenv * x));
}

fn tiny() -> RenderConfig {
    RenderConfig {
        width: 12,
        height: 9,
        samples_per_pixel: 1,
        env_samples: 1,
        bounces: 1,
        ..RenderConfig::preview()
    }
}

#[test]
fn byte_identical_for_one_and_two_threads() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let views = render_views(&tiny()).unwrap();
            views
                .iter()
                .flat_map(|v| v.panels.iter().map(|p| p.image.png_bytes().unwrap()))
                .collect::<Vec<_>>()
        })
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a.len(), 8);
    assert_eq!(a, b);
    // Not trivially equal: the panels differ from each other.
    assert!(a.windows(2).any(|w| w[0] != w[1]));
}

#[test]
fn png_writes_and_decodes() {
    let mut img = Image::new(3, 2, 2.0);
    img.pixels = vec![
        [0.0, 0.25, 0.5],
        [1.0, 2.0, -1.0],
        [0.1, 0.01, 0.001],
        [0.0; 3],
        [0.3; 3],
        [f32::NAN, 0.0, 0.0],
    ];
    let bytes = img.to_srgb8();
    // exposure 2: 0.25 → 0.5 linear → sRGB 188; ≥ 0.5 clips to 255; negative and NaN → 0.
    assert_eq!(&bytes[0..6], &[0, 188, 255, 255, 255, 0]);
    assert_eq!(bytes[15], 0);
    let dir = std::env::temp_dir().join(format!("fiberlut-render-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("a.png");
    img.write_png(&path).unwrap();
    let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).unwrap()));
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (3, 2));
    assert_eq!(&buf[..info.buffer_size()], &bytes[..]);
    // Composite: 2 columns with a 1-pixel gap.
    let c = composite(&[&img, &img, &img], 2, 1).unwrap();
    assert_eq!((c.width, c.height), (7, 5));
    assert_eq!(c.pixel(4, 0), img.pixel(0, 0));
    assert_eq!(c.pixel(3, 0), [0.0; 3]);
    assert_eq!(c.pixel(1, 4), img.pixel(1, 1));
    let other = Image::new(2, 2, 2.0);
    assert!(matches!(
        composite(&[&img, &other], 2, 1),
        Err(RenderError::Composite(_))
    ));
    // A folder that does not exist: a clear error, and no file.
    let bad = dir.join("missing").join("b.png");
    let e = img.write_png(&bad).unwrap_err();
    assert!(e.to_string().contains("missing"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_settings_name_the_problem() {
    let e = render_views(&RenderConfig { width: 0, ..tiny() }).unwrap_err();
    assert!(e.to_string().contains("width"), "{e}");
    let e = render_views(&RenderConfig {
        exposure: f32::NAN,
        ..tiny()
    })
    .unwrap_err();
    assert!(e.to_string().contains("exposure"), "{e}");
    let e = render_views(&RenderConfig {
        mc_table: "no/such.flut".into(),
        ..tiny()
    })
    .unwrap_err();
    assert!(e.to_string().contains("no/such.flut"), "{e}");
}

#[test]
fn chiang16_roughness_matches_deon14_r_widths() {
    use fiberlut_bake::model::chiang16::{logistic_scale, longitudinal_variances};
    for beta in [0.02, 0.1, 0.15, 0.3] {
        let (bm, bn) = chiang16_roughness(beta);
        let v0 = longitudinal_variances(bm)[0];
        let s = logistic_scale(bn);
        let pi2 = core::f64::consts::PI.powi(2);
        assert!((v0 / (beta * beta) - 1.0).abs() < 1e-9, "{beta}: {v0}");
        assert!((pi2 * s * s / 3.0 / (2.0 * beta * beta) - 1.0).abs() < 1e-9);
    }
}
