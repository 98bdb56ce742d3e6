//! `noise.wheel_transfer@<v>kmh/<r>`: the wheel's transfer to one receiver, per unit source.
//!
//! For each force harmonic `Ω_k = 2π k f₀`, k = 1..=harmonics, and each 1/3-octave band, the
//! band energy `2∫_band |WSTF(f, Ω_k)|² df` of a unit monopole at the wheel centre moving at the
//! train's speed (Eq. 19 with its ground image, the left wheel's mirror image added in energy;
//! [`rnpipe_noise::passby::wheel_pair_band_integrals`]), and of a unit axle dipole when the
//! study hears the wheel as a monopole and a dipole. `noise@v` multiplies these by each
//! harmonic's source strength `|Q_k|² = S_k W(Ω_k) 8πc₀/ρ₀Ω_k²` (Eq. 11).
//!
//! The integrals depend on the speed, the receiver and the wheel's position only, not on the
//! forces or the wheel's power: a changed pad, roughness, wheel or track reuses them. They
//! change over tens of harmonics (the comb's spacing is a fraction of a hertz), so harmonics are
//! integrated where interpolation from their neighbours would miss `noise.harmonic_tolerance`
//! in some band and interpolated elsewhere ([`rnpipe_numerics::sampling`]): 13–32 % of them on
//! the default grid.

use crate::runner::{Ctx, StageError, TypedStage};
use crate::store::{Artifact, Payload};
use crate::study::noise::config::WheelSource;
use rayon::prelude::*;
use rnpipe_noise::passby::{wheel_pair_band_integrals, WheelPole};
use rnpipe_noise::track_field::Air;
use rnpipe_numerics::bands::{bands_between, Band};
use rnpipe_numerics::sampling::{relative_per_component, sample_uniform_grid, Sampling};
use rnpipe_radiation::moving_source::MovingSource;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::sync::atomic::{AtomicU64, Ordering};

/// Id prefix of the wheel's transfer (`noise.wheel_transfer@<v>kmh/<receiver>`).
pub const WHEEL_TRANSFER: &str = crate::study::ids::PerSpeed::WheelTransfer.prefix();

/// Parameters of `noise.wheel_transfer@v/<r>`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct WheelTransferParams {
    /// Train speed c (m/s).
    pub speed_m_per_s: f64,
    /// The force harmonics' spacing f₀ (Hz), as `forces@v` and `wheel.power@v` have it.
    pub harmonic_spacing_hz: f64,
    /// The highest harmonic k.
    pub harmonics: usize,
    /// Band range (Hz): the bands with nominal frequencies in it.
    pub f_min_hz: f64,
    /// Upper nominal band frequency (Hz).
    pub f_max_hz: f64,
    /// The receiver (y, z) (m): lateral position and height above the slab surface.
    pub receiver_m: [f64; 2],
    /// The wheel's source point (y, z) (m): the right wheel's centre.
    pub wheel_source_m: [f64; 2],
    /// Add the left wheels (their sources mirrored to −y, in energy).
    pub left_wheels: bool,
    /// Rigid ground under the wheel's source (Eq. 19) or free field.
    pub ground: bool,
    /// Air.
    pub air: Air,
    /// The point source each wheel is heard as: the monopole's integrals, and the dipole's for
    /// the monopole + dipole source.
    #[serde(default, skip_serializing_if = "WheelSource::is_monopole")]
    pub wheel_source: WheelSource,
    /// Harmonics are integrated where interpolation from their neighbours would miss this in
    /// some band, relative to the band's energy ([`rnpipe_numerics::sampling`]); 0: all.
    pub interpolation_tolerance: f64,
}

