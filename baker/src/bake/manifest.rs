//! The scene manifest (docs/baker.md, "The manifest"): which fiber materials a scene uses and how to bake
//! them. Parsed with serde and `deny_unknown_fields`, so every error names the key, its line
//! and its column.
//!
//! ```toml
//! [output]
//! dir = "luts/out"              # relative to the manifest's folder
//! formats = ["flut", "exr"]     # "bincode" too, with the `bincode` feature
//!
//! [[material]]
//! name = "dark_brown"
//! model = "deon14"              # marschner03, deon11, chiang16, deon14 or mc
//! representation = "lobe"       # or "dense"
//! beta = 0.12                   # or { range = [0.05, 0.3], nodes = 5 }: a baked axis
//! alpha = 2.0                   # degrees
//! eumelanin = 1.3
//! pheomelanin = 0.2
//! resolution = { theta_i = 32, phi = 33 }   # or tolerance = 0.005
//! lobes = "all"                 # "auto", or a list such as ["r", "tt", "trt", "res"]
//! ```

use std::fmt;
use std::path::PathBuf;

use serde::de::{self, MapAccess, Visitor};
use serde::{Deserialize, Deserializer};
use toml::Spanned;

/// A whole manifest.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    #[serde(default)]
    pub output: Output,
    #[serde(rename = "material", default)]
    pub materials: Vec<Spanned<MaterialSpec>>,
}

/// The `[output]` table.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Output {
    /// Output folder, relative to the manifest's folder unless absolute.
    #[serde(default = "default_dir")]
    pub dir: PathBuf,
    #[serde(default = "default_formats")]
    pub formats: Vec<Format>,
}

impl Default for Output {
    fn default() -> Self {
        Output {
            dir: default_dir(),
            formats: default_formats(),
        }
    }
}

fn default_dir() -> PathBuf {
    PathBuf::from("out")
}

fn default_formats() -> Vec<Format> {
    vec![Format::Flut, Format::Exr]
}

/// An output format.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[serde(rename_all = "lowercase")]
pub enum Format {
    /// The runtime's native table format (docs/format.md).
    Flut,
    /// OpenEXR, for engines and artists.
    Exr,
    /// serde + bincode 2.0.1 of the same table data (cargo feature `bincode`).
    Bincode,
    /// DDS (DX10 header) 2D-array textures and a JSON sidecar, for engines (docs/engines.md).
    Dds,
    /// KTX2 2D-array textures and a JSON sidecar, for engines (docs/engines.md).
    Ktx2,
}

/// The source a material's tables are computed from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Source {
    Analytic(crate::model::registry::ModelKind),
    /// The Monte Carlo ground truth.
    Mc,
}

impl Source {
    /// The name a manifest gives the source: the model's name, or `mc`.
    pub fn name(self) -> &'static str {
        match self {
            Source::Analytic(k) => k.name(),
            Source::Mc => "mc",
        }
    }
}

impl<'de> Deserialize<'de> for Source {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        if s == "mc" {
            return Ok(Source::Mc);
        }
        crate::model::registry::ModelKind::from_name(&s)
            .map(Source::Analytic)
            .ok_or_else(|| de::Error::custom(format!("unknown model '{s}': expected one of marschner03, deon11, chiang16, deon14, mc")))
    }
}

/// Table representation (docs/format.md): the runtime's own enum, written `lobe` or `dense`
/// in a manifest (default `lobe`).
pub use fiberlut::Representation;

fn default_representation() -> Representation {
    Representation::Lobe
}

fn de_representation<'de, D: Deserializer<'de>>(d: D) -> Result<Representation, D::Error> {
    let s = String::deserialize(d)?;
    [Representation::Lobe, Representation::Dense]
        .into_iter()
        .find(|r| r.name() == s)
        .ok_or_else(|| {
            de::Error::custom(format!("unknown variant `{s}`, expected `lobe` or `dense`"))
        })
}

/// A material parameter: one value, or a range baked as a table axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ParamValue {
    Fixed(f64),
    Range { lo: f64, hi: f64, nodes: usize },
}

