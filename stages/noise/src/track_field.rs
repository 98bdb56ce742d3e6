//! Track pressure per unit moving force (Eqs. 27–28), the part that does not depend on speed.
//!
//! A force `P e^{iΩt}` moving at speed c on rail 1 (at x₀ at t = 0) gives, at spectral frequency
//! f, the rail and slab velocity spectra of Eqs. 25 and 28 with `β* = (Ω − 2πf)/c`, and the
//! pressure `p̂ = [Σ_j μ_j RSTF(f, −β_j) + Σ_j Σ_m λ_jm SSTF_m(f, −β_j)] e^{−iβ*x₀} P`,
//! `β_j = β* − 2πj/L`. The coefficients are `μ_j = (iω/c) A_j(β*, ω)` and likewise λ (stage 2,
//! [`rnpipe_track::spectra`]): the displacement harmonics A_j of the Floquet solution depend on
//! (β*, ω) only. So
//!
//! `p̂ = H(β*, ω) e^{−iβ*x₀} P / c`,  `H = Σ_j iωA_j RSTF(f, −β_j) + Σ_j Σ_m iωΛ_jm SSTF_m(f, −β_j)`
//!
//! with H independent of c: one table of H over (f, β) serves every speed
//! ([`crate::passby`] integrates it against the force spectrum of each speed). H is split into
//! its rail part `H_R` and slab part `H_S` (contributions, and their coherent sum, Eq. 30).
//!
//! Assumptions as the paper's: only the vertical rail motion radiates (one shape function, the
//! Timoshenko rail's section translating); rail waves are the loaded rail's (rail 1, the right
//! rail, nearest the receivers) unless [`RailSide::Both`] adds the other rail's (its velocity is
//! ± rail 1's by the loading's symmetry); the whole slab radiates. Waves whose `|β_j|` lies
//! beyond the tables' evanescent end are left out (their field at the receiver is below
//! `e^{−κ_max r}`).

use num_complex::Complex64 as C64;
use rnpipe_radiation::bem2p5d;
use rnpipe_radiation::transfer::{KappaTable, OutOfRange};
use rnpipe_track::spectra::{velocity_harmonics_batch, TrackSystem, VelocityHarmonics};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Which rails radiate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RailSide {
    /// The right (loaded, near) rail only, as the paper.
    Right,
    /// Both rails (the left rail's velocity is `± ` the right's for symmetric/antisymmetric
    /// loading).
    Both,
}

/// A receiver's transfer tables: the rail's (right, left) and the slab's per lateral function.
#[derive(Clone, Copy, Debug)]
pub struct ReceiverTables<'a> {
    /// `RSTF` of the right rail and of the left rail.
    pub rail: [&'a KappaTable; 2],
    /// `SSTF_m`, m over the slab's lateral functions.
    pub slab: &'a [KappaTable],
}

/// Air.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Air {
    /// Density ρ₀ (kg/m³).
    pub rho0: f64,
    /// Sound speed c₀ (m/s).
    pub c0: f64,
}

