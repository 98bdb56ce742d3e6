//! `noise.history@<v>kmh/<receiver>`: the pass-by time history of one speed at one receiver,
//! by band and source, for the whole train and the four-wheelset group
//! ([`rnpipe_noise::history`]), and the ISO 3095 quantities read from it ([`histories`]).
//!
//! The wheels come from the same force harmonics and wheel power as `noise@v` (each harmonic a
//! moving monopole in the time domain); the track's band energies are `noise@v`'s, spread in
//! time by the moving vibration pattern (the rail's decay rates of `track.decay`, each
//! wheelset's share of the force power heard in the band) on stationary radiators.

use crate::runner::{Ctx, StageError, TypedStage};
use crate::store::{Artifact, Payload};
use crate::study::ids::PerSpeed;
use crate::study::noise::config::WheelSource;
use crate::study::noise::nodes::WheelPower;
use crate::study::receivers::ReceiverPoint;
use crate::study::track::nodes::DECAY;
use num_complex::Complex64 as C64;
use rayon::prelude::*;
use rnpipe_noise::history::{
    passby_quantities, track_history, wheel_history, LineGeometry, Motion, PassbyQuantities,
    TimeAxis, WheelGeometry, WheelsetSource,
};
use rnpipe_noise::history_sources::{
    band_pattern, binned_strengths, coherent_track, harmonics_heard_in,
};
use rnpipe_noise::levels::P_REF;
use rnpipe_noise::passby::{dipole_strength, monopole_strength, WheelPole};
use rnpipe_noise::tables::{BandEnergies, BandHistories, ShapeError, Source, StaticShares};
use rnpipe_noise::track_field::Air;
use rnpipe_noise::weighting::a_weighting_db;
use rnpipe_numerics::bands::{bands_between, Band};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The finest harmonic spacing the wheels' histories resolve (Hz): a finer comb is heard in
/// bins of this width at most (a time history cannot tell harmonics this close apart).
const HISTORY_BIN_HZ: f64 = 1.5;

/// How far beyond the end wheelsets the track's vibration pattern is followed (m): where the
/// rail decays by less than 40 dB over it (below 0.04 dB/m), the pattern is cut here.
const MAX_REACH_M: f64 = 1000.0;

/// Parameters of `noise.history@v/<receiver>`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct HistoryParams {
    /// Band range (Hz): the bands with nominal frequencies in it (as `noise@v`).
    pub f_min_hz: f64,
    /// Upper nominal band frequency (Hz).
    pub f_max_hz: f64,
    /// Train speed c (m/s).
    pub speed_m_per_s: f64,
    /// The sets' lengths (m): the train's length and the group's extent. Tp = length / c.
    pub lengths_m: [f64; 2],
    /// The window: from the train's front this many train lengths before the receiver to its
    /// end as many lengths past.
    pub window_train_lengths: f64,
    /// Largest time step (s).
    pub max_step_s: f64,
    /// The right wheel's monopole (y, z) (m).
    pub wheel_source_m: [f64; 2],
    /// The left wheels' monopoles too (in energy).
    pub left_wheels: bool,
    /// Rigid ground under the wheels (an image) or free field.
    pub ground: bool,
    /// The right rail's head (y, z) (m): the rail's line source.
    pub rail_m: [f64; 2],
    /// Air.
    pub air: Air,
    /// The point source each wheel is heard as.
    #[serde(default, skip_serializing_if = "WheelSource::is_monopole")]
    pub wheel_source: WheelSource,
}

impl HistoryParams {
    /// The bands of the history (those of `noise@v`).
    pub fn bands(&self) -> Vec<Band> {
        bands_between(self.f_min_hz, self.f_max_hz)
    }

    /// The time axis: t = 0 when each set's front passes the receiver.
    pub fn axis(&self) -> TimeAxis {
        let (l, c) = (self.lengths_m[0], self.speed_m_per_s);
        let n = self.window_train_lengths;
        TimeAxis::covering(-n * l / c, (1.0 + n) * l / c, self.max_step_s)
    }
}

