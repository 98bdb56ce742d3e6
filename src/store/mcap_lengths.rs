//! A walk over an MCAP byte stream that checks every length field against the bytes that hold
//! it, before the `mcap` crate parses anything: a string, byte array or map may not claim more
//! bytes than its record has left, and a record no more than the stream has left. The parser
//! reserves memory from these fields, so this is what keeps a damaged or hostile artifact from
//! driving an allocation beyond its own size. Record layouts follow the MCAP specification
//! (mcap.dev/spec); record kinds an artifact never holds (attachments) are refused.

/// One field of a record.
#[derive(Clone, Copy)]
enum Field {
    /// A fixed number of bytes (integers).
    Fixed(usize),
    /// `u32` length, then that many bytes (a string or a short byte array).
    Str,
    /// `u32` byte length, then `string → string` entries.
    StrMap,
    /// `u32` byte length, then entries of this fixed size.
    FixedMap(usize),
    /// `u64` length, then that many bytes.
    Bytes64,
    /// The rest of the record.
    Rest,
}

use Field::*;

/// A record whose length fields do not fit the bytes present.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct LengthError(pub String);

/// The fields of a record, by opcode; `None` for a kind an artifact never holds.
fn layout(opcode: u8) -> Option<&'static [Field]> {
    Some(match opcode {
        0x01 => &[Str, Str],                                             // Header
        0x02 => &[Fixed(8), Fixed(8), Fixed(4)],                         // Footer
        0x03 => &[Fixed(2), Str, Str, Str], // Schema (data: u32 length)
        0x04 => &[Fixed(2), Fixed(2), Str, Str, StrMap], // Channel
        0x05 => &[Fixed(2), Fixed(4), Fixed(8), Fixed(8), Rest], // Message
        0x06 => &[Fixed(8), Fixed(8), Fixed(8), Fixed(4), Str, Bytes64], // Chunk
        0x07 => &[Fixed(2), FixedMap(16)],  // MessageIndex
        0x08 => &[
            Fixed(8),
            Fixed(8),
            Fixed(8),
            Fixed(8),
            FixedMap(10),
            Fixed(8),
            Str,
            Fixed(8),
            Fixed(8),
        ], // ChunkIndex
        0x0B => &[
            Fixed(8),
            Fixed(2),
            Fixed(4),
            Fixed(4),
            Fixed(4),
            Fixed(4),
            Fixed(8),
            Fixed(8),
            FixedMap(10),
        ], // Statistics
        0x0C => &[Str, StrMap],             // Metadata
        0x0D => &[Fixed(8), Fixed(8), Str], // MetadataIndex
        0x0E => &[Fixed(1), Fixed(8), Fixed(8)], // SummaryOffset
        0x0F => &[Fixed(4)],                // DataEnd
        _ => return None,
    })
}

fn bad(msg: String) -> LengthError {
    LengthError(msg)
}

/// Take `n` bytes from the front of `b`.
fn take<'a>(b: &mut &'a [u8], n: u64, what: &str) -> Result<&'a [u8], LengthError> {
    match usize::try_from(n) {
        Ok(n) if n <= b.len() => {
            let (head, tail) = b.split_at(n);
            *b = tail;
            Ok(head)
        }
        _ => Err(bad(format!(
            "{what} claims {n} bytes where {} are left",
            b.len()
        ))),
    }
}

fn u32_len(b: &mut &[u8], what: &str) -> Result<u64, LengthError> {
    let h = take(b, 4, what)?;
    Ok(u32::from_le_bytes(h.try_into().expect("4 bytes")) as u64)
}

fn u64_len(b: &mut &[u8], what: &str) -> Result<u64, LengthError> {
    let h = take(b, 8, what)?;
    Ok(u64::from_le_bytes(h.try_into().expect("8 bytes")))
}

