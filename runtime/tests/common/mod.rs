//! Shared test helpers: analytic test closures, tables, RNG, sphere quadrature, χ².
#![allow(dead_code)]

use fiberlut::builder::{LobeNode, LutBuilder, MaterialSpec, NodePoint};
use fiberlut::format::{Dtype, Param, Provenance};
use fiberlut::{AlignedBytes, LobeMask, Material, Query, Rgb};

use std::f64::consts::{FRAC_PI_2, PI};

/// The SplitMix64 stream of `fiberlut::rng` (state = the tuple field), with the helpers the
/// tests use.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(fiberlut::rng::GAMMA);
        fiberlut::rng::mix64(self.0)
    }
    /// Uniform in [0, 1) with 24 bits.
    pub fn f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 * (1.0 / 16_777_216.0)
    }
    pub fn f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
    }
    pub fn u3(&mut self) -> [f32; 3] {
        [self.f32(), self.f32(), self.f32()]
    }
}

/// Analytic test lobes (R: the cone of a tilted specular reflection, sin θcone = −(sin θi −
/// 2 sin a (cos(φ/2) cos a cos θi + sin a sin θi)), a = −α, with Schlick Fresnel and
/// variance 2β² cos²(φ/2); TT/TRT forward/back lobes with
/// first-order tilt shifts; an isotropic-ish residual). Angles in radians.
#[derive(Clone, Copy, Debug)]
pub struct TestModel {
    pub beta: f64,
    /// Cuticle tilt α (the formula uses a = −α).
    pub alpha: f64,
    pub sigma_a: [f64; 3],
    /// Residual that tops the albedo up to 1 (white furnace; needs σa = 0).
    pub white: bool,
}

fn schlick(c: f64) -> f64 {
    let c = c.clamp(0.0, 1.0);
    0.04 + 0.96 * (1.0 - c).powi(5)
}

impl TestModel {
    pub fn narrow() -> Self {
        TestModel {
            beta: 0.03,
            alpha: 3f64.to_radians(),
            sigma_a: [0.2, 0.5, 1.2],
            white: false,
        }
    }
    pub fn rough() -> Self {
        TestModel {
            beta: 0.6,
            alpha: 3f64.to_radians(),
            sigma_a: [0.1, 0.3, 0.6],
            white: false,
        }
    }

    fn att(&self, c: usize, ti: f64, k: f64) -> f64 {
        libm::exp(-k * self.sigma_a[c] / (0.5 + 0.5 * libm::cos(ti)))
    }

    /// Per-lobe N (without the white residual), cone and v.
    fn raw(&self, ti: f64, phi: f64, beta: f64) -> [LobeNode; 4] {
        let a = -self.alpha;
        let c2 = libm::cos(phi / 2.0);
        let s = libm::sin(ti)
            - 2.0
                * libm::sin(a)
                * (c2 * libm::cos(a) * libm::cos(ti) + libm::sin(a) * libm::sin(ti));
        let f = schlick(libm::cos(ti) * c2);
        let r = LobeNode {
            n: Rgb::splat(0.25 * c2 * f),
            theta_cone: -libm::asin(s.clamp(-1.0, 1.0)),
            v: 2.0 * beta * beta * c2 * c2,
        };
        let clampc = |x: f64| x.clamp(-FRAC_PI_2, FRAC_PI_2);
        let k_tt = 1.0 / (beta * beta + 0.05);
        let g_tt = libm::exp(k_tt * (libm::cos(phi - PI) - 1.0));
        let t_i = (1.0 - schlick(libm::cos(ti))).powi(2);
        let tt = LobeNode {
            n: Rgb([0, 1, 2].map(|c| 0.35 * t_i * self.att(c, ti, 2.0) * g_tt)),
            theta_cone: clampc(-ti + 1.1 * self.alpha),
            v: 0.5 * beta * beta * (1.0 + 0.5 * libm::cos(phi)).powi(2) + 1e-4,
        };
        let g_trt = libm::exp(3.0 * (libm::cos(phi.abs() - 0.5) - 1.0));
        let trt = LobeNode {
            n: Rgb([0, 1, 2].map(|c| 0.05 * t_i * self.att(c, ti, 4.0) * g_trt)),
            theta_cone: clampc(-ti + 4.2 * self.alpha),
            v: 2.0 * beta * beta + 1e-4,
        };
        let res = LobeNode {
            n: Rgb([0, 1, 2].map(|c| 0.02 * self.att(c, ti, 6.0) / (2.0 * PI))),
            theta_cone: 0.0,
            v: 30.0,
        };
        [r, tt, trt, res]
    }

