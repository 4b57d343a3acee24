//! Loaded tables: zero-copy views, evaluation, exact importance sampling and LOD
//! (docs/runtime.md).
//!
//! # Interpolation, and why sampling is exact
//!
//! Call the *outer* axes the extra parameter axes and θi, and let w_k(θi, params) be the
//! multilinear weights of the (at most 16) surrounding outer nodes k. Every representation
//! interpolates S as a **mixture** of node functions,
//!
//!   S_p(θi, θo, φ) = Σ_k w_k · S_{p,k}(θo, φ),
//!
//! except that the lobe form interpolates the longitudinal parameters (θcone, σ = √v) rather
//! than values: S_p = N_p(θi, φ) · M_c(θo | θcone_p(θi, φ), v_p(θi, φ)) with N_p = Σ_k w_k
//! N_{p,k}(φ) (piecewise linear in φ) and θcone, σ multilinear in (outer axes, φ). Because
//! M_c is normalized for every (θcone, v), the albedo of lobe p is exactly
//! Σ_k w_k A_{p,k}, A_{p,k} = ∫_{−π}^{π} N_{p,k} dφ, so the sampler
//!
//! 1. picks (p, k) with probability w_k Ā_{p,k} / Σ (Ā = mean over RGB),
//! 2. draws |φ| from the piecewise-linear N̄_{p,k} exactly, and its sign with probability ½,
//! 3. draws θo from M_c(· | θcone_p(θi, φ), v_p(θi, φ)) exactly ([`crate::longitudinal::sample`]),
//!
//! has density Σ_p N̄_p M_c / Σ_p Ā_p = S̄ / Ā per steradian: the same S that `eval` returns,
//! so value/pdf equals the interpolated albedo for every sample. The dense form samples the
//! piecewise-bilinear S̄_{p,k}(sin θo, φ) of the chosen node exactly (marginal in sin θo, which
//! is piecewise linear, then the conditional in φ, also piecewise linear).

use alloc::vec::Vec;

use half::f16;

use crate::conventions::{wrap_angle, Lobe, LobeMask, Rgb};
use crate::format::{
    AxisRole, Dtype, Header, LoadError, MaterialMeta, Metadata, Representation, Warp,
    MAX_MATERIALS, MAX_NODES, MAX_PARAM_AXES,
};
use crate::longitudinal;
use crate::real::Real;

/// The GPU texture layout of a material (docs/engines.md).
pub mod gpu_layout;

const PI: f32 = core::f32::consts::PI;
const HALF_PI: f32 = core::f32::consts::FRAC_PI_2;
const INV_4PI: f32 = 1.0 / (4.0 * core::f32::consts::PI);
/// Bounds of the stored lobe width σ = √v (the builder writes √v with v clamped to
/// [V_MIN, SIGMA_MAX²]; 0 is accepted, M_c clamps v to V_MIN).
const SIGMA_RANGE: (f32, f32) = (0.0, crate::format::SIGMA_MAX as f32);
const MAX_CORNERS: usize = 1 << (MAX_PARAM_AXES + 1);

/// Level of detail: which lobes to keep and how much to widen them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lod {
    /// Lobes evaluated and sampled as stored. The albedo of every other stored lobe is folded
    /// into an isotropic residual A/(4π), so ∫ S dωo is unchanged.
    pub lobes: LobeMask,
    /// Extra longitudinal width, radians: every lobe's variance becomes v + blur² (lobe form;
    /// albedo is unchanged because M_c is normalized for every v). Ignored by dense tables,
    /// which store values rather than widths.
    pub blur: f32,
}

impl Lod {
    /// Every lobe, no blur.
    pub const FULL: Lod = Lod {
        lobes: LobeMask::ALL,
        blur: 0.0,
    };
}

impl Default for Lod {
    fn default() -> Self {
        Lod::FULL
    }
}

/// Where in a material's parameter space, and at which LOD, to evaluate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Query<'p> {
    /// Values of the extra parameter axes, in axis order. Missing or non-finite values mean
    /// the axis' lower end; values outside an axis are clamped to it; extra values are ignored.
    pub params: &'p [f32],
    pub lod: Lod,
}

impl Query<'static> {
    /// No parameters, full LOD.
    pub const FULL: Query<'static> = Query {
        params: &[],
        lod: Lod::FULL,
    };
}

impl Default for Query<'static> {
    fn default() -> Self {
        Query::FULL
    }
}

/// S at one configuration (1/sr), per lobe and in total.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Eval {
    /// Indexed by [`Lobe::index`]; zero for lobes not stored or not in the LOD mask.
    pub lobes: [Rgb; 4],
    /// The isotropic residual that carries the albedo of the lobes the LOD drops.
    pub isotropic: Rgb,
    /// Sum of `lobes` and `isotropic`.
    pub total: Rgb,
}

/// Directional albedo ∫ S dωo at one θi.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Albedo {
    /// Indexed by [`Lobe::index`]; zero for lobes not stored or not in the LOD mask.
    pub lobes: [Rgb; 4],
    /// Albedo of the dropped lobes (carried by the isotropic residual).
    pub isotropic: Rgb,
    /// Total; the same for every LOD.
    pub total: Rgb,
}

/// One importance sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Outgoing longitudinal angle, radians.
    pub theta_o: f32,
    /// Relative azimuth in (−π, π], radians.
    pub phi: f32,
    /// The lobe that produced the sample; `None` for the isotropic LOD residual.
    pub lobe: Option<Lobe>,
    /// Density per steradian (the value [`Material::pdf`] returns there).
    pub pdf: f32,
    /// S at the sample (all kept lobes plus the residual), 1/sr.
    pub value: Rgb,
    /// value / pdf; its channel mean equals the mean of [`Albedo::total`].
    pub weight: Rgb,
}

/// One lobe's interpolated parameters at (θi, φ): S = n · M_c(θo | theta_cone, v).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LobeShape {
    /// N (RGB), per radian of φ.
    pub n: Rgb,
    /// Cone angle, radians.
    pub theta_cone: f32,
    /// Variance of M_c, radians².
    pub v: f32,
}

/// A sample with its world-space direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorldSample {
    /// Unit outgoing direction.
    pub wo: [f32; 3],
    pub sample: Sample,
}

#[derive(Clone, Copy, Debug)]
enum Data<'a> {
    F16(&'a [f16]),
    F32(&'a [f32]),
}

impl Data<'_> {
    #[inline(always)]
    fn get(&self, i: usize) -> f32 {
        match self {
            Data::F16(s) => s[i].to_f32(),
            Data::F32(s) => s[i],
        }
    }
    fn len(&self) -> usize {
        match self {
            Data::F16(s) => s.len(),
            Data::F32(s) => s.len(),
        }
    }
}