/// Check one record's body against its layout.
fn check_record(opcode: u8, mut body: &[u8]) -> Result<(), LengthError> {
    let fields = layout(opcode).ok_or_else(|| {
        bad(format!(
            "record kind 0x{opcode:02x} is not in an rnpipe artifact"
        ))
    })?;
    let what = format!("a field of record 0x{opcode:02x}");
    for f in fields {
        match *f {
            Fixed(n) => {
                take(&mut body, n as u64, &what)?;
            }
            Str => {
                let n = u32_len(&mut body, &what)?;
                take(&mut body, n, &what)?;
            }
            Bytes64 => {
                let n = u64_len(&mut body, &what)?;
                take(&mut body, n, &what)?;
            }
            FixedMap(size) => {
                let n = u32_len(&mut body, &what)?;
                if n % size as u64 != 0 {
                    return Err(bad(format!(
                        "{what}: a map of {n} bytes, not whole entries"
                    )));
                }
                take(&mut body, n, &what)?;
            }
            StrMap => {
                let n = u32_len(&mut body, &what)?;
                let mut map = take(&mut body, n, &what)?;
                while !map.is_empty() {
                    for _ in 0..2 {
                        let k = u32_len(&mut map, &what)?;
                        take(&mut map, k, &what)?;
                    }
                }
            }
            Rest => body = &[],
        }
    }
    Ok(())
}

/// Check every record of `stream` (records only: no magic), recursing into chunks after
/// `inflate` has decompressed them.
pub fn check_records(mut stream: &[u8]) -> Result<(), LengthError> {
    while !stream.is_empty() {
        let op = take(&mut stream, 1, "a record")?[0];
        let len = u64_len(&mut stream, "a record")?;
        let body = take(&mut stream, len, &format!("record 0x{op:02x}"))?;
        check_record(op, body)?;
    }
    Ok(())
}

/// The records of a whole file, between its leading and trailing magic, after checking both.
pub fn records_of_file(bytes: &[u8]) -> Result<&[u8], LengthError> {
    const MAGIC: &[u8] = b"\x89MCAP0\r\n";
    if bytes.len() < 2 * MAGIC.len() || !bytes.starts_with(MAGIC) || !bytes.ends_with(MAGIC) {
        return Err(bad("not an MCAP file (magic missing at either end)".into()));
    }
    Ok(&bytes[MAGIC.len()..bytes.len() - MAGIC.len()])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(op: u8, body: &[u8]) -> Vec<u8> {
        let mut r = vec![op];
        r.extend_from_slice(&(body.len() as u64).to_le_bytes());
        r.extend_from_slice(body);
        r
    }

    fn string(s: &str) -> Vec<u8> {
        let mut v = (s.len() as u32).to_le_bytes().to_vec();
        v.extend_from_slice(s.as_bytes());
        v
    }

    #[test]
    fn lengths_beyond_their_record_are_refused() {
        let header = [string("rnpipe"), string("lib")].concat();
        assert!(check_records(&record(0x01, &header)).is_ok());
        // A string claiming 4 GiB in a record of 17 bytes.
        let mut huge = header.clone();
        huge[..4].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(check_records(&record(0x01, &huge)).is_err());
        // A record longer than the stream.
        let mut r = record(0x01, &header);
        r[1..9].copy_from_slice(&(1u64 << 40).to_le_bytes());
        assert!(check_records(&r).is_err());
        // A metadata map whose value overruns the map.
        let entries = [string("key"), string("value")].concat();
        let mut map = (entries.len() as u32).to_le_bytes().to_vec();
        map.extend_from_slice(&entries);
        let meta = [string("rnpipe.artifact"), map.clone()].concat();
        assert!(check_records(&record(0x0C, &meta)).is_ok());
        let mut bad_map = map;
        let at = 4 + 7; // the value's length
        bad_map[at..at + 4].copy_from_slice(&1000u32.to_le_bytes());
        let meta = [string("rnpipe.artifact"), bad_map].concat();
        assert!(check_records(&record(0x0C, &meta)).is_err());
        // Attachments are not artifacts' records.
        assert!(check_records(&record(0x09, &[])).is_err());
    }
}
