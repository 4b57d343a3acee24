//! The shard file (`.fls`): the partial results of one shard of a sharded bake
//! (docs/distributed.md), self-describing and checksummed.
//!
//! Little-endian throughout; f64 values are stored as their IEEE-754 bits, so partial sums
//! survive bit for bit.
//!
//! ```text
//! offset  size  field
//! 0       8     magic "FLUTSHRD"
//! 8       4     shard format version (u32) = SHARD_FORMAT_VERSION
//! 12      8     body length B (u64)
//! 20      B     body
//! 20 + B  32    blake3 of bytes [0, 20 + B)
//! ```
//!
//! The body: four strings (u64 length + UTF-8): the baker's name and version, the manifest
//! hash (hex), the manifest's path as given to the shard's bake, the manifest's text; then
//! u32 shard index, u32 shard count, u64 units in the whole bake, u64 first and u64 one past
//! the last unit of this shard; then u64 record count and the records. A record is u32
//! material index, u8 kind and its payload:
//!
//! * kind 0, a finished row: u32 parameter node, u32 θi node, node values;
//! * kind 1, Monte Carlo sums: u32 parameter node, u32 θi node, u32 first batch, u32 end
//!   batch, sums;
//! * kind 2, a whole material: u32 θi, φ and θo nodes of its resolution, node values.
//!
//! Node values are u8 form (0 lobe, 1 dense), u64 count n, then n nodes of 4 lobes × (N_r,
//! N_g, N_b, θcone, v) (lobe) or 4 lobes × (S_r, S_g, S_b) (dense). Sums are u8 form; lobe:
//! u64 n, n × 3 f64 (Σw), u64 m, m × 4 f64 (Σw̄, Σw̄², Σw̄ s, Σw̄ s²); dense: u64 n, n × 3 f64.
//!
//! Reading is hostile-input safe: the file size is bounded before it is read, the checksum is
//! verified before the body is parsed, every count is checked against the bytes left before
//! anything is allocated, and every f64 must be finite.

use std::path::Path;

use fiberlut::Rgb;

use crate::bake::compute::mc_source::McSums;
use crate::bake::compute::parts::Part;
use crate::bake::types::{NodeValues, Res};
use crate::model::LobeParams;

/// First bytes of a shard file.
pub const MAGIC: [u8; 8] = *b"FLUTSHRD";
/// Layout version of shard files; a file of another version is refused.
pub const SHARD_FORMAT_VERSION: u32 = 1;
/// Largest shard file read, bytes (16 GiB).
pub const MAX_SHARD_BYTES: u64 = 16 << 30;
/// Largest manifest text a shard may carry, bytes.
pub const MAX_MANIFEST_BYTES: u64 = 16 << 20;

const HEAD: usize = 20;
const CHECKSUM: usize = 32;

/// What a shard is: which bake, which baker, which part.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ShardHeader {
    /// `fiberlut-bake VERSION` of the baker that wrote it.
    pub baker: String,
    /// Hash of the manifest text and its resolved plan (`bake::shard::manifest_hash`), hex.
    pub manifest_hash: String,
    /// The manifest's path as given to the shard's bake (for messages only).
    pub manifest_path: String,
    /// The manifest's text (a merge re-plans from it).
    pub manifest_text: String,
    /// Shard index I (0-based) and count N.
    pub index: u32,
    pub count: u32,
    /// Units of the whole bake, and the units of this shard (`bake::compute::units`).
    pub units_total: u64,
    pub unit_start: u64,
    pub unit_end: u64,
}

/// A shard: header and the parts of its units, each tagged with its material's index.
#[derive(Clone, Debug, PartialEq)]
pub struct ShardFile {
    pub header: ShardHeader,
    pub records: Vec<(usize, Part)>,
}