    /// The lobes at one node; `beta` overrides the model's (for a beta axis).
    pub fn lobes(&self, ti: f64, phi: f64, beta: f64) -> [LobeNode; 4] {
        let mut l = self.raw(ti, phi, beta);
        if self.white {
            // Top up with the residual so that Σ_p ∫ N_p dφ = 1 (exactly for the closure).
            // It depends on θi only: cache it per (θi, β).
            thread_local! {
                static CACHE: std::cell::RefCell<std::collections::HashMap<(u64, u64), f64>> =
                    Default::default();
            }
            let key = (ti.to_bits(), beta.to_bits());
            let sum = CACHE.with(|c| {
                *c.borrow_mut().entry(key).or_insert_with(|| {
                    let n = 4000;
                    let mut sum = 0.0;
                    for i in 0..n {
                        let p = -PI + (i as f64 + 0.5) * 2.0 * PI / n as f64;
                        let r = self.raw(ti, p, beta);
                        sum += (r[0].n.0[0] + r[1].n.0[0] + r[2].n.0[0]) * 2.0 * PI / n as f64;
                    }
                    sum
                })
            });
            l[3].n = Rgb::splat(((1.0 - sum) / (2.0 * PI)).max(0.0));
        }
        l
    }

    /// S per lobe at (θi, θo, φ) (for dense tables).
    pub fn s(&self, ti: f64, to: f64, phi: f64, beta: f64) -> [Rgb<f64>; 4] {
        self.lobes(ti, phi, beta).map(|l| {
            let m = fiberlut::longitudinal::mc(to, l.theta_cone, l.v.max(1e-10));
            l.n * m
        })
    }
}

pub fn provenance() -> Provenance {
    Provenance {
        baker: "fiberlut tests".into(),
        input_hash: "none".into(),
    }
}

/// A lobe-form table of `model` at the default resolution (f16).
pub fn lobe_table(name: &str, model: TestModel) -> AlignedBytes {
    lobe_table_res(name, model, 33)
}

/// A lobe-form table of `model` with `phi_nodes` φ nodes (f16).
pub fn lobe_table_res(name: &str, model: TestModel, phi_nodes: u32) -> AlignedBytes {
    let mut spec = MaterialSpec::new(name, "analytic-test");
    spec.phi_nodes = phi_nodes;
    spec.params = vec![
        Param::new("beta", &[model.beta]),
        Param::new("alpha", &[model.alpha]),
        Param::new("sigma_a", &model.sigma_a),
    ];
    let mut b = LutBuilder::new(provenance());
    b.add_lobe_material(&spec, |p: &NodePoint| {
        model.lobes(p.theta_i, p.phi, model.beta)
    })
    .unwrap();
    b.to_aligned().unwrap()
}

/// A lobe-form table with θi uniform in θi (linear warp) over a partial range [−1.2, 1.4]
/// (θi outside is clamped to the axis) and only R, TT.
pub fn lobe_table_linear_partial(model: TestModel) -> AlignedBytes {
    let mut spec = MaterialSpec::new("linear_partial", "analytic-test");
    spec.theta_i.warp = fiberlut::format::Warp::Linear;
    spec.theta_i.lo = -1.2;
    spec.theta_i.hi = 1.4;
    spec.theta_i.nodes = 20;
    spec.phi_nodes = 41;
    spec.lobes = LobeMask::only(fiberlut::Lobe::R).with(fiberlut::Lobe::Tt);
    let mut b = LutBuilder::new(provenance());
    b.add_lobe_material(&spec, |p: &NodePoint| {
        model.lobes(p.theta_i, p.phi, model.beta)
    })
    .unwrap();
    b.to_aligned().unwrap()
}

