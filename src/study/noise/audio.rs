//! `rnpipe export noise.audio`: the pass-by at one receiver and speed as a pressure signal
//! (Pa) for listening, from the artifacts the history was built from ([`rnpipe_noise::audio`]).
//!
//! An export rather than a node: a second of sound is 48 000 samples (a pass-by's file is
//! megabytes), the signal is a few seconds' work from `noise.history@v/<receiver>`,
//! `forces@v` and `wheel.power@v`, and what is listened to (source, rate, seed) varies by
//! listener, not by study.

use crate::runner::Graph;
use crate::store::Store;
use crate::study::ids::PerSpeed;
use crate::study::loaded::LoadedStudy;
use crate::study::noise::export::study_receiver;
use crate::study::noise::history::{
    front, motion, wheel_geometry, wheel_sides, wheel_sources, HistoryParams, SetForces,
};
use crate::study::noise::nodes::WheelPower;
use crate::study::noise::wav::{write_wav, WavError, WavOptions};
use crate::study::receivers::{part_id, ReceiverPoint};
use crate::study::table::{artifact, st, usage_error, ExportError};
use rayon::prelude::*;
use rnpipe_noise::audio::{
    at_samples, band_limited, band_noise, calibrate, wheel_pressure, Calibration, Comb, Phases,
    Samples,
};
use rnpipe_noise::history::TimeAxis;
use rnpipe_noise::tables::{BandHistories, Source};
use rnpipe_numerics::bands::Band;
use std::path::Path;

/// Which sources are heard.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum AudioSource {
    /// Wheels and track.
    Total,
    /// The wheels alone.
    Wheel,
    /// The rails and the slab (coherently, as the history's track).
    Track,
    /// The rails alone.
    Rail,
    /// The slab alone.
    Slab,
}

impl AudioSource {
    /// The history's sources it is made of.
    fn parts(self) -> &'static [Source] {
        match self {
            AudioSource::Total => &[Source::Wheel, Source::Track],
            AudioSource::Wheel => &[Source::Wheel],
            AudioSource::Track => &[Source::Track],
            AudioSource::Rail => &[Source::Rail],
            AudioSource::Slab => &[Source::Slab],
        }
    }

    /// Its name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            AudioSource::Total => "total",
            AudioSource::Wheel => "wheel",
            AudioSource::Track => "track",
            AudioSource::Rail => "rail",
            AudioSource::Slab => "slab",
        }
    }
}

/// What to synthesise.
#[derive(Clone, Debug)]
pub struct AudioRequest {
    /// A study speed (km/h).
    pub speed_kmh: f64,
    /// A receiver's name.
    pub receiver: String,
    /// The sources heard.
    pub source: AudioSource,
    /// Sample rate f_s (Hz).
    pub rate: f64,
    /// Seed of the random phases (wheel harmonics, track noise).
    pub seed: u64,
    /// Hold the bands to the history's levels ([`calibrate`]); else the raw realisation (its
    /// content outside the study's bands removed all the same).
    pub calibrate: bool,
}

/// A synthesised pass-by.
#[derive(Clone, Debug)]
pub struct PassbyAudio {
    /// p(t) (Pa) at `samples`.
    pub pressure: Vec<f64>,
    /// Sample times.
    pub samples: Samples,
    /// The band gains that held it to the history's levels.
    pub calibration: Calibration,
    /// The receiver.
    pub receiver: ReceiverPoint,
    /// Pass-by time Tp (s); the front passes at t = 0.
    pub passing_time_s: f64,
}

/// The history artifact's bands, axis and `⟨p_b²⟩` of the whole train (set 0).
struct History {
    bands: Vec<Band>,
    axis: TimeAxis,
    passing_time_s: f64,
    receiver: ReceiverPoint,
    values: BandHistories,
}

impl History {
    fn read(a: &crate::store::Artifact, p: &HistoryParams) -> Result<Self, ExportError> {
        let pl = &a.payload;
        let receivers: Vec<ReceiverPoint> = pl.bincode("receivers").map_err(st)?;
        let (shape, ms) = pl.f64s("mean_square_pa2").map_err(st)?;
        let (_, tp) = pl.f64s("passing_time_s").map_err(st)?;
        let bands = p.bands();
        let axis = p.axis();
        let (nb, nt) = (bands.len(), axis.len);
        if receivers.len() != 1 || shape != [2, 1, 4, nb, nt] || tp.is_empty() {
            return Err(st(format!("noise.history: shape {shape:?}")));
        }
        Ok(History {
            bands,
            axis,
            passing_time_s: tp[0],
            receiver: receivers[0].clone(),
            values: BandHistories::from_values(nb, nt, ms).map_err(st)?,
        })
    }

