//! Stage 2 nodes: the physics of `rnpipe-track` bound to the runner.
//!
//! - `track.slab_modes` (speed-independent): free-plate modes of one slab.
//! - `track.point_receptance@<v>kmh`: exact receptances `Q(0, X, Ω)` with the load at the joint,
//!   above a fastener and at a mid-span, on a log frequency grid (plots; 0 km/h = stationary).
//! - `track.decay` (speed-independent): EN 15461 decay rates from stationary transfer receptances.
//! - `track.receptance@<v>kmh`: the Fourier coefficients `Q̃_j(x', Ω_q)` (Eqs. 2–3) at the load
//!   frequencies `Ω_q = 2π q f_sp / N` of the Fourier-series method, for the wheelset separations
//!   x' of the train, both loading cases: what stage 3 consumes. The load frequencies are
//!   integrated where interpolation in Ω would not do and interpolated elsewhere
//!   ([`rnpipe_track::sampled`]); the β integrals of those integrated together are folded onto
//!   the first Brillouin zone ([`rnpipe_track::folded`]; "line" integrates each load frequency
//!   on its own, the reference). Negative load frequencies follow
//!   from `Q̃_j(x', −Ω) = conj(Q̃_{−j}(x', Ω))` (a real structure; tested in stage 2).

use crate::runner::{Ctx, StageError, TypedStage};
use crate::store::Payload;
use num_complex::Complex64 as C64;
use rayon::prelude::*;
use rnpipe_numerics::bands::bands_between;
use rnpipe_numerics::grid::{log_grid, refine_where_steep};
use rnpipe_track::decay::{band_frequencies, decay_rate, single_rail_receptances};
use rnpipe_track::folded::{LoadFrequencyGrid, MovingLoadIntegral};
use rnpipe_track::moving::{receptance_at, BetaQuadrature, ReceptanceAt, ReceptanceRequest};
use rnpipe_track::periodic::{Foundation, Loading, SeatModes, Track};
use rnpipe_track::sampled::{receptances_on_grid, GridReceptances, Work};
use rnpipe_track::slab_modes::{free_plate_modes, RitzOrder, Slab, SlabModes};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::sync::atomic::{AtomicU64, Ordering};

/// Node id of the slab modes.
pub const SLAB_MODES: &str = "track.slab_modes";
/// Node id of the decay rates.
pub const DECAY: &str = "track.decay";

/// Parameters of `track.slab_modes`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SlabModesParams {
    /// The slab.
    pub slab: Slab,
    /// Ritz order.
    pub ritz: RitzOrder,
    /// Slab centre along the bay (m).
    pub slab_centre_m: f64,
}

/// Parameters shared by the receptance stages.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TrackModel {
    /// The periodic track.
    pub track: Track,
    /// Slab and CA layer (for the slab foundation).
    pub slab: Slab,
    /// β quadrature controls.
    pub quadrature: BetaQuadrature,
    /// Slab modes up to this free-plate frequency are dynamic, the rest quasi-static (Hz).
    pub slab_dynamic_max_hz: f64,
}

/// Parameters of `track.point_receptance@v`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PointReceptanceParams {
    /// Track model.
    pub model: TrackModel,
    /// Load speed (m/s).
    pub speed_m_per_s: f64,
    /// Frequency range (Hz) and number of log-spaced points.
    pub f_min_hz: f64,
    /// Upper frequency (Hz).
    pub f_max_hz: f64,
    /// Number of points.
    pub points: usize,
    /// Named load positions X at t = 0 (m).
    pub positions: Vec<(String, f64)>,
}

/// Parameters of `track.decay`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct DecayParams {
    /// Track model.
    pub model: TrackModel,
    /// Frequency range (Hz) of the bands.
    pub f_min_hz: f64,
    /// Upper frequency (Hz).
    pub f_max_hz: f64,
    /// Frequencies per band.
    pub points_per_band: usize,
    /// Excitation position (m), a mid-span.
    pub excitation_m: f64,
    /// Response distances from the excitation (m).
    pub distances_m: Vec<f64>,
}

/// Parameters of `track.receptance@v`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ReceptanceParams {
    /// Track model.
    pub model: TrackModel,
    /// Load speed c (m/s).
    pub speed_m_per_s: f64,
    /// N: roughness period in bays.
    pub bays_per_period: u32,
    /// Highest load frequency (Hz).
    pub f_max_hz: f64,
    /// Distances x' ahead of the load (m).
    pub x_primes_m: Vec<f64>,
    /// Highest space harmonic J.
    pub space_harmonics: usize,
    /// How the β integrals are done.
    pub integral: MovingLoadIntegral,
    /// Load frequencies are integrated where sixth-order interpolation in Ω would miss this,
    /// relative to the largest coefficient ([`rnpipe_track::sampled`]); 0 integrates all.
    pub interpolation_tolerance: f64,
}