/// `noise.history@v/<receiver>`.
pub struct HistoryStage;

impl TypedStage for HistoryStage {
    type Params = HistoryParams;
    fn name(&self) -> &str {
        "noise.history"
    }
    fn version(&self) -> u32 {
        // 2: the track's pattern integrated on a step that divides c Δt (the kernel tabulated
        // once: within 0.005 dB), the wheels' band sums by pairs of points (rounding);
        // 3: those sums in four SIMD lanes (rounding: 3e-12);
        // 4: K₀, K₁ on the radiating branch (y ≥ 2) from a tabulated smooth factor times e^{−iy} (1e-15).
        4
    }
    fn run(&self, ctx: &Ctx<'_>, p: HistoryParams) -> Result<Payload, StageError> {
        let bands = p.bands();
        let axis = p.axis();
        let noise = NoiseEnergies::read(by_prefix(ctx, PerSpeed::Noise)?, bands.len())?;
        let forces = SetForces::read(by_prefix(ctx, PerSpeed::Forces)?)?;
        let power = WheelPower::read(by_prefix(ctx, PerSpeed::WheelPower)?)?;
        let decay = decay_per_band(ctx.input(DECAY)?, &bands)?;
        ctx.progress.set_total(4);
        let nt = axis.len;
        let nb = bands.len();
        let mut ms = BandHistories::zeros(nb, nt);
        for (s, set) in forces.sets.iter().enumerate() {
            let x_front = front(&set.positions, p.lengths_m[s]);
            let wheel = wheels(&p, set, &power, forces.f0, x_front, &noise.receiver, &bands)?;
            for (b, h) in wheel.chunks_exact(nt).enumerate() {
                ms.band_mut(s, Source::Wheel, b).copy_from_slice(h);
            }
            let track = track(&p, set, &noise, s, x_front, &decay, &bands, forces.f0)?;
            for (b, row) in track.into_iter().enumerate() {
                for (part, h) in Source::TRACK.into_iter().zip(row) {
                    ms.band_mut(s, part, b).copy_from_slice(&h);
                }
            }
            ctx.progress.inc(2);
        }
        if !ms.is_mean_square() {
            return Err(StageError::invalid(
                "a history value is not a finite mean square",
            ));
        }
        let mut out = Payload::new();
        out.push_bincode("receivers", &vec![noise.receiver.clone()]);
        out.push_f64("time_s", &["time"], &[nt], "s", &axis.times());
        let nominal: Vec<f64> = bands.iter().map(|b| b.nominal_hz).collect();
        let exact: Vec<f64> = bands.iter().map(|b| b.exact_hz).collect();
        out.push_f64("band_hz", &["band"], &[nb], "Hz", &nominal);
        out.push_f64("band_exact_hz", &["band"], &[nb], "Hz", &exact);
        let tp: Vec<f64> = p.lengths_m.iter().map(|l| l / p.speed_m_per_s).collect();
        out.push_f64("passing_time_s", &["set"], &[2], "s", &tp);
        let [sets, sources, nb, nt] = ms.dims();
        out.push_f64(
            "mean_square_pa2",
            &["set", "receiver", "source", "band", "time"],
            &[sets, 1, sources, nb, nt],
            "Pa2",
            ms.values(),
        );
        Ok(out)
    }
}

/// The one input of a per-speed kind.
pub(crate) fn by_prefix<'a>(ctx: &'a Ctx<'_>, kind: PerSpeed) -> Result<&'a Artifact, StageError> {
    let mut found = ctx
        .inputs
        .iter()
        .filter(|(id, _)| id.starts_with(kind.prefix()));
    match (found.next(), found.next()) {
        (Some((_, a)), None) => Ok(a),
        _ => Err(StageError::invalid(format!(
            "expected one input {}*",
            kind.prefix()
        ))),
    }
}

