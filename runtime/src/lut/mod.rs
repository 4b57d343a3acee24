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
//! 1. picks (p, k) with probability w_k Ā_{p,k} / Σ (Ā = mean over RGB; components visited
//!    in ascending order of weight, [`Material::choose`]),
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
use crate::format::{LoadError, MaterialMeta, Metadata, Representation, MAX_PARAM_AXES};
pub use crate::query::{Albedo, Eval, LobeShape, Lod, Query, Sample, WorldSample};
use crate::real::Real;

mod batch;
mod block;
use block::Blocks;
mod dense;
mod fast;
mod grid;
mod load;
mod lobe;
mod world;

/// The GPU texture layout of a material (docs/engines.md).
pub mod gpu_layout;

pub use batch::Directions;

use grid::{Corners, Data, Elem, Grid, Point, HALF_PI};

const PI: f32 = core::f32::consts::PI;
const INV_4PI: f32 = 1.0 / (4.0 * core::f32::consts::PI);
/// Bounds of the stored lobe width σ = √v (the builder writes √v with v clamped to
/// [V_MIN, SIGMA_MAX²]; 0 is accepted, M_c clamps v to V_MIN).
const SIGMA_RANGE: (f32, f32) = (0.0, crate::format::SIGMA_MAX as f32);
const MAX_CORNERS: usize = 1 << (MAX_PARAM_AXES + 1);

/// Run a method generic over the stored element type and colour channel count with the
/// material's own: one branch per call, and straight-line record reads inside.
macro_rules! dispatch {
    ($self:ident, $f:ident, $($arg:expr),*) => {
        match $self.data {
            $crate::lut::grid::Data::F16(d) if $self.nc == 3 => {
                $self.$f::<::half::f16, 3>(d, $($arg),*)
            }
            $crate::lut::grid::Data::F16(d) => $self.$f::<::half::f16, 1>(d, $($arg),*),
            $crate::lut::grid::Data::F32(d) if $self.nc == 3 => $self.$f::<f32, 3>(d, $($arg),*),
            $crate::lut::grid::Data::F32(d) => $self.$f::<f32, 1>(d, $($arg),*),
        }
    };
}
pub(crate) use dispatch;

/// Run `$body` with `$src` bound to a lobe-form material's blocks ([`block::Blocks`]): the
/// widened copy when [`Material::widen`] made one, else the stored array `$data` of element
/// type `$E` with `$NC` colour channels, read in place.
macro_rules! with_blocks {
    ($self:ident, $data:expr, $E:ty, $NC:expr, |$src:ident| $body:expr) => {
        match &$self.widened {
            Some(w) => {
                let $src = &$crate::lut::block::Widened {
                    blocks: w,
                    nphi: $self.phi.n,
                    grey: $self.nc == 1,
                };
                $body
            }
            None => {
                let $src = &$crate::lut::block::Stored::<$E, $NC> {
                    m: $self,
                    data: $data,
                };
                $body
            }
        }
    };
}
pub(crate) use with_blocks;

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
    /// Σ over slots of `node_weight` per outer node: the pdf's normalization at a node.
    node_total: Vec<f32>,
    /// Lobe form: cumulative ∫₀^φj N̄ dφ per (slot, outer, j). Dense form: per (slot, outer,
    /// sin θo node i, j) cumulative ∫₀^φj S̄(x_i, φ) dφ.
    cdf: Vec<f32>,
    /// Dense form: cumulative ∫ over sin θo cells of the row integrals, per (slot, outer, i).
    xcdf: Vec<f32>,
    /// Lobe form, after [`Material::widen`]: the records as f32 blocks per (outer node,
    /// φ node).
    widened: Option<Vec<block::Block>>,
}

/// A loaded `.flut` file: metadata plus in-place views of its arrays.
#[derive(Clone, Debug)]
pub struct Lut<'a> {
    metadata: Metadata,
    materials: Vec<Material<'a>>,
    file_len: usize,
}

impl<'a> Lut<'a> {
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

    /// [`Material::widen`] for every material; returns the bytes allocated in all.
    pub fn widen(&mut self) -> usize {
        self.materials.iter_mut().map(Material::widen).sum()
    }
}