/// A uniform grid in warped coordinates.
#[derive(Clone, Copy, Debug)]
struct Grid {
    warp: Warp,
    x0: f32,
    n: usize,
    /// (n − 1) / (x1 − x0), 0 when n = 1.
    scale: f32,
    /// (x1 − x0) / (n − 1), 0 when n = 1.
    step: f32,
    lo: f32,
    hi: f32,
}

impl Grid {
    fn new(warp: Warp, lo: f64, hi: f64, n: u32) -> Grid {
        let w = |v: f64| match warp {
            Warp::Linear => v,
            Warp::Sin => libm::sin(v),
        };
        let (x0, x1) = (w(lo), w(hi));
        let n = n as usize;
        let (scale, step) = if n > 1 && x1 > x0 {
            (
                ((n - 1) as f64 / (x1 - x0)) as f32,
                ((x1 - x0) / (n - 1) as f64) as f32,
            )
        } else {
            (0.0, 0.0)
        };
        Grid {
            warp,
            x0: x0 as f32,
            n,
            scale,
            step,
            lo: lo as f32,
            hi: hi as f32,
        }
    }

    #[inline]
    fn warped(&self, v: f32) -> f32 {
        match self.warp {
            Warp::Linear => v,
            Warp::Sin => v.sin(),
        }
    }

    /// Cell index i ∈ [0, n − 2] and fraction t ∈ [0, 1] of warped coordinate x (clamped).
    #[inline]
    fn locate_x(&self, x: f32) -> (usize, f32) {
        if self.n < 2 {
            return (0, 0.0);
        }
        let s = ((x - self.x0) * self.scale).clamp_to(0.0, (self.n - 1) as f32);
        let i = (s as usize).min(self.n - 2);
        (i, (s - i as f32).clamp_to(0.0, 1.0))
    }

    #[inline]
    fn locate(&self, v: f32) -> (usize, f32) {
        let v = v.clamp_to(self.lo, self.hi);
        self.locate_x(self.warped(v))
    }
}

/// Multilinear weights over the outer (params…, θi) nodes.
#[derive(Clone, Copy, Debug)]
struct Corners {
    idx: [u32; MAX_CORNERS],
    w: [f32; MAX_CORNERS],
    n: usize,
    /// The θi the weights were computed for (after the mirror fold): lobe-form cones are
    /// stored relative to −θi and restored with it.
    theta_i: f32,
}

/// A query reduced to table coordinates.
#[derive(Clone, Copy, Debug)]
struct Point {
    corners: Corners,
    /// θo after the mirror fold (lobe form), sin θo cell (dense form).
    theta_o: f32,
    xi: usize,
    xt: f32,
    /// φ cell and fraction over [0, π].
    pj: usize,
    pt: f32,
}

/// One material of a loaded table.
#[derive(Clone, Debug)]
pub struct Material<'a> {
    meta: MaterialMeta,
    repr: Representation,
    data: Data<'a>,
    /// Stored lobes, in slot order.
    slot_lobe: [Lobe; 4],
    n_slots: usize,
    outer: [Grid; MAX_PARAM_AXES + 1],
    n_outer_axes: usize,
    n_outer: usize,
    theta_o: Grid,
    phi: Grid,
    mirror: bool,
    /// Colour channels per record (1 grey, 3 RGB) and values per record.
    nc: usize,
    rec_len: usize,
    /// RGB albedo per (slot, outer node).
    node_albedo: Vec<Rgb>,
    /// Mean-channel albedo per (slot, outer node): the mixture weights of the sampler.
    node_weight: Vec<f32>,
    /// Lobe form: cumulative ∫₀^φj N̄ dφ per (slot, outer, j). Dense form: per (slot, outer,
    /// sin θo node i, j) cumulative ∫₀^φj S̄(x_i, φ) dφ.
    cdf: Vec<f32>,
    /// Dense form: cumulative ∫ over sin θo cells of the row integrals, per (slot, outer, i).
    xcdf: Vec<f32>,
}

/// A loaded `.flut` file: metadata plus in-place views of its arrays.
#[derive(Clone, Debug)]
pub struct Lut<'a> {
    metadata: Metadata,
    materials: Vec<Material<'a>>,
    file_len: usize,
}

#[inline]
fn mean3(a: f32, b: f32, c: f32) -> f32 {
    (a + b + c) * (1.0 / 3.0)
}

/// M_c(θo | θc, v) in f32 with one exp: the same formula and I₀ polynomials as
/// [`longitudinal::mc`] (A&S 9.8.1/9.8.2), written in linear rather than log form,
///   M_c = κ / (1 − e^{−2κ}) · e^{−2κ sin²((θo − θc)/2)} · e^{−a} I₀(a),  a = κ cos θc cos θo,
/// with the normalization's correction dropped where it is below f32 resolution (κ > 9).
#[inline]
fn mc_fast(theta_o: f32, cos_o: f32, theta_c: f32, v: f32) -> f32 {
    let v = v.clamp_to(longitudinal::V_MIN as f32, longitudinal::V_MAX as f32);
    let k = 1.0 / v;
    let s = ((theta_o - theta_c) * 0.5).sin();
    let a = k * theta_c.cos().max(0.0) * cos_o;
    let norm = if k > 9.0 {
        k
    } else {
        k / (-(-2.0 * k).exp_m1())
    };
    let e = -2.0 * k * s * s;
    if a <= 3.75 {
        norm * (e - a).exp() * (1.0 + crate::bessel::i0_minus_one_small_f32(a))
    } else {
        norm * e.exp() * crate::bessel::sqrt_x_i0e_large_f32(a) / a.sqrt()
    }
}

/// Invert the CDF of the density ∝ (1 − t)a + tb on [0, 1] (a, b ≥ 0).
#[inline]
fn sample_linear(u: f32, a: f32, b: f32) -> f32 {
    if a == b || !(a + b > 0.0) {
        return u;
    }
    let d = a + (a * a * (1.0 - u) + b * b * u).safe_sqrt();
    if !(d > 0.0) {
        return u;
    }
    (u * (a + b) / d).clamp_to(0.0, 1.0)
}

