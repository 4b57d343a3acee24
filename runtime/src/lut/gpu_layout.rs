//! The GPU texture layout of a loaded material, defined once for every GPU consumer: the
//! wgpu upload helper (crate `fiberlut-wgpu`), `runtime/shaders/fiberlut.wgsl`, and engine
//! importers of the baked EXR (docs/engines.md, "Texture layout").
//!
//! Nothing here depends on a graphics API: [`Material::gpu_tables`] returns plain texel
//! arrays and the shader's uniform block as 32-bit words.
//!
//! # Layout
//!
//! Every table is a set of 2D-array textures whose texels are the `.flut` records in file
//! order (docs/format.md §4), so texel (x, y, layer) is record `(layer · height + y) · width + x`:
//!
//! | texture | lobe form | dense form |
//! |---|---|---|
//! | `table` (4 channels) | x = φ node, y = θi node, layer = slot · P + param node; RGBA = (N_r, N_g, N_b, Δ) | x = φ node, y = θo node, layer = (slot · P + param node) · n_θi + θi node; RGBA = (S_r, S_g, S_b, 0) |
//! | `sigma` (1 channel) | same texels as `table`; R = σ = √v | unused (1 × 1 × 1, zero) |
//! | `albedo` (4 channels) | x = θi node, y = 0, layer = slot · P + param node; RGBA = (A_r, A_g, A_b, Ā) | the same |
//! | `cdf` (1 channel, f32) | same texels as `table`; R = ∫₀^{φ_x} N̄ dφ (trapezoids) | same texels as `table`; R = ∫₀^{φ_x} S̄(sin θo node y, φ) dφ |
//! | `xcdf` (1 channel, f32) | unused (1 × 1 × 1, zero) | x = θo node, y = 0, layer as `table`; R = ∫ over sin θo up to node x of the row integrals |
//!
//! P is the number of parameter-node combinations (the product of the parameter axes' node
//! counts, the first axis slowest); grey tables (one colour channel) repeat N or S into R, G
//! and B. `table` and `sigma` hold the stored values exactly at the stored precision
//! ([`GpuTables::precision`]: f16 tables fit a 16-bit float texture without rounding);
//! `albedo` holds the runtime's f32 per-node albedos (docs/format.md §5) and mean-channel
//! sampling weights Ā, which the residual of dropped LOD lobes and the pdf read. `cdf` and
//! `xcdf` are the sampler's cumulative tables, exactly the f32 values the CPU runtime builds
//! at load (N̄, S̄ = mean over RGB), so `fiberlut_sample` on the GPU inverts the same CDFs.

use alloc::vec;
use alloc::vec::Vec;

use super::{Grid, Material};
use crate::format::{Dtype, Representation, Warp, MAX_PARAM_AXES};

/// Number of 32-bit words of the shader's `FlutMaterial` uniform block (256 bytes).
pub const UNIFORM_WORDS: usize = 64;

/// Word offsets of the `FlutMaterial` uniform block (docs/engines.md, "Bindings"). Each axis
/// is 8 words: x0, scale, lo, hi (f32 bits), nodes, warp (0 linear, 1 sin), step (f32 bits,
/// the node spacing in the warped coordinate, 0 for one node), 1 reserved.
pub mod uniform {
    /// Parameter axes 0, 1, 2 (unused ones have 1 node).
    pub const PARAMS: usize = 0;
    pub const THETA_I: usize = 24;
    /// Dense form only (2 nodes, unused, in the lobe form).
    pub const THETA_O: usize = 32;
    pub const PHI: usize = 40;
    /// Lobe index (0 R, 1 TT, 2 TRT, 3 Res) of each stored slot.
    pub const SLOT_LOBE: usize = 48;
    pub const N_PARAMS: usize = 52;
    pub const N_SLOTS: usize = 53;
    /// 0 lobe form, 1 dense form.
    pub const REPRESENTATION: usize = 54;
    /// 1 when θi < 0 is evaluated as (−θi, −θo).
    pub const MIRROR: usize = 55;
    /// P, the number of parameter-node combinations.
    pub const PARAM_NODES: usize = 56;
    /// 1 when `table` holds one channel (texture files of grey dense tables).
    pub const TABLE_GREY: usize = 57;
    /// 1 when the records have one colour channel (repeated into R, G and B of `table`): the
    /// sampler's mean channel is then R itself, as on the CPU.
    pub const GREY: usize = 58;
}