#[inline]
fn mean3(a: f32, b: f32, c: f32) -> f32 {
    (a + b + c) * (1.0 / 3.0)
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

/// Most mixture components of one query: every (slot, corner) pair and the residual (their
/// ids, slot · 16 + corner, fit a u8).
const MAX_COMPONENTS: usize = 4 * MAX_CORNERS + 1;
const _: () = assert!(4 * MAX_CORNERS < u8::MAX as usize);

/// One component of the sampler's mixture.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Component {
    /// Slot s at outer node k.
    Node { s: usize, k: usize },
    /// The isotropic residual of the lobes the LOD drops.
    Residual,
}

fn invalid(material: usize, what: &'static str) -> LoadError {
    LoadError::Invalid { material, what }
}

impl<'a> Material<'a> {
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

    /// Copy a lobe-form material's records into an f32 array laid out for evaluation: per
    /// (outer node, φ node) one 80-byte block holding the five channels of all four slots
    /// (docs/runtime-speed.md). Evaluation and sampling then read aligned f32 rows instead of
    /// widening stored values one at a time; their results are bit for bit those of the
    /// table read in place (f16 → f32 is exact). Costs 80 bytes per (outer node, φ node):
    /// 332,800 bytes for a 64 × 65 table, twice an f16 file's four-lobe payload. Returns the
    /// bytes allocated (0 for a dense material, and when already widened).
    pub fn widen(&mut self) -> usize {
        if self.repr != Representation::Lobe || self.widened.is_some() {
            return 0;
        }
        let blocks = match self.data {
            Data::F16(d) if self.nc == 3 => self.widened_blocks::<f16, 3>(d),
            Data::F16(d) => self.widened_blocks::<f16, 1>(d),
            Data::F32(d) if self.nc == 3 => self.widened_blocks::<f32, 3>(d),
            Data::F32(d) => self.widened_blocks::<f32, 1>(d),
        };
        let bytes = blocks.len() * core::mem::size_of::<block::Block>();
        self.widened = Some(blocks);
        bytes
    }

    /// Whether [`Material::widen`] has made the f32 copy.
    pub fn is_widened(&self) -> bool {
        self.widened.is_some()
    }

    #[inline(always)]
    fn slot_albedo(&self, s: usize, c: &Corners) -> Rgb {
        let mut a = Rgb::zero();
        for k in 0..c.n {
            if c.w[k] != 0.0 {
                a += self.node_albedo[s * self.n_outer + c.idx[k] as usize] * c.w[k];
            }
        }
        a
    }

    /// Σ_k w_k Σ_s Ā_{s,k}: the total mixture weight of every slot at the query's corners.
    #[inline(always)]
    fn total_weight(&self, c: &Corners) -> f32 {
        let mut a = 0.0;
        for k in 0..c.n {
            a += self.node_total[c.idx[k] as usize] * c.w[k];
        }
        a
    }

    #[inline(always)]
    fn slot_weight(&self, s: usize, c: &Corners) -> f32 {
        let mut a = 0.0;
        for k in 0..c.n {
            a += self.node_weight[s * self.n_outer + c.idx[k] as usize] * c.w[k];
        }
        a
    }

