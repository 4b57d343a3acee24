//! `fiberlut mc` end to end: JSON shape (docs/cli.md), determinism across thread counts,
//! reproducible EXR bytes, one-line errors naming the parameter.

use std::process::Command;

fn fiberlut(args: &[&str], threads: &str) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_fiberlut"))
        .args(args)
        .env("RAYON_NUM_THREADS", threads)
        .output()
        .expect("the binary runs")
}

/// The JSON with the `seconds` value blanked.
fn without_seconds(stdout: &[u8]) -> String {
    let s = String::from_utf8(stdout.to_vec()).unwrap();
    let i = s.find("\"seconds\":").expect("seconds field") + "\"seconds\":".len();
    let j = i + s[i..].find(',').unwrap();
    format!("{}{}", &s[..i], &s[j..])
}

const ARGS: [&str; 14] = [
    "mc",
    "--theta-i",
    "35",
    "--beta",
    "0.15",
    "--alpha",
    "2",
    "--sigma-a",
    "0.1,0.2,0.4",
    "--paths",
    "150001",
    "--bins-phi",
    "12",
    "--json",
];

#[test]
fn json_identical_on_one_and_two_threads() {
    let a = fiberlut(&ARGS, "1");
    let b = fiberlut(&ARGS, "2");
    assert!(a.status.success() && b.status.success());
    assert_eq!(without_seconds(&a.stdout), without_seconds(&b.stdout));
}

#[test]
fn json_has_the_contract_shape() {
    let out = fiberlut(&ARGS, "2");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["theta_i"], 35.0);
    assert_eq!(v["paths"], 150001);
    assert_eq!(v["seed"], 1);
    assert!(v["seconds"].as_f64().unwrap() >= 0.0);
    assert_eq!(v["params"]["alpha"], 2.0);
    assert_eq!(v["params"]["sigma_a"][2], 0.4);
    let mut total = [0.0; 3];
    for l in ["r", "tt", "trt", "res"] {
        for c in 0..3 {
            total[c] += v["lobes"][l]["albedo"][c].as_f64().unwrap();
            assert!(v["lobes"][l]["stderr"][c].as_f64().unwrap() > 0.0);
        }
        let bins = v["phi_moments"][l].as_array().unwrap();
        assert_eq!(bins.len(), 12);
        assert_eq!(bins[0]["phi_lo"], 0.0);
        assert_eq!(bins[11]["phi_hi"], 180.0);
        assert_eq!(bins[0]["phi"], 7.5);
        // Σ weight over φ bins = the lobe's mean-of-RGB albedo.
        let w: f64 = bins.iter().map(|b| b["weight"].as_f64().unwrap()).sum();
        let a: f64 = (0..3)
            .map(|c| v["lobes"][l]["albedo"][c].as_f64().unwrap())
            .sum::<f64>()
            / 3.0;
        assert!((w - a).abs() < 1e-12, "{l}: {w} vs {a}");
    }
    // Absorption: red survives best; red has σa = 0.1, so total + lost < 1.
    let lost = v["lost"][0].as_f64().unwrap();
    assert!(total[0] + lost < 1.0 && total[0] > total[1] && total[1] > total[2]);
}

#[test]
fn exr_bytes_are_reproducible_and_readable() {
    let dir = std::env::temp_dir().join(format!("fiberlut-mc-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (p1, p2) = (dir.join("a.exr"), dir.join("b.exr"));
    for (p, threads) in [(&p1, "1"), (&p2, "2")] {
        let out = fiberlut(
            &[
                "mc",
                "--theta-i",
                "20",
                "--paths",
                "20000",
                "--bins-theta-o",
                "16",
                "--bins-phi",
                "8",
                "--out",
                p.to_str().unwrap(),
            ],
            threads,
        );
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            !out.stdout.is_empty(),
            "the table is printed without --json"
        );
    }
    let (a, b) = (std::fs::read(&p1).unwrap(), std::fs::read(&p2).unwrap());
    assert_eq!(a, b);
    assert_eq!(&a[..4], &[0x76, 0x2f, 0x31, 0x01], "OpenEXR magic");
    // No temporary file is left behind.
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 2);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn invalid_values_give_one_line_errors_naming_the_parameter() {
    let cases: [(&[&str], &str); 7] = [
        (
            &["mc", "--theta-i", "30", "--eta", "0.9", "--paths", "1000"],
            "eta",
        ),
        (&["mc", "--theta-i", "95", "--paths", "1000"], "theta_i"),
        (
            &["mc", "--theta-i", "30", "--beta", "-0.1", "--paths", "1000"],
            "beta",
        ),
        (
            &["mc", "--theta-i", "30", "--alpha", "40", "--paths", "1000"],
            "alpha",
        ),
        (
            &[
                "mc",
                "--theta-i",
                "30",
                "--sigma-a",
                "1,2",
                "--paths",
                "1000",
            ],
            "sigma-a",
        ),
        (&["mc", "--theta-i", "30", "--paths", "10"], "paths"),
        (
            &[
                "mc",
                "--theta-i",
                "30",
                "--paths",
                "1000",
                "--bins-phi",
                "0",
            ],
            "bins_phi",
        ),
    ];
    for (args, name) in cases {
        let out = fiberlut(args, "1");
        assert!(!out.status.success(), "{args:?} must fail");
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(name), "{args:?}: '{err}' does not name {name}");
        assert!(out.stdout.is_empty());
    }
}
