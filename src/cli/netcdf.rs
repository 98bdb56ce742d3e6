//! NetCDF-3 export (`--format nc`), through the pure-Rust `netcdf3` crate: what xarray
//! (`xr.open_dataset`, scipy backend) and MATLAB (`ncread`) read with named dimensions, CF-style
//! `units` and `long_name` attributes, and no C library on either side.
//!
//! - A table: one dimension `row`; each numeric column a `double` variable over it, named as the
//!   column, with the unit of the table's layout (else the one its name's suffix carries,
//!   `_hz` → Hz); a named column (receiver, source) a `char` variable `(row,
//!   <column>_strlen)` of UTF-8 names.
//! - A raw array (`--array`): its axes as dimensions (an axis repeated, as in `[mode, mode]`,
//!   gets `mode_2`), the values in `double` with the array's unit; a complex array as the two
//!   variables `<name>_re` and `<name>_im`; each axis for which the artifact holds a 1-D real
//!   array along it (`frequency_hz` along `frequency`) gets that array as its CF coordinate
//!   variable, named as the dimension.
//!
//! The 64-bit offset version is written when the data passes 2 GiB, the classic one otherwise.

use crate::store::{Array, DType, Payload};
use crate::study::export::Table;
use netcdf3::{DataSet, FileWriter, Version};
use std::path::Path;

/// Why a NetCDF file was not written.
#[derive(Debug, thiserror::Error)]
pub enum NetcdfError {
    /// A name is not a valid NetCDF-3 name, or the data set is inconsistent.
    #[error("NetCDF definition: {0}")]
    Definition(String),
    /// The array cannot be written as numbers.
    #[error("array {0} is a structured (bincode) value, not numeric")]
    NotNumeric(String),
    /// Writing the file failed.
    #[error("writing the NetCDF file: {0}")]
    Write(String),
}

impl From<NetcdfError> for std::io::Error {
    fn from(e: NetcdfError) -> Self {
        let kind = match e {
            NetcdfError::Write(_) => std::io::ErrorKind::Other,
            _ => std::io::ErrorKind::InvalidInput,
        };
        std::io::Error::new(kind, e.to_string())
    }
}

fn def(e: impl std::fmt::Debug) -> NetcdfError {
    NetcdfError::Definition(format!("{e:?}"))
}

/// The unit a column name's suffix carries (rnpipe names every quantity with its unit), or none.
pub fn column_unit(name: &str) -> Option<&'static str> {
    const SUFFIXES: [(&str, &str); 14] = [
        ("_db_per_m", "dB/m"),
        ("_dba", "dB(A) re 20 uPa"),
        ("_db", "dB"),
        ("_hz", "Hz"),
        ("_kmh", "km/h"),
        ("_per_m", "1/m"),
        ("_m_per_n", "m/N"),
        ("_pa", "Pa"),
        ("_pa2", "Pa2"),
        ("_w", "W"),
        ("_n", "N"),
        ("_s", "s"),
        ("_m", "m"),
        ("_kg", "kg"),
    ];
    SUFFIXES
        .iter()
        .find(|(s, _)| name.ends_with(s))
        .map(|(_, u)| *u)
}

/// Write `t` (public table `title`) to `path`.
pub fn write_table(
    t: &Table,
    title: &str,
    units: &[String],
    path: &Path,
) -> Result<(), NetcdfError> {
    let rows = t.rows.len();
    let mut ds = DataSet::new();
    ds.add_fixed_dim("row", rows).map_err(def)?;
    // Named columns: their names as UTF-8 bytes, padded with NUL to the longest.
    let mut chars: Vec<(String, Vec<u8>)> = vec![];
    for (c, name) in t.columns.iter().enumerate() {
        if t.labels.contains_key(&c) {
            let names: Vec<&str> = (0..rows)
                .map(|r| t.label(r, c).map(|n| n.unwrap_or("")))
                .collect::<Result<_, _>>()
                .map_err(NetcdfError::Definition)?;
            let width = names.iter().map(|n| n.len()).max().unwrap_or(0).max(1);
            let strlen = format!("{name}_strlen");
            ds.add_fixed_dim(&strlen, width).map_err(def)?;
            ds.add_var_u8(name, &["row", strlen.as_str()])
                .map_err(def)?;
            ds.add_var_attr_string(name, "_Encoding", "utf-8")
                .map_err(def)?;
            let mut bytes = Vec::with_capacity(rows * width);
            for n in names {
                bytes.extend(n.as_bytes());
                bytes.resize(bytes.len() + width - n.len(), 0);
            }
            chars.push((name.clone(), bytes));
        } else {
            ds.add_var_f64(name, &["row"]).map_err(def)?;
            let unit = units.get(c).filter(|u| !u.is_empty()).map(String::as_str);
            if let Some(u) = unit.or_else(|| column_unit(name)) {
                ds.add_var_attr_string(name, "units", u).map_err(def)?;
            }
        }
        ds.add_var_attr_string(name, "long_name", name)
            .map_err(def)?;
    }
    global_attributes(&mut ds, title)?;
    let mut w = open(path, &ds, 8 * rows * t.columns.len())?;
    for (c, name) in t.columns.iter().enumerate() {
        if !t.labels.contains_key(&c) {
            let v: Vec<f64> = t.rows.iter().map(|r| r[c]).collect();
            w.write_var_f64(name, &v).map_err(write)?;
        }
    }
    for (name, bytes) in &chars {
        w.write_var_u8(name, bytes).map_err(write)?;
    }
    w.close().map_err(write)
}