/// Texel arrays and uniform words of one material (see the module docs for the layout).
#[derive(Clone, Debug, PartialEq)]
pub struct GpuTables {
    pub representation: Representation,
    /// Precision of the stored values in `table` and `sigma` (the file's dtype).
    pub precision: Dtype,
    /// Width, height and layer count of `table` and `sigma`.
    pub width: u32,
    pub height: u32,
    pub layers: u32,
    /// Width (θi nodes) and layer count of `albedo` (its height is 1).
    pub albedo_width: u32,
    pub albedo_layers: u32,
    /// `width · height · layers` RGBA texels, layer-major, then y, then x.
    pub table: Vec<[f32; 4]>,
    /// `width · height · layers` single-channel texels (σ), or one zero texel (dense form).
    pub sigma: Vec<f32>,
    /// `albedo_width · albedo_layers` RGBA texels (A_r, A_g, A_b, Ā).
    pub albedo: Vec<[f32; 4]>,
    /// `width · height · layers` single-channel f32 texels: the cumulative φ integrals.
    pub cdf: Vec<f32>,
    /// Dense form: `xcdf_width · layers` single-channel f32 texels, the cumulative θo
    /// marginal; lobe form: one zero texel.
    pub xcdf: Vec<f32>,
    /// Width (θo nodes) of `xcdf`; 1 in the lobe form.
    pub xcdf_width: u32,
    /// The `FlutMaterial` uniform block (word offsets in [`uniform`]).
    pub uniform: [u32; UNIFORM_WORDS],
}

/// The 8 uniform words of one axis: exactly the f32 grid the CPU evaluator locates in.
fn axis_words(g: &Grid) -> [u32; 8] {
    [
        g.x0.to_bits(),
        g.scale.to_bits(),
        g.lo.to_bits(),
        g.hi.to_bits(),
        g.n as u32,
        match g.warp {
            Warp::Linear => 0,
            Warp::Sin => 1,
        },
        g.step.to_bits(),
        0,
    ]
}

