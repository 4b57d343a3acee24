//! The table builder: the single writer of `.flut` files (std feature).
//!
//! Fill a material from a closure evaluated at every node, then [`LutBuilder::to_bytes`].
//! The result is verified by loading it back with [`crate::Lut::from_bytes`].

use std::fmt;
use std::string::String;
use std::vec::Vec;

use half::f16;

use crate::aligned::AlignedBytes;
use crate::conventions::{Lobe, LobeMask, Rgb};
use crate::format::SIGMA_MAX;
use crate::format::{
    fnv1a64, ArrayRef, Axis, AxisRole, Dtype, Header, LoadError, MaterialMeta, Metadata, Param,
    Provenance, Representation, Warp, ARRAY_ALIGN, FORMAT_VERSION, HEADER_LEN, MAX_PARAM_AXES,
};
use crate::longitudinal::V_MIN;

/// An axis to build: `nodes` nodes uniform in warp(value) over [lo, hi].
#[derive(Clone, Debug, PartialEq)]
pub struct AxisSpec {
    pub name: String,
    pub warp: Warp,
    pub lo: f64,
    pub hi: f64,
    pub nodes: u32,
}

impl AxisSpec {
    /// A linear parameter axis.
    pub fn param(name: &str, lo: f64, hi: f64, nodes: u32) -> Self {
        AxisSpec {
            name: name.into(),
            warp: Warp::Linear,
            lo,
            hi,
            nodes,
        }
    }

    /// The value of node `i`.
    pub fn node(&self, i: usize) -> f64 {
        if self.nodes < 2 {
            return self.lo;
        }
        let t = i as f64 / (self.nodes - 1) as f64;
        match self.warp {
            Warp::Linear => self.lo + t * (self.hi - self.lo),
            Warp::Sin => {
                let (a, b) = (libm::sin(self.lo), libm::sin(self.hi));
                libm::asin((a + t * (b - a)).clamp(-1.0, 1.0))
            }
        }
    }
}

/// What to build for one material.
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialSpec {
    pub name: String,
    pub model: String,
    pub params: Vec<Param>,
    pub lobes: LobeMask,
    /// θi axis (role theta_i); its warp is usually [`Warp::Sin`].
    pub theta_i: AxisSpec,
    /// Store θi ≥ 0 only and use S(−θi, −θo, φ) = S(θi, θo, φ) (valid for α = 0).
    pub theta_i_mirror: bool,
    /// Nodes over φ ∈ [0, π].
    pub phi_nodes: u32,
    /// Dense form only: nodes uniform in sin θo over [−1, 1].
    pub theta_o_nodes: u32,
    /// Extra parameter axes (at most 3), outermost first.
    pub param_axes: Vec<AxisSpec>,
    pub dtype: Dtype,
}

impl MaterialSpec {
    /// The default resolution (the baker's too): all lobes, θi 64 nodes uniform in θi over
    /// [−90°, 90°], φ 65 nodes over [0, π], θo 32 nodes uniform in sin θo (dense), f16.
    /// At this resolution a deon14 table is within 0.5% of the model (docs/performance.md).
    ///
    /// θi is uniform in the angle, not in sin θi: every lobe's cone follows θi almost
    /// linearly, and uniform sin θi nodes leave wide gaps at grazing angles (at 32 nodes the
    /// last gap is 21°), where the interpolated cones then miss by degrees.
    pub fn new(name: &str, model: &str) -> Self {
        let hp = core::f64::consts::FRAC_PI_2;
        MaterialSpec {
            name: name.into(),
            model: model.into(),
            params: Vec::new(),
            lobes: LobeMask::ALL,
            theta_i: AxisSpec {
                name: "theta_i".into(),
                warp: Warp::Linear,
                lo: -hp,
                hi: hp,
                nodes: 64,
            },
            theta_i_mirror: false,
            phi_nodes: 65,
            theta_o_nodes: 32,
            param_axes: Vec::new(),
            dtype: Dtype::F16,
        }
    }

    /// φ axis as an [`AxisSpec`].
    pub fn phi_axis(&self) -> AxisSpec {
        AxisSpec {
            name: "phi".into(),
            warp: Warp::Linear,
            lo: 0.0,
            hi: core::f64::consts::PI,
            nodes: self.phi_nodes,
        }
    }

    /// θo axis (dense form) as an [`AxisSpec`].
    pub fn theta_o_axis(&self) -> AxisSpec {
        let hp = core::f64::consts::FRAC_PI_2;
        AxisSpec {
            name: "theta_o".into(),
            warp: Warp::Sin,
            lo: -hp,
            hi: hp,
            nodes: self.theta_o_nodes,
        }
    }
}

