//! KTX 2.0 files (the Khronos texture container) for the uncompressed float 2D-array textures
//! of [`crate::io::texture`] (Bevy and Godot import them).
//!
//! Layout (KTX File Format Specification 2.0, §3): the 12-byte identifier, the header
//! (`vkFormat`, `typeSize`, pixel width, height, depth 0, `layerCount` = layers, one face, one
//! level, no supercompression), the index, one level-index entry, the data format descriptor
//! (DFD: one Khronos basic descriptor block, colour model RGBSDA, BT.709 primaries, linear
//! transfer, one sample per channel, signed float, bounds −1.0 and 1.0 as the Khronos Data
//! Format Specification §5.6 prescribes for float formats), one key/value pair
//! (`KTXwriter`), padding to the texel alignment, then the level's texels: layer 0, layer 1,
//! … each row-major, little-endian.
//!
//! The writer's bytes depend only on the texture. The reader accepts only that subset and
//! checks the DFD against the one the format requires, so an altered descriptor is named.

use super::texture::{check_dims, Container, TexelFormat, Texture, TextureError};

/// The KTX 2.0 file identifier.
pub const IDENTIFIER: [u8; 12] = [
    0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32, 0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A,
];
/// Identifier, header (9 words) and index (4 words, 2 double words).
const HEADER_LEN: usize = 12 + 9 * 4 + 4 * 4 + 2 * 8;
/// One level-index entry: byteOffset, byteLength, uncompressedByteLength.
const LEVEL_INDEX_LEN: usize = 24;
const WRITER_KEY: &str = "KTXwriter";
const WRITER_VALUE: &str = "fiberlut-bake";

/// The data format descriptor of `f` (including its leading total-size word).
///
/// Basic descriptor block (Khronos Data Format Specification 1.3, §5): vendor 0 (Khronos),
/// type 0 (basic), version 2, block size 24 + 16 · samples; colour model 1 (RGBSDA),
/// primaries 1 (BT.709), transfer 1 (linear), flags 0 (straight alpha); a 1 × 1 × 1 × 1
/// texel block of `bytes_per_texel` bytes in plane 0. Each sample: bit offset, bit length − 1,
/// channel id (0 R, 1 G, 2 B, 15 A) with the qualifiers FLOAT (0x80) and SIGNED (0x40), then
/// its position (0) and the lower and upper bounds −1.0 and 1.0 as f32 bits.
pub fn dfd(f: TexelFormat) -> Vec<u8> {
    let (channels, bits): (&[u32], u32) = match f {
        TexelFormat::Rgba16F => (&[0, 1, 2, 15], 16),
        TexelFormat::R16F => (&[0], 16),
        TexelFormat::Rgba32F => (&[0, 1, 2, 15], 32),
        TexelFormat::R32F => (&[0], 32),
    };
    let block_size = 24 + 16 * channels.len() as u32;
    let mut w = Vec::new();
    let mut u32le = |v: u32| w.extend_from_slice(&v.to_le_bytes());
    u32le(4 + block_size); // dfdTotalSize
    u32le(0); // vendorId 0 | descriptorType 0 << 17
    u32le(2 | (block_size << 16)); // versionNumber 2 | descriptorBlockSize
    u32le(1 | (1 << 8) | (1 << 16)); // RGBSDA | BT709 | LINEAR | flags 0
    u32le(0); // texel block dimensions 1 × 1 × 1 × 1 (stored minus one)
    u32le(f.bytes_per_texel() as u32); // bytesPlane0
    u32le(0); // bytesPlane4..7
    for (k, &ch) in channels.iter().enumerate() {
        let channel_type = ch | 0x80 | 0x40;
        u32le((k as u32 * bits) | ((bits - 1) << 16) | (channel_type << 24));
        u32le(0); // sample position
        u32le((-1.0f32).to_bits()); // sampleLower
        u32le(1.0f32.to_bits()); // sampleUpper
    }
    w
}

/// The key/value data: one `KTXwriter` entry, padded to 4 bytes.
fn kvd() -> Vec<u8> {
    let kv_len = WRITER_KEY.len() + 1 + WRITER_VALUE.len() + 1;
    let mut w = Vec::new();
    w.extend_from_slice(&(kv_len as u32).to_le_bytes());
    w.extend_from_slice(WRITER_KEY.as_bytes());
    w.push(0);
    w.extend_from_slice(WRITER_VALUE.as_bytes());
    w.push(0);
    while w.len() % 4 != 0 {
        w.push(0);
    }
    w
}

/// Offsets of the parts of a file for format `f`: (dfd, kvd, level data).
fn offsets(f: TexelFormat) -> (usize, usize, usize) {
    let dfd_off = HEADER_LEN + LEVEL_INDEX_LEN;
    let kvd_off = dfd_off + dfd(f).len();
    // Level data is aligned to lcm(texel size, 4) (specification §3.9.7).
    let align = f.bytes_per_texel().max(4);
    let data_off = (kvd_off + kvd().len()).div_ceil(align) * align;
    (dfd_off, kvd_off, data_off)
}

