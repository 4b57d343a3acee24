//! The C test: compile `tests/c/test.c` with the system C compiler against the static and the
//! shared library cargo built for this test run, run both on every shipped default table, and
//! compare every number they print with the Rust runtime's at the same inputs, **bit for bit**
//! (the same runtime code runs on both sides, so no tolerance is needed). The C program itself
//! checks error strings, NULL and non-finite arguments, and sample → pdf consistency.
//!
//! Also: the header compiles as C99 and as C++ (a C++ program including it links and runs),
//! declares exactly the functions `src/lib.rs` exports, and the struct layouts agree.

use std::collections::{BTreeMap, BTreeSet};
use std::mem::{offset_of, size_of};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use fiberlut::format::AxisRole;
use fiberlut::{AlignedBytes, Eval, LobeMask, Lod, Lut, Material, Query, Rgb, Sample};
use fiberlut_capi::{FiberlutEval, FiberlutQuery, FiberlutRgb, FiberlutSample};

const C_FLAGS: &[&str] = &["-std=c99", "-pedantic", "-Wall", "-Wextra", "-Werror"];
/// What a Rust staticlib needs on Linux besides libc (docs/capi.md).
const STATIC_LINK_LIBS: &[&str] = &["-lpthread", "-ldl", "-lm"];

fn crate_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Where cargo put the library for this test run: the test runs as
/// target/<profile>/deps/c_program-<hash>, and cargo builds the crate's cdylib and staticlib
/// into that same deps directory, in the same rustc invocation as the rlib the test links.
fn deps_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("current_exe");
    exe.parent()
        .expect("test executable lies in target/<profile>/deps")
        .to_path_buf()
}

fn library(ext: &str) -> PathBuf {
    let p = deps_dir().join(format!("libfiberlut_capi.{ext}"));
    assert!(
        p.is_file(),
        "{} not found: cargo should build it",
        p.display()
    );
    // Built by the same rustc invocation as the rlib this test links (written seconds apart).
    let rlib = deps_dir().join("libfiberlut_capi.rlib");
    let age = |f: &Path| std::fs::metadata(f).and_then(|m| m.modified()).ok();
    if let (Some(a), Some(b)) = (age(&p), age(&rlib)) {
        let lag = b
            .duration_since(a)
            .or_else(|_| a.duration_since(b))
            .unwrap();
        assert!(
            lag.as_secs() < 120,
            "{} and {} come from different builds",
            p.display(),
            rlib.display()
        );
    }
    p
}

fn run(cmd: &mut Command) -> Output {
    let out = cmd
        .output()
        .unwrap_or_else(|e| panic!("cannot run {cmd:?}: {e}"));
    assert!(
        out.status.success(),
        "{cmd:?} failed ({}):\n{}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn tables() -> Vec<PathBuf> {
    let dir = crate_dir().join("../luts/default");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "flut"))
        .collect();
    v.sort();
    assert!(v.len() >= 6, "expected the shipped default tables");
    v
}

/// Build the C test program against the static library and against the shared library.
fn build_programs() -> (PathBuf, PathBuf) {
    let tmp = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let src = crate_dir().join("tests/c/test.c");
    let inc = crate_dir().join("include");
    let stat = tmp.join("fiberlut_c_test_static");
    run(Command::new("cc")
        .args(C_FLAGS)
        .arg("-I")
        .arg(&inc)
        .arg(&src)
        .arg(library("a"))
        .args(STATIC_LINK_LIBS)
        .arg("-o")
        .arg(&stat));
    let so = library("so");
    let so_dir = so.parent().unwrap();
    let shared = tmp.join("fiberlut_c_test_shared");
    run(Command::new("cc")
        .args(C_FLAGS)
        .arg("-I")
        .arg(&inc)
        .arg(&src)
        .arg("-L")
        .arg(so_dir)
        .arg(format!("-Wl,-rpath,{}", so_dir.display()))
        .arg("-lfiberlut_capi")
        .arg("-lm")
        .arg("-o")
        .arg(&shared));
    (stat, shared)
}

fn h(x: f32) -> String {
    format!("{:08x}", x.to_bits())
}

fn f(tok: &str) -> f32 {
    f32::from_bits(u32::from_str_radix(tok, 16).unwrap_or_else(|e| panic!("{tok}: {e}")))
}

fn rgb(c: Rgb, out: &mut Vec<String>) {
    out.extend(c.0.iter().map(|&x| h(x)));
}

fn eval_tokens(status: i32, e: &Eval, out: &mut Vec<String>) {
    out.push(status.to_string());
    for l in e.lobes {
        rgb(l, out);
    }
    rgb(e.isotropic, out);
    rgb(e.total, out);
}

