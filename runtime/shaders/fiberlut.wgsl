// fiberlut.wgsl: evaluation of fiberlut tables on the GPU, the same S(θi → θo, φ) that
// `fiberlut::Material::eval` computes on the CPU (runtime/src/lut.rs, docs/format.md §5).
//
// Bindings, texture layout, addressing and LOD controls: docs/engines.md. In short,
//   group 0, binding 0: FlutMaterial (uniform, 256 bytes; runtime/src/lut/gpu_layout.rs)
//   group 0, binding 1: flut_table  texture_2d_array<f32>, RGBA = (N_r, N_g, N_b, Δ) or (S_r, S_g, S_b, 0)
//   group 0, binding 2: flut_sigma  texture_2d_array<f32>, R = σ (lobe form)
//   group 0, binding 3: flut_albedo texture_2d_array<f32>, RGBA = (A_r, A_g, A_b, Ā) per node
// Every texel is read with textureLoad at an integer node and interpolated here in f32, as the
// CPU does: no sampler, no hardware filter weights (often 8-bit fixed point), so the result
// does not depend on the GPU's filtering precision.
//
// Everything below the "Harness" line is the compute entry points the tests and benchmarks
// use; an engine that pastes the library part into its own shader can drop it.
//
// Angles are radians. S is in 1/sr, per colour channel (docs/conventions.md).

const FLUT_PI: f32 = 3.14159265358979;
const FLUT_HALF_PI: f32 = 1.57079632679490;
const FLUT_INV_4PI: f32 = 0.0795774715459477;
// The variance clamp of runtime/src/longitudinal.rs (V_MIN, V_MAX).
const FLUT_V_MIN: f32 = 1e-10;
const FLUT_V_MAX: f32 = 1e12;

// One table axis: nodes uniform in the warped coordinate x = w(v) (w = identity or sin),
// x_k = x0 + k / scale. Exactly the f32 grid of the CPU evaluator (runtime/src/lut.rs `Grid`).
struct FlutAxis {
    x0: f32,
    // (nodes − 1) / (w(hi) − w(lo)); 0 for a one-node axis.
    scale: f32,
    lo: f32,
    hi: f32,
    nodes: u32,
    // 0 linear, 1 sin.
    warp: u32,
    reserved0: u32,
    reserved1: u32,
}

struct FlutMaterial {
    // Parameter axes in storage order (the first varies slowest); unused ones have 1 node.
    params: array<FlutAxis, 3>,
    theta_i: FlutAxis,
    // Dense form only.
    theta_o: FlutAxis,
    phi: FlutAxis,
    // Lobe index (0 R, 1 TT, 2 TRT, 3 Res) of each stored slot.
    slot_lobe: vec4<u32>,
    n_params: u32,
    n_slots: u32,
    // 0 lobe form, 1 dense form.
    representation: u32,
    // 1: θi < 0 is evaluated as (−θi, −θo).
    mirror: u32,
    // P, the number of parameter-node combinations (product of the parameter axes' nodes).
    param_nodes: u32,
    // 1: `flut_table` has one channel (R16F texture files of a grey dense table), read as grey.
    table_grey: u32,
    reserved1: u32,
    reserved2: u32,
    reserved3: vec4<u32>,
}

@group(0) @binding(0) var<uniform> flut_material: FlutMaterial;
@group(0) @binding(1) var flut_table: texture_2d_array<f32>;
@group(0) @binding(2) var flut_sigma: texture_2d_array<f32>;
@group(0) @binding(3) var flut_albedo: texture_2d_array<f32>;

// Level of detail (fiberlut::Lod): lobes outside `lobe_mask` (bit i = lobe i) are dropped and
// their albedo is carried by an isotropic residual A/(4π); `blur` (radians) widens every lobe:
// v → v + blur² (lobe form only).
struct FlutLod {
    lobe_mask: u32,
    blur: f32,
}

// S per lobe (indexed by lobe, zero for lobes not stored or dropped), the isotropic residual,
// their sum, and the density per steradian of fiberlut's importance sampler (Material::pdf).
struct FlutEval {
    lobes: array<vec3<f32>, 4>,
    isotropic: vec3<f32>,
    total: vec3<f32>,
    pdf: f32,
}