fn seat_modes(ctx: &Ctx<'_>, model: &TrackModel) -> Result<Option<SeatModes>, StageError> {
    if model.track.foundation != Foundation::Slab {
        return Ok(None);
    }
    let a = ctx.input(SLAB_MODES)?;
    let modes: SlabModes = a
        .payload
        .bincode("modes")
        .map_err(|e| StageError::Invalid(e.to_string()))?;
    Ok(Some(SeatModes::new(
        &model.track,
        &modes,
        model.slab.ca_stiffness,
        model.slab.ca_loss_factor,
        model.slab.loss_factor,
        model.slab_dynamic_max_hz,
    )))
}

const LOADINGS: [Loading; 2] = [Loading::Symmetric, Loading::Antisymmetric];

/// The point receptances' refinement: neighbouring samples of every curve within this (dB).
const REFINE_DB: f64 = 1.0;
/// At most this many halvings of the plot grid's steps.
const REFINE_ROUNDS: usize = 5;

/// `track.slab_modes`.
pub struct SlabModesStage;
impl TypedStage for SlabModesStage {
    type Params = SlabModesParams;
    fn name(&self) -> &str {
        SLAB_MODES
    }
    fn version(&self) -> u32 {
        1
    }
    fn run(&self, ctx: &Ctx<'_>, p: SlabModesParams) -> Result<Payload, StageError> {
        ctx.progress.set_total(1);
        let modes = free_plate_modes(&p.slab, p.ritz, p.slab_centre_m);
        ctx.progress.inc(1);
        let ca = p.slab.ca_stiffness / modes.mass_per_area;
        let free: Vec<f64> = modes
            .omega2_free
            .iter()
            .map(|w2| w2.sqrt() / (2.0 * PI))
            .collect();
        let on_ca: Vec<f64> = modes
            .omega2_free
            .iter()
            .map(|w2| (w2 + ca).sqrt() / (2.0 * PI))
            .collect();
        let mut out = Payload::new();
        out.push_f64("frequency_free_hz", &["mode"], &[free.len()], "Hz", &free);
        out.push_f64(
            "frequency_on_ca_hz",
            &["mode"],
            &[on_ca.len()],
            "Hz",
            &on_ca,
        );
        out.push_bincode("modes", &modes);
        Ok(out)
    }
}

/// `track.point_receptance@v`.
pub struct PointReceptanceStage;
impl TypedStage for PointReceptanceStage {
    type Params = PointReceptanceParams;
    fn name(&self) -> &str {
        "track.point_receptance"
    }
    fn version(&self) -> u32 {
        // 2: the log grid refined where the curves are steep or peak (every resonance drawn);
        // 3: the rail's lattice sums between seats Δ apart by powers of e^{±ipΔ} (rounding-level change);
        // 4: the seats' phases e^{ipx_s} by powers too (rounding-level change);
        // 5: the slab's seat matrix summed on its triangle (1e-10: the eigensolver's asymmetry);
        // 6: the seat systems assembled in place and solved by rnpipe_numerics::small_lu (rounding-level change).
        6
    }
    fn run(&self, ctx: &Ctx<'_>, p: PointReceptanceParams) -> Result<Payload, StageError> {
        let seats = seat_modes(ctx, &p.model)?;
        let probes: Vec<(f64, f64)> = p.positions.iter().map(|(_, x)| (0.0, *x)).collect();
        // rows[f] = [loading][position], for every frequency evaluated.
        let mut rows: Vec<(f64, Vec<C64>)> = vec![];
        let eval = |fs: &[f64]| -> Result<Vec<Vec<f64>>, StageError> {
            ctx.progress.set_total(((rows.len() + fs.len()) * 2) as u64);
            let mut new: Vec<Vec<C64>> = vec![vec![]; fs.len()];
            for loading in LOADINGS {
                let req = ReceptanceRequest {
                    track: &p.model.track,
                    seats: seats.as_ref(),
                    speed: p.speed_m_per_s,
                    loading,
                    x_primes: &[],
                    j_max: 0,
                    probes: &probes,
                    quadrature: p.model.quadrature,
                };
                let at: Vec<Vec<C64>> = fs
                    .par_iter()
                    .map(|f| {
                        let r = receptance_at(&req, 2.0 * PI * f);
                        ctx.progress.inc(1);
                        r.probes
                    })
                    .collect();
                for (row, a) in new.iter_mut().zip(at) {
                    row.extend(a);
                }
            }
            let db = new
                .iter()
                .map(|row| {
                    row.iter()
                        .map(|q| 20.0 * q.norm().max(1e-300).log10())
                        .collect()
                })
                .collect();
            rows.extend(fs.iter().copied().zip(new));
            Ok(db)
        };
        // Every resonance resolved: neighbouring samples within 1 dB, peaks to a quarter of it.
        let (freqs, _) = refine_where_steep(
            log_grid(p.f_min_hz, p.f_max_hz, p.points),
            REFINE_DB,
            REFINE_ROUNDS,
            eval,
        )?;
        rows.sort_by(|a, b| a.0.total_cmp(&b.0));
        let np = probes.len();
        let mut q = vec![C64::new(0.0, 0.0); 2 * np * freqs.len()];
        for (fi, (_, row)) in rows.iter().enumerate() {
            for (k, v) in row.iter().enumerate() {
                q[k * freqs.len() + fi] = *v;
            }
        }
        let mut out = Payload::new();
        out.push_f64("frequency_hz", &["frequency"], &[freqs.len()], "Hz", &freqs);
        let xs: Vec<f64> = p.positions.iter().map(|(_, x)| *x).collect();
        out.push_f64("position_m", &["position"], &[xs.len()], "m", &xs);
        out.push_bincode(
            "position_names",
            &p.positions
                .iter()
                .map(|(n, _)| n.clone())
                .collect::<Vec<_>>(),
        );
        out.push_c128(
            "receptance",
            &["loading", "position", "frequency"],
            &[2, xs.len(), freqs.len()],
            "m/N",
            &q,
        );
        Ok(out)
    }
}

