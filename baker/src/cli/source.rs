//! The `--model NAME` / `--lut FILE` selector of `eval` and `albedo` (`sample` takes `--lut`
//! alone), resolved once into a
//! [`Scatter`]: an analytic model (f64) or one material of a baked table at its `--param`
//! values, evaluated by the runtime exactly as a renderer would (f32).

use std::collections::BTreeMap;
use std::path::Path;

use fiberlut::{Lobe, Lod, Lut, Query};
use serde::Serialize;

use super::inspect::{load, params_json};
use super::lut::{select, TableArgs};
use super::params::{options, parse_model, ParamArgs, ParamsJson};
use crate::model::registry::{build, ModelKind};
use crate::model::FiberModel;
use crate::scatter::{Model, Precision, Scatter, Table};
use crate::FiberParams;

/// What the command line names: a model, or a table file with its material selection.
pub struct Selector<'a> {
    /// The model's name, used when `lut` is `None`.
    pub model: &'a str,
    pub lut: Option<&'a Path>,
    pub table: &'a TableArgs,
    pub params: &'a ParamArgs,
    pub h: Option<f64>,
}

/// A resolved source and what the output says about it.
pub enum Subject<'a> {
    Model {
        kind: ModelKind,
        params: FiberParams,
        h: Option<f64>,
        model: Box<dyn FiberModel>,
    },
    Table {
        path: &'a Path,
        table: Table<'a>,
        args: &'a TableArgs,
    },
}

/// Resolve `sel` (errors name the flag at fault) and call `f` with it.
pub fn with_source<R>(
    sel: &Selector,
    f: impl FnOnce(&Subject) -> anyhow::Result<R>,
) -> anyhow::Result<R> {
    let Some(path) = sel.lut else {
        let kind = parse_model(sel.model)?;
        let params = sel.params.resolve()?;
        let model = build(kind, &params, options(sel.h))?;
        return f(&Subject::Model {
            kind,
            params,
            h: sel.h,
            model,
        });
    };
    with_table(path, sel.table, |table| {
        f(&Subject::Table {
            path,
            table,
            args: sel.table,
        })
    })
}

/// Load the table at `path`, select its material and `--param` values ([`select`]) at full
/// LOD, and call `f` with it.
pub fn with_table<R>(
    path: &Path,
    args: &TableArgs,
    f: impl FnOnce(Table) -> anyhow::Result<R>,
) -> anyhow::Result<R> {
    let data = load(path)?;
    let lut = Lut::from_bytes(data.as_bytes())?;
    let (material, params) = select(&lut, args)?;
    let query = Query {
        params: &params,
        lod: Lod::FULL,
    };
    f(Table { material, query })
}

impl Subject<'_> {
    /// The source as a [`Scatter`].
    pub fn scatter(&self) -> Box<dyn Scatter + '_> {
        match self {
            Subject::Model { model, .. } => Box::new(Model(model.as_ref())),
            Subject::Table { table, .. } => Box::new(*table),
        }
    }
    /// The lobes the source has: all four for a model, the stored ones for a table.
    pub fn lobes(&self) -> Vec<Lobe> {
        match self {
            Subject::Model { .. } => Lobe::ALL.to_vec(),
            Subject::Table { table, .. } => Lobe::ALL
                .into_iter()
                .filter(|l| table.material.lobes().contains(*l))
                .collect(),
        }
    }
    /// The head of a JSON document about the source: the model and its parameters, or the
    /// table's model, file and material (and, with `with_params`, the material's parameters
    /// with the `--param` values in place of the axes).
    pub fn json(&self, with_params: bool) -> SubjectJson {
        match self {
            Subject::Model {
                kind, params, h, ..
            } => SubjectJson::Model {
                model: kind.name(),
                params: ParamsJson::new(*kind, params, *h),
            },
            Subject::Table { path, table, args } => {
                let meta = table.material.meta();
                let params = with_params.then(|| {
                    let mut pj = params_json(meta);
                    for (k, v) in &args.param {
                        pj.insert(k.clone(), serde_json::json!(v));
                    }
                    pj
                });
                SubjectJson::Table {
                    model: meta.model.clone(),
                    lut: path.display().to_string(),
                    material: table.material.name().to_string(),
                    params,
                }
            }
        }
    }
}

/// The head of a JSON document about a [`Subject`] (flattened into the document).
#[derive(Serialize)]
#[serde(untagged)]
pub enum SubjectJson {
    Model {
        model: &'static str,
        params: ParamsJson,
    },
    Table {
        model: String,
        lut: String,
        material: String,
        #[serde(skip_serializing_if = "Option::is_none")]
        params: Option<BTreeMap<String, serde_json::Value>>,
    },
}

/// A number written in its source's precision: a table's f32 values print as the f32 they
/// are, not as their f64 widening.
#[derive(Clone, Copy, Debug)]
pub struct Num(pub f64, pub Precision);

impl Num {
    pub fn rgb(c: fiberlut::Rgb<f64>, p: Precision) -> [Num; 3] {
        c.0.map(|x| Num(x, p))
    }
}

impl Serialize for Num {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self.1 {
            Precision::F64 => s.serialize_f64(self.0),
            Precision::F32 => s.serialize_f32(self.0 as f32),
        }
    }
}
