//! Resolution of a manifest into bake jobs: defaults applied, parameters validated at every
//! node of every parameter axis, absorption resolved, and each error located at the key's
//! line and column; each job's input and content hashes; and [`Prepared`], a manifest read and
//! resolved, which every bake starts from.

use std::ops::Range;
use std::path::{Path, PathBuf};

use crate::FiberParams;
use fiberlut::Rgb;
use serde::Serialize;
use toml::Spanned;

use super::manifest::{
    Format, LobeSelection, Manifest, ManifestError, MaterialSpec, ParamValue, Representation,
    Resolution, Source,
};
use super::types::{BakeError, BAKER};
use crate::mc::path::Scattering;
use crate::model::registry::ModelKind;
use crate::physics::absorption::{sigma_a_from_color, sigma_a_from_melanin};

/// Default lobe-form resolution: θi nodes (uniform in θi over [−90°, 90°]) × φ nodes over
/// [0, π]. At 64 × 65 a deon14 table is within 0.5% (S-weighted relative L2) of the model;
/// docs/performance.md gives error and size at other resolutions.
pub const DEFAULT_LOBE_RESOLUTION: Resolution = Resolution {
    theta_i: 64,
    phi: 65,
    theta_o: None,
};
/// Default dense-form resolution (θo uniform in sin θo).
pub const DEFAULT_DENSE_RESOLUTION: Resolution = Resolution {
    theta_i: 32,
    phi: 33,
    theta_o: Some(64),
};
/// Default Monte Carlo paths per θi node.
pub const DEFAULT_MC_PATHS: u64 = 1_000_000;
/// Bounds on nodes per axis.
pub const MIN_NODES: usize = 2;
pub const MAX_NODES: usize = 1024;

/// A parameter baked as a table axis.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ParamAxis {
    /// `beta`, `eumelanin`, … (angles in degrees for `alpha`, as in the manifest).
    pub name: &'static str,
    pub lo: f64,
    pub hi: f64,
    pub nodes: usize,
}

impl ParamAxis {
    /// Node k's value, uniformly spaced over [lo, hi].
    pub fn node(&self, k: usize) -> f64 {
        self.lo + (self.hi - self.lo) * k as f64 / (self.nodes - 1) as f64
    }
}

/// How the resolution is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum ResolutionChoice {
    Fixed {
        theta_i: usize,
        phi: usize,
        theta_o: Option<usize>,
    },
    /// Pick the coarsest resolution whose held-out interpolation error is below this.
    Tolerance(f64),
}

/// One material ready to bake.
#[derive(Clone, Debug, Serialize)]
pub struct Job {
    pub name: String,
    #[serde(serialize_with = "ser_source")]
    pub source: Source,
    #[serde(serialize_with = "ser_repr")]
    pub representation: Representation,
    /// Manifest values as written (degrees for alpha), with absorption as given.
    #[serde(skip)]
    pub spec: MaterialSpec,
    /// Parameter axes, in manifest key order.
    pub axes: Vec<ParamAxis>,
    pub resolution: ResolutionChoice,
    #[serde(serialize_with = "ser_lobes")]
    pub lobes: LobeSelection,
    /// Monte Carlo paths per θi node and seed.
    pub paths: u64,
    pub seed: u64,
    /// Monte Carlo light transport on the microsurface; `None` for analytic sources (so that
    /// their input hashes do not depend on it).
    #[serde(
        skip_serializing_if = "Option::is_none",
        serialize_with = "ser_scattering"
    )]
    pub scattering: Option<Scattering>,
    /// Parameters at the first node of every axis (the only node when there is no axis).
    #[serde(serialize_with = "ser_params")]
    pub base: FiberParams,
}

fn ser_scattering<S: serde::Serializer>(s: &Option<Scattering>, ser: S) -> Result<S::Ok, S::Error> {
    ser.serialize_str(s.unwrap_or_default().name())
}