fn flut_is_finite(x: f32) -> bool {
    // On the bits: WGSL lets implementations assume floats are finite, so x != x is unreliable.
    return (bitcast<u32>(x) & 0x7f800000u) != 0x7f800000u;
}

fn flut_is_nan(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7fffffffu) > 0x7f800000u;
}

// Real::clamp_to: NaN maps to lo.
fn flut_clamp(x: f32, lo: f32, hi: f32) -> f32 {
    if flut_is_nan(x) {
        return lo;
    }
    return min(max(x, lo), hi);
}

// sin x for |x| ≤ π/2 by its Taylor polynomial to degree 13 (truncation < 7e-10 absolute,
// and relative accuracy near 0). WGSL only promises sin to 2^-11 absolute, which would move a
// narrow lobe (κ = 1e4) by far more than 1e-3; this keeps the result GPU-independent.
fn flut_sin(x: f32) -> f32 {
    let x2 = x * x;
    return x * (1.0 + x2 * (-1.0 / 6.0 + x2 * (1.0 / 120.0 + x2 * (-1.0 / 5040.0
        + x2 * (1.0 / 362880.0 + x2 * (-1.0 / 39916800.0 + x2 * (1.0 / 6227020800.0)))))));
}

// cos θ = sin(π/2 − |θ|) for |θ| ≤ π/2 (relative accuracy also near ±π/2).
fn flut_cos(theta: f32) -> f32 {
    return flut_sin(FLUT_HALF_PI - abs(theta));
}

// e^x − 1 without cancellation for small |x| (Taylor to x⁷ below 0.1, error < 1e-10 relative).
fn flut_expm1(x: f32) -> f32 {
    if abs(x) < 0.1 {
        return x * (1.0 + x * (0.5 + x * (1.0 / 6.0 + x * (1.0 / 24.0 + x * (1.0 / 120.0
            + x * (1.0 / 720.0 + x * (1.0 / 5040.0)))))));
    }
    return exp(x) - 1.0;
}

// wrap_angle (docs/theory.md §4.5): x wrapped to (−π, π] by floor, no loops.
fn flut_wrap_angle(x: f32) -> f32 {
    let two_pi = 2.0 * FLUT_PI;
    let y = x + FLUT_PI - two_pi * floor((x + FLUT_PI) / two_pi);
    let w = y - FLUT_PI;
    return select(w, w + two_pi, w <= -FLUT_PI);
}

// I₀(x) − 1 for 0 ≤ x ≤ 3.75 (Abramowitz & Stegun 9.8.1; bessel.rs i0_minus_one_small_f32).
fn flut_i0_minus_one_small(x: f32) -> f32 {
    let t = x / 3.75;
    let t2 = t * t;
    return t2 * (3.5156229 + t2 * (3.0899424 + t2 * (1.2067492 + t2 * (0.2659732
        + t2 * (0.0360768 + t2 * 0.0045813)))));
}

// √x e^{−x} I₀(x) for x ≥ 3.75 (A&S 9.8.2; bessel.rs sqrt_x_i0e_large_f32).
fn flut_sqrt_x_i0e_large(x: f32) -> f32 {
    let t = 3.75 / x;
    return 0.39894228 + t * (0.01328592 + t * (0.00225319 + t * (-0.00157565 + t * (0.00916281
        + t * (-0.02057706 + t * (0.02635537 + t * (-0.01647633 + t * 0.00392377)))))));
}

// d'Eon's longitudinal lobe M_c(θo | θc, v) per unit sin θo (longitudinal.rs; lut.rs mc_fast):
//   M_c = κ / (1 − e^{−2κ}) · e^{−2κ sin²((θo − θc)/2)} · e^{−a} I₀(a),  a = κ cos θc cos θo,
// κ = 1/v, with the normalization's correction dropped where it is below f32 resolution (κ > 9).
fn flut_mc(theta_o: f32, cos_o: f32, theta_c: f32, v: f32) -> f32 {
    let k = 1.0 / clamp(v, FLUT_V_MIN, FLUT_V_MAX);
    let s = flut_sin((theta_o - theta_c) * 0.5);
    let a = k * max(flut_cos(theta_c), 0.0) * cos_o;
    var norm = k;
    if k <= 9.0 {
        norm = k / -flut_expm1(-2.0 * k);
    }
    let e = -2.0 * k * s * s;
    if a <= 3.75 {
        return norm * exp(e - a) * (1.0 + flut_i0_minus_one_small(a));
    }
    return norm * exp(e) * flut_sqrt_x_i0e_large(a) / sqrt(a);
}