/// `(H_R, H_S)` at each receiver for the load wavenumber β* = `beta` at frequency `f` (Hz), per
/// unit force, with `p̂ = H e^{−iβ*x₀} P / c` (see the module docs). `j_max`: the space
/// harmonics kept (stage 2's J).
pub fn transfer(
    sys: &TrackSystem<'_>,
    f: f64,
    beta: f64,
    j_max: usize,
    receivers: &[ReceiverTables<'_>],
    side: RailSide,
    air: Air,
) -> Result<Vec<(C64, C64)>, OutOfRange> {
    let mut h = transfer_batch(sys, f, &[beta], j_max, receivers, side, air)?;
    Ok(h.pop().expect("one β in, one row out"))
}

/// [`transfer`] for every load wavenumber of `betas` at one frequency, `[β][receiver]`: the
/// track's waves come from one [`load_waves`], which shares the slab's modal sums, and serve
/// every receiver ([`transfer_of_waves`]).
pub fn transfer_batch(
    sys: &TrackSystem<'_>,
    f: f64,
    betas: &[f64],
    j_max: usize,
    receivers: &[ReceiverTables<'_>],
    side: RailSide,
    air: Air,
) -> Result<Vec<Vec<(C64, C64)>>, OutOfRange> {
    let k0 = 2.0 * PI * f / air.c0;
    let waves = load_waves(sys, f, betas, j_max, wave_reach(receivers, k0));
    transfer_of_waves(sys, f, betas, &waves, j_max, receivers, side, air)
}

/// The largest `|β_j|` any of `receivers` hears at `k₀`: `√(k₀² + κ_max²)` of the farthest
/// reaching table (beyond, the tables give zero).
pub fn wave_reach(receivers: &[ReceiverTables<'_>], k0: f64) -> f64 {
    receivers
        .iter()
        .map(|r| receiver_reach(r, k0))
        .fold(0.0, f64::max)
}

fn receiver_reach(r: &ReceiverTables<'_>, k0: f64) -> f64 {
    let reach = r
        .rail
        .iter()
        .copied()
        .chain(r.slab.iter())
        .map(|t| t.grid.kappa_max())
        .fold(0.0, f64::max);
    (k0 * k0 + reach * reach).sqrt()
}

/// The track's waves under a unit force moving at unit speed, for every load wavenumber of
/// `betas` at spectral frequency f: `velocity_harmonics_batch` at load frequencies `ω + β*`,
/// with the slab's coefficients for the space harmonics `|β_j| ≤ reach` (the rail's for all).
/// The waves kept do not depend on `reach` (each harmonic's coefficients are its own sums), so
/// consumers with different reaches can share one call.
pub fn load_waves(
    sys: &TrackSystem<'_>,
    f: f64,
    betas: &[f64],
    j_max: usize,
    reach: f64,
) -> Vec<VelocityHarmonics> {
    let omega = 2.0 * PI * f;
    let loads: Vec<f64> = betas.iter().map(|b| omega + b).collect();
    velocity_harmonics_batch(sys, 1.0, &loads, f, j_max, &|b| b.abs() <= reach)
}

/// `(H_R, H_S)` `[β][receiver]` from the waves of [`load_waves`] (which must reach
/// [`wave_reach`]). Each receiver sums the waves inside its own tables' reach, so its values
/// are the same, to the bit, whichever receivers are computed with it.
#[allow(clippy::too_many_arguments)]
pub fn transfer_of_waves(
    sys: &TrackSystem<'_>,
    f: f64,
    betas: &[f64],
    waves: &[VelocityHarmonics],
    j_max: usize,
    receivers: &[ReceiverTables<'_>],
    side: RailSide,
    air: Air,
) -> Result<Vec<Vec<(C64, C64)>>, OutOfRange> {
    let omega = 2.0 * PI * f;
    // Speed 1 m/s: Ω − ω = β, and μ = iωA, λ = iωΛ.
    let k0 = omega / air.c0;
    let beta_reaches: Vec<f64> = receivers.iter().map(|r| receiver_reach(r, k0)).collect();
    let beta_reach = beta_reaches.iter().copied().fold(0.0, f64::max);
    let sign = match side {
        RailSide::Right => 0.0,
        RailSide::Both => sys.loading.sign(),
    };
    let l = sys.track.bay_length;
    waves
        .iter()
        .zip(betas)
        .map(|(h, &beta)| {
            let mut out = vec![(C64::new(0.0, 0.0), C64::new(0.0, 0.0)); receivers.len()];
            for (jj, mu) in h.rail.iter().enumerate() {
                let bj = beta - 2.0 * PI * (jj as f64 - j_max as f64) / l;
                if bj.abs() > beta_reach {
                    continue;
                }
                // p̃ = iωρ₀ Z(κ(f, −β_j)); the tables of a receiver share κ's stencil and factors.
                let kappa = bem2p5d::kappa(-bj, k0);
                let iwr = C64::new(0.0, omega * air.rho0);
                for ((o, rt), reach) in out.iter_mut().zip(receivers).zip(&beta_reaches) {
                    if bj.abs() > *reach {
                        continue;
                    }
                    let mut point = None;
                    let mut z = rt.rail[0].eval_with(kappa, &mut point)?;
                    if sign != 0.0 {
                        z += sign * rt.rail[1].eval_with(kappa, &mut point)?;
                    }
                    o.0 += mu * iwr * z;
                    if let Some(lam) = h.slab.get(jj) {
                        let mut zs = C64::new(0.0, 0.0);
                        for (lm, t) in lam.iter().zip(rt.slab) {
                            zs += lm * t.eval_with(kappa, &mut point)?;
                        }
                        o.1 += iwr * zs;
                    }
                }
            }
            Ok(out)
        })
        .collect()
}

/// The largest load wavenumber |β*| kept at frequency f: `max(β_min, factor · k_b)`, k_b the
/// free bending wavenumber `(m'ω²/EI)^{1/4}` of the rail. Beyond a few k_b the rail's response
/// falls like `β^{−4}` (energy `β^{−8}`): `tests` check the levels do not move when it doubles.
pub fn beta_cut(
    f: f64,
    mass_per_length: f64,
    bending_stiffness: f64,
    beta_min: f64,
    factor: f64,
) -> f64 {
    let omega = 2.0 * PI * f;
    let kb = (mass_per_length * omega * omega / bending_stiffness).powf(0.25);
    beta_min.max(factor * kb)
}