fn ser_source<S: serde::Serializer>(s: &Source, ser: S) -> Result<S::Ok, S::Error> {
    ser.serialize_str(s.name())
}
fn ser_repr<S: serde::Serializer>(r: &Representation, ser: S) -> Result<S::Ok, S::Error> {
    ser.serialize_str(r.name())
}
fn ser_lobes<S: serde::Serializer>(l: &LobeSelection, ser: S) -> Result<S::Ok, S::Error> {
    match l {
        LobeSelection::All => ser.serialize_str("all"),
        LobeSelection::Auto => ser.serialize_str("auto"),
        LobeSelection::List(v) => ser.collect_seq(v.iter().map(|l| l.name())),
    }
}
pub fn ser_params<S: serde::Serializer>(p: &FiberParams, ser: S) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeStruct;
    let mut s = ser.serialize_struct("params", 6)?;
    s.serialize_field("eta", &p.eta)?;
    s.serialize_field("beta", &p.beta)?;
    s.serialize_field("beta_m", &p.beta_m)?;
    s.serialize_field("beta_n", &p.beta_n)?;
    s.serialize_field("alpha", &p.alpha)?;
    s.serialize_field("sigma_a", &p.sigma_a.0)?;
    s.end()
}

/// Parameter names a model reads (so a range over an unread one is an error).
fn reads(source: Source, name: &str) -> bool {
    match name {
        "eta" | "alpha" | "sigma_a" | "eumelanin" | "pheomelanin" | "color" => true,
        "beta" => matches!(source, Source::Mc | Source::Analytic(ModelKind::Deon14)),
        "beta_m" | "beta_n" => !matches!(source, Source::Mc | Source::Analytic(ModelKind::Deon14)),
        _ => false,
    }
}

struct Ctx<'a> {
    text: &'a str,
    path: &'a str,
}

impl Ctx<'_> {
    fn err(&self, span: Range<usize>, message: String) -> ManifestError {
        let (line, column) = super::manifest::line_col(self.text, span.start);
        ManifestError::Invalid {
            path: self.path.to_string(),
            line,
            column,
            message,
        }
    }
}

impl Job {
    /// Every combination of parameter-axis node indices, first axis slowest.
    pub fn param_combos(&self) -> Vec<Vec<usize>> {
        let mut combos = vec![Vec::new()];
        for a in &self.axes {
            combos = combos
                .into_iter()
                .flat_map(|c| (0..a.nodes).map(move |k| [c.clone(), vec![k]].concat()))
                .collect();
        }
        combos
    }

    /// The hash of everything the material's output depends on: the baker version, the
    /// resolved job (source, parameters at every axis, resolution, lobes, paths, seed) and the
    /// formats.
    pub fn input_hash(&self, formats: &[Format]) -> String {
        let mut h = blake3::Hasher::new();
        h.update(BAKER.as_bytes());
        h.update(&fiberlut::format::FORMAT_VERSION.to_le_bytes());
        h.update(
            serde_json::to_string(self)
                .expect("a job serializes")
                .as_bytes(),
        );
        h.update(format!("{formats:?}").as_bytes());
        h.finalize().to_hex().to_string()
    }

    /// The same hash without the material's name, to find identical materials.
    pub fn content_hash(&self) -> String {
        let mut j = self.clone();
        j.name.clear();
        j.input_hash(&[])
    }

    /// Parameters at one node of the parameter axes (`idx[k]` indexes `axes[k]`).
    pub fn params_at(&self, idx: &[usize]) -> FiberParams {
        let values: Vec<(&str, f64)> = self
            .axes
            .iter()
            .zip(idx)
            .map(|(a, &k)| (a.name, a.node(k)))
            .collect();
        self.params_with(&values)
    }

    /// Parameters with the named axis parameters set to the given values (manifest units:
    /// degrees for alpha).
    pub fn params_with(&self, values: &[(&str, f64)]) -> FiberParams {
        resolve_params(&self.spec, |name| {
            values.iter().find(|v| v.0 == name).map(|v| v.1)
        })
    }
}

