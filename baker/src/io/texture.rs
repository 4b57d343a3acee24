//! A baked material as GPU texture files engines import as they are (docs/engines.md,
//! "Texture files"): five 2D-array textures in the layout of `fiberlut::lut::gpu_layout`
//! (`table`, `sigma`, `albedo`, and the sampler's `cdf` and `xcdf`), each in a DDS
//! ([`super::dds`]) or KTX2 ([`super::ktx2`]) file, and a JSON sidecar with what the shader
//! needs besides the texels: axes and warps, the lobe (slot) order, each channel's meaning,
//! the 64-word uniform block, the files' BLAKE3 hashes.
//!
//! Formats: `table` is RGBA16F, or R16F for a grey dense-form table (its only channel is S;
//! the uniform word [`TABLE_GREY`] tells the shader to read it as grey); `sigma` is R16F;
//! `albedo` is RGBA32F (the runtime's f32 per-node albedos), `cdf` and `xcdf` are R32F (the
//! runtime's f32 cumulative tables, bit for bit). The 16-bit textures hold an f16
//! table's stored values exactly and an f32 table's values rounded to f16 (a value beyond the
//! f16 range is refused, not turned into infinity).

use std::path::Path;

use blake3::Hasher;
use fiberlut::format::{AxisRole, Dtype, MaterialMeta, Warp};
use fiberlut::lut::gpu_layout::{GpuTables, UNIFORM_WORDS};
use fiberlut::{AlignedBytes, Lobe, Lut, Material, Representation};
use half::f16;
use serde::{Deserialize, Serialize};

use super::atomic::write_atomic;

/// Uniform word set to 1 when `table` holds one channel (R16F, a grey dense table) that the
/// shader broadcasts to R, G and B. The runtime's `Material::gpu_tables` layout leaves it 0
/// (grey repeated into RGB).
pub use fiberlut::lut::gpu_layout::uniform::TABLE_GREY;

/// Version of the sidecar and texture set (2: with the sampler's `cdf` and `xcdf`).
pub const SIDECAR_VERSION: u32 = 2;

/// The texture names in file and binding order (group-0 bindings 1 to 5).
pub const TEXTURE_NAMES: [&str; 5] = ["table", "sigma", "albedo", "cdf", "xcdf"];

/// Largest width or height accepted by the readers (Direct3D 12's 2D texture limit).
pub const MAX_DIMENSION: u32 = 16384;
/// Largest number of array layers accepted by the readers (Direct3D 12's limit).
pub const MAX_LAYERS: u32 = 2048;
/// Largest texel payload accepted by the readers.
pub const MAX_BYTES: u64 = 1 << 30;
/// Largest sidecar accepted by [`read_textures`].
const MAX_SIDECAR_BYTES: u64 = 1 << 20;

/// Texel formats of the texture files.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum TexelFormat {
    #[serde(rename = "RGBA16F")]
    Rgba16F,
    #[serde(rename = "R16F")]
    R16F,
    #[serde(rename = "RGBA32F")]
    Rgba32F,
    #[serde(rename = "R32F")]
    R32F,
}

impl TexelFormat {
    /// Every format, for the containers' code → format lookups.
    pub const ALL: [TexelFormat; 4] = [
        TexelFormat::Rgba16F,
        TexelFormat::R16F,
        TexelFormat::Rgba32F,
        TexelFormat::R32F,
    ];

    /// The format's code in container `c`: the DXGI_FORMAT of DDS or the VkFormat of KTX2
    /// (R16G16B16A16_FLOAT 10 / VK_FORMAT_R16G16B16A16_SFLOAT 97, R16_FLOAT 54 / R16_SFLOAT
    /// 76, R32G32B32A32_FLOAT 2 / R32G32B32A32_SFLOAT 109, R32_FLOAT 41 / R32_SFLOAT 100).
    pub fn code(self, c: Container) -> u32 {
        let (dxgi, vk) = match self {
            TexelFormat::Rgba16F => (10, 97),
            TexelFormat::R16F => (54, 76),
            TexelFormat::Rgba32F => (2, 109),
            TexelFormat::R32F => (41, 100),
        };
        match c {
            Container::Dds => dxgi,
            Container::Ktx2 => vk,
        }
    }

