//! `fiberlut inspect FILE`: what a table file holds (docs/cli.md).

use std::collections::BTreeMap;
use std::path::PathBuf;

use anyhow::Context;
use clap::Args;
use fiberlut::format::AxisRole;
use fiberlut::{AlignedBytes, Lobe, Lut};
use serde::Serialize;

#[derive(Args, Debug)]
pub struct InspectArgs {
    /// A .flut table
    pub file: PathBuf,
    /// Print one JSON document
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct AxisJson {
    name: String,
    nodes: u32,
    #[serde(skip_serializing_if = "Option::is_none")]
    warp: Option<&'static str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    range: Option<[f64; 2]>,
}

#[derive(Serialize)]
struct MaterialJson {
    name: String,
    model: String,
    representation: &'static str,
    params: BTreeMap<String, serde_json::Value>,
    axes: Vec<AxisJson>,
    lobes: Vec<&'static str>,
    bytes: usize,
    dtype: &'static str,
    /// 1 for a grey table, 3 for RGB.
    color_channels: u8,
}

#[derive(Serialize)]
struct InspectJson {
    format_version: u32,
    bytes: usize,
    provenance: BTreeMap<&'static str, String>,
    materials: Vec<MaterialJson>,
}

/// Read a `.flut` file into an aligned buffer and load it; the error names the file.
pub fn load(path: &std::path::Path) -> anyhow::Result<AlignedBytes> {
    let bytes =
        std::fs::read(path).with_context(|| format!("cannot read table {}", path.display()))?;
    let aligned = AlignedBytes::copy_from(&bytes);
    Lut::from_bytes(aligned.as_bytes())
        .with_context(|| format!("{} is not a valid fiberlut table", path.display()))?;
    Ok(aligned)
}

/// A material's parameters as JSON, by name ([`param_json`]: alpha in degrees, an axis as
/// its range).
pub fn params_json(meta: &fiberlut::format::MaterialMeta) -> BTreeMap<String, serde_json::Value> {
    let is_axis = |n: &str| {
        meta.axes
            .iter()
            .any(|a| a.role == AxisRole::Param && a.name == n)
    };
    meta.params
        .iter()
        .map(|p| {
            (
                p.name.clone(),
                param_json(&p.name, &p.values, is_axis(&p.name)),
            )
        })
        .collect()
}

/// A parameter as printed: degrees for alpha, a scalar, an RGB triple, or [lo, hi] for an axis.
pub fn param_json(name: &str, values: &[f64], is_axis: bool) -> serde_json::Value {
    let conv = |v: f64| if name == "alpha" { v.to_degrees() } else { v };
    if values.len() == 1 && !is_axis {
        serde_json::json!(conv(values[0]))
    } else {
        serde_json::json!(values.iter().map(|&v| conv(v)).collect::<Vec<_>>())
    }
}

/// Run `fiberlut inspect`.
pub fn run(args: InspectArgs) -> anyhow::Result<()> {
    let data = load(&args.file)?;
    let lut = Lut::from_bytes(data.as_bytes())?;
    let md = lut.metadata();
    let mut materials = Vec::new();
    for m in lut.materials() {
        let meta = m.meta();
        let params = params_json(meta);
        let axes = meta
            .axes
            .iter()
            .map(|a| AxisJson {
                name: a.name.clone(),
                nodes: a.nodes,
                warp: (a.warp == fiberlut::format::Warp::Sin).then_some("sin"),
                range: (a.role == AxisRole::Param).then_some([a.lo, a.hi]),
            })
            .collect();
        materials.push(MaterialJson {
            name: meta.name.clone(),
            model: meta.model.clone(),
            representation: m.representation().name(),
            params,
            axes,
            lobes: Lobe::ALL
                .into_iter()
                .filter(|l| m.lobes().contains(*l))
                .map(|l| l.name())
                .collect(),
            bytes: m.table_bytes(),
            dtype: meta.array.dtype.name(),
            color_channels: meta.color_channels,
        });
    }
    let out = InspectJson {
        format_version: fiberlut::format::FORMAT_VERSION,
        bytes: lut.file_len(),
        provenance: BTreeMap::from([
            ("baker", md.provenance.baker.clone()),
            ("input_hash", md.provenance.input_hash.clone()),
        ]),
        materials,
    };
    if args.json {
        println!("{}", serde_json::to_string(&out)?);
        return Ok(());
    }
    println!(
        "{}: fiberlut table, format version {}, {} bytes",
        args.file.display(),
        out.format_version,
        out.bytes
    );
    println!(
        "made by {} from inputs {}",
        out.provenance["baker"], out.provenance["input_hash"]
    );
    for m in &out.materials {
        println!(
            "material {} ({} model, {} form, {} lobes: {}, {} bytes of {}, {})",
            m.name,
            m.model,
            m.representation,
            m.lobes.len(),
            m.lobes.join(" "),
            m.bytes,
            m.dtype,
            if m.color_channels == 1 { "grey" } else { "RGB" }
        );
        for (k, v) in &m.params {
            println!("  {k} = {v}");
        }
        for a in &m.axes {
            let extra = a
                .range
                .map_or(String::new(), |r| format!(" over [{}, {}]", r[0], r[1]));
            println!(
                "  axis {}: {} nodes{}{}",
                a.name,
                a.nodes,
                a.warp
                    .map_or(String::new(), |w| format!(", uniform in {w}")),
                extra
            );
        }
    }
    Ok(())
}