/// Why bytes are not a readable shard file.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum DecodeError {
    #[error("not a fiberlut shard file (no FLUTSHRD magic)")]
    Magic,
    #[error("shard format version {found}, this baker reads version {SHARD_FORMAT_VERSION}")]
    Version { found: u32 },
    #[error("truncated: {got} bytes, the header promises {expected}")]
    Truncated { expected: u64, got: u64 },
    #[error("corrupt: the checksum does not match the contents")]
    Checksum,
    #[error("corrupt: {0}")]
    Malformed(String),
}

/// Why a shard file could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    #[error("cannot read shard {path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("shard {path}: {size} bytes is over the {MAX_SHARD_BYTES}-byte limit")]
    TooLarge { path: String, size: u64 },
    #[error("shard {path}: {source}")]
    Decode { path: String, source: DecodeError },
}

/// Read and decode the shard file at `path`.
pub fn read(path: &Path) -> Result<ShardFile, ReadError> {
    let shown = path.display().to_string();
    let io = |source| ReadError::Io {
        path: shown.clone(),
        source,
    };
    let size = std::fs::metadata(path).map_err(io)?.len();
    if size > MAX_SHARD_BYTES {
        return Err(ReadError::TooLarge { path: shown, size });
    }
    let bytes = std::fs::read(path).map_err(io)?;
    decode(&bytes).map_err(|source| ReadError::Decode {
        path: shown,
        source,
    })
}

/// Encode a shard.
pub fn encode(shard: &ShardFile) -> Vec<u8> {
    let mut w = Writer(Vec::new());
    let h = &shard.header;
    for s in [
        &h.baker,
        &h.manifest_hash,
        &h.manifest_path,
        &h.manifest_text,
    ] {
        w.str(s);
    }
    w.u32(h.index);
    w.u32(h.count);
    w.u64(h.units_total);
    w.u64(h.unit_start);
    w.u64(h.unit_end);
    w.u64(shard.records.len() as u64);
    for (job, part) in &shard.records {
        w.u32(*job as u32);
        match part {
            Part::Row {
                combo,
                theta_i,
                values,
            } => {
                w.u8(0);
                w.u32(*combo as u32);
                w.u32(*theta_i as u32);
                w.values(values);
            }
            Part::Sums {
                combo,
                theta_i,
                start,
                end,
                sums,
            } => {
                w.u8(1);
                for x in [combo, theta_i, start, end] {
                    w.u32(*x as u32);
                }
                w.sums(sums);
            }
            Part::Material { res, values } => {
                w.u8(2);
                for x in [res.theta_i, res.phi, res.theta_o] {
                    w.u32(x as u32);
                }
                w.values(values);
            }
        }
    }
    let body = w.0;
    let mut out = Vec::with_capacity(HEAD + body.len() + CHECKSUM);
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&SHARD_FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(body.len() as u64).to_le_bytes());
    out.extend_from_slice(&body);
    let sum = blake3::hash(&out);
    out.extend_from_slice(sum.as_bytes());
    out
}