/// The x of a set's front at t = 0 relative to its wheelsets: the train's overhang beyond the
/// end wheelsets is half of what its length exceeds their span.
pub(crate) fn front(positions: &[f64], length: f64) -> f64 {
    let (lo, hi) = positions
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(*x), b.max(*x)));
    hi + 0.5 * (length - (hi - lo)).max(0.0)
}

/// Every wheel source of one set: (pole, wheelset) with each harmonic's strength `|Q_k|²`,
/// both loadings added (Eq. 11), in bins of `bin` harmonics
/// (`rnpipe_noise::history_sources::binned_strengths`; 1: the comb itself).
pub(crate) fn wheel_sources(
    p: &HistoryParams,
    set: &Forces,
    power: &WheelPower,
    f0: f64,
    x_front: f64,
    bin: usize,
) -> Result<Vec<(WheelPole, WheelsetSource)>, StageError> {
    let air = p.air;
    let k_max = set.harmonics.saturating_sub(1);
    if power.reach() * (1.0 + 1e-9) < k_max as f64 * f0 {
        return Err(StageError::invalid(format!(
            "wheel.power reaches {} Hz, the force harmonics {} Hz",
            power.reach(),
            k_max as f64 * f0
        )));
    }
    let poles: &[WheelPole] = match p.wheel_source {
        WheelSource::Monopole => &[WheelPole::Monopole],
        WheelSource::MonopoleDipole => &[WheelPole::Monopole, WheelPole::DipoleY],
    };
    let mut sources = vec![];
    for pole in poles {
        for (l, x) in set.positions.iter().enumerate() {
            let strength = |k: usize| {
                let omega = 2.0 * PI * k as f64 * f0;
                (0..2)
                    .map(|li| {
                        let s = set.at(li, l, k).norm_sqr();
                        let (mono, axial) = power.split(p.wheel_source, li, k as f64 * f0);
                        match pole {
                            WheelPole::Monopole => {
                                monopole_strength(s, mono, omega, air.rho0, air.c0)
                            }
                            WheelPole::DipoleY => {
                                dipole_strength(s, axial, omega, air.rho0, air.c0)
                            }
                        }
                    })
                    .sum::<f64>()
            };
            let q2 = binned_strengths(*pole, k_max, bin, strength);
            sources.push((
                *pole,
                WheelsetSource {
                    x0: x - x_front,
                    q2,
                },
            ));
        }
    }
    Ok(sources)
}

/// The sides the wheels are heard from: the right wheel (y = +y_w), and the left when asked.
pub(crate) fn wheel_sides(p: &HistoryParams) -> &'static [f64] {
    if p.left_wheels {
        &[1.0, -1.0]
    } else {
        &[1.0]
    }
}

/// Where a wheel source of `pole` on `side` is heard from by `receiver`.
pub(crate) fn wheel_geometry(
    p: &HistoryParams,
    receiver: &ReceiverPoint,
    pole: WheelPole,
    side: f64,
) -> WheelGeometry {
    WheelGeometry {
        source: [side * p.wheel_source_m[0], p.wheel_source_m[1]],
        receiver: [receiver.y_m, receiver.z_m],
        ground: p.ground,
        pole,
    }
}

/// The shared motion of a pass-by's sources.
pub(crate) fn motion(p: &HistoryParams) -> Motion {
    Motion {
        speed: p.speed_m_per_s,
        c0: p.air.c0,
        rho0: p.air.rho0,
    }
}

