//! The `--out FILE.exr` histograms of `fiberlut mc`.
//!
//! One single-part scan-line image, width = bins_phi, height = bins_theta_o, f32, ZIP16
//! (lossless), `LineOrder::Increasing` and a single custom attribute, so the bytes are
//! reproducible (see `crate::io::exr` for why). Channels `r.R r.G r.B tt.R … res.B` hold S (1/sr)
//! per lobe. Pixel (x, y) covers |φ| ∈ [180°·x/L, 180°·(x+1)/L] and
//! sin θo ∈ [1 − 2(y+1)/K, 1 − 2y/K]: the top row looks toward the tip. The attribute
//! `fiberlut_mc` (Text, ASCII) holds the run's parameters as JSON.

use std::path::Path;

use exr::prelude::*;
use fiberlut::Lobe;

use super::{McError, McResult};

/// Write the histograms of `result` to `path`, through a temporary file in the same
/// directory that is renamed into place (no half-written file is ever visible).
pub fn write_histograms(result: &McResult, path: &Path) -> std::result::Result<(), McError> {
    let err = |m: String| McError::Write {
        path: path.display().to_string(),
        message: m,
    };
    let c = &result.config;
    let (kk, ll) = (c.bins_theta_o, c.bins_phi);
    let mut channels: Vec<AnyChannel<FlatSamples>> = Vec::with_capacity(12);
    for l in Lobe::ALL {
        let h = &result.hist[l.index()];
        for (ci, cname) in ["R", "G", "B"].iter().enumerate() {
            let mut v = Vec::with_capacity(kk * ll);
            for y in 0..kk {
                let k = kk - 1 - y;
                for x in 0..ll {
                    v.push(h[k * ll + x][ci] as f32);
                }
            }
            channels.push(AnyChannel::new(
                format!("{}.{}", l.name(), cname).as_str(),
                FlatSamples::F32(v),
            ));
        }
    }
    let meta = format!(
        "{{\"theta_i\":{},\"eta\":{},\"beta\":{},\"alpha\":{},\"sigma_a\":[{},{},{}],\"paths\":{},\"seed\":{},\"projection\":\"{}\",\"unit\":\"1/sr\"}}",
        c.theta_i.to_degrees(),
        c.params.eta,
        c.params.beta,
        c.params.alpha.to_degrees(),
        c.params.sigma_a.0[0],
        c.params.sigma_a.0[1],
        c.params.sigma_a.0[2],
        c.paths,
        c.seed,
        c.projection.name()
    );
    let mut attrs = LayerAttributes::named("mc");
    attrs.other.insert(
        Text::from("fiberlut_mc"),
        AttributeValue::Text(Text::from(meta.as_str())),
    );
    let layer = Layer::new(
        (ll, kk),
        attrs,
        Encoding {
            compression: Compression::ZIP16,
            blocks: Blocks::ScanLines,
            line_order: LineOrder::Increasing,
        },
        AnyChannels::sort(channels.into()),
    );
    let image = Image::from_layer(layer);
    let file_name = path
        .file_name()
        .ok_or_else(|| err("not a file name".into()))?
        .to_string_lossy()
        .into_owned();
    let tmp = path.with_file_name(format!(".{file_name}.tmp{}", std::process::id()));
    let written = image
        .write()
        .non_parallel()
        .to_file(&tmp)
        .map_err(|e| err(e.to_string()));
    if let Err(e) = written {
        let _ = std::fs::remove_file(&tmp);
        return Err(e);
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        err(e.to_string())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mc::{simulate, McConfig};
    use crate::FiberParams;

    #[test]
    fn round_trip_layout_and_values() {
        let mut cfg = McConfig::new(0.5, FiberParams::default(), 20_000);
        cfg.bins_theta_o = 10;
        cfg.bins_phi = 6;
        let r = simulate(&cfg, &|_| {}).unwrap();
        let dir = std::env::temp_dir().join(format!("fiberlut-exr-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("h.exr");
        write_histograms(&r, &path).unwrap();
        let img = read_all_flat_layers_from_file(&path).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(img.layer_data.len(), 1);
        let layer = &img.layer_data[0];
        assert_eq!(layer.size, Vec2(6, 10));
        let names: Vec<String> = layer
            .channel_data
            .list
            .iter()
            .map(|c| c.name.to_string())
            .collect();
        assert_eq!(names.len(), 12);
        assert!(layer
            .attributes
            .other
            .contains_key(&Text::from("fiberlut_mc")));
        for l in Lobe::ALL {
            let ch = layer
                .channel_data
                .list
                .iter()
                .find(|c| c.name.to_string() == format!("{}.G", l.name()))
                .expect("channel present");
            let v: Vec<f32> = ch.sample_data.values_as_f32().collect();
            for y in 0..10 {
                for x in 0..6 {
                    // Top row (y = 0) is the highest sin θo bin.
                    let want = r.hist[l.index()][(9 - y) * 6 + x][1] as f32;
                    assert_eq!(v[y * 6 + x], want, "{l} ({x}, {y})");
                }
            }
        }
    }
}