impl WheelTransferParams {
    fn poles(&self) -> &'static [WheelPole] {
        match self.wheel_source {
            WheelSource::Monopole => &[WheelPole::Monopole],
            WheelSource::MonopoleDipole => &[WheelPole::Monopole, WheelPole::DipoleY],
        }
    }

    /// The right wheel's source at t = 0.
    fn source(&self) -> MovingSource {
        MovingSource {
            speed: self.speed_m_per_s,
            start: [0.0, self.wheel_source_m[0], self.wheel_source_m[1]],
            ground: self.ground,
            rho0: self.air.rho0,
            c0: self.air.c0,
        }
    }

    /// Every harmonic's band integrals, `[k − 1][pole][band]`: integrated where sixth-order
    /// interpolation in k from the neighbours would miss the tolerance in some band (each band
    /// against its own energy; bands below [`ENERGY_FLOOR`] of the harmonic's largest against
    /// that), interpolated elsewhere and clamped at zero (an energy). The integrals are smooth
    /// in Ω_k but where a Doppler edge `Ω_k/2π(1 ± M)` crosses a band edge; the sampling
    /// integrates the harmonics there.
    /// `planned(n)` is called before each batch of n harmonics, `done()` after each harmonic.
    fn rows(
        &self,
        bands: &[Band],
        planned: &(dyn Fn(u64) + Sync),
        done: &(dyn Fn() + Sync),
    ) -> Vec<Vec<f64>> {
        let sampling = Sampling {
            coarse_stride: COARSE_STRIDE,
            rel_tol: self.interpolation_tolerance,
        };
        let error = relative_per_component(ENERGY_FLOOR);
        let sampled = sample_uniform_grid(self.harmonics, sampling, error, |qs: &[usize]| {
            planned(qs.len() as u64);
            Ok::<_, std::convert::Infallible>(
                qs.par_iter()
                    .map(|&q| {
                        let row = self.harmonic_row(bands, q + 1);
                        done();
                        row
                    })
                    .collect(),
            )
        });
        let Ok(sampled) = sampled;
        sampled
            .values
            .into_iter()
            .map(|row| row.into_iter().map(|e| e.max(0.0)).collect())
            .collect()
    }

    /// Harmonic k's band integrals, `[pole][band]`, both wheels added.
    fn harmonic_row(&self, bands: &[Band], k: usize) -> Vec<f64> {
        let omega = 2.0 * PI * k as f64 * self.harmonic_spacing_hz;
        let nb = bands.len();
        let mut row = vec![0.0; self.poles().len() * nb];
        for (i, pole) in self.poles().iter().enumerate() {
            let integrals = wheel_pair_band_integrals(
                *pole,
                self.source(),
                self.left_wheels,
                self.receiver_m,
                omega,
                bands,
            );
            for (b, e) in integrals {
                row[i * nb + b] += e;
            }
        }
        row
    }
}

/// Stride of the first harmonics integrated: the integrals change over tens of harmonics.
const COARSE_STRIDE: usize = 16;
/// Bands below this fraction of a harmonic's largest band energy are held to it, not to
/// themselves: 60 dB down, they add nothing a level can show.
const ENERGY_FLOOR: f64 = 1e-6;

/// The payload's array of a pole's integrals.
fn array_name(pole: WheelPole) -> &'static str {
    match pole {
        WheelPole::Monopole => "monopole_per_q2",
        WheelPole::DipoleY => "dipole_y_per_d2",
    }
}

/// `noise.wheel_transfer@v/<r>`.
pub struct WheelTransferStage;

impl TypedStage for WheelTransferStage {
    type Params = WheelTransferParams;
    fn name(&self) -> &str {
        "noise.wheel_transfer"
    }
    fn version(&self) -> u32 {
        // 2: the arrays named by their unit source (`monopole_per_q2`, `dipole_y_per_d2`).
        // 3: harmonics integrated where interpolation would not do;
        // 4: K₀, K₁ on the radiating branch (y ≥ 2) from a tabulated smooth factor times e^{−iy} (1e-15).
        4
    }
    fn run(&self, ctx: &Ctx<'_>, p: WheelTransferParams) -> Result<Payload, StageError> {
        let bands = bands_between(p.f_min_hz, p.f_max_hz);
        let nb = bands.len();
        // rows[k − 1] = [pole][band].
        let planned = AtomicU64::new(0);
        let rows = p.rows(
            &bands,
            &|n| {
                ctx.progress
                    .set_total(planned.fetch_add(n, Ordering::Relaxed) + n)
            },
            &|| ctx.progress.inc(1),
        );
        if rows.iter().flatten().any(|e| !e.is_finite()) {
            return Err(StageError::Failed(
                "a wheel band integral is not finite".into(),
            ));
        }
        let nk = p.harmonics;
        let mut out = Payload::new();
        let f: Vec<f64> = (1..=nk).map(|k| k as f64 * p.harmonic_spacing_hz).collect();
        out.push_f64("frequency_hz", &["harmonic"], &[nk], "Hz", &f);
        let nominal: Vec<f64> = bands.iter().map(|b| b.nominal_hz).collect();
        out.push_f64("band_hz", &["band"], &[nb], "Hz", &nominal);
        for (i, pole) in p.poles().iter().enumerate() {
            let v: Vec<f64> = rows
                .iter()
                .flat_map(|r| r[i * nb..(i + 1) * nb].iter().copied())
                .collect();
            let unit = match pole {
                WheelPole::Monopole => "Pa2 s3/m6",
                WheelPole::DipoleY => "Pa2 s3/m8",
            };
            out.push_f64(
                array_name(*pole),
                &["harmonic", "band"],
                &[nk, nb],
                unit,
                &v,
            );
        }
        Ok(out)
    }
}