/// The wheels' `⟨p_b²⟩(t)` `[band][time]` of one set: every wheelset's harmonics (both loadings
/// in energy) as moving monopoles, the left wheels mirrored when asked.
fn wheels(
    p: &HistoryParams,
    set: &Forces,
    power: &WheelPower,
    f0: f64,
    x_front: f64,
    receiver: &ReceiverPoint,
    bands: &[Band],
) -> Result<Vec<f64>, StageError> {
    // A refined comb (f₀ below 1.5 Hz) is heard in bins of `bin` harmonics.
    let bin = ((HISTORY_BIN_HZ / f0).floor() as usize).max(1);
    let sources = wheel_sources(p, set, power, f0, x_front, bin)?;
    let f0_heard = f0 * bin as f64;
    let motion = motion(p);
    let axis = p.axis();
    let parts: Vec<Vec<f64>> = sources
        .par_iter()
        .flat_map_iter(|(pole, ws)| wheel_sides(p).iter().map(move |side| (*pole, ws, *side)))
        .map(|(pole, ws, side)| {
            wheel_history(
                std::slice::from_ref(ws),
                f0_heard,
                wheel_geometry(p, receiver, pole, side),
                motion,
                bands,
                axis,
            )
        })
        .collect();
    let mut out = vec![0.0; bands.len() * axis.len];
    for part in parts {
        for (o, v) in out.iter_mut().zip(part) {
            *o += v;
        }
    }
    Ok(out)
}

/// The track's `⟨p_b²⟩(t)` `[band][rail, slab, track][time]` of one set: `noise@v`'s band
/// energies spread by the moving pattern (`rnpipe_noise::history_sources`).
#[allow(clippy::too_many_arguments)]
fn track(
    p: &HistoryParams,
    set: &Forces,
    noise: &NoiseEnergies,
    s: usize,
    x_front: f64,
    decay: &[f64],
    bands: &[Band],
    f0: f64,
) -> Result<Vec<[Vec<f64>; 3]>, StageError> {
    let axis = p.axis();
    let c = p.speed_m_per_s;
    let m = c / p.air.c0;
    let motion = motion(p);
    let r = &noise.receiver;
    let rail = LineGeometry {
        distance: (r.y_m - p.rail_m[0]).hypot(r.z_m - p.rail_m[1]),
        image_distance: (r.y_m - p.rail_m[0]).hypot(r.z_m + p.rail_m[1]),
    };
    let d_slab = r.y_m.hypot(r.z_m);
    let slab = LineGeometry {
        distance: d_slab,
        image_distance: d_slab,
    };
    let x0: Vec<f64> = set.positions.iter().map(|x| x - x_front).collect();
    let rows: Vec<[Vec<f64>; 3]> = bands
        .par_iter()
        .enumerate()
        .map(|(b, band)| {
            let (k_lo, k_hi) = harmonics_heard_in(band, m, f0);
            let shares: Vec<f64> = (0..set.positions.len())
                .map(|l| {
                    (k_lo..=k_hi.min(set.harmonics - 1))
                        .map(|k| set.at(0, l, k).norm_sqr() + set.at(1, l, k).norm_sqr())
                        .sum::<f64>()
                })
                .collect();
            let part = |q: Source, line: LineGeometry| -> Vec<f64> {
                let e = noise.energy(s, q, b);
                let pattern = band_pattern(&x0, &shares, e, noise.static_energy(s, q, b), decay[b]);
                track_history(&pattern, line, motion, e, axis, MAX_REACH_M)
            };
            let (hr, hs) = (part(Source::Rail, rail), part(Source::Slab, slab));
            let [er, es, et] = Source::TRACK.map(|q| noise.energy(s, q, b));
            let ht = coherent_track(&hr, &hs, er, es, et);
            [hr, hs, ht]
        })
        .collect();
    Ok(rows)
}