/// `track.decay`.
pub struct DecayStage;
impl TypedStage for DecayStage {
    type Params = DecayParams;
    fn name(&self) -> &str {
        DECAY
    }
    fn version(&self) -> u32 {
        // 2: the rail's lattice sums between seats Δ apart by powers of e^{±ipΔ} (rounding-level change);
        // 3: the seats' phases e^{ipx_s} by powers too (rounding-level change);
        // 4: the slab's seat matrix summed on its triangle (1e-10: the eigensolver's asymmetry);
        // 5: the seat systems assembled in place and solved by rnpipe_numerics::small_lu (rounding-level change).
        5
    }
    fn run(&self, ctx: &Ctx<'_>, p: DecayParams) -> Result<Payload, StageError> {
        let seats = seat_modes(ctx, &p.model)?;
        let bands = bands_between(p.f_min_hz, p.f_max_hz);
        let probes: Vec<(f64, f64)> = p.distances_m.iter().map(|d| (*d, p.excitation_m)).collect();
        let work: Vec<(usize, f64)> = bands
            .iter()
            .enumerate()
            .flat_map(|(b, band)| {
                band_frequencies(band.lower_hz, band.upper_hz, p.points_per_band)
                    .into_iter()
                    .map(move |f| (b, f))
            })
            .collect();
        ctx.progress.set_total(work.len() as u64);
        let per_freq: Vec<(usize, Vec<f64>)> = work
            .par_iter()
            .map(|&(b, f)| {
                let m = &p.model;
                let a = single_rail_receptances(
                    &m.track,
                    seats.as_ref(),
                    m.quadrature,
                    &probes,
                    2.0 * PI * f,
                );
                ctx.progress.inc(1);
                (b, a.iter().map(|v| v.norm_sqr()).collect())
            })
            .collect();
        let mut mag2 = vec![vec![0.0; probes.len()]; bands.len()];
        for (b, m) in &per_freq {
            for (acc, v) in mag2[*b].iter_mut().zip(m) {
                *acc += v;
            }
        }
        let decay: Vec<f64> = mag2.iter().map(|m| decay_rate(m, &p.distances_m)).collect();
        let centres: Vec<f64> = bands.iter().map(|b| b.nominal_hz).collect();
        let mut out = Payload::new();
        out.push_f64("band_hz", &["band"], &[centres.len()], "Hz", &centres);
        out.push_f64("decay_db_per_m", &["band"], &[decay.len()], "dB/m", &decay);
        out.push_f64(
            "distance_m",
            &["distance"],
            &[p.distances_m.len()],
            "m",
            &p.distances_m,
        );
        let flat: Vec<f64> = mag2.iter().flatten().copied().collect();
        out.push_f64(
            "band_mean_square_receptance",
            &["band", "distance"],
            &[bands.len(), p.distances_m.len()],
            "(m/N)^2",
            &flat,
        );
        Ok(out)
    }
}

