//! Regenerate the committed HLSL, GLSL and MSL versions of `runtime/shaders/fiberlut.wgsl`
//! (docs/engines.md, "Shader files"): `cargo run -p fiberlut-wgpu --example gen_shaders`.

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = fiberlut_wgpu::translate::shaders_dir();
    for (name, text) in fiberlut_wgpu::translate::generate()? {
        let path = dir.join(&name);
        // Temporary file then rename: a reader never sees half a file.
        let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
        std::fs::write(&tmp, &text)?;
        std::fs::rename(&tmp, &path)?;
        println!("wrote {} ({} bytes)", path.display(), text.len());
    }
    Ok(())
}