    /// The format whose code in container `c` is `v`.
    pub fn from_code(c: Container, v: u32) -> Option<TexelFormat> {
        TexelFormat::ALL.into_iter().find(|f| f.code(c) == v)
    }

    pub fn channels(self) -> usize {
        match self {
            TexelFormat::R16F | TexelFormat::R32F => 1,
            _ => 4,
        }
    }
    /// Bytes of one channel.
    pub fn type_size(self) -> usize {
        match self {
            TexelFormat::Rgba32F | TexelFormat::R32F => 4,
            _ => 2,
        }
    }
    pub fn bytes_per_texel(self) -> usize {
        self.channels() * self.type_size()
    }
}

/// One 2D-array texture: `layers` images of `width × height` texels, layer-major, rows from
/// y = 0, little-endian.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    pub format: TexelFormat,
    pub width: u32,
    pub height: u32,
    pub layers: u32,
    pub data: Vec<u8>,
}

impl Texture {
    /// The texture whose texels are `bytes[offset..]`, which must be exactly `len` bytes
    /// (`bytes.len() ≥ offset`); else the container's `Truncated` or `TrailingBytes` error.
    pub fn from_texels(
        container: &'static str,
        (format, width, height, layers): (TexelFormat, u32, u32, u32),
        bytes: &[u8],
        offset: usize,
        len: u64,
    ) -> Result<Texture, TextureError> {
        let have = (bytes.len() - offset) as u64;
        if have < len {
            return Err(TextureError::Truncated {
                container,
                need: offset as u64 + len,
                have: bytes.len() as u64,
            });
        }
        if have > len {
            return Err(TextureError::TrailingBytes {
                container,
                extra: have - len,
            });
        }
        Ok(Texture {
            format,
            width,
            height,
            layers,
            data: bytes[offset..].to_vec(),
        })
    }
}

/// What is wrong with a texture file or its sidecar.
#[derive(Debug, thiserror::Error)]
pub enum TextureError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("not a {container} file (wrong magic bytes)")]
    BadMagic { container: &'static str },
    #[error("truncated {container} file: {have} bytes, {need} needed")]
    Truncated {
        container: &'static str,
        need: u64,
        have: u64,
    },
    #[error("{container} header: {what}")]
    BadHeader {
        container: &'static str,
        what: &'static str,
    },
    #[error("{container}: texel format {code} is not one fiberlut writes")]
    UnsupportedFormat { container: &'static str, code: u32 },
    #[error("{container}: {what} is {value}, the limit is {limit}")]
    TooLarge {
        container: &'static str,
        what: &'static str,
        value: u64,
        limit: u64,
    },
    #[error("{container}: {extra} bytes after the texels")]
    TrailingBytes { container: &'static str, extra: u64 },
    #[error("KTX2: the data format descriptor is not the one of VkFormat {vk_format}")]
    DfdMismatch { vk_format: u32 },
    #[error("{file}: BLAKE3 hash differs from the sidecar's (the file was altered)")]
    HashMismatch { file: String },
    #[error("texture sidecar: {0}")]
    Sidecar(String),
    #[error("table: {0}")]
    Table(String),
}

/// Validate texture dimensions against the readers' limits; returns the payload's bytes.
pub fn check_dims(
    container: &'static str,
    width: u32,
    height: u32,
    layers: u32,
    format: TexelFormat,
) -> Result<u64, TextureError> {
    for (what, v, limit) in [
        ("width", width, MAX_DIMENSION),
        ("height", height, MAX_DIMENSION),
        ("layer count", layers, MAX_LAYERS),
    ] {
        if v == 0 {
            return Err(TextureError::BadHeader {
                container,
                what: "a dimension is zero",
            });
        }
        if v > limit {
            return Err(TextureError::TooLarge {
                container,
                what,
                value: v as u64,
                limit: limit as u64,
            });
        }
    }
    let len = width as u64 * height as u64 * layers as u64 * format.bytes_per_texel() as u64;
    if len > MAX_BYTES {
        return Err(TextureError::TooLarge {
            container,
            what: "texel bytes",
            value: len,
            limit: MAX_BYTES,
        });
    }
    Ok(len)
}

/// The container of the texture files.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Container {
    Dds,
    Ktx2,
}

impl Container {
    pub fn extension(self) -> &'static str {
        match self {
            Container::Dds => "dds",
            Container::Ktx2 => "ktx2",
        }
    }
    pub fn encode(self, t: &Texture) -> Vec<u8> {
        match self {
            Container::Dds => super::dds::encode(t),
            Container::Ktx2 => super::ktx2::encode(t),
        }
    }
    pub fn decode(self, bytes: &[u8]) -> Result<Texture, TextureError> {
        match self {
            Container::Dds => super::dds::decode(bytes),
            Container::Ktx2 => super::ktx2::decode(bytes),
        }
    }
}

