// fiberlut.wgsl: evaluation and importance sampling of fiberlut tables on the GPU: the same
// S(θi → θo, φ), pdf and u → (θo, φ) map as `fiberlut::Material::{eval, pdf, sample}` on the
// CPU (runtime/src/lut/, docs/format.md §5).
//
// Bindings, texture layout, addressing and LOD controls: docs/engines.md. In short,
//   group 0, binding 0: FlutMaterial (uniform, 256 bytes; runtime/src/lut/gpu_layout.rs)
//   group 0, binding 1: flut_table  texture_2d_array<f32>, RGBA = (N_r, N_g, N_b, Δ) or (S_r, S_g, S_b, 0)
//   group 0, binding 2: flut_sigma  texture_2d_array<f32>, R = σ (lobe form)
//   group 0, binding 3: flut_albedo texture_2d_array<f32>, RGBA = (A_r, A_g, A_b, Ā) per node
//   group 0, binding 4: flut_cdf    texture_2d_array<f32>, R = the sampler's cumulative φ integrals
//   group 0, binding 5: flut_xcdf   texture_2d_array<f32>, R = its cumulative θo marginal (dense)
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
    // Node spacing in the warped coordinate, (w(hi) − w(lo)) / (nodes − 1); 0 for one node.
    step: f32,
    reserved0: u32,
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
    // 1: the records have one colour channel (repeated into RGB): their mean is R itself.
    grey: u32,
    reserved2: u32,
    reserved3: vec4<u32>,
}

@group(0) @binding(0) var<uniform> flut_material: FlutMaterial;
@group(0) @binding(1) var flut_table: texture_2d_array<f32>;
@group(0) @binding(2) var flut_sigma: texture_2d_array<f32>;
@group(0) @binding(3) var flut_albedo: texture_2d_array<f32>;
@group(0) @binding(4) var flut_cdf: texture_2d_array<f32>;
@group(0) @binding(5) var flut_xcdf: texture_2d_array<f32>;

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

// The elementary functions of the CPU's hot path (runtime/src/lut/fast.rs), operation for
// operation, so that the shader computes the same f32 values as the CPU wherever the GPU rounds
// each operation (no fused multiply-adds, as on lavapipe). WGSL promises sin and cos only to
// 2^-11 absolute, which would move a narrow lobe (κ = 1e4) by far more than 1e-3.

// sin x for |x| ≤ π/2: its Taylor polynomial to x¹¹ by Horner's rule (fast.rs `sin_cos`;
// within a few ulp of libm, relative accuracy near 0).
fn flut_sin(x: f32) -> f32 {
    let x2 = x * x;
    return x * (1.0 + x2 * (-1.0 / 6.0 + x2 * (1.0 / 120.0 + x2 * (-1.0 / 5040.0
        + x2 * (1.0 / 362880.0 + x2 * (-1.0 / 39916800.0))))));
}

// cos x for |x| ≤ π/2: its Taylor polynomial to x¹² (fast.rs `sin_cos`; 2e-7 absolute).
fn flut_cos(x: f32) -> f32 {
    let x2 = x * x;
    return 1.0 + x2 * (-0.5 + x2 * (1.0 / 24.0 + x2 * (-1.0 / 720.0 + x2 * (1.0 / 40320.0
        + x2 * (-1.0 / 3628800.0 + x2 * (1.0 / 479001600.0))))));
}

// e^x for x ≤ 88 (fast.rs `exp`): x = n ln 2 + r with n = round(x / ln 2), ln 2 split so that n·LN2_HI is exact, e^r by its Taylor polynomial to
// r⁷, 2ⁿ assembled in the exponent bits. About 2 ulp; 0 below −87.3.
fn flut_exp(x_in: f32) -> f32 {
    let log2_e = 1.44269504088896;
    let ln2_hi = 0.69314575;
    let ln2_lo = 1.4286068e-6;
    let in_range = x_in > -87.3;
    var x = min(x_in, 88.0);
    if !in_range {
        x = 0.0;
    }
    // round() is the CPU's add-and-subtract of 1.5·2²³ (both round half to even), which a
    // shader compiler may fold away.
    let nf = round(x * log2_e);
    let r = (x - nf * ln2_hi) - nf * ln2_lo;
    let p = 1.0 + r * (1.0 + r * (0.5 + r * (1.0 / 6.0 + r * (1.0 / 24.0 + r * (1.0 / 120.0
        + r * (1.0 / 720.0 + r * (1.0 / 5040.0)))))));
    let scale = bitcast<f32>(u32(i32(nf) + 127) << 23u);
    if in_range {
        return p * scale;
    }
    return 0.0;
}

