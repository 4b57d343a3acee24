//! Tables loaded from a memory-mapped file (feature `mmap`): the operating system pages the
//! arrays in on demand and [`crate::Lut::from_bytes`] views them in place, so nothing is read or
//! copied up front.
//!
//! ```no_run
//! let map = fiberlut::mmap::MappedFile::open("hair.flut")?;
//! let lut = map.lut()?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::fs::File;
use std::path::Path;

use crate::{LoadError, Lut};

/// A `.flut` file mapped read-only into memory. Mappings start on a page boundary, so the
/// arrays are aligned as [`Lut::from_bytes`] requires.
pub struct MappedFile {
    map: memmap2::Mmap,
}

impl MappedFile {
    /// Map `path` read-only.
    ///
    /// The file must not be modified or truncated while it is mapped: the operating system
    /// would change the bytes under the loaded table (a truncation can even raise SIGBUS). This
    /// is the usual contract of memory-mapped assets; renderers load tables they own.
    pub fn open(path: impl AsRef<Path>) -> std::io::Result<MappedFile> {
        let file = File::open(path)?;
        // SAFETY: memmap2 requires that the mapped file is not changed while the map lives
        // (undefined behaviour otherwise). That is a documented precondition of this function;
        // every access then goes through `&[u8]` views that the loader validates and checksums.
        #[allow(unsafe_code)]
        let map = unsafe { memmap2::Mmap::map(&file)? };
        Ok(MappedFile { map })
    }

    /// The mapped bytes.
    pub fn bytes(&self) -> &[u8] {
        &self.map
    }

    /// Load the table in place.
    pub fn lut(&self) -> Result<Lut<'_>, LoadError> {
        Lut::from_bytes(&self.map)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mapped_table_equals_in_memory_table() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/small.flut");
        let map = MappedFile::open(&path).unwrap();
        let lut = map.lut().unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let copy = crate::AlignedBytes::copy_from(&bytes);
        let lut2 = Lut::from_bytes(copy.as_bytes()).unwrap();
        assert_eq!(lut.metadata(), lut2.metadata());
        let q = crate::Query::FULL;
        let (a, b) = (&lut.materials()[0], &lut2.materials()[0]);
        assert_eq!(
            a.eval(&q, 0.3, -0.2, 1.0).total,
            b.eval(&q, 0.3, -0.2, 1.0).total
        );
        assert!(MappedFile::open("/nonexistent/table.flut").is_err());
    }
}