    /// Pick a mixture component with probability ∝ its weight (kept (slot, corner) pairs
    /// w_k Ā_{p,k}, and the residual Σ of the dropped slots' weights) from u₀, and return it
    /// with u₀ rescaled to it, `(u₀ Σw − W_<) / w` ∈ [0, 1).
    ///
    /// The components are visited in ascending order of weight (stable: ties keep slot, then
    /// corner, order). The rescaled number is a difference of two sums divided by w, so its
    /// absolute error is about ulp(W_<)/w, where W_< is the mass visited before; in ascending
    /// order W_< ≤ n·w for n components, which keeps the rescaled number accurate to about n
    /// ulp even for a component of weight 10⁻⁶ of the total (in slot order, a small component
    /// after a large one kept only ulp(Σw)/w, so a direction drawn from it moved by 10⁻² rad
    /// when its weights changed in the last bit, as on a GPU that fuses multiply-adds).
    #[inline]
    fn choose(&self, c: &Corners, lod: &Lod, u0: f32) -> Option<(Component, f32)> {
        // Component ids: slot · MAX_CORNERS + corner, or RESIDUAL.
        const RESIDUAL: u8 = u8::MAX;
        let mut w = [0.0f32; MAX_COMPONENTS];
        let mut id = [RESIDUAL; MAX_COMPONENTS];
        let mut n = 0;
        let mut dropped = 0.0f32;
        for s in 0..self.n_slots {
            if !lod.lobes.contains(self.slot_lobe[s]) {
                dropped += self.slot_weight(s, c);
                continue;
            }
            for k in 0..c.n {
                let wk = c.w[k] * self.node_weight[s * self.n_outer + c.idx[k] as usize];
                if wk > 0.0 {
                    w[n] = wk;
                    id[n] = (s * MAX_CORNERS + k) as u8;
                    n += 1;
                }
            }
        }
        if dropped > 0.0 {
            w[n] = dropped;
            n += 1;
        }
        if n == 0 {
            return None;
        }
        // Stable insertion sort by weight (n is 3 to 9 for the usual one or two outer axes).
        for i in 1..n {
            let (wi, ii) = (w[i], id[i]);
            let mut j = i;
            while j > 0 && w[j - 1] > wi {
                w[j] = w[j - 1];
                id[j] = id[j - 1];
                j -= 1;
            }
            w[j] = wi;
            id[j] = ii;
        }
        let component = |i: usize| match id[i] {
            RESIDUAL => Component::Residual,
            v => Component::Node {
                s: v as usize / MAX_CORNERS,
                k: c.idx[v as usize % MAX_CORNERS] as usize,
            },
        };
        let all: f32 = w[..n].iter().sum();
        let goal = u0 * all;
        let mut acc = 0.0f32;
        for (i, &wi) in w[..n].iter().enumerate() {
            // The last component also takes what rounding leaves above the sum.
            if goal < acc + wi || i + 1 == n {
                return Some((component(i), rescaled(goal - acc, wi)));
            }
            acc += wi;
        }
        None
    }

    /// S and the sampling density at a point.
    #[inline]
    fn eval_point(&self, lod: &Lod, p: &Point) -> (Eval, f32) {
        dispatch!(self, eval_in, lod, p)
    }

    #[inline(always)]
    fn eval_in<E: Elem, const NC: usize>(&self, data: &[E], lod: &Lod, p: &Point) -> (Eval, f32) {
        match self.repr {
            Representation::Lobe => {
                with_blocks!(self, data, E, NC, |src| self.eval_lobe(src, lod, p))
            }
            Representation::Dense => self.eval_dense::<E, NC>(data, lod, p),
        }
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
        dispatch!(self, sample_in, q, theta_i, u)
    }

    #[inline(always)]
    fn sample_in<E: Elem, const NC: usize>(
        &self,
        data: &[E],
        q: &Query,
        theta_i: f32,
        u: [f32; 3],
    ) -> Option<Sample> {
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
        let (component, ur) = self.choose(&c, lod, u[0])?;
        let choice = match component {
            Component::Residual => None,
            Component::Node { s, k } => Some((s, k, ur)),
        };
        let (mut to, phi, lobe) = match choice {
            None => {
                // Isotropic residual: uniform on the sphere.
                let x = 2.0 * u[1] - 1.0;
                (fast::asin(x), PI * (2.0 * u[2] - 1.0), None)
            }
            Some((s, k, ur)) => {
                let sk = s * self.n_outer + k;
                let (phi_abs, to) = match self.repr {
                    Representation::Lobe => with_blocks!(self, data, E, NC, |src| self
                        .sample_lobe(src, s, k, &c, ur, u[1], u[2], lod)),
                    Representation::Dense => self.sample_dense::<E, NC>(data, sk, ur, u[1]),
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
        let (e, pdf) = self.eval_in::<E, NC>(data, lod, &p);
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
        let b2 = q.lod.blur2();
        let r = dispatch!(self, interpolated, &p);
        for s in 0..self.n_slots {
            let lobe = self.slot_lobe[s];
            if !q.lod.lobes.contains(lobe) {
                continue;
            }
            let (tc, sigma) = (r.0[3][s], r.0[4][s]);
            out[lobe.index()] = Some(LobeShape {
                n: Rgb([r.0[0][s], r.0[1][s], r.0[2][s]]),
                theta_cone: if flip { -tc } else { tc },
                v: sigma * sigma + b2,
            });
        }
        out
    }

    /// The interpolated block of a lobe-form material at a point.
    fn interpolated<E: Elem, const NC: usize>(&self, data: &[E], p: &Point) -> block::Block {
        with_blocks!(self, data, E, NC, |src| src
            .interpolate(&p.corners, p.pj, p.pt))
    }
}
