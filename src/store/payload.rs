//! Typed payloads: an ordered list of named n-dimensional arrays.
//!
//! Arrays are stored raw little-endian; complex values as interleaved (re, im) `f64` pairs
//! (numpy `<c16`). Structured values (a stage's typed output that is not a plain array) are
//! encoded with bincode 2 and stored as a `u8` array whose dtype is `bincode`.

use num_complex::Complex64 as C64;
use serde::{de::DeserializeOwned, Serialize};

/// Element type of an [`Array`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DType {
    /// IEEE-754 binary64, numpy `<f8`.
    F64,
    /// Complex of two binary64, numpy `<c16`.
    C128,
    /// Signed 64-bit integer, numpy `<i8`.
    I64,
    /// A bincode-2 encoded structure (opaque bytes, numpy `|u1`).
    Bincode,
}

impl DType {
    /// The numpy dtype string (`bincode` for structured payloads).
    pub fn numpy(self) -> &'static str {
        match self {
            DType::F64 => "<f8",
            DType::C128 => "<c16",
            DType::I64 => "<i8",
            DType::Bincode => "bincode",
        }
    }
    /// Parse a numpy dtype string written by [`DType::numpy`].
    pub fn from_numpy(s: &str) -> Option<Self> {
        Some(match s {
            "<f8" => DType::F64,
            "<c16" => DType::C128,
            "<i8" => DType::I64,
            "bincode" => DType::Bincode,
            _ => return None,
        })
    }
    /// Bytes per element.
    pub fn size(self) -> usize {
        match self {
            DType::F64 | DType::I64 => 8,
            DType::C128 => 16,
            DType::Bincode => 1,
        }
    }
}

/// One named array with its axes (e.g. `frequency`, `wavenumber`) and unit.
#[derive(Clone, Debug, PartialEq)]
pub struct Array {
    /// Name, unique in the payload (also the MCAP topic).
    pub name: String,
    /// Element type.
    pub dtype: DType,
    /// Shape, row-major (C order).
    pub shape: Vec<usize>,
    /// One axis name per dimension.
    pub axes: Vec<String>,
    /// Physical unit of the values (SI), free text.
    pub unit: String,
    /// Raw little-endian bytes.
    pub data: Vec<u8>,
}

/// Errors reading a payload.
#[derive(Debug, thiserror::Error)]
pub enum PayloadError {
    /// The array is absent.
    #[error("artifact has no array named `{0}`")]
    Missing(String),
    /// The array has another type.
    #[error("array `{name}` is {found:?}, expected {expected:?}")]
    WrongType {
        /// Array name.
        name: String,
        /// Its dtype.
        found: DType,
        /// The dtype asked for.
        expected: DType,
    },
    /// Bincode decoding failed.
    #[error("array `{0}`: cannot decode: {1}")]
    Decode(String, String),
    /// Payloads to concatenate do not line up.
    #[error("cannot concatenate: {0}")]
    Concat(String),
}

/// The arrays a stage produces.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Payload {
    /// Arrays in the order they were added.
    pub arrays: Vec<Array>,
}

fn axes_vec(axes: &[&str]) -> Vec<String> {
    axes.iter().map(|s| s.to_string()).collect()
}

impl Payload {
    /// An empty payload.
    pub fn new() -> Self {
        Self::default()
    }

    /// Append `a` after checking that its shape holds `count` elements.
    fn push_checked(&mut self, a: Array, count: usize) {
        assert_eq!(
            a.shape.iter().product::<usize>(),
            count,
            "shape of {}",
            a.name
        );
        self.arrays.push(a);
    }

    /// Add a real array. `shape` must multiply to `values.len()`.
    pub fn push_f64(
        &mut self,
        name: &str,
        axes: &[&str],
        shape: &[usize],
        unit: &str,
        values: &[f64],
    ) {
        let data = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        let a = Array {
            name: name.into(),
            dtype: DType::F64,
            shape: shape.to_vec(),
            axes: axes_vec(axes),
            unit: unit.into(),
            data,
        };
        self.push_checked(a, values.len());
    }

    /// Add a complex array (interleaved re, im).
    pub fn push_c128(
        &mut self,
        name: &str,
        axes: &[&str],
        shape: &[usize],
        unit: &str,
        values: &[C64],
    ) {
        let data = values
            .iter()
            .flat_map(|v| v.re.to_le_bytes().into_iter().chain(v.im.to_le_bytes()))
            .collect();
        let a = Array {
            name: name.into(),
            dtype: DType::C128,
            shape: shape.to_vec(),
            axes: axes_vec(axes),
            unit: unit.into(),
            data,
        };
        self.push_checked(a, values.len());
    }

