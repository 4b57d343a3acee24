//! The evaluator in every shading language: HLSL (shader model 6.0), Vulkan GLSL 4.50 and
//! MSL, generated from `fiberlut.wgsl` by naga and committed next to it in
//! `runtime/shaders/` (docs/engines.md, "Shader files").
//!
//! `cargo run -p fiberlut-wgpu --example gen_shaders` rewrites the committed files from
//! [`generate`]; the test `gpu/tests/shaders.rs` fails while a committed file differs.
//!
//! * HLSL and MSL hold every entry point; resources keep the WGSL group and binding
//!   (HLSL `register(tB, spaceG)` / `register(bB, spaceG)`, MSL `[[buffer]]`/`[[texture]]`
//!   slots in binding order).
//! * GLSL holds one entry point per file (GLSL has one `main`). naga's GLSL back end writes
//!   OpenGL-style resources (combined `sampler2DArray`, one flat binding number); Vulkan GLSL
//!   declares the textures without a sampler (`texture2DArray`, read by `texelFetch` through
//!   `GL_EXT_samplerless_texture_functions`) and with `set = group, binding = binding`, the
//!   very descriptor layout of the WGSL. [`vulkan_glsl`] rewrites exactly those declarations
//!   and fails on any declaration it does not recognise.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use crate::{GpuError, SHADER_SOURCE};

/// The naga version that generates the files (the exact version of the dependency).
pub const NAGA_VERSION: &str = "30.0.2";

/// The GLSL files: (file name, entry point).
pub const GLSL_ENTRY_POINTS: [(&str, &str); 3] = [
    ("fiberlut.eval_all.comp.glsl", crate::ENTRY_EVAL_ALL),
    ("fiberlut.eval_total.comp.glsl", crate::ENTRY_EVAL_TOTAL),
    ("fiberlut.sample_all.comp.glsl", crate::ENTRY_SAMPLE_ALL),
];
/// The HLSL file (all entry points).
pub const HLSL_FILE: &str = "fiberlut.hlsl";
/// The MSL file (all entry points).
pub const MSL_FILE: &str = "fiberlut.metal";

fn header(comment: &str, what: &str) -> String {
    format!(
        "{comment} Generated from fiberlut.wgsl by naga {NAGA_VERSION} ({what}); do not edit.\n\
         {comment} Regenerate: cargo run -p fiberlut-wgpu --example gen_shaders (docs/engines.md).\n"
    )
}

fn module() -> Result<(naga::Module, naga::valid::ModuleInfo), GpuError> {
    let module = naga::front::wgsl::parse_str(SHADER_SOURCE)
        .map_err(|e| GpuError::Parse(e.emit_to_string(SHADER_SOURCE)))?;
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default(),
    )
    .validate(&module)
    .map_err(|e| GpuError::Validate(e.emit_to_string(SHADER_SOURCE)))?;
    Ok((module, info))
}

fn translate_err(lang: &str) -> impl Fn(String) -> GpuError + '_ {
    move |e| GpuError::Translate(format!("{lang}: {e}"))
}

/// HLSL, shader model 6.0, every entry point.
pub fn hlsl() -> Result<String, GpuError> {
    let (module, info) = module()?;
    let options = naga::back::hlsl::Options {
        shader_model: naga::back::hlsl::ShaderModel::V6_0,
        ..Default::default()
    };
    let pipeline = naga::back::hlsl::PipelineOptions::default();
    let mut out = header("//", "HLSL, shader model 6.0");
    let mut w = naga::back::hlsl::Writer::new(&mut out, &options, &pipeline);
    w.write(&module, &info, None)
        .map_err(|e| translate_err("HLSL")(e.to_string()))?;
    Ok(out)
}

/// MSL 2.1, every entry point.
pub fn msl() -> Result<String, GpuError> {
    let (module, info) = module()?;
    let options = naga::back::msl::Options {
        lang_version: (2, 1),
        ..Default::default()
    };
    let pipeline = naga::back::msl::PipelineOptions::default();
    let (text, _) = naga::back::msl::write_string(&module, &info, &options, &pipeline)
        .map_err(|e| translate_err("MSL")(e.to_string()))?;
    Ok(header("//", "MSL 2.1") + &text)
}

