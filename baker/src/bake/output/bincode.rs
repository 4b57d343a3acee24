//! The optional bincode export (cargo feature `bincode`), for pipelines that asked for it:
//! a serde encoding of the same table data as the `.flut` file (its metadata and its values
//! widened to f32), with bincode 2.0.1.
//!
//! `.flut` stays the native format (docs/format.md explains why): it is read in place
//! without decoding, its layout is specified byte for byte, and it carries checksums. bincode
//! 3.0.0 on crates.io is a tombstone and the crate is unmaintained (RUSTSEC-2025-0141), and
//! 2.0.1 aborts the process on a hostile length prefix unless decoding has a limit — so it is
//! pinned, kept out of the runtime, and [`decode`] always passes one.

use fiberlut::format::Metadata;
use fiberlut::{AlignedBytes, Lut};
use serde::{Deserialize, Serialize};

/// Tag at the start of every export, so a reader can tell what it holds.
pub const FORMAT_TAG: &str = "fiberlut-bincode-1";
/// Largest input [`decode`] accepts (bytes); bincode refuses to allocate beyond it.
pub const DECODE_LIMIT: usize = 1 << 28;

/// The exported data.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BincodeTable {
    pub format: String,
    pub metadata: Metadata,
    /// Per material, its stored values in the `.flut` array order, as f32.
    pub values: Vec<Vec<f32>>,
}

/// Encode the table held in `flut` bytes.
pub fn encode(flut: &[u8]) -> Result<Vec<u8>, String> {
    let aligned = AlignedBytes::copy_from(flut);
    let lut = Lut::from_bytes(aligned.as_bytes()).map_err(|e| e.to_string())?;
    let t = BincodeTable {
        format: FORMAT_TAG.into(),
        metadata: lut.metadata().clone(),
        values: lut
            .materials()
            .iter()
            .map(|m| m.stored_values().collect())
            .collect(),
    };
    bincode::serde::encode_to_vec(&t, bincode::config::standard()).map_err(|e| e.to_string())
}

/// Decode an export, never allocating more than [`DECODE_LIMIT`].
pub fn decode(bytes: &[u8]) -> Result<BincodeTable, String> {
    let (t, used): (BincodeTable, usize) = bincode::serde::decode_from_slice(
        bytes,
        bincode::config::standard().with_limit::<DECODE_LIMIT>(),
    )
    .map_err(|e| format!("not a fiberlut bincode export: {e}"))?;
    if used != bytes.len() {
        return Err(format!(
            "not a fiberlut bincode export: {} trailing bytes",
            bytes.len() - used
        ));
    }
    if t.format != FORMAT_TAG {
        return Err(format!(
            "not a fiberlut bincode export: format tag '{}'",
            t.format
        ));
    }
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use fiberlut::builder::{LobeNode, LutBuilder, MaterialSpec};
    use fiberlut::format::Provenance;
    use fiberlut::Rgb;

    fn table() -> Vec<u8> {
        let mut spec = MaterialSpec::new("t", "analytic-test");
        spec.theta_i.nodes = 4;
        spec.phi_nodes = 5;
        let mut b = LutBuilder::new(Provenance {
            baker: "test".into(),
            input_hash: "h".into(),
        });
        b.add_lobe_material(&spec, |p| {
            [LobeNode {
                n: Rgb::splat(0.1 + 0.01 * p.phi),
                theta_cone: -p.theta_i,
                v: 0.01,
            }; 4]
        })
        .unwrap();
        b.to_bytes().unwrap()
    }

    #[test]
    fn round_trip_holds_the_flut_values() {
        let flut = table();
        let t = decode(&encode(&flut).unwrap()).unwrap();
        let aligned = AlignedBytes::copy_from(&flut);
        let lut = Lut::from_bytes(aligned.as_bytes()).unwrap();
        assert_eq!(&t.metadata, lut.metadata());
        assert_eq!(
            t.values[0],
            lut.materials()[0].stored_values().collect::<Vec<_>>()
        );
    }

    #[test]
    fn hostile_input_is_an_error_not_an_abort() {
        // A length prefix claiming ~2^60 elements: without the limit bincode 2.0.1 would try
        // to allocate it and abort the process.
        let hostile = [
            0x12u8, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0x0f, 0x01, 0x02, 0x03,
        ];
        assert!(decode(&hostile).is_err());
        let mut good = encode(&table()).unwrap();
        good.truncate(good.len() - 3);
        assert!(decode(&good)
            .unwrap_err()
            .contains("not a fiberlut bincode export"));
    }
}
