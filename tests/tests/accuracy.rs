//! Accuracy of a baked table: a lobe-form table built from deon14 at the default resolution is
//! within 0.5% (S-weighted relative L2, `fiberlut_bake::bake::compute::verify`) of deon14
//! itself, at random θi and directions drawn from the table's sampler and the uniform sphere.
use fiberlut_bake::bake::compute::compute;
use fiberlut_bake::bake::compute::verify::{held_out_error_n, HeldOut};
use fiberlut_bake::bake::manifest::Manifest;
use fiberlut_bake::bake::plan::plan;
use fiberlut_bake::bake::table::build_flut;
use fiberlut_bake::bake::types::Res;

fn error_of(manifest: &str, res: Option<Res>) -> (f64, usize) {
    let m = Manifest::parse(manifest, "t.toml").unwrap();
    let job = &plan(&m, manifest, "t.toml").unwrap()[0];
    let d = fiberlut_bake::bake::plan::DEFAULT_LOBE_RESOLUTION;
    let res = res.unwrap_or(Res {
        theta_i: d.theta_i,
        phi: d.phi,
        theta_o: 0,
    });
    let t = compute(job, res).unwrap();
    let bytes = build_flut(&t, "").unwrap();
    // Four independent 20,000-point runs, pooled: the estimator of ε² is a ratio of sums, and
    // its heavy tail (rare bright, misplaced grazing lobes) makes single runs scatter.
    let runs: Vec<HeldOut> = (1..=4)
        .map(|seed| held_out_error_n(job, bytes.as_bytes(), seed, 20_000))
        .collect();
    eprintln!(
        "  runs: {:?}",
        runs.iter()
            .map(|r| r.relative_l2.unwrap())
            .collect::<Vec<_>>()
    );
    (HeldOut::pooled(&runs).relative_l2.unwrap(), bytes.len())
}

#[test]
fn default_resolution_is_within_half_a_percent() {
    let cases = [
        ("default deon14 (beta 0.1, white)", "[[material]]\nname = \"a\"\nmodel = \"deon14\"\n"),
        ("dark brown", "[[material]]\nname = \"a\"\nmodel = \"deon14\"\nbeta = 0.12\neumelanin = 1.3\npheomelanin = 0.2\n"),
        ("rough", "[[material]]\nname = \"a\"\nmodel = \"deon14\"\nbeta = 0.6\n"),
    ];
    for (label, text) in cases {
        let (e, bytes) = error_of(text, None);
        eprintln!(
            "{label}: relative L2 {:.3}% at the default resolution ({bytes} bytes)",
            100.0 * e
        );
        assert!(e <= 0.005, "{label}: {e}");
    }
}

/// Error against resolution for the default material (prints the table that
/// docs/performance.md records): `cargo test -p fiberlut-tests --release --test accuracy -- --ignored --nocapture`.
#[test]
#[ignore]
fn error_against_resolution() {
    let text = "[[material]]\nname = \"a\"\nmodel = \"deon14\"\n";
    for (ti, phi) in [
        (32, 33),
        (48, 33),
        (64, 33),
        (64, 49),
        (64, 65),
        (96, 65),
        (96, 97),
        (128, 129),
    ] {
        let (e, bytes) = error_of(
            text,
            Some(Res {
                theta_i: ti,
                phi,
                theta_o: 0,
            }),
        );
        println!("{ti:>4} x {phi:<4} {bytes:>8} bytes  {:.3}%", 100.0 * e);
    }
}