/// One axis of the sidecar: the `.flut` axis and the f32 grid the shader locates in.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SidecarAxis {
    pub name: String,
    /// `param`, `theta_i`, `theta_o` or `phi`.
    pub role: String,
    /// `linear` or `sin`.
    pub warp: String,
    pub lo: f64,
    pub hi: f64,
    pub nodes: u32,
}

/// One texture file of the sidecar.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SidecarTexture {
    /// One of [`TEXTURE_NAMES`] (the shader's `flut_table`, `flut_sigma`, `flut_albedo`,
    /// `flut_cdf`, `flut_xcdf`).
    pub name: String,
    /// File name, in the sidecar's folder.
    pub file: String,
    pub format: TexelFormat,
    pub dimension: String,
    pub width: u32,
    pub height: u32,
    pub layers: u32,
    /// Group-0 binding of the shader.
    pub binding: u32,
    /// Meaning of each channel (R, G, B, A, as many as the format has).
    pub channels: Vec<String>,
    pub x: String,
    pub y: String,
    pub layer: String,
    /// BLAKE3 of the whole file, hex.
    pub blake3: String,
}

/// The sidecar JSON of a material's texture files (docs/engines.md, "Texture files").
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sidecar {
    /// Format version of this sidecar ([`SIDECAR_VERSION`]).
    pub fiberlut_textures: u32,
    /// `dds` or `ktx2`.
    pub container: String,
    pub material: String,
    /// `lobe` or `dense`.
    pub representation: String,
    pub color_channels: u8,
    /// Stored lobes in slot order (`r`, `tt`, `trt`, `res`).
    pub lobes: Vec<String>,
    pub theta_i_mirror: bool,
    /// P, the number of parameter-node combinations.
    pub param_nodes: u32,
    /// Axes in storage order (params…, theta_i, [theta_o,] phi).
    pub axes: Vec<SidecarAxis>,
    /// Precision of the `.flut` values (`f16`: the 16-bit textures are exact).
    pub stored_precision: String,
    pub textures: Vec<SidecarTexture>,
    /// The shader's `FlutMaterial` uniform block, 64 little-endian 32-bit words (256 bytes;
    /// word offsets in docs/engines.md, "Bindings").
    pub uniform_words: Vec<u32>,
    /// The material's `.flut` metadata.
    pub metadata: MaterialMeta,
}

/// A material's five textures and its uniform block, in the texture files' formats.
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialTextures {
    pub table: Texture,
    pub sigma: Texture,
    pub albedo: Texture,
    pub cdf: Texture,
    pub xcdf: Texture,
    pub uniform: [u32; UNIFORM_WORDS],
}

impl MaterialTextures {
    /// The textures in [`TEXTURE_NAMES`] order.
    pub fn in_order(&self) -> [&Texture; 5] {
        [
            &self.table,
            &self.sigma,
            &self.albedo,
            &self.cdf,
            &self.xcdf,
        ]
    }
}

/// Little-endian bytes of f32 values.
fn f32_bytes<'a>(values: impl Iterator<Item = &'a f32>) -> Vec<u8> {
    values.flat_map(|v| v.to_le_bytes()).collect()
}