impl<'de> Deserialize<'de> for ParamValue {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = ParamValue;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number, or a table { range = [lo, hi], nodes = N }")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<ParamValue, E> {
                Ok(ParamValue::Fixed(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<ParamValue, E> {
                Ok(ParamValue::Fixed(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<ParamValue, E> {
                Ok(ParamValue::Fixed(v as f64))
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<ParamValue, A::Error> {
                let (mut range, mut nodes): (Option<[f64; 2]>, Option<usize>) = (None, None);
                while let Some(key) = map.next_key::<String>()? {
                    match key.as_str() {
                        "range" => range = Some(map.next_value()?),
                        "nodes" => nodes = Some(map.next_value()?),
                        other => return Err(de::Error::unknown_field(other, &["range", "nodes"])),
                    }
                }
                let [lo, hi] = range.ok_or_else(|| de::Error::missing_field("range"))?;
                let nodes = nodes.ok_or_else(|| de::Error::missing_field("nodes"))?;
                if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                    return Err(de::Error::custom(format!(
                        "range [{lo}, {hi}] must be finite with lo < hi"
                    )));
                }
                if !(2..=MAX_PARAM_NODES).contains(&nodes) {
                    return Err(de::Error::custom(format!(
                        "nodes = {nodes} must lie in [2, {MAX_PARAM_NODES}]"
                    )));
                }
                Ok(ParamValue::Range { lo, hi, nodes })
            }
        }
        d.deserialize_any(V)
    }
}

/// Most nodes accepted on a parameter axis.
pub const MAX_PARAM_NODES: usize = 64;

/// Table resolution: nodes per axis.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, Hash)]
#[serde(deny_unknown_fields)]
pub struct Resolution {
    pub theta_i: usize,
    pub phi: usize,
    /// Dense form only.
    pub theta_o: Option<usize>,
}

/// Which lobes to keep.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Default)]
pub enum LobeSelection {
    /// Every lobe.
    #[default]
    All,
    /// Drop lobes whose albedo stays below a threshold at every θi, folding their energy into
    /// the residual.
    Auto,
    /// Exactly these.
    List(Vec<fiberlut::Lobe>),
}

impl<'de> Deserialize<'de> for LobeSelection {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = LobeSelection;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("\"all\", \"auto\" or a list of lobe names (r, tt, trt, res)")
            }
            fn visit_str<E: de::Error>(self, s: &str) -> Result<LobeSelection, E> {
                match s {
                    "all" => Ok(LobeSelection::All),
                    "auto" => Ok(LobeSelection::Auto),
                    other => Err(E::custom(format!(
                        "lobes = '{other}': expected \"all\", \"auto\" or a list of lobe names"
                    ))),
                }
            }
            fn visit_seq<A: de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<LobeSelection, A::Error> {
                let mut v = Vec::new();
                while let Some(name) = seq.next_element::<String>()? {
                    let l = fiberlut::Lobe::from_name(&name).ok_or_else(|| {
                        de::Error::custom(format!(
                            "unknown lobe '{name}': expected r, tt, trt or res"
                        ))
                    })?;
                    if v.contains(&l) {
                        return Err(de::Error::custom(format!("lobe '{name}' is listed twice")));
                    }
                    v.push(l);
                }
                if v.is_empty() {
                    return Err(de::Error::custom("the lobe list is empty"));
                }
                v.sort();
                Ok(LobeSelection::List(v))
            }
        }
        d.deserialize_any(V)
    }
}

/// One `[[material]]` entry, as written (before resolution).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    pub name: Spanned<String>,
    pub model: Spanned<Source>,
    #[serde(
        default = "default_representation",
        deserialize_with = "de_representation"
    )]
    pub representation: Representation,
    pub eta: Option<Spanned<ParamValue>>,
    pub beta: Option<Spanned<ParamValue>>,
    pub beta_m: Option<Spanned<ParamValue>>,
    pub beta_n: Option<Spanned<ParamValue>>,
    /// Degrees.
    pub alpha: Option<Spanned<ParamValue>>,
    pub sigma_a: Option<Spanned<[f64; 3]>>,
    pub eumelanin: Option<Spanned<ParamValue>>,
    pub pheomelanin: Option<Spanned<ParamValue>>,
    pub color: Option<Spanned<[f64; 3]>>,
    pub resolution: Option<Spanned<Resolution>>,
    /// Largest interpolation error accepted; the baker picks the resolution.
    pub tolerance: Option<Spanned<f64>>,
    #[serde(default)]
    pub lobes: LobeSelection,
    /// Monte Carlo paths per θi node (model = "mc").
    pub paths: Option<Spanned<u64>>,
    /// Monte Carlo seed (model = "mc").
    pub seed: Option<u64>,
    /// Monte Carlo light transport on the microsurface (model = "mc"): "multiple" (default,
    /// the Smith random walk) or "single" (docs/mc.md).
    pub scattering: Option<Spanned<String>>,
}

