//! Stage 3 nodes: `forces@<v>kmh`, the wheel/rail forces by the Fourier-series method for the
//! groups of wheelsets the study needs, both loading cases.
//!
//! Inputs: `track.receptance@<v>kmh` (the coefficients Q̃_j at the load frequencies Ω_q) and
//! `wheelset.model` (the rotating wheelset's receptance at the same frequencies, spin V/R).
//! Groups: `single` (one wheelset at x = 0, Fig. 11), `group` (the four wheelsets of two
//! adjacent bogies, `train.group_positions_m`, Figs. 12–13), `lead` (the leading bogie, the
//! first two of `train.wheelset_positions_m`), `block` (wheelsets 3–6) and the extra groups of
//! `[forces]`. `train` holds every wheelset of the train by the paper's strategy: 1–2 from
//! `lead`, 3–6 from `block`, each further wheelset k a time-shifted copy of block member
//! (k − 3) mod 4: a group shifted by Δ meets the same track and roughness Δ/c later, so
//! `F[q] → F[q] e^{i2πqΔ/(NL)}` exactly; only the interaction between the groups (15–17.5 m
//! apart) is left out. The symmetric case carries the parametric
//! excitation of the static loads; the antisymmetric case does not (equal and opposite loads do
//! not exist). Forces are stored for q = 0..=ΣN (`F[−q] = conj F[q]`).

use crate::runner::{Ctx, StageError, TypedStage};
use crate::store::Payload;
use num_complex::Complex64 as C64;
use rnpipe_interaction::fourier_series::{
    sigma_for, solve, train_forces, Problem, TrackCoefficients,
};
use rnpipe_interaction::hertz::{contact, ContactGeometry};
use rnpipe_interaction::roughness::{
    harmonic_amplitudes, symmetric_antisymmetric, BandSpectrum, ContactFilter, RoughnessSource,
};
use serde::{Deserialize, Serialize};

/// Groups of wheelsets solved together, in the order of [`ForcesParams::groups`] (then
/// `extra1`, `extra2`, … for `[forces] extra_groups_m`); `train` is assembled from `lead` and
/// `block`.
pub const GROUPS: [&str; 4] = ["single", "group", "lead", "block"];

/// Name of group i.
pub fn group_name(i: usize) -> String {
    GROUPS
        .get(i)
        .map(|s| s.to_string())
        .unwrap_or_else(|| format!("extra{}", i + 1 - GROUPS.len()))
}

/// Parameters of `forces@v`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ForcesParams {
    /// Train speed (m/s).
    pub speed_m_per_s: f64,
    /// Running radius (m): spin V/R.
    pub running_radius_m: f64,
    /// N of the track's coefficients (`track.receptance@v`).
    pub bays_per_period: u32,
    /// M: the comb refined M times (roughness period M N bays), the track's coefficients
    /// interpolated ([`TrackCoefficients::refine`]). Not serialised at 1, so that the paper's
    /// comb keeps its keys.
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub comb_refinement: u32,
    /// Bay length L (m).
    pub bay_length_m: f64,
    /// Static wheel load P₀ (N).
    pub static_wheel_load_n: f64,
    /// Hertz geometry.
    pub contact: ContactGeometry,
    /// The constant C of Eq. 9 if given (m N^-2/3); `None`: from the geometry.
    pub hertz_constant: Option<f64>,
    /// Roughness (1/3-octave bands, unfiltered).
    pub roughness: RoughnessSource,
    /// Phase seed.
    pub seed: u64,
    /// A user's contact filter table `(wavelength m, dB)`; `None`: Eq. 32 with the Hertz a.
    pub filter_table: Option<Vec<(f64, f64)>>,
    /// Positions of each group (m): single, group, lead, block, extras.
    pub groups: Vec<Vec<f64>>,
    /// The wheelsets of the train after the first six (m), by time shifts of `block`.
    pub train_rest: Vec<f64>,
    /// Highest force frequency (Hz).
    pub f_max_hz: f64,
}

fn one() -> u32 {
    1
}

fn is_one(m: &u32) -> bool {
    *m == 1
}