fn half_bytes(
    values: impl Iterator<Item = f32>,
    precision: Dtype,
) -> Result<Vec<u8>, TextureError> {
    let mut out = Vec::new();
    for v in values {
        let h = f16::from_f32(v);
        // f16 tables convert exactly; an f32 value beyond the f16 range is refused.
        if !h.is_finite() && v.is_finite() {
            return Err(TextureError::Table(format!(
                "the {precision:?} value {v:e} does not fit a 16-bit float texture"
            )));
        }
        out.extend_from_slice(&h.to_le_bytes());
    }
    Ok(out)
}

/// The texture-file form of `m` (from [`Material::gpu_tables`]).
pub fn material_textures(m: &Material) -> Result<MaterialTextures, TextureError> {
    let t: GpuTables = m.gpu_tables();
    let grey_dense = t.representation == Representation::Dense && m.meta().color_channels == 1;
    let p = t.precision;
    let table = if grey_dense {
        Texture {
            format: TexelFormat::R16F,
            width: t.width,
            height: t.height,
            layers: t.layers,
            data: half_bytes(t.table.iter().map(|x| x[0]), p)?,
        }
    } else {
        Texture {
            format: TexelFormat::Rgba16F,
            width: t.width,
            height: t.height,
            layers: t.layers,
            data: half_bytes(t.table.iter().flatten().copied(), p)?,
        }
    };
    let (sw, sh, sl) = if t.sigma.len() == 1 {
        (1, 1, 1)
    } else {
        (t.width, t.height, t.layers)
    };
    let sigma = Texture {
        format: TexelFormat::R16F,
        width: sw,
        height: sh,
        layers: sl,
        data: half_bytes(t.sigma.iter().copied(), p)?,
    };
    let albedo = Texture {
        format: TexelFormat::Rgba32F,
        width: t.albedo_width,
        height: 1,
        layers: t.albedo_layers,
        data: f32_bytes(t.albedo.iter().flatten()),
    };
    let cdf = Texture {
        format: TexelFormat::R32F,
        width: t.width,
        height: t.height,
        layers: t.layers,
        data: f32_bytes(t.cdf.iter()),
    };
    let (xw, xl) = if t.xcdf.len() == 1 {
        (1, 1)
    } else {
        (t.xcdf_width, t.layers)
    };
    let xcdf = Texture {
        format: TexelFormat::R32F,
        width: xw,
        height: 1,
        layers: xl,
        data: f32_bytes(t.xcdf.iter()),
    };
    let mut uniform = t.uniform;
    uniform[TABLE_GREY] = grey_dense as u32;
    Ok(MaterialTextures {
        table,
        sigma,
        albedo,
        cdf,
        xcdf,
        uniform,
    })
}

fn role_name(r: AxisRole) -> &'static str {
    match r {
        AxisRole::Param => "param",
        AxisRole::ThetaI => "theta_i",
        AxisRole::ThetaO => "theta_o",
        AxisRole::Phi => "phi",
    }
}

/// Texture names, bindings and channel meanings, for the sidecar.
fn describe(m: &Material, name: &str, fmt: TexelFormat) -> (u32, Vec<String>, [String; 3]) {
    let lobe = m.representation() == Representation::Lobe;
    let grey = m.meta().color_channels == 1;
    let s = |v: &[&str]| v.iter().map(|c| c.to_string()).collect::<Vec<_>>();
    let table_axes = if lobe {
        [
            "phi node".to_string(),
            "theta_i node".to_string(),
            "slot * param_nodes + parameter node".to_string(),
        ]
    } else {
        [
            "phi node".to_string(),
            "theta_o node (uniform in sin theta_o)".to_string(),
            "(slot * param_nodes + parameter node) * theta_i nodes + theta_i node".to_string(),
        ]
    };
    match name {
        "table" => {
            let ch = match (lobe, grey, fmt) {
                (true, false, _) => s(&["N.R", "N.G", "N.B", "cone_offset"]),
                (true, true, _) => s(&["N", "N", "N", "cone_offset"]),
                (false, _, TexelFormat::R16F) => s(&["S"]),
                (false, _, _) => s(&["S.R", "S.G", "S.B", "zero"]),
            };
            (1, ch, table_axes)
        }
        "sigma" => {
            if lobe {
                (2, s(&["sigma"]), table_axes)
            } else {
                (
                    2,
                    s(&["unused (zero)"]),
                    ["0".into(), "0".into(), "0".into()],
                )
            }
        }
        "albedo" => (
            3,
            s(&["A.R", "A.G", "A.B", "A.mean"]),
            [
                "theta_i node".into(),
                "0".into(),
                "slot * param_nodes + parameter node".into(),
            ],
        ),
        "cdf" => (
            4,
            s(&["integral of the mean channel over phi from 0 to the node (trapezoids)"]),
            table_axes,
        ),
        _ => {
            if lobe {
                (
                    5,
                    s(&["unused (zero)"]),
                    ["0".into(), "0".into(), "0".into()],
                )
            } else {
                let [_, _, layer] = table_axes;
                (
                    5,
                    s(&["integral over sin theta_o up to the node of the cdf rows' totals"]),
                    ["theta_o node".into(), "0".into(), layer],
                )
            }
        }
    }
}