/// Vulkan GLSL 4.50 of one compute entry point.
pub fn glsl(entry_point: &str) -> Result<String, GpuError> {
    let (module, info) = module()?;
    // A flat binding number per (group, binding), inverted by `vulkan_glsl`.
    let mut map = naga::back::glsl::BindingMap::default();
    let mut flat = BTreeMap::new();
    for (_, var) in module.global_variables.iter() {
        if let Some(b) = &var.binding {
            let n = u8::try_from(map.len()).map_err(|e| translate_err("GLSL")(e.to_string()))?;
            map.insert(*b, n);
            flat.insert(n, (b.group, b.binding));
        }
    }
    let options = naga::back::glsl::Options {
        version: naga::back::glsl::Version::Desktop(450),
        writer_flags: naga::back::glsl::WriterFlags::empty(),
        binding_map: map,
        zero_initialize_workgroup_memory: true,
    };
    let pipeline = naga::back::glsl::PipelineOptions {
        shader_stage: naga::ShaderStage::Compute,
        entry_point: entry_point.to_string(),
        multiview: None,
    };
    let mut text = String::new();
    let mut w = naga::back::glsl::Writer::new(
        &mut text,
        &module,
        &info,
        &options,
        &pipeline,
        naga::proc::BoundsCheckPolicies::default(),
    )
    .map_err(|e| translate_err("GLSL")(e.to_string()))?;
    w.write()
        .map_err(|e| translate_err("GLSL")(e.to_string()))?;
    let vk = vulkan_glsl(&text, &flat)?;
    Ok(header(
        "//",
        &format!("Vulkan GLSL 4.50, entry point {entry_point}"),
    ) + &vk)
}

/// Rewrite naga's OpenGL-style resource declarations into Vulkan GLSL (module docs):
/// `layout(…binding = n)` becomes `layout(…set = g, binding = b)` for the resource that the
/// flat number n stands for, and `uniform sampler2DArray` becomes `uniform texture2DArray`, read by `texelFetch` through `GL_EXT_samplerless_texture_functions`.
pub fn vulkan_glsl(gl: &str, flat: &BTreeMap<u8, (u32, u32)>) -> Result<String, GpuError> {
    let err = translate_err("GLSL (Vulkan rewrite)");
    let mut out = String::new();
    let mut seen = 0;
    let mut lines = gl.lines();
    let first = lines.next().unwrap_or_default();
    if first.trim() != "#version 450 core" {
        return Err(err(format!("unexpected first line '{first}'")));
    }
    out.push_str("#version 450 core\n#extension GL_EXT_samplerless_texture_functions : require\n");
    for line in lines {
        let mut l = line.to_string();
        if let Some(start) = l.find("layout(") {
            if let Some(p) = l[start..].find("binding = ") {
                let at = start + p + "binding = ".len();
                let end = l[at..]
                    .find(')')
                    .map(|e| at + e)
                    .ok_or_else(|| err(format!("unterminated layout in '{line}'")))?;
                let n: u8 = l[at..end]
                    .parse()
                    .map_err(|_| err(format!("binding number in '{line}'")))?;
                let (g, b) = flat
                    .get(&n)
                    .ok_or_else(|| err(format!("unknown binding {n} in '{line}'")))?;
                l = format!(
                    "{}set = {g}, binding = {b}{}",
                    &l[..at - "binding = ".len()],
                    &l[end..]
                );
                seen += 1;
            }
        }
        if l.contains("sampler") {
            if !l.contains("uniform sampler2DArray ") {
                return Err(err(format!("unexpected sampler declaration '{line}'")));
            }
            l = l.replace("uniform sampler2DArray ", "uniform texture2DArray ");
        }
        writeln!(out, "{l}").map_err(|e| err(e.to_string()))?;
    }
    if seen == 0 {
        return Err(err("no resource declaration found".into()));
    }
    Ok(out)
}

/// Every generated file: (file name in `runtime/shaders/`, contents).
pub fn generate() -> Result<Vec<(String, String)>, GpuError> {
    let mut files = vec![
        (HLSL_FILE.to_string(), hlsl()?),
        (MSL_FILE.to_string(), msl()?),
    ];
    for (file, entry) in GLSL_ENTRY_POINTS {
        files.push((file.to_string(), glsl(entry)?));
    }
    Ok(files)
}

/// The folder of the committed shader files (`runtime/shaders/`).
pub fn shaders_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../runtime/shaders")
}