// A cell of an axis: index i ∈ [0, n − 2] and fraction t ∈ [0, 1].
struct FlutCell {
    i: u32,
    t: f32,
}

// Grid::locate_x: the cell of warped coordinate x (clamped to the axis).
fn flut_locate_x(g: FlutAxis, x: f32) -> FlutCell {
    if g.nodes < 2u {
        return FlutCell(0u, 0.0);
    }
    let s = clamp((x - g.x0) * g.scale, 0.0, f32(g.nodes - 1u));
    let i = min(u32(s), g.nodes - 2u);
    return FlutCell(i, clamp(s - f32(i), 0.0, 1.0));
}

// Grid::locate: clamp v to [lo, hi] (NaN → lo), warp, locate.
fn flut_locate(g: FlutAxis, v: f32) -> FlutCell {
    let c = flut_clamp(v, g.lo, g.hi);
    var x = c;
    if g.warp == 1u {
        x = flut_sin(c);
    }
    return flut_locate_x(g, x);
}

// The ≤ 16 multilinear corners over the outer axes (params…, θi), in the CPU's order: corner
// k has bit j set when it takes the upper node of the j-th axis with more than one node.
struct FlutCorners {
    n: u32,
    w: array<f32, 16>,
    // Flat parameter-node index (layer offset) and θi node of each corner.
    param: array<u32, 16>,
    theta_i: array<u32, 16>,
}

fn flut_corners(params: vec3<f32>, theta_i: f32) -> FlutCorners {
    var c: FlutCorners;
    c.n = 1u;
    c.w[0] = 1.0;
    c.param[0] = 0u;
    c.theta_i[0] = 0u;
    for (var a = 0u; a < flut_material.n_params; a++) {
        let g = flut_material.params[a];
        if g.nodes < 2u {
            continue;
        }
        let cell = flut_locate(g, params[a]);
        let m = c.n;
        for (var k = 0u; k < m; k++) {
            let base = c.param[k] * g.nodes + cell.i;
            let w = c.w[k];
            c.param[k] = base;
            c.w[k] = w * (1.0 - cell.t);
            c.param[m + k] = base + 1u;
            c.w[m + k] = w * cell.t;
            c.theta_i[m + k] = 0u;
        }
        c.n = 2u * m;
    }
    // θi, the last outer axis (always at least 2 nodes).
    let cell = flut_locate(flut_material.theta_i, theta_i);
    let m = c.n;
    for (var k = 0u; k < m; k++) {
        let w = c.w[k];
        c.theta_i[k] = cell.i;
        c.w[k] = w * (1.0 - cell.t);
        c.param[m + k] = c.param[k];
        c.theta_i[m + k] = cell.i + 1u;
        c.w[m + k] = w * cell.t;
    }
    c.n = 2u * m;
    return c;
}

// One lobe's interpolated record at the φ cell: (N_rgb, θcone) and σ.
struct FlutRecord {
    n: vec3<f32>,
    theta_cone: f32,
    sigma: f32,
}

// Lut::lobe_record: all channels multilinear over (params, θi, φ); then
// θcone = clamp(Δ − θi, −π/2, π/2) with θi the query's (after the mirror fold).
fn flut_lobe_record(slot: u32, c: FlutCorners, phi: FlutCell, theta_i: f32) -> FlutRecord {
    var acc = vec4<f32>(0.0);
    var sig = 0.0;
    for (var k = 0u; k < c.n; k++) {
        let w = c.w[k];
        if w == 0.0 {
            continue;
        }
        let layer = slot * flut_material.param_nodes + c.param[k];
        let y = c.theta_i[k];
        let w0 = w * (1.0 - phi.t);
        let w1 = w * phi.t;
        let a0 = textureLoad(flut_table, vec2<u32>(phi.i, y), layer, 0);
        let a1 = textureLoad(flut_table, vec2<u32>(phi.i + 1u, y), layer, 0);
        acc += w0 * a0 + w1 * a1;
        let s0 = textureLoad(flut_sigma, vec2<u32>(phi.i, y), layer, 0).x;
        let s1 = textureLoad(flut_sigma, vec2<u32>(phi.i + 1u, y), layer, 0).x;
        sig += w0 * s0 + w1 * s1;
    }
    return FlutRecord(acc.xyz, clamp(acc.w - theta_i, -FLUT_HALF_PI, FLUT_HALF_PI), sig);
}