fn sample_tokens(s: Option<&Sample>, out: &mut Vec<String>) {
    let zero = Sample {
        theta_o: 0.0,
        phi: 0.0,
        lobe: None,
        pdf: 0.0,
        value: Rgb::zero(),
        weight: Rgb::zero(),
    };
    let z = s.is_none();
    let s = s.unwrap_or(&zero);
    out.push(h(s.theta_o));
    out.push(h(s.phi));
    // A zeroed output has lobe 0; a real sample from the residual has -1.
    out.push(match (z, s.lobe) {
        (true, _) => "0".into(),
        (false, None) => "-1".into(),
        (false, Some(l)) => l.index().to_string(),
    });
    out.push(h(s.pdf));
    rgb(s.value, out);
    rgb(s.weight, out);
}

fn vec3(t: &[&str]) -> [f32; 3] {
    [f(t[0]), f(t[1]), f(t[2])]
}

/// Recompute every record of the C program's output with the Rust runtime; returns the number
/// of records of each kind.
fn verify(stdout: &str, files: &BTreeMap<String, AlignedBytes>) -> BTreeMap<char, usize> {
    let mut counts = BTreeMap::new();
    let mut lut: Option<Lut> = None;
    let mut mat: Option<usize> = None;
    let mut params: Vec<f32> = Vec::new();
    let mut lod = Lod::FULL;
    for line in stdout.lines() {
        let (lhs, rhs) = match line.split_once(" => ") {
            Some((l, r)) => (l, Some(r)),
            None => (line, None),
        };
        let t: Vec<&str> = lhs.split(' ').collect();
        let kind = t[0].chars().next().unwrap();
        *counts.entry(kind).or_insert(0) += 1;
        let material = || -> &Material {
            &lut.as_ref().expect("F before M").materials()[mat.expect("M before records")]
        };
        let q = Query {
            params: &params,
            lod,
        };
        let mut want: Vec<String> = Vec::new();
        match t[0] {
            "L" => {
                let nums: Vec<usize> = t[2..].iter().map(|x| x.parse().unwrap()).collect();
                let rust: Vec<usize> = match t[1] {
                    "FiberlutRgb" => vec![
                        size_of::<FiberlutRgb>(),
                        offset_of!(FiberlutRgb, r),
                        offset_of!(FiberlutRgb, g),
                        offset_of!(FiberlutRgb, b),
                    ],
                    "FiberlutQuery" => vec![
                        size_of::<FiberlutQuery>(),
                        offset_of!(FiberlutQuery, params),
                        offset_of!(FiberlutQuery, param_count),
                        offset_of!(FiberlutQuery, lobe_mask),
                        offset_of!(FiberlutQuery, blur),
                    ],
                    "FiberlutEval" => vec![
                        size_of::<FiberlutEval>(),
                        offset_of!(FiberlutEval, lobes),
                        offset_of!(FiberlutEval, isotropic),
                        offset_of!(FiberlutEval, total),
                    ],
                    "FiberlutSample" => vec![
                        size_of::<FiberlutSample>(),
                        offset_of!(FiberlutSample, theta_o),
                        offset_of!(FiberlutSample, phi),
                        offset_of!(FiberlutSample, lobe),
                        offset_of!(FiberlutSample, pdf),
                        offset_of!(FiberlutSample, value),
                        offset_of!(FiberlutSample, weight),
                    ],
                    other => panic!("unknown struct {other}"),
                };
                assert_eq!(nums, rust, "layout of {} (C vs Rust)", t[1]);
                continue;
            }
            "F" => {
                let bytes = &files[t[1]];
                let l = Lut::from_bytes(bytes.as_bytes()).unwrap();
                assert_eq!(
                    t[2].parse::<usize>().unwrap(),
                    l.materials().len(),
                    "{line}"
                );
                lut = Some(l);
                mat = None;
                continue;
            }
            "M" => {
                let k: usize = t[1].parse().unwrap();
                mat = Some(k);
                let m = &lut.as_ref().expect("F before M").materials()[k];
                let n_params = m
                    .meta()
                    .axes
                    .iter()
                    .filter(|a| a.role == AxisRole::Param)
                    .count();
                assert_eq!(
                    (t[2], t[3].parse::<u8>().unwrap(), t[4].parse().unwrap()),
                    (m.name(), m.lobes().0, n_params),
                    "{line}"
                );
                continue;
            }
            "Q" => {
                let n: usize = t[3].parse().unwrap();
                lod = Lod {
                    lobes: LobeMask(t[1].parse().unwrap()),
                    blur: f(t[2]),
                };
                params = t[4..4 + n].iter().map(|x| f(x)).collect();
                continue;
            }
            "E" => {
                let (ti, to, phi) = (f(t[1]), f(t[2]), f(t[3]));
                let m = material();
                eval_tokens(0, &m.eval(&q, ti, to, phi), &mut want);
                want.push("0".into());
                want.push(h(m.pdf(&q, ti, to, phi)));
            }
            "A" => {
                let a = material().albedo(&q, f(t[1]));
                let e = Eval {
                    lobes: a.lobes,
                    isotropic: a.isotropic,
                    total: a.total,
                };
                eval_tokens(0, &e, &mut want);
            }
            "S" => {
                let s = material().sample(&q, f(t[1]), vec3(&t[2..5]));
                want.push(if s.is_some() { "0" } else { "1" }.into());
                sample_tokens(s.as_ref(), &mut want);
            }
            "W" => {
                let (u, wi, wo) = (vec3(&t[1..4]), vec3(&t[4..7]), vec3(&t[7..10]));
                let m = material();
                let e = m.eval_world(&q, u, wi, wo);
                let zero = Eval::default();
                eval_tokens(
                    if e.is_some() { 0 } else { -2 },
                    e.as_ref().unwrap_or(&zero),
                    &mut want,
                );
                let p = m.pdf_world(&q, u, wi, wo);
                want.push(if p.is_some() { "0" } else { "-2" }.into());
                want.push(h(p.unwrap_or(0.0)));
            }
            "X" => {
                let (u, wi, rnd) = (vec3(&t[1..4]), vec3(&t[4..7]), vec3(&t[7..10]));
                let ws = material().sample_world(&q, u, wi, rnd);
                want.push(if ws.is_some() { "0" } else { "1" }.into());
                for x in ws.map_or([0.0; 3], |w| w.wo) {
                    want.push(h(x));
                }
                sample_tokens(ws.as_ref().map(|w| &w.sample), &mut want);
            }
            other => panic!("unknown record {other:?}: {line}"),
        }
        let got: Vec<&str> = rhs.expect("record without =>").split(' ').collect();
        assert_eq!(got, want, "C and Rust differ at: {lhs}");
    }
    counts
}

