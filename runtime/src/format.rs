//! The `.flut` file format: fixed header, postcard metadata, 64-byte-aligned arrays
//! (specified in docs/format.md), its checksum, and the load errors.

use alloc::string::String;
use alloc::vec::Vec;
use core::fmt;

use serde::{Deserialize, Serialize};

/// The first 8 bytes of every `.flut` file.
pub const MAGIC: [u8; 8] = *b"FIBERLUT";
/// The format version this crate reads and writes.
pub const FORMAT_VERSION: u32 = 1;
/// Written as a little-endian u32; a big-endian writer would produce other bytes.
pub const ENDIAN_TAG: u32 = 0x0A0B_0C0D;
/// Size of the fixed header in bytes.
pub const HEADER_LEN: usize = 80;
/// Alignment (bytes, relative to the file start) of the payload and of every array.
pub const ARRAY_ALIGN: usize = 64;
/// Largest metadata block a reader accepts (bytes).
pub const MAX_METADATA_LEN: u64 = 1 << 24;
/// Most extra parameter axes (besides θi, θo, φ) a material may have.
pub const MAX_PARAM_AXES: usize = 3;
/// Most materials in one file.
pub const MAX_MATERIALS: usize = 4096;
/// Largest stored lobe width σ = √v, radians. At σ = 1000 (v = 1e6) M_c is uniform in
/// sin θo to within 1e-6; it also keeps σ well inside f16 range (65504).
pub const SIGMA_MAX: f64 = 1000.0;
/// Most nodes on one axis.
pub const MAX_NODES: u32 = 1 << 16;

/// 64-bit FNV-1a of `bytes` (offset basis 0xcbf29ce484222325, prime 0x100000001b3).
///
/// Every step (xor a byte, multiply by an odd constant mod 2⁶⁴) is a bijection of the state,
/// so any change confined to one byte always changes the hash.
pub(crate) fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Element type of a stored array (little-endian IEEE 754).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Dtype {
    /// binary16 (2 bytes)
    F16,
    /// binary32 (4 bytes)
    F32,
}

impl Dtype {
    pub const fn size(self) -> usize {
        match self {
            Dtype::F16 => 2,
            Dtype::F32 => 4,
        }
    }
    pub const fn name(self) -> &'static str {
        match self {
            Dtype::F16 => "f16",
            Dtype::F32 => "f32",
        }
    }
}

/// How a material's scattering is stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Representation {
    /// Per lobe over (params…, θi, φ) nodes: N (RGB), θcone, σ = √v; S = N · M_c(θo | θcone, σ²).
    Lobe,
    /// Per lobe over (params…, θi, θo, φ) nodes: S (RGB).
    Dense,
}

impl Representation {
    pub const fn name(self) -> &'static str {
        match self {
            Representation::Lobe => "lobe",
            Representation::Dense => "dense",
        }
    }
    /// Values per node record with `color` colour channels (1 or 3): N…, θcone + θi, σ for
    /// the lobe form; S… for the dense form.
    pub const fn record_len(self, color: usize) -> usize {
        match self {
            Representation::Lobe => color + 2,
            Representation::Dense => color,
        }
    }
}

/// What an axis indexes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum AxisRole {
    /// An extra material parameter (beta, melanin, …), interpolated at run time.
    Param,
    /// Incident longitudinal angle θi, radians.
    ThetaI,
    /// Outgoing longitudinal angle θo, radians (dense form only).
    ThetaO,
    /// Relative azimuth φ ∈ [0, π], radians (stored folded by mirror symmetry).
    Phi,
}

/// How node values relate to the axis variable: nodes are uniform in warp(value).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Warp {
    /// Uniform in the value itself.
    Linear,
    /// Uniform in sin(value) (angles only).
    Sin,
}

impl Warp {
    pub const fn name(self) -> &'static str {
        match self {
            Warp::Linear => "linear",
            Warp::Sin => "sin",
        }
    }
}

/// One table axis: `nodes` nodes uniform in warp(value) from warp(lo) to warp(hi).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// `theta_i`, `theta_o`, `phi`, or the parameter's name (`beta`, `eumelanin`, …).
    pub name: String,
    pub role: AxisRole,
    pub warp: Warp,
    pub lo: f64,
    pub hi: f64,
    pub nodes: u32,
}

/// A named model parameter: one value, an RGB triple, or `[lo, hi]` when baked as an axis.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Param {
    pub name: String,
    pub values: Vec<f64>,
}