/// `forces@v`.
pub struct ForcesStage;
impl TypedStage for ForcesStage {
    type Params = ForcesParams;
    fn name(&self) -> &str {
        "forces"
    }
    fn version(&self) -> u32 {
        // 2: the wheel receptance through `wheelset::nodes::receptances` (2π f rounded
        // differently: forces change by < 1e-12 relative);
        // 3: the wheel receptance from each order's eigenvectors or Schur form (within 1e-9);
        // 4: supernodal LU, each family's values written into one shared pattern (2e-15).
        4
    }
    fn run(&self, ctx: &Ctx<'_>, p: ForcesParams) -> Result<Payload, StageError> {
        let inv = |e: String| StageError::Invalid(e);
        let track = TrackInput::read(ctx)?;
        let m = p.comb_refinement.max(1);
        let q_max = (track.nf - 1) * m as usize;
        let nb = p.bays_per_period * m;
        let df = p.speed_m_per_s / p.bay_length_m / nb as f64;
        let sigma = sigma_for(q_max, nb).min((p.f_max_hz / df / nb as f64).ceil() as usize);
        ctx.progress
            .set_total((q_max + 1 + 2 * GROUPS.len()) as u64);
        let wheels = wheel_receptances(ctx, &p, q_max, df)?;
        ctx.progress.inc(q_max as u64 + 1);
        let mut hz = contact(&p.contact, p.static_wheel_load_n);
        if let Some(c) = p.hertz_constant {
            hz = hz.with_constant(c, p.static_wheel_load_n);
        }
        let period = nb as f64 * p.bay_length_m;
        let filter = match &p.filter_table {
            Some(t) => ContactFilter::Table(t.clone()),
            None => ContactFilter::Eq32 { a_m: hz.a_m },
        };
        let spectrum = p.roughness.combined();
        let raw = harmonic_amplitudes(&spectrum, period, q_max, &ContactFilter::None);
        let filtered = harmonic_amplitudes(&spectrum, period, q_max, &filter);
        let (zs, za) = symmetric_antisymmetric(&filtered, p.seed);
        let rough = [zs, za];
        let mut out = Payload::new();
        let nq = sigma * nb as usize + 1;
        let freqs: Vec<f64> = (0..nq).map(|k| k as f64 * df).collect();
        out.push_f64("frequency_hz", &["frequency"], &[nq], "Hz", &freqs);
        // solved[group] = [loading][wheelset][frequency], flat.
        let mut solved: Vec<Vec<C64>> = vec![];
        for (gi, positions) in p.groups.iter().enumerate() {
            let g = group_name(gi);
            let mut data = vec![];
            for li in 0..2 {
                if positions.is_empty() {
                    continue;
                }
                let t = track.coefficients(&p, li).refine(m);
                let f = solve(&Problem {
                    track: &t,
                    bays_per_period: nb,
                    wheel: &wheels[li],
                    contact_receptance: hz.receptance_m_per_n,
                    positions_m: positions,
                    roughness: &rough[li],
                    static_load_n: if li == 0 { p.static_wheel_load_n } else { 0.0 },
                    sigma_max: sigma,
                })
                .map_err(|e| inv(format!("group {g}: {e}")))?;
                for l in 0..positions.len() {
                    data.extend_from_slice(&f.forces[l][f.q_offset..f.q_offset + nq]);
                }
                ctx.progress.inc(1);
            }
            push_forces(&mut out, &g, positions, nq, &data);
            solved.push(data);
        }
        let (train_pos, train) = whole_train(&p, &solved, nq, period)?;
        push_forces(&mut out, "train", &train_pos, nq, &train);
        let roughness = Roughness {
            spectrum: &spectrum,
            filter: &filter,
            raw: &raw,
            filtered: &filtered,
        };
        push_roughness(
            &mut out,
            &roughness,
            period,
            [hz.a_m, hz.c, hz.receptance_m_per_n],
        );
        Ok(out)
    }
}

/// `track.receptance@v` as `forces@v` reads it.
struct TrackInput {
    x_primes_m: Vec<f64>,
    j_max: usize,
    /// Load frequencies q = 0..nf.
    nf: usize,
    /// `Q̃_j(x', Ω_q)` `[loading][q][x'][j]`.
    q: Vec<C64>,
}

impl TrackInput {
    fn read(ctx: &Ctx<'_>) -> Result<Self, StageError> {
        let inv = |e: String| StageError::Invalid(e);
        let track_id = ctx
            .inputs
            .keys()
            .find(|k| k.starts_with(crate::study::ids::PerSpeed::TrackReceptance.prefix()))
            .cloned()
            .ok_or_else(|| inv("missing track.receptance input".into()))?;
        let ta = ctx.input(&track_id)?;
        let (_, x_primes_m) = ta
            .payload
            .f64s("x_prime_m")
            .map_err(|e| inv(e.to_string()))?;
        let (_, js) = ta.payload.f64s("j").map_err(|e| inv(e.to_string()))?;
        let (shape, q) = ta
            .payload
            .c128s("q_tilde")
            .map_err(|e| inv(e.to_string()))?;
        if shape.len() != 4 || js.is_empty() || shape[0] < 2 {
            return Err(inv(format!("track.receptance: q_tilde of shape {shape:?}")));
        }
        Ok(TrackInput {
            x_primes_m,
            j_max: (js.len() - 1) / 2,
            nf: shape[1],
            q,
        })
    }

    /// The coefficients of loading `li`.
    fn coefficients(&self, p: &ForcesParams, li: usize) -> TrackCoefficients {
        let per = self.nf * self.x_primes_m.len() * (2 * self.j_max + 1);
        TrackCoefficients {
            bay_length_m: p.bay_length_m,
            x_primes_m: self.x_primes_m.clone(),
            j_max: self.j_max,
            data: self.q[li * per..(li + 1) * per].to_vec(),
        }
    }
}

