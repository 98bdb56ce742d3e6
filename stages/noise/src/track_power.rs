//! The track's radiated sound power under the moving loads: the power counterpart of
//! [`crate::track_field`], for the source powers of noise mapping (CNOSSOS-EU's `L_W,TR`).
//!
//! A unit force `e^{iΩt}` moving at speed c on rail 1 gives, at spectral frequency f, the waves
//! `β_j = β* − 2πj/L` of the Floquet solution (`β* = (Ω − ω)/c`) with rail velocities `μ_j`
//! (rail 0, the loaded rail; rail 1 moves with `± μ_j` by the loading's symmetry) and slab
//! coefficients `λ_jm` (per unit speed, as in [`crate::track_field`]). Waves of different β_j
//! are orthogonal over a bay, so the power per unit length of track is the sum of each wave's
//! ([`rnpipe_radiation::track_power`]):
//!
//! `Q(β*, ω) = ωρ₀ Σ_{|β_j| < k₀} a_jᴴ M(γ_j) a_j`,  `a_j = (μ_j, ±μ_j, λ_j0, λ_j1, …)`,
//! `γ_j = √(k₀² − β_j²)`,
//!
//! in the same normalisation as `|H|²`: a pass-by's energy radiated per unit length of track in
//! a band is [`crate::passby::dynamic_spectrum`] of Q (and the static line's `Q(−ω/c, ω)/c²`)
//! integrated as the receivers' `|H|²` is. A train at speed c radiates that energy per metre it
//! travels, so its sound power is c times it. Both rails radiate (the source power of the whole
//! track), whichever rails the receivers hear.

use num_complex::Complex64 as C64;
use rnpipe_radiation::track_power::{PowerGram, PowerParts};
use rnpipe_radiation::transfer::OutOfRange;
use rnpipe_track::spectra::{TrackSystem, VelocityHarmonics};
use std::f64::consts::PI;

use crate::passby::{band_energies, dynamic_spectrum, BetaGrid, ForceComb};
use crate::track_field::{load_waves, Air};
use rnpipe_numerics::bands::Band;

/// `Q(β*, ω)` of the module docs for every load wavenumber of `betas` at frequency `f` (Hz), per
/// unit force at unit speed, split into the rails' part, the slab's and the track's (both, with
/// their cross terms). `j_max`: the space harmonics kept (stage 2's J).
pub fn power_batch(
    sys: &TrackSystem<'_>,
    f: f64,
    betas: &[f64],
    j_max: usize,
    gram: &PowerGram,
    air: Air,
) -> Result<Vec<PowerParts>, OutOfRange> {
    let k0 = 2.0 * PI * f / air.c0;
    let waves = load_waves(sys, f, betas, j_max, k0);
    power_of_waves(sys, f, betas, &waves, j_max, gram, air)
}

/// [`power_batch`] from the waves of [`load_waves`] (which must reach k₀ at least): the same,
/// to the bit, whatever reach they were computed with, so that they can be shared with the
/// receivers' tables.
pub fn power_of_waves(
    sys: &TrackSystem<'_>,
    f: f64,
    betas: &[f64],
    waves: &[VelocityHarmonics],
    j_max: usize,
    gram: &PowerGram,
    air: Air,
) -> Result<Vec<PowerParts>, OutOfRange> {
    let omega = 2.0 * PI * f;
    let k0 = omega / air.c0;
    let sign = sys.loading.sign();
    let l = sys.track.bay_length;
    let scale = omega * air.rho0;
    let mut a = vec![C64::new(0.0, 0.0); gram.sources];
    waves
        .iter()
        .zip(betas)
        .map(|(h, &beta)| {
            let mut out = PowerParts::default();
            for (jj, mu) in h.rail.iter().enumerate() {
                let bj = beta - 2.0 * PI * (jj as f64 - j_max as f64) / l;
                if bj.abs() >= k0 {
                    continue;
                }
                a.fill(C64::new(0.0, 0.0));
                a[0] = *mu;
                a[1] = sign * mu;
                if let Some(lam) = h.slab.get(jj) {
                    for (o, v) in a[2..].iter_mut().zip(lam) {
                        *o = *v;
                    }
                }
                let q = gram.forms((k0 * k0 - bj * bj).sqrt(), &a)?;
                out.rail += scale * q.rail;
                out.slab += scale * q.slab;
                out.track += scale * q.track;
            }
            Ok(out)
        })
        .collect()
}

/// The energy per unit length of track (J/m) a pass-by radiates from one table frequency f
/// (Gauss weight `weight_hz`): `2 w_f` [`dynamic_spectrum`] of the samples `q[i]` of
/// [`power_batch`] at `grid.beta(i)`, for the rails, the slab and the track.
pub fn node_energies(
    comb: &ForceComb,
    speed: f64,
    f: f64,
    weight_hz: f64,
    grid: BetaGrid,
    q: &[PowerParts],
) -> [f64; 3] {
    let parts: [Vec<f64>; 3] = [
        q.iter().map(|x| x.rail).collect(),
        q.iter().map(|x| x.slab).collect(),
        q.iter().map(|x| x.track).collect(),
    ];
    parts.map(|v| 2.0 * weight_hz * dynamic_spectrum(comb, speed, f, grid, &v))
}

/// The static line's energy per unit length of track (J/m) in `band` per unit `S₀`:
/// `2∫_band Q(−ω/c, ω)/c² df` for the rails, the slab and the track, integrated adaptively
/// between `breaks` ([`band_energies`]); `q(f)` evaluates Q at β* = −ω/c. Its first error stops
/// the integral and is returned.
pub fn static_band<E>(
    q: impl Fn(f64) -> Result<PowerParts, E>,
    speed: f64,
    band: &Band,
    breaks: &[f64],
    rel_tol: f64,
) -> Result<[f64; 3], E> {
    let failure = std::sync::Mutex::new(None);
    let e = band_energies(
        |f| match q(f) {
            Ok(p) => [p.rail, p.slab, p.track]
                .map(|x| x / (speed * speed))
                .to_vec(),
            Err(e) => {
                let mut first = failure.lock().unwrap_or_else(|p| p.into_inner());
                first.get_or_insert(e);
                vec![0.0; 3]
            }
        },
        3,
        band,
        breaks,
        rel_tol,
    );
    match failure.into_inner().unwrap_or_else(|p| p.into_inner()) {
        Some(err) => Err(err),
        None => Ok([e[0], e[1], e[2]]),
    }
}