impl Param {
    pub fn new(name: &str, values: &[f64]) -> Self {
        Param {
            name: String::from(name),
            values: values.to_vec(),
        }
    }
}

/// Where a material's array lies: `offset` bytes from the payload start, `len` elements.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ArrayRef {
    pub dtype: Dtype,
    pub offset: u64,
    pub len: u64,
}

/// Who made the file from what.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct Provenance {
    /// Name and version of the writer, e.g. `fiberlut-bake 0.1.0`.
    pub baker: String,
    /// Content hash of the bake's inputs (manifest, model version, seeds), as text.
    pub input_hash: String,
}

/// One material's metadata.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MaterialMeta {
    pub name: String,
    /// Model the table was baked from (`deon14`, `mc`, `analytic-test`, …).
    pub model: String,
    pub params: Vec<Param>,
    pub representation: Representation,
    /// Stored lobes, as [`crate::Lobe::index`] values, strictly increasing.
    pub lobes: Vec<u8>,
    /// Axes in storage order: params…, theta_i, (theta_o,) phi (the last varies fastest).
    pub axes: Vec<Axis>,
    /// θi axis covers θi ≥ 0 only; S(−θi, −θo, φ) = S(θi, θo, φ) gives the rest (α = 0).
    pub theta_i_mirror: bool,
    pub array: ArrayRef,
    /// Colour channels of N (lobe form) or S (dense form): 3 (RGB), or 1 when every stored
    /// value is grey (r = g = b, e.g. no or grey absorption), which the builder detects.
    pub color_channels: u8,
}

/// The metadata block (postcard-encoded).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Metadata {
    pub provenance: Provenance,
    pub materials: Vec<MaterialMeta>,
}

/// The fixed header, decoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Header {
    pub version: u32,
    /// Number of materials (must equal the metadata's).
    pub material_count: u32,
    pub metadata_offset: u64,
    pub metadata_len: u64,
    pub payload_offset: u64,
    pub payload_len: u64,
    pub metadata_hash: u64,
    pub payload_hash: u64,
}

impl Header {
    /// Serialize to the 80 header bytes (the header hash is computed here).
    #[cfg(feature = "std")]
    pub fn to_bytes(self) -> [u8; HEADER_LEN] {
        let mut b = [0u8; HEADER_LEN];
        b[0..8].copy_from_slice(&MAGIC);
        b[8..12].copy_from_slice(&self.version.to_le_bytes());
        b[12..16].copy_from_slice(&ENDIAN_TAG.to_le_bytes());
        b[16..20].copy_from_slice(&(HEADER_LEN as u32).to_le_bytes());
        b[20..24].copy_from_slice(&self.material_count.to_le_bytes());
        b[24..32].copy_from_slice(&self.metadata_offset.to_le_bytes());
        b[32..40].copy_from_slice(&self.metadata_len.to_le_bytes());
        b[40..48].copy_from_slice(&self.payload_offset.to_le_bytes());
        b[48..56].copy_from_slice(&self.payload_len.to_le_bytes());
        b[56..64].copy_from_slice(&self.metadata_hash.to_le_bytes());
        b[64..72].copy_from_slice(&self.payload_hash.to_le_bytes());
        let h = fnv1a64(&b[0..72]);
        b[72..80].copy_from_slice(&h.to_le_bytes());
        b
    }

