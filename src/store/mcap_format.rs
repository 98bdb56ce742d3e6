//! The artifact container: an MCAP file (zstd-compressed chunks).
//!
//! - One metadata record named `rnpipe.artifact` holding the [`Meta`] fields as strings
//!   (`params` and `inputs` as JSON) and `meta_blake3`, the hash of the other entries.
//! - One message per array. Its channel's topic is the array name; its schema (encoding
//!   `jsonschema`) is a JSON object `{"dtype": "<c16", "shape": [..], "axes": [..], "unit": ".."}`,
//!   repeated in the channel metadata; the message data is the raw little-endian bytes
//!   (complex as interleaved f64). A Python user reads an array with the `mcap` package and numpy:
//!   `np.frombuffer(msg.data, dtype=json.loads(schema.data)["dtype"]).reshape(shape)`.

use super::mcap_lengths::{check_records, records_of_file, LengthError};
use super::meta::Meta;
use super::payload::{Array, DType, Payload};
use std::collections::BTreeMap;
use std::io::Cursor;

/// Encoding/decoding failures.
#[derive(Debug, thiserror::Error)]
pub enum FormatError {
    /// MCAP library error.
    #[error("mcap: {0}")]
    Mcap(#[from] mcap::McapError),
    /// Structure error.
    #[error("{0}")]
    Invalid(String),
}

impl From<LengthError> for FormatError {
    fn from(e: LengthError) -> Self {
        FormatError::Invalid(e.0)
    }
}

const META_NAME: &str = "rnpipe.artifact";

fn schema_json(a: &Array) -> String {
    serde_json::json!({"dtype": a.dtype.numpy(), "shape": a.shape, "axes": a.axes, "unit": a.unit})
        .to_string()
}

/// blake3 over the metadata map (sorted keys), stored as `meta_blake3` so that a changed byte in
/// the metadata is detected like one in the payload.
fn meta_hash(m: &BTreeMap<String, String>) -> String {
    let mut h = blake3::Hasher::new();
    for (k, v) in m {
        h.update(&(k.len() as u64).to_le_bytes());
        h.update(k.as_bytes());
        h.update(&(v.len() as u64).to_le_bytes());
        h.update(v.as_bytes());
    }
    h.finalize().to_hex().to_string()
}

/// Encode an artifact as MCAP bytes.
pub fn encode(meta: &Meta, payload: &Payload) -> Result<Vec<u8>, FormatError> {
    let mut buf = Cursor::new(Vec::new());
    {
        let opts = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .profile("rnpipe")
            .library(concat!("rnpipe ", env!("CARGO_PKG_VERSION")))
            .calculate_chunk_crcs(true);
        let mut w = opts.create(&mut buf)?;
        let mut m = BTreeMap::new();
        m.insert("stage".into(), meta.stage.clone());
        m.insert("node".into(), meta.node.clone());
        m.insert("key".into(), meta.key.clone());
        m.insert("params".into(), meta.params.to_string());
        m.insert(
            "inputs".into(),
            serde_json::to_string(&meta.inputs).expect("string map"),
        );
        m.insert("code_version".into(), meta.code_version.clone());
        m.insert("format_version".into(), meta.format_version.to_string());
        m.insert("rnpipe_version".into(), meta.rnpipe_version.clone());
        m.insert("created_unix".into(), meta.created_unix.to_string());
        m.insert("wall_seconds".into(), format!("{}", meta.wall_seconds));
        m.insert("payload_blake3".into(), meta.payload_blake3.clone());
        if !meta.warnings.is_empty() {
            m.insert(
                "warnings".into(),
                serde_json::to_string(&meta.warnings).expect("strings"),
            );
        }
        let mh = meta_hash(&m);
        m.insert("meta_blake3".into(), mh);
        w.write_metadata(&mcap::records::Metadata {
            name: META_NAME.into(),
            metadata: m,
        })?;
        for (i, a) in payload.arrays.iter().enumerate() {
            let sj = schema_json(a);
            let sid = w.add_schema(
                &format!("rnpipe.ndarray.{}", a.name),
                "jsonschema",
                sj.as_bytes(),
            )?;
            let mut cm = BTreeMap::new();
            cm.insert("dtype".into(), a.dtype.numpy().to_string());
            cm.insert(
                "shape".into(),
                serde_json::to_string(&a.shape).expect("shape"),
            );
            cm.insert("axes".into(), serde_json::to_string(&a.axes).expect("axes"));
            cm.insert("unit".into(), a.unit.clone());
            let cid = w.add_channel(sid, &a.name, "rnpipe.raw-le", &cm)?;
            let header = mcap::records::MessageHeader {
                channel_id: cid,
                sequence: i as u32,
                log_time: i as u64,
                publish_time: i as u64,
            };
            w.write_to_known_channel(&header, &a.data)?;
        }
        w.finish()?;
    }
    Ok(buf.into_inner())
}

/// What [`decode`] gathers from the records.
#[derive(Default)]
struct Gathered {
    meta: Option<BTreeMap<String, String>>,
    channels: BTreeMap<u16, mcap::records::Channel>,
    arrays: Vec<(u32, Array)>,
    saw_footer: bool,
}

impl Gathered {
    fn record(&mut self, rec: mcap::records::Record<'_>) -> Result<(), FormatError> {
        let bad = |s: &str| FormatError::Invalid(s.to_string());
        match rec {
            mcap::records::Record::Metadata(m) if m.name == META_NAME => {
                self.meta = Some(m.metadata)
            }
            mcap::records::Record::Channel(c) => {
                self.channels.insert(c.id, c);
            }
            mcap::records::Record::Message { header, data } => {
                let c = self
                    .channels
                    .get(&header.channel_id)
                    .ok_or_else(|| bad("message on an unknown channel"))?;
                let dtype =
                    DType::from_numpy(c.metadata.get("dtype").map(|s| s.as_str()).unwrap_or(""))
                        .ok_or_else(|| bad("unknown dtype"))?;
                let shape: Vec<usize> =
                    serde_json::from_str(c.metadata.get("shape").ok_or_else(|| bad("no shape"))?)
                        .map_err(|e| FormatError::Invalid(e.to_string()))?;
                let axes: Vec<String> =
                    serde_json::from_str(c.metadata.get("axes").ok_or_else(|| bad("no axes"))?)
                        .map_err(|e| FormatError::Invalid(e.to_string()))?;
                let n = shape
                    .iter()
                    .try_fold(dtype.size(), |acc, &d| acc.checked_mul(d));
                if n != Some(data.len()) {
                    return Err(bad("array size does not match its shape"));
                }
                let unit = c.metadata.get("unit").cloned().unwrap_or_default();
                self.arrays.push((
                    header.sequence,
                    Array {
                        name: c.topic.clone(),
                        dtype,
                        shape,
                        axes,
                        unit,
                        data: data.into_owned(),
                    },
                ));
            }
            mcap::records::Record::Chunk { header, data } => {
                let records = inflate(&header, &data)?;
                check_records(&records)?;
                for rec in mcap::read::LinearReader::sans_magic(&records) {
                    self.record(rec?)?;
                }
            }
            mcap::records::Record::Footer(_) => self.saw_footer = true,
            _ => {}
        }
        Ok(())
    }
}

/// The records of a chunk, decompressed by a stream whose output grows with the data actually
/// decoded (never reserved from the header's size), then checked against the header's size and
/// CRC.
fn inflate(header: &mcap::records::ChunkHeader, data: &[u8]) -> Result<Vec<u8>, FormatError> {
    use std::io::Read;
    let bad = |s: String| FormatError::Invalid(s);
    let want = header.uncompressed_size;
    let mut out = vec![];
    match header.compression.as_str() {
        "" => out.extend_from_slice(data),
        "zstd" => {
            let dec =
                zstd::stream::read::Decoder::new(data).map_err(|e| bad(format!("chunk: {e}")))?;
            // One byte past the declared size tells a longer stream from an exact one.
            dec.take(want.saturating_add(1))
                .read_to_end(&mut out)
                .map_err(|e| bad(format!("chunk: {e}")))?;
        }
        other => return Err(bad(format!("chunk compression `{other}` is not rnpipe's"))),
    }
    if out.len() as u64 != want {
        return Err(bad(format!(
            "chunk holds {} bytes, its header says {want}",
            out.len()
        )));
    }
    if header.uncompressed_crc != 0 && crc32fast::hash(&out) != header.uncompressed_crc {
        return Err(bad("chunk CRC mismatch".into()));
    }
    Ok(out)
}

/// Decode MCAP bytes into metadata and payload (structure only; the caller verifies the hash).
///
/// Every length is bounded by the bytes present: the top-level records by the file's size (the
/// reader's record length limit), a chunk's records by its decompressed bytes.
pub fn decode(bytes: &[u8]) -> Result<(Meta, Payload), FormatError> {
    let bad = |s: &str| FormatError::Invalid(s.to_string());
    check_records(records_of_file(bytes)?)?;
    let mut g = Gathered::default();
    for rec in mcap::read::LinearReader::new(bytes)? {
        g.record(rec?)?;
    }
    let Gathered {
        meta: meta_map,
        mut arrays,
        saw_footer,
        ..
    } = g;
    if !saw_footer {
        return Err(bad("truncated: no footer"));
    }
    let mut m = meta_map.ok_or_else(|| bad("no rnpipe.artifact metadata"))?;
    let recorded = m
        .remove("meta_blake3")
        .ok_or_else(|| bad("metadata lacks its hash"))?;
    if recorded != meta_hash(&m) {
        return Err(bad("metadata hash mismatch"));
    }
    let get = |k: &str| {
        m.get(k)
            .cloned()
            .ok_or_else(|| FormatError::Invalid(format!("metadata lacks `{k}`")))
    };
    let num = |k: &str| -> Result<f64, FormatError> {
        get(k)?
            .parse::<f64>()
            .map_err(|_| FormatError::Invalid(format!("metadata `{k}` is not a number")))
    };
    let meta = Meta {
        stage: get("stage")?,
        node: get("node")?,
        key: get("key")?,
        params: serde_json::from_str(&get("params")?)
            .map_err(|e| FormatError::Invalid(e.to_string()))?,
        inputs: serde_json::from_str(&get("inputs")?)
            .map_err(|e| FormatError::Invalid(e.to_string()))?,
        code_version: get("code_version")?,
        format_version: num("format_version")? as u32,
        rnpipe_version: get("rnpipe_version")?,
        created_unix: num("created_unix")? as u64,
        wall_seconds: num("wall_seconds")?,
        payload_blake3: get("payload_blake3")?,
        warnings: match m.get("warnings") {
            Some(w) => serde_json::from_str(w).map_err(|e| FormatError::Invalid(e.to_string()))?,
            None => vec![],
        },
    };
    arrays.sort_by_key(|(s, _)| *s);
    Ok((
        meta,
        Payload {
            arrays: arrays.into_iter().map(|(_, a)| a).collect(),
        },
    ))
}
