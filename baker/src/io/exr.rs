//! EXR output for engines and artists, and a size-checked reader.
//!
//! Files are lossless (ZIP, 16 scan lines per block), f16 channels, one part ("layer") per
//! image, written in increasing line order on one thread so the bytes are deterministic
//! (parallel compression and `LineOrder::Unspecified` make the bytes vary). All
//! metadata travels in one `Bytes` attribute (type hint `fiberlut/json`) holding UTF-8 JSON:
//! the exr crate stores custom attributes in a hash map, so two or more would be written in
//! a random order, and its `Text` panics on characters above U+00FF.

use std::path::Path;

use exr::prelude::*;
use half::f16;
use smallvec::SmallVec;

use super::atomic::write_atomic_with;

/// Name of the image attribute holding the JSON metadata.
pub const METADATA_ATTRIBUTE: &str = "fiberlut";
/// Type hint of the metadata attribute.
pub const METADATA_TYPE: &str = "fiberlut/json";

/// One part of an EXR file: a `width × height` image with named f16 channels, row-major
/// (x fastest).
#[derive(Clone, Debug, PartialEq)]
pub struct Part {
    pub name: String,
    pub width: usize,
    pub height: usize,
    /// (channel name, width·height samples).
    pub channels: Vec<(String, Vec<f16>)>,
}

