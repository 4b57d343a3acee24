//! Loading: header, checksums, metadata schema and every stored value checked, the arrays
//! borrowed in place, and the small derived sampling tables (per-node albedos and CDFs)
//! built from exactly the values evaluation reads.

use alloc::vec::Vec;

use half::f16;

use super::grid::{Data, Grid};
use super::{invalid, mean3, Lut, Material, PI, SIGMA_RANGE};
use crate::conventions::{Lobe, Rgb};
use crate::format::{
    AxisRole, Dtype, Header, LoadError, MaterialMeta, Metadata, Representation, Warp,
    MAX_MATERIALS, MAX_NODES, MAX_PARAM_AXES,
};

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
}

impl<'a> Material<'a> {
    pub(super) fn load(
        m: usize,
        meta: &MaterialMeta,
        payload: &'a [u8],
    ) -> Result<Material<'a>, LoadError> {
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
            // The general conversion here: it maps f16 infinities and NaN to themselves.
            let v = data.get_any(i);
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
            node_total: Vec::new(),
            cdf: Vec::new(),
            xcdf: Vec::new(),
            widened: None,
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
        // The sampler's total weight per outer node, summed over the slots in slot order.
        self.node_total = (0..self.n_outer)
            .map(|k| {
                (0..self.n_slots)
                    .map(|s| self.node_weight[s * self.n_outer + k])
                    .sum()
            })
            .collect();
    }

    /// Colour channel c (0..3) of the record starting at r (grey records repeat their one
    /// channel).
    #[inline]
    pub(super) fn color_at(&self, r: usize, c: usize) -> f32 {
        self.data.get(if self.nc == 3 { r + c } else { r })
    }

    #[inline]
    fn mean_at(&self, r: usize) -> f32 {
        if self.nc == 1 {
            return self.data.get(r);
        }
        mean3(self.data.get(r), self.data.get(r + 1), self.data.get(r + 2))
    }
}