/// The KTX2 file of `t`.
pub fn encode(t: &Texture) -> Vec<u8> {
    let (dfd_off, kvd_off, data_off) = offsets(t.format);
    let dfd = dfd(t.format);
    let kvd = kvd();
    let mut w = Vec::with_capacity(data_off + t.data.len());
    w.extend_from_slice(&IDENTIFIER);
    let u32le = |w: &mut Vec<u8>, v: u32| w.extend_from_slice(&v.to_le_bytes());
    let u64le = |w: &mut Vec<u8>, v: u64| w.extend_from_slice(&v.to_le_bytes());
    u32le(&mut w, t.format.code(Container::Ktx2));
    u32le(&mut w, t.format.type_size() as u32);
    u32le(&mut w, t.width);
    u32le(&mut w, t.height);
    u32le(&mut w, 0); // pixelDepth: a 2D texture
    u32le(&mut w, t.layers); // layerCount: an array texture
    u32le(&mut w, 1); // faceCount
    u32le(&mut w, 1); // levelCount
    u32le(&mut w, 0); // supercompressionScheme: none
    u32le(&mut w, dfd_off as u32);
    u32le(&mut w, dfd.len() as u32);
    u32le(&mut w, kvd_off as u32);
    u32le(&mut w, kvd.len() as u32);
    u64le(&mut w, 0); // sgdByteOffset
    u64le(&mut w, 0); // sgdByteLength
    u64le(&mut w, data_off as u64);
    u64le(&mut w, t.data.len() as u64);
    u64le(&mut w, t.data.len() as u64);
    w.extend_from_slice(&dfd);
    w.extend_from_slice(&kvd);
    w.resize(data_off, 0);
    w.extend_from_slice(&t.data);
    w
}

/// Read a KTX2 file written by [`encode`].
pub fn decode(bytes: &[u8]) -> Result<Texture, TextureError> {
    if bytes.len() < 12 || bytes[..12] != IDENTIFIER {
        return Err(TextureError::BadMagic { container: "KTX2" });
    }
    let truncated = |need: usize| TextureError::Truncated {
        container: "KTX2",
        need: need as u64,
        have: bytes.len() as u64,
    };
    if bytes.len() < HEADER_LEN + LEVEL_INDEX_LEN {
        return Err(truncated(HEADER_LEN + LEVEL_INDEX_LEN));
    }
    let u32at = |o: usize| u32::from_le_bytes(bytes[o..o + 4].try_into().expect("4 bytes"));
    let u64at = |o: usize| u64::from_le_bytes(bytes[o..o + 8].try_into().expect("8 bytes"));
    let bad = |what: &'static str| TextureError::BadHeader {
        container: "KTX2",
        what,
    };
    let code = u32at(12);
    let format =
        TexelFormat::from_code(Container::Ktx2, code).ok_or(TextureError::UnsupportedFormat {
            container: "KTX2",
            code,
        })?;
    if u32at(16) != format.type_size() as u32 {
        return Err(bad("typeSize does not match vkFormat"));
    }
    let (width, height) = (u32at(20), u32at(24));
    if u32at(28) != 0 {
        return Err(bad("pixelDepth is not 0 (3D textures are not written)"));
    }
    let layers = u32at(32);
    if u32at(36) != 1 || u32at(40) != 1 {
        return Err(bad("faceCount or levelCount is not 1"));
    }
    if u32at(44) != 0 {
        return Err(bad("supercompressionScheme is not 0"));
    }
    let (dfd_off, kvd_off, data_off) = offsets(format);
    let want_dfd = dfd(format);
    let want_kvd = kvd();
    if u32at(48) as usize != dfd_off || u32at(52) as usize != want_dfd.len() {
        return Err(bad("the DFD's offset or length is not the one written"));
    }
    if u32at(56) as usize != kvd_off || u32at(60) as usize != want_kvd.len() {
        return Err(bad(
            "the key/value data's offset or length is not the one written",
        ));
    }
    if u64at(64) != 0 || u64at(72) != 0 {
        return Err(bad("supercompression global data is present"));
    }
    let len = check_dims("KTX2", width, height, layers, format)?;
    if u64at(80) != data_off as u64 || u64at(88) != len || u64at(96) != len {
        return Err(bad("the level index does not match the dimensions"));
    }
    if bytes.len() < data_off {
        return Err(truncated(data_off));
    }
    if bytes[dfd_off..kvd_off] != want_dfd[..] {
        return Err(TextureError::DfdMismatch { vk_format: code });
    }
    if bytes[kvd_off..kvd_off + want_kvd.len()] != want_kvd[..] {
        return Err(bad("the key/value data is not the one written"));
    }
    let shape = (format, width, height, layers);
    Texture::from_texels("KTX2", shape, bytes, data_off, len)
}