impl Material<'_> {
    /// This material's textures and uniform block in the GPU layout of
    /// [`crate::lut::gpu_layout`] (docs/engines.md). Allocates about 16 bytes per stored record.
    pub fn gpu_tables(&self) -> GpuTables {
        let n_params = self.n_outer_axes - 1;
        let theta_i = &self.outer[n_params];
        let p_nodes: usize = self.outer[..n_params].iter().map(|g| g.n).product();
        let (width, height, layers) = match self.repr {
            Representation::Lobe => (self.phi.n, theta_i.n, self.n_slots * p_nodes),
            Representation::Dense => (
                self.phi.n,
                self.theta_o.n,
                self.n_slots * p_nodes * theta_i.n,
            ),
        };
        let n_rec = width * height * layers;
        let mut table = Vec::with_capacity(n_rec);
        let mut sigma = Vec::new();
        for r in 0..n_rec {
            let b = r * self.rec_len;
            let colour = [0, 1, 2].map(|c| self.color_at(b, c));
            match self.repr {
                Representation::Lobe => {
                    table.push([colour[0], colour[1], colour[2], self.data.get(b + self.nc)]);
                    sigma.push(self.data.get(b + self.nc + 1));
                }
                Representation::Dense => table.push([colour[0], colour[1], colour[2], 0.0]),
            }
        }
        if sigma.is_empty() {
            sigma = vec![0.0];
        }
        let albedo = (0..self.n_slots * self.n_outer)
            .map(|sk| {
                let a = self.node_albedo[sk].0;
                [a[0], a[1], a[2], self.node_weight[sk]]
            })
            .collect();
        let mut u = [0u32; UNIFORM_WORDS];
        let unused = Grid::new(Warp::Linear, 0.0, 0.0, 1);
        for a in 0..MAX_PARAM_AXES {
            let g = if a < n_params {
                &self.outer[a]
            } else {
                &unused
            };
            u[uniform::PARAMS + 8 * a..uniform::PARAMS + 8 * a + 8].copy_from_slice(&axis_words(g));
        }
        u[uniform::THETA_I..uniform::THETA_I + 8].copy_from_slice(&axis_words(theta_i));
        u[uniform::THETA_O..uniform::THETA_O + 8].copy_from_slice(&axis_words(&self.theta_o));
        u[uniform::PHI..uniform::PHI + 8].copy_from_slice(&axis_words(&self.phi));
        for s in 0..4 {
            u[uniform::SLOT_LOBE + s] = self.slot_lobe[s].index() as u32;
        }
        u[uniform::N_PARAMS] = n_params as u32;
        u[uniform::N_SLOTS] = self.n_slots as u32;
        u[uniform::REPRESENTATION] = match self.repr {
            Representation::Lobe => 0,
            Representation::Dense => 1,
        };
        u[uniform::MIRROR] = self.mirror as u32;
        u[uniform::PARAM_NODES] = p_nodes as u32;
        u[uniform::GREY] = (self.nc == 1) as u32;
        // The loader's CDFs are laid out record by record, like the texels.
        debug_assert_eq!(self.cdf.len(), n_rec);
        let (xcdf, xcdf_width) = match self.repr {
            Representation::Lobe => (vec![0.0], 1),
            Representation::Dense => (self.xcdf.clone(), self.theta_o.n as u32),
        };
        GpuTables {
            representation: self.repr,
            precision: self.meta.array.dtype,
            width: width as u32,
            height: height as u32,
            layers: layers as u32,
            albedo_width: theta_i.n as u32,
            albedo_layers: (self.n_slots * p_nodes) as u32,
            table,
            sigma,
            albedo,
            cdf: self.cdf.clone(),
            xcdf,
            xcdf_width,
            uniform: u,
        }
    }
}

#[cfg(all(test, feature = "std"))]
mod tests {
    use super::uniform;
    use crate::builder::{AxisSpec, LobeNode, LutBuilder, MaterialSpec, NodePoint};
    use crate::format::{Provenance, Representation};
    use crate::{Lut, Rgb};

    /// A lobe-form RGB table with a 3-node parameter axis and a dense grey one.
    fn tables() -> crate::AlignedBytes {
        let mut b = LutBuilder::new(Provenance::default());
        let mut l = MaterialSpec::new("lobe", "analytic-test");
        l.theta_i.nodes = 5;
        l.phi_nodes = 4;
        l.param_axes = alloc::vec![AxisSpec::param("beta", 0.1, 0.3, 3)];
        b.add_lobe_material(&l, |p: &NodePoint| {
            let n = |k: f64| LobeNode {
                n: Rgb([k + p.phi, 2.0 * k, 0.5 + p.params[0]]),
                theta_cone: (-p.theta_i + 0.01 * k).clamp(-1.5, 1.5),
                v: 0.01 * k,
            };
            [n(1.0), n(2.0), n(3.0), n(4.0)]
        })
        .unwrap();
        let mut d = MaterialSpec::new("dense", "analytic-test");
        d.theta_i.nodes = 3;
        d.theta_o_nodes = 4;
        d.phi_nodes = 5;
        b.add_dense_material(&d, |p: &NodePoint| {
            [Rgb::splat(10.0 + p.theta_o + 2.0 * p.phi + 3.0 * p.theta_i); 4]
        })
        .unwrap();
        b.to_aligned().unwrap()
    }