/// Node indices of a [`NodePoint`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct NodeIndex {
    pub theta_i: usize,
    /// Dense form only.
    pub theta_o: usize,
    pub phi: usize,
    pub params: [usize; MAX_PARAM_AXES],
}

/// A node at which the builder asks for values (radians).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct NodePoint {
    pub theta_i: f64,
    /// Dense form only (0 for the lobe form).
    pub theta_o: f64,
    pub phi: f64,
    /// Values of the parameter axes, in axis order (unused entries 0).
    pub params: [f64; MAX_PARAM_AXES],
    pub index: NodeIndex,
}

/// One lobe at one (θi, φ[, params]) node: S = n · M_c(θo | theta_cone, v).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct LobeNode {
    /// N (RGB, ≥ 0), per radian of φ: ∫∫ S cos θo dθo dφ over a φ interval is ∫ n dφ.
    pub n: Rgb<f64>,
    /// Cone angle θcone, radians.
    pub theta_cone: f64,
    /// Variance v of M_c, radians² (clamped to [V_MIN, V_MAX]).
    pub v: f64,
}

/// Why a table could not be built.
#[derive(Clone, Debug, PartialEq)]
pub enum BuildError {
    /// The spec is inconsistent (names what).
    Spec(String),
    /// The closure returned a value the format cannot hold.
    Value {
        material: String,
        point: Box<NodePoint>,
        what: &'static str,
    },
    /// The written file failed to load back (a builder bug).
    Verify(LoadError),
}

impl fmt::Display for BuildError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BuildError::Spec(s) => write!(f, "bad table spec: {s}"),
            BuildError::Value {
                material,
                point,
                what,
            } => write!(
                f,
                "material {material}: {what} at theta_i = {}, theta_o = {}, phi = {}, params = {:?}",
                point.theta_i, point.theta_o, point.phi, point.params
            ),
            BuildError::Verify(e) => write!(f, "written table does not load back: {e}"),
        }
    }
}

impl std::error::Error for BuildError {}

/// Collects materials and writes a `.flut` file.
#[derive(Clone, Debug, Default)]
pub struct LutBuilder {
    provenance: Provenance,
    materials: Vec<(MaterialMeta, Vec<u8>)>,
}

/// Whether an RGB value is grey once stored (equal channels in f32).
fn is_grey(c: Rgb<f64>) -> bool {
    let (r, g, b) = (c.0[0] as f32, c.0[1] as f32, c.0[2] as f32);
    r == g && g == b
}

fn encode(values: &[f32], dtype: Dtype) -> Option<Vec<u8>> {
    let mut out = Vec::with_capacity(values.len() * dtype.size());
    for &v in values {
        match dtype {
            Dtype::F16 => {
                let h = f16::from_f32(v);
                if !h.is_finite() {
                    return None;
                }
                out.extend_from_slice(&h.to_le_bytes());
            }
            Dtype::F32 => out.extend_from_slice(&v.to_le_bytes()),
        }
    }
    Some(out)
}

impl LutBuilder {
    pub fn new(provenance: Provenance) -> Self {
        LutBuilder {
            provenance,
            materials: Vec::new(),
        }
    }

    fn axes(spec: &MaterialSpec, dense: bool) -> Result<Vec<Axis>, BuildError> {
        if spec.param_axes.len() > MAX_PARAM_AXES {
            return Err(BuildError::Spec("more than 3 parameter axes".into()));
        }
        if spec.lobes.0 & 0b1111 == 0 || spec.lobes.0 & !0b1111 != 0 {
            return Err(BuildError::Spec("lobe mask must name 1 to 4 lobes".into()));
        }
        let mut axes = Vec::new();
        for p in &spec.param_axes {
            axes.push(Axis {
                name: p.name.clone(),
                role: AxisRole::Param,
                warp: p.warp,
                lo: p.lo,
                hi: p.hi,
                nodes: p.nodes,
            });
        }
        let ti = &spec.theta_i;
        axes.push(Axis {
            name: "theta_i".into(),
            role: AxisRole::ThetaI,
            warp: ti.warp,
            lo: ti.lo,
            hi: ti.hi,
            nodes: ti.nodes,
        });
        if dense {
            let t = spec.theta_o_axis();
            axes.push(Axis {
                name: t.name,
                role: AxisRole::ThetaO,
                warp: t.warp,
                lo: t.lo,
                hi: t.hi,
                nodes: t.nodes,
            });
        }
        let p = spec.phi_axis();
        axes.push(Axis {
            name: p.name,
            role: AxisRole::Phi,
            warp: p.warp,
            lo: p.lo,
            hi: p.hi,
            nodes: p.nodes,
        });
        Ok(axes)
    }

