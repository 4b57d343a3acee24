//! Property tests over the whole input domain, extremes forced into every strategy:
//! θ = ±90° and one ulp inside, φ = 0 and ±180°, β from 1e-4 to 1 (and 0), η from 1 + 1e-6
//! to 3, σa from 0 to 1e4, |alpha| up to 15°, u = 0, 1 − ulp and 1. Every analytic model
//! through the registry, and baked lobe-form and dense tables of every model at ordinary and
//! extreme parameters through the runtime. The checks are the library's
//! (`fiberlut_bake::stress`), shared with `fiberlut stress`.
//!
//! Case counts are CI-sized; `FIBERLUT_PROPTEST_SCALE=K` multiplies every count by K (the
//! larger local run of docs/reliability.md).

use std::sync::OnceLock;

use fiberlut::{AlignedBytes, Angles, Lut, Query, Representation, Rgb};
use fiberlut_bake::bake::inline::model_table;
use fiberlut_bake::model::registry::{build, ModelKind, ModelOptions};
use fiberlut_bake::scatter::{Model, Scatter, Table};
use fiberlut_bake::stress::{
    check_albedo, check_point, check_sample, phi_extremes, theta_extremes, StressReport, U_EXTREMES,
};
use fiberlut_bake::FiberParams;
use proptest::prelude::*;
use proptest::sample::select;

const HP: f64 = core::f64::consts::FRAC_PI_2;
const PI: f64 = core::f64::consts::PI;

fn scale() -> u32 {
    std::env::var("FIBERLUT_PROPTEST_SCALE")
        .ok()
        .and_then(|s| s.parse::<u32>().ok())
        .unwrap_or(1)
        .max(1)
}

