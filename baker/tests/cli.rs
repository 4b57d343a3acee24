//! The command line's JSON shapes (docs/cli.md) and its handling of bad input.
use std::process::Command;

fn fiberlut(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_fiberlut"))
        .args(args)
        .output()
        .expect("run fiberlut")
}

fn json(args: &[&str]) -> serde_json::Value {
    let out = fiberlut(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is one JSON document")
}

fn rgb(v: &serde_json::Value) -> [f64; 3] {
    let a = v.as_array().expect("an RGB array");
    assert_eq!(a.len(), 3);
    [
        a[0].as_f64().unwrap(),
        a[1].as_f64().unwrap(),
        a[2].as_f64().unwrap(),
    ]
}

#[test]
fn eval_json_shape() {
    let v = json(&[
        "eval",
        "--model",
        "deon14",
        "--beta",
        "0.1",
        "--theta-i",
        "30",
        "--theta-o",
        "-25",
        "--phi",
        "40",
        "--json",
    ]);
    assert_eq!(v["model"], "deon14");
    assert_eq!(v["params"]["eta"], 1.55);
    assert_eq!(v["params"]["beta"], 0.1);
    assert_eq!(v["params"]["alpha"], 2.0);
    assert_eq!(rgb(&v["params"]["sigma_a"]), [0.0; 3]);
    assert_eq!(
        (
            v["theta_i"].as_f64(),
            v["theta_o"].as_f64(),
            v["phi"].as_f64()
        ),
        (Some(30.0), Some(-25.0), Some(40.0))
    );
    let mut total = [0.0; 3];
    for l in ["r", "tt", "trt", "res"] {
        let val = rgb(&v["lobes"][l]["value"]);
        for c in 0..3 {
            total[c] += val[c];
        }
    }
    let t = rgb(&v["total"]);
    for c in 0..3 {
        assert!((t[c] - total[c]).abs() <= 1e-12 * t[c].abs().max(1e-300));
    }
    // deon14's R lobe has a cone (degrees) and a variance: the seed's √v_R = √2 β cos(φ/2).
    let var = v["lobes"]["r"]["variance"].as_f64().expect("R variance");
    let want = 2.0 * 0.1f64.powi(2) * (20.0f64.to_radians().cos()).powi(2);
    assert!((var - want).abs() < 1e-12, "{var} vs {want}");
    assert!(v["lobes"]["r"]["cone"].as_f64().is_some());
}

#[test]
fn albedo_json_shape() {
    let v = json(&[
        "albedo",
        "--model",
        "chiang16",
        "--beta-m",
        "0.3",
        "--beta-n",
        "0.3",
        "--alpha",
        "0",
        "--theta-i",
        "30",
        "--json",
    ]);
    assert_eq!(v["model"], "chiang16");
    assert_eq!(v["theta_i"], 30.0);
    assert!(
        v["params"].get("beta").is_none(),
        "chiang16 does not read beta"
    );
    let t = rgb(&v["total"]);
    // σa = 0: the white furnace.
    for c in t {
        assert!((c - 1.0).abs() < 1e-3, "{c}");
    }
    for l in ["r", "tt", "trt", "res"] {
        rgb(&v["lobes"][l]);
    }
}

#[test]
fn batch_csv() {
    let dir = std::env::temp_dir().join(format!("fiberlut-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("pts.csv");
    std::fs::write(&p, "theta_i,theta_o,phi\n30,-25,40\n0,0,180\n").unwrap();
    let out = fiberlut(&["eval", "--model", "deon14", "--points", p.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "theta_i,theta_o,phi,r_r,r_g,r_b,tt_r,tt_g,tt_b,trt_r,trt_g,trt_b,res_r,res_g,res_b,total_r,total_g,total_b");
    assert_eq!(lines.len(), 3);
    assert_eq!(lines[1].split(',').count(), 18);
    // The batch value equals the single-point value.
    let single = json(&[
        "eval",
        "--model",
        "deon14",
        "--theta-i",
        "30",
        "--theta-o",
        "-25",
        "--phi",
        "40",
        "--json",
    ]);
    let total_r: f64 = lines[1].split(',').nth(15).unwrap().parse().unwrap();
    assert_eq!(total_r, rgb(&single["total"])[0]);

    std::fs::write(&p, "theta_i,theta_o,phi\n30,abc,40\n").unwrap();
    let out = fiberlut(&["eval", "--model", "deon14", "--points", p.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("line 2") && err.contains("theta_o"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_input_is_a_one_line_error() {
    let cases: &[(&[&str], &str)] = &[
        (
            &[
                "eval",
                "--model",
                "nope",
                "--theta-i",
                "0",
                "--theta-o",
                "0",
                "--phi",
                "0",
            ],
            "unknown model",
        ),
        (
            &[
                "eval",
                "--model",
                "deon14",
                "--theta-i",
                "95",
                "--theta-o",
                "0",
                "--phi",
                "0",
            ],
            "theta_i",
        ),
        (
            &[
                "eval",
                "--model",
                "deon14",
                "--eta",
                "1.0",
                "--theta-i",
                "0",
                "--theta-o",
                "0",
                "--phi",
                "0",
            ],
            "eta",
        ),
        (
            &[
                "eval",
                "--model",
                "deon14",
                "--beta",
                "-0.1",
                "--theta-i",
                "0",
                "--theta-o",
                "0",
                "--phi",
                "0",
            ],
            "beta",
        ),
        (
            &[
                "eval",
                "--model",
                "chiang16",
                "--beta-m",
                "2",
                "--theta-i",
                "0",
                "--theta-o",
                "0",
                "--phi",
                "0",
            ],
            "beta_m",
        ),
        (
            &[
                "eval",
                "--model",
                "deon14",
                "--h",
                "0.5",
                "--theta-i",
                "0",
                "--theta-o",
                "0",
                "--phi",
                "0",
            ],
            "near field",
        ),
        (
            &[
                "eval",
                "--model",
                "chiang16",
                "--h",
                "1.5",
                "--theta-i",
                "0",
                "--theta-o",
                "0",
                "--phi",
                "0",
            ],
            "h",
        ),
        (
            &[
                "eval",
                "--model",
                "deon14",
                "--sigma-a",
                "1,2",
                "--theta-i",
                "0",
                "--theta-o",
                "0",
                "--phi",
                "0",
            ],
            "r,g,b",
        ),
        (
            &[
                "eval",
                "--model",
                "deon14",
                "--points",
                "/nonexistent/pts.csv",
            ],
            "points file",
        ),
        (
            &["albedo", "--model", "deon14", "--theta-i", "nan"],
            "theta_i",
        ),
        (&["albedo", "--model", "deon14", "--alpha", "45"], "alpha"),
    ];
    for (args, needle) in cases {
        let out = fiberlut(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert_ne!(out.status.code(), Some(101), "{args:?} panicked: {err}");
        assert!(
            err.contains(needle),
            "{args:?}: error '{err}' does not mention '{needle}'"
        );
        assert_eq!(
            err.trim_end().lines().count(),
            1,
            "{args:?}: not one line: {err}"
        );
    }
}