    /// Visit every outer node (params…, θi) in storage order.
    fn outer_points(spec: &MaterialSpec) -> Vec<NodePoint> {
        let mut pts = vec![NodePoint::default()];
        for (a, ax) in spec.param_axes.iter().enumerate() {
            let mut next = Vec::new();
            for p in &pts {
                for i in 0..ax.nodes.max(1) as usize {
                    let mut q = *p;
                    q.params[a] = ax.node(i);
                    q.index.params[a] = i;
                    next.push(q);
                }
            }
            pts = next;
        }
        let mut next = Vec::new();
        for p in &pts {
            for i in 0..spec.theta_i.nodes as usize {
                let mut q = *p;
                q.theta_i = spec.theta_i.node(i);
                q.index.theta_i = i;
                next.push(q);
            }
        }
        next
    }

    fn lobes_of(mask: LobeMask) -> Vec<Lobe> {
        Lobe::ALL
            .into_iter()
            .filter(|l| mask.contains(*l))
            .collect()
    }

    fn push(
        &mut self,
        spec: &MaterialSpec,
        repr: Representation,
        axes: Vec<Axis>,
        values: Vec<f32>,
        color_channels: u8,
    ) -> Result<(), BuildError> {
        let bytes = encode(&values, spec.dtype).ok_or_else(|| {
            BuildError::Spec(format!(
                "material {}: a value overflows {}",
                spec.name,
                spec.dtype.name()
            ))
        })?;
        let lobes = Self::lobes_of(spec.lobes)
            .iter()
            .map(|l| l.index() as u8)
            .collect();
        let meta = MaterialMeta {
            name: spec.name.clone(),
            model: spec.model.clone(),
            params: spec.params.clone(),
            representation: repr,
            lobes,
            axes,
            theta_i_mirror: spec.theta_i_mirror,
            array: ArrayRef {
                dtype: spec.dtype,
                offset: 0,
                len: values.len() as u64,
            },
            color_channels,
        };
        self.materials.push((meta, bytes));
        Ok(())
    }

    /// Add a lobe-form material; `f` gives every lobe's (N, θcone, v) at a (θi, φ[, params])
    /// node (indexed by [`Lobe::index`]; lobes outside `spec.lobes` are ignored).
    pub fn add_lobe_material(
        &mut self,
        spec: &MaterialSpec,
        mut f: impl FnMut(&NodePoint) -> [LobeNode; 4],
    ) -> Result<&mut Self, BuildError> {
        let axes = Self::axes(spec, false)?;
        let lobes = Self::lobes_of(spec.lobes);
        let outer = Self::outer_points(spec);
        let phi = spec.phi_axis();
        let nphi = phi.nodes as usize;
        // Evaluate once per node, then lay out lobe-major.
        let mut per_node: Vec<(f64, [LobeNode; 4])> = Vec::with_capacity(outer.len() * nphi);
        for p in &outer {
            for j in 0..nphi {
                let mut q = *p;
                q.phi = phi.node(j);
                q.index.phi = j;
                let r = f(&q);
                for l in &lobes {
                    let n = r[l.index()];
                    let bad = |what| BuildError::Value {
                        material: spec.name.clone(),
                        point: Box::new(q),
                        what,
                    };
                    if !n.n.0.iter().all(|c| c.is_finite() && *c >= 0.0) {
                        return Err(bad("N must be finite and non-negative"));
                    }
                    if !(n.theta_cone.abs() <= core::f64::consts::FRAC_PI_2 + 1e-9) {
                        return Err(bad("cone angle must lie in [-pi/2, pi/2]"));
                    }
                    if n.v.is_nan() {
                        return Err(bad("variance is NaN"));
                    }
                }
                per_node.push((q.theta_i, r));
            }
        }
        // A table whose every N is grey (r = g = b after rounding to f32) stores one colour
        // channel (format.md §4): no absorption, or grey absorption.
        let grey = per_node
            .iter()
            .all(|(_, r)| lobes.iter().all(|l| is_grey(r[l.index()].n)));
        let nc = if grey { 1 } else { 3 };
        let mut values = Vec::with_capacity(lobes.len() * per_node.len() * (nc + 2));
        for l in &lobes {
            for (theta_i, r) in &per_node {
                let n = r[l.index()];
                values.extend(n.n.0.iter().take(nc).map(|&c| c as f32));
                values.extend_from_slice(&[
                    // Stored as the offset from the specular cone −θi (format.md §4).
                    (n.theta_cone
                        .clamp(-core::f64::consts::FRAC_PI_2, core::f64::consts::FRAC_PI_2)
                        + theta_i) as f32,
                    libm::sqrt(n.v.clamp(V_MIN, SIGMA_MAX * SIGMA_MAX)) as f32,
                ]);
            }
        }
        self.push(spec, Representation::Lobe, axes, values, nc as u8)?;
        Ok(self)
    }

