//! `Table`: a memory-mapped `.flut` file, evaluated and sampled on arrays.

use std::path::PathBuf;

use anyhow::Context;
use fiberlut::mmap::MappedFile;
use fiberlut::{Lobe, LobeMask, Lod, Lut, Material, Query};
use fiberlut_bake::cli::lut::{select, TableArgs};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;

use crate::arrays::{check_finite, check_theta, check_unit, for_blocks, input, Out, Shared};

/// A loaded table. `lut` views the bytes of `map`; it is declared first so that it is dropped
/// first.
#[pyclass(module = "fiberlut._native", frozen)]
pub struct Table {
    lut: Lut<'static>,
    _map: Box<MappedFile>,
    path: PathBuf,
    /// Bytes of the f32 block copies made at open (`Lut::widen`), 0 without.
    widened_bytes: usize,
}

/// Which material, where in its parameter space and at which LOD: the arguments every
/// evaluation takes from Python.
type Selection = (Option<String>, Vec<(String, f64)>, Option<Vec<String>>, f32);

/// Parse lobe names into a mask (the names of `fiberlut::Lobe::name`).
fn lobe_mask(names: &Option<Vec<String>>) -> PyResult<LobeMask> {
    let Some(names) = names else {
        return Ok(LobeMask::ALL);
    };
    let mut m = LobeMask::NONE;
    for n in names {
        let l = Lobe::from_name(n).ok_or_else(|| {
            PyValueError::new_err(format!(
                "unknown lobe '{n}': expected one of r, tt, trt, res"
            ))
        })?;
        m = m.with(l);
    }
    Ok(m)
}

impl Table {
    fn select(&self, sel: &Selection) -> PyResult<(&Material<'_>, Vec<f32>, Lod)> {
        let (material, param, lobes, blur) = sel;
        let args = TableArgs {
            material: material.clone(),
            param: param.clone(),
        };
        let (mat, params) = select(&self.lut, &args).map_err(crate::value_error)?;
        if !(blur.is_finite() && *blur >= 0.0) {
            return Err(PyValueError::new_err(format!(
                "invalid blur: {blur} (must be finite and non-negative, radians)"
            )));
        }
        let lod = Lod {
            lobes: lobe_mask(lobes)?,
            blur: *blur,
        };
        Ok((mat, params, lod))
    }
}

/// Write one `Eval`/`Albedo` into the per-lobe (n × 4 × 3), isotropic (n × 3) and total
/// (n × 3) outputs.
#[inline(always)]
fn put(
    i: usize,
    lobes: [fiberlut::Rgb; 4],
    iso: fiberlut::Rgb,
    total: fiberlut::Rgb,
    o: (Shared<f32>, Shared<f32>, Shared<f32>),
) {
    // SAFETY: `for_blocks` hands each index to one task; the wrapper sized the outputs n×12,
    // n×3 and n×3.
    unsafe {
        for (p, v) in lobes.iter().enumerate() {
            for (c, x) in v.0.iter().enumerate() {
                o.0.set(i * 12 + p * 3 + c, *x);
            }
        }
        for (c, (a, b)) in iso.0.iter().zip(total.0.iter()).enumerate() {
            o.1.set(i * 3 + c, *a);
            o.2.set(i * 3 + c, *b);
        }
    }
}

fn vec3(s: &[f32], i: usize) -> [f32; 3] {
    [s[3 * i], s[3 * i + 1], s[3 * i + 2]]
}

#[pymethods]
impl Table {
    /// Map and load a `.flut` file; with `widen`, also make the f32 block copy of every
    /// lobe-form material (`Lut::widen`: faster calls, bit-identical results).
    #[new]
    #[pyo3(signature = (path, widen = false))]
    fn open(path: PathBuf, widen: bool) -> PyResult<Table> {
        let map = MappedFile::open(&path).map_err(|e| {
            PyOSError::new_err(format!("cannot read table {}: {e}", path.display()))
        })?;
        let map = Box::new(map);
        // SAFETY: the mapping lives in a Box owned by the same Table and is dropped after
        // `lut` (field order); its address does not change when the Table moves. No `&mut`
        // to the mapping is ever created, so the `'static` view never aliases a mutable one.
        let bytes: &'static [u8] = unsafe { std::mem::transmute::<&[u8], &[u8]>(map.bytes()) };
        let mut lut = Lut::from_bytes(bytes)
            .with_context(|| format!("{} is not a valid fiberlut table", path.display()))
            .map_err(|e| crate::LoadError::new_err(crate::message(&e)))?;
        let widened_bytes = if widen { lut.widen() } else { 0 };
        Ok(Table {
            lut,
            _map: map,
            path,
            widened_bytes,
        })
    }