// 1 − e^{−x} for x ≥ 0 without cancellation (fast.rs `one_minus_exp_neg`): the alternating
// Taylor series to x⁸ below 0.35, 1 − e^{−x} above.
fn flut_one_minus_exp_neg(x: f32) -> f32 {
    if x < 0.35 {
        return x * (1.0 - x * (0.5 - x * (1.0 / 6.0 - x * (1.0 / 24.0 - x * (1.0 / 120.0
            - x * (1.0 / 720.0 - x * (1.0 / 5040.0 - x * (1.0 / 40320.0))))))));
    }
    return 1.0 - flut_exp(-x);
}

// asin x for |x| ≤ 1/2 by its Taylor series to x²¹ (truncation below 3e-9 relative at the
// ends of the range).
fn flut_asin_small(x: f32) -> f32 {
    let z = x * x;
    return x * (1.0 + z * (1.0 / 6.0 + z * (3.0 / 40.0 + z * (5.0 / 112.0 + z * (35.0 / 1152.0
        + z * (63.0 / 2816.0 + z * (231.0 / 13312.0 + z * (143.0 / 10240.0
        + z * (6435.0 / 557056.0 + z * (12155.0 / 1245184.0 + z * (46189.0 / 5505024.0)))))))))));
}

// asin of a value clamped to [−1, 1] (Real::safe_asin), to about an f32 ulp: WGSL's asin has
// no precision bound of its own (Vulkan lets drivers approximate it), which could move sampled
// directions far beyond a narrow lobe. Above 1/2,
// asin x = π/2 − 2 asin √((1 − x)/2), where 1 − x is exact.
fn flut_asin(x_in: f32) -> f32 {
    let x = flut_clamp(x_in, -1.0, 1.0);
    let a = abs(x);
    if a <= 0.5 {
        return flut_asin_small(x);
    }
    let r = FLUT_HALF_PI - 2.0 * flut_asin_small(sqrt(0.5 * (1.0 - a)));
    return select(r, -r, x < 0.0);
}

// wrap_angle (docs/theory.md §4.5): x wrapped to (−π, π] by floor, no loops.
// Angles already in (−π, π] are returned unchanged, as on the CPU (the formula's two
// roundings would move them by an ulp, which near φ = π, where the R lobe narrows to a
// near-δ, changes S by 1e-3).
fn flut_wrap_angle(x: f32) -> f32 {
    if x > -FLUT_PI && x <= FLUT_PI {
        return x;
    }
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
    let k = 1.0 / flut_clamp(v, FLUT_V_MIN, FLUT_V_MAX);
    let s = flut_sin((theta_o - theta_c) * 0.5);
    let a = k * max(flut_cos(theta_c), 0.0) * cos_o;
    var norm = k;
    if k <= 9.0 {
        norm = k / flut_one_minus_exp_neg(2.0 * k);
    }
    let e = -2.0 * k * s * s;
    if a <= 3.75 {
        return norm * flut_exp(e - a) * (1.0 + flut_i0_minus_one_small(a));
    }
    return norm * flut_exp(e) * flut_sqrt_x_i0e_large(a) / sqrt(a);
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
    return vec3<f32>(flut_asin(sin_i), flut_asin(sin_o), phi);
}

// flut_eval for world-space directions (Material::eval_world).
fn flut_eval_world(u: vec3<f32>, wi: vec3<f32>, wo: vec3<f32>, params: vec3<f32>, lod: FlutLod)
    -> FlutEval {
    let a = flut_angles(u, wi, wo);
    return flut_eval(a.x, a.y, a.z, params, lod);
}

// flut_eval's pdf alone (Material::pdf): the density per steradian of flut_sample.
fn flut_pdf(theta_i: f32, theta_o: f32, phi: f32, params: vec3<f32>, lod: FlutLod) -> f32 {
    return flut_eval(theta_i, theta_o, phi, params, lod).pdf;
}