/// Write array `a` of node `node` (its artifact's arrays in `payload`, for the coordinates).
pub fn write_array(
    a: &Array,
    payload: &Payload,
    node: &str,
    path: &Path,
) -> Result<(), NetcdfError> {
    if a.dtype == DType::Bincode {
        return Err(NetcdfError::NotNumeric(a.name.clone()));
    }
    let dims = dimension_names(&a.axes);
    let mut ds = DataSet::new();
    for (d, n) in dims.iter().zip(&a.shape) {
        ds.add_fixed_dim(d, *n).map_err(def)?;
    }
    let dim_refs: Vec<&str> = dims.iter().map(String::as_str).collect();
    let parts: Vec<(String, Vec<f64>)> = values(a)
        .into_iter()
        .map(|(suffix, v)| (format!("{}{suffix}", a.name), v))
        .collect();
    for (name, _) in &parts {
        ds.add_var_f64(name, &dim_refs).map_err(def)?;
        ds.add_var_attr_string(name, "units", &a.unit)
            .map_err(def)?;
        ds.add_var_attr_string(name, "long_name", name)
            .map_err(def)?;
    }
    // CF coordinate variables: a 1-D real array of the artifact along a dimension of `a`.
    let mut coords: Vec<(String, Vec<f64>)> = vec![];
    for (d, (axis, n)) in dims.iter().zip(a.axes.iter().zip(&a.shape)) {
        let found = payload.arrays.iter().find(|c| {
            c.dtype == DType::F64 && c.axes.len() == 1 && &c.axes[0] == axis && c.shape[0] == *n
        });
        if let Some(c) = found {
            if parts.iter().any(|(name, _)| name == d) {
                continue;
            }
            ds.add_var_f64(d, &[d.as_str()]).map_err(def)?;
            ds.add_var_attr_string(d, "units", &c.unit).map_err(def)?;
            ds.add_var_attr_string(d, "long_name", &c.name)
                .map_err(def)?;
            coords.push((d.clone(), values(c).remove(0).1));
        }
    }
    global_attributes(&mut ds, &format!("{node}: {}", a.name))?;
    let bytes = 8
        * (parts
            .iter()
            .chain(&coords)
            .map(|(_, v)| v.len())
            .sum::<usize>());
    let mut w = open(path, &ds, bytes)?;
    for (name, v) in parts.iter().chain(&coords) {
        w.write_var_f64(name, v).map_err(write)?;
    }
    w.close().map_err(write)
}

/// Distinct dimension names for an array's axes: a repeated axis gets `_2`, `_3`, ...
fn dimension_names(axes: &[String]) -> Vec<String> {
    let mut out: Vec<String> = vec![];
    for a in axes {
        let mut name = a.clone();
        let mut k = 1;
        while out.contains(&name) {
            k += 1;
            name = format!("{a}_{k}");
        }
        out.push(name);
    }
    out
}

/// The values as `double`: `("", v)`, or `("_re", re), ("_im", im)` for a complex array.
fn values(a: &Array) -> Vec<(&'static str, Vec<f64>)> {
    let f = |c: &[u8]| f64::from_le_bytes(c.try_into().expect("8 bytes"));
    match a.dtype {
        DType::C128 => {
            let (re, im) = a
                .data
                .chunks_exact(16)
                .map(|c| (f(&c[..8]), f(&c[8..])))
                .unzip();
            vec![("_re", re), ("_im", im)]
        }
        DType::I64 => vec![(
            "",
            a.data
                .chunks_exact(8)
                .map(|c| i64::from_le_bytes(c.try_into().expect("8 bytes")) as f64)
                .collect(),
        )],
        _ => vec![("", a.data.chunks_exact(8).map(f).collect())],
    }
}