    /// `⟨p_b²⟩(t)` of `parts` added, at the samples, per band.
    fn targets(&self, parts: &[Source], samples: Samples) -> Vec<Vec<f64>> {
        (0..self.bands.len())
            .into_par_iter()
            .map(|b| {
                let mut sum = vec![0.0; self.axis.len];
                for q in parts {
                    for (s, v) in sum.iter_mut().zip(self.values.band(0, *q, b)) {
                        *s += v;
                    }
                }
                at_samples(&sum, self.axis, samples)
            })
            .collect()
    }
}

/// The pass-by of `req` (see the module docs of [`rnpipe_noise::audio`]).
pub fn passby_audio(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    req: &AudioRequest,
) -> Result<PassbyAudio, ExportError> {
    let speeds = &study.config.study.speeds_kmh;
    if !speeds.iter().any(|v| (v - req.speed_kmh).abs() < 1e-9) {
        return Err(ExportError::Usage(usage_error(
            "--speed-kmh",
            &req.speed_kmh.to_string(),
            &format!("the pass-by is heard at the study speeds: {speeds:?}"),
        )));
    }
    study_receiver(study, Some(&req.receiver))?;
    let id = part_id(&PerSpeed::History.at(req.speed_kmh), &req.receiver);
    let node = graph
        .node(&id)
        .map_err(|e| ExportError::Usage(usage_error("NODE", &id, &e.to_string())))?;
    let p: HistoryParams = serde_json::from_value(node.params.clone()).map_err(st)?;
    let history = History::read(&artifact(graph, store, &id)?, &p)?;
    let samples = Samples::covering(history.axis, req.rate);
    let parts = req.source.parts();
    let mut raw = vec![0.0; samples.len];
    if parts.contains(&Source::Wheel) {
        raw = wheels(graph, store, &p, &history.receiver, req, samples)?;
    }
    let track: Vec<Source> = parts
        .iter()
        .copied()
        .filter(|q| *q != Source::Wheel)
        .collect();
    if !track.is_empty() {
        let envelopes = history.targets(&track, samples);
        let noise = band_noise(&history.bands, &envelopes, req.rate, req.seed)
            .map_err(|e| rate_or_compute(e, req.rate))?;
        for (r, v) in raw.iter_mut().zip(noise) {
            *r += v;
        }
    }
    let targets = history.targets(parts, samples);
    let (pressure, calibration) = if req.calibrate {
        calibrate(&raw, req.rate, &history.bands, &targets)
    } else {
        band_limited(&raw, req.rate, &history.bands)
    }
    .map_err(|e| rate_or_compute(e, req.rate))?;
    if let Some(v) = pressure.iter().find(|v| !v.is_finite()) {
        return Err(ExportError::Compute(format!(
            "the synthesised pressure is not finite ({v})"
        )));
    }
    Ok(PassbyAudio {
        pressure,
        samples,
        calibration,
        receiver: history.receiver,
        passing_time_s: history.passing_time_s,
    })
}

/// A rate the bands need is a usage error; anything else a failed computation.
fn rate_or_compute(e: rnpipe_noise::audio::AudioError, rate: f64) -> ExportError {
    match e {
        rnpipe_noise::audio::AudioError::Rate { .. } => {
            ExportError::Usage(usage_error("--rate", &rate.to_string(), &e.to_string()))
        }
        other => ExportError::Compute(other.to_string()),
    }
}

/// The wheels of the whole train: every wheelset's comb (strengths of the history, phases of
/// `req.seed`) on each heard side, as moving sources.
fn wheels(
    graph: &Graph,
    store: &Store,
    p: &HistoryParams,
    receiver: &ReceiverPoint,
    req: &AudioRequest,
    samples: Samples,
) -> Result<Vec<f64>, ExportError> {
    let read = |kind: PerSpeed| artifact(graph, store, &kind.at(req.speed_kmh));
    let forces = SetForces::read(&read(PerSpeed::Forces)?).map_err(st)?;
    let power = WheelPower::read(&read(PerSpeed::WheelPower)?).map_err(st)?;
    let train = &forces.sets[0];
    let x_front = front(&train.positions, p.lengths_m[0]);
    let sources = wheel_sources(p, train, &power, forces.f0, x_front, 1).map_err(st)?;
    let mut out = vec![0.0; samples.len];
    // Stream 0.. of the seed: the track's bands; the wheels' from 1 << 32.
    let mut stream = 1u64 << 32;
    for side in wheel_sides(p) {
        for pole in [
            rnpipe_noise::passby::WheelPole::Monopole,
            rnpipe_noise::passby::WheelPole::DipoleY,
        ] {
            let combs: Vec<Comb> = sources
                .iter()
                .filter(|(q, _)| *q == pole)
                .map(|(_, ws)| {
                    let mut phases = Phases::new(req.seed, stream);
                    stream += 1;
                    Comb {
                        x0: ws.x0,
                        harmonics: ws
                            .q2
                            .iter()
                            .map(|q2| q2.sqrt() * phases.next_phase())
                            .collect(),
                    }
                })
                .collect();
            if combs.is_empty() {
                continue;
            }
            let geometry = wheel_geometry(p, receiver, pole, *side);
            let part = wheel_pressure(&combs, forces.f0, &geometry, motion(p), samples)
                .map_err(|e| ExportError::Compute(e.to_string()))?;
            for (o, v) in out.iter_mut().zip(part) {
                *o += v;
            }
        }
    }
    Ok(out)
}