    /// Add a dense-form material; `f` gives every lobe's S (RGB, 1/sr) at a
    /// (θi, θo, φ[, params]) node (θo nodes are uniform in sin θo).
    pub fn add_dense_material(
        &mut self,
        spec: &MaterialSpec,
        mut f: impl FnMut(&NodePoint) -> [Rgb<f64>; 4],
    ) -> Result<&mut Self, BuildError> {
        let axes = Self::axes(spec, true)?;
        let lobes = Self::lobes_of(spec.lobes);
        let outer = Self::outer_points(spec);
        let (phi, to) = (spec.phi_axis(), spec.theta_o_axis());
        let (nphi, nto) = (phi.nodes as usize, to.nodes as usize);
        let mut per_node: Vec<[Rgb<f64>; 4]> = Vec::with_capacity(outer.len() * nphi * nto);
        for p in &outer {
            for i in 0..nto {
                for j in 0..nphi {
                    let mut q = *p;
                    q.theta_o = to.node(i);
                    q.index.theta_o = i;
                    q.phi = phi.node(j);
                    q.index.phi = j;
                    let r = f(&q);
                    for l in &lobes {
                        if !r[l.index()].0.iter().all(|c| c.is_finite() && *c >= 0.0) {
                            return Err(BuildError::Value {
                                material: spec.name.clone(),
                                point: Box::new(q),
                                what: "S must be finite and non-negative",
                            });
                        }
                    }
                    per_node.push(r);
                }
            }
        }
        let grey = per_node
            .iter()
            .all(|r| lobes.iter().all(|l| is_grey(r[l.index()])));
        let nc = if grey { 1 } else { 3 };
        let mut values = Vec::with_capacity(lobes.len() * per_node.len() * nc);
        for l in &lobes {
            for r in &per_node {
                values.extend(r[l.index()].0.iter().take(nc).map(|&c| c as f32));
            }
        }
        self.push(spec, Representation::Dense, axes, values, nc as u8)?;
        Ok(self)
    }

    /// Write the file (and verify that it loads).
    pub fn to_bytes(&self) -> Result<Vec<u8>, BuildError> {
        if self.materials.is_empty() {
            return Err(BuildError::Spec("no materials".into()));
        }
        let mut payload: Vec<u8> = Vec::new();
        let mut metas = Vec::with_capacity(self.materials.len());
        for (meta, bytes) in &self.materials {
            let mut m = meta.clone();
            m.array.offset = payload.len() as u64;
            payload.extend_from_slice(bytes);
            payload.resize(payload.len().next_multiple_of(ARRAY_ALIGN), 0);
            metas.push(m);
        }
        let md = Metadata {
            provenance: self.provenance.clone(),
            materials: metas,
        };
        let md_bytes = postcard::to_allocvec(&md)
            .map_err(|e| BuildError::Spec(format!("metadata does not encode: {e}")))?;
        let payload_offset = (HEADER_LEN + md_bytes.len()).next_multiple_of(ARRAY_ALIGN);
        let header = Header {
            version: FORMAT_VERSION,
            material_count: self.materials.len() as u32,
            metadata_offset: HEADER_LEN as u64,
            metadata_len: md_bytes.len() as u64,
            payload_offset: payload_offset as u64,
            payload_len: payload.len() as u64,
            metadata_hash: fnv1a64(&md_bytes),
            payload_hash: fnv1a64(&payload),
        };
        let mut out = Vec::with_capacity(payload_offset + payload.len());
        out.extend_from_slice(&header.to_bytes());
        out.extend_from_slice(&md_bytes);
        out.resize(payload_offset, 0);
        out.extend_from_slice(&payload);
        let check = AlignedBytes::copy_from(&out);
        crate::Lut::from_bytes(check.as_bytes()).map_err(BuildError::Verify)?;
        Ok(out)
    }

    /// [`LutBuilder::to_bytes`] into an aligned buffer, ready for [`crate::Lut::from_bytes`].
    pub fn to_aligned(&self) -> Result<AlignedBytes, BuildError> {
        Ok(AlignedBytes::copy_from(&self.to_bytes()?))
    }
}