/// A lobe-form table with a beta axis (3 nodes over [0.03, 0.6]) and f32 storage.
pub fn lobe_table_beta_axis(model: TestModel) -> AlignedBytes {
    let mut spec = MaterialSpec::new("beta_axis", "analytic-test");
    spec.param_axes = vec![fiberlut::builder::AxisSpec::param("beta", 0.03, 0.6, 3)];
    spec.dtype = Dtype::F32;
    spec.theta_i.nodes = 24;
    let mut b = LutBuilder::new(provenance());
    b.add_lobe_material(&spec, |p: &NodePoint| {
        model.lobes(p.theta_i, p.phi, p.params[0])
    })
    .unwrap();
    b.to_aligned().unwrap()
}

/// A dense table (θi 16, θo 48, φ 25) of `model`, optionally with a 2-node beta axis.
pub fn dense_table(model: TestModel, beta_axis: bool, mirror: bool) -> AlignedBytes {
    let mut spec = MaterialSpec::new("dense", "analytic-test");
    spec.theta_i.nodes = 16;
    spec.theta_o_nodes = 48;
    spec.phi_nodes = 25;
    if mirror {
        spec.theta_i.lo = 0.0;
        spec.theta_i_mirror = true;
    }
    if beta_axis {
        spec.param_axes = vec![fiberlut::builder::AxisSpec::param("beta", 0.2, 0.6, 2)];
    }
    let mut b = LutBuilder::new(provenance());
    b.add_dense_material(&spec, |p: &NodePoint| {
        let beta = if beta_axis { p.params[0] } else { model.beta };
        model.s(p.theta_i, p.theta_o, p.phi, beta)
    })
    .unwrap();
    b.to_aligned().unwrap()
}

/// 3-point Gauss–Legendre on [−1, 1].
const GL_X: [f64; 3] = [-0.774_596_669_241_483_4, 0.0, 0.774_596_669_241_483_4];
const GL_W: [f64; 3] = [
    0.555_555_555_555_555_6,
    0.888_888_888_888_889,
    0.555_555_555_555_555_6,
];

/// θ breakpoints at one φ: a uniform grid, optional extra edges, and refinement around every
/// lobe of a lobe-form table (so lobes of any width are resolved).
fn theta_breaks(
    mat: &Material,
    q: &Query,
    ti: f32,
    phi: f32,
    step: f64,
    extra: &[f64],
) -> Vec<f64> {
    let mut e: Vec<f64> = extra.to_vec();
    let n = (PI / step).ceil() as usize;
    for i in 0..=n {
        e.push(-FRAC_PI_2 + PI * i as f64 / n as f64);
    }
    for s in mat.lobe_shapes(q, ti, phi).iter().flatten() {
        let sd = (s.v as f64).sqrt();
        if sd < 0.1 {
            for k in -96..=96 {
                let t = s.theta_cone as f64 + sd * k as f64 / 8.0;
                if t > -FRAC_PI_2 && t < FRAC_PI_2 {
                    e.push(t);
                }
            }
        }
    }
    e.retain(|t| (-FRAC_PI_2..=FRAC_PI_2).contains(t));
    e.sort_by(f64::total_cmp);
    e.dedup();
    e
}

/// φ quadrature points on [0, π] for `nbins` bins, split at the table's φ nodes.
fn phi_points(nbins: usize, phi_nodes: usize) -> Vec<(usize, f64, f64)> {
    let mut pts = Vec::new();
    let w = PI / nbins as f64;
    for b in 0..nbins {
        let (lo, hi) = (b as f64 * w, (b + 1) as f64 * w);
        let mut edges = vec![lo, hi];
        for j in 0..phi_nodes {
            let p = PI * j as f64 / (phi_nodes - 1) as f64;
            if p > lo + 1e-12 && p < hi - 1e-12 {
                edges.push(p);
            }
        }
        edges.sort_by(f64::total_cmp);
        for s in edges.windows(2) {
            let (m, h) = (0.5 * (s[0] + s[1]), 0.5 * (s[1] - s[0]));
            for i in 0..3 {
                pts.push((b, m + h * GL_X[i], h * GL_W[i]));
            }
        }
    }
    pts
}

