//! The track's sound power under the train (the source power of noise mapping, CNOSSOS-EU's
//! `L_W,TR`): `rnpipe_noise::track_power` bound to the runner.
//!
//! - `track.power_transfer`: the power per unit length per unit moving force `Q(β*, f)` (the
//!   rails', the slab's and the track's, both rails radiating) on the frequency nodes and β*
//!   grid of `track.noise_transfer`, both loadings: speed-independent, like it. It is a node of
//!   the transfer tables' stage (`track.noise_transfer`'s, with `power` set) in their batch, so
//!   that it shares their track waves when they are built together.
//! - `track.power@<v>kmh`: the sound power (W) of the track under the whole train and under the
//!   group, per 1/3-octave band, from the force combs of `forces@v`: `c` times the energy per
//!   unit length that a pass-by radiates, the dynamic harmonics by the density form and the
//!   static load's line exactly, as `noise@v` integrates the receivers' `|H|²`.

use super::nodes::{combs, gram, slab_parts, system, TransferParams};
use crate::runner::{Ctx, StageError, TypedStage};
use crate::store::{Artifact, Payload};
use crate::study::ids::PerSpeed;
use crate::study::noise::nodes::SampleGrid;
use crate::study::track_radiation::nodes::POWER_GRAM;
use rayon::prelude::*;
use rnpipe_noise::passby::static_breaks;
use rnpipe_noise::track_power::{node_energies, power_batch, static_band};
use rnpipe_radiation::track_power::PowerParts;
use rnpipe_track::periodic::Loading;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Node id of the track's power transfer table.
pub const POWER_TRANSFER: &str = "track.power_transfer";
/// The parts of the track's power, in array order.
pub const PARTS: [&str; 3] = ["rail", "slab", "track"];

/// `track.power_transfer` as `track.power@v` reads it.
struct PowerTable {
    grid: SampleGrid,
    power: Vec<f64>,
}

impl PowerTable {
    fn read(a: &Artifact, tp: &TransferParams) -> Result<Self, StageError> {
        let pl = &a.payload;
        let grid = SampleGrid::read(pl, tp, "track.power_transfer")?;
        let (shape, power) = pl.f64s("power").map_err(StageError::invalid)?;
        if shape != [2, 3, grid.total()] {
            return Err(StageError::invalid(format!(
                "track.power_transfer: power of shape {shape:?}"
            )));
        }
        Ok(PowerTable { grid, power })
    }

    /// Node i's samples for a loading, as [`PowerParts`].
    fn samples(&self, loading: usize, i: usize) -> Vec<PowerParts> {
        let (total, offsets) = (self.grid.total(), &self.grid.offsets);
        let at = |part: usize| {
            let row = (loading * 3 + part) * total;
            &self.power[row + offsets[i]..row + offsets[i + 1]]
        };
        let (r, s, t) = (at(0), at(1), at(2));
        (0..r.len())
            .map(|k| PowerParts {
                rail: r[k],
                slab: s[k],
                track: t[k],
            })
            .collect()
    }
}

/// Parameters of `track.power@v`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PowerParams {
    /// The transfer table's parameters (its β grid, bands, the track for the static line).
    pub transfer: TransferParams,
    /// Train speed c (m/s).
    pub speed_m_per_s: f64,
    /// Static wheel load P₀ (N): the k = 0 line of the symmetric case.
    pub static_wheel_load_n: f64,
    /// Relative tolerance of the static line's band integrals.
    pub static_rel_tol: f64,
}

/// `track.power@v`.
pub struct TrackPowerStage;

