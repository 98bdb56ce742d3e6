//! Stage 6 nodes: rolling noise at the receivers (Section II.F).
//!
//! - `track.noise_transfer`: the track's pressure per unit moving force `H(β*, f)` (rail and
//!   slab parts, Eqs. 27–28 without the 1/c) at Gauss–Legendre frequencies in every 1/3-octave
//!   band and on a uniform β* grid, both loadings: speed-independent, so every speed reuses it.
//! - `noise@<v>kmh`: the band energies `∫p² dt` at every receiver of the wheel (Eq. 29), the rail,
//!   the slab and the track (rail + slab coherently, Eq. 30), per loading, for the whole train
//!   and for the four-wheelset group (Eq. 31), from `forces@v`, `wheel.power@v`, the table and
//!   the wheel's unit-source band integrals (`noise.wheel_transfer@v/<r>`,
//!   [`super::wheel_transfer`]; see `rnpipe_noise::passby` for the integrals), and the static
//!   load's share of the track
//!   sources (`static_line_pa2s`, symmetric case). Levels, A-weighting and fits are derived from
//!   these energies by [`levels`].

use crate::runner::{Ctx, StageError, TypedStage};
use crate::store::{Artifact, Payload};
use crate::study::ids::PerSpeed;
use crate::study::noise::config::WheelSource;
use crate::study::noise::wheel_transfer::{WheelTransfer, WHEEL_TRANSFER};
use crate::study::receivers::ReceiverPoint;
use crate::study::track::nodes::{TrackModel, SLAB_MODES};
use crate::study::track_radiation::nodes::{read_gram, Tables, POWER_GRAM, RSTF, SSTF};
use num_complex::Complex64 as C64;
use rayon::prelude::*;
use rnpipe_noise::passby::{
    dipole_strength, monopole_strength, static_breaks, static_line_band, track_node_energies,
    BetaGrid, ForceComb,
};
use rnpipe_noise::tables::{BandEnergies, Source, StaticShares};
use rnpipe_noise::track_field::{
    beta_cut, load_waves, transfer, transfer_of_waves, wave_reach, Air, RailSide, ReceiverTables,
};
use rnpipe_noise::track_power::power_of_waves;
use rnpipe_numerics::bands::{bands_between, Band};
use rnpipe_numerics::quadrature::gauss_legendre;
use rnpipe_radiation::track_power::{PowerGram, PowerParts};
use rnpipe_track::periodic::{Foundation, Loading, SeatModes};
use rnpipe_track::slab_modes::SlabModes;
use rnpipe_track::spectra::{SeatShapes, SlabField, TrackSystem};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Node id of the track's noise transfer table.
pub const NOISE_TRANSFER: &str = "track.noise_transfer";
/// Pass-by sets, in array order.
pub const SETS: [&str; 2] = ["train", "group"];
pub(crate) const LOADINGS: [Loading; 2] = [Loading::Symmetric, Loading::Antisymmetric];

/// Parameters of `track.noise_transfer`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TransferParams {
    /// Track model (stage 2).
    pub model: TrackModel,
    /// Space harmonics J.
    pub space_harmonics: usize,
    /// Band range (Hz): the bands with nominal frequencies in it.
    pub f_min_hz: f64,
    /// Upper nominal band frequency (Hz).
    pub f_max_hz: f64,
    /// Gauss–Legendre frequencies per band.
    pub frequencies_per_band: usize,
    /// β* step (rad/m).
    pub beta_step_per_m: f64,
    /// `β_cut = max(beta_min, factor · k_b)`.
    pub beta_min_per_m: f64,
    /// See `beta_min_per_m`.
    pub beta_bending_factor: f64,
    /// Which rails radiate.
    pub rails: RailSide,
    /// Air.
    pub air: Air,
    /// The node is `track.power_transfer`, the track's radiated power on the same grids
    /// ([`super::power`]), which shares the track's waves with the receivers' tables.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub power: bool,
}

impl TransferParams {
    /// The parameters the track's waves depend on: these with `power` cleared (the nodes of
    /// one batch that agree on them share one computation).
    fn waves_key(&self) -> TransferParams {
        TransferParams {
            power: false,
            ..self.clone()
        }
    }

    pub(crate) fn bands(&self) -> Vec<Band> {
        bands_between(self.f_min_hz, self.f_max_hz)
    }

    /// The frequency nodes: (band index, f, Gauss weight in Hz).
    pub fn nodes(&self) -> Vec<(usize, f64, f64)> {
        let (x, w) = gauss_legendre(self.frequencies_per_band);
        let mut out = vec![];
        for (bi, b) in self.bands().iter().enumerate() {
            let (m, h) = (
                0.5 * (b.lower_hz + b.upper_hz),
                0.5 * (b.upper_hz - b.lower_hz),
            );
            for (xi, wi) in x.iter().zip(&w) {
                out.push((bi, m + h * xi, h * wi));
            }
        }
        out
    }

    /// The β* grid at f.
    pub fn grid(&self, f: f64) -> BetaGrid {
        let r = &self.model.track.rail;
        BetaGrid::symmetric(
            beta_cut(
                f,
                r.density * r.area,
                r.youngs_modulus * r.second_moment,
                self.beta_min_per_m,
                self.beta_bending_factor,
            ),
            self.beta_step_per_m,
        )
    }
}

/// The slab's seat modes and modal field (slab foundation).
/// The slab's seat modes, modes and seat shapes (slab foundation).
pub(crate) type SlabParts = (SeatModes, SlabModes, SeatShapes);