#[test]
fn c_program_matches_rust_runtime() {
    let (stat, shared) = build_programs();
    let paths = tables();
    let files: BTreeMap<String, AlignedBytes> = paths
        .iter()
        .map(|p| {
            (
                p.display().to_string(),
                AlignedBytes::copy_from(&std::fs::read(p).unwrap()),
            )
        })
        .collect();
    let out_static = run(Command::new(&stat).args(&paths));
    // cargo's LD_LIBRARY_PATH lists target/<profile>, where an older `cargo build` may have
    // left another libfiberlut_capi.so; the program must load the one it was linked against
    // (found through its rpath).
    let out_shared = run(Command::new(&shared)
        .args(&paths)
        .env_remove("LD_LIBRARY_PATH"));
    let stderr = String::from_utf8_lossy(&out_static.stderr);
    eprintln!("{stderr}");
    assert!(!stderr.contains("FAIL"), "C-side checks failed:\n{stderr}");
    // The C program checked four malformed inputs and printed their messages.
    assert_eq!(stderr.matches("load error as expected").count(), 4);
    let stdout = String::from_utf8(out_static.stdout).unwrap();
    assert_eq!(
        stdout,
        String::from_utf8(out_shared.stdout).unwrap(),
        "static and shared builds print the same"
    );
    let counts = verify(&stdout, &files);
    eprintln!("records compared bit for bit with the Rust runtime: {counts:?}");
    // Every file, every material, three queries, 7 θi × (7 × 7 (θo, φ) evals, 24 samples).
    let materials: usize = files
        .values()
        .map(|b| Lut::from_bytes(b.as_bytes()).unwrap().materials().len())
        .sum();
    assert_eq!(counts[&'F'], files.len());
    assert_eq!(counts[&'M'], materials);
    assert_eq!(counts[&'E'], materials * 3 * 7 * 7 * 7);
    assert_eq!(counts[&'S'], materials * 3 * 7 * 24);
    assert_eq!(counts[&'A'], materials * 3 * 7);
    assert_eq!(counts[&'W'], materials * 3 * 8);
    assert_eq!(counts[&'X'], materials * 3 * 8);
    assert_eq!(counts[&'L'], 4);
}

/// Names declared in the header (lines starting with FIBERLUT_API).
fn header_functions() -> BTreeSet<String> {
    let text = std::fs::read_to_string(crate_dir().join("include/fiberlut.h")).unwrap();
    let mut names = BTreeSet::new();
    let mut decl = String::new();
    for line in text.lines() {
        if line.starts_with("FIBERLUT_API ") || !decl.is_empty() {
            decl.push_str(line);
            if let Some(open) = decl.find('(') {
                let name = decl[..open]
                    .rsplit(|c: char| !(c.is_alphanumeric() || c == '_'))
                    .next()
                    .unwrap();
                names.insert(name.to_string());
                decl.clear();
            }
        }
    }
    names
}

