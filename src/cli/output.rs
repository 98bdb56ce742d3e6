//! Writers for exported tables and arrays: CSV, JSON, NetCDF ([`super::netcdf`]) and NumPy
//! `.npy` (format version 1.0:
//! magic, header dict padded to a multiple of 64 bytes, raw little-endian data). Written here
//! rather than with a crate because tables are structured arrays with named fields, which is a
//! ten-line header, and the result is checked by reading it back in the tests.

use super::flags::ExportFormat;
use crate::store::{Array, DType};
use crate::study::export::Table;
use std::io::Write;
use std::path::Path;

fn sink(path: Option<&Path>) -> std::io::Result<Box<dyn Write>> {
    Ok(match path {
        Some(p) => Box::new(std::io::BufWriter::new(std::fs::File::create(p)?)),
        None => Box::new(std::io::BufWriter::new(std::io::stdout())),
    })
}

/// NPY header for a dtype description and shape.
pub fn npy_header(descr: &str, shape: &[usize]) -> Vec<u8> {
    let shape_s = match shape.len() {
        1 => format!("({},)", shape[0]),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    let mut dict = format!("{{'descr': {descr}, 'fortran_order': False, 'shape': {shape_s}, }}");
    let total = 10 + dict.len() + 1;
    dict.push_str(&" ".repeat((64 - total % 64) % 64));
    dict.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend((dict.len() as u16).to_le_bytes());
    out.extend(dict.as_bytes());
    out
}

/// The output file a binary format needs.
fn needs_file<'a>(path: Option<&'a Path>, format: &str) -> std::io::Result<&'a Path> {
    path.ok_or_else(|| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("{format} needs -o FILE"),
        )
    })
}

fn invalid(e: String) -> std::io::Error {
    std::io::Error::new(std::io::ErrorKind::InvalidData, e)
}

/// The CSV header comment: the table and each column's unit (`# rnpipe export noise.bands;
/// units: band_hz [Hz]; total_dba [dB(A) re 20 uPa]`), for readers that skip `#` lines
/// (numpy's `loadtxt`, pandas' `comment="#"`, MATLAB's `CommentStyle`). Without a comma, so
/// that a reader that does not skip it fails on the next line rather than taking it for the
/// header.
fn csv_comment(t: &Table, title: &str, units: &[String]) -> String {
    let with: Vec<String> = t
        .columns
        .iter()
        .zip(units)
        .filter(|(_, u)| !u.is_empty())
        .map(|(c, u)| format!("{c} [{u}]"))
        .collect();
    format!("# rnpipe export {title}; units: {}", with.join("; "))
}

/// Write table `title`, each column with its unit from `units` (parallel to the columns, ""
/// for names and indices): named columns as strings (CSV, JSON, NetCDF) or fixed-width unicode
/// fields (NPY); the units in a CSV header comment, a JSON `units` list, NPY field titles
/// (`column [unit]`) and NetCDF `units` attributes.
pub fn write_table(
    t: &Table,
    title: &str,
    units: &[String],
    format: ExportFormat,
    path: Option<&Path>,
) -> std::io::Result<()> {
    match format {
        ExportFormat::Nc => Ok(super::netcdf::write_table(
            t,
            title,
            units,
            needs_file(path, "nc")?,
        )?),
        ExportFormat::Msh | ExportFormat::Wav => Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "--format msh is only for wheelset.mesh, wav only for noise.audio",
        )),
        ExportFormat::Csv => {
            let mut w = sink(path)?;
            writeln!(w, "{}", csv_comment(t, title, units))?;
            writeln!(w, "{}", t.columns.join(","))?;
            for (i, r) in t.rows.iter().enumerate() {
                let cells = r
                    .iter()
                    .enumerate()
                    .map(|(c, v)| {
                        Ok(t.label(i, c)?
                            .map_or_else(|| format!("{v:e}"), String::from))
                    })
                    .collect::<Result<Vec<_>, String>>()
                    .map_err(invalid)?;
                writeln!(w, "{}", cells.join(","))?;
            }
            w.flush()
        }
        ExportFormat::Json => {
            let mut w = sink(path)?;
            let rows = (0..t.rows.len())
                .map(|i| {
                    (0..t.columns.len())
                        .map(|c| {
                            Ok(match t.label(i, c)? {
                                Some(name) => serde_json::json!(name),
                                None => serde_json::json!(t.rows[i][c]),
                            })
                        })
                        .collect::<Result<Vec<_>, String>>()
                })
                .collect::<Result<Vec<_>, String>>()
                .map_err(invalid)?;
            let v = serde_json::json!({"columns": t.columns, "units": units, "rows": rows});
            writeln!(w, "{v}")?;
            w.flush()
        }
        ExportFormat::Npy => write_npy_table(t, units, needs_file(path, "npy")?),
    }
}