/// A manifest that cannot be used, with where the problem is.
#[derive(Debug, thiserror::Error)]
pub enum ManifestError {
    #[error("{path}: {message}")]
    Parse { path: String, message: String },
    #[error("{path}:{line}:{column}: {message}")]
    Invalid {
        path: String,
        line: usize,
        column: usize,
        message: String,
    },
    #[error("{path}: the manifest lists no [[material]]")]
    Empty { path: String },
}

/// 1-based line and column of a byte offset.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

impl Manifest {
    /// Parse manifest text. `path` is only used in messages.
    pub fn parse(text: &str, path: &str) -> Result<Manifest, ManifestError> {
        let m: Manifest = toml::from_str(text).map_err(|e| {
            let message = match e.span() {
                Some(span) => {
                    let (l, c) = line_col(text, span.start);
                    format!("line {l}, column {c}: {}", e.message())
                }
                None => e.message().to_string(),
            };
            ManifestError::Parse {
                path: path.to_string(),
                message,
            }
        })?;
        if m.materials.is_empty() {
            return Err(ManifestError::Empty {
                path: path.to_string(),
            });
        }
        Ok(m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_sketch_from_contract() {
        let m = Manifest::parse(
            "[output]\ndir = \"luts/out\"\nformats = [\"flut\", \"exr\"]\n\n[[material]]\nname = \"dark_brown\"\nmodel = \"deon14\"\nbeta = 0.12\nalpha = 2.0\neumelanin = 1.3\npheomelanin = 0.2\n",
            "m.toml",
        )
        .unwrap();
        assert_eq!(m.materials.len(), 1);
        let mat = m.materials[0].get_ref();
        assert_eq!(mat.name.get_ref(), "dark_brown");
        assert_eq!(
            *mat.beta.as_ref().unwrap().get_ref(),
            ParamValue::Fixed(0.12)
        );
        assert_eq!(m.output.formats, vec![Format::Flut, Format::Exr]);
    }

    #[test]
    fn ranges_and_lobes() {
        let m = Manifest::parse(
            "[[material]]\nname = \"fur\"\nmodel = \"deon14\"\nbeta = { range = [0.05, 0.4], nodes = 5 }\nlobes = [\"tt\", \"r\"]\n",
            "m.toml",
        )
        .unwrap();
        let mat = m.materials[0].get_ref();
        assert_eq!(
            *mat.beta.as_ref().unwrap().get_ref(),
            ParamValue::Range {
                lo: 0.05,
                hi: 0.4,
                nodes: 5
            }
        );
        assert_eq!(
            mat.lobes,
            LobeSelection::List(vec![fiberlut::Lobe::R, fiberlut::Lobe::Tt])
        );
    }

    fn err(text: &str) -> String {
        Manifest::parse(text, "scene.toml").unwrap_err().to_string()
    }

    #[test]
    fn errors_name_key_line_and_column() {
        let e = err("[[material]]\nname = \"a\"\nmodel = \"deon14\"\nbetta = 0.1\n");
        assert!(
            e.contains("scene.toml") && e.contains("line 4, column 1") && e.contains("betta"),
            "{e}"
        );
        let e = err("[[material]]\nname = \"a\"\nmodel = \"deon14\"\nbeta = \"rough\"\n");
        assert!(e.contains("line 4") && e.contains("a number"), "{e}");
        let e = err("[[material]]\nname = \"a\"\nmodel = \"phong\"\n");
        assert!(
            e.contains("line 3") && e.contains("unknown model 'phong'"),
            "{e}"
        );
        let e = err("[[material]]\nname = \"a\"\nmodel = \"deon14\"\nbeta = { range = [0.3, 0.1], nodes = 4 }\n");
        assert!(e.contains("line 4") && e.contains("lo < hi"), "{e}");
        let e = err("[output]\ndir = \"x\"\n");
        assert!(e.contains("no [[material]]"), "{e}");
        let e = err("[[material]]\nname = \"a\"\nmodel = \"deon14\"\nlobes = [\"r\", \"q\"]\n");
        assert!(e.contains("unknown lobe 'q'"), "{e}");
    }
}