    /// Bytes of the f32 block copies made at open (0 without `widen`).
    #[getter]
    fn widened_bytes(&self) -> usize {
        self.widened_bytes
    }

    #[getter]
    fn path(&self) -> PathBuf {
        self.path.clone()
    }

    /// Size of the file in bytes.
    #[getter]
    fn file_len(&self) -> usize {
        self.lut.file_len()
    }

    /// The file's metadata (provenance and every material's description) as JSON.
    fn metadata_json(&self) -> PyResult<String> {
        serde_json::to_string(self.lut.metadata()).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// Material names in file order.
    fn material_names(&self) -> Vec<String> {
        self.lut
            .materials()
            .iter()
            .map(|m| m.name().to_string())
            .collect()
    }

    /// Names of the stored lobes of a material, and its table size in bytes.
    fn material_lobes(&self, index: usize) -> PyResult<(Vec<&'static str>, usize)> {
        let m = self
            .lut
            .materials()
            .get(index)
            .ok_or_else(|| PyValueError::new_err(format!("no material {index}")))?;
        let names = Lobe::ALL
            .into_iter()
            .filter(|l| m.lobes().contains(*l))
            .map(|l| l.name())
            .collect();
        Ok((names, m.table_bytes()))
    }

    /// S per lobe, isotropic residual and total at n (θi, θo, φ).
    #[allow(clippy::too_many_arguments)]
    fn eval(
        &self,
        py: Python<'_>,
        sel: Selection,
        n: usize,
        ti: (usize, usize),
        to: (usize, usize),
        phi: (usize, usize),
        out: (usize, usize, usize),
    ) -> PyResult<()> {
        let (mat, params, lod) = self.select(&sel)?;
        // SAFETY: the wrapper's contract (arrays::In::slice, arrays::Out::f32).
        let (ti, to, phi) = unsafe { (input(ti), input(to), input(phi)) };
        check_lens(n, &[ti.len(), to.len(), phi.len()])?;
        check_theta("theta_i", ti)?;
        check_theta("theta_o", to)?;
        check_finite("phi", phi)?;
        let o = unsafe { outs3(n, out) }?;
        py.allow_threads(|| {
            let q = Query {
                params: &params,
                lod,
            };
            for_blocks(n, |r| {
                for i in r {
                    let e = mat.eval(&q, ti[i], to[i], phi[i]);
                    put(i, e.lobes, e.isotropic, e.total, o);
                }
            })
        });
        Ok(())
    }

    /// Benchmark helper: the loop of `eval` run and timed from Rust alone (same outputs,
    /// same thread pool, no Python layer, no input checks); returns seconds.
    #[allow(clippy::too_many_arguments)]
    fn bench_eval(
        &self,
        py: Python<'_>,
        sel: Selection,
        n: usize,
        ti: (usize, usize),
        to: (usize, usize),
        phi: (usize, usize),
        out: (usize, usize, usize),
    ) -> PyResult<f64> {
        let (mat, params, lod) = self.select(&sel)?;
        // SAFETY: the wrapper's contract (arrays::In::slice, arrays::Out::f32).
        let (ti, to, phi) = unsafe { (input(ti), input(to), input(phi)) };
        check_lens(n, &[ti.len(), to.len(), phi.len()])?;
        let o = unsafe { outs3(n, out) }?;
        Ok(py.allow_threads(|| {
            let q = Query {
                params: &params,
                lod,
            };
            let t = std::time::Instant::now();
            for_blocks(n, |r| {
                for i in r {
                    let e = mat.eval(&q, ti[i], to[i], phi[i]);
                    put(i, e.lobes, e.isotropic, e.total, o);
                }
            });
            t.elapsed().as_secs_f64()
        }))
    }

    /// The sampling density (1/sr) at n (θi, θo, φ).
    #[allow(clippy::too_many_arguments)]
    fn pdf(
        &self,
        py: Python<'_>,
        sel: Selection,
        n: usize,
        ti: (usize, usize),
        to: (usize, usize),
        phi: (usize, usize),
        out: usize,
    ) -> PyResult<()> {
        let (mat, params, lod) = self.select(&sel)?;
        // SAFETY: the wrapper's contract.
        let (ti, to, phi, o) = unsafe {
            (
                input(ti),
                input(to),
                input(phi),
                Out { addr: out, len: n }.f32(),
            )
        };
        check_lens(n, &[ti.len(), to.len(), phi.len()])?;
        check_theta("theta_i", ti)?;
        check_theta("theta_o", to)?;
        check_finite("phi", phi)?;
        let o = Shared::of(o);
        py.allow_threads(|| {
            let q = Query {
                params: &params,
                lod,
            };
            for_blocks(n, |r| {
                for i in r {
                    // SAFETY: one task per index, the output holds n elements.
                    unsafe { o.set(i, mat.pdf(&q, ti[i], to[i], phi[i])) };
                }
            })
        });
        Ok(())
    }

    /// Directional albedo per lobe, isotropic and total at n θi.
    fn albedo(
        &self,
        py: Python<'_>,
        sel: Selection,
        n: usize,
        ti: (usize, usize),
        out: (usize, usize, usize),
    ) -> PyResult<()> {
        let (mat, params, lod) = self.select(&sel)?;
        // SAFETY: the wrapper's contract.
        let ti = unsafe { input(ti) };
        check_lens(n, &[ti.len()])?;
        check_theta("theta_i", ti)?;
        let o = unsafe { outs3(n, out) }?;
        py.allow_threads(|| {
            let q = Query {
                params: &params,
                lod,
            };
            for_blocks(n, |r| {
                for i in r {
                    let a = mat.albedo(&q, ti[i]);
                    put(i, a.lobes, a.isotropic, a.total, o);
                }
            })
        });
        Ok(())
    }

    /// Importance samples at n θi from n×3 uniform numbers. Outputs: θo, φ, pdf, value (n×3),
    /// weight (n×3) and the lobe code (int8: index of the lobe, −1 for the isotropic residual,
    /// −2 where no sample exists; then every other output is zero).
    #[allow(clippy::too_many_arguments)]
    fn sample(
        &self,
        py: Python<'_>,
        sel: Selection,
        n: usize,
        ti: (usize, usize),
        u: (usize, usize),
        out: (usize, usize, usize, usize, usize, usize),
    ) -> PyResult<()> {
        let (mat, params, lod) = self.select(&sel)?;
        // SAFETY: the wrapper's contract.
        let (ti, u) = unsafe { (input(ti), input(u)) };
        check_lens(n, &[ti.len()])?;
        check_lens(3 * n, &[u.len()])?;
        check_theta("theta_i", ti)?;
        check_unit("u", u)?;
        // SAFETY: the wrapper's contract.
        let (a, b, c, d, e, f) = unsafe {
            (
                Shared::of(
                    Out {
                        addr: out.0,
                        len: n,
                    }
                    .f32(),
                ),
                Shared::of(
                    Out {
                        addr: out.1,
                        len: n,
                    }
                    .f32(),
                ),
                Shared::of(
                    Out {
                        addr: out.2,
                        len: n,
                    }
                    .f32(),
                ),
                Shared::of(
                    Out {
                        addr: out.3,
                        len: 3 * n,
                    }
                    .f32(),
                ),
                Shared::of(
                    Out {
                        addr: out.4,
                        len: 3 * n,
                    }
                    .f32(),
                ),
                Shared::of(
                    Out {
                        addr: out.5,
                        len: n,
                    }
                    .i8(),
                ),
            )
        };
        py.allow_threads(|| {
            let q = Query {
                params: &params,
                lod,
            };
            for_blocks(n, |r| {
                for i in r {
                    let s = mat.sample(&q, ti[i], vec3(u, i));
                    let (to, phi, pdf, value, weight, lobe) = match s {
                        Some(s) => (
                            s.theta_o,
                            s.phi,
                            s.pdf,
                            s.value.0,
                            s.weight.0,
                            s.lobe.map_or(-1, |l| l.index() as i8),
                        ),
                        None => (0.0, 0.0, 0.0, [0.0; 3], [0.0; 3], -2),
                    };
                    // SAFETY: one task per index; outputs sized n and 3n.
                    unsafe {
                        a.set(i, to);
                        b.set(i, phi);
                        c.set(i, pdf);
                        for (k, (v, w)) in value.iter().zip(weight.iter()).enumerate() {
                            d.set(3 * i + k, *v);
                            e.set(3 * i + k, *w);
                        }
                        f.set(i, lobe);
                    }
                }
            })
        });
        Ok(())
    }

    /// `eval` for world-space tangents and directions (n×3 each).
    #[allow(clippy::too_many_arguments)]
    fn eval_world(
        &self,
        py: Python<'_>,
        sel: Selection,
        n: usize,
        u: (usize, usize),
        wi: (usize, usize),
        wo: (usize, usize),
        out: (usize, usize, usize),
    ) -> PyResult<()> {
        let (mat, params, lod) = self.select(&sel)?;
        let (u, wi, wo) = unsafe { world_inputs(n, u, wi, Some(wo))? };
        let wo = wo.unwrap_or_default();
        let o = unsafe { outs3(n, out) }?;
        py.allow_threads(|| {
            let q = Query {
                params: &params,
                lod,
            };
            for_blocks(n, |r| {
                for i in r {
                    let e = mat
                        .eval_world(&q, vec3(u, i), vec3(wi, i), vec3(wo, i))
                        .unwrap_or_default();
                    put(i, e.lobes, e.isotropic, e.total, o);
                }
            })
        });
        Ok(())
    }

    /// `pdf` for world-space tangents and directions.
    #[allow(clippy::too_many_arguments)]
    fn pdf_world(
        &self,
        py: Python<'_>,
        sel: Selection,
        n: usize,
        u: (usize, usize),
        wi: (usize, usize),
        wo: (usize, usize),
        out: usize,
    ) -> PyResult<()> {
        let (mat, params, lod) = self.select(&sel)?;
        let (u, wi, wo) = unsafe { world_inputs(n, u, wi, Some(wo))? };
        let wo = wo.unwrap_or_default();
        // SAFETY: the wrapper's contract.
        let o = Shared::of(unsafe { Out { addr: out, len: n }.f32() });
        py.allow_threads(|| {
            let q = Query {
                params: &params,
                lod,
            };
            for_blocks(n, |r| {
                for i in r {
                    let p = mat
                        .pdf_world(&q, vec3(u, i), vec3(wi, i), vec3(wo, i))
                        .unwrap_or(0.0);
                    // SAFETY: one task per index.
                    unsafe { o.set(i, p) };
                }
            })
        });
        Ok(())
    }

    /// `sample` for world-space tangents and incident directions: ωo (n×3), pdf, value,
    /// weight and lobe code as in `sample`.
    #[allow(clippy::too_many_arguments)]
    fn sample_world(
        &self,
        py: Python<'_>,
        sel: Selection,
        n: usize,
        u: (usize, usize),
        wi: (usize, usize),
        rnd: (usize, usize),
        out: (usize, usize, usize, usize, usize),
    ) -> PyResult<()> {
        let (mat, params, lod) = self.select(&sel)?;
        let (u, wi, _) = unsafe { world_inputs(n, u, wi, None)? };
        // SAFETY: the wrapper's contract.
        let rnd = unsafe { input(rnd) };
        check_lens(3 * n, &[rnd.len()])?;
        check_unit("u", rnd)?;
        // SAFETY: the wrapper's contract.
        let (a, c, d, e, f) = unsafe {
            (
                Shared::of(
                    Out {
                        addr: out.0,
                        len: 3 * n,
                    }
                    .f32(),
                ),
                Shared::of(
                    Out {
                        addr: out.1,
                        len: n,
                    }
                    .f32(),
                ),
                Shared::of(
                    Out {
                        addr: out.2,
                        len: 3 * n,
                    }
                    .f32(),
                ),
                Shared::of(
                    Out {
                        addr: out.3,
                        len: 3 * n,
                    }
                    .f32(),
                ),
                Shared::of(
                    Out {
                        addr: out.4,
                        len: n,
                    }
                    .i8(),
                ),
            )
        };
        py.allow_threads(|| {
            let q = Query {
                params: &params,
                lod,
            };
            for_blocks(n, |r| {
                for i in r {
                    let s = mat.sample_world(&q, vec3(u, i), vec3(wi, i), vec3(rnd, i));
                    let (wo, pdf, value, weight, lobe) = match s {
                        Some(s) => (
                            s.wo,
                            s.sample.pdf,
                            s.sample.value.0,
                            s.sample.weight.0,
                            s.sample.lobe.map_or(-1, |l| l.index() as i8),
                        ),
                        None => ([0.0; 3], 0.0, [0.0; 3], [0.0; 3], -2),
                    };
                    // SAFETY: one task per index; outputs sized n and 3n.
                    unsafe {
                        c.set(i, pdf);
                        for (k, x) in wo.iter().enumerate() {
                            a.set(3 * i + k, *x);
                        }
                        for (k, (v, w)) in value.iter().zip(weight.iter()).enumerate() {
                            d.set(3 * i + k, *v);
                            e.set(3 * i + k, *w);
                        }
                        f.set(i, lobe);
                    }
                }
            })
        });
        Ok(())
    }
}

fn check_lens(n: usize, lens: &[usize]) -> PyResult<()> {
    if lens.iter().any(|&l| l != n) {
        return Err(PyValueError::new_err(format!(
            "internal: array lengths {lens:?} differ from {n}"
        )));
    }
    Ok(())
}

/// The three outputs of eval/albedo: n×4×3, n×3, n×3.
///
/// # Safety
/// The wrapper's contract (arrays::Out::f32).
unsafe fn outs3(
    n: usize,
    out: (usize, usize, usize),
) -> PyResult<(Shared<f32>, Shared<f32>, Shared<f32>)> {
    // SAFETY: the caller's contract.
    unsafe {
        Ok((
            Shared::of(
                Out {
                    addr: out.0,
                    len: 12 * n,
                }
                .f32(),
            ),
            Shared::of(
                Out {
                    addr: out.1,
                    len: 3 * n,
                }
                .f32(),
            ),
            Shared::of(
                Out {
                    addr: out.2,
                    len: 3 * n,
                }
                .f32(),
            ),
        ))
    }
}

type World<'a> = (&'a [f32], &'a [f32], Option<&'a [f32]>);

/// Views and checks of the world-space inputs: finite, non-zero vectors.
///
/// # Safety
/// The wrapper's contract (arrays::In::slice).
unsafe fn world_inputs<'a>(
    n: usize,
    u: (usize, usize),
    wi: (usize, usize),
    wo: Option<(usize, usize)>,
) -> PyResult<World<'a>> {
    // SAFETY: the caller's contract.
    let (u, wi, wo) = unsafe { (input(u), input(wi), wo.map(|w| input(w))) };
    let mut lens = vec![u.len(), wi.len()];
    lens.extend(wo.map(|w| w.len()));
    check_lens(3 * n, &lens)?;
    let mut named = vec![("u", u), ("wi", wi)];
    named.extend(wo.map(|w| ("wo", w)));
    for (name, a) in named {
        check_finite(name, a)?;
        if let Some(i) = (0..n).find(|&i| vec3(a, i) == [0.0; 3]) {
            return Err(PyValueError::new_err(format!(
                "invalid {name}: the zero vector at index {i} (must be non-zero)"
            )));
        }
    }
    Ok((u, wi, wo))
}