/// Decode a shard file's bytes.
pub fn decode(bytes: &[u8]) -> Result<ShardFile, DecodeError> {
    if bytes.len() < MAGIC.len() || bytes[..MAGIC.len()] != MAGIC {
        return Err(DecodeError::Magic);
    }
    if bytes.len() < HEAD {
        return Err(DecodeError::Truncated {
            expected: HEAD as u64,
            got: bytes.len() as u64,
        });
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
    if version != SHARD_FORMAT_VERSION {
        return Err(DecodeError::Version { found: version });
    }
    let body_len = u64::from_le_bytes(bytes[12..20].try_into().expect("8 bytes"));
    let expected = (HEAD as u64)
        .saturating_add(body_len)
        .saturating_add(CHECKSUM as u64);
    if bytes.len() as u64 != expected {
        if (bytes.len() as u64) < expected {
            return Err(DecodeError::Truncated {
                expected,
                got: bytes.len() as u64,
            });
        }
        return Err(DecodeError::Malformed(format!(
            "{} bytes after the checksum",
            bytes.len() as u64 - expected
        )));
    }
    let end = HEAD + body_len as usize;
    if blake3::hash(&bytes[..end]).as_bytes() != &bytes[end..] {
        return Err(DecodeError::Checksum);
    }
    let mut r = Reader {
        b: &bytes[HEAD..end],
    };
    let baker = r.str(256, "baker")?;
    let manifest_hash = r.str(256, "manifest hash")?;
    let manifest_path = r.str(1 << 16, "manifest path")?;
    let manifest_text = r.str(MAX_MANIFEST_BYTES, "manifest text")?;
    let index = r.u32()?;
    let count = r.u32()?;
    if count == 0 || index >= count {
        return Err(DecodeError::Malformed(format!(
            "shard index {index} of {count}"
        )));
    }
    let units_total = r.u64()?;
    let unit_start = r.u64()?;
    let unit_end = r.u64()?;
    if unit_start > unit_end || unit_end > units_total {
        return Err(DecodeError::Malformed(format!(
            "units {unit_start}..{unit_end} of {units_total}"
        )));
    }
    // A record takes at least 5 bytes.
    let n = r.count(5, "records")?;
    let mut records = Vec::with_capacity(n);
    for _ in 0..n {
        let job = r.u32()? as usize;
        let part = match r.u8()? {
            0 => Part::Row {
                combo: r.u32()? as usize,
                theta_i: r.u32()? as usize,
                values: r.values()?,
            },
            1 => Part::Sums {
                combo: r.u32()? as usize,
                theta_i: r.u32()? as usize,
                start: r.u32()? as usize,
                end: r.u32()? as usize,
                sums: r.sums()?,
            },
            2 => Part::Material {
                res: Res {
                    theta_i: r.u32()? as usize,
                    phi: r.u32()? as usize,
                    theta_o: r.u32()? as usize,
                },
                values: r.values()?,
            },
            k => return Err(DecodeError::Malformed(format!("unknown record kind {k}"))),
        };
        records.push((job, part));
    }
    if !r.b.is_empty() {
        return Err(DecodeError::Malformed(format!(
            "{} bytes after the last record",
            r.b.len()
        )));
    }
    Ok(ShardFile {
        header: ShardHeader {
            baker,
            manifest_hash,
            manifest_path,
            manifest_text,
            index,
            count,
            units_total,
            unit_start,
            unit_end,
        },
        records,
    })
}

struct Writer(Vec<u8>);

impl Writer {
    fn u8(&mut self, x: u8) {
        self.0.push(x);
    }
    fn u32(&mut self, x: u32) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn u64(&mut self, x: u64) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn f64(&mut self, x: f64) {
        self.0.extend_from_slice(&x.to_bits().to_le_bytes());
    }
    fn str(&mut self, s: &str) {
        self.u64(s.len() as u64);
        self.0.extend_from_slice(s.as_bytes());
    }
    fn values(&mut self, v: &NodeValues) {
        match v {
            NodeValues::Lobe(v) => {
                self.u8(0);
                self.u64(v.len() as u64);
                for node in v {
                    for l in node {
                        for x in [l.n.0[0], l.n.0[1], l.n.0[2], l.cone, l.v] {
                            self.f64(x);
                        }
                    }
                }
            }
            NodeValues::Dense(v) => {
                self.u8(1);
                self.u64(v.len() as u64);
                for node in v {
                    for s in node {
                        for x in s.0 {
                            self.f64(x);
                        }
                    }
                }
            }
        }
    }
    fn sums(&mut self, s: &McSums) {
        match s {
            McSums::Lobe { phi_w, phi_m } => {
                self.u8(0);
                self.u64(phi_w.len() as u64);
                for w in phi_w {
                    w.iter().for_each(|&x| self.f64(x));
                }
                self.u64(phi_m.len() as u64);
                for m in phi_m {
                    m.iter().for_each(|&x| self.f64(x));
                }
            }
            McSums::Dense { hist } => {
                self.u8(1);
                self.u64(hist.len() as u64);
                for w in hist {
                    w.iter().for_each(|&x| self.f64(x));
                }
            }
        }
    }
}

struct Reader<'a> {
    b: &'a [u8],
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], DecodeError> {
        if self.b.len() < n {
            return Err(DecodeError::Malformed(
                "a record runs past the end of the body".into(),
            ));
        }
        let (a, rest) = self.b.split_at(n);
        self.b = rest;
        Ok(a)
    }
    fn u8(&mut self) -> Result<u8, DecodeError> {
        Ok(self.take(1)?[0])
    }
    fn u32(&mut self) -> Result<u32, DecodeError> {
        Ok(u32::from_le_bytes(
            self.take(4)?.try_into().expect("4 bytes"),
        ))
    }
    fn u64(&mut self) -> Result<u64, DecodeError> {
        Ok(u64::from_le_bytes(
            self.take(8)?.try_into().expect("8 bytes"),
        ))
    }
    fn f64(&mut self) -> Result<f64, DecodeError> {
        let x = f64::from_bits(self.u64()?);
        if x.is_finite() {
            Ok(x)
        } else {
            Err(DecodeError::Malformed(format!("non-finite value {x}")))
        }
    }
    /// A count of items of at least `item_bytes` bytes each, checked against the bytes left.
    fn count(&mut self, item_bytes: usize, what: &str) -> Result<usize, DecodeError> {
        let n = self.u64()?;
        if n.saturating_mul(item_bytes as u64) > self.b.len() as u64 {
            return Err(DecodeError::Malformed(format!(
                "{n} {what} do not fit in the {} bytes left",
                self.b.len()
            )));
        }
        Ok(n as usize)
    }
    fn str(&mut self, max: u64, what: &str) -> Result<String, DecodeError> {
        let n = self.count(1, what)?;
        if n as u64 > max {
            return Err(DecodeError::Malformed(format!(
                "{what} of {n} bytes is over the {max}-byte limit"
            )));
        }
        String::from_utf8(self.take(n)?.to_vec())
            .map_err(|_| DecodeError::Malformed(format!("{what} is not UTF-8")))
    }
    fn rgb(&mut self) -> Result<Rgb<f64>, DecodeError> {
        Ok(Rgb([self.f64()?, self.f64()?, self.f64()?]))
    }
    fn values(&mut self) -> Result<NodeValues, DecodeError> {
        match self.u8()? {
            0 => {
                let n = self.count(4 * 5 * 8, "lobe nodes")?;
                let mut v = Vec::with_capacity(n);
                for _ in 0..n {
                    let mut node = [LobeParams::default(); 4];
                    for l in &mut node {
                        *l = LobeParams {
                            n: self.rgb()?,
                            cone: self.f64()?,
                            v: self.f64()?,
                        };
                    }
                    v.push(node);
                }
                Ok(NodeValues::Lobe(v))
            }
            1 => {
                let n = self.count(4 * 3 * 8, "dense nodes")?;
                let mut v = Vec::with_capacity(n);
                for _ in 0..n {
                    v.push([self.rgb()?, self.rgb()?, self.rgb()?, self.rgb()?]);
                }
                Ok(NodeValues::Dense(v))
            }
            k => Err(DecodeError::Malformed(format!("unknown node form {k}"))),
        }
    }
    fn f64s<const K: usize>(&mut self, what: &str) -> Result<Vec<[f64; K]>, DecodeError> {
        let n = self.count(K * 8, what)?;
        let mut v = Vec::with_capacity(n);
        for _ in 0..n {
            let mut a = [0.0; K];
            for x in &mut a {
                *x = self.f64()?;
            }
            v.push(a);
        }
        Ok(v)
    }
    fn sums(&mut self) -> Result<McSums, DecodeError> {
        match self.u8()? {
            0 => Ok(McSums::Lobe {
                phi_w: self.f64s::<3>("phi sums")?,
                phi_m: self.f64s::<4>("phi moments")?,
            }),
            1 => Ok(McSums::Dense {
                hist: self.f64s::<3>("histogram sums")?,
            }),
            k => Err(DecodeError::Malformed(format!("unknown sums form {k}"))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> ShardFile {
        let node = LobeParams {
            n: Rgb([0.25, -0.0, 1e-300]),
            cone: -0.1,
            v: 0.02,
        };
        ShardFile {
            header: ShardHeader {
                baker: "fiberlut-bake test".into(),
                manifest_hash: "ab".repeat(32),
                manifest_path: "scene.toml".into(),
                manifest_text: "[[material]]\n".into(),
                index: 1,
                count: 3,
                units_total: 10,
                unit_start: 4,
                unit_end: 7,
            },
            records: vec![
                (
                    0,
                    Part::Row {
                        combo: 0,
                        theta_i: 4,
                        values: NodeValues::Lobe(vec![[node; 4]; 3]),
                    },
                ),
                (
                    1,
                    Part::Sums {
                        combo: 2,
                        theta_i: 1,
                        start: 5,
                        end: 6,
                        sums: McSums::Lobe {
                            phi_w: vec![[0.1, 0.2, 0.30000000000000004]; 8],
                            phi_m: vec![[1.0, 2.0, f64::MIN_POSITIVE, 4.0]; 8],
                        },
                    },
                ),
                (
                    2,
                    Part::Material {
                        res: Res {
                            theta_i: 8,
                            phi: 9,
                            theta_o: 16,
                        },
                        values: NodeValues::Dense(vec![[Rgb([1.5, 2.5, 3.5]); 4]; 2]),
                    },
                ),
            ],
        }
    }

    #[test]
    fn round_trips_bit_exactly() {
        let s = sample();
        let bytes = encode(&s);
        let back = decode(&bytes).unwrap();
        assert_eq!(back, s);
        // −0 keeps its sign bit (PartialEq alone would not tell).
        let Part::Row {
            values: NodeValues::Lobe(v),
            ..
        } = &back.records[0].1
        else {
            panic!("row")
        };
        assert_eq!(v[0][0].n.0[1].to_bits(), (-0.0f64).to_bits());
        assert_eq!(encode(&back), bytes);
    }

    #[test]
    fn damaged_files_are_refused() {
        let bytes = encode(&sample());
        assert_eq!(decode(b"nope"), Err(DecodeError::Magic));
        assert_eq!(
            decode(&bytes[..8]).unwrap_err(),
            DecodeError::Truncated {
                expected: 20,
                got: 8
            }
        );
        assert!(matches!(
            decode(&bytes[..bytes.len() - 1]),
            Err(DecodeError::Truncated { .. })
        ));
        let mut v = bytes.clone();
        v[8] = 9;
        assert_eq!(decode(&v), Err(DecodeError::Version { found: 9 }));
        let mut v = bytes.clone();
        let k = v.len() / 2;
        v[k] ^= 1;
        assert_eq!(decode(&v), Err(DecodeError::Checksum));
        let mut v = bytes.clone();
        v.push(0);
        assert!(matches!(decode(&v), Err(DecodeError::Malformed(_))));
    }

    /// A body that passes the checksum but lies about its counts must not allocate them.
    #[test]
    fn hostile_counts_are_refused() {
        let mut s = sample();
        s.records.clear();
        let mut bytes = encode(&s);
        // The record count is the last u64 of the body; claim 2^60 records and re-checksum.
        let end = bytes.len() - CHECKSUM;
        bytes[end - 8..end].copy_from_slice(&(1u64 << 60).to_le_bytes());
        let sum = blake3::hash(&bytes[..end]);
        bytes[end..].copy_from_slice(sum.as_bytes());
        let e = decode(&bytes).unwrap_err();
        assert!(
            matches!(&e, DecodeError::Malformed(m) if m.contains("do not fit")),
            "{e}"
        );
    }
}