pub fn phi_nodes(mat: &Material) -> usize {
    mat.meta().axes.last().unwrap().nodes as usize
}

/// ∫ f(θo, φ) dω over the sphere, where f is even in φ; per φ point the θo integral is
/// refined around the lobes. `f` gets (θo, φ) and returns a value.
pub fn integrate_sphere(mat: &Material, q: &Query, ti: f32, f: impl Fn(f32, f32) -> f64) -> f64 {
    let mut total = 0.0;
    for (_, phi, wphi) in phi_points(32, phi_nodes(mat)) {
        let br = theta_breaks(mat, q, ti, phi as f32, 0.01, &[]);
        let mut inner = 0.0;
        for s in br.windows(2) {
            let (m, h) = (0.5 * (s[0] + s[1]), 0.5 * (s[1] - s[0]));
            for i in 0..3 {
                let t = m + h * GL_X[i];
                inner += h * GL_W[i] * f(t as f32, phi as f32) * libm::cos(t);
            }
        }
        total += 2.0 * wphi * inner;
    }
    total
}

/// [`integrate_sphere`] of an RGB integrand, all channels in one pass.
pub fn integrate_sphere3(
    mat: &Material,
    q: &Query,
    ti: f32,
    f: impl Fn(f32, f32) -> [f32; 3],
) -> [f64; 3] {
    let mut total = [0.0; 3];
    for (_, phi, wphi) in phi_points(32, phi_nodes(mat)) {
        let br = theta_breaks(mat, q, ti, phi as f32, 0.01, &[]);
        let mut inner = [0.0; 3];
        for s in br.windows(2) {
            let (m, h) = (0.5 * (s[0] + s[1]), 0.5 * (s[1] - s[0]));
            for i in 0..3 {
                let t = m + h * GL_X[i];
                let v = f(t as f32, phi as f32);
                for c in 0..3 {
                    inner[c] += h * GL_W[i] * v[c] as f64 * libm::cos(t);
                }
            }
        }
        for c in 0..3 {
            total[c] += 2.0 * wphi * inner[c];
        }
    }
    total
}

/// Cell probabilities of `pdf` over nx bins in sin θo ∈ [−1, 1] × nphi bins in φ ∈ (−π, π].
pub fn cell_probabilities(mat: &Material, q: &Query, ti: f32, nx: usize, nphi: usize) -> Vec<f64> {
    let mut p = vec![0.0; nx * nphi];
    let half = nphi / 2;
    let x_edges: Vec<f64> = (0..=nx)
        .map(|i| libm::asin((-1.0 + 2.0 * i as f64 / nx as f64).clamp(-1.0, 1.0)))
        .collect();
    for (b, phi, wphi) in phi_points(half, phi_nodes(mat)) {
        let br = theta_breaks(mat, q, ti, phi as f32, 0.005, &x_edges);
        for s in br.windows(2) {
            let (m, h) = (0.5 * (s[0] + s[1]), 0.5 * (s[1] - s[0]));
            let xb = (((libm::sin(m) + 1.0) * 0.5 * nx as f64) as usize).min(nx - 1);
            let mut v = 0.0;
            for i in 0..3 {
                let t = m + h * GL_X[i];
                v += h * GL_W[i] * mat.pdf(q, ti, t as f32, phi as f32) as f64 * libm::cos(t);
            }
            p[xb * nphi + half + b] += wphi * v;
            p[xb * nphi + half - 1 - b] += wphi * v;
        }
    }
    p
}

/// ln Γ via libm.
fn ln_gamma(x: f64) -> f64 {
    libm::lgamma(x)
}