// Lut::dense_value: S multilinear over (params, θi, sin θo, φ).
fn flut_dense_value(slot: u32, c: FlutCorners, x: FlutCell, phi: FlutCell) -> vec3<f32> {
    let w00 = (1.0 - x.t) * (1.0 - phi.t);
    let w01 = (1.0 - x.t) * phi.t;
    let w10 = x.t * (1.0 - phi.t);
    let w11 = x.t * phi.t;
    var r = vec3<f32>(0.0);
    for (var k = 0u; k < c.n; k++) {
        let w = c.w[k];
        if w == 0.0 {
            continue;
        }
        let layer = (slot * flut_material.param_nodes + c.param[k]) * flut_material.theta_i.nodes
            + c.theta_i[k];
        let a = textureLoad(flut_table, vec2<u32>(phi.i, x.i), layer, 0).xyz;
        let b = textureLoad(flut_table, vec2<u32>(phi.i + 1u, x.i), layer, 0).xyz;
        let d = textureLoad(flut_table, vec2<u32>(phi.i, x.i + 1u), layer, 0).xyz;
        let e = textureLoad(flut_table, vec2<u32>(phi.i + 1u, x.i + 1u), layer, 0).xyz;
        r += w * (w00 * a + w01 * b + w10 * d + w11 * e);
    }
    if flut_material.table_grey != 0u {
        return r.xxx;
    }
    return r;
}

// S(θi → θo, φ) per lobe and in total, and the sampling pdf (Material::eval, Material::pdf).
// `params` are the parameter axes' values in axis order (pass an axis' lower end for a missing
// one; values outside an axis are clamped to it). θi outside the table is clamped to it; φ is
// wrapped and folded. Non-finite θi, θo or φ give zero.
fn flut_eval(theta_i_in: f32, theta_o_in: f32, phi_in: f32, params: vec3<f32>, lod: FlutLod)
    -> FlutEval {
    var out: FlutEval;
    if !(flut_is_finite(theta_i_in) && flut_is_finite(theta_o_in) && flut_is_finite(phi_in)) {
        return out;
    }
    var ti = clamp(theta_i_in, -FLUT_HALF_PI, FLUT_HALF_PI);
    var to = clamp(theta_o_in, -FLUT_HALF_PI, FLUT_HALF_PI);
    if flut_material.mirror != 0u && ti < 0.0 {
        ti = -ti;
        to = -to;
    }
    let c = flut_corners(params, ti);
    let phi = flut_locate(flut_material.phi, abs(flut_wrap_angle(phi_in)));
    let dense = flut_material.representation == 1u;
    var x = FlutCell(0u, 0.0);
    if dense {
        x = flut_locate_x(flut_material.theta_o, flut_sin(to));
    }
    // The blur is clamped to [0, 1000] rad (NaN → 0) as on the CPU.
    let b = flut_clamp(lod.blur, 0.0, 1e3);
    let blur2 = b * b;
    let cos_o = max(flut_cos(to), 0.0);
    var dropped = vec3<f32>(0.0);
    var kept_mean = 0.0;
    var total_weight = 0.0;
    for (var s = 0u; s < flut_material.n_slots; s++) {
        let lobe = flut_material.slot_lobe[s];
        // Per-node albedo A (rgb) and mean-channel weight Ā, interpolated.
        var albedo = vec3<f32>(0.0);
        var weight = 0.0;
        for (var k = 0u; k < c.n; k++) {
            let a = textureLoad(flut_albedo, vec2<u32>(c.theta_i[k], 0u),
                s * flut_material.param_nodes + c.param[k], 0);
            albedo += a.xyz * c.w[k];
            weight += a.w * c.w[k];
        }
        total_weight += weight;
        if (lod.lobe_mask & (1u << lobe)) == 0u {
            dropped += albedo;
            continue;
        }
        var v: vec3<f32>;
        if dense {
            v = flut_dense_value(s, c, x, phi);
            kept_mean += (v.x + v.y + v.z) / 3.0;
        } else {
            let r = flut_lobe_record(s, c, phi, ti);
            let m = flut_mc(to, cos_o, r.theta_cone, r.sigma * r.sigma + blur2);
            kept_mean += (r.n.x + r.n.y + r.n.z) * (1.0 / 3.0) * m;
            v = r.n * m;
        }
        out.lobes[lobe] = v;
        out.total += v;
    }
    out.isotropic = dropped * FLUT_INV_4PI;
    out.total += out.isotropic;
    let num = kept_mean + (dropped.x + dropped.y + dropped.z) / 3.0 * FLUT_INV_4PI;
    if total_weight > 0.0 {
        out.pdf = num / total_weight;
    }
    return out;
}