/// Find the segment i ∈ [0, n − 2] of a cumulative table cum(0) = 0 ≤ … ≤ cum(n − 1) that
/// holds `target`, with positive mass, and the position of `target` inside it in [0, 1].
#[inline]
fn search(n: usize, cum: impl Fn(usize) -> f32, target: f32) -> (usize, f32) {
    let (mut lo, mut hi) = (0usize, n - 1);
    while hi - lo > 1 {
        let mid = (lo + hi) / 2;
        if cum(mid) <= target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let mut i = lo;
    while i > 0 && cum(i + 1) <= cum(i) {
        i -= 1;
    }
    let (a, b) = (cum(i), cum(i + 1));
    let u = if b > a {
        ((target - a) / (b - a)).clamp_to(0.0, 1.0)
    } else {
        0.5
    };
    (i, u)
}

/// Bounds of the uniform numbers the sampler uses (see [`Material::sample`]).
const U_LO: f32 = f32::EPSILON / 2.0;
const U_HI: f32 = 1.0 - f32::EPSILON / 2.0;

/// The lobe-choice number rescaled to the chosen component, `offset / w`, kept in
/// [U_LO, U_HI] like the input numbers: at u₀ = 1 − 2⁻²⁴ the quotient rounded to 1.0 and put a
/// dense sample at θo = 90°, where S = 0, so `sample` returned None (found by
/// baker/tests/properties.rs).
#[inline]
fn rescaled(offset: f32, w: f32) -> f32 {
    (offset / w).clamp_to(U_LO, U_HI)
}

fn invalid(material: usize, what: &'static str) -> LoadError {
    LoadError::Invalid { material, what }
}

impl<'a> Lut<'a> {
    /// Load a `.flut` file from memory without copying its arrays.
    ///
    /// Checks the header, the three checksums, the metadata schema, every length, offset,
    /// count and stored value, and builds the small derived sampling tables (per-node albedos
    /// and CDFs, at most about 0.7× the payload size). The buffer must be aligned for the
    /// arrays' element type (4 bytes suffice); otherwise the error is
    /// [`LoadError::Misaligned`] — use [`crate::include_flut!`] or copy into
    /// [`crate::AlignedBytes`].
    pub fn from_bytes(bytes: &'a [u8]) -> Result<Lut<'a>, LoadError> {
        let h = Header::parse(bytes)?;
        // Header::parse checked offsets and lengths against bytes.len().
        let md = &bytes[h.metadata_offset as usize..(h.metadata_offset + h.metadata_len) as usize];
        let payload = &bytes[h.payload_offset as usize..];
        let pad = &bytes[(h.metadata_offset + h.metadata_len) as usize..h.payload_offset as usize];
        if pad.iter().any(|&b| b != 0) {
            return Err(LoadError::BadHeader(
                "padding between metadata and payload is not zero",
            ));
        }
        let computed = crate::format::fnv1a64(md);
        if computed != h.metadata_hash {
            return Err(LoadError::Checksum {
                part: "metadata",
                stored: h.metadata_hash,
                computed,
            });
        }
        let computed = crate::format::fnv1a64(payload);
        if computed != h.payload_hash {
            return Err(LoadError::Checksum {
                part: "payload",
                stored: h.payload_hash,
                computed,
            });
        }
        let (metadata, rest): (Metadata, &[u8]) =
            postcard::take_from_bytes(md).map_err(LoadError::Metadata)?;
        if !rest.is_empty() {
            return Err(LoadError::BadHeader(
                "metadata length exceeds the encoded metadata",
            ));
        }
        if metadata.materials.len() != h.material_count as usize {
            return Err(LoadError::BadHeader(
                "material count differs from the metadata's",
            ));
        }
        if metadata.materials.is_empty() || metadata.materials.len() > MAX_MATERIALS {
            return Err(LoadError::Invalid {
                material: 0,
                what: "the file must hold 1 to 4096 materials",
            });
        }
        let mut materials = Vec::with_capacity(metadata.materials.len());
        for (m, meta) in metadata.materials.iter().enumerate() {
            materials.push(Material::load(m, meta, payload)?);
        }
        Ok(Lut {
            metadata,
            materials,
            file_len: bytes.len(),
        })
    }

    pub fn metadata(&self) -> &Metadata {
        &self.metadata
    }

    pub fn materials(&self) -> &[Material<'a>] {
        &self.materials
    }

    /// The first material with this name.
    pub fn material(&self, name: &str) -> Option<&Material<'a>> {
        self.materials.iter().find(|m| m.meta.name == name)
    }

    /// Size of the file in bytes.
    pub fn file_len(&self) -> usize {
        self.file_len
    }
}

impl<'a> Material<'a> {
    fn load(m: usize, meta: &MaterialMeta, payload: &'a [u8]) -> Result<Material<'a>, LoadError> {
        let repr = meta.representation;
        // Lobes.
        if meta.lobes.is_empty() || meta.lobes.len() > 4 {
            return Err(invalid(m, "a material must store 1 to 4 lobes"));
        }
        let mut slot_lobe = [Lobe::R; 4];
        for (s, &l) in meta.lobes.iter().enumerate() {
            if l >= 4 || (s > 0 && l <= meta.lobes[s - 1]) {
                return Err(invalid(
                    m,
                    "lobe list must be strictly increasing indices < 4",
                ));
            }
            slot_lobe[s] = Lobe::from_segments(l as u32);
        }
        let n_slots = meta.lobes.len();
        // Axes: params…, theta_i, [theta_o,] phi.
        let n_fixed = match repr {
            Representation::Lobe => 2,
            Representation::Dense => 3,
        };
        if meta.axes.len() < n_fixed || meta.axes.len() > n_fixed + MAX_PARAM_AXES {
            return Err(invalid(m, "wrong number of axes"));
        }
        let n_params = meta.axes.len() - n_fixed;
        let hp = core::f64::consts::FRAC_PI_2;
        let tol = 1e-9;
        let mut outer = [Grid::new(Warp::Linear, 0.0, 0.0, 1); MAX_PARAM_AXES + 1];
        let nc = meta.color_channels as usize;
        if nc != 1 && nc != 3 {
            return Err(invalid(m, "color_channels must be 1 or 3"));
        }
        let rec_len = repr.record_len(nc);
        let mut count: usize = n_slots * rec_len;
        for (a, ax) in meta.axes.iter().enumerate() {
            let expect = if a < n_params {
                AxisRole::Param
            } else {
                [AxisRole::ThetaI, AxisRole::ThetaO, AxisRole::Phi][if repr == Representation::Lobe
                    && a == n_params + 1
                {
                    2
                } else {
                    a - n_params
                }]
            };
            if ax.role != expect {
                return Err(invalid(
                    m,
                    "axes must be ordered params…, theta_i, [theta_o,] phi",
                ));
            }
            if !(ax.lo.is_finite() && ax.hi.is_finite()) {
                return Err(invalid(m, "axis bounds must be finite"));
            }
            let min_nodes = if ax.role == AxisRole::Param { 1 } else { 2 };
            if ax.nodes < min_nodes || ax.nodes > MAX_NODES {
                return Err(invalid(m, "axis node count out of range"));
            }
            if ax.nodes > 1 && !(ax.lo < ax.hi) || ax.lo > ax.hi {
                return Err(invalid(m, "axis needs lo < hi"));
            }
            match ax.role {
                AxisRole::Param => {
                    if ax.warp != Warp::Linear {
                        return Err(invalid(m, "parameter axes must be linear"));
                    }
                }
                AxisRole::ThetaI => {
                    if ax.lo < -hp - tol || ax.hi > hp + tol {
                        return Err(invalid(m, "theta_i axis must lie in [-pi/2, pi/2]"));
                    }
                    if meta.theta_i_mirror && ax.lo < -tol {
                        return Err(invalid(
                            m,
                            "a mirrored theta_i axis must start at 0 or above",
                        ));
                    }
                }
                AxisRole::ThetaO => {
                    if ax.warp != Warp::Sin || (ax.lo + hp).abs() > tol || (ax.hi - hp).abs() > tol
                    {
                        return Err(invalid(
                            m,
                            "theta_o axis must be uniform in sin over [-pi/2, pi/2]",
                        ));
                    }
                }
                AxisRole::Phi => {
                    if ax.warp != Warp::Linear
                        || ax.lo.abs() > tol
                        || (ax.hi - core::f64::consts::PI).abs() > tol
                    {
                        return Err(invalid(m, "phi axis must be linear over [0, pi]"));
                    }
                }
            }
            count = count
                .checked_mul(ax.nodes as usize)
                .ok_or(invalid(m, "table size overflows"))?;
            let g = Grid::new(ax.warp, ax.lo, ax.hi, ax.nodes);
            if a <= n_params {
                outer[a] = g;
            }
        }
        let n_outer_axes = n_params + 1;
        let n_outer: usize = outer[..n_outer_axes].iter().map(|g| g.n).product();
        let phi_ax = meta.axes.last().ok_or(invalid(m, "no axes"))?;
        let phi = Grid::new(phi_ax.warp, phi_ax.lo, phi_ax.hi, phi_ax.nodes);
        let theta_o = if repr == Representation::Dense {
            let ax = &meta.axes[n_params + 1];
            Grid::new(ax.warp, ax.lo, ax.hi, ax.nodes)
        } else {
            Grid::new(Warp::Sin, -hp, hp, 2)
        };
        // Array.
        let arr = meta.array;
        if arr.len != count as u64 {
            return Err(invalid(m, "array length does not match the axes and lobes"));
        }
        if arr.offset % 64 != 0 {
            return Err(invalid(m, "array offset is not a multiple of 64"));
        }
        let nbytes = arr
            .len
            .checked_mul(arr.dtype.size() as u64)
            .ok_or(invalid(m, "array size overflows"))?;
        let end = arr
            .offset
            .checked_add(nbytes)
            .ok_or(invalid(m, "array end overflows"))?;
        if end > payload.len() as u64 {
            return Err(invalid(m, "array extends past the payload"));
        }
        let raw = &payload[arr.offset as usize..end as usize];
        let misaligned = LoadError::Misaligned {
            material: m,
            required: arr.dtype.size(),
        };
        let data = match arr.dtype {
            Dtype::F16 => {
                Data::F16(bytemuck::try_cast_slice::<u8, f16>(raw).map_err(|_| misaligned)?)
            }
            Dtype::F32 => {
                Data::F32(bytemuck::try_cast_slice::<u8, f32>(raw).map_err(|_| misaligned)?)
            }
        };
        // Values.
        for i in 0..data.len() {
            let v = data.get(i);
            // Channel index in the lobe record's layout N…, Δ, σ (3, 4 for RGB records).
            let c = match repr {
                Representation::Lobe => {
                    let c = i % rec_len;
                    if c < nc {
                        0
                    } else {
                        c + 3 - nc
                    }
                }
                Representation::Dense => 0,
            };
            let bad = |what| LoadError::BadValue {
                material: m,
                index: i,
                value: v,
                what,
            };
            if !v.is_finite() {
                return Err(bad("value is not finite"));
            }
            if c < 3 && v < 0.0 {
                return Err(bad("negative scattering value"));
            }
            if c == 3 && v.abs() > PI + 1e-3 {
                return Err(bad("cone offset theta_cone + theta_i outside [-pi, pi]"));
            }
            if c == 4 && !(SIGMA_RANGE.0..=SIGMA_RANGE.1).contains(&v) {
                return Err(bad("lobe width sigma outside [0, 1000]"));
            }
        }
        let mut mat = Material {
            meta: meta.clone(),
            repr,
            data,
            slot_lobe,
            n_slots,
            outer,
            n_outer_axes,
            n_outer,
            theta_o,
            phi,
            mirror: meta.theta_i_mirror,
            nc,
            rec_len,
            node_albedo: Vec::new(),
            node_weight: Vec::new(),
            cdf: Vec::new(),
            xcdf: Vec::new(),
        };
        mat.derive();
        // Absurd but finite values (e.g. f32 near its maximum) could overflow the integrals.
        let finite = mat.node_weight.iter().all(|w| w.is_finite())
            && mat.node_albedo.iter().all(|a| a.is_finite())
            && mat.cdf.iter().chain(&mat.xcdf).all(|c| c.is_finite());
        if !finite {
            return Err(invalid(m, "table integrals overflow f32"));
        }
        Ok(mat)
    }

    /// Per-node albedos and CDFs, from exactly the values eval reads.
    fn derive(&mut self) {
        let nphi = self.phi.n;
        let h = self.phi.step;
        let nsk = self.n_slots * self.n_outer;
        self.node_albedo = Vec::with_capacity(nsk);
        self.node_weight = Vec::with_capacity(nsk);
        match self.repr {
            Representation::Lobe => {
                self.cdf = Vec::with_capacity(nsk * nphi);
                for sk in 0..nsk {
                    let rec = |j: usize| (sk * nphi + j) * self.rec_len;
                    let mut acc = [0.0f32; 3];
                    let mut cum = 0.0f32;
                    self.cdf.push(0.0);
                    for j in 0..nphi - 1 {
                        let (a, b) = (rec(j), rec(j + 1));
                        for (c, acc_c) in acc.iter_mut().enumerate() {
                            *acc_c += 0.5 * h * (self.color_at(a, c) + self.color_at(b, c));
                        }
                        let ma = self.mean_at(a);
                        let mb = self.mean_at(b);
                        cum += 0.5 * h * (ma + mb);
                        self.cdf.push(cum);
                    }
                    self.node_albedo
                        .push(Rgb([2.0 * acc[0], 2.0 * acc[1], 2.0 * acc[2]]));
                    self.node_weight.push(2.0 * cum);
                }
            }
            Representation::Dense => {
                let nx = self.theta_o.n;
                let dx = self.theta_o.step;
                self.cdf = Vec::with_capacity(nsk * nx * nphi);
                self.xcdf = Vec::with_capacity(nsk * nx);
                for sk in 0..nsk {
                    let rec = |i: usize, j: usize| ((sk * nx + i) * nphi + j) * self.rec_len;
                    let mut acc = [0.0f32; 3];
                    let mut xcum = 0.0f32;
                    let mut prev_row = 0.0f32;
                    for i in 0..nx {
                        let mut cum = 0.0f32;
                        let mut racc = [0.0f32; 3];
                        self.cdf.push(0.0);
                        for j in 0..nphi - 1 {
                            let (a, b) = (rec(i, j), rec(i, j + 1));
                            for (c, r) in racc.iter_mut().enumerate() {
                                *r += 0.5 * h * (self.color_at(a, c) + self.color_at(b, c));
                            }
                            cum += 0.5 * h * (self.mean_at(a) + self.mean_at(b));
                            self.cdf.push(cum);
                        }
                        // Trapezoid in sin θo over the rows (exact for bilinear patches).
                        let wx = if i == 0 || i == nx - 1 { 0.5 * dx } else { dx };
                        for c in 0..3 {
                            acc[c] += wx * racc[c];
                        }
                        if i > 0 {
                            xcum += 0.5 * dx * (prev_row + cum);
                        }
                        self.xcdf.push(xcum);
                        prev_row = cum;
                    }
                    self.node_albedo
                        .push(Rgb([2.0 * acc[0], 2.0 * acc[1], 2.0 * acc[2]]));
                    self.node_weight.push(2.0 * xcum);
                }
            }
        }
    }

    /// Colour channel c (0..3) of the record starting at r (grey records repeat their one
    /// channel).
    #[inline(always)]
    fn color_at(&self, r: usize, c: usize) -> f32 {
        self.data.get(if self.nc == 3 { r + c } else { r })
    }

    #[inline(always)]
    fn mean_at(&self, r: usize) -> f32 {
        if self.nc == 1 {
            return self.data.get(r);
        }
        mean3(self.data.get(r), self.data.get(r + 1), self.data.get(r + 2))
    }

    /// The material's metadata (name, model, parameters, axes, lobes, array).
    pub fn meta(&self) -> &MaterialMeta {
        &self.meta
    }

    pub fn name(&self) -> &str {
        &self.meta.name
    }

    pub fn representation(&self) -> Representation {
        self.repr
    }

    /// The stored lobes.
    pub fn lobes(&self) -> LobeMask {
        let mut m = LobeMask::NONE;
        for &l in &self.slot_lobe[..self.n_slots] {
            m = m.with(l);
        }
        m
    }

    /// The material's stored array, element by element in file order (widened to f32, which
    /// is exact for f16), for exporters that re-emit the very values of the file.
    pub fn stored_values(&self) -> impl Iterator<Item = f32> + '_ {
        (0..self.data.len()).map(|i| self.data.get(i))
    }

    /// Bytes of this material's array in the file.
    pub fn table_bytes(&self) -> usize {
        self.meta.array.len as usize * self.meta.array.dtype.size()
    }

    fn corners(&self, params: &[f32], theta_i: f32) -> Corners {
        let mut c = Corners {
            idx: [0; MAX_CORNERS],
            w: [0.0; MAX_CORNERS],
            n: 1,
            theta_i,
        };
        c.w[0] = 1.0;
        for a in 0..self.n_outer_axes {
            let g = &self.outer[a];
            let v = if a + 1 == self.n_outer_axes {
                theta_i
            } else {
                params.get(a).copied().unwrap_or(g.lo)
            };
            let (i, t) = g.locate(v);
            let n = g.n as u32;
            if g.n == 1 {
                continue;
            }
            let m = c.n;
            for k in 0..m {
                let base = c.idx[k] * n + i as u32;
                let w = c.w[k];
                c.idx[k] = base;
                c.w[k] = w * (1.0 - t);
                c.idx[m + k] = base + 1;
                c.w[m + k] = w * t;
            }
            c.n = 2 * m;
        }
        // Single-node axes contribute index 0: idx stays correct because n = 1.
        c
    }

    /// Sanitize and fold a query; `None` for non-finite input.
    #[inline]
    fn point(&self, q: &Query, theta_i: f32, theta_o: f32, phi: f32) -> Option<Point> {
        if !(theta_i.is_finite() && theta_o.is_finite() && phi.is_finite()) {
            return None;
        }
        let (mut ti, mut to) = (
            theta_i.clamp_to(-HALF_PI, HALF_PI),
            theta_o.clamp_to(-HALF_PI, HALF_PI),
        );
        if self.mirror && ti < 0.0 {
            ti = -ti;
            to = -to;
        }
        let corners = self.corners(q.params, ti);
        let (pj, pt) = self.phi.locate(wrap_angle(phi).abs());
        let (xi, xt) = if self.repr == Representation::Dense {
            self.theta_o.locate_x(to.sin())
        } else {
            (0, 0.0)
        };
        Some(Point {
            corners,
            theta_o: to,
            xi,
            xt,
            pj,
            pt,
        })
    }

    /// Interpolated (N rgb, θcone, σ) of lobe-form slot s at the point's φ.
    #[inline]
    fn lobe_record(&self, s: usize, c: &Corners, pj: usize, pt: f32) -> [f32; 5] {
        let nphi = self.phi.n;
        let (nc, rl) = (self.nc, self.rec_len);
        // Stored channel feeding each output channel N_r, N_g, N_b, Δ, σ.
        let src = if nc == 3 {
            [0, 1, 2, 3, 4]
        } else {
            [0, 0, 0, 1, 2]
        };
        let mut r = [0.0f32; 5];
        for k in 0..c.n {
            let w = c.w[k];
            if w == 0.0 {
                continue;
            }
            let base = ((s * self.n_outer + c.idx[k] as usize) * nphi + pj) * rl;
            let (w0, w1) = (w * (1.0 - pt), w * pt);
            for (ch, rc) in r.iter_mut().enumerate() {
                if nc == 1 && (ch == 1 || ch == 2) {
                    continue;
                }
                *rc += w0 * self.data.get(base + src[ch]) + w1 * self.data.get(base + rl + src[ch]);
            }
        }
        if nc == 1 {
            r[1] = r[0];
            r[2] = r[0];
        }
        // Channel 3 holds θcone + θi_node (the cone's offset from the specular cone −θi,
        // small for every lobe, so f16 keeps it precise); interpolating it and subtracting θi
        // interpolates the cone itself linearly in θi.
        r[3] = (r[3] - c.theta_i).clamp_to(-HALF_PI, HALF_PI);
        r
    }

    #[inline]
    fn dense_value(&self, s: usize, p: &Point) -> Rgb {
        let (nx, nphi) = (self.theta_o.n, self.phi.n);
        let c = &p.corners;
        let mut r = [0.0f32; 3];
        let w00 = (1.0 - p.xt) * (1.0 - p.pt);
        let w01 = (1.0 - p.xt) * p.pt;
        let w10 = p.xt * (1.0 - p.pt);
        let w11 = p.xt * p.pt;
        for k in 0..c.n {
            let w = c.w[k];
            if w == 0.0 {
                continue;
            }
            let rl = self.rec_len;
            let b0 = (((s * self.n_outer + c.idx[k] as usize) * nx + p.xi) * nphi + p.pj) * rl;
            let b1 = b0 + nphi * rl;
            for (ch, rc) in r.iter_mut().enumerate().take(self.nc) {
                *rc += w
                    * (w00 * self.data.get(b0 + ch)
                        + w01 * self.data.get(b0 + rl + ch)
                        + w10 * self.data.get(b1 + ch)
                        + w11 * self.data.get(b1 + rl + ch));
            }
        }
        if self.nc == 1 {
            r[1] = r[0];
            r[2] = r[0];
        }
        Rgb(r)
    }

    #[inline]
    fn slot_albedo(&self, s: usize, c: &Corners) -> Rgb {
        let mut a = Rgb::zero();
        for k in 0..c.n {
            if c.w[k] != 0.0 {
                a += self.node_albedo[s * self.n_outer + c.idx[k] as usize] * c.w[k];
            }
        }
        a
    }

    #[inline]
    fn slot_weight(&self, s: usize, c: &Corners) -> f32 {
        let mut a = 0.0;
        for k in 0..c.n {
            a += self.node_weight[s * self.n_outer + c.idx[k] as usize] * c.w[k];
        }
        a
    }

    /// S and the sampling density at a point.
    fn eval_point(&self, lod: &Lod, p: &Point) -> (Eval, f32) {
        let mut e = Eval::default();
        let mut dropped = Rgb::zero();
        let mut kept_mean = 0.0f32;
        let mut total_weight = 0.0f32;
        let blur2 = {
            let b = lod.blur.clamp_to(0.0, 1e3);
            b * b
        };
        let cos_o = p.theta_o.cos().max(0.0);
        for s in 0..self.n_slots {
            let lobe = self.slot_lobe[s];
            total_weight += self.slot_weight(s, &p.corners);
            if !lod.lobes.contains(lobe) {
                dropped += self.slot_albedo(s, &p.corners);
                continue;
            }
            let v = match self.repr {
                Representation::Lobe => {
                    let r = self.lobe_record(s, &p.corners, p.pj, p.pt);
                    let var = r[4] * r[4] + blur2;
                    let m = mc_fast(p.theta_o, cos_o, r[3], var);
                    kept_mean += mean3(r[0], r[1], r[2]) * m;
                    Rgb([r[0] * m, r[1] * m, r[2] * m])
                }
                Representation::Dense => {
                    let v = self.dense_value(s, p);
                    kept_mean += v.mean();
                    v
                }
            };
            e.lobes[lobe.index()] = v;
            e.total += v;
        }
        e.isotropic = dropped * INV_4PI;
        e.total += e.isotropic;
        let num = kept_mean + dropped.mean() * INV_4PI;
        let pdf = if total_weight > 0.0 {
            num / total_weight
        } else {
            0.0
        };
        (e, pdf)
    }

    /// S(θi → θo, φ) per lobe and in total (1/sr). Angles in radians; φ is wrapped and
    /// folded (S is even in φ). θi outside the table's range is clamped to it. Non-finite
    /// input gives zero.
    pub fn eval(&self, q: &Query, theta_i: f32, theta_o: f32, phi: f32) -> Eval {
        match self.point(q, theta_i, theta_o, phi) {
            Some(p) => self.eval_point(&q.lod, &p).0,
            None => Eval::default(),
        }
    }

    /// The density per steradian with which [`Material::sample`] produces (θo, φ):
    /// mean-channel S / mean-channel albedo.
    pub fn pdf(&self, q: &Query, theta_i: f32, theta_o: f32, phi: f32) -> f32 {
        match self.point(q, theta_i, theta_o, phi) {
            Some(p) => self.eval_point(&q.lod, &p).1,
            None => 0.0,
        }
    }

    /// Directional albedo ∫ S dωo at θi (exact for the interpolated table).
    pub fn albedo(&self, q: &Query, theta_i: f32) -> Albedo {
        let mut a = Albedo::default();
        let Some(p) = self.point(q, theta_i, 0.0, 0.0) else {
            return a;
        };
        for s in 0..self.n_slots {
            let lobe = self.slot_lobe[s];
            let v = self.slot_albedo(s, &p.corners);
            if q.lod.lobes.contains(lobe) {
                a.lobes[lobe.index()] = v;
            } else {
                a.isotropic += v;
            }
            a.total += v;
        }
        a
    }

    /// Draw ωo with density ∝ the mean channel of S. `u` are three independent uniform
    /// numbers in [0, 1). `None` when the albedo (under the LOD) is zero or the input is not
    /// finite.
    pub fn sample(&self, q: &Query, theta_i: f32, u: [f32; 3]) -> Option<Sample> {
        if !theta_i.is_finite() || !u.iter().all(|x| x.is_finite()) {
            return None;
        }
        // u is clamped to [2⁻²⁴, 1 − 2⁻²⁴]. The top end keeps every inverse CDF inside its
        // last interval. The bottom end: u = 0 exactly (probability 2⁻²⁴ per number from a
        // 24-bit generator) put the sample at the very edge of a component's support, where
        // the density can be exactly zero (the far pole of a narrow M_c, φ = 0 of a lobe
        // that vanishes there, θo = ±90° of a dense table), and `sample` then returned None
        // although the albedo is positive (found by baker/tests/properties.rs). Moving
        // [0, 2⁻²⁴) to 2⁻²⁴ changes the sampled distribution by at most 2⁻²⁴ in measure.
        let u = u.map(|x| x.clamp_to(U_LO, U_HI));
        let mut ti = theta_i.clamp_to(-HALF_PI, HALF_PI);
        let flip = self.mirror && ti < 0.0;
        if flip {
            ti = -ti;
        }
        let c = self.corners(q.params, ti);
        let lod = &q.lod;
        // Mixture weights: kept (slot, node) pairs, then the isotropic residual.
        let mut total = 0.0f32;
        let mut dropped = 0.0f32;
        for s in 0..self.n_slots {
            let w = self.slot_weight(s, &c);
            if lod.lobes.contains(self.slot_lobe[s]) {
                total += w;
            } else {
                dropped += w;
            }
        }
        let all = total + dropped;
        if !(all > 0.0) {
            return None;
        }
        let target = u[0] * all;
        let mut acc = 0.0f32;
        let mut choice: Option<(usize, usize, f32)> = None;
        let mut last: Option<(usize, usize, f32, f32)> = None;
        'outer: for s in 0..self.n_slots {
            if !lod.lobes.contains(self.slot_lobe[s]) {
                continue;
            }
            for k in 0..c.n {
                let w = c.w[k] * self.node_weight[s * self.n_outer + c.idx[k] as usize];
                if !(w > 0.0) {
                    continue;
                }
                if target < acc + w {
                    choice = Some((s, c.idx[k] as usize, rescaled(target - acc, w)));
                    break 'outer;
                }
                last = Some((s, c.idx[k] as usize, acc, w));
                acc += w;
            }
        }
        if choice.is_none() && !(dropped > 0.0) {
            // Rounding at the top end: take the last positive component.
            if let Some((s, k, a, w)) = last {
                choice = Some((s, k, rescaled(target - a, w)));
            }
        }
        let (mut to, phi, lobe) = match choice {
            None => {
                // Isotropic residual: uniform on the sphere.
                let x = 2.0 * u[1] - 1.0;
                (x.safe_asin(), PI * (2.0 * u[2] - 1.0), None)
            }
            Some((s, k, ur)) => {
                let sk = s * self.n_outer + k;
                let (phi_abs, to) = match self.repr {
                    Representation::Lobe => self.sample_lobe(sk, s, &c, ur, u[1], u[2], lod),
                    Representation::Dense => self.sample_dense(sk, ur, u[1]),
                };
                let sign_u = if self.repr == Representation::Lobe {
                    // sample_lobe consumed ur's low part; the sign comes from it too.
                    ur
                } else {
                    u[2]
                };
                let phi = if sign_u < 0.5 { -phi_abs } else { phi_abs };
                (to, phi, Some(self.slot_lobe[s]))
            }
        };
        if flip {
            to = -to;
        }
        let p = self.point(q, theta_i, to, phi)?;
        let (e, pdf) = self.eval_point(lod, &p);
        if !(pdf > 0.0) || !pdf.is_finite() {
            return None;
        }
        Some(Sample {
            theta_o: to,
            phi: wrap_angle(phi),
            lobe,
            pdf,
            value: e.total,
            weight: e.total * (1.0 / pdf),
        })
    }

    /// Lobe form: |φ| from the node's piecewise-linear N̄, θo from M_c at the interpolated
    /// (θcone, v). `ur` ∈ [0, 1) is the rescaled lobe-choice number: its half selects the
    /// sign (by the caller) and its rescaled rest drives the vMF radius.
    #[allow(clippy::too_many_arguments)]
    fn sample_lobe(
        &self,
        sk: usize,
        s: usize,
        c: &Corners,
        ur: f32,
        u1: f32,
        u2: f32,
        lod: &Lod,
    ) -> (f32, f32) {
        let nphi = self.phi.n;
        let cdf = &self.cdf[sk * nphi..(sk + 1) * nphi];
        let (j, uj) = search(nphi, |i| cdf[i], u1 * cdf[nphi - 1]);
        let a = self.mean_at((sk * nphi + j) * self.rec_len);
        let b = self.mean_at((sk * nphi + j + 1) * self.rec_len);
        let t = sample_linear(uj, a, b);
        let phi_abs = ((j as f32 + t) * self.phi.step).clamp_to(0.0, PI);
        let (pj, pt) = self.phi.locate(phi_abs);
        let r = self.lobe_record(s, c, pj, pt);
        let b2 = lod.blur.clamp_to(0.0, 1e3);
        let var = r[4] * r[4] + b2 * b2;
        let u_rad = if ur < 0.5 { 2.0 * ur } else { 2.0 * ur - 1.0 };
        let to = longitudinal::sample(r[3], var, u_rad, u2);
        (phi_abs, to)
    }

    /// Dense form: sin θo from the piecewise-linear marginal, then |φ| from the conditional.
    fn sample_dense(&self, sk: usize, ux: f32, uphi: f32) -> (f32, f32) {
        let (nx, nphi) = (self.theta_o.n, self.phi.n);
        let xcdf = &self.xcdf[sk * nx..(sk + 1) * nx];
        let (i, ui) = search(nx, |i| xcdf[i], ux * xcdf[nx - 1]);
        let rows = &self.cdf[sk * nx * nphi..(sk + 1) * nx * nphi];
        let (r0, r1) = (
            &rows[i * nphi..(i + 1) * nphi],
            &rows[(i + 1) * nphi..(i + 2) * nphi],
        );
        let tx = sample_linear(ui, r0[nphi - 1], r1[nphi - 1]);
        let x = (self.theta_o.x0 + (i as f32 + tx) * self.theta_o.step).clamp_to(-1.0, 1.0);
        let cum = |j: usize| (1.0 - tx) * r0[j] + tx * r1[j];
        let (j, uj) = search(nphi, cum, uphi * cum(nphi - 1));
        let rec = |ii: usize, jj: usize| ((sk * nx + ii) * nphi + jj) * self.rec_len;
        let a = (1.0 - tx) * self.mean_at(rec(i, j)) + tx * self.mean_at(rec(i + 1, j));
        let b = (1.0 - tx) * self.mean_at(rec(i, j + 1)) + tx * self.mean_at(rec(i + 1, j + 1));
        let t = sample_linear(uj, a, b);
        let phi_abs = ((j as f32 + t) * self.phi.step).clamp_to(0.0, PI);
        (phi_abs, x.safe_asin())
    }

    /// Interpolated lobe parameters at (θi, φ) (lobe form; `None` for lobes that are not
    /// stored or not in the LOD mask, and for every lobe of a dense table). `v` includes the
    /// LOD blur. S_p = n · M_c(θo | theta_cone, v).
    pub fn lobe_shapes(&self, q: &Query, theta_i: f32, phi: f32) -> [Option<LobeShape>; 4] {
        let mut out = [None; 4];
        if self.repr != Representation::Lobe {
            return out;
        }
        let Some(p) = self.point(q, theta_i, 0.0, phi) else {
            return out;
        };
        let flip = self.mirror && theta_i < 0.0;
        let b = q.lod.blur.clamp_to(0.0, 1e3);
        for s in 0..self.n_slots {
            let lobe = self.slot_lobe[s];
            if !q.lod.lobes.contains(lobe) {
                continue;
            }
            let r = self.lobe_record(s, &p.corners, p.pj, p.pt);
            out[lobe.index()] = Some(LobeShape {
                n: Rgb([r[0], r[1], r[2]]),
                theta_cone: if flip { -r[3] } else { r[3] },
                v: r[4] * r[4] + b * b,
            });
        }
        out
    }

    /// [`Material::eval`] for world-space directions: fiber tangent `u` (root → tip), `wi`
    /// and `wo` pointing away from the fiber (need not be normalized). `None` when a vector
    /// is zero or not finite.
    pub fn eval_world(&self, q: &Query, u: [f32; 3], wi: [f32; 3], wo: [f32; 3]) -> Option<Eval> {
        let a = crate::conventions::angles_from_world(u, wi, wo)?;
        Some(self.eval(q, a.theta_i, a.theta_o, a.phi))
    }

    /// [`Material::pdf`] for world-space directions.
    pub fn pdf_world(&self, q: &Query, u: [f32; 3], wi: [f32; 3], wo: [f32; 3]) -> Option<f32> {
        let a = crate::conventions::angles_from_world(u, wi, wo)?;
        Some(self.pdf(q, a.theta_i, a.theta_o, a.phi))
    }

    /// [`Material::sample`] for a world-space `wi` about tangent `u`; returns the unit ωo.
    pub fn sample_world(
        &self,
        q: &Query,
        u: [f32; 3],
        wi: [f32; 3],
        rnd: [f32; 3],
    ) -> Option<WorldSample> {
        let dot = |a: [f32; 3], b: [f32; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        let nu = dot(u, u).sqrt();
        let ni = dot(wi, wi).sqrt();
        if !(nu > 0.0 && ni > 0.0 && nu.is_finite() && ni.is_finite()) {
            return None;
        }
        let uu = u.map(|x| x / nu);
        let sin_i = (dot(uu, wi) / ni).clamp_to(-1.0, 1.0);
        let mut a = [
            wi[0] - uu[0] * sin_i * ni,
            wi[1] - uu[1] * sin_i * ni,
            wi[2] - uu[2] * sin_i * ni,
        ];
        let na = dot(a, a).sqrt();
        if na > 1e-12 * ni {
            a = a.map(|x| x / na);
        } else {
            // ωi along the axis: any normal direction (φ is undefined there).
            let t = if uu[0].abs() < 0.9 {
                [1.0, 0.0, 0.0]
            } else {
                [0.0, 1.0, 0.0]
            };
            let d = dot(t, uu);
            let p = [t[0] - d * uu[0], t[1] - d * uu[1], t[2] - d * uu[2]];
            let np = dot(p, p).sqrt();
            a = p.map(|x| x / np);
        }
        let b = [
            uu[1] * a[2] - uu[2] * a[1],
            uu[2] * a[0] - uu[0] * a[2],
            uu[0] * a[1] - uu[1] * a[0],
        ];
        let s = self.sample(q, sin_i.asin(), rnd)?;
        let (st, ct) = s.theta_o.sin_cos();
        let (sp, cp) = s.phi.sin_cos();
        let wo = [
            ct * (cp * a[0] + sp * b[0]) + st * uu[0],
            ct * (cp * a[1] + sp * b[1]) + st * uu[1],
            ct * (cp * a[2] + sp * b[2]) + st * uu[2],
        ];
        Some(WorldSample { wo, sample: s })
    }
}

#[cfg(feature = "glam")]
impl Material<'_> {
    /// [`Material::eval_world`] with glam vectors.
    pub fn eval_vec3(
        &self,
        q: &Query,
        u: glam::Vec3,
        wi: glam::Vec3,
        wo: glam::Vec3,
    ) -> Option<Eval> {
        self.eval_world(q, u.to_array(), wi.to_array(), wo.to_array())
    }

    /// [`Material::pdf_world`] with glam vectors.
    pub fn pdf_vec3(
        &self,
        q: &Query,
        u: glam::Vec3,
        wi: glam::Vec3,
        wo: glam::Vec3,
    ) -> Option<f32> {
        self.pdf_world(q, u.to_array(), wi.to_array(), wo.to_array())
    }

    /// [`Material::sample_world`] with glam vectors; `wo` of the result converts with
    /// `glam::Vec3::from_array`.
    pub fn sample_vec3(
        &self,
        q: &Query,
        u: glam::Vec3,
        wi: glam::Vec3,
        rnd: [f32; 3],
    ) -> Option<WorldSample> {
        self.sample_world(q, u.to_array(), wi.to_array(), rnd)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mc_fast_matches_longitudinal_mc() {
        let mut worst = 0.0f64;
        for &v in &[
            1e-10f32, 1e-6, 1e-4, 1e-3, 0.01, 0.05, 0.1, 0.11, 0.3, 1.0, 3.0, 30.0, 1e12,
        ] {
            for ic in -20..=20 {
                let tc = ic as f32 * 0.078;
                for io in -40..=40 {
                    let to = (io as f32 * 0.0393).clamp_to(-HALF_PI, HALF_PI);
                    let a = longitudinal::mc(to as f64, tc as f64, v as f64);
                    let b = mc_fast(to, to.cos().max(0.0), tc, v) as f64;
                    let scale = a.max(1e-3 * longitudinal::mc(tc as f64, tc as f64, v as f64));
                    let r = (a - b).abs() / scale;
                    worst = worst.max(r);
                    assert!(r < 2e-5, "v {v} θc {tc} θo {to}: {a} vs {b}");
                }
            }
        }
        assert!(worst > 0.0);
        eprintln!("mc_fast worst relative deviation {worst:.2e}");
    }
}
