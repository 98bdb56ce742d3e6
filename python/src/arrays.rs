//! Artifacts' arrays and public tables as numpy arrays, with the names and units beside them.

use crate::errors;
use numpy::{Complex64, PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rnpipe::store::{Array, Artifact, DType, Store};
use rnpipe::study::table::Table;
use std::path::PathBuf;

/// The values of `a` as a numpy array of its shape: `float64`, `complex128`, `int64`, or the
/// raw bytes (`uint8`) of a bincode-encoded structure.
pub fn values<'py>(py: Python<'py>, a: &Array) -> PyResult<Bound<'py, PyAny>> {
    let words = |n: usize| a.data.chunks_exact(n);
    let flat: Bound<'py, PyAny> = match a.dtype {
        DType::F64 => PyArray1::from_vec(
            py,
            words(8)
                .map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes")))
                .collect(),
        )
        .into_any(),
        DType::C128 => PyArray1::from_vec(
            py,
            words(16)
                .map(|b| {
                    let re = f64::from_le_bytes(b[..8].try_into().expect("8 bytes"));
                    let im = f64::from_le_bytes(b[8..].try_into().expect("8 bytes"));
                    Complex64::new(re, im)
                })
                .collect(),
        )
        .into_any(),
        DType::I64 => PyArray1::from_vec(
            py,
            words(8)
                .map(|b| i64::from_le_bytes(b.try_into().expect("8 bytes")))
                .collect(),
        )
        .into_any(),
        DType::Bincode => return Ok(PyArray1::from_slice(py, &a.data).into_any()),
    };
    flat.call_method1("reshape", (a.shape.clone(),))
}

/// One array as a dict: `name`, `values`, `axes`, `unit`, `dtype`.
pub fn array_dict<'py>(py: Python<'py>, a: &Array) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("name", &a.name)?;
    d.set_item("values", values(py, a)?)?;
    d.set_item("axes", a.axes.clone())?;
    d.set_item("unit", &a.unit)?;
    d.set_item("dtype", a.dtype.numpy())?;
    Ok(d)
}

/// An artifact as a dict: `meta` (JSON text of its metadata) and `arrays` (a list of
/// [`array_dict`]s in stored order).
pub fn artifact_dict<'py>(py: Python<'py>, art: &Artifact) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("meta", errors::json(&art.meta)?)?;
    let arrays = PyList::empty(py);
    for a in &art.payload.arrays {
        arrays.append(array_dict(py, a)?)?;
    }
    d.set_item("arrays", arrays)?;
    Ok(d)
}

/// A public table as a dict: `columns`, `values` (float64, rows × columns, as the writers
/// write them) and `labels` (column → its names, for the columns that hold indices into them).
pub fn table_dict<'py>(py: Python<'py>, t: &Table) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("columns", t.columns.clone())?;
    let flat: Vec<f64> = t.rows.iter().flatten().copied().collect();
    let values = PyArray1::from_vec(py, flat).reshape([t.rows.len(), t.columns.len()])?;
    d.set_item("values", values)?;
    let labels = PyDict::new(py);
    for (c, names) in &t.labels {
        labels.set_item(&t.columns[*c], names.clone())?;
    }
    d.set_item("labels", labels)?;
    Ok(d)
}

/// Read an `.mcap` artifact file and verify it as the store verifies what it reads: the
/// whole-file checksum against `<file>.b3` beside it, then the metadata and payload hashes.
/// Returns `{"meta": JSON text, "arrays": [...]}`.
#[pyfunction]
pub fn open_artifact(py: Python<'_>, path: PathBuf) -> PyResult<Bound<'_, PyDict>> {
    let art = py
        .detach(|| Store::read_file(&path))
        .map_err(errors::artifact)?;
    artifact_dict(py, &art)
}
