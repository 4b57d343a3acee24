//! Aligned byte buffers for zero-copy loading.
//!
//! [`crate::Lut::from_bytes`] views the stored arrays in place, which needs the buffer's
//! address to be aligned for the element type (2 bytes for f16, 4 for f32; arrays sit at
//! 64-byte multiples from the file start). `include_bytes!` data and `Vec<u8>` give no such
//! guarantee; a memory map (page-aligned) always does.

use alloc::vec::Vec;

/// A wrapper that aligns its content to 64 bytes (used by [`crate::include_flut!`]).
#[repr(C, align(64))]
pub struct Aligned64<B: ?Sized>(pub B);

/// Embed a `.flut` file in the binary, 64-byte aligned, as a `&'static [u8]` that
/// [`crate::Lut::from_bytes`] can view without copying.
///
/// ```ignore
/// let lut = fiberlut::Lut::from_bytes(fiberlut::include_flut!("hair.flut"))?;
/// ```
#[macro_export]
macro_rules! include_flut {
    ($path:expr) => {{
        static ALIGNED: &$crate::Aligned64<[u8]> = &$crate::Aligned64(*include_bytes!($path));
        &ALIGNED.0
    }};
}

/// A heap buffer aligned to 8 bytes, for a **copy** of a file that came in an unaligned
/// buffer (this is the crate's only copying path, and it is explicit).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct AlignedBytes {
    blocks: Vec<u64>,
    len: usize,
}

impl AlignedBytes {
    /// Copy `bytes` into a new aligned buffer.
    pub fn copy_from(bytes: &[u8]) -> Self {
        let mut blocks = alloc::vec![0u64; bytes.len().div_ceil(8)];
        bytemuck::cast_slice_mut::<u64, u8>(&mut blocks)[..bytes.len()].copy_from_slice(bytes);
        AlignedBytes {
            blocks,
            len: bytes.len(),
        }
    }

    /// The bytes (the address is a multiple of 8).
    pub fn as_bytes(&self) -> &[u8] {
        &bytemuck::cast_slice::<u64, u8>(&self.blocks)[..self.len]
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}