/// `track.receptance@v`.
pub struct ReceptanceStage;
impl TypedStage for ReceptanceStage {
    type Params = ReceptanceParams;
    fn name(&self) -> &str {
        "track.receptance"
    }
    fn version(&self) -> u32 {
        // 4: load frequencies integrated only where interpolation in Ω would not do;
        // 5: the rail's lattice sums between seats Δ apart by powers of e^{±ipΔ} (rounding-level change);
        // 6: the seats' phases e^{ipx_s} by powers too (rounding-level change);
        // 7: the slab's seat matrix summed on its triangle (1e-10: the eigensolver's asymmetry);
        // 8: the seat systems assembled in place and solved by rnpipe_numerics::small_lu (rounding-level change).
        8
    }
    fn run(&self, ctx: &Ctx<'_>, p: ReceptanceParams) -> Result<Payload, StageError> {
        let seats = seat_modes(ctx, &p.model)?;
        let f_sp = p.speed_m_per_s / p.model.track.bay_length;
        let df = f_sp / p.bays_per_period as f64;
        let q_max = (p.f_max_hz / df).ceil() as usize;
        let freqs: Vec<f64> = (0..=q_max).map(|q| q as f64 * df).collect();
        let grid = LoadFrequencyGrid {
            bays_per_period: p.bays_per_period,
            count: freqs.len(),
        };
        let nj = 2 * p.space_harmonics + 1;
        let nx = p.x_primes_m.len();
        let requests: Vec<ReceptanceRequest> = LOADINGS
            .iter()
            .map(|loading| ReceptanceRequest {
                track: &p.model.track,
                seats: seats.as_ref(),
                speed: p.speed_m_per_s,
                loading: *loading,
                x_primes: &p.x_primes_m,
                j_max: p.space_harmonics,
                probes: &[],
                quadrature: p.model.quadrature,
            })
            .collect();
        let integral =
            if p.speed_m_per_s > 0.0 && p.model.track.foundation != Foundation::Continuous {
                p.integral
            } else {
                MovingLoadIntegral::Line
            };
        let mut data = vec![C64::new(0.0, 0.0); 2 * freqs.len() * nx * nj];
        let mut evals = vec![0.0; 2 * freqs.len()];
        let planned = AtomicU64::new(0);
        let work = Work {
            planned: &|units| {
                let total = planned.fetch_add(units, Ordering::Relaxed) + units;
                ctx.progress.set_total(total);
            },
            done: &|| ctx.progress.inc(1),
        };
        let rows: Vec<GridReceptances> = requests
            .iter()
            .map(|req| receptances_on_grid(req, grid, integral, p.interpolation_tolerance, &work))
            .collect::<Result<_, _>>()
            .map_err(|e| StageError::Failed(e.to_string()))?;
        let integrated: Vec<f64> = rows
            .iter()
            .flat_map(|r| r.integrated.iter().map(|&i| f64::from(u8::from(i))))
            .collect();
        let rows: Vec<Vec<ReceptanceAt>> = rows.into_iter().map(|r| r.at).collect();
        for (li, per_loading) in rows.iter().enumerate() {
            for (qi, r) in per_loading.iter().enumerate() {
                evals[li * freqs.len() + qi] = r.stats.evaluations as f64;
                for k in 0..nx {
                    for j in 0..nj {
                        let v = r.q_tilde[k][j];
                        if !v.is_finite() {
                            return Err(StageError::Failed(format!(
                                "Q~_{}(x' = {} m) at {} Hz ({}) is not finite",
                                j as i64 - p.space_harmonics as i64,
                                p.x_primes_m[k],
                                freqs[qi],
                                LOADINGS[li].name()
                            )));
                        }
                        data[((li * freqs.len() + qi) * nx + k) * nj + j] = v;
                    }
                }
            }
        }
        let js: Vec<f64> = (0..nj)
            .map(|j| j as f64 - p.space_harmonics as f64)
            .collect();
        let mut out = Payload::new();
        out.push_f64("frequency_hz", &["frequency"], &[freqs.len()], "Hz", &freqs);
        out.push_f64("x_prime_m", &["x_prime"], &[nx], "m", &p.x_primes_m);
        out.push_f64("j", &["j"], &[nj], "", &js);
        out.push_c128(
            "q_tilde",
            &["loading", "frequency", "x_prime", "j"],
            &[2, freqs.len(), nx, nj],
            "m/N",
            &data,
        );
        out.push_f64(
            "quadrature_evaluations",
            &["loading", "frequency"],
            &[2, freqs.len()],
            "",
            &evals,
        );
        out.push_f64(
            "integrated",
            &["loading", "frequency"],
            &[2, freqs.len()],
            "",
            &integrated,
        );
        Ok(out)
    }
}