/// The energy decay rate 2α (1/m) of the rail's waves in each band: `track.decay`'s Δ (dB/m)
/// interpolated in lg f, `2α = Δ ln 10 / 10`, at least that of 0.01 dB/m.
fn decay_per_band(a: &Artifact, bands: &[Band]) -> Result<Vec<f64>, StageError> {
    let (_, f) = a.payload.f64s("band_hz").map_err(StageError::invalid)?;
    let (_, d) = a
        .payload
        .f64s("decay_db_per_m")
        .map_err(StageError::invalid)?;
    if f.is_empty() || f.len() != d.len() {
        return Err(StageError::invalid("track.decay: no decay rates"));
    }
    Ok(bands
        .iter()
        .map(|b| {
            let x = b.exact_hz.log10();
            let i = f.partition_point(|v| v.log10() < x);
            let v = if i == 0 {
                d[0]
            } else if i >= f.len() {
                d[f.len() - 1]
            } else {
                let (a0, a1) = (f[i - 1].log10(), f[i].log10());
                let t = (x - a0) / (a1 - a0);
                d[i - 1] * (1.0 - t) + d[i] * t
            };
            v.max(0.01) * 10f64.ln() / 10.0
        })
        .collect())
}

/// One set's complex forces `[loading][wheelset][harmonic]` and positions.
pub(crate) struct Forces {
    pub(crate) positions: Vec<f64>,
    harmonics: usize,
    values: Vec<C64>,
}

impl Forces {
    fn at(&self, loading: usize, wheelset: usize, k: usize) -> C64 {
        self.values[(loading * self.positions.len() + wheelset) * self.harmonics + k]
    }
}

/// `forces@v` as the history reads it: f₀ and the train's and the group's forces.
pub(crate) struct SetForces {
    pub(crate) f0: f64,
    pub(crate) sets: [Forces; 2],
}

impl SetForces {
    pub(crate) fn read(a: &Artifact) -> Result<Self, StageError> {
        let pl = &a.payload;
        let (_, fq) = pl.f64s("frequency_hz").map_err(StageError::invalid)?;
        let f0 = fq
            .get(1)
            .copied()
            .ok_or_else(|| StageError::invalid("forces: one frequency"))?;
        let one = |name: &str| -> Result<Forces, StageError> {
            let (shape, values) = pl
                .c128s(&format!("forces_{name}"))
                .map_err(StageError::invalid)?;
            let (_, positions) = pl
                .f64s(&format!("positions_{name}"))
                .map_err(StageError::invalid)?;
            if shape.len() != 3 || shape[0] != 2 || shape[1] != positions.len() {
                return Err(StageError::invalid(format!(
                    "forces_{name}: shape {shape:?}"
                )));
            }
            Ok(Forces {
                positions,
                harmonics: shape[2],
                values,
            })
        };
        Ok(SetForces {
            f0,
            sets: [one("train")?, one("group")?],
        })
    }
}

/// `noise@v/<receiver>`'s band energies and static shares, for the track's histories.
struct NoiseEnergies {
    receiver: ReceiverPoint,
    energy: BandEnergies,
    statics: StaticShares,
}

impl NoiseEnergies {
    fn read(a: &Artifact, bands: usize) -> Result<Self, StageError> {
        let pl = &a.payload;
        let receivers: Vec<ReceiverPoint> = pl.bincode("receivers").map_err(StageError::invalid)?;
        let (shape, e) = pl.f64s("energy_pa2s").map_err(StageError::invalid)?;
        let (_, st) = pl.f64s("static_line_pa2s").map_err(StageError::invalid)?;
        if receivers.len() != 1 || shape != [2, 2, 1, 4, bands] {
            return Err(StageError::invalid(format!(
                "noise@v: one receiver and {bands} bands expected, shape {shape:?}"
            )));
        }
        let shape_error = |e: ShapeError| StageError::invalid(format!("noise@v: {e}"));
        Ok(NoiseEnergies {
            receiver: receivers[0].clone(),
            energy: BandEnergies::from_values(1, bands, e).map_err(shape_error)?,
            statics: StaticShares::from_values(1, bands, st).map_err(shape_error)?,
        })
    }

    /// Both loadings' energy of a source in a band.
    fn energy(&self, set: usize, source: Source, band: usize) -> f64 {
        self.energy.both_loadings(set, 0, source, band)
    }

    /// The static line's share (symmetric loading) of the rail, the slab or the track.
    fn static_energy(&self, set: usize, source: Source, band: usize) -> f64 {
        self.statics.get(set, 0, source, band)
    }
}