    #[test]
    fn texels_are_records_in_file_order() {
        let bytes = tables();
        let lut = Lut::from_bytes(bytes.as_bytes()).unwrap();
        for m in lut.materials() {
            let t = m.gpu_tables();
            let u = &t.uniform;
            assert_eq!(u[uniform::N_SLOTS], 4);
            let stored: alloc::vec::Vec<f32> = m.stored_values().collect();
            let nc = m.meta().color_channels as usize;
            let rl = m.representation().record_len(nc);
            assert_eq!(t.table.len(), stored.len() / rl);
            assert_eq!(t.table.len() as u32, t.width * t.height * t.layers);
            for (r, texel) in t.table.iter().enumerate() {
                let rec = &stored[r * rl..(r + 1) * rl];
                for c in 0..3 {
                    assert_eq!(texel[c], rec[if nc == 3 { c } else { 0 }]);
                }
                if m.representation() == Representation::Lobe {
                    assert_eq!(texel[3], rec[nc]);
                    // The φ CDF of the record's row: 0 at φ = 0, rising with the mean of N.
                    let x = r % t.width as usize;
                    if x == 0 {
                        assert_eq!(t.cdf[r], 0.0);
                    } else {
                        let mean = |k: usize| (0..3).map(|c| t.table[k][c]).sum::<f32>() / 3.0;
                        let h = f32::from_bits(u[uniform::PHI + 6]);
                        let step = 0.5 * h * (mean(r - 1) + mean(r));
                        assert!((t.cdf[r] - t.cdf[r - 1] - step).abs() <= 1e-5 * t.cdf[r]);
                    }
                    assert_eq!(t.sigma[r], rec[nc + 1]);
                } else {
                    assert_eq!(texel[3], 0.0);
                }
            }
            assert_eq!(
                t.albedo.len() as u32,
                t.albedo_width * t.albedo_layers,
                "{}",
                m.name()
            );
            assert_eq!(t.cdf.len(), t.table.len());
            assert_eq!(u[uniform::GREY], (nc == 1) as u32);
            match m.representation() {
                Representation::Lobe => {
                    assert_eq!(nc, 3);
                    assert_eq!((t.width, t.height, t.layers), (4, 5, 4 * 3));
                    assert_eq!(u[uniform::N_PARAMS], 1);
                    assert_eq!(u[uniform::PARAM_NODES], 3);
                    assert_eq!(u[uniform::PARAMS + 4], 3);
                    assert_eq!(f32::from_bits(u[uniform::PARAMS + 3]), 0.3);
                    assert_eq!(u[uniform::REPRESENTATION], 0);
                }
                Representation::Dense => {
                    assert_eq!(nc, 1);
                    assert_eq!((t.width, t.height, t.layers), (5, 4, 4 * 3));
                    assert_eq!(t.sigma, alloc::vec![0.0]);
                    assert_eq!(t.xcdf.len() as u32, t.xcdf_width * t.layers);
                    assert_eq!(t.xcdf_width, 4);
                    // The marginal's step across the grid: the θo axis spans sin θo ∈ [−1, 1].
                    assert_eq!(f32::from_bits(u[uniform::THETA_O + 6]), 2.0 / 3.0);
                    assert!(t.xcdf.chunks(4).all(|c| c[0] == 0.0 && c[3] > c[1]));
                    assert_eq!(u[uniform::THETA_O + 4], 4);
                    assert_eq!(u[uniform::THETA_O + 5], 1);
                    assert_eq!(u[uniform::REPRESENTATION], 1);
                }
            }
            assert_eq!(u[uniform::THETA_I + 4], t.albedo_width);
            assert_eq!(u[uniform::PHI + 4], t.width);
        }
    }
}
