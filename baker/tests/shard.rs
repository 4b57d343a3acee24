//! Sharded bakes end to end, as a job array runs them: `fiberlut bake
//! --shard I/N` in separate processes, `fiberlut merge`, outputs byte for byte those of one
//! `fiberlut bake`; a rerun shard is identical; every merge error names the problem.
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use fiberlut_bake::bake::compute::parts::Part;
use fiberlut_bake::bake::output::shard_file::{decode, encode};
use fiberlut_bake::bake::types::NodeValues;

fn fiberlut(args: &[&str]) -> Output {
    fiberlut_env(args, None)
}

fn fiberlut_env(args: &[&str], threads: Option<usize>) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_fiberlut"));
    c.args(args);
    if let Some(t) = threads {
        c.env("RAYON_NUM_THREADS", t.to_string());
    }
    c.output().expect("run fiberlut")
}

fn ok(out: Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "fiberlut failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON summary")
}

/// Run a command that must fail; returns its stderr.
fn fails(args: &[&str]) -> String {
    let out = fiberlut(args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(
        !out.status.success(),
        "{args:?} should fail; stdout {}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert!(!err.contains("panicked"), "{err}");
    err
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("fiberlut-shard-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Every file of a folder, hidden ones (the cache) included, sorted by name.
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
        .collect();
    v.sort();
    v
}

fn assert_same_files(a: &Path, b: &Path) {
    let (fa, fb) = (files(a), files(b));
    let names = |f: &[(String, Vec<u8>)]| f.iter().map(|x| x.0.clone()).collect::<Vec<_>>();
    assert_eq!(names(&fa), names(&fb), "{} vs {}", a.display(), b.display());
    for ((n, x), (_, y)) in fa.iter().zip(&fb) {
        assert!(
            x == y,
            "{n} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
}

/// Monte Carlo (lobe form with a β axis, dense form), analytic (lobe, dense) and a duplicate:
/// every kind of row unit. The first shard boundary falls inside the Monte Carlo's rows.
/// (marschner03: its `eval` is cheap, so the held-out error of each bake takes milliseconds.)
const SCENE: &str = r#"
[output]
dir = "out"
formats = ["flut", "exr"]

[[material]]
name = "mc_lobe"
model = "mc"
beta = { range = [0.15, 0.3], nodes = 2 }
eumelanin = 0.5
alpha = 2.0
paths = 20000
resolution = { theta_i = 6, phi = 9 }

[[material]]
name = "brown"
model = "marschner03"
beta_m = 0.3
eumelanin = 1.0
resolution = { theta_i = 6, phi = 5 }

[[material]]
name = "mc_dense"
model = "mc"
representation = "dense"
beta = 0.2
eumelanin = 0.2
paths = 2000
seed = 7
resolution = { theta_i = 4, theta_o = 6, phi = 5 }

[[material]]
name = "dense"
model = "marschner03"
representation = "dense"
beta_m = 0.4
resolution = { theta_i = 6, theta_o = 8, phi = 9 }

[[material]]
name = "mc_lobe_copy"
model = "mc"
beta = { range = [0.15, 0.3], nodes = 2 }
eumelanin = 0.5
alpha = 2.0
paths = 20000
resolution = { theta_i = 6, phi = 9 }
"#;

/// Bake shards `0..n` of `manifest` into `dir` as `n` concurrent processes; their summaries.
fn bake_shards(manifest: &Path, dir: &Path, n: usize) -> Vec<serde_json::Value> {
    let children: Vec<_> = (0..n)
        .map(|i| {
            Command::new(env!("CARGO_BIN_EXE_fiberlut"))
                .args([
                    "bake",
                    s(manifest),
                    "--shard",
                    &format!("{i}/{n}"),
                    "--out",
                    s(dir),
                    "--json",
                ])
                .stdout(std::process::Stdio::piped())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .expect("spawn fiberlut")
        })
        .collect();
    children
        .into_iter()
        .map(|c| ok(c.wait_with_output().unwrap()))
        .collect()
}

fn shard_paths(dir: &Path, n: usize) -> Vec<String> {
    (0..n)
        .map(|i| {
            dir.join(format!("shard-{i}-of-{n}.fls"))
                .display()
                .to_string()
        })
        .collect()
}

fn merge(shards: &[String], out: &Path) -> serde_json::Value {
    let mut args = vec!["merge"];
    args.extend(shards.iter().map(|s| s.as_str()));
    args.extend(["--out", s(out), "--json"]);
    ok(fiberlut(&args))
}

#[test]
fn one_and_three_shards_merge_to_the_whole_bake() {
    let d = scratch("accept");
    let m = d.join("scene.toml");
    std::fs::write(&m, SCENE).unwrap();
    let whole = d.join("whole");
    ok(fiberlut(&["bake", s(&m), "--out", s(&whole), "--json"]));
    assert_eq!(
        files(&whole).len(),
        11,
        "5 materials × 2 formats + the cache"
    );

    // One shard.
    let s1 = d.join("s1");
    let r = bake_shards(&m, &s1, 1);
    assert_eq!(r[0]["units"][0], 0);
    assert_eq!(r[0]["units"][1], r[0]["units_total"]);
    let m1 = d.join("m1");
    merge(&shard_paths(&s1, 1), &m1);
    assert_same_files(&whole, &m1);

    // Three shards, three processes.
    let s3 = d.join("s3");
    let r = bake_shards(&m, &s3, 3);
    // Contiguous, covering, non-empty unit ranges.
    let total = r[0]["units_total"].as_u64().unwrap();
    let mut next = 0;
    for x in &r {
        let (a, b) = (
            x["units"][0].as_u64().unwrap(),
            x["units"][1].as_u64().unwrap(),
        );
        assert_eq!(a, next);
        assert!(b > a, "an empty shard: {x}");
        next = b;
    }
    assert_eq!(next, total);
    // Some Monte Carlo row is split between shards at a path batch (its units in one shard are
    // not whole rows of 64 batches), so the batch-wise reduction is exercised.
    let split = r.iter().any(|x| {
        x["materials"].as_array().unwrap().iter().any(|mm| {
            mm["name"].as_str().unwrap().starts_with("mc")
                && mm["units"].as_u64().unwrap() % 64 != 0
        })
    });
    assert!(split, "no Monte Carlo row is split: {r:?}");
    let m3 = d.join("m3");
    // Any order of the shard files.
    let mut shards = shard_paths(&s3, 3);
    shards.reverse();
    let summary = merge(&shards, &m3);
    assert_eq!(summary["materials"].as_array().unwrap().len(), 5);
    assert_eq!(
        summary["materials"][4]["status"]["duplicate"]["of"],
        "mc_lobe"
    );
    assert_same_files(&whole, &m3);

    // A rerun of one shard (here with one thread) reproduces its file byte for byte.
    let again = d.join("again.fls");
    ok(fiberlut_env(
        &[
            "bake",
            s(&m),
            "--shard",
            "1/3",
            "--shard-out",
            s(&again),
            "--json",
        ],
        Some(1),
    ));
    assert!(std::fs::read(&again).unwrap() == std::fs::read(&shards[1]).unwrap());
    // And a later whole bake into the merged folder finds everything up to date.
    let r = ok(fiberlut(&["bake", s(&m), "--out", s(&m3), "--json"]));
    assert!(r["materials"]
        .as_array()
        .unwrap()
        .iter()
        .all(|x| x["status"] == "cached"));
    std::fs::remove_dir_all(&d).unwrap();
}

/// A tolerance material is one unit (its ladder is sequential); its shard's part merges to the
/// whole bake's table too.
#[test]
fn a_tolerance_ladder_is_one_unit() {
    let d = scratch("ladder");
    let m = d.join("scene.toml");
    std::fs::write(
        &m,
        r#"
[output]
dir = "out"
formats = ["flut"]

[[material]]
name = "tol"
model = "marschner03"
beta_m = 0.3
tolerance = 0.3

[[material]]
name = "mc"
model = "mc"
beta = 0.2
paths = 1000
resolution = { theta_i = 4, phi = 5 }
"#,
    )
    .unwrap();
    let whole = d.join("whole");
    ok(fiberlut(&["bake", s(&m), "--out", s(&whole), "--json"]));
    let sd = d.join("s");
    let r = bake_shards(&m, &sd, 2);
    let tol: Vec<&serde_json::Value> = r
        .iter()
        .flat_map(|x| x["materials"].as_array().unwrap())
        .filter(|mm| mm["name"] == "tol")
        .collect();
    assert_eq!(tol.len(), 1, "the ladder is in one shard: {r:?}");
    assert_eq!(tol[0]["units"], 1);
    let merged = d.join("merged");
    merge(&shard_paths(&sd, 2), &merged);
    assert_same_files(&whole, &merged);
    std::fs::remove_dir_all(&d).unwrap();
}

const SMALL: &str = r#"
[output]
dir = "out"
formats = ["flut"]

[[material]]
name = "brown"
model = "deon14"
beta = 0.15
resolution = { theta_i = 8, phi = 9 }

[[material]]
name = "mc"
model = "mc"
beta = 0.2
paths = 1000
resolution = { theta_i = 4, phi = 5 }
"#;

/// Rewrite a shard file through `f` (re-encoded, so its checksum is valid).
fn rewrite(
    from: &str,
    to: &Path,
    f: impl FnOnce(&mut fiberlut_bake::bake::output::shard_file::ShardFile),
) {
    let mut sh = decode(&std::fs::read(from).unwrap()).unwrap();
    f(&mut sh);
    std::fs::write(to, encode(&sh)).unwrap();
}

#[test]
fn merge_errors_name_the_problem() {
    let d = scratch("errors");
    let m = d.join("scene.toml");
    std::fs::write(&m, SMALL).unwrap();
    let sd = d.join("s");
    bake_shards(&m, &sd, 3);
    let sh = shard_paths(&sd, 3);
    let out = d.join("out");
    let merge_err = |shards: &[&str]| {
        let mut args = vec!["merge"];
        args.extend_from_slice(shards);
        args.extend(["--out", s(&out)]);
        let e = fails(&args);
        assert!(!out.exists(), "a failed merge wrote {}", out.display());
        e
    };

    // A missing shard, named.
    let e = merge_err(&[&sh[0], &sh[2]]);
    assert!(e.contains("missing shard 1 of 3"), "{e}");
    let e = merge_err(&[&sh[1]]);
    assert!(e.contains("missing shards 0, 2 of 3"), "{e}");
    // A duplicate shard: the same file twice, or a copy.
    let e = merge_err(&[&sh[0], &sh[1], &sh[1], &sh[2]]);
    assert!(e.contains("shard index 1 of 3 is given twice"), "{e}");
    let copy = d.join("copy.fls");
    std::fs::copy(&sh[2], &copy).unwrap();
    let e = merge_err(&[&sh[0], &sh[1], &sh[2], s(&copy)]);
    assert!(e.contains("given twice") && e.contains("copy.fls"), "{e}");
    // A shard of another N.
    let other_n = d.join("n2");
    bake_shards(&m, &other_n, 2);
    let two = shard_paths(&other_n, 2);
    let e = merge_err(&[&sh[0], &two[1], &sh[1], &sh[2]]);
    assert!(
        e.contains("is one of 2 shards") && e.contains("shard-1-of-2.fls"),
        "{e}"
    );
    // A shard of another manifest (one more path: a different bake).
    let m2 = d.join("other.toml");
    std::fs::write(&m2, SMALL.replace("paths = 1000", "paths = 1001")).unwrap();
    let other = d.join("other");
    bake_shards(&m2, &other, 3);
    let e = merge_err(&[&sh[0], &shard_paths(&other, 3)[1], &sh[2]]);
    assert!(
        e.contains("belongs to another bake") && e.contains("manifest hash"),
        "{e}"
    );
    // A shard of another baker version.
    let old = d.join("old.fls");
    rewrite(&sh[1], &old, |f| {
        f.header.baker = "fiberlut-bake 0.0.9".into()
    });
    let e = merge_err(&[&sh[0], s(&old), &sh[2]]);
    assert!(
        e.contains("old.fls") && e.contains("was baked by fiberlut-bake 0.0.9"),
        "{e}"
    );
    // Corrupt, truncated or foreign files.
    let bytes = std::fs::read(&sh[1]).unwrap();
    let flipped = d.join("flipped.fls");
    let mut v = bytes.clone();
    let k = v.len() / 2;
    v[k] ^= 0x10;
    std::fs::write(&flipped, &v).unwrap();
    let e = merge_err(&[&sh[0], s(&flipped), &sh[2]]);
    assert!(e.contains("flipped.fls") && e.contains("checksum"), "{e}");
    let cut = d.join("cut.fls");
    std::fs::write(&cut, &bytes[..bytes.len() / 3]).unwrap();
    let e = merge_err(&[&sh[0], s(&cut), &sh[2]]);
    assert!(e.contains("cut.fls") && e.contains("truncated"), "{e}");
    let e = merge_err(&[&sh[0], s(&m), &sh[2]]);
    assert!(e.contains("not a fiberlut shard file"), "{e}");
    let e = merge_err(&[&sh[0], s(&d.join("nowhere.fls")), &sh[2]]);
    assert!(
        e.contains("cannot read shard") && e.contains("nowhere.fls"),
        "{e}"
    );
    // Valid files whose contents do not match their header.
    let short = d.join("short.fls");
    rewrite(&sh[1], &short, |f| {
        f.records.pop();
    });
    let e = merge_err(&[&sh[0], s(&short), &sh[2]]);
    assert!(e.contains("short.fls") && e.contains("do not match"), "{e}");
    let edited = d.join("edited.fls");
    rewrite(&sh[0], &edited, |f| {
        f.header.manifest_text = f.header.manifest_text.replace("0.15", "0.16")
    });
    let e = merge_err(&[s(&edited), &sh[1], &sh[2]]);
    assert!(
        e.contains("edited.fls") && e.contains("does not match the manifest it carries"),
        "{e}"
    );
    let bad_values = d.join("values.fls");
    rewrite(&sh[0], &bad_values, |f| {
        if let Some((
            _,
            Part::Row {
                values: NodeValues::Lobe(v),
                ..
            },
        )) = f.records.first_mut()
        {
            v.pop();
        }
    });
    let e = merge_err(&[s(&bad_values), &sh[1], &sh[2]]);
    assert!(e.contains("expected 9 lobe node values, got 8"), "{e}");

    // Bad --shard values.
    for (arg, want) in [
        ("3/3", "out of range for 3 shards"),
        ("0/0", "at least 1"),
        ("1", "is not I/N"),
        ("-1/2", "not a non-negative integer"),
    ] {
        let e = fails(&["bake", s(&m), "--shard", arg, "--out", s(&sd)]);
        assert!(e.contains(want), "{arg}: {e}");
    }
    // And the untouched shards still merge.
    let good = d.join("good");
    merge(&sh, &good);
    std::fs::remove_dir_all(&d).unwrap();
}