impl TypedStage for TrackPowerStage {
    type Params = PowerParams;
    fn name(&self) -> &str {
        "track.power"
    }
    fn version(&self) -> u32 {
        1
    }
    fn run(&self, ctx: &Ctx<'_>, p: PowerParams) -> Result<Payload, StageError> {
        let tp = &p.transfer;
        let c = p.speed_m_per_s;
        let bands = tp.bands();
        let nb = bands.len();
        let forces_id = ctx
            .inputs
            .keys()
            .find(|k| k.starts_with(PerSpeed::Forces.prefix()))
            .ok_or_else(|| StageError::invalid("missing input forces@v"))?;
        let forces = ctx.input(forces_id)?;
        let (_, comb, wheelsets) = combs(forces)?;
        let table = PowerTable::read(ctx.input(POWER_TRANSFER)?, tp)?;
        ctx.progress
            .set_total((table.grid.frequency_hz.len() + nb) as u64);
        // power[set][loading][part][band] (W): c times the energy per unit length.
        let mut power = vec![0.0; 2 * 2 * 3 * nb];
        let idx = |s: usize, li: usize, q: usize, b: usize| ((s * 2 + li) * 3 + q) * nb + b;
        let rows: Vec<[[[f64; 3]; 2]; 2]> = (0..table.grid.frequency_hz.len())
            .into_par_iter()
            .map(|i| {
                let f = table.grid.frequency_hz[i];
                let grid = tp.grid(f);
                let out = std::array::from_fn(|s| {
                    std::array::from_fn(|li| {
                        node_energies(
                            &comb[s][li],
                            c,
                            f,
                            table.grid.weight_hz[i],
                            grid,
                            &table.samples(li, i),
                        )
                    })
                });
                ctx.progress.inc(1);
                out
            })
            .collect();
        for (i, row) in rows.iter().enumerate() {
            for (s, by_loading) in row.iter().enumerate() {
                for (li, parts) in by_loading.iter().enumerate() {
                    for (q, e) in parts.iter().enumerate() {
                        power[idx(s, li, q, table.grid.band[i])] += c * e;
                    }
                }
            }
        }
        let statics = static_line(ctx, &p)?;
        let p0 = p.static_wheel_load_n * p.static_wheel_load_n;
        let mut static_power = vec![0.0; 2 * 3 * nb];
        for (b, e) in statics.iter().enumerate() {
            for (s, n) in wheelsets.iter().enumerate() {
                for (q, x) in e.iter().enumerate() {
                    let w = c * n * p0 * x;
                    static_power[(s * 3 + q) * nb + b] = w;
                    power[idx(s, 0, q, b)] += w;
                }
            }
        }
        if power.iter().any(|x| !x.is_finite()) {
            return Err(StageError::invalid("a band power is not finite"));
        }
        let mut out = Payload::new();
        let nominal: Vec<f64> = bands.iter().map(|b| b.nominal_hz).collect();
        let exact: Vec<f64> = bands.iter().map(|b| b.exact_hz).collect();
        out.push_f64("band_hz", &["band"], &[nb], "Hz", &nominal);
        out.push_f64("band_exact_hz", &["band"], &[nb], "Hz", &exact);
        out.push_f64("speed_m_per_s", &["scalar"], &[1], "m/s", &[c]);
        out.push_f64("wheelsets", &["set"], &[2], "1", &wheelsets);
        out.push_f64(
            "power_w",
            &["set", "loading", "part", "band"],
            &[2, 2, 3, nb],
            "W",
            &power,
        );
        out.push_f64(
            "static_power_w",
            &["set", "part", "band"],
            &[2, 3, nb],
            "W",
            &static_power,
        );
        Ok(out)
    }
}

/// The static line (k = 0, symmetric case) per unit `S₀`, per band: `[rail, slab, track]` (J/m).
fn static_line(ctx: &Ctx<'_>, p: &PowerParams) -> Result<Vec<[f64; 3]>, StageError> {
    let tp = &p.transfer;
    let c = p.speed_m_per_s;
    let bands = tp.bands();
    let parts = slab_parts(ctx, &tp.model)?;
    let gram = gram(ctx, &parts)?;
    let sys = system(&tp.model, &parts, Loading::Symmetric);
    let f_top = bands.last().map(|b| b.upper_hz).unwrap_or(0.0);
    let breaks = static_breaks(c, tp.air.c0, tp.model.track.bay_length, f_top);
    let q = |f: f64| {
        let beta = -2.0 * PI * f / c;
        power_batch(&sys, f, &[beta], tp.space_harmonics, &gram, tp.air)
            .map(|mut v| v.pop().expect("one β in, one out"))
            .map_err(|e| format!("{e:?} at {f} Hz (static line)"))
    };
    bands
        .par_iter()
        .map(|band| {
            let e = static_band(q, c, band, &breaks, p.static_rel_tol);
            ctx.progress.inc(1);
            e
        })
        .collect::<Result<_, String>>()
        .map_err(StageError::invalid)
}

/// The node ids `track.power@v` reads (with the slab's modes on a slab foundation).
pub fn inputs(kmh: f64) -> Vec<String> {
    vec![
        POWER_TRANSFER.into(),
        POWER_GRAM.into(),
        PerSpeed::Forces.at(kmh),
    ]
}