/// Names of the `extern "C"` functions in src/lib.rs.
fn rust_functions() -> BTreeSet<String> {
    let text = std::fs::read_to_string(crate_dir().join("src/lib.rs")).unwrap();
    let mut names = BTreeSet::new();
    let mut no_mangle = false;
    for line in text.lines().map(str::trim) {
        if line == "#[no_mangle]" {
            no_mangle = true;
        } else if no_mangle {
            let rest = line
                .split_once("extern \"C\" fn ")
                .unwrap_or_else(|| panic!("#[no_mangle] without extern \"C\" fn: {line}"))
                .1;
            names.insert(rest[..rest.find('(').unwrap()].to_string());
            no_mangle = false;
        }
    }
    names
}

#[test]
fn header_declares_exactly_the_exported_functions() {
    let (header, rust) = (header_functions(), rust_functions());
    assert!(header.len() >= 20, "{header:?}");
    assert_eq!(header, rust, "header vs src/lib.rs");
    // And both libraries define them.
    let so = run(Command::new("nm")
        .args(["-D", "--defined-only"])
        .arg(library("so")));
    let a = run(Command::new("nm").arg("--defined-only").arg(library("a")));
    let syms = |o: &Output| -> BTreeSet<String> {
        String::from_utf8_lossy(&o.stdout)
            .lines()
            .filter_map(|l| {
                let mut it = l.split_whitespace();
                let (_, kind, name) = (it.next()?, it.next()?, it.next()?);
                (kind == "T").then(|| name.to_string())
            })
            .collect()
    };
    let (so, a) = (syms(&so), syms(&a));
    for name in &header {
        assert!(so.contains(name), "{name} not exported by the cdylib");
        assert!(a.contains(name), "{name} not defined in the staticlib");
    }
}

#[test]
fn header_compiles_as_c_and_cxx() {
    let inc = crate_dir().join("include");
    let header = inc.join("fiberlut.h");
    run(Command::new("cc")
        .args(C_FLAGS)
        .args(["-fsyntax-only", "-x", "c"])
        .arg(&header));
    run(Command::new("g++")
        .args(["-std=c++11", "-pedantic", "-Wall", "-Wextra", "-Werror"])
        .args(["-fsyntax-only", "-x", "c++"])
        .arg(&header));
    // A C++ program including the header links against the static library (extern "C").
    let tmp = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let src = tmp.join("fiberlut_cxx_test.cpp");
    std::fs::write(
        &src,
        r#"#include "fiberlut.h"
#include <cstdio>
#include <cstring>
int main() {
    FiberlutLut *lut = nullptr;
    FiberlutError *err = nullptr;
    const unsigned char junk[4] = {1, 2, 3, 4};
    FiberlutStatus s = fiberlut_load(junk, sizeof junk, &lut, &err);
    std::printf("%d %s\n", s, fiberlut_error_message(err));
    bool ok = s == FIBERLUT_ERROR_LOAD && lut == nullptr &&
              std::strstr(fiberlut_error_message(err), "too short") != nullptr;
    fiberlut_error_free(err);
    return ok ? 0 : 1;
}
"#,
    )
    .unwrap();
    let exe = tmp.join("fiberlut_cxx_test");
    run(Command::new("g++")
        .args(["-std=c++11", "-Wall", "-Wextra", "-Werror", "-I"])
        .arg(&inc)
        .arg(&src)
        .arg(library("a"))
        .args(STATIC_LINK_LIBS)
        .arg("-o")
        .arg(&exe));
    let out = run(&mut Command::new(&exe));
    assert!(String::from_utf8_lossy(&out.stdout).contains("too short"));
}

#[test]
fn documented_example_is_the_tested_one_and_runs() {
    let src = crate_dir().join("tests/c/example.c");
    let code = std::fs::read_to_string(&src).unwrap();
    let doc = std::fs::read_to_string(crate_dir().join("../docs/capi.md")).unwrap();
    let block = doc
        .split_once("```c\n")
        .and_then(|(_, rest)| rest.split_once("```"))
        .map(|(b, _)| b)
        .expect("docs/capi.md has a ```c block");
    assert_eq!(
        block, code,
        "docs/capi.md's example differs from tests/c/example.c"
    );
    let exe = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("fiberlut_c_example");
    run(Command::new("cc")
        .args(C_FLAGS)
        .arg("-I")
        .arg(crate_dir().join("include"))
        .arg(&src)
        .arg(library("a"))
        .args(STATIC_LINK_LIBS)
        .arg("-o")
        .arg(&exe));
    let out = run(Command::new(&exe).arg(crate_dir().join("../luts/default/dark_brown.flut")));
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 3, "{text}");
    assert!(lines[0].starts_with("dark_brown: S = "), "{text}");
    assert!(lines[1].starts_with("sample: theta_o "), "{text}");
    assert!(lines[2].starts_with("world: S = "), "{text}");
}