/// The wheel's transfer as `noise@v` reads it.
pub(crate) struct WheelTransfer {
    harmonics: usize,
    bands: usize,
    /// `[harmonic − 1][band]` per unit |Q|².
    monopole: Vec<f64>,
    /// `[harmonic − 1][band]` per unit |D|², when the source has the dipole.
    dipole_y: Option<Vec<f64>>,
}

impl WheelTransfer {
    /// Read, checked against the harmonics (f₀, the highest k) and the bands `noise@v` uses.
    pub(crate) fn read(
        a: &Artifact,
        f0: f64,
        highest: usize,
        bands: usize,
        source: WheelSource,
    ) -> Result<Self, StageError> {
        let invalid = |m: String| StageError::Invalid(format!("{WHEEL_TRANSFER}: {m}"));
        let pl = &a.payload;
        let (_, f) = pl
            .f64s("frequency_hz")
            .map_err(|e| invalid(e.to_string()))?;
        let harmonics = f.len();
        let own_f0 = f.first().copied().unwrap_or(0.0);
        if (own_f0 - f0).abs() > 1e-9 * f0 || harmonics < highest {
            return Err(invalid(format!(
                "harmonics {harmonics} of {own_f0} Hz, the forces' {highest} of {f0} Hz"
            )));
        }
        let read = |pole: WheelPole| -> Result<Vec<f64>, StageError> {
            let (shape, v) = pl
                .f64s(array_name(pole))
                .map_err(|e| invalid(e.to_string()))?;
            if shape != [harmonics, bands] {
                return Err(invalid(format!(
                    "{} has shape {shape:?}, not [{harmonics}, {bands}]",
                    array_name(pole)
                )));
            }
            Ok(v)
        };
        let dipole_y = match source {
            WheelSource::Monopole => None,
            WheelSource::MonopoleDipole => Some(read(WheelPole::DipoleY)?),
        };
        Ok(WheelTransfer {
            harmonics,
            bands,
            monopole: read(WheelPole::Monopole)?,
            dipole_y,
        })
    }

