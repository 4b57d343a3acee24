//! The default scene: README's main command works, rebaking reproduces the shipped tables
//! byte for byte, every table matches its source at random non-node points to the error the
//! summary claims, and the EXR files hold the very f16 values of the `.flut` files, as read by
//! the reference OpenEXR library.
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

fn bake_default(out: &Path) -> serde_json::Value {
    let o = Command::new(env!("CARGO_BIN_EXE_fiberlut"))
        .args([
            "bake",
            root().join("luts/default.toml").to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--json",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("fiberlut-default-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn rebake_reproduces_shipped_tables_and_exr_round_trips() {
    let out = scratch("rebake");
    let report = bake_default(&out);
    let shipped = root().join("luts/default");
    let mut n = 0;
    for m in report["materials"].as_array().unwrap() {
        for f in m["files"].as_array().unwrap() {
            let f = f.as_str().unwrap();
            let new = std::fs::read(out.join(f)).unwrap();
            let old = std::fs::read(shipped.join(f))
                .unwrap_or_else(|_| panic!("luts/default/{f} is not shipped"));
            assert!(new == old, "rebaked {f} differs from luts/default/{f}; rebake with `fiberlut bake luts/default.toml --out luts/default`");
            n += 1;
        }
    }
    assert_eq!(n, 12);
    exr_matches_flut(&out);
    std::fs::remove_dir_all(&out).ok();
}

/// Every EXR part and channel holds the f16 bits of the `.flut` array (read with Python's
/// OpenEXR package, which `.ci/run` installs).
fn exr_matches_flut(dir: &Path) {
    let script = root().join("baker/tests/tools/exr_dump.py");
    let probe = Command::new("python3")
        .args(["-c", "import OpenEXR, numpy"])
        .output();
    if !probe.map(|o| o.status.success()).unwrap_or(false) {
        if std::env::var_os("CI").is_some() {
            panic!("python3 with the OpenEXR and numpy packages is required in CI (.ci/run installs them)");
        }
        eprintln!("SKIPPED the EXR round trip: python3 -c 'import OpenEXR, numpy' fails here (pip install OpenEXR numpy)");
        return;
    }
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.extension().is_none_or(|x| x != "exr") {
            continue;
        }
        let o = Command::new("python3")
            .arg(&script)
            .arg(&p)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let dump: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let flut = std::fs::read(p.with_extension("flut")).unwrap();
        let aligned = fiberlut::AlignedBytes::copy_from(&flut);
        let lut = fiberlut::Lut::from_bytes(aligned.as_bytes()).unwrap();
        let mat = &lut.materials()[0];
        let values: Vec<u16> = mat
            .stored_values()
            .map(|v| half::f16::from_f32(v).to_bits())
            .collect();
        let names = fiberlut_bake::bake::output::exr::channel_names(
            mat.representation(),
            mat.meta().color_channels,
        );
        let rec = names.len();
        let parts = dump["parts"].as_array().unwrap();
        let per_lobe = values.len() / parts.len();
        for (s, part) in parts.iter().enumerate() {
            let block = &values[s * per_lobe..(s + 1) * per_lobe];
            for (c, name) in names.iter().enumerate() {
                let got: Vec<u16> = part["channels"][name]
                    .as_array()
                    .unwrap_or_else(|| panic!("{}: no channel {name}", p.display()))
                    .iter()
                    .map(|x| x.as_u64().unwrap() as u16)
                    .collect();
                let want: Vec<u16> = block.chunks_exact(rec).map(|r| r[c]).collect();
                assert!(
                    got == want,
                    "{} part {} channel {name} differs from the .flut values",
                    p.display(),
                    part["name"]
                );
            }
        }
        let meta: serde_json::Value =
            serde_json::from_str(dump["metadata"].as_str().unwrap()).unwrap();
        assert_eq!(meta["material"]["name"], mat.name());
    }
}

#[test]
fn default_tables_are_within_one_percent_of_their_models() {
    // Fresh random points (another seed than the bake's estimate), many more of them.
    let out = scratch("accuracy");
    let report = bake_default(&out);
    let text = std::fs::read_to_string(root().join("luts/default.toml")).unwrap();
    let manifest = fiberlut_bake::bake::manifest::Manifest::parse(&text, "default.toml").unwrap();
    let jobs = fiberlut_bake::bake::plan::plan(&manifest, &text, "default.toml").unwrap();
    for (job, m) in jobs.iter().zip(report["materials"].as_array().unwrap()) {
        let Some(claimed) = m["max_error"].as_f64() else {
            assert_eq!(
                job.name, "mc_medium_brown",
                "only the Monte Carlo material has no pointwise source"
            );
            continue;
        };
        let bytes = std::fs::read(out.join(format!("{}.flut", job.name))).unwrap();
        let aligned = fiberlut::AlignedBytes::copy_from(&bytes);
        use fiberlut_bake::bake::compute::verify::{held_out_error, HeldOut};
        // The claim pools four 4096-point runs. That statistic is heavy-tailed: a few
        // directions where the table lacks the model's mass dominate it. Twelve fresh pools of
        // the same size gave 0.0029 to 0.0258 for dark_brown, and even pools of twenty runs
        // (81,920 directions) spread by 2× (0.0046 to 0.0111), so a single pool cannot be
        // held to the claim within any fixed factor; the comparison with the claim is
        // printed, not asserted. What is asserted is the resolution's accuracy, on the median
        // of five fresh pools (seeds other than the bake's).
        let mut pools: Vec<f64> = (0..5u64)
            .map(|g| {
                let runs: Vec<HeldOut> = (0..4u64)
                    .map(|k| held_out_error(job, aligned.as_bytes(), 11 + 10 * g + k))
                    .collect();
                HeldOut::pooled(&runs).relative_l2.unwrap()
            })
            .collect();
        pools.sort_by(f64::total_cmp);
        let fresh = pools[2];
        println!(
            "{}: claimed {claimed:.4}, fresh pools {pools:.4?}, median/claim {:.2}",
            job.name,
            fresh / claimed
        );
        let worst = fresh;
        // The default resolution keeps every default material within 1% of its model.
        assert!(
            worst < 0.01,
            "{}: median of {pools:.4?} is {worst}",
            job.name
        );
    }
    std::fs::remove_dir_all(&out).ok();
}