// ---------------------------------------------------------------------------------------
// Importance sampling (Material::sample; the mixture construction of runtime/src/lut/mod.rs):
// pick (lobe p, outer node k) with probability w_k Ā_{p,k} / Σ, draw |φ| from the node's
// piecewise-linear N̄ (lobe form) or sin θo then |φ| from its piecewise-bilinear S̄ (dense
// form) by the CDF tables flut_cdf/flut_xcdf, θo from M_c at the interpolated cone (lobe form),
// and evaluate there. Every step is the CPU's, operation for operation.

// The uniform numbers are clamped to [2⁻²⁴, 1 − 2⁻²⁴] (runtime/src/lut/mod.rs U_LO, U_HI).
const FLUT_U_LO: f32 = 5.9604645e-8;
const FLUT_U_HI: f32 = 0.99999994;

// A sampled direction. `lobe` is the sampled lobe's index (0 R, 1 TT, 2 TRT, 3 Res), or 4 for
// the isotropic residual of dropped LOD lobes. `valid` is false where Material::sample returns
// None: zero albedo under the LOD, non-finite input, or zero density at the sample.
struct FlutSample {
    theta_o: f32,
    phi: f32,
    lobe: u32,
    valid: bool,
    pdf: f32,
    value: vec3<f32>,
    // value / pdf: the interpolated albedo for every sample of a lobe-form table.
    weight: vec3<f32>,
}

// The mean colour channel of a texel (the sampler's N̄ or S̄); grey records are read as R.
fn flut_mean(t: vec4<f32>) -> f32 {
    if flut_material.grey != 0u || flut_material.table_grey != 0u {
        return t.x;
    }
    return (t.x + t.y + t.z) * (1.0 / 3.0);
}

// One piecewise-linear distribution on nodes j = 0 … n − 1 of spacing h, read from the
// textures (distrib.rs PiecewiseLinear1D): kind 0, the lobe form's φ row (texels (j, row) of
// `layer`); kind 1, the dense form's θo marginal (flut_xcdf; its node values are the rows'
// φ integrals); kind 2, the dense form's φ row blended between sin θo rows `row` and
// `row + 1` with weight t.
struct FlutDist {
    kind: u32,
    layer: u32,
    row: u32,
    t: f32,
    n: u32,
    h: f32,
}

fn flut_dist_cum(d: FlutDist, j: u32) -> f32 {
    if d.kind == 1u {
        return textureLoad(flut_xcdf, vec2<u32>(j, 0u), d.layer, 0).x;
    }
    let a = textureLoad(flut_cdf, vec2<u32>(j, d.row), d.layer, 0).x;
    if d.kind == 0u {
        return a;
    }
    let b = textureLoad(flut_cdf, vec2<u32>(j, d.row + 1u), d.layer, 0).x;
    return (1.0 - d.t) * a + d.t * b;
}

fn flut_dist_f(d: FlutDist, j: u32) -> f32 {
    if d.kind == 1u {
        // The row integral ∫ S̄(x_j, φ) dφ: the last entry of row j's φ CDF.
        return textureLoad(flut_cdf, vec2<u32>(flut_material.phi.nodes - 1u, j), d.layer, 0).x;
    }
    let a = flut_mean(textureLoad(flut_table, vec2<u32>(j, d.row), d.layer, 0));
    if d.kind == 0u {
        return a;
    }
    let b = flut_mean(textureLoad(flut_table, vec2<u32>(j, d.row + 1u), d.layer, 0));
    return (1.0 - d.t) * a + d.t * b;
}