/// One encoded texture file: its name (`<stem>.<texture>.<ext>`) and its bytes.
pub type EncodedFile = (String, Vec<u8>);

/// Encode `m`'s textures in `container`: the files and the sidecar naming them.
pub fn encode_material(
    m: &Material,
    stem: &str,
    container: Container,
) -> Result<(Vec<EncodedFile>, Sidecar), TextureError> {
    let tex = material_textures(m)?;
    let meta = m.meta();
    let mut files = Vec::new();
    let mut entries = Vec::new();
    for (name, t) in TEXTURE_NAMES.into_iter().zip(tex.in_order()) {
        let file = format!("{stem}.{name}.{}", container.extension());
        let bytes = container.encode(t);
        let mut h = Hasher::new();
        h.update(&bytes);
        let (binding, channels, [x, y, layer]) = describe(m, name, t.format);
        entries.push(SidecarTexture {
            name: name.into(),
            file: file.clone(),
            format: t.format,
            dimension: "2d_array".into(),
            width: t.width,
            height: t.height,
            layers: t.layers,
            binding,
            channels,
            x,
            y,
            layer,
            blake3: h.finalize().to_hex().to_string(),
        });
        files.push((file, bytes));
    }
    let lobes = Lobe::ALL
        .into_iter()
        .filter(|l| m.lobes().contains(*l))
        .map(|l| l.name().to_string())
        .collect();
    let sidecar = Sidecar {
        fiberlut_textures: SIDECAR_VERSION,
        container: container.extension().into(),
        material: m.name().into(),
        representation: match m.representation() {
            Representation::Lobe => "lobe".into(),
            Representation::Dense => "dense".into(),
        },
        color_channels: meta.color_channels,
        lobes,
        theta_i_mirror: meta.theta_i_mirror,
        param_nodes: tex.uniform[fiberlut::lut::gpu_layout::uniform::PARAM_NODES],
        axes: meta
            .axes
            .iter()
            .map(|a| SidecarAxis {
                name: a.name.clone(),
                role: role_name(a.role).into(),
                warp: match a.warp {
                    Warp::Linear => "linear".into(),
                    Warp::Sin => "sin".into(),
                },
                lo: a.lo,
                hi: a.hi,
                nodes: a.nodes,
            })
            .collect(),
        stored_precision: match meta.array.dtype {
            Dtype::F16 => "f16".into(),
            Dtype::F32 => "f32".into(),
        },
        textures: entries,
        uniform_words: tex.uniform.to_vec(),
        metadata: meta.clone(),
    };
    Ok((files, sidecar))
}

/// The sidecar's file name for `stem` (`<stem>.<ext>.json`).
pub fn sidecar_name(stem: &str, container: Container) -> String {
    format!("{stem}.{}.json", container.extension())
}