fn global_attributes(ds: &mut DataSet, title: &str) -> Result<(), NetcdfError> {
    ds.add_global_attr_string("title", title).map_err(def)?;
    ds.add_global_attr_string("Conventions", "CF-1.8")
        .map_err(def)?;
    ds.add_global_attr_string("source", concat!("rnpipe ", env!("CARGO_PKG_VERSION")))
        .map_err(def)
}

fn write(e: impl std::fmt::Debug) -> NetcdfError {
    NetcdfError::Write(format!("{e:?}"))
}

/// The writer with the header defined: classic, or 64-bit offset for more than 2 GiB of data.
fn open<'a>(path: &Path, ds: &'a DataSet, bytes: usize) -> Result<FileWriter<'a>, NetcdfError> {
    let version = if bytes > (2usize << 30) - (1 << 20) {
        Version::Offset64Bit
    } else {
        Version::Classic
    };
    let mut w = FileWriter::open(path).map_err(write)?;
    w.set_def(ds, version, 0).map_err(write)?;
    Ok(w)
}

#[cfg(test)]
mod tests {
    use super::*;
    use netcdf3::FileReader;

    /// A table with a named column and an array with a repeated axis, a complex dtype and a
    /// coordinate, read back: dimensions, names, units and values as written.
    #[test]
    fn tables_and_arrays_read_back() {
        let dir = tempfile::tempdir().unwrap();
        let t = Table {
            columns: vec!["receiver".into(), "band_hz".into(), "total_dba".into()],
            rows: vec![vec![0.0, 100.0, 71.5], vec![1.0, 125.0, 73.25]],
            labels: [(0, vec!["7.5m_1.2m".to_string(), "25m".to_string()])].into(),
        };
        let p = dir.path().join("t.nc");
        write_table(&t, "noise.bands", &[], &p).unwrap();
        let mut r = FileReader::open(&p).unwrap();
        let vars = r.read_all_vars().unwrap();
        let ds = r.data_set();
        assert_eq!(ds.dim_size("row"), Some(2));
        assert_eq!(vars["total_dba"].get_f64().unwrap(), &[71.5, 73.25]);
        assert_eq!(ds.get_var_attr_as_string("band_hz", "units").unwrap(), "Hz");
        assert_eq!(
            ds.get_var_attr_as_string("total_dba", "units").unwrap(),
            "dB(A) re 20 uPa"
        );
        let names = vars["receiver"].get_u8().unwrap();
        assert_eq!(&names[..9], b"7.5m_1.2m");
        assert_eq!(&names[9..12], b"25m");
        assert!(names[12..].iter().all(|b| *b == 0));

        let mut pl = Payload::new();
        pl.push_f64("frequency_hz", &["frequency"], &[3], "Hz", &[1.0, 2.0, 3.0]);
        let c: Vec<num_complex::Complex64> = (0..12)
            .map(|i| num_complex::Complex64::new(i as f64, -(i as f64)))
            .collect();
        pl.push_c128("r", &["mode", "mode", "frequency"], &[2, 2, 3], "kg/s", &c);
        let p = dir.path().join("a.nc");
        write_array(pl.get("r").unwrap(), &pl, "wheel.radiation", &p).unwrap();
        let mut r = FileReader::open(&p).unwrap();
        let vars = r.read_all_vars().unwrap();
        let ds = r.data_set();
        assert_eq!(ds.dim_names(), ["mode", "mode_2", "frequency"]);
        assert_eq!(vars["r_re"].get_f64().unwrap()[5], 5.0);
        assert_eq!(vars["r_im"].get_f64().unwrap()[5], -5.0);
        assert_eq!(vars["frequency"].get_f64().unwrap(), &[1.0, 2.0, 3.0]);
        assert_eq!(
            ds.get_var_attr_as_string("frequency", "units").unwrap(),
            "Hz"
        );
        assert_eq!(ds.get_var_attr_as_string("r_re", "units").unwrap(), "kg/s");
    }

    #[test]
    fn column_units_follow_the_suffix() {
        assert_eq!(column_unit("decay_db_per_m"), Some("dB/m"));
        assert_eq!(column_unit("frequency_hz"), Some("Hz"));
        assert_eq!(column_unit("wheel_lpafmax_dba"), Some("dB(A) re 20 uPa"));
        assert_eq!(column_unit("beta_per_m"), Some("1/m"));
        assert_eq!(column_unit("re"), None);
    }
}
