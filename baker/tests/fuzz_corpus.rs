//! Replays the saved fuzz corpora (fuzz/corpus/<target>/) and every fixed crash input
//! (fuzz/regressions/<target>/) through the same functions the cargo-fuzz targets call
//! (fuzz/bodies.rs), under stable `cargo test`, so CI exercises them without nightly.

use std::path::Path;

#[path = "../../fuzz/bodies.rs"]
mod bodies;

fn replay(target: &str, f: fn(&[u8])) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fuzz");
    let mut n = 0;
    for dir in ["corpus", "regressions"] {
        let d = root.join(dir).join(target);
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        let mut files: Vec<_> = entries.flatten().map(|e| e.path()).collect();
        files.sort();
        for p in files {
            if p.file_name().is_some_and(|n| n == ".gitkeep") {
                continue;
            }
            let bytes = std::fs::read(&p).unwrap();
            // A panic here names the input that caused it.
            let r = std::panic::catch_unwind(|| f(&bytes));
            assert!(r.is_ok(), "{target}: {} panics", p.display());
            n += 1;
        }
    }
    eprintln!("{target}: replayed {n} inputs");
    assert!(n > 0, "no saved inputs for {target}");
}

#[test]
fn flut_corpus() {
    replay("flut", bodies::flut);
}

#[test]
fn exr_corpus() {
    replay("exr", bodies::exr);
}

#[test]
fn manifest_corpus() {
    replay("manifest", bodies::manifest);
}