// The angles (θi, θo, φ) of world-space directions about a fiber tangent, as
// fiberlut::angles_from_world: `u` the fiber axis (root → tip), `wi` and `wo` pointing away
// from the fiber, none necessarily normalized; sin θ = u·ω/|ω|, φ the angle from wi's to wo's
// normal-plane part, signed about u (atan2(0, 0) = 0 along the axis). A zero or non-finite
// vector gives θi = NaN, which flut_eval turns into zero.
fn flut_angles(u_in: vec3<f32>, wi: vec3<f32>, wo: vec3<f32>) -> vec3<f32> {
    let nu = length(u_in);
    let ni = length(wi);
    let no = length(wo);
    if !(nu > 0.0 && ni > 0.0 && no > 0.0 && flut_is_finite(nu) && flut_is_finite(ni)
        && flut_is_finite(no)) {
        return vec3<f32>(bitcast<f32>(0x7fc00000u), 0.0, 0.0);
    }
    let u = u_in / nu;
    let sin_i = clamp(dot(u, wi) / ni, -1.0, 1.0);
    let sin_o = clamp(dot(u, wo) / no, -1.0, 1.0);
    let pi = wi - u * (sin_i * ni);
    let po = wo - u * (sin_o * no);
    let phi = atan2(dot(cross(pi, po), u), dot(pi, po));
    return vec3<f32>(asin(sin_i), asin(sin_o), phi);
}

// flut_eval for world-space directions (Material::eval_world).
fn flut_eval_world(u: vec3<f32>, wi: vec3<f32>, wo: vec3<f32>, params: vec3<f32>, lod: FlutLod)
    -> FlutEval {
    let a = flut_angles(u, wi, wo);
    return flut_eval(a.x, a.y, a.z, params, lod);
}

// ---------------------------------------------------------------------------------------
// Harness: compute entry points for tests and benchmarks (crate fiberlut-wgpu).

struct FlutPoint {
    theta_i: f32,
    theta_o: f32,
    phi: f32,
    reserved: f32,
    params: vec4<f32>,
}

struct FlutHarness {
    lobe_mask: u32,
    blur: f32,
    count: u32,
    reserved: u32,
}

@group(1) @binding(0) var<uniform> flut_harness: FlutHarness;
@group(1) @binding(1) var<storage, read> flut_points: array<FlutPoint>;
@group(1) @binding(2) var<storage, read_write> flut_results: array<vec4<f32>>;

// Six vec4 per point: lobes R, TT, TRT, Res, the residual (rgb, 0), the total (rgb, pdf).
@compute @workgroup_size(64)
fn flut_eval_all(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= flut_harness.count {
        return;
    }
    let p = flut_points[id.x];
    let e = flut_eval(p.theta_i, p.theta_o, p.phi, p.params.xyz,
        FlutLod(flut_harness.lobe_mask, flut_harness.blur));
    let o = 6u * id.x;
    for (var l = 0u; l < 4u; l++) {
        flut_results[o + l] = vec4<f32>(e.lobes[l], 0.0);
    }
    flut_results[o + 4u] = vec4<f32>(e.isotropic, 0.0);
    flut_results[o + 5u] = vec4<f32>(e.total, e.pdf);
}

// One vec4 per point: the total (rgb, pdf). Used for timing.
@compute @workgroup_size(64)
fn flut_eval_total(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= flut_harness.count {
        return;
    }
    let p = flut_points[id.x];
    let e = flut_eval(p.theta_i, p.theta_o, p.phi, p.params.xyz,
        FlutLod(flut_harness.lobe_mask, flut_harness.blur));
    flut_results[id.x] = vec4<f32>(e.total, e.pdf);
}
