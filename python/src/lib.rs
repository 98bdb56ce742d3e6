//! `rnpipe._native`: the rnpipe library for the `rnpipe` Python package.
//!
//! Thin on purpose: every function calls the library the CLI calls (`study::load`,
//! `study::graph`, `runner::build`, `study::export::table`, ...) and hands back plain values:
//! numbers as numpy arrays (bit for bit what the store holds), structures as JSON text that the
//! package decodes. The labelling (xarray, pandas) and the progress bars are the package's
//! Python (`rnpipe/`).
//!
//! - [`study`]: the `Study` class (loading, status, exports, figures, sweeps);
//! - [`build`]: building with the GIL released, progress events and Ctrl-C;
//! - [`arrays`]: artifacts' arrays and tables as numpy;
//! - [`errors`]: the exception classes, mapped from the library's typed errors.

mod arrays;
mod build;
mod errors;
mod study;

use pyo3::prelude::*;

/// The package's native module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<study::Study>()?;
    m.add_function(wrap_pyfunction!(arrays::open_artifact, m)?)?;
    m.add_function(wrap_pyfunction!(study::tables, m)?)?;
    m.add_function(wrap_pyfunction!(study::embedded_config, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("MAX_JOBS", rnpipe::runner::MAX_JOBS)?;
    errors::register(m)
}