/// A structured array with one field per column: `<f8`, or `<U{n}` (n UTF-32 code units, the
/// longest name) for a named column; a column with a unit has the title `column [unit]`
/// (`a.dtype.fields["band_hz"][2]`).
fn write_npy_table(t: &Table, units: &[String], p: &Path) -> std::io::Result<()> {
    let width: Vec<Option<usize>> = (0..t.columns.len())
        .map(|c| {
            t.labels.get(&c).map(|names| {
                names
                    .iter()
                    .map(|n| n.chars().count())
                    .max()
                    .unwrap_or(0)
                    .max(1)
            })
        })
        .collect();
    let descr = format!(
        "[{}]",
        t.columns
            .iter()
            .zip(&width)
            .zip(units)
            .map(|((c, w), u)| {
                let field = if u.is_empty() {
                    format!("'{c}'")
                } else {
                    format!("('{c} [{u}]', '{c}')")
                };
                match w {
                    Some(n) => format!("({field}, '<U{n}')"),
                    None => format!("({field}, '<f8')"),
                }
            })
            .collect::<Vec<_>>()
            .join(", ")
    );
    let mut w = sink(Some(p))?;
    w.write_all(&npy_header(&descr, &[t.rows.len()]))?;
    for (i, r) in t.rows.iter().enumerate() {
        for (c, v) in r.iter().enumerate() {
            match (t.label(i, c).map_err(invalid)?, width[c]) {
                (Some(name), Some(n)) => {
                    let mut units: Vec<u32> = name.chars().map(u32::from).collect();
                    units.resize(n, 0);
                    for u in units {
                        w.write_all(&u.to_le_bytes())?;
                    }
                }
                _ => w.write_all(&v.to_le_bytes())?,
            }
        }
    }
    w.flush()
}

/// Write one raw array of node `node` (npy keeps dtype and shape, NetCDF also the axes and the
/// coordinates among `payload`'s arrays; CSV/JSON flatten to `index…,value` rows).
pub fn write_array(
    a: &Array,
    payload: &crate::store::Payload,
    node: &str,
    format: ExportFormat,
    path: Option<&Path>,
) -> std::io::Result<()> {
    if a.dtype == DType::Bincode {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!(
                "array {} is a structured (bincode) value, not numeric",
                a.name
            ),
        ));
    }
    match format {
        ExportFormat::Msh | ExportFormat::Wav => Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "--format msh is only for wheelset.mesh, wav only for noise.audio",
        )),
        ExportFormat::Nc => Ok(super::netcdf::write_array(
            a,
            payload,
            node,
            needs_file(path, "nc")?,
        )?),
        ExportFormat::Npy => {
            let mut w = sink(Some(needs_file(path, "npy")?))?;
            w.write_all(&npy_header(&format!("'{}'", a.dtype.numpy()), &a.shape))?;
            w.write_all(&a.data)?;
            w.flush()
        }
        ExportFormat::Csv | ExportFormat::Json => {
            let vals: Vec<Vec<f64>> = match a.dtype {
                DType::C128 => a
                    .data
                    .chunks_exact(16)
                    .map(|c| {
                        vec![
                            f64::from_le_bytes(c[..8].try_into().expect("8")),
                            f64::from_le_bytes(c[8..].try_into().expect("8")),
                        ]
                    })
                    .collect(),
                DType::I64 => a
                    .data
                    .chunks_exact(8)
                    .map(|c| vec![i64::from_le_bytes(c.try_into().expect("8")) as f64])
                    .collect(),
                _ => a
                    .data
                    .chunks_exact(8)
                    .map(|c| vec![f64::from_le_bytes(c.try_into().expect("8"))])
                    .collect(),
            };
            let mut columns: Vec<String> = a.axes.iter().map(|x| format!("{x}_index")).collect();
            if a.dtype == DType::C128 {
                columns.extend(["re".into(), "im".into()]);
            } else {
                columns.push("value".into());
            }
            let mut rows = Vec::with_capacity(vals.len());
            for (flat, v) in vals.into_iter().enumerate() {
                let mut idx = vec![0.0; a.shape.len()];
                let mut rem = flat;
                for d in (0..a.shape.len()).rev() {
                    idx[d] = (rem % a.shape[d]) as f64;
                    rem /= a.shape[d];
                }
                idx.extend(v);
                rows.push(idx);
            }
            let mut units = vec![String::new(); a.axes.len()];
            units.resize(columns.len(), a.unit.clone());
            write_table(
                &Table {
                    columns,
                    rows,
                    labels: Default::default(),
                },
                &format!("{node} --array {}", a.name),
                &units,
                format,
                path,
            )
        }
    }
}

/// Write the wheelset cross-section: Gmsh `.msh` (to edit and read back), or a CSV/JSON table of
/// the nodes `node,r_m,y_m`.
pub fn write_mesh(
    mesh: &rnpipe_wheelset::mesh::Mesh,
    format: ExportFormat,
    path: Option<&Path>,
) -> std::io::Result<()> {
    match format {
        ExportFormat::Msh => {
            let mut w = sink(path)?;
            w.write_all(rnpipe_wheelset::gmsh::write(mesh).as_bytes())?;
            w.flush()
        }
        other => {
            let t = crate::study::export::Table {
                columns: vec!["node".into(), "r_m".into(), "y_m".into()],
                rows: mesh
                    .nodes
                    .iter()
                    .enumerate()
                    .map(|(i, p)| vec![i as f64, p[0], p[1]])
                    .collect(),
                labels: Default::default(),
            };
            let units = [String::new(), "m".into(), "m".into()];
            write_table(&t, "wheelset.mesh", &units, other, path)
        }
    }
}
