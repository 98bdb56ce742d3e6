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
    harmonic_amplitudes, symmetric_antisymmetric, ContactFilter, RoughnessSource,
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
    /// N.
    pub bays_per_period: u32,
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

/// `forces@v`.
pub struct ForcesStage;
impl TypedStage for ForcesStage {
    type Params = ForcesParams;
    fn name(&self) -> &str {
        "forces"
    }
    fn version(&self) -> u32 {
        // 2: the wheel receptance through `wheelset_stages::receptances` (2π f rounded
        // differently: forces change by < 1e-12 relative).
        2
    }
    fn run(&self, ctx: &Ctx<'_>, p: ForcesParams) -> Result<Payload, StageError> {
        let inv = |e: String| StageError::Invalid(e);
        let track_id = ctx
            .inputs
            .keys()
            .find(|k| k.starts_with(super::ids::PerSpeed::TrackReceptance.prefix()))
            .cloned()
            .ok_or_else(|| inv("missing track.receptance input".into()))?;
        let ta = ctx.input(&track_id)?;
        let (_, xs) = ta
            .payload
            .f64s("x_prime_m")
            .map_err(|e| inv(e.to_string()))?;
        let (_, js) = ta.payload.f64s("j").map_err(|e| inv(e.to_string()))?;
        let (shape, q) = ta
            .payload
            .c128s("q_tilde")
            .map_err(|e| inv(e.to_string()))?;
        let model = super::wheelset_stages::input_model(ctx)?;
        let (nf, nx, nj) = (shape[1], shape[2], shape[3]);
        let j_max = (js.len() - 1) / 2;
        let per = nf * nx * nj;
        let coeffs = |li: usize| TrackCoefficients {
            bay_length_m: p.bay_length_m,
            x_primes_m: xs.clone(),
            j_max,
            data: q[li * per..(li + 1) * per].to_vec(),
        };
        let q_max = nf - 1;
        let nb = p.bays_per_period;
        let df = p.speed_m_per_s / p.bay_length_m / nb as f64;
        let sigma = sigma_for(q_max, nb).min((p.f_max_hz / df / nb as f64).ceil() as usize);
        // Wheel receptance at every load frequency: sym = α11 + α21, anti = α11 − α21.
        let spin = p.speed_m_per_s / p.running_radius_m;
        ctx.progress
            .set_total((q_max + 1 + 2 * GROUPS.len()) as u64);
        let freqs_w: Vec<f64> = (0..=q_max).map(|qq| qq as f64 * df).collect();
        // q = 0 is never used (no dynamic force at 0 Hz, where the free wheelset's receptance is
        // infinite): evaluate from q = 1.
        let mut w = vec![(C64::new(0.0, 0.0), C64::new(0.0, 0.0))];
        w.extend(
            super::wheelset_stages::receptances(&model, &freqs_w[1..], spin)?
                .into_iter()
                .map(|(a11, a21)| (a11 + a21, a11 - a21)),
        );
        ctx.progress.inc(q_max as u64 + 1);
        let wheels = [
            w.iter().map(|x| x.0).collect::<Vec<_>>(),
            w.iter().map(|x| x.1).collect::<Vec<_>>(),
        ];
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
        let mut solved: Vec<Vec<C64>> = vec![];
        for (gi, positions) in p.groups.iter().enumerate() {
            let g = group_name(gi);
            let mut data = vec![];
            for li in 0..2 {
                if positions.is_empty() {
                    continue;
                }
                let t = coeffs(li);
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
            out.push_c128(
                &format!("forces_{g}"),
                &["loading", "wheelset", "frequency"],
                &[2, positions.len(), nq],
                "N",
                &data,
            );
            solved.push(data);
            out.push_f64(
                &format!("positions_{g}"),
                &["wheelset"],
                &[positions.len()],
                "m",
                positions,
            );
        }
        // The whole train: lead (groups[2]) and block (groups[3]) repeated.
        let (lead, block) = (&p.groups[2], &p.groups[3]);
        let rows = |g: usize, li: usize| -> Vec<Vec<C64>> {
            let n = p.groups[g].len();
            (0..n)
                .map(|i| solved[g][(li * n + i) * nq..(li * n + i + 1) * nq].to_vec())
                .collect()
        };
        let mut train_pos: Vec<f64> = lead.clone();
        train_pos.extend(block.iter());
        train_pos.extend(p.train_rest.iter());
        let nt = train_pos.len();
        let mut train = Vec::with_capacity(2 * nt * nq);
        for li in 0..2 {
            let (l, b) = (rows(2, li), rows(3, li));
            let t = train_forces((lead, &l), (block, &b), &p.train_rest, period)
                .map_err(|e| inv(e.to_string()))?;
            train.extend(t.into_iter().flatten());
        }
        out.push_c128(
            "forces_train",
            &["loading", "wheelset", "frequency"],
            &[2, nt, nq],
            "N",
            &train,
        );
        out.push_f64("positions_train", &["wheelset"], &[nt], "m", &train_pos);
        // Roughness at the harmonics (Fig. 7), one rail, dB re 1 µm per harmonic.
        let wl: Vec<f64> = (1..=q_max).map(|k| period / k as f64).collect();
        out.push_f64("roughness_wavelength_m", &["harmonic"], &[q_max], "m", &wl);
        out.push_f64("roughness_raw_m", &["harmonic"], &[q_max], "m", &raw);
        out.push_f64(
            "roughness_filtered_m",
            &["harmonic"],
            &[q_max],
            "m",
            &filtered,
        );
        out.push_f64(
            "contact",
            &["quantity"],
            &[3],
            "a (m), C (m N^-2/3), receptance (m/N)",
            &[hz.a_m, hz.c, hz.receptance_m_per_n],
        );
        let bands: Vec<f64> = spectrum
            .wavelengths_m
            .iter()
            .map(|l| filter.db(*l))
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
        Ok(out)
    }
}