    /// Add a structured value (bincode 2, standard configuration).
    pub fn push_bincode<T: Serialize>(&mut self, name: &str, value: &T) {
        let data = bincode::serde::encode_to_vec(value, bincode::config::standard())
            .expect("bincode encoding of plain data");
        let len = data.len();
        self.arrays.push(Array {
            name: name.into(),
            dtype: DType::Bincode,
            shape: vec![len],
            axes: vec!["byte".into()],
            unit: String::new(),
            data,
        });
    }

    /// The array called `name`.
    pub fn get(&self, name: &str) -> Result<&Array, PayloadError> {
        self.arrays
            .iter()
            .find(|a| a.name == name)
            .ok_or_else(|| PayloadError::Missing(name.into()))
    }

    fn typed(&self, name: &str, dt: DType) -> Result<&Array, PayloadError> {
        let a = self.get(name)?;
        if a.dtype != dt {
            return Err(PayloadError::WrongType {
                name: name.into(),
                found: a.dtype,
                expected: dt,
            });
        }
        Ok(a)
    }

    /// A real array's values and shape.
    pub fn f64s(&self, name: &str) -> Result<(Vec<usize>, Vec<f64>), PayloadError> {
        let a = self.typed(name, DType::F64)?;
        let v = a
            .data
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect();
        Ok((a.shape.clone(), v))
    }

    /// A complex array's values and shape.
    pub fn c128s(&self, name: &str) -> Result<(Vec<usize>, Vec<C64>), PayloadError> {
        let a = self.typed(name, DType::C128)?;
        let v = a
            .data
            .chunks_exact(16)
            .map(|c| {
                C64::new(
                    f64::from_le_bytes(c[..8].try_into().expect("8 bytes")),
                    f64::from_le_bytes(c[8..].try_into().expect("8 bytes")),
                )
            })
            .collect();
        Ok((a.shape.clone(), v))
    }

    /// Decode a structured value.
    pub fn bincode<T: DeserializeOwned>(&self, name: &str) -> Result<T, PayloadError> {
        let a = self.typed(name, DType::Bincode)?;
        bincode::serde::decode_from_slice(&a.data, bincode::config::standard())
            .map(|(v, _)| v)
            .map_err(|e| PayloadError::Decode(name.into(), e.to_string()))
    }

    /// Whether any real or complex value is NaN or infinite (an artifact must never hold one).
    pub fn first_non_finite(&self) -> Option<String> {
        for a in &self.arrays {
            if matches!(a.dtype, DType::F64 | DType::C128) {
                let bad = a
                    .data
                    .chunks_exact(8)
                    .any(|c| !f64::from_le_bytes(c.try_into().expect("8 bytes")).is_finite());
                if bad {
                    return Some(a.name.clone());
                }
            }
        }
        None
    }

    /// blake3 of the payload content: every array's name, dtype, shape, axes, unit and bytes, in
    /// order. Independent of metadata such as creation time, so equal inputs give equal hashes.
    pub fn hash(&self) -> String {
        let mut h = blake3::Hasher::new();
        h.update(b"rnpipe-payload-v1");
        for a in &self.arrays {
            for s in [a.name.as_str(), a.dtype.numpy(), a.unit.as_str()] {
                h.update(&(s.len() as u64).to_le_bytes());
                h.update(s.as_bytes());
            }
            h.update(&(a.shape.len() as u64).to_le_bytes());
            for d in &a.shape {
                h.update(&(*d as u64).to_le_bytes());
            }
            for ax in &a.axes {
                h.update(&(ax.len() as u64).to_le_bytes());
                h.update(ax.as_bytes());
            }
            h.update(&(a.data.len() as u64).to_le_bytes());
            h.update(&a.data);
        }
        h.finalize().to_hex().to_string()
    }

    /// Concatenate payloads of one layout along the axis named `axis`.
    ///
    /// Every part must hold the same arrays in the same order, with equal dtype, axes and unit.
    /// An array with `axis` among its axes is joined along it (the other dimensions must agree);
    /// any other array, structured values included, must be byte-identical in every part and is
    /// kept once. The result is what one computation over all the parts' entries would have
    /// written, if each entry is computed independently of the others.
    pub fn concat(parts: &[&Payload], axis: &str) -> Result<Payload, PayloadError> {
        let bad = |m: String| PayloadError::Concat(m);
        let (first, rest) = parts.split_first().ok_or_else(|| bad("no parts".into()))?;
        if let Some(p) = rest.iter().find(|p| p.arrays.len() != first.arrays.len()) {
            return Err(bad(format!(
                "parts hold {} and {} arrays",
                first.arrays.len(),
                p.arrays.len()
            )));
        }
        let mut out = Payload::new();
        for (i, a) in first.arrays.iter().enumerate() {
            let same: Vec<&Array> = rest
                .iter()
                .map(|p| {
                    p.arrays
                        .get(i)
                        .filter(|b| {
                            b.name == a.name
                                && b.dtype == a.dtype
                                && b.axes == a.axes
                                && b.unit == a.unit
                        })
                        .ok_or_else(|| bad(format!("array {i} (`{}`) differs in layout", a.name)))
                })
                .collect::<Result<_, _>>()?;
            let Some(k) = a.axes.iter().position(|x| x == axis) else {
                if let Some(b) = same.iter().find(|b| b.data != a.data) {
                    return Err(bad(format!("`{}` differs between parts", b.name)));
                }
                out.arrays.push(a.clone());
                continue;
            };
            let all: Vec<&Array> = std::iter::once(a).chain(same).collect();
            out.arrays.push(join(&all, k)?);
        }
        Ok(out)
    }
}

