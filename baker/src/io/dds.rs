//! DirectDraw Surface (DDS) files with the DX10 extension header, for the uncompressed float
//! 2D-array textures of [`crate::io::texture`] (Unreal, Unity and Godot import them).
//!
//! Layout (Microsoft's "DDS file layout" reference): the magic `"DDS "`, the 124-byte
//! `DDS_HEADER`, whose pixel format names the FourCC `DX10`, the 20-byte `DDS_HEADER_DXT10`
//! (DXGI format, resource dimension `TEXTURE2D`, array size = layers, alpha mode `CUSTOM`:
//! the fourth channel is data, not opacity), then the texels: layer 0's one mip level, layer
//! 1's, … each row-major, little-endian, no row padding (rows of whole texels need none).
//!
//! The writer emits exactly one byte string per texture (every reserved field zero). The
//! reader accepts only that subset (the formats of [`TexelFormat`], one mip level, a 2D array)
//! and rejects anything else with a named [`TextureError`]; its size limits keep a hostile
//! header from requesting an oversized allocation.

use super::texture::{check_dims, Container, TexelFormat, Texture, TextureError};

const MAGIC: &[u8; 4] = b"DDS ";
/// Size of `DDS_HEADER` (excluding the magic) and of its `DDS_PIXELFORMAT`.
const HEADER_SIZE: u32 = 124;
const PIXELFORMAT_SIZE: u32 = 32;
/// Magic + DDS_HEADER + DDS_HEADER_DXT10.
pub const PREFIX_LEN: usize = 4 + HEADER_SIZE as usize + 20;

// DDS_HEADER.dwFlags: CAPS | HEIGHT | WIDTH | PITCH | PIXELFORMAT | MIPMAPCOUNT.
const DDSD_CAPS: u32 = 0x1;
const DDSD_HEIGHT: u32 = 0x2;
const DDSD_WIDTH: u32 = 0x4;
const DDSD_PITCH: u32 = 0x8;
const DDSD_PIXELFORMAT: u32 = 0x1000;
const DDSD_MIPMAPCOUNT: u32 = 0x20000;
const FLAGS: u32 =
    DDSD_CAPS | DDSD_HEIGHT | DDSD_WIDTH | DDSD_PITCH | DDSD_PIXELFORMAT | DDSD_MIPMAPCOUNT;
/// DDS_PIXELFORMAT.dwFlags: DDPF_FOURCC.
const DDPF_FOURCC: u32 = 0x4;
/// DDS_HEADER.dwCaps: DDSCAPS_TEXTURE.
const DDSCAPS_TEXTURE: u32 = 0x1000;
/// D3D10_RESOURCE_DIMENSION_TEXTURE2D.
const DIMENSION_TEXTURE2D: u32 = 3;
/// DDS_ALPHA_MODE_CUSTOM: the fourth channel is not transparency.
const ALPHA_MODE_CUSTOM: u32 = 4;

/// The DDS file of `t`.
pub fn encode(t: &Texture) -> Vec<u8> {
    let bpp = t.format.bytes_per_texel() as u32;
    let mut w = Vec::with_capacity(PREFIX_LEN + t.data.len());
    let mut u32le = |v: u32| w.extend_from_slice(&v.to_le_bytes());
    // DDS_HEADER
    u32le(u32::from_le_bytes(*MAGIC));
    u32le(HEADER_SIZE);
    u32le(FLAGS);
    u32le(t.height);
    u32le(t.width);
    u32le(t.width * bpp); // dwPitchOrLinearSize: bytes per row
    u32le(0); // dwDepth (not a volume)
    u32le(1); // dwMipMapCount
    for _ in 0..11 {
        u32le(0); // dwReserved1
    }
    // DDS_PIXELFORMAT
    u32le(PIXELFORMAT_SIZE);
    u32le(DDPF_FOURCC);
    u32le(u32::from_le_bytes(*b"DX10"));
    for _ in 0..5 {
        u32le(0); // RGB bit count and masks: unused with a FourCC
    }
    u32le(DDSCAPS_TEXTURE);
    for _ in 0..4 {
        u32le(0); // dwCaps2 (no cube, no volume), dwCaps3, dwCaps4, dwReserved2
    }
    // DDS_HEADER_DXT10
    u32le(t.format.code(Container::Dds));
    u32le(DIMENSION_TEXTURE2D);
    u32le(0); // miscFlag
    u32le(t.layers); // arraySize
    u32le(ALPHA_MODE_CUSTOM);
    w.extend_from_slice(&t.data);
    w
}

fn word(b: &[u8], i: usize) -> u32 {
    u32::from_le_bytes(b[4 * i..4 * i + 4].try_into().expect("4 bytes"))
}

/// Read a DDS file written by [`encode`].
pub fn decode(bytes: &[u8]) -> Result<Texture, TextureError> {
    if bytes.len() < 4 || &bytes[..4] != MAGIC {
        return Err(TextureError::BadMagic { container: "DDS" });
    }
    if bytes.len() < PREFIX_LEN {
        return Err(TextureError::Truncated {
            container: "DDS",
            need: PREFIX_LEN as u64,
            have: bytes.len() as u64,
        });
    }
    let h = &bytes[4..PREFIX_LEN];
    let bad = |what: &'static str| {
        Err(TextureError::BadHeader {
            container: "DDS",
            what,
        })
    };
    if word(h, 0) != HEADER_SIZE {
        return bad("DDS_HEADER.dwSize is not 124");
    }
    if word(h, 1) != FLAGS {
        return bad("DDS_HEADER.dwFlags is not CAPS|HEIGHT|WIDTH|PITCH|PIXELFORMAT|MIPMAPCOUNT");
    }
    let (height, width) = (word(h, 2), word(h, 3));
    if word(h, 5) != 0 {
        return bad("dwDepth is not 0 (volume textures are not written)");
    }
    if word(h, 6) != 1 {
        return bad("dwMipMapCount is not 1");
    }
    if (7..18).any(|i| word(h, i) != 0) {
        return bad("dwReserved1 is not zero");
    }
    if word(h, 18) != PIXELFORMAT_SIZE || word(h, 19) != DDPF_FOURCC {
        return bad("the pixel format is not a FourCC format");
    }
    if word(h, 20) != u32::from_le_bytes(*b"DX10") {
        return bad("the FourCC is not DX10");
    }
    if (21..26).any(|i| word(h, i) != 0) {
        return bad("the pixel format's bit masks are not zero");
    }
    if word(h, 26) != DDSCAPS_TEXTURE || (27..31).any(|i| word(h, i) != 0) {
        return bad("dwCaps is not TEXTURE alone (cube maps and volumes are not written)");
    }
    let format = TexelFormat::from_code(Container::Dds, word(h, 31)).ok_or(
        TextureError::UnsupportedFormat {
            container: "DDS",
            code: word(h, 31),
        },
    )?;
    if word(h, 32) != DIMENSION_TEXTURE2D {
        return bad("the resource dimension is not TEXTURE2D");
    }
    if word(h, 33) != 0 {
        return bad("miscFlag is not 0");
    }
    let layers = word(h, 34);
    if word(h, 35) != ALPHA_MODE_CUSTOM {
        return bad("the alpha mode is not CUSTOM");
    }
    if word(h, 4) as u64 != width as u64 * format.bytes_per_texel() as u64 {
        return bad("dwPitchOrLinearSize is not width × bytes per texel");
    }
    let len = check_dims("DDS", width, height, layers, format)?;
    let shape = (format, width, height, layers);
    Texture::from_texels("DDS", shape, bytes, PREFIX_LEN, len)
}
