//! The generated shader files (docs/engines.md, "Shader files"):
//!
//! * `committed_shaders_are_current`: naga's output equals the committed files.
//! * `glslang_and_spirv_val_accept_glsl_and_hlsl`: Khronos' glslangValidator compiles each
//!   GLSL file, and each HLSL entry point through its HLSL front end, to Vulkan SPIR-V, and
//!   spirv-val accepts the result.
//! * `glsl_on_lavapipe_matches_cpu`: the SPIR-V glslang compiled from the GLSL runs on the
//!   Vulkan adapter unchanged (a wgpu passthrough module) and agrees with the CPU runtime on
//!   every shipped table and both LODs, in evaluation and in sampling, as the WGSL does
//!   (gpu/tests/gpu.rs).
//!
//! Without glslangValidator and spirv-val (Debian: glslang-tools, spirv-tools) the last two
//! skip with a message, and fail when `FIBERLUT_REQUIRE_GLSLANG` or `CI` is set.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::*;
use fiberlut_wgpu::translate::{self, GLSL_ENTRY_POINTS, HLSL_FILE};
use fiberlut_wgpu::{Evaluator, ENTRY_EVAL_ALL, ENTRY_EVAL_TOTAL, ENTRY_SAMPLE_ALL};

#[test]
fn committed_shaders_are_current() {
    let dir = translate::shaders_dir();
    let files = translate::generate().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(files.len(), 2 + GLSL_ENTRY_POINTS.len());
    for (name, text) in files {
        let path = dir.join(&name);
        let committed =
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(
            committed == text,
            "{} is stale: regenerate it with `cargo run -p fiberlut-wgpu --example gen_shaders`",
            path.display()
        );
    }
}

/// Whether glslangValidator and spirv-val run; panics when they are required and missing.
fn tools_or_skip() -> bool {
    let ok = |tool: &str| {
        Command::new(tool)
            .arg("--version")
            .output()
            .map(|o| o.status.success())
            .unwrap_or(false)
    };
    if ok("glslangValidator") && ok("spirv-val") {
        return true;
    }
    let required = std::env::var_os("FIBERLUT_REQUIRE_GLSLANG").is_some_and(|v| v != "0")
        || std::env::var_os("CI").is_some();
    if required {
        panic!(
            "glslangValidator and spirv-val are required (FIBERLUT_REQUIRE_GLSLANG or CI is \
             set) but not found: install Debian's glslang-tools and spirv-tools"
        );
    }
    eprintln!("SKIPPED: glslangValidator or spirv-val not found (glslang-tools, spirv-tools)");
    false
}

/// A scratch folder of its own per test (the tests run in parallel).
fn scratch(test: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("fiberlut-shaders-{}-{test}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Run a tool; panic with its output unless it succeeds.
fn run(cmd: &mut Command) {
    let out = cmd.output().unwrap_or_else(|e| panic!("{cmd:?}: {e}"));
    assert!(
        out.status.success(),
        "{cmd:?} failed:\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// glslangValidator: `source` (GLSL, or HLSL with `hlsl_entry`) to Vulkan 1.1 SPIR-V, then
/// spirv-val on it; returns the SPIR-V words.
fn compile(source: &Path, hlsl_entry: Option<&str>, out: &Path) -> Vec<u32> {
    let mut c = Command::new("glslangValidator");
    c.args(["-V", "--target-env", "vulkan1.1", "-S", "comp"]);
    if let Some(e) = hlsl_entry {
        c.args(["-D", "-e", e]);
    }
    c.arg("-o").arg(out).arg(source);
    run(&mut c);
    run(Command::new("spirv-val")
        .args(["--target-env", "vulkan1.1"])
        .arg(out));
    let bytes = std::fs::read(out).unwrap();
    assert_eq!(bytes.len() % 4, 0);
    bytes
        .chunks_exact(4)
        .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect()
}

#[test]
fn glslang_and_spirv_val_accept_glsl_and_hlsl() {
    if !tools_or_skip() {
        return;
    }
    let dir = translate::shaders_dir();
    let tmp = scratch("compile");
    for (file, entry) in GLSL_ENTRY_POINTS {
        let words = compile(
            &dir.join(file),
            None,
            &tmp.join(format!("{entry}.glsl.spv")),
        );
        println!(
            "{file}: glslang → {} SPIR-V words, spirv-val accepts",
            words.len()
        );
    }
    for entry in [ENTRY_EVAL_ALL, ENTRY_EVAL_TOTAL, ENTRY_SAMPLE_ALL] {
        let words = compile(
            &dir.join(HLSL_FILE),
            Some(entry),
            &tmp.join(format!("{entry}.hlsl.spv")),
        );
        println!(
            "{HLSL_FILE} [{entry}]: glslang HLSL → {} SPIR-V words, spirv-val accepts",
            words.len()
        );
    }
    std::fs::remove_dir_all(&tmp).unwrap();
}

/// A wgpu module passing `words` to the driver unchanged.
fn spirv_module(gpu: &fiberlut_wgpu::Gpu, words: &[u32], entry: &str) -> wgpu::ShaderModule {
    assert!(
        gpu.device
            .features()
            .contains(wgpu::Features::PASSTHROUGH_SHADERS),
        "the adapter does not offer passthrough shaders"
    );
    // SAFETY: the words are SPIR-V that spirv-val accepted, compiled from a shader whose
    // resources are exactly the bind group layouts of `Evaluator` (group 0 material, group 1
    // harness, the same bindings as fiberlut.wgsl).
    unsafe {
        gpu.device
            .create_shader_module_passthrough(wgpu::ShaderModuleDescriptorPassthrough {
                label: Some(entry),
                entry_points: vec![wgpu::PassthroughShaderEntryPoint {
                    name: entry.into(),
                    workgroup_size: (64, 1, 1),
                }]
                .into(),
                spirv: Some(words.into()),
                ..Default::default()
            })
    }
}

#[test]
fn glsl_on_lavapipe_matches_cpu() {
    if !tools_or_skip() {
        return;
    }
    let Some(gpu) = gpu_or_skip() else { return };
    let dir = translate::shaders_dir();
    let tmp = scratch("glsl-run");
    let modules: Vec<wgpu::ShaderModule> = GLSL_ENTRY_POINTS
        .iter()
        .map(|(file, entry)| {
            let words = compile(&dir.join(file), None, &tmp.join(format!("{entry}.spv")));
            spirv_module(&gpu, &words, "main")
        })
        .collect();
    let ev = Evaluator::from_modules(
        &gpu.device,
        (&modules[0], "main"),
        (&modules[1], "main"),
        (&modules[2], "main"),
    );
    let runs = check_shipped(&gpu, &ev, "GLSL");
    let samples = check_sampling_shipped(&gpu, &ev, "GLSL");
    std::fs::remove_dir_all(&tmp).unwrap();
    assert_all(&runs);
    assert_sampling(&samples);
}
