//! The pass-by's WAV file: mono, 32-bit IEEE float or 24-bit PCM, written by `hound`, with a
//! `LIST`/`INFO` chunk after the samples (title, software, what it was made from as the
//! subject, and the calibration "0 dBFS = X Pa" as the comment) that players and
//! `soundfile`/`audioread` show or skip.

use std::io::Cursor;
use std::path::Path;

/// What the samples are and how they were made.
pub struct WavOptions<'a> {
    /// f_s (Hz).
    pub rate: u32,
    /// 32 (float) or 24 (PCM).
    pub bits: u16,
    /// The pressure of a sample of 1.0 (Pa).
    pub full_scale_pa: f64,
    /// INFO/INAM.
    pub title: &'a str,
    /// INFO/ISBJ: what the samples were made from (artifact keys, seed, rate).
    pub subject: &'a str,
    /// INFO/ICMT.
    pub comment: &'a str,
}

/// Why a file was not written.
#[derive(Debug, thiserror::Error)]
pub enum WavError {
    /// A sample of PCM would clip.
    #[error("the peak pressure {peak_pa:.4} Pa exceeds --full-scale-pa {full_scale_pa} Pa: 24-bit PCM would clip (raise --full-scale-pa, or use --bits 32)")]
    Clips {
        /// max |p| (Pa).
        peak_pa: f64,
        /// The full scale (Pa).
        full_scale_pa: f64,
    },
    /// The encoder failed.
    #[error("WAV encoder: {0}")]
    Encode(#[from] hound::Error),
    /// The file could not be written.
    #[error("{0}")]
    Write(String),
}

/// The WAV bytes of `pressure` (Pa) scaled by the full scale.
pub fn wav_bytes(pressure: &[f64], o: &WavOptions<'_>) -> Result<Vec<u8>, WavError> {
    let peak_pa = pressure.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let float = o.bits == 32;
    if !float && peak_pa > o.full_scale_pa {
        return Err(WavError::Clips {
            peak_pa,
            full_scale_pa: o.full_scale_pa,
        });
    }
    let spec = hound::WavSpec {
        channels: 1,
        sample_rate: o.rate,
        bits_per_sample: o.bits,
        sample_format: if float {
            hound::SampleFormat::Float
        } else {
            hound::SampleFormat::Int
        },
    };
    let mut cursor = Cursor::new(Vec::new());
    {
        let mut w = hound::WavWriter::new(&mut cursor, spec)?;
        let full = f64::from((1u32 << 23) - 1);
        for p in pressure {
            let x = p / o.full_scale_pa;
            if float {
                w.write_sample(x as f32)?;
            } else {
                w.write_sample((x * full).round() as i32)?;
            }
        }
        w.finalize()?;
    }
    let mut bytes = cursor.into_inner();
    bytes.extend(info_chunk(&[
        (*b"INAM", o.title),
        (*b"ISFT", concat!("rnpipe ", env!("CARGO_PKG_VERSION"))),
        (*b"ISBJ", o.subject),
        (*b"ICMT", o.comment),
    ]));
    let riff = (bytes.len() - 8) as u32;
    bytes[4..8].copy_from_slice(&riff.to_le_bytes());
    Ok(bytes)
}

/// A `LIST` chunk of type `INFO` with NUL-terminated, word-aligned text subchunks.
fn info_chunk(fields: &[([u8; 4], &str)]) -> Vec<u8> {
    let mut body = b"INFO".to_vec();
    for (id, text) in fields {
        let mut data = text.as_bytes().to_vec();
        data.push(0);
        body.extend(id);
        body.extend((data.len() as u32).to_le_bytes());
        body.extend(&data);
        if data.len() % 2 == 1 {
            body.push(0);
        }
    }
    let mut chunk = b"LIST".to_vec();
    chunk.extend((body.len() as u32).to_le_bytes());
    chunk.extend(body);
    chunk
}

/// Whether the file at `path` is a WAV made from `subject` (its INFO/ISBJ text).
pub fn made_from(path: &Path, subject: &str) -> bool {
    let Ok(bytes) = std::fs::read(path) else {
        return false;
    };
    let mut text = subject.as_bytes().to_vec();
    text.push(0);
    bytes.starts_with(b"RIFF") && bytes.windows(text.len()).any(|w| w == text.as_slice())
}

/// Write the file atomically.
pub fn write_wav(path: &Path, pressure: &[f64], o: &WavOptions<'_>) -> Result<(), WavError> {
    let bytes = wav_bytes(pressure, o)?;
    crate::store::write_atomic(path, &bytes).map_err(|e| WavError::Write(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn options(bits: u16) -> WavOptions<'static> {
        WavOptions {
            rate: 8000,
            bits,
            full_scale_pa: 2.0,
            title: "t",
            subject: "made from nothing",
            comment: "0 dBFS = 2 Pa",
        }
    }

    #[test]
    fn samples_read_back_scaled_by_the_full_scale_with_the_comment_after_them() {
        let p: Vec<f64> = (0..101).map(|i| (i as f64 * 0.3).sin() * 1.5).collect();
        for bits in [32, 24] {
            let bytes = wav_bytes(&p, &options(bits)).unwrap();
            let riff = u32::from_le_bytes(bytes[4..8].try_into().unwrap()) as usize;
            assert_eq!(riff + 8, bytes.len());
            let text = String::from_utf8_lossy(&bytes);
            assert!(text.contains("0 dBFS = 2 Pa"));
            let dir = tempfile::tempdir().unwrap();
            let path = dir.path().join("p.wav");
            std::fs::write(&path, &bytes).unwrap();
            assert!(made_from(&path, "made from nothing"));
            assert!(!made_from(&path, "made from"));
            let mut r = hound::WavReader::new(Cursor::new(bytes)).unwrap();
            let spec = r.spec();
            assert_eq!(
                (spec.channels, spec.sample_rate, spec.bits_per_sample),
                (1, 8000, bits)
            );
            let back: Vec<f64> = if bits == 32 {
                r.samples::<f32>()
                    .map(|s| f64::from(s.unwrap()) * 2.0)
                    .collect()
            } else {
                r.samples::<i32>()
                    .map(|s| f64::from(s.unwrap()) / 8_388_607.0 * 2.0)
                    .collect()
            };
            assert_eq!(back.len(), p.len());
            let err = p
                .iter()
                .zip(&back)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            assert!(
                err < if bits == 32 { 2e-7 } else { 3e-7 },
                "{bits} bits: {err}"
            );
        }
    }

    #[test]
    fn pcm_that_would_clip_is_refused() {
        let e = wav_bytes(&[0.0, 2.5], &options(24)).unwrap_err();
        assert!(e.to_string().contains("--full-scale-pa"), "{e}");
        assert!(wav_bytes(&[0.0, 2.5], &options(32)).is_ok());
    }
}