/// The rotating wheelset's receptance along the force at every load frequency, `[sym, anti]`:
/// `α11 + α21`, `α11 − α21`. q = 0 is never used (no dynamic force at 0 Hz, where the free
/// wheelset's receptance is infinite) and left zero.
fn wheel_receptances(
    ctx: &Ctx<'_>,
    p: &ForcesParams,
    q_max: usize,
    df: f64,
) -> Result<[Vec<C64>; 2], StageError> {
    let model = crate::study::wheelset::nodes::input_model(ctx)?;
    let spin = p.speed_m_per_s / p.running_radius_m;
    let freqs_w: Vec<f64> = (0..=q_max).map(|qq| qq as f64 * df).collect();
    let mut w = vec![(C64::new(0.0, 0.0), C64::new(0.0, 0.0))];
    w.extend(
        crate::study::wheelset::nodes::receptances(
            &rnpipe_wheelset::spinning::SpinningWheelset::new(&model, spin),
            &freqs_w[1..],
        )?
        .into_iter()
        .map(|(a11, a21)| (a11 + a21, a11 - a21)),
    );
    Ok([
        w.iter().map(|x| x.0).collect(),
        w.iter().map(|x| x.1).collect(),
    ])
}

/// The whole train from the lead (groups[2]) and block (groups[3]) solutions
/// ([`train_forces`]): its positions and `[loading][wheelset][frequency]` forces.
fn whole_train(
    p: &ForcesParams,
    solved: &[Vec<C64>],
    nq: usize,
    period: f64,
) -> Result<(Vec<f64>, Vec<C64>), StageError> {
    let (lead, block) = (&p.groups[2], &p.groups[3]);
    let rows = |g: usize, li: usize| -> Vec<Vec<C64>> {
        let n = p.groups[g].len();
        (0..n)
            .map(|i| solved[g][(li * n + i) * nq..(li * n + i + 1) * nq].to_vec())
            .collect()
    };
    let mut positions: Vec<f64> = lead.clone();
    positions.extend(block.iter());
    positions.extend(p.train_rest.iter());
    let mut train = Vec::with_capacity(2 * positions.len() * nq);
    for li in 0..2 {
        let (l, b) = (rows(2, li), rows(3, li));
        let t = train_forces((lead, &l), (block, &b), &p.train_rest, period)
            .map_err(|e| StageError::Invalid(e.to_string()))?;
        train.extend(t.into_iter().flatten());
    }
    Ok((positions, train))
}

/// `forces_<group>` `[loading][wheelset][frequency]` and `positions_<group>`.
fn push_forces(out: &mut Payload, group: &str, positions: &[f64], nq: usize, forces: &[C64]) {
    out.push_c128(
        &format!("forces_{group}"),
        &["loading", "wheelset", "frequency"],
        &[2, positions.len(), nq],
        "N",
        forces,
    );
    out.push_f64(
        &format!("positions_{group}"),
        &["wheelset"],
        &[positions.len()],
        "m",
        positions,
    );
}

/// The roughness of one speed: the bands, the contact filter, and the amplitudes at the
/// harmonics before and after the filter.
struct Roughness<'a> {
    spectrum: &'a BandSpectrum,
    filter: &'a ContactFilter,
    raw: &'a [f64],
    filtered: &'a [f64],
}

/// The roughness at the harmonics (Fig. 7: one rail, raw and filtered), the contact (a, C and
/// its receptance), and the bands with the contact filter.
fn push_roughness(out: &mut Payload, r: &Roughness<'_>, period: f64, contact: [f64; 3]) {
    let q_max = r.raw.len();
    let wl: Vec<f64> = (1..=q_max).map(|k| period / k as f64).collect();
    out.push_f64("roughness_wavelength_m", &["harmonic"], &[q_max], "m", &wl);
    out.push_f64("roughness_raw_m", &["harmonic"], &[q_max], "m", r.raw);
    out.push_f64(
        "roughness_filtered_m",
        &["harmonic"],
        &[q_max],
        "m",
        r.filtered,
    );
    out.push_f64(
        "contact",
        &["quantity"],
        &[3],
        "a (m), C (m N^-2/3), receptance (m/N)",
        &contact,
    );
    let spectrum = r.spectrum;
    let bands: Vec<f64> = spectrum
        .wavelengths_m
        .iter()
        .map(|l| r.filter.db(*l))
        .collect();
    out.push_f64(
        "roughness_band_wavelength_m",
        &["band"],
        &[bands.len()],
        "m",
        &spectrum.wavelengths_m,
    );
    out.push_f64(
        "roughness_band_db",
        &["band"],
        &[bands.len()],
        "dB re 1 um",
        &spectrum.levels_db,
    );
    out.push_f64("contact_filter_db", &["band"], &[bands.len()], "dB", &bands);
}
