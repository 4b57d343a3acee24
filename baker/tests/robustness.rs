//! Command-line robustness: every bad argument gives a one-line error on
//! stderr and exit status 1 or 2 (never 101, a Rust panic); a bake killed mid-run (SIGKILL or
//! SIGINT) leaves no partial file at any output path and a rerun completes with the same
//! bytes as a clean bake; an unwritable output (a file where a folder is expected, /proc,
//! a write that fails for size) is reported with its path.
//!
//! stderr policy: exactly one non-empty line. clap's own errors are cut to their first line
//! by main.rs (plus "(see --help)"), so the usage block is not printed.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_fiberlut"))
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("run fiberlut")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("fiberlut-rob-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Assert a clean failure: exit 1 or 2, one stderr line containing `expect`, no panic.
fn assert_clean_error(args: &[&str], expect: &str) {
    let out = run(args);
    let err = String::from_utf8_lossy(&out.stderr);
    let code = out.status.code();
    assert!(
        matches!(code, Some(1) | Some(2)),
        "{args:?}: exit {code:?}, stderr {err}"
    );
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{args:?}: stderr is not one line:\n{err}");
    assert!(
        lines[0].contains(expect),
        "{args:?}: '{}' does not mention '{expect}'",
        lines[0]
    );
}

const EVAL: [&str; 6] = ["--theta-i", "10", "--theta-o", "0", "--phi", "0"];

#[test]
fn every_bad_argument_is_a_one_line_error() {
    let dir = scratch("args");
    let p = |n: &str| dir.join(n).to_str().unwrap().to_string();
    let garbage = p("garbage.flut");
    std::fs::write(&garbage, b"FIBERLUT but not really a table").unwrap();
    let empty = p("empty.flut");
    std::fs::write(&empty, b"").unwrap();
    let missing = p("missing.flut");
    let csv = |name: &str, text: &str| {
        let f = p(name);
        std::fs::write(&f, text).unwrap();
        f
    };
    let bad_rows = [
        (csv("short.csv", "theta_i,theta_o,phi\n10,20\n"), "line 2"),
        (csv("words.csv", "theta_i,theta_o,phi\na,b,c\n"), "line 2"),
        (csv("long.csv", "theta_i,theta_o,phi\n1,2,3,4\n"), "line 2"),
        (
            csv("range.csv", "theta_i,theta_o,phi\n0,0,0\n95,0,0\n"),
            "line 3",
        ),
        (csv("nan.csv", "theta_i,theta_o,phi\nnan,0,0\n"), "line 2"),
        (csv("header.csv", "a,b,c\n1,2,3\n"), "theta_i"),
        (csv("empty.csv", ""), "empty"),
        (csv("binary.csv", "\u{0}\u{1}\u{2}\n\u{ff}"), "points file"),
    ];
    let e = |extra: &[&str]| {
        let mut v = vec!["eval", "--model", "deon14"];
        v.extend_from_slice(extra);
        v.iter().map(|s| s.to_string()).collect::<Vec<_>>()
    };
    let mut cases: Vec<(Vec<String>, &str)> = vec![
        // Missing or unreadable files.
        (vec!["inspect".into(), missing.clone()], "missing.flut"),
        (
            vec!["inspect".into(), dir.to_str().unwrap().into()],
            "fiberlut-rob-args",
        ),
        (vec!["inspect".into(), garbage.clone()], "garbage.flut"),
        (vec!["inspect".into(), empty.clone()], "empty.flut"),
        (vec!["bake".into(), p("missing.toml")], "missing.toml"),
        (
            vec!["stress".into(), "--lut".into(), missing.clone()],
            "missing.flut",
        ),
        (
            vec![
                "eval".into(),
                "--lut".into(),
                garbage.clone(),
                "--theta-i".into(),
                "0".into(),
                "--theta-o".into(),
                "0".into(),
                "--phi".into(),
                "0".into(),
            ],
            "garbage.flut",
        ),
        (e(&["--points", &p("missing.csv")]), "missing.csv"),
        // Unknown model or subcommand.
        (
            vec!["stress".into(), "--model".into(), "nope".into()],
            "unknown model",
        ),
        (
            vec![
                "albedo".into(),
                "--model".into(),
                "nope".into(),
                "--theta-i".into(),
                "0".into(),
            ],
            "unknown model",
        ),
        (vec!["frobnicate".into()], "frobnicate"),
        // Out-of-range or malformed numbers.
        (
            e(&["--theta-i", "91", "--theta-o", "0", "--phi", "0"]),
            "theta_i",
        ),
        (
            e(&["--theta-i", "0", "--theta-o", "-90.001", "--phi", "0"]),
            "theta_o",
        ),
        (
            e(&["--theta-i", "nan", "--theta-o", "0", "--phi", "0"]),
            "theta_i",
        ),
        (
            e(&["--theta-i", "0", "--theta-o", "0", "--phi", "inf"]),
            "phi",
        ),
        (
            e(&["--theta-i", "abc", "--theta-o", "0", "--phi", "0"]),
            "abc",
        ),
        (
            e(&[
                "--eta",
                "0.5",
                "--theta-i",
                "0",
                "--theta-o",
                "0",
                "--phi",
                "0",
            ]),
            "eta",
        ),
        (
            e(&[
                "--alpha",
                "45",
                "--theta-i",
                "0",
                "--theta-o",
                "0",
                "--phi",
                "0",
            ]),
            "alpha",
        ),
        (
            e(&[
                "--sigma-a",
                "1,2",
                "--theta-i",
                "0",
                "--theta-o",
                "0",
                "--phi",
                "0",
            ]),
            "r,g,b",
        ),
        (
            e(&[
                "--sigma-a",
                "1,-2,3",
                "--theta-i",
                "0",
                "--theta-o",
                "0",
                "--phi",
                "0",
            ]),
            "sigma_a",
        ),
        (
            vec!["albedo".into(), "--theta-i".into(), "-95".into()],
            "theta_i",
        ),
        (
            vec![
                "stress".into(),
                "--model".into(),
                "deon14".into(),
                "--beta".into(),
                "-1".into(),
            ],
            "beta",
        ),
        (
            vec![
                "stress".into(),
                "--model".into(),
                "deon14".into(),
                "--count".into(),
                "-5".into(),
            ],
            "-5",
        ),
        (
            vec![
                "stress".into(),
                "--model".into(),
                "deon14".into(),
                "--count".into(),
                "99999999999".into(),
            ],
            "count",
        ),
        (
            vec![
                "mc".into(),
                "--theta-i".into(),
                "100".into(),
                "--paths".into(),
                "10".into(),
            ],
            "theta_i",
        ),
        (
            vec!["eval".into(), "--model".into(), "deon14".into()],
            "required",
        ),
    ];
    for (f, what) in &bad_rows {
        cases.push((e(&["--points", f]), what));
    }
    let _ = EVAL;
    for (args, expect) in &cases {
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        assert_clean_error(&a, expect);
    }
    eprintln!(
        "{} bad command lines: all one-line errors, none panicked",
        cases.len()
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn stress_passes_and_fails_with_the_right_status() {
    let out = run(&["stress", "--model", "deon14", "--count", "300", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["passed"], true);
    assert_eq!(j["failures"], 0);
    assert_eq!(j["nan"], 0);
    assert!(j["evaluations"].as_u64().unwrap() > 300);
    // Deterministic for a seed, whatever the thread count.
    let again = bin()
        .args(["stress", "--model", "deon14", "--count", "300", "--json"])
        .env("RAYON_NUM_THREADS", "1")
        .output()
        .unwrap();
    assert_eq!(out.stdout, again.stdout);
    // deon11 is not energy conserving (docs/models.md): stress must say so and exit 1.
    let out = run(&["stress", "--model", "deon11", "--count", "0", "--json"]);
    assert_eq!(out.status.code(), Some(1));
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["passed"], false);
    assert!(j["albedo"].as_u64().unwrap() >= 1, "{j}");
    assert!(j["worst"][0]["detail"]
        .as_str()
        .unwrap()
        .contains("exceeds 1"));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("stress found") && err.lines().count() == 1,
        "{err}"
    );
}

/// A manifest that takes a few seconds to bake (each material's held-out error check
/// evaluates its model at 16,384 random points), killed at several points.
const SLOW: &str = r#"
[output]
dir = "out"
formats = ["flut", "exr"]

[[material]]
name = "first"
model = "deon14"
resolution = { theta_i = 4, phi = 5 }

[[material]]
name = "second"
model = "deon14"
beta = 0.3
resolution = { theta_i = 4, phi = 5 }

[[material]]
name = "third"
model = "deon14"
beta = 0.5
representation = "dense"
resolution = { theta_i = 3, phi = 5, theta_o = 4 }
"#;

/// Output-named files (no leading dot) and their bytes.
fn outputs(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .map(|r| {
            r.flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| !n.starts_with('.'))
                .map(|n| (n.clone(), std::fs::read(dir.join(&n)).unwrap()))
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

fn temps(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .map(|r| {
            r.flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.contains(".tmp-"))
                .collect()
        })
        .unwrap_or_default()
}

#[test]
fn killed_bakes_leave_no_partial_file_and_rerun_cleanly() {
    let clean = scratch("clean");
    std::fs::write(clean.join("m.toml"), SLOW).unwrap();
    let t0 = Instant::now();
    let ok = run(&["bake", clean.join("m.toml").to_str().unwrap()]);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let full = t0.elapsed();
    let want = outputs(&clean.join("out"));
    assert_eq!(
        want.len(),
        6,
        "{:?}",
        want.iter().map(|w| &w.0).collect::<Vec<_>>()
    );
    eprintln!("clean bake: {:.2} s", full.as_secs_f64());

    let mut kills = 0;
    for (signal, frac) in [("KILL", 0.3), ("INT", 0.5), ("KILL", 0.8)] {
        // A bake that finishes before the signal (the machine's load changes between runs)
        // is checked like the others and tried again with half the delay, up to four times.
        let mut delay = full.mul_f64(frac);
        for _ in 0..4 {
            if kill_once(signal, frac, delay, &want) {
                kills += 1;
                break;
            }
            delay /= 2;
        }
    }
    assert!(kills >= 2, "only {kills} of 3 bakes were interrupted");
    std::fs::remove_dir_all(&clean).ok();
}

/// Bake SLOW in a fresh folder, send `signal` after `delay`, and check that every output
/// present is complete and that a rerun reproduces `want` without temporaries. Returns
/// whether the signal interrupted the bake.
fn kill_once(signal: &str, frac: f64, delay: Duration, want: &[(String, Vec<u8>)]) -> bool {
    let d = scratch(&format!("kill-{signal}-{}", (frac * 10.0) as u32));
    std::fs::write(d.join("m.toml"), SLOW).unwrap();
    let mut child = bin()
        .args(["bake", d.join("m.toml").to_str().unwrap()])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(delay.max(Duration::from_millis(50)));
    let status = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let interrupted = !child.wait().unwrap().success();
    // Every output-named file present is complete: byte-identical to the clean bake's.
    let out = d.join("out");
    for (name, bytes) in outputs(&out) {
        let w = want.iter().find(|w| w.0 == name);
        assert!(
            w.is_some_and(|w| w.1 == bytes),
            "{signal} at {frac}: partial or unexpected file {name}"
        );
    }
    // Left-over temporaries (possible after SIGKILL) never carry an output name, and
    // the rerun removes them.
    for t in temps(&out) {
        assert!(t.starts_with('.'), "{t}");
    }
    let re = run(&["bake", d.join("m.toml").to_str().unwrap()]);
    assert!(
        re.status.success(),
        "{}",
        String::from_utf8_lossy(&re.stderr)
    );
    assert_eq!(outputs(&out), want, "{signal} at {frac}: rerun differs");
    assert!(temps(&out).is_empty(), "{:?}", temps(&out));
    std::fs::remove_dir_all(&d).ok();
    interrupted
}

#[test]
fn unwritable_outputs_are_reported_with_their_path() {
    let d = scratch("unwritable");
    let m = d.join("m.toml");
    std::fs::write(
        &m,
        "[output]\nformats = [\"flut\"]\n[[material]]\nname = \"a\"\nmodel = \"deon14\"\nresolution = { theta_i = 4, phi = 5 }\n",
    )
    .unwrap();
    let m = m.to_str().unwrap();
    // A regular file where the output folder should be (fails for root too).
    let file = d.join("plain");
    std::fs::write(&file, b"x").unwrap();
    let sub = file.join("out");
    assert_clean_error(
        &["bake", m, "--out", sub.to_str().unwrap()],
        sub.to_str().unwrap(),
    );
    assert_clean_error(
        &["bake", m, "--out", file.to_str().unwrap()],
        file.to_str().unwrap(),
    );
    // /proc refuses new entries, also to root.
    assert_clean_error(
        &["bake", m, "--out", "/proc/fiberlut-out"],
        "/proc/fiberlut-out",
    );
    // A write that fails part-way (a full disk, emulated with a 1-block file size limit;
    // SIGXFSZ ignored so the write returns EFBIG): reported with the path, nothing left.
    let out = d.join("full");
    let o = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "trap '' XFSZ; ulimit -f 1; exec '{}' bake '{m}' --out '{}'",
            env!("CARGO_BIN_EXE_fiberlut"),
            out.display()
        ))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains(&out.display().to_string()) && !err.contains("panicked"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        outputs(&out).is_empty(),
        "{:?}",
        outputs(&out).iter().map(|o| &o.0).collect::<Vec<_>>()
    );
    assert!(temps(&out).is_empty(), "{:?}", temps(&out));
    eprintln!("size-limited bake: {}", err.trim());
    std::fs::remove_dir_all(&d).ok();
}