/// Regularized upper incomplete gamma Q(a, x) (Numerical Recipes gser/gcf).
pub fn gamma_q(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 1.0;
    }
    if x < a + 1.0 {
        let (mut sum, mut del, mut ap) = (1.0 / a, 1.0 / a, a);
        for _ in 0..100_000 {
            ap += 1.0;
            del *= x / ap;
            sum += del;
            if del.abs() < sum.abs() * 1e-15 {
                break;
            }
        }
        1.0 - sum * libm::exp(-x + a * libm::log(x) - ln_gamma(a))
    } else {
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..100_000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let del = d * c;
            h *= del;
            if (del - 1.0).abs() < 1e-15 {
                break;
            }
        }
        libm::exp(-x + a * libm::log(x) - ln_gamma(a)) * h
    }
}

/// Result of a χ² goodness-of-fit test.
#[derive(Debug)]
pub struct Chi2 {
    pub p_value: f64,
    pub chi2: f64,
    pub dof: usize,
    pub pdf_integral: f64,
    pub bad_zero_cells: usize,
}

/// pbrt's harness: pool cells with expected count < 5; samples in a zero-probability cell
/// beyond 1e-5·N fail.
pub fn chi2_test(mat: &Material, q: &Query, ti: f32, n: usize, seed: u64) -> Chi2 {
    let (nx, nphi) = (80usize, 160usize);
    let prob = cell_probabilities(mat, q, ti, nx, nphi);
    let pdf_integral: f64 = prob.iter().sum();
    let mut obs = vec![0u64; nx * nphi];
    let mut rng = Rng(seed);
    for _ in 0..n {
        if let Some(s) = mat.sample(q, ti, rng.u3()) {
            let x = (s.theta_o as f64).sin();
            let xb = (((x + 1.0) * 0.5 * nx as f64) as usize).min(nx - 1);
            let pb = (((s.phi as f64 + PI) / (2.0 * PI) * nphi as f64) as usize).min(nphi - 1);
            obs[xb * nphi + pb] += 1;
        }
    }
    let mut cells: Vec<(f64, u64)> = prob.iter().map(|p| p * n as f64).zip(obs).collect();
    cells.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut bad_zero_cells = 0;
    let (mut chi2, mut dof) = (0.0, 0usize);
    let (mut pe, mut po) = (0.0, 0u64);
    for &(e, o) in &cells {
        if e == 0.0 {
            if o as f64 > 1e-5 * n as f64 {
                bad_zero_cells += 1;
            }
            po += o;
            continue;
        }
        if e < 5.0 {
            pe += e;
            po += o;
            if pe >= 5.0 {
                chi2 += (po as f64 - pe).powi(2) / pe;
                dof += 1;
                pe = 0.0;
                po = 0;
            }
        } else {
            chi2 += (o as f64 - e).powi(2) / e;
            dof += 1;
        }
    }
    if pe > 0.0 {
        chi2 += (po as f64 - pe).powi(2) / pe;
        dof += 1;
    }
    let dof = dof.saturating_sub(1);
    Chi2 {
        p_value: gamma_q(dof as f64 / 2.0, chi2 / 2.0),
        chi2,
        dof,
        pdf_integral,
        bad_zero_cells,
    }
}

/// θi test angles: near-normal, oblique, negative, and 0.99·90°.
pub const THETA_I: [f32; 4] = [0.1, 0.7, -1.1, 0.99 * core::f32::consts::FRAC_PI_2];

pub fn all_masks() -> impl Iterator<Item = LobeMask> {
    (0u8..16).map(LobeMask)
}