    /// The band energies of harmonic k (1..=harmonics) per unit source: (monopole, dipole).
    pub(crate) fn harmonic(&self, k: usize) -> (&[f64], Option<&[f64]>) {
        debug_assert!((1..=self.harmonics).contains(&k));
        let at = (k - 1) * self.bands..k * self.bands;
        (
            &self.monopole[at.clone()],
            self.dipole_y.as_ref().map(|d| &d[at]),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rnpipe_noise::levels::band_energy;

    fn params(source: WheelSource) -> WheelTransferParams {
        WheelTransferParams {
            speed_m_per_s: 350.0 / 3.6,
            harmonic_spacing_hz: 37.4,
            harmonics: 40,
            f_min_hz: 100.0,
            f_max_hz: 1000.0,
            receiver_m: [7.5, 1.2],
            wheel_source_m: [0.75, 0.63],
            left_wheels: true,
            ground: true,
            air: Air {
                rho0: 1.21,
                c0: 343.0,
            },
            wheel_source: source,
            interpolation_tolerance: 0.0,
        }
    }

    /// The default comb's spacing at 350 km/h (f_sp / 32): the harmonics integrated where
    /// interpolation would not do give every band's energy, weighted by a force spectrum with
    /// a resonance, within 1e-3 dB of all harmonics integrated, and each harmonic's bands
    /// within a few times the tolerance of their own energy.
    #[test]
    fn sampled_harmonics_match_every_harmonic_integrated() {
        let mut p = params(WheelSource::MonopoleDipole);
        p.harmonic_spacing_hz = 350.0 / 3.6 / 6.5 / 32.0;
        p.harmonics = (1200.0 / p.harmonic_spacing_hz) as usize;
        let bands: Vec<Band> = bands_between(p.f_min_hz, p.f_max_hz);
        let all = p.rows(&bands, &|_| {}, &|| {});
        p.interpolation_tolerance = 1e-4;
        let count = std::sync::atomic::AtomicUsize::new(0);
        let sampled = p.rows(&bands, &|_| {}, &|| {
            count.fetch_add(1, Ordering::Relaxed);
        });
        let integrated = count.into_inner();
        assert!(
            integrated < p.harmonics * 2 / 5,
            "{integrated} of {} harmonics integrated",
            p.harmonics
        );
        let weight = |k: usize| {
            let f = k as f64 * p.harmonic_spacing_hz;
            1.0 / (1.0 + ((f - 640.0) / 15.0).powi(2))
        };
        let width = all[0].len();
        for b in 0..width {
            let total = |rows: &[Vec<f64>]| -> f64 {
                rows.iter()
                    .enumerate()
                    .map(|(i, r)| weight(i + 1) * r[b])
                    .sum()
            };
            let (a, s) = (total(&all), total(&sampled));
            if a > 0.0 {
                let db = 10.0 * (s / a).log10();
                assert!(db.abs() < 1e-3, "entry {b}: {db} dB");
            }
        }
        let mut worst = 0.0f64;
        for (a, s) in all.iter().zip(&sampled) {
            let largest = a.iter().copied().fold(0.0, f64::max);
            for (x, y) in a.iter().zip(s) {
                if *x > ENERGY_FLOOR * largest {
                    worst = worst.max((y - x).abs() / x);
                }
            }
        }
        assert!(worst < 5e-4, "a band energy off by {worst:e} of itself");
    }

    /// Each harmonic's row is the sum over the wheels of the moving source's band integrals,
    /// which carry the whole energy of its spectrum: the bands' sum equals the direct
    /// integral of `|WSTF|²` over the bands' span.
    #[test]
    fn rows_hold_each_harmonics_band_integrals_and_their_energy() {
        let p = params(WheelSource::MonopoleDipole);
        let bands: Vec<Band> = bands_between(p.f_min_hz, p.f_max_hz);
        let nb = bands.len();
        let (lo, hi) = (bands[0].lower_hz, bands[nb - 1].upper_hz);
        let m = p.speed_m_per_s / p.air.c0;
        for k in [3usize, 11, 24] {
            let omega = 2.0 * PI * k as f64 * p.harmonic_spacing_hz;
            let row = p.harmonic_row(&bands, k);
            for (i, pole) in [WheelPole::Monopole, WheelPole::DipoleY].iter().enumerate() {
                // Both wheels by one integral over the bands' span (Eq. 19), split at the
                // Doppler edges only.
                let edges = [
                    omega / (2.0 * PI * (1.0 + m)),
                    omega / (2.0 * PI * (1.0 - m)),
                ];
                let direct: f64 = [1.0, -1.0]
                    .iter()
                    .map(|side| {
                        let src = MovingSource {
                            start: [0.0, side * p.wheel_source_m[0], p.wheel_source_m[1]],
                            ..p.source()
                        };
                        let at = [0.0, p.receiver_m[0], p.receiver_m[1]];
                        band_energy(
                            |f| pole.spectrum(&src, f, omega, at).norm_sqr(),
                            lo,
                            hi,
                            &edges,
                        )
                    })
                    .sum();
                let own = &row[i * nb..(i + 1) * nb];
                let sum: f64 = own.iter().sum();
                assert!(
                    (sum / direct - 1.0).abs() < 1e-6,
                    "k = {k}, {pole:?}: bands {sum} against {direct}"
                );
                // The Doppler-broadened line spreads over more than one band.
                assert!(own.iter().filter(|e| **e > 1e-3 * sum).count() >= 2);
            }
        }
    }
}