/// Resolve parameters with `override_` giving the value of an axis parameter at a node.
fn resolve_params(spec: &MaterialSpec, override_: impl Fn(&str) -> Option<f64>) -> FiberParams {
    let d = FiberParams::default();
    let get = |name: &str, v: &Option<Spanned<ParamValue>>, default: f64| {
        override_(name).unwrap_or(match v.as_ref().map(|s| *s.get_ref()) {
            Some(ParamValue::Fixed(x)) => x,
            Some(ParamValue::Range { lo, .. }) => lo,
            None => default,
        })
    };
    let beta_n = get("beta_n", &spec.beta_n, d.beta_n);
    let sigma_a = if let Some(s) = &spec.sigma_a {
        Rgb(*s.get_ref())
    } else if let Some(c) = &spec.color {
        sigma_a_from_color(Rgb(*c.get_ref()), beta_n)
    } else if spec.eumelanin.is_some() || spec.pheomelanin.is_some() {
        sigma_a_from_melanin(
            get("eumelanin", &spec.eumelanin, 0.0),
            get("pheomelanin", &spec.pheomelanin, 0.0),
        )
    } else {
        d.sigma_a
    };
    FiberParams {
        eta: get("eta", &spec.eta, d.eta),
        beta: get("beta", &spec.beta, d.beta),
        beta_m: get("beta_m", &spec.beta_m, d.beta_m),
        beta_n,
        alpha: get("alpha", &spec.alpha, d.alpha.to_degrees()).to_radians(),
        sigma_a,
    }
}

/// A manifest read and resolved: what every bake (whole, shard or merge) starts from.
#[derive(Clone, Debug)]
pub struct Prepared {
    /// The manifest's text, as read.
    pub text: String,
    /// The manifest's path as shown in messages.
    pub shown: String,
    /// The `[output] dir` of the manifest (read from a file: joined to the file's folder).
    pub output_dir: PathBuf,
    pub jobs: Vec<Job>,
    /// Requested formats, sorted and deduplicated.
    pub formats: Vec<Format>,
}

impl Prepared {
    /// Read and resolve the manifest at `path`.
    pub fn read(path: &Path) -> Result<Prepared, BakeError> {
        let text = std::fs::read_to_string(path).map_err(|source| BakeError::ReadManifest {
            path: path.display().to_string(),
            source,
        })?;
        let mut p = Prepared::from_text(text, path.display().to_string())?;
        p.output_dir = path.parent().unwrap_or(Path::new(".")).join(&p.output_dir);
        Ok(p)
    }

    /// Resolve a manifest's text (`shown` names it in errors).
    pub fn from_text(text: String, shown: String) -> Result<Prepared, BakeError> {
        let manifest = Manifest::parse(&text, &shown)?;
        let jobs = plan(&manifest, &text, &shown)?;
        let mut formats = manifest.output.formats.clone();
        formats.sort();
        formats.dedup();
        for f in &formats {
            if *f == Format::Bincode && !cfg!(feature = "bincode") {
                return Err(BakeError::FormatUnavailable(*f));
            }
        }
        Ok(Prepared {
            output_dir: manifest.output.dir.clone(),
            text,
            shown,
            jobs,
            formats,
        })
    }

    /// For each material, the earlier material it is identical to (same content hash), if any.
    pub fn duplicates(&self) -> Vec<Option<usize>> {
        let hashes: Vec<String> = self.jobs.iter().map(Job::content_hash).collect();
        (0..hashes.len())
            .map(|j| hashes[..j].iter().position(|h| *h == hashes[j]))
            .collect()
    }
}