/// Reassemble a `.flut` file from (possibly edited) metadata and payload with valid
/// lengths and checksums, so that only the loader's validation can reject the edit.
pub fn rebuild(meta: &fiberlut::format::Metadata, payload: &[u8]) -> Vec<u8> {
    use fiberlut::format::{ARRAY_ALIGN, ENDIAN_TAG, FORMAT_VERSION, HEADER_LEN, MAGIC};
    let md = postcard::to_allocvec(meta).expect("metadata encodes");
    let po = (HEADER_LEN + md.len()).div_ceil(ARRAY_ALIGN) * ARRAY_ALIGN;
    let mut out = MAGIC.to_vec();
    let count = meta.materials.len() as u32;
    for v in [FORMAT_VERSION, ENDIAN_TAG, HEADER_LEN as u32, count] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out.resize(HEADER_LEN, 0);
    let lengths = [HEADER_LEN, md.len(), po, payload.len()];
    for (o, v) in [
        Field::MetadataOffset,
        Field::MetadataLen,
        Field::PayloadOffset,
        Field::PayloadLen,
    ]
    .into_iter()
    .zip(lengths)
    {
        set_field(&mut out, o, v as u64);
    }
    out.extend_from_slice(&md);
    out.resize(po, 0);
    out.extend_from_slice(payload);
    rehash(&mut out);
    out
}

/// A small valid table's metadata and payload, to edit.
pub fn small_parts() -> (fiberlut::format::Metadata, Vec<u8>, Vec<u8>) {
    let mut spec = MaterialSpec::new("small", "analytic-test");
    spec.theta_i.nodes = 3;
    spec.phi_nodes = 3;
    spec.lobes = LobeMask::only(fiberlut::Lobe::R).with(fiberlut::Lobe::Tt);
    let m = TestModel::narrow();
    let mut b = LutBuilder::new(provenance());
    b.add_lobe_material(&spec, |p: &NodePoint| m.lobes(p.theta_i, p.phi, m.beta))
        .unwrap();
    let bytes = b.to_bytes().unwrap();
    let lut = fiberlut::Lut::from_bytes(AlignedBytes::copy_from(&bytes).as_bytes())
        .unwrap()
        .metadata()
        .clone();
    let payload = bytes[field(&bytes, Field::PayloadOffset)..].to_vec();
    (lut, payload, bytes)
}

/// The header's u64 fields, in file order from byte 24 (docs/format.md), which tests read
/// and forge directly: the library's reader accepts only valid headers.
#[derive(Clone, Copy, Debug)]
pub enum Field {
    MetadataOffset,
    MetadataLen,
    PayloadOffset,
    PayloadLen,
    MetadataHash,
    PayloadHash,
}

impl Field {
    /// The field's byte offset in the file.
    pub fn offset(self) -> usize {
        24 + 8 * self as usize
    }
}

/// The u64 header field `f` of the file `b`, as an index.
pub fn field(b: &[u8], f: Field) -> usize {
    let o = f.offset();
    u64::from_le_bytes(b[o..o + 8].try_into().unwrap()) as usize
}

/// Overwrite the u64 header field `f`.
pub fn set_field(b: &mut [u8], f: Field, v: u64) {
    let o = f.offset();
    b[o..o + 8].copy_from_slice(&v.to_le_bytes());
}

/// 64-bit FNV-1a of `bytes` (offset basis 0xcbf29ce484222325, prime 0x100000001b3), the
/// checksum of docs/format.md.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// Rewrite the header hash (bytes 72..80) after editing header fields.
pub fn rehash_header(b: &mut [u8]) {
    let hh = fnv1a64(&b[..72]);
    b[72..80].copy_from_slice(&hh.to_le_bytes());
}

/// Rewrite the metadata, payload and header hashes from the header's own (possibly edited)
/// offsets and lengths, clamped to the file, so that only validation can catch a mutation.
/// Files shorter than a header are left as they are.
pub fn rehash(b: &mut [u8]) {
    if b.len() < fiberlut::format::HEADER_LEN {
        return;
    }
    let mo = field(b, Field::MetadataOffset);
    let me = mo.saturating_add(field(b, Field::MetadataLen)).min(b.len());
    let po = field(b, Field::PayloadOffset).min(b.len());
    let (mh, ph) = (fnv1a64(&b[mo.min(me)..me]), fnv1a64(&b[po..]));
    set_field(b, Field::MetadataHash, mh);
    set_field(b, Field::PayloadHash, ph);
    rehash_header(b);
}
