// hair_card.wgsl: a hair card shaded by fiberlut as an engine would do it (docs/engines.md,
// "A hair card"). Appended to runtime/shaders/fiberlut.wgsl, whose group 0 is the material
// (textures from the DDS or KTX2 files, the uniform block from their sidecar JSON).
//
// The card is a camera-facing strip; each vertex carries the fiber tangent (root → tip).
// One directional light: radiance L = S(ωi → ωo) · E · cos θi (cos θi = |ωi × u|, the fiber's
// projected width seen from the light), per colour channel.

struct CardView {
    // Direction to the light (away from the fiber), world space; w unused.
    to_light: vec4<f32>,
    // Direction to the camera (orthographic view), world space; w unused.
    to_camera: vec4<f32>,
    // Light irradiance E (rgb); w unused.
    irradiance: vec4<f32>,
    // The material's parameter values in axis order (w unused), the LOD mask and blur.
    params: vec4<f32>,
    lobe_mask: u32,
    blur: f32,
    reserved0: u32,
    reserved1: u32,
}

@group(1) @binding(0) var<uniform> card_view: CardView;

struct CardVertex {
    @location(0) position: vec3<f32>,
    @location(1) tangent: vec3<f32>,
}

struct CardFragment {
    @builtin(position) position: vec4<f32>,
    @location(0) tangent: vec3<f32>,
}

@vertex
fn card_vs(v: CardVertex) -> CardFragment {
    // Positions are given in clip space (an orthographic camera looking along −z).
    return CardFragment(vec4<f32>(v.position, 1.0), v.tangent);
}

@fragment
fn card_fs(f: CardFragment) -> @location(0) vec4<f32> {
    let u = normalize(f.tangent);
    let wi = card_view.to_light.xyz;
    let wo = card_view.to_camera.xyz;
    let e = flut_eval_world(u, wi, wo, card_view.params.xyz,
        FlutLod(card_view.lobe_mask, card_view.blur));
    let cos_i = length(cross(wi, u));
    // Alpha 1 marks the card's pixels.
    return vec4<f32>(e.total * card_view.irradiance.xyz * cos_i, 1.0);
}