/// How a pass-by file is written.
#[derive(Clone, Copy, Debug)]
pub struct WavFormat {
    /// 32 (float) or 24 (PCM).
    pub bits: u16,
    /// The pressure of a sample of 1.0 (Pa): "0 dBFS = X Pa".
    pub full_scale_pa: f64,
}

/// Why a pass-by file was not written.
#[derive(Debug, thiserror::Error)]
pub enum PassbyFileError {
    /// The synthesis' inputs or request.
    #[error("{0}")]
    Export(#[from] ExportError),
    /// The file.
    #[error("{0}")]
    Wav(#[from] WavError),
}

/// What a file of `req` is made from: the artifacts (with their keys) and the request, written
/// in the file (INFO/ISBJ) so that a report can tell its own file from a stale one.
pub fn identity(graph: &Graph, req: &AudioRequest, format: WavFormat) -> String {
    let history = part_id(&PerSpeed::History.at(req.speed_kmh), &req.receiver);
    let mut nodes = vec![history];
    if req.source.parts().contains(&Source::Wheel) {
        nodes.push(PerSpeed::Forces.at(req.speed_kmh));
        nodes.push(PerSpeed::WheelPower.at(req.speed_kmh));
    }
    let keys: Vec<String> = nodes
        .iter()
        .map(|n| format!("{n} {}", graph.key(n).unwrap_or("-")))
        .collect();
    format!(
        "rnpipe noise.audio from {}; source {}, seed {}, {} Hz, {} bits, 0 dBFS = {} Pa{}",
        keys.join(", "),
        req.source.name(),
        req.seed,
        req.rate,
        format.bits,
        format.full_scale_pa,
        if req.calibrate { "" } else { ", raw" }
    )
}

/// The file's comment: what it holds, its time origin and its calibration.
fn comment(req: &AudioRequest, audio: &PassbyAudio, full_scale_pa: f64) -> String {
    let peak = audio.pressure.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    format!(
        "{:.3} s of noise.history@{}kmh/{} ({}), seed {}; the first sample at t = {:.3} s, the \
         train's front passes at t = 0 and its end at Tp = {:.3} s; 0 dBFS = {} Pa (a sample of \
         1.0 is {} Pa), peak {:.1} dBFS; gains to the history's levels {:.2} dB rms by band \
         (slow), {:.2} dB rms broadband (F)",
        audio.samples.len as f64 / audio.samples.rate,
        req.speed_kmh,
        req.receiver,
        req.source.name(),
        req.seed,
        audio.samples.start,
        audio.passing_time_s,
        full_scale_pa,
        full_scale_pa,
        20.0 * (peak / full_scale_pa).max(1e-12).log10(),
        audio.calibration.band_gain_db,
        audio.calibration.level_gain_db,
    )
}

/// Synthesise `req` and write it to `path` as a WAV file (atomically): the pass-by and the
/// file's comment.
pub fn write_passby(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    req: &AudioRequest,
    format: WavFormat,
    path: &Path,
) -> Result<(PassbyAudio, String), PassbyFileError> {
    let audio = passby_audio(study, graph, store, req)?;
    let comment = comment(req, &audio, format.full_scale_pa);
    let title = format!(
        "rnpipe pass-by, {} km/h, receiver {}, {}",
        req.speed_kmh,
        req.receiver,
        req.source.name()
    );
    let subject = identity(graph, req, format);
    let options = WavOptions {
        rate: req.rate.round() as u32,
        bits: format.bits,
        full_scale_pa: format.full_scale_pa,
        title: &title,
        subject: &subject,
        comment: &comment,
    };
    write_wav(path, &audio.pressure, &options)?;
    Ok((audio, comment))
}
