//! The report's pass-by files: every receiver at every plot speed (`noise.plot_speeds_kmh`)
//! whose history is built, as `passby_<v>kmh_<receiver>.wav` beside the L_pAF(t) figure.
//!
//! The files hold the study's bands only, so they are written at the lowest common rate that
//! resolves the top band (16 kHz for bands to 5 kHz) in 24-bit PCM, 0 dBFS = 20 Pa (32-bit float
//! when a peak would clip); one already in the folder that was made from the same artifacts and
//! request (its INFO/ISBJ) is kept.

use super::audio::{identity, write_passby, AudioRequest, AudioSource, PassbyFileError, WavFormat};
use super::export::receiver_history;
use super::wav::{made_from, WavError};
use crate::runner::Graph;
use crate::store::Store;
use crate::study::ids::PerSpeed;
use crate::study::loaded::LoadedStudy;
use crate::study::receivers::part_id;
use crate::study::table::ExportError;
use rnpipe_numerics::bands::bands_between;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The rates a report's file may have (Hz), the lowest that resolves the bands chosen.
const RATES: [u32; 6] = [8_000, 16_000, 24_000, 32_000, 44_100, 48_000];

/// The full scale of the report's files (Pa).
const FULL_SCALE_PA: f64 = 20.0;

/// The report's listening section as Markdown and HTML, and the files it refers to.
#[derive(Default)]
pub struct Listening {
    /// The Markdown section.
    pub markdown: String,
    /// The HTML section (figures and `<audio>` elements).
    pub html: String,
    /// The WAV files.
    pub files: Vec<PathBuf>,
}

/// The lowest of [`RATES`] at least 2.2 times the top band's upper edge.
fn rate(study: &LoadedStudy) -> u32 {
    let s = &study.config.study;
    let upper = bands_between(s.frequency_min_hz, s.frequency_max_hz)
        .last()
        .map_or(0.0, |b| b.upper_hz);
    RATES
        .into_iter()
        .find(|r| f64::from(*r) >= 2.2 * upper)
        .unwrap_or(48_000)
}

/// Write (or keep) the pass-by files into `dir`.
pub fn listening(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    dir: &Path,
) -> Result<Listening, PassbyFileError> {
    let c = &study.config;
    let speeds: Vec<f64> = c
        .noise
        .plot_speeds_kmh
        .iter()
        .copied()
        .filter(|v| c.study.speeds_kmh.contains(v))
        .collect();
    let rate = rate(study);
    let mut out = Listening::default();
    let mut rows = String::new();
    for r in &c.receivers {
        let mut players = String::new();
        for v in &speeds {
            let history = part_id(&PerSpeed::History.at(*v), &r.name);
            if !graph.key(&history).is_ok_and(|k| store.exists(k)) {
                continue;
            }
            let name = format!("passby_{}kmh_{}.wav", v, r.name);
            let path = dir.join(&name);
            let req = AudioRequest {
                speed_kmh: *v,
                receiver: r.name.clone(),
                source: AudioSource::Total,
                rate: f64::from(rate),
                seed: c.roughness.seed,
                calibrate: true,
            };
            write_or_keep(study, graph, store, &req, &path)?;
            let start = receiver_history(graph, store, *v, &r.name, 0)?.axis.start;
            let _ = writeln!(rows, "| {} | {v} | `{name}` | {start:.2} |", r.name);
            let _ = write!(
                players,
                "<p>{v} km/h: <audio controls preload=\"none\" src=\"{name}\"></audio> \
                 (its start is t = {start:.2} s)</p>"
            );
            out.files.push(path);
        }
        if !players.is_empty() {
            let _ = write!(
                out.html,
                "<figure><img src=\"noise_history_{0}.svg\" alt=\"noise_history_{0}\">\
                 <figcaption><b>{0}</b>: L_pAF(t) of the whole train and its pass-by</figcaption>\
                 {players}</figure>",
                r.name
            );
        }
    }
    if !rows.is_empty() {
        let _ = writeln!(
            out.markdown,
            "\n## Listening: the pass-by of the whole train\n\n\
             Each file is `rnpipe export noise.audio` at {rate} Hz (the study's bands only), \
             24-bit PCM with 0 dBFS = {FULL_SCALE_PA} Pa (a sample of 1.0 is {FULL_SCALE_PA} \
             Pa; played back at a gain that makes 1.0 {FULL_SCALE_PA} Pa it gives the \
             predicted levels): the wheels as moving sources with their Doppler shift and \
             ground image, the track as band noise, held to the history's band energies and \
             L_pAF(t). Each file starts where the history's window does (t = 0: the front \
             passes the receiver).\n\n\
             | receiver | speed (km/h) | file | starts at t (s) |\n|---|---|---|---|\n{rows}"
        );
    }
    Ok(out)
}

/// Write the file unless the one at `path` is made from the same artifacts and request.
fn write_or_keep(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    req: &AudioRequest,
    path: &Path,
) -> Result<(), PassbyFileError> {
    for bits in [24, 32] {
        let format = WavFormat {
            bits,
            full_scale_pa: FULL_SCALE_PA,
        };
        if made_from(path, &identity(graph, req, format)) {
            return Ok(());
        }
        match write_passby(study, graph, store, req, format, path) {
            Err(PassbyFileError::Wav(WavError::Clips { .. })) if bits == 24 => continue,
            Err(e) => return Err(e),
            Ok(_) => return Ok(()),
        }
    }
    Err(PassbyFileError::Export(ExportError::Compute(
        "no format holds the pass-by".into(),
    )))
}