pub(crate) fn slab_parts(
    ctx: &Ctx<'_>,
    model: &TrackModel,
) -> Result<Option<SlabParts>, StageError> {
    if model.track.foundation != Foundation::Slab {
        return Ok(None);
    }
    let modes: SlabModes = ctx
        .input(SLAB_MODES)?
        .payload
        .bincode("modes")
        .map_err(StageError::invalid)?;
    let seats = SeatModes::new(
        &model.track,
        &modes,
        model.slab.ca_stiffness,
        model.slab.ca_loss_factor,
        model.slab.loss_factor,
        model.slab_dynamic_max_hz,
    );
    let shapes = SeatShapes::new(&model.track, &modes);
    Ok(Some((seats, modes, shapes)))
}

pub(crate) fn system<'a>(
    model: &'a TrackModel,
    parts: &'a Option<(SeatModes, SlabModes, SeatShapes)>,
    loading: Loading,
) -> TrackSystem<'a> {
    TrackSystem {
        track: &model.track,
        seats: parts.as_ref().map(|p| &p.0),
        slab: parts.as_ref().map(|p| SlabField {
            modes: &p.1,
            ca_stiffness: model.slab.ca_stiffness,
            ca_loss_factor: model.slab.ca_loss_factor,
            slab_loss_factor: model.slab.loss_factor,
            seat_shapes: Some(&p.2),
        }),
        loading,
    }
}

/// The rail and slab tables of each receiver.
fn receiver_tables<'a>(rstf: &'a Tables, sstf: &'a Tables) -> Vec<ReceiverTables<'a>> {
    rstf.tables
        .iter()
        .zip(&sstf.tables)
        .map(|(r, s)| ReceiverTables {
            rail: [&r[0], &r[1]],
            slab: s,
        })
        .collect()
}

fn read_tables(ctx: &Ctx<'_>) -> Result<(Tables, Tables), StageError> {
    let rstf = Tables::read(ctx.input_of(RSTF)?)?;
    let sstf = Tables::read(ctx.input_of(SSTF)?)?;
    if rstf.receivers != sstf.receivers {
        return Err(StageError::invalid(
            "track.rstf and track.sstf hold different receivers",
        ));
    }
    Ok((rstf, sstf))
}

/// `track.noise_transfer`.
pub struct TransferStage;

impl TypedStage for TransferStage {
    type Params = TransferParams;
    fn name(&self) -> &str {
        NOISE_TRANSFER
    }
    fn version(&self) -> u32 {
        // 2: K₀, K₁ from rnpipe_numerics::bessel_k (within 1e-14 of the Amos values);
        // 3: K₀, K₁ on the real and imaginary axes by real-argument methods (1e-15), the slab's
        // Legendre transforms in closed form (1e-14);
        // 4: the rail's lattice sums between seats Δ apart by powers of e^{±ipΔ} (rounding-level change);
        // 5: K₀, K₁ on the radiating branch (y ≥ 2) from a tabulated smooth factor times e^{−iy} (1e-15);
        // 6: the seats' phases e^{ipx_s} by powers (rounding-level change);
        // 7: the slab's seat matrix summed on its triangle (1e-10: the eigensolver's asymmetry);
        // 8: the seat systems assembled in place and solved by rnpipe_numerics::small_lu (rounding-level change).
        8
    }
    fn run(&self, ctx: &Ctx<'_>, p: TransferParams) -> Result<Payload, StageError> {
        transfer_tables(&p.waves_key(), &[(ctx, p.power)])
            .pop()
            .expect("one node in, one result out")
    }