/// Errors of the EXR path.
#[derive(Debug, thiserror::Error)]
pub enum ExrError {
    #[error("{0}")]
    Exr(#[from] exr::error::Error),
    #[error("cannot write {path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("EXR part '{part}' channel '{channel}' has {got} samples, expected {want}")]
    ChannelSize {
        part: String,
        channel: String,
        got: usize,
        want: usize,
    },
    #[error("EXR file declares {bytes} bytes of pixels, over the budget of {budget} bytes")]
    OverBudget { bytes: u64, budget: u64 },
    #[error("EXR file has no fiberlut metadata attribute")]
    NoMetadata,
    #[error("EXR part '{part}' channel '{channel}' is not f16")]
    NotHalf { part: String, channel: String },
}

/// Write `parts` and the JSON `metadata` to `path` atomically.
pub fn write_exr(path: &Path, parts: &[Part], metadata: &str) -> std::result::Result<(), ExrError> {
    let mut layers = Vec::with_capacity(parts.len());
    let mut max = Vec2(1, 1);
    for p in parts {
        let want = p.width * p.height;
        let mut list: SmallVec<[AnyChannel<FlatSamples>; 4]> = SmallVec::new();
        for (name, data) in &p.channels {
            if data.len() != want {
                return Err(ExrError::ChannelSize {
                    part: p.name.clone(),
                    channel: name.clone(),
                    got: data.len(),
                    want,
                });
            }
            list.push(AnyChannel::new(
                name.as_str(),
                FlatSamples::F16(data.clone()),
            ));
        }
        let encoding = Encoding {
            compression: Compression::ZIP16,
            blocks: Blocks::ScanLines,
            line_order: LineOrder::Increasing,
        };
        layers.push(Layer::new(
            Vec2(p.width, p.height),
            LayerAttributes::named(p.name.as_str()),
            encoding,
            AnyChannels::sort(list),
        ));
        max = Vec2(max.0.max(p.width), max.1.max(p.height));
    }
    let mut attributes = ImageAttributes::new(IntegerBounds::from_dimensions(max));
    attributes.other.insert(
        Text::from(METADATA_ATTRIBUTE),
        AttributeValue::Bytes {
            type_hint: Text::from(METADATA_TYPE),
            bytes: SmallVec::from_slice(metadata.as_bytes()),
        },
    );
    let image = Image::from_layers(attributes, layers);
    let mut buffer = Vec::new();
    image
        .write()
        .non_parallel()
        .to_buffered(std::io::Cursor::new(&mut buffer))?;
    write_atomic_with(path, |w| std::io::Write::write_all(w, &buffer)).map_err(|source| {
        ExrError::Io {
            path: path.display().to_string(),
            source,
        }
    })
}

/// A file read back by [`read_exr`].
#[derive(Clone, Debug, PartialEq)]
pub struct ExrFile {
    pub parts: Vec<Part>,
    pub metadata: String,
}

/// Read an EXR file written by [`write_exr`] from memory, refusing files whose declared
/// pixel data exceeds `budget` bytes *before* any pixel is read (a crafted 817-byte file
/// once made the exr crate allocate 3.5 GB).
pub fn read_exr(bytes: &[u8], budget: u64) -> std::result::Result<ExrFile, ExrError> {
    let meta = exr::meta::MetaData::read_from_buffered(std::io::Cursor::new(bytes), true)?;
    let mut total: u64 = 0;
    for h in &meta.headers {
        let px = (h.layer_size.0 as u64).saturating_mul(h.layer_size.1 as u64);
        let per_px: u64 = h
            .channels
            .list
            .iter()
            .map(|c| c.sample_type.bytes_per_sample() as u64)
            .sum();
        total = total.saturating_add(px.saturating_mul(per_px));
    }
    if total > budget {
        return Err(ExrError::OverBudget {
            bytes: total,
            budget,
        });
    }
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .all_layers()
        .all_attributes()
        .from_buffered(std::io::Cursor::new(bytes))?;
    // Image-level attributes are stored in every part's header; the reader hands them back
    // as part attributes.
    let key = Text::from(METADATA_ATTRIBUTE);
    let found = image.attributes.other.get(&key).or_else(|| {
        image
            .layer_data
            .first()
            .and_then(|l| l.attributes.other.get(&key))
    });
    let metadata = match found {
        Some(AttributeValue::Bytes { bytes, .. }) => String::from_utf8_lossy(bytes).into_owned(),
        _ => return Err(ExrError::NoMetadata),
    };
    let mut parts = Vec::new();
    for layer in &image.layer_data {
        let name = layer
            .attributes
            .layer_name
            .as_ref()
            .map(|t| t.to_string())
            .unwrap_or_default();
        let mut channels = Vec::new();
        for c in &layer.channel_data.list {
            match &c.sample_data {
                FlatSamples::F16(v) => channels.push((c.name.to_string(), v.clone())),
                _ => {
                    return Err(ExrError::NotHalf {
                        part: name.clone(),
                        channel: c.name.to_string(),
                    })
                }
            }
        }
        parts.push(Part {
            name,
            width: layer.size.0,
            height: layer.size.1,
            channels,
        });
    }
    Ok(ExrFile { parts, metadata })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_parts() -> Vec<Part> {
        let ch = |k: f32| {
            (0..12)
                .map(|i| f16::from_f32(k + i as f32 * 0.25))
                .collect::<Vec<_>>()
        };
        vec![
            Part {
                name: "r".into(),
                width: 4,
                height: 3,
                channels: vec![
                    ("N.R".into(), ch(0.0)),
                    ("N.G".into(), ch(1.0)),
                    ("cone".into(), ch(-1.0)),
                ],
            },
            Part {
                name: "tt".into(),
                width: 4,
                height: 3,
                channels: vec![("N.R".into(), ch(2.0))],
            },
        ]
    }

    #[test]
    fn round_trip_and_deterministic_bytes() {
        // Not mc::exr_out's folder: that test runs in parallel in this process and removes
        // its folder (sharing one made this test fail intermittently).
        let dir = std::env::temp_dir().join(format!("fiberlut-io-exr-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (a, b) = (dir.join("a.exr"), dir.join("b.exr"));
        let meta = "{\"material\":\"café ☕\"}";
        write_exr(&a, &sample_parts(), meta).unwrap();
        write_exr(&b, &sample_parts(), meta).unwrap();
        let (ba, bb) = (std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
        assert_eq!(ba, bb, "EXR bytes must be deterministic");
        let back = read_exr(&ba, 1 << 20).unwrap();
        assert_eq!(back.metadata, meta);
        let mut want = sample_parts();
        for p in &mut want {
            p.channels.sort_by(|x, y| x.0.cmp(&y.0));
        }
        assert_eq!(back.parts, want);
        assert!(matches!(
            read_exr(&ba, 10),
            Err(ExrError::OverBudget { .. })
        ));
        assert!(read_exr(&ba[..ba.len() / 2], 1 << 20).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
