//! `fiberlut bake` end to end, as a user runs it (determinism, cache,
//! skipping, bad manifests, accuracy, EXR round trip), and the texture files it exports.
use std::path::{Path, PathBuf};
use std::process::Command;

#[path = "io/texture.rs"]
mod texture;

fn fiberlut(args: &[&str], threads: Option<usize>) -> std::process::Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_fiberlut"));
    c.args(args);
    if let Some(t) = threads {
        c.env("RAYON_NUM_THREADS", t.to_string());
    }
    c.output().expect("run fiberlut")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("fiberlut-bake-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A small manifest: two analytic materials (one with a β axis), one duplicate, coarse.
const SMALL: &str = r#"
[output]
dir = "out"
formats = ["flut", "exr"]

[[material]]
name = "brown"
model = "deon14"
beta = 0.15
eumelanin = 1.0
resolution = { theta_i = 12, phi = 17 }

[[material]]
name = "textured"
model = "deon14"
beta = { range = [0.1, 0.3], nodes = 3 }
eumelanin = 0.4
resolution = { theta_i = 8, phi = 9 }

[[material]]
name = "brown_copy"
model = "deon14"
beta = 0.15
eumelanin = 1.0
resolution = { theta_i = 12, phi = 17 }
"#;

fn bake_json(manifest: &Path, threads: Option<usize>) -> serde_json::Value {
    let out = fiberlut(&["bake", manifest.to_str().unwrap(), "--json"], threads);
    assert!(
        out.status.success(),
        "bake failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .filter(|e| e.file_type().unwrap().is_file())
        .map(|e| {
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .filter(|(n, _)| !n.starts_with('.'))
        .collect();
    v.sort();
    v
}

#[test]
fn deterministic_cached_and_incremental() {
    let d1 = scratch("det1");
    let d2 = scratch("det2");
    for d in [&d1, &d2] {
        std::fs::write(d.join("scene.toml"), SMALL).unwrap();
    }
    let r1 = bake_json(&d1.join("scene.toml"), Some(1));
    bake_json(&d2.join("scene.toml"), Some(2));
    let (f1, f2) = (files(&d1.join("out")), files(&d2.join("out")));
    assert_eq!(
        f1.len(),
        6,
        "{:?}",
        f1.iter().map(|f| &f.0).collect::<Vec<_>>()
    );
    assert_eq!(f1, f2, "outputs differ between 1 and 2 threads");

    // The duplicate was baked once.
    let mats = r1["materials"].as_array().unwrap();
    assert_eq!(mats[2]["status"]["duplicate"]["of"], "brown");
    // Only the ranged material has a parameter axis.
    assert!(mats[0]["resolution"].as_str().unwrap() == "12x17");
    assert!(mats[1]["resolution"].as_str().unwrap().contains("3beta"));

    // A second bake does no work.
    let r = bake_json(&d1.join("scene.toml"), None);
    assert!(
        r["materials"]
            .as_array()
            .unwrap()
            .iter()
            .all(|m| m["status"] == "cached"),
        "{r}"
    );
    assert_eq!(files(&d1.join("out")), f1);

    // Touching one material rebakes only it.
    std::fs::write(
        d1.join("scene.toml"),
        SMALL.replacen("eumelanin = 0.4", "eumelanin = 0.5", 1),
    )
    .unwrap();
    let r = bake_json(&d1.join("scene.toml"), None);
    let st: Vec<&serde_json::Value> = r["materials"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| &m["status"])
        .collect();
    assert_eq!(st[0], "cached");
    assert_eq!(st[1], "baked");
    assert_eq!(st[2], "cached");
    std::fs::remove_dir_all(&d1).ok();
    std::fs::remove_dir_all(&d2).ok();
}

#[test]
fn fixed_material_keeps_albedo_and_has_no_axes() {
    let d = scratch("skip");
    std::fs::write(
        d.join("s.toml"),
        "[output]\ndir = \"o\"\nformats = [\"flut\"]\n[[material]]\nname = \"m\"\nmodel = \"deon14\"\nbeta = 0.2\nalpha = 2.0\n",
    )
    .unwrap();
    bake_json(&d.join("s.toml"), None);
    let lut = d.join("o/m.flut");
    let out = fiberlut(&["inspect", lut.to_str().unwrap(), "--json"], None);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let axes: Vec<&str> = v["materials"][0]["axes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a["name"].as_str().unwrap())
        .collect();
    assert_eq!(axes, ["theta_i", "phi"]);
    // σa = 0 is grey: one colour channel per record (N, cone offset, σ), 4 lobes × 64 × 65.
    assert_eq!(v["materials"][0]["bytes"], 4 * 64 * 65 * 3 * 2);
    for theta in ["0", "30", "60", "85"] {
        let t: serde_json::Value = serde_json::from_slice(
            &fiberlut(
                &[
                    "albedo",
                    "--lut",
                    lut.to_str().unwrap(),
                    "--theta-i",
                    theta,
                    "--json",
                ],
                None,
            )
            .stdout,
        )
        .unwrap();
        let m: serde_json::Value = serde_json::from_slice(
            &fiberlut(
                &[
                    "albedo",
                    "--model",
                    "deon14",
                    "--beta",
                    "0.2",
                    "--alpha",
                    "2",
                    "--theta-i",
                    theta,
                    "--json",
                ],
                None,
            )
            .stdout,
        )
        .unwrap();
        for c in 0..3 {
            let (a, b) = (
                t["total"][c].as_f64().unwrap(),
                m["total"][c].as_f64().unwrap(),
            );
            assert!(
                (a - b).abs() < 1e-3,
                "θi={theta}: table albedo {a} vs model {b}"
            );
        }
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn bad_manifests_fail_cleanly() {
    let d = scratch("bad");
    let cases: &[(&str, &str)] = &[
        (
            "[[material]]\nname = \"a\"\nmodel = \"deon14\"\nbetta = 0.1\n",
            "unknown field `betta`",
        ),
        (
            "[[material]]\nname = \"a\"\nmodel = \"deon14\"\nbeta = \"x\"\n",
            "line 6",
        ),
        (
            "[[material]]\nname = \"a\"\nmodel = \"deon14\"\neta = 0.9\n",
            "invalid eta",
        ),
        ("[output]\ndir = \"o\"\n", "no [[material]]"),
    ];
    for (i, (text, needle)) in cases.iter().enumerate() {
        let p = d.join(format!("m{i}.toml"));
        std::fs::write(
            &p,
            format!("[output]\ndir = \"o{i}\"\n{text}").replace("[output]\ndir = \"o\"\n", ""),
        )
        .unwrap();
        let out = fiberlut(&["bake", p.to_str().unwrap()], None);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "case {i} succeeded");
        assert_ne!(out.status.code(), Some(101), "case {i} panicked: {err}");
        assert!(err.contains(needle), "case {i}: '{err}' lacks '{needle}'");
        assert_eq!(err.trim_end().lines().count(), 1, "case {i}: {err}");
        assert!(
            !d.join(format!("o{i}")).exists()
                || std::fs::read_dir(d.join(format!("o{i}")))
                    .unwrap()
                    .next()
                    .is_none(),
            "case {i} left files"
        );
    }
    // An output folder that cannot be created (a file is in the way).
    std::fs::write(d.join("blocker"), b"x").unwrap();
    let p = d.join("ok.toml");
    std::fs::write(&p, "[output]\ndir = \"blocker/out\"\n[[material]]\nname = \"a\"\nmodel = \"deon14\"\nresolution = { theta_i = 4, phi = 5 }\n").unwrap();
    let out = fiberlut(&["bake", p.to_str().unwrap()], None);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("output folder") && err.contains("blocker"),
        "{err}"
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn every_source_and_representation_bakes_and_loads() {
    let d = scratch("sources");
    std::fs::write(
        d.join("s.toml"),
        r#"
[output]
dir = "o"
formats = ["flut", "exr"]

[[material]]
name = "tol"
model = "deon14"
beta = 0.3
tolerance = 0.02

[[material]]
name = "dense"
model = "deon14"
representation = "dense"
beta = 0.4
resolution = { theta_i = 16, theta_o = 48, phi = 25 }

[[material]]
name = "mc_lobe"
model = "mc"
beta = 0.2
paths = 20000
resolution = { theta_i = 6, phi = 9 }

[[material]]
name = "mc_dense"
model = "mc"
representation = "dense"
beta = 0.2
paths = 20000
resolution = { theta_i = 4, theta_o = 9, phi = 9 }

[[material]]
name = "auto"
model = "chiang16"
beta_m = 0.3
beta_n = 0.3
sigma_a = [3.0, 3.0, 3.0]
lobes = "auto"
resolution = { theta_i = 8, phi = 9 }
"#,
    )
    .unwrap();
    let r = bake_json(&d.join("s.toml"), None);
    let mats = r["materials"].as_array().unwrap();
    // The tolerance picked a resolution whose measured error meets it.
    assert!(
        mats[0]["max_error"].as_f64().unwrap() <= 0.02,
        "{}",
        mats[0]
    );
    assert_ne!(mats[0]["resolution"], "48x65");
    // Dense tables report θi × θo × φ.
    assert_eq!(mats[1]["resolution"], "16x48x25");
    assert_eq!(mats[3]["resolution"], "4x9x9");
    // With strong absorption chiang16's TRT stays below 0.1% of the albedo at every θi:
    // `auto` drops it and folds its energy into res.
    let skipped = mats[4]["skipped"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap().to_string())
        .collect::<Vec<_>>()
        .join("; ");
    assert!(
        skipped.contains("dropped") && skipped.contains("folded into res"),
        "{skipped}"
    );
    for (name, theta) in [
        ("dense", "30"),
        ("mc_lobe", "30"),
        ("mc_dense", "30"),
        ("auto", "40"),
    ] {
        let p = d.join(format!("o/{name}.flut"));
        let out = fiberlut(
            &[
                "sample",
                "--lut",
                p.to_str().unwrap(),
                "--theta-i",
                theta,
                "--count",
                "2000",
                "--csv",
            ],
            None,
        );
        assert!(
            out.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let a: serde_json::Value = serde_json::from_slice(
            &fiberlut(
                &[
                    "albedo",
                    "--lut",
                    p.to_str().unwrap(),
                    "--theta-i",
                    theta,
                    "--json",
                ],
                None,
            )
            .stdout,
        )
        .unwrap();
        let albedo_mean = (0..3).map(|c| a["total"][c].as_f64().unwrap()).sum::<f64>() / 3.0;
        // Exact sampling: every sample's mean weight equals the table's albedo.
        let text = String::from_utf8(out.stdout).unwrap();
        for line in text.lines().skip(1) {
            let f: Vec<f64> = line
                .split(',')
                .enumerate()
                .filter(|(i, _)| *i != 2)
                .map(|(_, x)| x.parse().unwrap())
                .collect();
            let w = (f[6] + f[7] + f[8]) / 3.0;
            assert!(
                (w / albedo_mean - 1.0).abs() < 1e-3,
                "{name}: weight {w} vs albedo {albedo_mean}"
            );
        }
    }
    // The dense deon14 table keeps the model's albedo to within its bilinear patches' error.
    let t: serde_json::Value = serde_json::from_slice(
        &fiberlut(
            &[
                "albedo",
                "--lut",
                d.join("o/dense.flut").to_str().unwrap(),
                "--theta-i",
                "30",
                "--json",
            ],
            None,
        )
        .stdout,
    )
    .unwrap();
    let m: serde_json::Value = serde_json::from_slice(
        &fiberlut(
            &[
                "albedo",
                "--model",
                "deon14",
                "--beta",
                "0.4",
                "--theta-i",
                "30",
                "--json",
            ],
            None,
        )
        .stdout,
    )
    .unwrap();
    let (a, b) = (
        t["total"][0].as_f64().unwrap(),
        m["total"][0].as_f64().unwrap(),
    );
    assert!((a - b).abs() < 0.02 * b, "dense albedo {a} vs model {b}");
    std::fs::remove_dir_all(&d).ok();
}