    /// The receivers' nodes of one study share the track's waves: computed once for all of them
    /// ([`transfer_batch`]), each node's table the same, to the bit, as when built alone.
    fn run_batch(
        &self,
        items: Vec<(&Ctx<'_>, TransferParams)>,
    ) -> Vec<Result<Payload, StageError>> {
        // Nodes with the same parameters (the same track and grids) share one computation;
        // a failing node's error is its own (the runner runs a failed batch's nodes alone).
        let mut groups: Vec<Vec<usize>> = vec![];
        // The parameters without `power`, as the nodes' keys hold them.
        let shared: Vec<serde_json::Value> = items
            .iter()
            .map(|(c, _)| {
                let mut v = c.params.clone();
                if let Some(o) = v.as_object_mut() {
                    o.remove("power");
                }
                v
            })
            .collect();
        for i in 0..items.len() {
            match groups.iter_mut().find(|g| shared[g[0]] == shared[i]) {
                Some(members) => members.push(i),
                None => groups.push(vec![i]),
            }
        }
        let mut out: Vec<Option<Result<Payload, StageError>>> =
            (0..items.len()).map(|_| None).collect();
        for members in groups {
            let ctxs: Vec<(&Ctx<'_>, bool)> = members
                .iter()
                .map(|&i| (items[i].0, items[i].1.power))
                .collect();
            let results = transfer_tables(&items[members[0]].1.waves_key(), &ctxs);
            for (i, r) in members.into_iter().zip(results) {
                out[i] = Some(r);
            }
        }
        out.into_iter()
            .map(|r| r.expect("every node is in one group"))
            .collect()
    }
}

/// `track.noise_transfer` of the nodes `ctxs` (one receiver part each, or any number) and
/// `track.power_transfer` (the nodes flagged `true`), which share the parameters `p`: the
/// track's waves at every (loading, frequency node, β*) once, every node's receivers and the
/// power form evaluated on them. One result per node; if the shared computation fails, every
/// node gets its error.
fn transfer_tables(
    p: &TransferParams,
    ctxs: &[(&Ctx<'_>, bool)],
) -> Vec<Result<Payload, StageError>> {
    let all_fail = |e: StageError| -> Vec<Result<Payload, StageError>> {
        ctxs.iter()
            .map(|_| {
                Err(match &e {
                    StageError::Invalid(m) => StageError::Invalid(m.clone()),
                    StageError::Failed(m) => StageError::Failed(m.clone()),
                })
            })
            .collect()
    };
    let parts = match ctxs.first().map(|c| slab_parts(c.0, &p.model)) {
        Some(Ok(parts)) => parts,
        Some(Err(e)) => return all_fail(e),
        None => return vec![],
    };
    let gram = match ctxs.iter().find(|c| c.1) {
        Some(c) => match gram(c.0, &parts) {
            Ok(g) => Some(g),
            Err(e) => return all_fail(e),
        },
        None => None,
    };
    let receiver_nodes: Vec<&Ctx<'_>> = ctxs.iter().filter(|c| !c.1).map(|c| c.0).collect();
    let tables: Vec<(Tables, Tables)> =
        match receiver_nodes.iter().map(|c| read_tables(c)).collect() {
            Ok(t) => t,
            Err(e) => return all_fail(e),
        };
    // Every node's receivers, one after the other; node k owns recs[spans[k]..spans[k + 1]].
    let mut recs = vec![];
    let mut spans = vec![0];
    for (rstf, sstf) in &tables {
        recs.extend(receiver_tables(rstf, sstf));
        spans.push(recs.len());
    }
    let nodes = p.nodes();
    for c in ctxs {
        c.0.progress.set_total((2 * nodes.len()) as u64);
    }
    let mut h: TransferRows = [vec![], vec![]];
    let mut q: PowerRows = [vec![], vec![]];
    for (li, loading) in LOADINGS.iter().enumerate() {
        let sys = system(&p.model, &parts, *loading);
        let rows = nodes
            .par_iter()
            .map(|(_, f, _)| {
                let g = p.grid(*f);
                let betas: Vec<f64> = (0..g.len).map(|i| g.beta(i)).collect();
                let k0 = 2.0 * PI * f / p.air.c0;
                let reach = wave_reach(&recs, k0).max(if gram.is_some() { k0 } else { 0.0 });
                let waves = load_waves(&sys, *f, &betas, p.space_harmonics, reach);
                let fail = |e| StageError::invalid(format!("{e:?} at {f} Hz"));
                let v = transfer_of_waves(
                    &sys,
                    *f,
                    &betas,
                    &waves,
                    p.space_harmonics,
                    &recs,
                    p.rails,
                    p.air,
                )
                .map_err(fail)?;
                let power = match &gram {
                    Some(gr) => {
                        power_of_waves(&sys, *f, &betas, &waves, p.space_harmonics, gr, p.air)
                            .map_err(fail)?
                    }
                    None => vec![],
                };
                // [β][receiver] to [receiver][β].
                let rows: Vec<Vec<(C64, C64)>> = (0..recs.len())
                    .map(|r| v.iter().map(|row| row[r]).collect())
                    .collect();
                for c in ctxs {
                    c.0.progress.inc(1);
                }
                Ok((rows, power))
            })
            .collect::<Result<Vec<_>, StageError>>();
        match rows {
            Ok(rows) => {
                (h[li], q[li]) = rows.into_iter().unzip();
            }
            Err(e) => return all_fail(e),
        }
    }
    let mut receiver_payloads = tables
        .iter()
        .zip(spans.windows(2))
        .map(|((rstf, _), span)| transfer_payload(p, &nodes, rstf, &h, span[0]..span[1]));
    ctxs.iter()
        .map(|c| {
            Ok(if c.1 {
                power_payload(p, &nodes, &q)
            } else {
                receiver_payloads
                    .next()
                    .expect("one payload per receiver node")
            })
        })
        .collect()
}

/// The track's power `[loading][frequency node][β]`.
pub(crate) type PowerRows = [Vec<Vec<PowerParts>>; 2];

/// The power form, checked against the slab's lateral functions (any number without a slab).
pub(crate) fn gram(ctx: &Ctx<'_>, parts: &Option<SlabParts>) -> Result<PowerGram, StageError> {
    let g = read_gram(ctx.input(POWER_GRAM)?)?;
    let Some((_, modes, _)) = parts else {
        return Ok(g);
    };
    let functions = modes.order.across;
    if g.sources != 2 + functions {
        return Err(StageError::invalid(format!(
            "track.power_gram has {} slab functions, the track {functions}",
            g.sources - 2
        )));
    }
    Ok(g)
}

/// The `track.power_transfer` payload: Q `[loading][part][node, β]` on the frequency nodes and
/// β grids of `p` (rows `q` from the shared computation of the transfer tables).
pub(crate) fn power_payload(
    p: &TransferParams,
    nodes: &[(usize, f64, f64)],
    q: &PowerRows,
) -> Payload {
    let mut flat: Vec<f64> = vec![];
    for rows in q {
        for part in 0..3 {
            for row in rows {
                flat.extend(row.iter().map(|x| [x.rail, x.slab, x.track][part]));
            }
        }
    }
    let total = flat.len() / 6;
    let mut out = Payload::new();
    let n = nodes.len();
    let col = |k: usize| -> Vec<f64> { nodes.iter().map(|x| [x.0 as f64, x.1, x.2][k]).collect() };
    let counts: Vec<f64> = nodes
        .iter()
        .map(|(_, f, _)| p.grid(*f).len as f64)
        .collect();
    out.push_f64("band", &["node"], &[n], "", &col(0));
    out.push_f64("frequency_hz", &["node"], &[n], "Hz", &col(1));
    out.push_f64("weight_hz", &["node"], &[n], "Hz", &col(2));
    out.push_f64("beta_count", &["node"], &[n], "", &counts);
    out.push_f64(
        "power",
        &["loading", "part", "node_beta"],
        &[2, 3, total],
        "W m/s^2 per N^2 per m",
        &flat,
    );
    out
}

/// `(H_R, H_S)` as `[loading][frequency node][receiver][β]`.
type TransferRows = [Vec<Vec<Vec<(C64, C64)>>>; 2];

/// The `track.noise_transfer` payload of the receivers `range` of `h`, which are
/// `rstf.receivers`.
fn transfer_payload(
    p: &TransferParams,
    nodes: &[(usize, f64, f64)],
    rstf: &Tables,
    h: &TransferRows,
    range: std::ops::Range<usize>,
) -> Payload {
    let nr = range.len();
    let counts: Vec<f64> = nodes
        .iter()
        .map(|(_, f, _)| p.grid(*f).len as f64)
        .collect();
    let total: usize = counts.iter().map(|c| *c as usize).sum();
    let mut hr = Vec::with_capacity(2 * nr * total);
    let mut hs = Vec::with_capacity(2 * nr * total);
    for hl in h {
        for r in range.clone() {
            for row in hl {
                hr.extend(row[r].iter().map(|x| x.0));
                hs.extend(row[r].iter().map(|x| x.1));
            }
        }
    }
    let mut out = Payload::new();
    out.push_bincode("receivers", &rstf.receivers);
    let n = nodes.len();
    let col = |k: usize| -> Vec<f64> { nodes.iter().map(|x| [x.0 as f64, x.1, x.2][k]).collect() };
    out.push_f64("band", &["node"], &[n], "", &col(0));
    out.push_f64("frequency_hz", &["node"], &[n], "Hz", &col(1));
    out.push_f64("weight_hz", &["node"], &[n], "Hz", &col(2));
    out.push_f64("beta_count", &["node"], &[n], "", &counts);
    for (name, v) in [("h_rail", &hr), ("h_slab", &hs)] {
        out.push_c128(
            name,
            &["loading", "receiver", "node_beta"],
            &[2, nr, total],
            "Pa m/s per N",
            v,
        );
    }
    out
}

/// Parameters of `noise@v`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct NoiseParams {
    /// The transfer table's parameters (its β grid, bands, the track for the static line).
    pub transfer: TransferParams,
    /// Train speed c (m/s).
    pub speed_m_per_s: f64,
    /// Static wheel load P₀ (N): the k = 0 line of the symmetric case.
    pub static_wheel_load_n: f64,
    /// Passing times' lengths (m): the train's length and the group's extent.
    pub passby_lengths_m: [f64; 2],
    /// Relative tolerance of the static line's band integrals.
    pub static_rel_tol: f64,
    /// The point source each wheel is heard as.
    #[serde(default, skip_serializing_if = "WheelSource::is_monopole")]
    pub wheel_source: WheelSource,
}

/// Force combs `[set][loading]`.
pub(crate) type Combs = [[ForceComb; 2]; 2];

/// The force comb of set s, loading l from a `forces@v` artifact, and the sets' wheelset counts.
pub(crate) fn combs(forces: &Artifact) -> Result<(f64, Combs, [f64; 2]), StageError> {
    let (_, fq) = forces
        .payload
        .f64s("frequency_hz")
        .map_err(StageError::invalid)?;
    let f0 = fq
        .get(1)
        .copied()
        .ok_or_else(|| StageError::invalid("forces: one frequency"))?;
    let one = |name: &str, li: usize| -> Result<ForceComb, StageError> {
        let (shape, v) = forces.payload.c128s(name).map_err(StageError::invalid)?;
        // [loading][wheelset][harmonic].
        let [2, nw, nq] = shape[..] else {
            return Err(StageError::invalid(format!(
                "forces: {name} of shape {shape:?}"
            )));
        };
        let rows: Vec<Vec<C64>> = v
            .chunks_exact(nq.max(1))
            .skip(li * nw)
            .take(nw)
            .map(<[C64]>::to_vec)
            .collect();
        Ok(ForceComb::from_forces(f0, &rows))
    };
    let count = |name: &str| -> Result<f64, StageError> {
        Ok(forces.payload.c128s(name).map_err(StageError::invalid)?.0[1] as f64)
    };
    Ok((
        f0,
        [
            [one("forces_train", 0)?, one("forces_train", 1)?],
            [one("forces_group", 0)?, one("forces_group", 1)?],
        ],
        [count("forces_train")?, count("forces_group")?],
    ))
}

/// Linear interpolation of the wheel power (W per N²) on its log grid, clamped at the ends.
pub(crate) fn interp(fs: &[f64], v: &[f64], f: f64) -> f64 {
    if f <= fs[0] {
        return v[0];
    }
    let i = fs.partition_point(|x| *x < f);
    if i >= fs.len() {
        return v[fs.len() - 1];
    }
    let t = (f - fs[i - 1]) / (fs[i] - fs[i - 1]);
    v[i - 1] * (1.0 - t) + v[i] * t
}

/// `track.noise_transfer` as `noise@v` reads it: per table frequency (node) its band, Gauss
/// weight and β samples, and H's rail and slab parts `[loading][receiver][node, β]`.
/// How a transfer table (`track.noise_transfer`, `track.power_transfer`) samples its load
/// frequencies: node i's β samples are `offsets[i]..offsets[i + 1]` of a row.
pub(crate) struct SampleGrid {
    pub(crate) frequency_hz: Vec<f64>,
    pub(crate) band: Vec<usize>,
    pub(crate) weight_hz: Vec<f64>,
    pub(crate) offsets: Vec<usize>,
}

impl SampleGrid {
    /// Read the grid of `node`'s table, checked against the parameters it was built with.
    pub(crate) fn read(pl: &Payload, tp: &TransferParams, node: &str) -> Result<Self, StageError> {
        let (_, frequency_hz) = pl.f64s("frequency_hz").map_err(StageError::invalid)?;
        let (_, band) = pl.f64s("band").map_err(StageError::invalid)?;
        let (_, weight_hz) = pl.f64s("weight_hz").map_err(StageError::invalid)?;
        let (_, counts) = pl.f64s("beta_count").map_err(StageError::invalid)?;
        let mut offsets = vec![0usize];
        for (f, n) in frequency_hz.iter().zip(&counts) {
            if tp.grid(*f).len != *n as usize {
                return Err(StageError::invalid(format!(
                    "{node}: β grid differs from the parameters'"
                )));
            }
            offsets.push(offsets.last().unwrap() + *n as usize);
        }
        Ok(SampleGrid {
            frequency_hz,
            band: band.iter().map(|b| *b as usize).collect(),
            weight_hz,
            offsets,
        })
    }

    /// The samples of a row.
    pub(crate) fn total(&self) -> usize {
        *self.offsets.last().unwrap()
    }
}

struct TransferTable {
    receivers: Vec<ReceiverPoint>,
    grid: SampleGrid,
    h_rail: Vec<C64>,
    h_slab: Vec<C64>,
}

impl TransferTable {
    /// Read and check against the parameters the table was built with.
    fn read(a: &Artifact, tp: &TransferParams) -> Result<Self, StageError> {
        let pl = &a.payload;
        let receivers: Vec<ReceiverPoint> = pl.bincode("receivers").map_err(StageError::invalid)?;
        let grid = SampleGrid::read(pl, tp, "track.noise_transfer")?;
        let (shape, h_rail) = pl.c128s("h_rail").map_err(StageError::invalid)?;
        let (_, h_slab) = pl.c128s("h_slab").map_err(StageError::invalid)?;
        if grid.total() != shape[2] || shape[1] != receivers.len() {
            return Err(StageError::invalid(
                "track.noise_transfer: inconsistent table",
            ));
        }
        Ok(TransferTable {
            receivers,
            grid,
            h_rail,
            h_slab,
        })
    }

    /// Node i's samples of H's rail and slab parts for a loading and a receiver.
    fn samples(&self, loading: usize, receiver: usize, i: usize) -> (&[C64], &[C64]) {
        let offsets = &self.grid.offsets;
        let row = (loading * self.receivers.len() + receiver) * self.grid.total();
        let (a, b) = (row + offsets[i], row + offsets[i + 1]);
        (&self.h_rail[a..b], &self.h_slab[a..b])
    }
}

/// The inputs of `noise@v` besides the transfer table: the force combs and the wheel's power.
struct Sources {
    /// Fundamental of the combs (Hz).
    f0: f64,
    comb: Combs,
    /// Wheelsets of each pass-by set.
    wheelsets: [f64; 2],
    /// The wheel's power at the force harmonics.
    power: WheelPower,
}

impl Sources {
    fn read(ctx: &Ctx<'_>) -> Result<Self, StageError> {
        let key = |prefix: &str| {
            ctx.inputs
                .keys()
                .find(|k| k.starts_with(prefix))
                .cloned()
                .ok_or_else(|| StageError::invalid(format!("missing input {prefix}*")))
        };
        let (f0, comb, wheelsets) = combs(ctx.input(&key(PerSpeed::Forces.prefix())?)?)?;
        let power = WheelPower::read(ctx.input(&key(PerSpeed::WheelPower.prefix())?)?)?;
        let f_top = f0 * (comb[0][0].power.len().max(comb[1][0].power.len()) - 1) as f64;
        let reach = power.reach();
        if f_top > reach * (1.0 + 1e-9) {
            return Err(StageError::invalid(format!(
                "wheel.power reaches {reach} Hz, the force harmonics {f_top} Hz"
            )));
        }
        Ok(Sources {
            f0,
            comb,
            wheelsets,
            power,
        })
    }
}

/// `wheel.power@v`: W per N² `[loading][frequency]` at the force harmonics.
pub(crate) struct WheelPower {
    frequency_hz: Vec<f64>,
    power: Vec<f64>,
    /// The axial-type modes' part, `[loading][frequency]`.
    axial: Vec<f64>,
}

impl WheelPower {
    /// Read, checked for the arrays' shapes.
    pub(crate) fn read(a: &Artifact) -> Result<Self, StageError> {
        let (_, frequency_hz) = a
            .payload
            .f64s("frequency_hz")
            .map_err(StageError::invalid)?;
        let (_, power) = a.payload.f64s("power_w").map_err(StageError::invalid)?;
        let (_, by_type) = a
            .payload
            .f64s("power_by_type_w")
            .map_err(StageError::invalid)?;
        let n = frequency_hz.len();
        if n == 0 || power.len() != 2 * n || by_type.len() != 4 * n {
            return Err(StageError::invalid("wheel.power: inconsistent arrays"));
        }
        let axial = [0, 2]
            .iter()
            .flat_map(|c| by_type[c * n..(c + 1) * n].to_vec())
            .collect();
        Ok(WheelPower {
            frequency_hz,
            power,
            axial,
        })
    }

    /// (monopole, axle dipole) power per unit force² at f for loading `li`, as `source`
    /// radiates it.
    pub(crate) fn split(&self, source: WheelSource, loading: usize, f: f64) -> (f64, f64) {
        let n = self.frequency_hz.len();
        source.split(self.at(loading, f), || {
            interp(
                &self.frequency_hz,
                &self.axial[loading * n..(loading + 1) * n],
                f,
            )
        })
    }

    /// The highest frequency (Hz).
    pub(crate) fn reach(&self) -> f64 {
        self.frequency_hz.last().copied().unwrap_or(0.0)
    }

    /// The power per unit force² at f for loading `loading`.
    pub(crate) fn at(&self, loading: usize, f: f64) -> f64 {
        let n = self.frequency_hz.len();
        interp(
            &self.frequency_hz,
            &self.power[loading * n..(loading + 1) * n],
            f,
        )
    }
}

/// `noise@v`: the pass-by band energies at one receiver (or several), in three parts.
pub struct NoiseStage;

impl TypedStage for NoiseStage {
    type Params = NoiseParams;
    fn name(&self) -> &str {
        "noise"
    }
    fn version(&self) -> u32 {
        // 2: the static line's share stored (`static_line_pa2s`), left wheels optional;
        // 3: K₀, K₁ from rnpipe_numerics::bessel_k (within 1e-14 of the Amos values);
        // 4: K₀, K₁ on the real and imaginary axes by real-argument methods (1e-15); the wheel's
        // band integrals on panels mapped towards the Doppler edges (within their 1e-8);
        // 5: the wheel's band integrals read from noise.wheel_transfer (both wheels summed
        // before the strength multiplies them: rounding-level change);
        // 6: the static line's track waves with the rail's lattice sums between seats Δ apart by powers of e^{±ipΔ} (rounding-level change);
        // 7: K₀, K₁ on the radiating branch (y ≥ 2) from a tabulated smooth factor times e^{−iy} (1e-15);
        // 8: the static line's seat systems assembled in place and solved by rnpipe_numerics::small_lu (rounding-level change).
        8
    }
    fn run(&self, ctx: &Ctx<'_>, p: NoiseParams) -> Result<Payload, StageError> {
        let bands = p.transfer.bands();
        let src = Sources::read(ctx)?;
        let table = TransferTable::read(ctx.input_of(NOISE_TRANSFER)?, &p.transfer)?;
        let nodes = table.grid.frequency_hz.len();
        ctx.progress.set_total((nodes + bands.len() + 1) as u64);
        let mut energy = BandEnergies::zeros(table.receivers.len(), bands.len());
        let transfers = wheel_transfers(ctx, &p, &src, &table.receivers, bands.len())?;
        track_dynamic(ctx, &p, &src, &table, &mut energy);
        let static_part = static_line(ctx, &p, &src, &table.receivers, &mut energy)?;
        wheel(&p, &src, &transfers, bands.len(), &mut energy);
        ctx.progress.inc(1);
        if !energy.is_finite() {
            return Err(StageError::invalid("a band energy is not finite"));
        }
        Ok(noise_payload(
            &p,
            &table.receivers,
            &bands,
            &energy,
            &static_part,
        ))
    }
}

/// 1. The dynamic harmonics through the track, density form at each table frequency
///    ([`rnpipe_noise::passby::track_node_energies`]).
fn track_dynamic(
    ctx: &Ctx<'_>,
    p: &NoiseParams,
    src: &Sources,
    table: &TransferTable,
    energy: &mut BandEnergies,
) {
    let nr = table.receivers.len();
    // rows[node][set][loading][receiver] = [rail, slab, track].
    let rows: Vec<[[Vec<[f64; 3]>; 2]; 2]> = (0..table.grid.frequency_hz.len())
        .into_par_iter()
        .map(|i| {
            let f = table.grid.frequency_hz[i];
            let grid = p.transfer.grid(f);
            let out = std::array::from_fn(|s| {
                std::array::from_fn(|li| {
                    (0..nr)
                        .map(|r| {
                            let (h_rail, h_slab) = table.samples(li, r, i);
                            track_node_energies(
                                &src.comb[s][li],
                                p.speed_m_per_s,
                                f,
                                table.grid.weight_hz[i],
                                grid,
                                h_rail,
                                h_slab,
                            )
                        })
                        .collect()
                })
            });
            ctx.progress.inc(1);
            out
        })
        .collect();
    for (i, row) in rows.iter().enumerate() {
        let b = table.grid.band[i];
        for (s, by_loading) in row.iter().enumerate() {
            for (li, by_receiver) in by_loading.iter().enumerate() {
                for (r, parts) in by_receiver.iter().enumerate() {
                    for (q, e) in Source::TRACK.iter().zip(parts) {
                        energy.add(s, li, r, *q, b, *e);
                    }
                }
            }
        }
    }
}

/// 2. The static line (k = 0, symmetric case): `|p̂₀|² = S₀ |H(−ω/c, ω)|²/c²`, exact
///    ([`rnpipe_noise::passby::static_line_band`]). Returns its share of the track's energies.
fn static_line(
    ctx: &Ctx<'_>,
    p: &NoiseParams,
    src: &Sources,
    receivers: &[ReceiverPoint],
    energy: &mut BandEnergies,
) -> Result<StaticShares, StageError> {
    let tp = &p.transfer;
    let c = p.speed_m_per_s;
    let bands = tp.bands();
    let (nr, nb) = (receivers.len(), bands.len());
    let parts = slab_parts(ctx, &tp.model)?;
    let (rstf, sstf) = read_tables(ctx)?;
    if rstf.receivers != receivers {
        return Err(StageError::invalid(
            "track.noise_transfer and track.rstf hold different receivers",
        ));
    }
    let recs = receiver_tables(&rstf, &sstf);
    let sys = system(&tp.model, &parts, Loading::Symmetric);
    let f_top = bands.last().map(|b| b.upper_hz).unwrap_or(0.0);
    let breaks = static_breaks(c, tp.air.c0, tp.model.track.bay_length, f_top);
    let h = |f: f64| {
        let beta = -2.0 * PI * f / c;
        transfer(&sys, f, beta, tp.space_harmonics, &recs, tp.rails, tp.air)
            .map_err(|e| format!("{e:?} at {f} Hz (static line)"))
    };
    let statics: Vec<Vec<f64>> = bands
        .par_iter()
        .map(|band| {
            let e = static_line_band(h, nr, c, band, &breaks, p.static_rel_tol);
            ctx.progress.inc(1);
            e
        })
        .collect::<Result<_, String>>()
        .map_err(StageError::invalid)?;
    let p0 = p.static_wheel_load_n * p.static_wheel_load_n;
    let mut static_part = StaticShares::zeros(nr, nb);
    for (b, e) in statics.iter().enumerate() {
        for (s, n) in src.wheelsets.iter().enumerate() {
            for r in 0..nr {
                for (q, part) in Source::TRACK.into_iter().enumerate() {
                    static_part.set(s, r, part, b, n * p0 * e[r * 3 + q]);
                    energy.add(s, 0, r, part, b, n * p0 * e[r * 3 + q]);
                }
            }
        }
    }
    Ok(static_part)
}

/// 3. The wheel: each harmonic a moving monopole (Eqs. 11, 19), the comb exact: harmonic k's
///    unit-source band integrals (`noise.wheel_transfer@v/<r>`, one per receiver) times its
///    strength `|Q_k|²` from the force comb and the wheel's power.
fn wheel(
    p: &NoiseParams,
    src: &Sources,
    transfers: &[WheelTransfer],
    bands: usize,
    energy: &mut BandEnergies,
) {
    let air = p.transfer.air;
    let kmax = src.comb[0][0].power.len().max(src.comb[1][0].power.len());
    for k in 1..kmax {
        let fk = k as f64 * src.f0;
        let omega = 2.0 * PI * fk;
        let w = [0, 1].map(|li| src.power.split(p.wheel_source, li, fk));
        let s_k = |s: usize, li: usize| src.comb[s][li].power.get(k).copied().unwrap_or(0.0);
        for (r, t) in transfers.iter().enumerate() {
            let (monopole, dipole) = t.harmonic(k);
            for s in 0..2 {
                for (li, (w_mono, w_dip)) in w.iter().enumerate() {
                    let q = monopole_strength(s_k(s, li), *w_mono, omega, air.rho0, air.c0);
                    let d = dipole_strength(s_k(s, li), *w_dip, omega, air.rho0, air.c0);
                    for b in 0..bands {
                        let mut e = q * monopole[b];
                        if let Some(dip) = dipole {
                            e += d * dip[b];
                        }
                        energy.add(s, li, r, Source::Wheel, b, e);
                    }
                }
            }
        }
    }
}

/// The wheel's transfer of each receiver of the table, checked against the force comb.
fn wheel_transfers(
    ctx: &Ctx<'_>,
    p: &NoiseParams,
    src: &Sources,
    receivers: &[ReceiverPoint],
    bands: usize,
) -> Result<Vec<WheelTransfer>, StageError> {
    let highest = src.comb[0][0].power.len().max(src.comb[1][0].power.len()) - 1;
    receivers
        .iter()
        .map(|r| {
            let suffix = format!("/{}", r.name);
            let id = ctx
                .inputs
                .keys()
                .find(|id| id.starts_with(WHEEL_TRANSFER) && id.ends_with(&suffix))
                .ok_or_else(|| {
                    StageError::invalid(format!("missing input {WHEEL_TRANSFER}…{suffix}"))
                })?;
            WheelTransfer::read(ctx.input(id)?, src.f0, highest, bands, p.wheel_source)
        })
        .collect()
}

/// The artifact of `noise@v`.
fn noise_payload(
    p: &NoiseParams,
    receivers: &[ReceiverPoint],
    bands: &[Band],
    energy: &BandEnergies,
    static_part: &StaticShares,
) -> Payload {
    let nb = bands.len();
    let c = p.speed_m_per_s;
    let mut out = Payload::new();
    out.push_bincode("receivers", &receivers);
    let nominal: Vec<f64> = bands.iter().map(|b| b.nominal_hz).collect();
    let exact: Vec<f64> = bands.iter().map(|b| b.exact_hz).collect();
    out.push_f64("band_hz", &["band"], &[nb], "Hz", &nominal);
    out.push_f64("band_exact_hz", &["band"], &[nb], "Hz", &exact);
    let times: Vec<f64> = p.passby_lengths_m.iter().map(|l| l / c).collect();
    out.push_f64("passing_time_s", &["set"], &[2], "s", &times);
    out.push_f64("speed_m_per_s", &["scalar"], &[1], "m/s", &[c]);
    out.push_f64(
        "energy_pa2s",
        &["set", "loading", "receiver", "source", "band"],
        &energy.dims(),
        "Pa2 s",
        energy.values(),
    );
    out.push_f64(
        "static_line_pa2s",
        &["set", "receiver", "source", "band"],
        &static_part.dims(),
        "Pa2 s",
        static_part.values(),
    );
    out
}

/// Levels of one receiver at one speed, from a `noise@v` artifact.
#[derive(Clone, Debug, PartialEq)]
pub struct ReceiverLevels {
    /// Receiver.
    pub receiver: ReceiverPoint,
    /// Nominal band centres (Hz).
    pub bands_hz: Vec<f64>,
    /// A-weighted band levels L_Aeq,T (dB(A)) `[source][band]` for total, wheel, rail, slab.
    pub bands_dba: [Vec<f64>; 4],
    /// Overall L_Aeq,T (dB(A)): total, wheel, rail, slab.
    pub overall_dba: [f64; 4],
}

/// Names of [`ReceiverLevels`]' sources.
pub const LEVEL_SOURCES: [&str; 4] = ["total", "wheel", "rail", "slab"];

/// Levels of a `noise@v` artifact for pass-by set `set` (0 train, 1 group): both loadings added
/// in energy; total = wheel + track (rail and slab coherently).
pub fn levels(a: &Payload, set: usize) -> Result<Vec<ReceiverLevels>, StageError> {
    let receivers: Vec<ReceiverPoint> = a.bincode("receivers").map_err(StageError::invalid)?;
    let (_, bands) = a.f64s("band_hz").map_err(StageError::invalid)?;
    let (_, exact) = a.f64s("band_exact_hz").map_err(StageError::invalid)?;
    let (_, times) = a.f64s("passing_time_s").map_err(StageError::invalid)?;
    let (shape, e) = a.f64s("energy_pa2s").map_err(StageError::invalid)?;
    let (nr, nb) = match shape.as_slice() {
        [2, 2, nr, 4, nb] if *nr == receivers.len() && *nb == bands.len() => (*nr, *nb),
        _ => {
            return Err(StageError::invalid(format!(
                "noise@v: energy_pa2s of shape {shape:?}"
            )))
        }
    };
    let energy =
        BandEnergies::from_values(nr, nb, e).map_err(|e| StageError::invalid(e.to_string()))?;
    let t = times[set];
    Ok(receivers
        .iter()
        .enumerate()
        .map(|(r, rec)| {
            let l = energy.levels(set, r, &exact, t);
            ReceiverLevels {
                receiver: rec.clone(),
                bands_hz: bands.clone(),
                bands_dba: l.bands_dba,
                overall_dba: l.overall_dba,
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `levels` reads `energy_pa2s` in the layout `noise_payload` writes and gives the levels of
    /// the crate's table (Eqs. 30–31, tested there), with the set's passing time.
    #[test]
    fn levels_read_the_payload_as_written() {
        let rec = vec![
            ReceiverPoint {
                name: "a".into(),
                y_m: 7.5,
                z_m: 3.78,
            },
            ReceiverPoint {
                name: "b".into(),
                y_m: 25.0,
                z_m: 3.78,
            },
        ];
        let exact = [100.0, 1000.0, 4000.0];
        let mut e = BandEnergies::zeros(2, 3);
        for (i, (set, loading, r, q, b)) in [(0, 0, 0, 0, 0), (1, 1, 1, 3, 2), (1, 0, 1, 1, 1)]
            .into_iter()
            .enumerate()
        {
            e.add(set, loading, r, Source::ALL[q], b, 1e-8 * (i + 1) as f64);
        }
        let mut p = Payload::new();
        p.push_bincode("receivers", &rec);
        p.push_f64("band_hz", &["band"], &[3], "Hz", &exact);
        p.push_f64("band_exact_hz", &["band"], &[3], "Hz", &exact);
        p.push_f64("passing_time_s", &["set"], &[2], "s", &[2.0, 0.1]);
        let dims = e.dims();
        p.push_f64(
            "energy_pa2s",
            &["set", "loading", "receiver", "source", "band"],
            &dims,
            "Pa2 s",
            e.values(),
        );
        for (set, t) in [(0, 2.0), (1, 0.1)] {
            let l = levels(&p, set).unwrap();
            for (r, lr) in l.iter().enumerate() {
                let want = e.levels(set, r, &exact, t);
                assert_eq!(lr.receiver, rec[r]);
                assert_eq!(lr.bands_dba, want.bands_dba);
                assert_eq!(lr.overall_dba, want.overall_dba);
            }
        }
        // A table of another shape is an error, not a misread.
        let mut q = Payload::new();
        q.push_bincode("receivers", &rec);
        q.push_f64("band_hz", &["band"], &[3], "Hz", &exact);
        q.push_f64("band_exact_hz", &["band"], &[3], "Hz", &exact);
        q.push_f64("passing_time_s", &["set"], &[2], "s", &[2.0, 0.1]);
        q.push_f64(
            "energy_pa2s",
            &["set", "loading", "receiver", "source", "band"],
            &[2, 2, 1, 4, 3],
            "Pa2 s",
            &[0.0; 48],
        );
        assert!(levels(&q, 0).is_err());
    }
}