fn config(ci_cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases: ci_cases * scale(),
        // Failures are reported with their minimal input; nothing is written to the tree.
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

fn theta() -> impl Strategy<Value = f64> {
    prop_oneof![1 => select(theta_extremes().to_vec()), 3 => -HP..=HP]
}

fn phi() -> impl Strategy<Value = f64> {
    prop_oneof![1 => select(phi_extremes().to_vec()), 3 => -PI..=PI]
}

/// f32 angles: the f64 strategy rounded, plus the f32 values one ulp inside ±90° (the f32
/// nearest π/2 lies above it).
fn theta32() -> impl Strategy<Value = f32> {
    let hp = HP as f32;
    let inside = f32::from_bits(hp.to_bits() - 1);
    prop_oneof![
        1 => select(vec![-hp, -inside, 0.0, inside, hp]),
        3 => theta().prop_map(|x| x as f32)
    ]
}

fn phi32() -> impl Strategy<Value = f32> {
    let p = PI as f32;
    let inside = f32::from_bits(p.to_bits() - 1);
    prop_oneof![
        1 => select(vec![0.0, -0.0, p, -p, inside, -inside]),
        3 => phi().prop_map(|x| x as f32)
    ]
}

fn unit() -> impl Strategy<Value = f32> {
    prop_oneof![1 => select(U_EXTREMES.to_vec()), 3 => 0.0f32..1.0]
}

/// log-uniform over [10^lo, 10^hi], with the ends (and `extra`) forced.
fn log_range(lo: f64, hi: f64, extra: &[f64]) -> impl Strategy<Value = f64> {
    let mut ends = vec![10f64.powf(lo), 10f64.powf(hi)];
    ends.extend_from_slice(extra);
    prop_oneof![1 => select(ends), 3 => (lo..=hi).prop_map(|e| 10f64.powf(e))]
}

fn params() -> impl Strategy<Value = FiberParams> {
    let eta = prop_oneof![
        1 => select(vec![1.0 + 1e-6, 3.0]),
        3 => (-6.0f64..=2f64.log10()).prop_map(|e| 1.0 + 10f64.powf(e))
    ];
    let beta = || log_range(-4.0, 0.0, &[0.0]);
    let sigma = || log_range(-3.0, 4.0, &[0.0, 0.0]);
    let a15 = 15f64.to_radians();
    let alpha = prop_oneof![1 => select(vec![-a15, 0.0, a15]), 3 => -a15..=a15];
    (
        eta,
        beta(),
        beta(),
        beta(),
        alpha,
        (sigma(), sigma(), sigma()),
    )
        .prop_map(
            |(eta, beta, beta_m, beta_n, alpha, (s0, s1, s2))| FiberParams {
                eta,
                beta,
                beta_m: beta_m.min(1.0),
                beta_n: beta_n.min(1.0),
                alpha,
                sigma_a: Rgb([s0, s1, s2]),
            },
        )
}

fn assert_clean(r: &StressReport, what: &str) {
    assert_eq!(r.failures(), 0, "{what}: {}", r.summary());
}

// ---------------------------------------------------------------------------------------
// Analytic models.

fn model_point(kind: ModelKind, p: FiberParams, ti: f64, to: f64, phi: f64) {
    let m = build(kind, &p, ModelOptions::default()).expect("in-domain parameters build");
    let mut r = StressReport::default();
    check_point(
        &Model(m.as_ref()),
        Angles {
            theta_i: ti,
            theta_o: to,
            phi,
        },
        &mut r,
    );
    assert_clean(&r, &format!("{} {p:?}", kind.name()));
}

proptest! {
    #![proptest_config(config(48))]
    #[test]
    fn deon14_values(p in params(), ti in theta(), to in theta(), phi in phi()) {
        model_point(ModelKind::Deon14, p, ti, to, phi);
    }
    #[test]
    fn chiang16_values(p in params(), ti in theta(), to in theta(), phi in phi()) {
        model_point(ModelKind::Chiang16, p, ti, to, phi);
    }
    #[test]
    fn deon11_values(p in params(), ti in theta(), to in theta(), phi in phi()) {
        model_point(ModelKind::Deon11, p, ti, to, phi);
    }
    #[test]
    fn marschner03_values(p in params(), ti in theta(), to in theta(), phi in phi()) {
        model_point(ModelKind::Marschner03, p, ti, to, phi);
    }
}

/// The albedo of the energy-conserving models stays ≤ 1 + 1e-4 everywhere.
fn model_albedo(kind: ModelKind, p: FiberParams, ti: f64) -> StressReport {
    let m = build(kind, &p, ModelOptions::default()).expect("in-domain parameters build");
    let mut r = StressReport::default();
    check_albedo(&Model(m.as_ref()), ti, &mut r);
    r
}

proptest! {
    // chiang16's and deon11's albedos integrate over h per call (about a second at narrow
    // lobes), deon14's is a cached closed form.
    #![proptest_config(config(6))]
    #[test]
    fn deon14_albedo(p in params(), ti in theta()) {
        assert_clean(&model_albedo(ModelKind::Deon14, p, ti), &format!("deon14 {p:?}"));
    }
    #[test]
    fn chiang16_albedo(p in params(), ti in theta()) {
        assert_clean(&model_albedo(ModelKind::Chiang16, p, ti), &format!("chiang16 {p:?}"));
    }
    /// deon11 is not energy conserving (docs/models.md: up to 1.0047 at θi ≤ 30°, and
    /// grazing incidence is worse); its albedo must still be finite and non-negative.
    #[test]
    fn deon11_albedo_is_finite(p in params(), ti in theta()) {
        let r = model_albedo(ModelKind::Deon11, p, ti);
        prop_assert_eq!(r.failures() - r.albedo, 0, "{}", r.summary());
    }
}

proptest! {
    // marschner03 has no closed-form albedo: each case is a 4·10⁵-point quadrature.
    #![proptest_config(config(2))]
    /// marschner03 is not energy conserving either (docs/models.md; 1.85 at θi = −90°).
    #[test]
    fn marschner03_albedo_is_finite(p in params(), ti in theta()) {
        let r = model_albedo(ModelKind::Marschner03, p, ti);
        prop_assert_eq!(r.failures() - r.albedo, 0, "{}", r.summary());
    }
}

// Validation: out-of-domain parameters are errors naming the parameter; in-domain ones build
// (above) and give finite results.
fn bad_value() -> impl Strategy<Value = f64> {
    select(vec![
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        -1e-300,
        -1.0,
        -1e300,
    ])
}

proptest! {
    #![proptest_config(config(64))]
    #[test]
    fn out_of_domain_parameters_are_named_errors(
        p in params(),
        which in 0usize..7,
        bad in bad_value(),
        kind in select(ModelKind::ALL.to_vec()),
        over in 1.0f64..1e6,
    ) {
        let mut q = p;
        let name = match which {
            0 => { q.eta = if bad.is_finite() { 1.0 - bad.abs().min(1.0) } else { bad }; "eta" }
            1 => { q.beta = bad; "beta" }
            2 => { q.beta_m = if bad.is_finite() { 1.0 + over } else { bad }; "beta_m" }
            3 => { q.beta_n = bad; "beta_n" }
            4 => { q.alpha = if bad.is_finite() { 30f64.to_radians() * (1.0 + 1e-9) * over } else { bad }; "alpha" }
            5 => { q.sigma_a.0[1] = bad; "sigma_a" }
            _ => { q.eta = 1.0; "eta" }
        };
        match build(kind, &q, ModelOptions::default()) {
            Ok(_) => prop_assert!(false, "{} built with {name} = out of domain: {q:?}", kind.name()),
            Err(e) => {
                prop_assert_eq!(e.parameter(), name);
                prop_assert!(e.to_string().contains(name), "{}", e);
            }
        }
    }

    #[test]
    fn out_of_domain_angles_are_named_errors(
        t in prop_oneof![
            select(vec![f64::NAN, f64::INFINITY, -f64::INFINITY]),
            (HP + 1e-12)..10.0,
            -10.0..-(HP + 1e-12),
        ],
        slot in 0usize..3,
        ok in theta(),
    ) {
        let mut a = [ok, ok, 0.5];
        a[slot] = t;
        let r = fiberlut::Angles::new(a[0], a[1], a[2]);
        // φ is wrapped, so only a non-finite φ is out of domain.
        let expect_err = slot < 2 || !t.is_finite();
        prop_assert_eq!(r.is_err(), expect_err, "{:?} {:?}", a, r);
        if let Err(e) = r {
            prop_assert!(["theta_i", "theta_o", "phi"].contains(&e.name), "{}", e.name);
        }
    }
}

// ---------------------------------------------------------------------------------------
// Baked tables: both runtime representations of every model, at default parameters and at
// two extreme parameter sets.

struct Baked {
    label: String,
    bytes: AlignedBytes,
}

fn extreme_params() -> [(&'static str, FiberParams); 3] {
    let d = FiberParams::default();
    [
        ("default", d),
        (
            "narrow",
            FiberParams {
                eta: 1.0 + 1e-6,
                beta: 1e-4,
                beta_m: 1e-4,
                beta_n: 1e-4,
                alpha: 15f64.to_radians(),
                sigma_a: Rgb([0.0, 1.0, 1e4]),
            },
        ),
        (
            "wide",
            FiberParams {
                eta: 3.0,
                beta: 1.0,
                beta_m: 1.0,
                beta_n: 1.0,
                alpha: -15f64.to_radians(),
                sigma_a: Rgb([0.0, 0.0, 0.0]),
            },
        ),
    ]
}

fn tables() -> &'static [Baked] {
    static T: OnceLock<Vec<Baked>> = OnceLock::new();
    T.get_or_init(|| {
        let mut v = Vec::new();
        for kind in ModelKind::ALL {
            for (pname, p) in extreme_params() {
                for form in [Representation::Lobe, Representation::Dense] {
                    // The lobe form of chiang16 and deon11 is moment-fitted by adaptive
                    // quadrature: 16–26 s per narrow table on the CI machine. CI bakes those
                    // two in the dense form only; the scaled local run bakes all 24.
                    let slow = matches!(kind, ModelKind::Chiang16 | ModelKind::Deon11)
                        && pname == "narrow"
                        && form == Representation::Lobe;
                    if slow && scale() == 1 {
                        continue;
                    }
                    let label = format!("{} {pname} {form:?}", kind.name());
                    let bytes = model_table(kind, &p, form, 4, 5, 6)
                        .unwrap_or_else(|e| panic!("{label}: does not bake: {e}"));
                    v.push(Baked { label, bytes });
                }
            }
        }
        v
    })
}

fn with_table(i: usize, f: impl FnOnce(&Baked, &fiberlut::Material)) {
    let t = &tables()[i % tables().len()];
    let lut = Lut::from_bytes(t.bytes.as_bytes()).expect("a baked table loads");
    f(t, &lut.materials()[0]);
}

proptest! {
    #![proptest_config(config(1500))]
    #[test]
    fn table_values(i in 0usize..24, ti in theta32(), to in theta32(), phi in phi32()) {
        with_table(i, |t, m| {
            let mut r = StressReport::default();
            let a = Angles { theta_i: ti as f64, theta_o: to as f64, phi: phi as f64 };
            check_point(&Table::full(m), a, &mut r);
            assert_clean(&r, &t.label);
        });
    }
    #[test]
    fn table_samples(i in 0usize..24, ti in theta32(), u in [unit(), unit(), unit()]) {
        with_table(i, |t, m| {
            let mut r = StressReport::default();
            check_sample(&Table::full(m), ti as f64, u, &mut r);
            assert_clean(&r, &t.label);
        });
    }
    /// Table albedos are finite and non-negative. They are *not* all ≤ 1 + 1e-4: the albedo
    /// of a table is that of its interpolated values, and at this coarse test resolution
    /// (4 θi × 5 φ × 6 θo) even deon14's tables exceed 1 (1.044 lobe form, 14.2 dense at
    /// θi = −90°; docs/reliability.md, "Known failures"). The bound is checked on the models.
    #[test]
    fn table_albedo_is_finite(i in 0usize..24, ti in theta32()) {
        with_table(i, |t, m| {
            let mut r = StressReport::default();
            check_albedo(&Table::full(m), ti as f64, &mut r);
            assert_eq!(r.failures(), r.albedo, "{}: {}", t.label, r.summary());
        });
    }
}

proptest! {
    #![proptest_config(config(200))]
    /// A table through the `Scatter` interface is the runtime's eval, pdf, sample and albedo,
    /// widened exactly to f64.
    #[test]
    fn table_scatter_is_the_runtime_widened(
        i in 0usize..24, ti in theta32(), to in theta32(), phi in phi32(),
        u in [unit(), unit(), unit()],
    ) {
        with_table(i, |t, m| {
            let (s, q) = (Table::full(m), Query::FULL);
            let a = Angles { theta_i: ti as f64, theta_o: to as f64, phi: phi as f64 };
            let wide = |c: Rgb| c.0.map(f64::from);
            let (e, w) = (m.eval(&q, ti, to, phi), s.eval(&a));
            assert_eq!(w.total.0, wide(e.total), "{}", t.label);
            assert_eq!(w.isotropic.map(|c| c.0), Some(wide(e.isotropic)));
            for l in 0..4 {
                assert_eq!(w.lobes[l].value.0, wide(e.lobes[l]), "{} lobe {l}", t.label);
            }
            let sm = s.sampler().expect("a table samples");
            assert_eq!(sm.pdf(&a), m.pdf(&q, ti, to, phi) as f64);
            let got = sm.sample(ti as f64, u).map(|x| (x.theta_o, x.phi, x.pdf, x.weight.0));
            let want = m.sample(&q, ti, u).map(|x| {
                (x.theta_o as f64, x.phi as f64, x.pdf as f64, wide(x.weight))
            });
            assert_eq!(got, want, "{}", t.label);
            assert_eq!(s.albedo(ti as f64).total.0, wide(m.albedo(&q, ti).total));
        });
    }
}

#[test]
fn every_table_bakes() {
    assert_eq!(tables().len(), if scale() == 1 { 22 } else { 24 });
}