/// Write the texture files and the sidecar of a single-material `.flut` file into `dir`
/// (each atomically, the sidecar last); returns the file names written.
pub fn write_table_textures(
    dir: &Path,
    stem: &str,
    flut: &[u8],
    container: Container,
) -> Result<Vec<String>, TextureError> {
    let aligned = AlignedBytes::copy_from(flut);
    let lut =
        Lut::from_bytes(aligned.as_bytes()).map_err(|e| TextureError::Table(e.to_string()))?;
    let m = lut
        .materials()
        .first()
        .ok_or_else(|| TextureError::Table("the table holds no material".into()))?;
    let (files, sidecar) = encode_material(m, stem, container)?;
    let io = |p: &Path| {
        let path = p.display().to_string();
        move |source| TextureError::Io { path, source }
    };
    let mut names = Vec::new();
    for (name, bytes) in &files {
        let p = dir.join(name);
        write_atomic(&p, bytes).map_err(io(&p))?;
        names.push(name.clone());
    }
    let name = sidecar_name(stem, container);
    let p = dir.join(&name);
    let mut json =
        serde_json::to_string_pretty(&sidecar).map_err(|e| TextureError::Sidecar(e.to_string()))?;
    json.push('\n');
    write_atomic(&p, json.as_bytes()).map_err(io(&p))?;
    names.push(name);
    Ok(names)
}

fn read_limited(path: &Path, limit: u64) -> Result<Vec<u8>, TextureError> {
    use std::io::Read;
    let io = |source| TextureError::Io {
        path: path.display().to_string(),
        source,
    };
    let f = std::fs::File::open(path).map_err(io)?;
    let mut bytes = Vec::new();
    f.take(limit + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > limit {
        return Err(TextureError::TooLarge {
            container: "file",
            what: "file size",
            value: bytes.len() as u64,
            limit,
        });
    }
    Ok(bytes)
}

/// Read a sidecar and its texture files (in [`TEXTURE_NAMES`] order), checking each file's
/// hash, header and dimensions against the sidecar.
pub fn read_textures(sidecar_path: &Path) -> Result<(Sidecar, Vec<Texture>), TextureError> {
    let text = read_limited(sidecar_path, MAX_SIDECAR_BYTES)?;
    let sidecar: Sidecar =
        serde_json::from_slice(&text).map_err(|e| TextureError::Sidecar(e.to_string()))?;
    if sidecar.fiberlut_textures != SIDECAR_VERSION {
        return Err(TextureError::Sidecar(format!(
            "version {} is not {SIDECAR_VERSION} (re-export the textures with this fiberlut)",
            sidecar.fiberlut_textures
        )));
    }
    let container = match sidecar.container.as_str() {
        "dds" => Container::Dds,
        "ktx2" => Container::Ktx2,
        other => {
            return Err(TextureError::Sidecar(format!(
                "unknown container '{other}'"
            )))
        }
    };
    if sidecar.uniform_words.len() != UNIFORM_WORDS {
        return Err(TextureError::Sidecar(format!(
            "{} uniform words, {UNIFORM_WORDS} expected",
            sidecar.uniform_words.len()
        )));
    }
    let names: Vec<&str> = sidecar.textures.iter().map(|t| t.name.as_str()).collect();
    if names != TEXTURE_NAMES {
        return Err(TextureError::Sidecar(format!(
            "textures {names:?}, expected {TEXTURE_NAMES:?}"
        )));
    }
    let dir = sidecar_path.parent().unwrap_or(Path::new("."));
    let mut out = Vec::new();
    for e in &sidecar.textures {
        // A plain file name in the sidecar's folder, never a path elsewhere.
        if e.file.is_empty() || e.file.contains(['/', '\\']) || e.file.starts_with('.') {
            return Err(TextureError::Sidecar(format!(
                "texture file name '{}' is not a plain file name",
                e.file
            )));
        }
        let path = dir.join(&e.file);
        let bytes = read_limited(&path, MAX_BYTES + 4096)?;
        let mut h = Hasher::new();
        h.update(&bytes);
        if h.finalize().to_hex().as_str() != e.blake3 {
            return Err(TextureError::HashMismatch {
                file: path.display().to_string(),
            });
        }
        let t = container.decode(&bytes)?;
        if (t.format, t.width, t.height, t.layers) != (e.format, e.width, e.height, e.layers) {
            return Err(TextureError::Sidecar(format!(
                "{}: {:?} {}×{}×{} in the file, {:?} {}×{}×{} in the sidecar",
                e.file,
                t.format,
                t.width,
                t.height,
                t.layers,
                e.format,
                e.width,
                e.height,
                e.layers
            )));
        }
        out.push(t);
    }
    Ok((sidecar, out))
}