    /// Parse and check the header of a whole file (`bytes` is the entire file).
    pub fn parse(bytes: &[u8]) -> Result<Header, LoadError> {
        if bytes.len() < HEADER_LEN {
            return Err(LoadError::TooShort {
                len: bytes.len(),
                need: HEADER_LEN,
            });
        }
        let u32_at = |o: usize| {
            let mut a = [0u8; 4];
            a.copy_from_slice(&bytes[o..o + 4]);
            u32::from_le_bytes(a)
        };
        let u64_at = |o: usize| {
            let mut a = [0u8; 8];
            a.copy_from_slice(&bytes[o..o + 8]);
            u64::from_le_bytes(a)
        };
        if bytes[0..8] != MAGIC {
            return Err(LoadError::BadMagic);
        }
        let stored = u64_at(72);
        let computed = fnv1a64(&bytes[0..72]);
        if stored != computed {
            return Err(LoadError::Checksum {
                part: "header",
                stored,
                computed,
            });
        }
        let tag = u32_at(12);
        if tag != ENDIAN_TAG {
            return Err(LoadError::BadEndianness(tag));
        }
        let version = u32_at(8);
        if version != FORMAT_VERSION {
            return Err(LoadError::UnsupportedVersion(version));
        }
        if u32_at(16) as usize != HEADER_LEN {
            return Err(LoadError::BadHeader("header length field is not 80"));
        }
        let h = Header {
            version,
            material_count: u32_at(20),
            metadata_offset: u64_at(24),
            metadata_len: u64_at(32),
            payload_offset: u64_at(40),
            payload_len: u64_at(48),
            metadata_hash: u64_at(56),
            payload_hash: u64_at(64),
        };
        if h.material_count == 0 || h.material_count as usize > MAX_MATERIALS {
            return Err(LoadError::BadHeader("material count must be 1 to 4096"));
        }
        if h.metadata_offset != HEADER_LEN as u64 {
            return Err(LoadError::BadHeader(
                "metadata does not start right after the header",
            ));
        }
        if h.metadata_len == 0 || h.metadata_len > MAX_METADATA_LEN {
            return Err(LoadError::BadHeader("metadata length out of range"));
        }
        let md_end = h.metadata_offset + h.metadata_len;
        if h.payload_offset % ARRAY_ALIGN as u64 != 0 {
            return Err(LoadError::BadHeader(
                "payload offset is not a multiple of 64",
            ));
        }
        if h.payload_offset < md_end || h.payload_offset - md_end >= ARRAY_ALIGN as u64 {
            return Err(LoadError::BadHeader(
                "payload offset is not the first multiple of 64 after the metadata",
            ));
        }
        let total = h.payload_offset.checked_add(h.payload_len);
        if total != Some(bytes.len() as u64) {
            return Err(LoadError::LengthMismatch {
                expected: total.unwrap_or(u64::MAX),
                actual: bytes.len(),
            });
        }
        Ok(h)
    }
}

/// Why a file could not be loaded. Every malformed input gives one of these, never a panic.
#[derive(Clone, Debug, PartialEq)]
pub enum LoadError {
    /// Fewer bytes than the header needs.
    TooShort { len: usize, need: usize },
    /// The first 8 bytes are not `FIBERLUT`.
    BadMagic,
    /// The endianness tag is not 0x0A0B0C0D read little-endian.
    BadEndianness(u32),
    /// A format version this reader does not know.
    UnsupportedVersion(u32),
    /// A header field is inconsistent.
    BadHeader(&'static str),
    /// The file is not as long as the header says (truncated or with trailing bytes).
    LengthMismatch { expected: u64, actual: usize },
    /// A stored checksum does not match the bytes (`part`: header, metadata or payload).
    Checksum {
        part: &'static str,
        stored: u64,
        computed: u64,
    },
    /// The metadata block is not valid postcard for the schema.
    Metadata(postcard::Error),
    /// The metadata is well-formed but describes an invalid table.
    Invalid { material: usize, what: &'static str },
    /// A stored value lies outside its documented range.
    BadValue {
        material: usize,
        index: usize,
        value: f32,
        what: &'static str,
    },
    /// The buffer's address does not allow an in-place view of an array.
    Misaligned { material: usize, required: usize },
}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LoadError::TooShort { len, need } => {
                write!(f, "file too short: {len} bytes, the header needs {need}")
            }
            LoadError::BadMagic => f.write_str("not a .flut file (bad magic)"),
            LoadError::BadEndianness(t) => write!(f, "bad endianness tag {t:#010x}"),
            LoadError::UnsupportedVersion(v) => {
                write!(
                    f,
                    "unsupported format version {v} (this reader knows {FORMAT_VERSION})"
                )
            }
            LoadError::BadHeader(w) => write!(f, "bad header: {w}"),
            LoadError::LengthMismatch { expected, actual } => write!(
                f,
                "file is {actual} bytes but the header says {expected} (truncated or trailing data)"
            ),
            LoadError::Checksum {
                part,
                stored,
                computed,
            } => write!(
                f,
                "{part} checksum mismatch: stored {stored:#018x}, computed {computed:#018x} (corrupted file)"
            ),
            LoadError::Metadata(e) => write!(f, "metadata does not decode: {e}"),
            LoadError::Invalid { material, what } => {
                write!(f, "material {material}: invalid table: {what}")
            }
            LoadError::BadValue {
                material,
                index,
                value,
                what,
            } => write!(
                f,
                "material {material}: element {index} = {value}: {what}"
            ),
            LoadError::Misaligned { material, required } => write!(
                f,
                "material {material}: array is not {required}-byte aligned in memory; load from an \
                 aligned buffer (fiberlut::include_flut!, fiberlut::AlignedBytes::copy_from)"
            ),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for LoadError {}
