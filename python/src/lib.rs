//! `fiberlut._native`: the compiled half of the Python package `fiberlut` (docs/python.md).
//!
//! The Python layer (`python/fiberlut/`) checks dtypes and shapes, broadcasts the inputs,
//! makes them contiguous `float32` arrays and allocates the outputs; it then hands this
//! module the arrays' addresses and the element count. Every function here releases the GIL
//! and splits large arrays over the rayon pool; each element is computed independently, so
//! results are identical at any thread count.
//!
//! Errors carry the command line's messages: the CLI's own helpers (`cli::lut::select`,
//! `cli::params::ParamArgs::resolve`, …) are called wherever the CLI has one.

use pyo3::create_exception;
use pyo3::prelude::*;

mod arrays;
mod bake;
mod models;
mod table;

create_exception!(
    fiberlut,
    LoadError,
    pyo3::exceptions::PyValueError,
    "A file that exists but is not a valid fiberlut table (bad magic, checksum, metadata, …)."
);

/// anyhow's `{:#}` joins the context chain on one line, as the CLI prints it.
pub(crate) fn message(e: &anyhow::Error) -> String {
    format!("{e:#}").replace('\n', " ")
}

pub(crate) fn value_error(e: anyhow::Error) -> PyErr {
    pyo3::exceptions::PyValueError::new_err(message(&e))
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("LoadError", m.py().get_type::<LoadError>())?;
    m.add_class::<table::Table>()?;
    m.add_function(wrap_pyfunction!(models::model_eval, m)?)?;
    m.add_function(wrap_pyfunction!(models::model_names, m)?)?;
    m.add_function(wrap_pyfunction!(models::resolve_params, m)?)?;
    m.add_function(wrap_pyfunction!(models::mc, m)?)?;
    m.add_function(wrap_pyfunction!(bake::bake, m)?)?;
    m.add_function(wrap_pyfunction!(bake::read_exr, m)?)?;
    m.add_function(wrap_pyfunction!(arrays::thread_count, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