/// The histories of one receiver and set, read from a `noise.history@v/<receiver>` artifact:
/// A-weighted mean squares per source (total, wheel, rail, slab) and the ISO 3095 quantities.
#[derive(Clone, Debug)]
pub struct ReceiverHistory {
    /// Receiver.
    pub receiver: ReceiverPoint,
    /// Time axis.
    pub axis: TimeAxis,
    /// Pass-by time Tp (s); the front passes at t = 0.
    pub passing_time_s: f64,
    /// Nominal band centres (Hz).
    pub bands_hz: Vec<f64>,
    /// Exact band centres (Hz).
    pub bands_exact_hz: Vec<f64>,
    /// A-weighted `⟨p²⟩` (Pa²) `[source][time]`, sources as `nodes::LEVEL_SOURCES`.
    pub mean_square_a: [Vec<f64>; 4],
    /// A-weighted total `⟨p_b²⟩` (Pa²) `[band][time]` (the spectrogram).
    pub total_bands_a: Vec<Vec<f64>>,
    /// L_pAFmax, L_pAeq,Tp, TEL, SEL per source.
    pub quantities: [PassbyQuantities; 4],
}

/// [`ReceiverHistory`] of set `set` (0 train, 1 group) of a history artifact (one receiver).
pub fn histories(a: &Payload, set: usize) -> Result<ReceiverHistory, StageError> {
    let receivers: Vec<ReceiverPoint> = a.bincode("receivers").map_err(StageError::invalid)?;
    let (_, t) = a.f64s("time_s").map_err(StageError::invalid)?;
    let (_, bands_hz) = a.f64s("band_hz").map_err(StageError::invalid)?;
    let (_, exact) = a.f64s("band_exact_hz").map_err(StageError::invalid)?;
    let (_, tp) = a.f64s("passing_time_s").map_err(StageError::invalid)?;
    let (shape, ms) = a.f64s("mean_square_pa2").map_err(StageError::invalid)?;
    let (nb, nt) = (bands_hz.len(), t.len());
    if receivers.len() != 1 || shape != [2, 1, 4, nb, nt] || nt < 2 || set > 1 {
        return Err(StageError::invalid(format!(
            "noise.history: shape {shape:?}"
        )));
    }
    let axis = TimeAxis {
        start: t[0],
        step: (t[nt - 1] - t[0]) / (nt - 1) as f64,
        len: nt,
    };
    let weights: Vec<f64> = exact
        .iter()
        .map(|f| 10f64.powf(a_weighting_db(*f) / 10.0))
        .collect();
    let h = BandHistories::from_values(nb, nt, ms)
        .map_err(|e| StageError::invalid(format!("noise.history: {e}")))?;
    let [wheel, rail, slab, trk] = Source::ALL.map(|q| h.weighted(set, q, &weights));
    // total = wheel + track.
    let total: Vec<f64> = wheel.iter().zip(&trk).map(|(a, b)| a + b).collect();
    let total_bands_a = (0..nb)
        .map(|b| {
            h.band(set, Source::Wheel, b)
                .iter()
                .zip(h.band(set, Source::Track, b))
                .map(|(x, y)| weights[b] * (x + y))
                .collect()
        })
        .collect();
    let mean_square_a = [total, wheel, rail, slab];
    let quantities = [0, 1, 2, 3].map(|q| passby_quantities(&mean_square_a[q], axis, 0.0, tp[set]));
    Ok(ReceiverHistory {
        receiver: receivers[0].clone(),
        axis,
        passing_time_s: tp[set],
        bands_hz,
        bands_exact_hz: exact,
        mean_square_a,
        total_bands_a,
        quantities,
    })
}

/// A level (dB re 20 µPa) of a mean square (Pa²), floored at −120 dB.
pub fn level_db(ms: f64) -> f64 {
    10.0 * (ms.max(1e-12 * P_REF * P_REF) / (P_REF * P_REF)).log10()
}