/// Resolve and validate every material of a manifest.
pub fn plan(manifest: &Manifest, text: &str, path: &str) -> Result<Vec<Job>, ManifestError> {
    let ctx = Ctx { text, path };
    let mut jobs: Vec<Job> = Vec::new();
    for m in &manifest.materials {
        let spec = m.get_ref();
        let name = spec.name.get_ref().clone();
        let name_ok = !name.is_empty()
            && name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-' || c == '.')
            && !name.starts_with('.');
        if !name_ok {
            return Err(ctx.err(spec.name.span(), format!("material name '{name}' must be non-empty ASCII letters, digits, '_', '-' or '.' (it names output files)")));
        }
        if let Some(prev) = jobs.iter().find(|j| j.name == name) {
            return Err(ctx.err(
                spec.name.span(),
                format!("material name '{}' is used twice", prev.name),
            ));
        }
        let source = *spec.model.get_ref();
        let absorption = [
            spec.sigma_a.is_some(),
            spec.color.is_some(),
            spec.eumelanin.is_some() || spec.pheomelanin.is_some(),
        ];
        if absorption.iter().filter(|&&b| b).count() > 1 {
            return Err(ctx.err(
                m.span(),
                format!(
                    "material '{name}': give only one of sigma_a, color, or eumelanin/pheomelanin"
                ),
            ));
        }
        let params: [(&'static str, &Option<Spanned<ParamValue>>); 7] = [
            ("eta", &spec.eta),
            ("beta", &spec.beta),
            ("beta_m", &spec.beta_m),
            ("beta_n", &spec.beta_n),
            ("alpha", &spec.alpha),
            ("eumelanin", &spec.eumelanin),
            ("pheomelanin", &spec.pheomelanin),
        ];
        let mut axes = Vec::new();
        for (pname, v) in params {
            let Some(v) = v else { continue };
            if !reads(source, pname) {
                return Err(ctx.err(
                    v.span(),
                    format!(
                        "material '{name}': model {} does not read {pname}",
                        source.name()
                    ),
                ));
            }
            if let ParamValue::Range { lo, hi, nodes } = *v.get_ref() {
                axes.push((
                    ParamAxis {
                        name: pname,
                        lo,
                        hi,
                        nodes,
                    },
                    v.span(),
                ));
            }
        }
        // Validate the parameters at both ends of every axis (they are monotone in each).
        let corners = 1usize << axes.len();
        for corner in 0..corners {
            let p = resolve_params(spec, |n| {
                axes.iter()
                    .enumerate()
                    .find(|(_, (a, _))| a.name == n)
                    .map(|(k, (a, _))| if corner >> k & 1 == 1 { a.hi } else { a.lo })
            });
            if let Err(e) = p.validate() {
                let span = locate(spec, e.name).unwrap_or_else(|| m.span());
                let value = if e.name == "alpha" {
                    e.value.to_degrees()
                } else {
                    e.value
                };
                return Err(ctx.err(
                    span,
                    format!(
                        "material '{name}': invalid {}: {value} ({})",
                        e.name, e.requirement
                    ),
                ));
            }
        }
        if let Some(c) = &spec.color {
            if c.get_ref().iter().any(|&x| !(x > 0.0 && x <= 1.0)) {
                return Err(ctx.err(
                    c.span(),
                    format!("material '{name}': every color channel must lie in (0, 1]"),
                ));
            }
        }
        for (key, v) in [
            ("eumelanin", &spec.eumelanin),
            ("pheomelanin", &spec.pheomelanin),
        ] {
            if let Some(v) = v {
                let (lo, hi) = match *v.get_ref() {
                    ParamValue::Fixed(x) => (x, x),
                    ParamValue::Range { lo, hi, .. } => (lo, hi),
                };
                if !(lo.is_finite() && hi.is_finite() && lo >= 0.0) {
                    return Err(ctx.err(
                        v.span(),
                        format!("material '{name}': {key} must be finite and non-negative"),
                    ));
                }
            }
        }
        let resolution = match (&spec.resolution, &spec.tolerance) {
            (Some(_), Some(t)) => {
                return Err(ctx.err(
                    t.span(),
                    format!("material '{name}': give resolution or tolerance, not both"),
                ))
            }
            (Some(r), None) => {
                let rv = *r.get_ref();
                for (axis, n) in [
                    ("theta_i", Some(rv.theta_i)),
                    ("phi", Some(rv.phi)),
                    ("theta_o", rv.theta_o),
                ] {
                    if let Some(n) = n {
                        if !(MIN_NODES..=MAX_NODES).contains(&n) {
                            return Err(ctx.err(r.span(), format!("material '{name}': resolution.{axis} = {n} must lie in [{MIN_NODES}, {MAX_NODES}]")));
                        }
                    }
                }
                match (spec.representation, rv.theta_o) {
                    (Representation::Lobe, Some(_)) => {
                        return Err(ctx.err(r.span(), format!("material '{name}': resolution.theta_o applies to the dense representation only")))
                    }
                    (Representation::Dense, None) => ResolutionChoice::Fixed { theta_i: rv.theta_i, phi: rv.phi, theta_o: DEFAULT_DENSE_RESOLUTION.theta_o },
                    _ => ResolutionChoice::Fixed { theta_i: rv.theta_i, phi: rv.phi, theta_o: rv.theta_o },
                }
            }
            (None, Some(t)) => {
                let t = *t.get_ref();
                if !(t.is_finite() && t > 0.0 && t < 1.0) {
                    let span = spec
                        .tolerance
                        .as_ref()
                        .map(|s| s.span())
                        .unwrap_or_else(|| m.span());
                    return Err(ctx.err(span, format!("material '{name}': tolerance = {t} must lie in (0, 1) (a relative error)")));
                }
                ResolutionChoice::Tolerance(t)
            }
            (None, None) => {
                let d = match spec.representation {
                    Representation::Lobe => DEFAULT_LOBE_RESOLUTION,
                    Representation::Dense => DEFAULT_DENSE_RESOLUTION,
                };
                ResolutionChoice::Fixed {
                    theta_i: d.theta_i,
                    phi: d.phi,
                    theta_o: d.theta_o,
                }
            }
        };
        let paths = match (&spec.paths, source) {
            (Some(p), Source::Mc) => {
                let n = *p.get_ref();
                if n < 1000 {
                    return Err(ctx.err(
                        p.span(),
                        format!(
                            "material '{name}': paths = {n} is too few (at least 1000 per θi node)"
                        ),
                    ));
                }
                n
            }
            (Some(p), _) => {
                return Err(ctx.err(
                    p.span(),
                    format!("material '{name}': paths applies to model = \"mc\" only"),
                ))
            }
            (None, _) => DEFAULT_MC_PATHS,
        };
        let scattering = match (&spec.scattering, source) {
            (Some(v), Source::Mc) => Some(Scattering::from_name(v.get_ref()).ok_or_else(|| {
                ctx.err(
                    v.span(),
                    format!(
                        "material '{name}': scattering = \"{}\" is unknown (expected \"multiple\" or \"single\")",
                        v.get_ref()
                    ),
                )
            })?),
            (Some(v), _) => {
                return Err(ctx.err(
                    v.span(),
                    format!("material '{name}': scattering applies to model = \"mc\" only"),
                ))
            }
            (None, Source::Mc) => Some(Scattering::default()),
            (None, _) => None,
        };
        let base = resolve_params(spec, |n| {
            axes.iter().find(|(a, _)| a.name == n).map(|(a, _)| a.lo)
        });
        jobs.push(Job {
            name,
            source,
            representation: spec.representation,
            spec: spec.clone(),
            axes: axes.into_iter().map(|(a, _)| a).collect(),
            resolution,
            lobes: spec.lobes.clone(),
            paths,
            seed: spec.seed.unwrap_or(1),
            scattering,
            base,
        });
    }
    Ok(jobs)
}

/// The span of the manifest key behind a parameter name from `FiberParams::validate`.
fn locate(spec: &MaterialSpec, name: &str) -> Option<Range<usize>> {
    let p = |v: &Option<Spanned<ParamValue>>| v.as_ref().map(|s| s.span());
    match name {
        "eta" => p(&spec.eta),
        "beta" => p(&spec.beta),
        "beta_m" => p(&spec.beta_m),
        "beta_n" => p(&spec.beta_n),
        "alpha" => p(&spec.alpha),
        "sigma_a" => spec
            .sigma_a
            .as_ref()
            .map(|s| s.span())
            .or(p(&spec.eumelanin))
            .or(spec.color.as_ref().map(|s| s.span())),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan_text(text: &str) -> Result<Vec<Job>, String> {
        let m = Manifest::parse(text, "s.toml").map_err(|e| e.to_string())?;
        plan(&m, text, "s.toml").map_err(|e| e.to_string())
    }

    #[test]
    fn resolves_defaults_and_melanin() {
        let jobs = plan_text("[[material]]\nname = \"dark\"\nmodel = \"deon14\"\nbeta = 0.12\neumelanin = 1.3\npheomelanin = 0.2\n").unwrap();
        let j = &jobs[0];
        assert!(j.axes.is_empty());
        assert_eq!(j.base.beta, 0.12);
        assert!((j.base.sigma_a.0[0] - (1.3 * 0.419 + 0.2 * 0.187)).abs() < 1e-12);
        assert!((j.base.alpha - 2f64.to_radians()).abs() < 1e-15);
        assert_eq!(
            j.resolution,
            ResolutionChoice::Fixed {
                theta_i: 64,
                phi: 65,
                theta_o: None
            }
        );
    }

    #[test]
    fn axes_only_where_ranges_are() {
        let jobs = plan_text("[[material]]\nname = \"fur\"\nmodel = \"deon14\"\nbeta = { range = [0.1, 0.5], nodes = 5 }\neumelanin = 0.3\n").unwrap();
        let j = &jobs[0];
        assert_eq!(j.axes.len(), 1);
        assert_eq!(j.axes[0].name, "beta");
        assert!((j.params_at(&[4]).beta - 0.5).abs() < 1e-15);
        assert!((j.params_at(&[2]).beta - 0.3).abs() < 1e-15);
    }

    #[test]
    fn invalid_values_are_located() {
        let e =
            plan_text("[[material]]\nname = \"a\"\nmodel = \"deon14\"\neta = 1.0\n").unwrap_err();
        assert!(e.contains("s.toml:4:7") && e.contains("invalid eta"), "{e}");
        let e = plan_text("[[material]]\nname = \"a\"\nmodel = \"deon14\"\nbeta = { range = [-0.1, 0.3], nodes = 3 }\n").unwrap_err();
        assert!(e.contains(":4:") && e.contains("invalid beta"), "{e}");
        let e = plan_text("[[material]]\nname = \"a\"\nmodel = \"deon14\"\nbeta_m = 0.3\n")
            .unwrap_err();
        assert!(e.contains("does not read beta_m"), "{e}");
        let e = plan_text("[[material]]\nname = \"a\"\nmodel = \"deon14\"\n[[material]]\nname = \"a\"\nmodel = \"chiang16\"\n").unwrap_err();
        assert!(e.contains("used twice") && e.contains(":5:"), "{e}");
        let e = plan_text("[[material]]\nname = \"../x\"\nmodel = \"deon14\"\n").unwrap_err();
        assert!(e.contains("must be non-empty ASCII"), "{e}");
        let e = plan_text("[[material]]\nname = \"a\"\nmodel = \"deon14\"\npaths = 100000\n")
            .unwrap_err();
        assert!(e.contains("model = \"mc\" only"), "{e}");
        let e = plan_text("[[material]]\nname = \"a\"\nmodel = \"deon14\"\nsigma_a = [0.1, 0.1, 0.1]\ncolor = [0.5, 0.4, 0.3]\n").unwrap_err();
        assert!(e.contains("only one of"), "{e}");
        let e =
            plan_text("[[material]]\nname = \"a\"\nmodel = \"deon14\"\nalpha = 40\n").unwrap_err();
        assert!(e.contains("invalid alpha: 40"), "{e}");
    }
}