/// Arrays of one layout joined along dimension `k` (row-major: for each index of the leading
/// dimensions, the parts' blocks one after the other).
fn join(parts: &[&Array], k: usize) -> Result<Array, PayloadError> {
    let a = parts[0];
    let outer: usize = a.shape[..k].iter().product();
    let inner: usize = a.shape[k + 1..].iter().product::<usize>() * a.dtype.size();
    for b in parts {
        let other = |s: &[usize]| [&s[..k], &s[k + 1..]].concat();
        if other(&b.shape) != other(&a.shape) {
            return Err(PayloadError::Concat(format!(
                "`{}` of shapes {:?} and {:?} along {}",
                a.name, a.shape, b.shape, a.axes[k]
            )));
        }
    }
    let mut data = Vec::with_capacity(parts.iter().map(|b| b.data.len()).sum());
    for o in 0..outer {
        for b in parts {
            let block = b.shape[k] * inner;
            data.extend_from_slice(&b.data[o * block..(o + 1) * block]);
        }
    }
    let mut shape = a.shape.clone();
    shape[k] = parts.iter().map(|b| b.shape[k]).sum();
    Ok(Array {
        name: a.name.clone(),
        dtype: a.dtype,
        shape,
        axes: a.axes.clone(),
        unit: a.unit.clone(),
        data,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A payload of receivers `rs`: a `[set][receiver][band]` table whose value encodes its
    /// indices, a shared band axis and a structured grid.
    fn part(rs: &[usize]) -> Payload {
        let mut p = Payload::new();
        p.push_bincode("grid", &(0.5f64, 7usize));
        p.push_f64("band_hz", &["band"], &[3], "Hz", &[100.0, 125.0, 160.0]);
        let v: Vec<f64> = (0..2)
            .flat_map(|s| {
                rs.iter()
                    .flat_map(move |r| (0..3).map(move |b| (100 * s + 10 * r + b) as f64))
            })
            .collect();
        p.push_f64(
            "energy",
            &["set", "receiver", "band"],
            &[2, rs.len(), 3],
            "Pa2 s",
            &v,
        );
        let c: Vec<C64> = rs
            .iter()
            .map(|r| C64::new(*r as f64, -(*r as f64)))
            .collect();
        p.push_c128("h", &["receiver"], &[rs.len()], "m", &c);
        p
    }

    #[test]
    fn concat_along_an_inner_axis_equals_the_joint_payload() {
        let joint = part(&[0, 1, 2]);
        let (a, b) = (part(&[0]), part(&[1, 2]));
        let c = Payload::concat(&[&a, &b], "receiver").unwrap();
        assert_eq!(c, joint);
        assert_eq!(c.hash(), joint.hash());
        // One part is the identity.
        assert_eq!(Payload::concat(&[&joint], "receiver").unwrap(), joint);
    }

    #[test]
    fn concat_refuses_parts_that_do_not_line_up() {
        let a = part(&[0]);
        let err = |b: &Payload| {
            Payload::concat(&[&a, b], "receiver")
                .unwrap_err()
                .to_string()
        };
        let mut b = part(&[1]);
        b.arrays[1] = Array {
            data: 0f64.to_le_bytes().repeat(3),
            ..b.arrays[1].clone()
        };
        assert!(err(&b).contains("`band_hz` differs"), "{}", err(&b));
        let mut b = part(&[1]);
        b.arrays.pop();
        assert!(err(&b).contains("arrays"), "{}", err(&b));
        let mut b = part(&[1]);
        b.arrays[2].unit = "Pa".into();
        assert!(err(&b).contains("layout"), "{}", err(&b));
        let mut b = part(&[1]);
        let e = &mut b.arrays[2];
        e.shape = vec![1, 1, 6];
        assert!(err(&b).contains("shapes"), "{}", err(&b));
        assert!(Payload::concat(&[], "receiver").is_err());
    }
}