// distrib.rs search: the segment i ∈ [0, n − 2] with positive mass holding `goal`, and
// the position of `goal` inside it.
fn flut_search(d: FlutDist, goal: f32) -> FlutCell {
    var lo = 0u;
    var hi = d.n - 1u;
    while hi - lo > 1u {
        let mid = (lo + hi) / 2u;
        if flut_dist_cum(d, mid) <= goal {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    var i = lo;
    while i > 0u && flut_dist_cum(d, i + 1u) <= flut_dist_cum(d, i) {
        i -= 1u;
    }
    let a = flut_dist_cum(d, i);
    let b = flut_dist_cum(d, i + 1u);
    var u = 0.5;
    if b > a {
        u = flut_clamp((goal - a) / (b - a), 0.0, 1.0);
    }
    return FlutCell(i, u);
}

// distrib.rs Linear::sample: the root t ∈ [0, 1] of a t + (b − a) t²/2 = u (a + b)/2, as
// t = u(a + b) / (a + √((1 − u)a² + u b²)).
fn flut_linear_sample(a: f32, b: f32, u: f32) -> f32 {
    if a == b || !(a + b > 0.0) {
        return u;
    }
    let d = a + sqrt(max(a * a * (1.0 - u) + b * b * u, 0.0));
    if !(d > 0.0) {
        return u;
    }
    return flut_clamp(u * (a + b) / d, 0.0, 1.0);
}

// PiecewiseLinear1D::sample: the segment by the CDF, then the linear density inside it;
// x = (j + t) h.
fn flut_dist_sample(d: FlutDist, u: f32) -> f32 {
    let c = flut_search(d, u * flut_dist_cum(d, d.n - 1u));
    let t = flut_linear_sample(flut_dist_f(d, c.i), flut_dist_f(d, c.i + 1u), c.t);
    return (f32(c.i) + t) * d.h;
}

// ln(1 + x) for |x| ≤ 1/2 as 2 atanh z, z = x/(2 + x), by the atanh series to z¹⁹
// (fast.rs `log1p_small`).
fn flut_log1p_small(x: f32) -> f32 {
    let z = x / (2.0 + x);
    let z2 = z * z;
    return 2.0 * z * (1.0 + z2 * (1.0 / 3.0 + z2 * (1.0 / 5.0 + z2 * (1.0 / 7.0
        + z2 * (1.0 / 9.0 + z2 * (1.0 / 11.0 + z2 * (1.0 / 13.0 + z2 * (1.0 / 15.0
        + z2 * (1.0 / 17.0 + z2 * (1.0 / 19.0))))))))));
}

// ln(1 + x) for x ≥ −1 (fast.rs `log1p`, operation for operation): the series for |x| ≤ 1/2;
// elsewhere y = 1 + x split into 2^e·m, m ∈ [√½, √2), from its bits, ln y = e ln 2 +
// ln(1 + (m − 1)); −∞ at x = −1. WGSL's log is only promised to 2⁻²¹ absolute near 1, which for
// the tiny arguments of a wide cone (x ≈ −1e-5 at v = 10⁵) is a 5% error.
fn flut_log1p(x: f32) -> f32 {
    if abs(x) <= 0.5 {
        return flut_log1p_small(x);
    }
    let y = 1.0 + x;
    if !(y > 0.0) {
        return bitcast<f32>(0xff800000u);
    }
    let bits = bitcast<u32>(y);
    var e = i32((bits >> 23u) & 0xffu) - 127;
    var m = bitcast<f32>((bits & 0x007fffffu) | (127u << 23u));
    if m > 1.41421356237310 {
        m = m * 0.5;
        e = e + 1;
    }
    return f32(e) * 0.693147180559945 + flut_log1p_small(m - 1.0);
}


// lobe.rs sample_cone: θo drawn from M_c(· | θc, v) exactly. The angle ψ to the cone axis from
// w = 1 − cos ψ = −v ln(1 + (1 − u₁)(e^{−2/v} − 1)), the rotation ρ = πu₂, and θo from its
// distance d to the nearer pole, formed without cancellation (θo = ±(π/2 − 2 asin √(d/2))).
fn flut_sample_cone(theta_c_in: f32, v_in: f32, u1_in: f32, u2: f32) -> f32 {
    let v = flut_clamp(v_in, FLUT_V_MIN, FLUT_V_MAX);
    let u1 = flut_clamp(u1_in, 0.0, 1.0);
    let inner = flut_log1p(-(1.0 - u1) * flut_one_minus_exp_neg(2.0 / v));
    let w = flut_clamp(-v * inner, 0.0, 2.0);
    let sin_psi = sqrt(max(w * (2.0 - w), 0.0));
    let theta_c = flut_clamp(theta_c_in, -FLUT_HALF_PI, FLUT_HALF_PI);
    let s_c = flut_sin(theta_c);
    let c_c = flut_cos(theta_c);
    let cos_rho = flut_sin(FLUT_HALF_PI - FLUT_PI * flut_clamp(u2, 0.0, 1.0));
    let t = sin_psi * cos_rho * max(c_c, 0.0);
    let g_n = flut_sin(0.25 * FLUT_PI - 0.5 * theta_c);
    let g_s = flut_sin(0.25 * FLUT_PI + 0.5 * theta_c);
    let to_north = 2.0 * g_n * g_n + w * s_c - t;
    let to_south = 2.0 * g_s * g_s - w * s_c + t;
    var d = to_south;
    var sign = -1.0;
    if to_north <= to_south {
        d = to_north;
        sign = 1.0;
    }
    let half = sqrt(max(0.5 * flut_clamp(d, 0.0, 1.0), 0.0));
    return sign * (FLUT_HALF_PI - 2.0 * flut_asin(half));
}

// Texture layer of (slot s, corner k) in flut_table/flut_cdf: the lobe form's layer (the row
// is the corner's θi node), or the dense form's (slot, parameter node, θi node) layer.
fn flut_node_layer(s: u32, c: FlutCorners, k: u32) -> u32 {
    let layer = s * flut_material.param_nodes + c.param[k];
    if flut_material.representation == 1u {
        return layer * flut_material.theta_i.nodes + c.theta_i[k];
    }
    return layer;
}

// Ā_{s,k}, the mean-channel albedo of slot s at corner k: the mixture weight before w_k.
fn flut_node_weight(s: u32, c: FlutCorners, k: u32) -> f32 {
    return textureLoad(flut_albedo, vec2<u32>(c.theta_i[k], 0u),
        s * flut_material.param_nodes + c.param[k], 0).w;
}

// The sampler's mixture components: weights and ids (slot << 8 | corner, or 0xffff for the
// residual), at most 4 slots × 16 corners + 1. (In a struct, so that every shading language
// naga writes zero-initializes it; glslang's HLSL front end refuses a bare array cast.)
struct FlutMixture {
    w: array<f32, 65>,
    id: array<u32, 65>,
}

// Σ_k w_k Ā_{s,k}: slot s's mean-channel albedo at the query (Material::slot_weight).
fn flut_slot_weight(s: u32, c: FlutCorners) -> f32 {
    var w = 0.0;
    for (var k = 0u; k < c.n; k++) {
        w += flut_node_weight(s, c, k) * c.w[k];
    }
    return w;
}

fn flut_rescaled(offset: f32, w: f32) -> f32 {
    return flut_clamp(offset / w, FLUT_U_LO, FLUT_U_HI);
}

// Draw (θo, φ) with density ∝ the mean channel of S (Material::sample): `u` three independent
// uniform numbers in [0, 1). The value, pdf and weight are flut_eval's at the sample.
fn flut_sample(theta_i_in: f32, params: vec3<f32>, u_in: vec3<f32>, lod: FlutLod) -> FlutSample {
    var out: FlutSample;
    out.valid = false;
    if !(flut_is_finite(theta_i_in) && flut_is_finite(u_in.x) && flut_is_finite(u_in.y)
        && flut_is_finite(u_in.z)) {
        return out;
    }
    let u = vec3<f32>(flut_clamp(u_in.x, FLUT_U_LO, FLUT_U_HI),
        flut_clamp(u_in.y, FLUT_U_LO, FLUT_U_HI), flut_clamp(u_in.z, FLUT_U_LO, FLUT_U_HI));
    var ti = clamp(theta_i_in, -FLUT_HALF_PI, FLUT_HALF_PI);
    let flip = flut_material.mirror != 0u && ti < 0.0;
    if flip {
        ti = -ti;
    }
    let c = flut_corners(params, ti);
    // The mixture components (Material::choose): kept (slot, corner) pairs with weight
    // w_k Ā_{s,k}, then the isotropic residual of the dropped slots (component id 0xffff),
    // visited in ascending order of weight so that the rescaled u₀ keeps its precision.
    var mix: FlutMixture;
    var n = 0u;
    var dropped = 0.0;
    for (var s = 0u; s < flut_material.n_slots; s++) {
        if (lod.lobe_mask & (1u << flut_material.slot_lobe[s])) == 0u {
            dropped += flut_slot_weight(s, c);
            continue;
        }
        for (var k = 0u; k < c.n; k++) {
            let wk = c.w[k] * flut_node_weight(s, c, k);
            if wk > 0.0 {
                mix.w[n] = wk;
                mix.id[n] = (s << 8u) | k;
                n++;
            }
        }
    }
    if dropped > 0.0 {
        mix.w[n] = dropped;
        mix.id[n] = 0xffffu;
        n++;
    }
    if n == 0u {
        return out;
    }
    // Stable insertion sort by weight.
    for (var i = 1u; i < n; i++) {
        let wi = mix.w[i];
        let ii = mix.id[i];
        var j = i;
        while j > 0u && mix.w[j - 1u] > wi {
            mix.w[j] = mix.w[j - 1u];
            mix.id[j] = mix.id[j - 1u];
            j--;
        }
        mix.w[j] = wi;
        mix.id[j] = ii;
    }
    var all = 0.0;
    for (var i = 0u; i < n; i++) {
        all += mix.w[i];
    }
    let goal = u.x * all;
    var acc = 0.0;
    var chosen = mix.id[n - 1u];
    var ur = flut_rescaled(goal - acc, mix.w[n - 1u]);
    for (var i = 0u; i < n; i++) {
        // The last component also takes what rounding leaves above the sum.
        if goal < acc + mix.w[i] || i + 1u == n {
            chosen = mix.id[i];
            ur = flut_rescaled(goal - acc, mix.w[i]);
            break;
        }
        acc += mix.w[i];
    }
    let found = chosen != 0xffffu;
    let cs = chosen >> 8u;
    let ck = chosen & 0xffu;
    var to = 0.0;
    var phi = 0.0;
    if !found {
        // Isotropic residual: uniform on the sphere.
        to = flut_asin(2.0 * u.y - 1.0);
        phi = FLUT_PI * (2.0 * u.z - 1.0);
        out.lobe = 4u;
    } else {
        let layer = flut_node_layer(cs, c, ck);
        var phi_abs = 0.0;
        var sign_u = u.z;
        if flut_material.representation == 1u {
            // sin θo from the marginal, then |φ| from the blended conditional rows.
            let nx = flut_material.theta_o.nodes;
            let marginal = FlutDist(1u, layer, 0u, 0.0, nx, flut_material.theta_o.step);
            let ci = flut_search(marginal, ur * flut_dist_cum(marginal, nx - 1u));
            let tx = flut_linear_sample(flut_dist_f(marginal, ci.i), flut_dist_f(marginal, ci.i + 1u),
                ci.t);
            let x = flut_material.theta_o.x0 + (f32(ci.i) + tx) * flut_material.theta_o.step;
            let row = FlutDist(2u, layer, ci.i, tx, flut_material.phi.nodes, flut_material.phi.step);
            let y = flut_dist_sample(row, u.y);
            phi_abs = flut_clamp(y, 0.0, FLUT_PI);
            to = flut_asin(flut_clamp(x, -1.0, 1.0));
        } else {
            // |φ| from the node's N̄ row, then θo from M_c at the interpolated cone; the
            // lobe-choice number's halves give the sign and, rescaled, the cone radius.
            let row = FlutDist(0u, layer, c.theta_i[ck], 0.0, flut_material.phi.nodes,
                flut_material.phi.step);
            phi_abs = flut_clamp(flut_dist_sample(row, u.y), 0.0, FLUT_PI);
            let pc = flut_locate(flut_material.phi, phi_abs);
            let r = flut_lobe_record(cs, c, pc, ti);
            let b = flut_clamp(lod.blur, 0.0, 1e3);
            var u_rad = 2.0 * ur - 1.0;
            if ur < 0.5 {
                u_rad = 2.0 * ur;
            }
            to = flut_sample_cone(r.theta_cone, r.sigma * r.sigma + b * b, u_rad, u.z);
            sign_u = ur;
        }
        phi = phi_abs;
        if sign_u < 0.5 {
            phi = -phi_abs;
        }
        out.lobe = flut_material.slot_lobe[cs];
    }
    if flip {
        to = -to;
    }
    let e = flut_eval(theta_i_in, to, phi, params, lod);
    if !(e.pdf > 0.0) || !flut_is_finite(e.pdf) {
        return out;
    }
    out.valid = true;
    out.theta_o = to;
    out.phi = flut_wrap_angle(phi);
    out.pdf = e.pdf;
    out.value = e.total;
    out.weight = e.total * (1.0 / e.pdf);
    return out;
}

// A sampled world-space direction (Material::sample_world): the unit ωo and the sample.
struct FlutWorldSample {
    wo: vec3<f32>,
    sample: FlutSample,
}

// flut_sample for a world-space `wi` about the fiber tangent `u_in` (neither necessarily
// normalized; wi points away from the fiber): ωo = cos θo (cos φ a + sin φ b) + sin θo u, with
// a the unit normal-plane part of wi and b = u × a. `sample.valid` is false for a zero or
// non-finite vector.
fn flut_sample_world(u_in: vec3<f32>, wi: vec3<f32>, params: vec3<f32>, rnd: vec3<f32>,
    lod: FlutLod) -> FlutWorldSample {
    var out: FlutWorldSample;
    out.sample.valid = false;
    let nu = length(u_in);
    let ni = length(wi);
    if !(nu > 0.0 && ni > 0.0 && flut_is_finite(nu) && flut_is_finite(ni)) {
        return out;
    }
    let uu = u_in / nu;
    let sin_i = clamp(dot(uu, wi) / ni, -1.0, 1.0);
    var a = wi - uu * (sin_i * ni);
    let na = length(a);
    if na > 1e-12 * ni {
        a = a / na;
    } else {
        // ωi along the axis: any normal direction (φ is undefined there).
        var t = vec3<f32>(0.0, 1.0, 0.0);
        if abs(uu.x) < 0.9 {
            t = vec3<f32>(1.0, 0.0, 0.0);
        }
        a = normalize(t - uu * dot(t, uu));
    }
    let b = cross(uu, a);
    out.sample = flut_sample(flut_asin(sin_i), params, rnd, lod);
    if !out.sample.valid {
        return out;
    }
    // θo ∈ [−π/2, π/2] and φ ∈ (−π, π]: cos φ and sin φ from the half angle's polynomials.
    let st = flut_sin(out.sample.theta_o);
    let ct = flut_cos(out.sample.theta_o);
    let h = 0.5 * out.sample.phi;
    let sh = flut_sin(h);
    let chh = flut_cos(h);
    let sp = 2.0 * sh * chh;
    let cp = chh * chh - sh * sh;
    out.wo = ct * (cp * a + sp * b) + st * uu;
    return out;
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

// Three vec4 per point, reading (θi, u₀, u₁, u₂) from the point's first four words:
// (θo, φ, pdf, lobe), (value rgb, 1 if valid else 0), (weight rgb, 0).
@compute @workgroup_size(64)
fn flut_sample_all(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= flut_harness.count {
        return;
    }
    let p = flut_points[id.x];
    let s = flut_sample(p.theta_i, p.params.xyz, vec3<f32>(p.theta_o, p.phi, p.reserved),
        FlutLod(flut_harness.lobe_mask, flut_harness.blur));
    let o = 3u * id.x;
    flut_results[o] = vec4<f32>(s.theta_o, s.phi, s.pdf, f32(s.lobe));
    flut_results[o + 1u] = vec4<f32>(s.value, select(0.0, 1.0, s.valid));
    flut_results[o + 2u] = vec4<f32>(s.weight, 0.0);
}

// flut_sample_world for the tangent u = +z, ωi = the point's params.xyz and (u₀, u₁, u₂) from
// (theta_o, phi, reserved), on a material without parameter axes: three vec4 per point,
// (ωo, pdf), (weight rgb, 1 if valid else 0), (θo, φ, 0, 0).
@compute @workgroup_size(64)
fn flut_sample_world_all(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= flut_harness.count {
        return;
    }
    let p = flut_points[id.x];
    let w = flut_sample_world(vec3<f32>(0.0, 0.0, 1.0), p.params.xyz, vec3<f32>(0.0),
        vec3<f32>(p.theta_o, p.phi, p.reserved), FlutLod(flut_harness.lobe_mask, flut_harness.blur));
    let o = 3u * id.x;
    flut_results[o] = vec4<f32>(w.wo, w.sample.pdf);
    flut_results[o + 1u] = vec4<f32>(w.sample.weight, select(0.0, 1.0, w.sample.valid));
    flut_results[o + 2u] = vec4<f32>(w.sample.theta_o, w.sample.phi, 0.0, 0.0);
}
