//! Auralisation: the pass-by's pressure signal p(t) (Pa) at a ground-fixed receiver, sampled at
//! a rate f_s, from the same sources as the time histories ([`crate::history`]).
//!
//! **Wheels: moving monopoles in the time domain (Eqs. 11–19).** Wheelset l's harmonics
//! `Q_lk e^{iΩ_k t}`, `Ω_k = 2πk f₀`, are one periodic volume velocity
//! `q_l(τ) = 2 Re Σ_{k≥1} Q_lk e^{iΩ_k τ}`. For a uniformly moving monopole the retarded-time
//! solution [`crate::history::monopole_amplitude`] of `q = e^{iΩτ}` is
//! `(ρ₀/4π)[iΩR/R*² + cX/R*³] e^{iΩτ}`, and `iΩ e^{iΩτ} = q̇`, so for any q
//!
//! `p(t) = (ρ₀/4π) [ (R/R*²) q̇(τ) + (cX/R*³) q(τ) ]`, `τ = t − R/c₀`,
//!
//! exactly, with R, R*, X of [`crate::history::Retarded`]: a harmonic is heard at
//! `f R/R* = f/(1 − M cos θ)`, θ the angle at emission between the motion and the ray to the
//! receiver, so the pitch falls as the train passes. The coherent points of a source (the
//! ground image, the axle dipole's pair) add. `q`, `q̇` and `q̈` are tabulated over one period by
//! an inverse FFT ([`PeriodicSignal`]) and read at τ by cubic Hermite interpolation.
//!
//! **Track: band noise shaped in time.** In each 1/3-octave band b, a stationary noise of unit
//! mean square with uniform random phases on the FFT bins inside the band ([`band_noise`]),
//! times `√⟨p_b²⟩(t)` of the track's history.
//!
//! **Expected levels ([`calibrate`]).** A random-phase signal's short-time level scatters about
//! its expectation (for a band of width B heard through the F weighting, by about
//! `4.34/√(2Bτ_F)` dB), and the history is the expectation. The sum is therefore split into
//! its bands (the FFT bins inside each band) and held to the history in two passes: each band
//! slowly, by the ratio of its smoothed target to its smoothed Hilbert envelope
//! ([`slow_gains`], over `max(8/B_b, τ_F/4)`), which fixes its energy without spreading it into
//! its neighbours; then the bands from 315 Hz up by one fast broadband gain ([`gains`], over
//! τ_F) that brings their A-weighted envelope to the history's. The signal keeps its waveform
//! (pitch, Doppler sweep, noise texture) on shorter time scales. Content outside the study's
//! bands is removed.

use crate::history::{Motion, Retarded, TimeAxis, WheelGeometry, TAU_FAST_S};
use crate::weighting::a_weighting_db;
use num_complex::Complex64 as C64;
use rayon::prelude::*;
use rnpipe_interaction::roughness::SplitMix64;
use rnpipe_numerics::bands::Band;
use rustfft::FftPlanner;
use std::f64::consts::PI;
use thiserror::Error;

/// What a synthesis cannot do.
#[derive(Debug, Error, PartialEq)]
pub enum AudioError {
    /// The sample rate does not resolve the highest band.
    #[error("a sample rate of {rate} Hz does not resolve the band up to {upper} Hz (at least {needed} Hz)")]
    Rate {
        /// f_s (Hz).
        rate: f64,
        /// The highest band's upper edge (Hz).
        upper: f64,
        /// 2.2 × that edge (Hz).
        needed: f64,
    },
    /// A band's target mean squares are not one per sample, or not finite and ≥ 0.
    #[error("band {band}: {what}")]
    Target {
        /// The band index.
        band: usize,
        /// What is wrong.
        what: String,
    },
    /// A comb with no harmonics or a non-positive spacing.
    #[error(
        "a wheelset comb needs harmonics and f0 > 0 (got {harmonics} harmonics, f0 = {f0} Hz)"
    )]
    Comb {
        /// Number of harmonics.
        harmonics: usize,
        /// f₀ (Hz).
        f0: f64,
    },
}

/// The random phases `e^{iφ}` (φ uniform in [0, 2π)) of stream `stream` of a seed: the
/// roughness's generator ([`SplitMix64`]) started at a state that mixes both, so that the
/// streams of one seed are independent.
pub struct Phases(SplitMix64);

impl Phases {
    /// Stream `stream` of `seed`.
    pub fn new(seed: u64, stream: u64) -> Self {
        let mut mix = SplitMix64::new(seed ^ stream.wrapping_mul(0xD1B5_4A32_D192_ED03));
        Phases(SplitMix64::new(mix.next_u64()))
    }

    /// The next `e^{iφ}`.
    pub fn next_phase(&mut self) -> C64 {
        C64::from_polar(1.0, 2.0 * PI * self.0.next_f64())
    }
}

/// One wheelset's comb as a moving source: its position at t = 0 (m) and its complex
/// harmonics `Q_k`, k = 1..=K (index k − 1) at `k f₀` (m³/s, or m⁴/s for the axle dipole).
#[derive(Clone, Debug, PartialEq)]
pub struct Comb {
    /// x at t = 0 (m).
    pub x0: f64,
    /// `Q_k`, k = 1..=K.
    pub harmonics: Vec<C64>,
}

/// A periodic signal `q(τ) = 2 Re Σ_k Q_k e^{iΩ_k τ}` and its first two derivatives on N
/// points of one period `1/f₀`, read anywhere by cubic Hermite interpolation (q from q and q̇,
/// q̇ from q̇ and q̈). The table holds at least 8 points per period of the highest harmonic, so
/// the interpolation's relative error `(Ω h)⁴/384` is below 1e-3.
pub struct PeriodicSignal {
    f0: f64,
    h: f64,
    /// `(q, q̇, q̈)` at `τ_n = n h`.
    table: Vec<[f64; 3]>,
}

impl PeriodicSignal {
    /// The signal of `harmonics` at `k f₀` (Hz).
    pub fn new(harmonics: &[C64], f0: f64) -> Result<Self, AudioError> {
        let k_max = harmonics.len();
        if k_max == 0 || f0.is_nan() || f0 <= 0.0 {
            return Err(AudioError::Comb {
                harmonics: k_max,
                f0,
            });
        }
        let n = (8 * (k_max + 1)).next_multiple_of(2);
        let mut planner = FftPlanner::new();
        let fft = planner.plan_fft_inverse(n);
        let spectra: Vec<Vec<C64>> = (0..3)
            .map(|d| {
                let mut x = vec![C64::new(0.0, 0.0); n];
                for (k, q) in harmonics.iter().enumerate() {
                    let iw = C64::new(0.0, 2.0 * PI * f0 * (k + 1) as f64);
                    x[k + 1] = 2.0 * q * iw.powi(d);
                }
                fft.process(&mut x);
                x
            })
            .collect();
        let table = (0..n)
            .map(|i| [spectra[0][i].re, spectra[1][i].re, spectra[2][i].re])
            .collect();
        Ok(PeriodicSignal {
            f0,
            h: 1.0 / (f0 * n as f64),
            table,
        })
    }

    /// `(q(τ), q̇(τ))`.
    pub fn at(&self, tau: f64) -> (f64, f64) {
        let n = self.table.len();
        let periods = tau * self.f0;
        let u = (periods - periods.floor()) * n as f64;
        let i = (u.floor() as usize).min(n - 1);
        let s = u - i as f64;
        let (a, b) = (self.table[i], self.table[(i + 1) % n]);
        let s2 = s * s;
        let s3 = s2 * s;
        let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
        let h10 = s3 - 2.0 * s2 + s;
        let h01 = -2.0 * s3 + 3.0 * s2;
        let h11 = s3 - s2;
        let h = self.h;
        let q = h00 * a[0] + h * h10 * a[1] + h01 * b[0] + h * h11 * b[1];
        let dq = h00 * a[1] + h * h10 * a[2] + h01 * b[1] + h * h11 * b[2];
        (q, dq)
    }
}

/// The sample times of a signal: `t_i = start + i / rate`, i < len.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Samples {
    /// First time (s).
    pub start: f64,
    /// f_s (Hz).
    pub rate: f64,
    /// Number of samples.
    pub len: usize,
}

impl Samples {
    /// The samples covering a history's time axis.
    pub fn covering(axis: TimeAxis, rate: f64) -> Samples {
        let span = axis.step * (axis.len.max(1) - 1) as f64;
        Samples {
            start: axis.start,
            rate,
            len: (span * rate).floor() as usize + 1,
        }
    }

    /// t_i (s).
    pub fn at(&self, i: usize) -> f64 {
        self.start + i as f64 / self.rate
    }
}

/// The pressure (Pa) of wheelsets' combs moving at `motion` heard at `geometry`'s receiver
/// (see the module docs): every comb and every coherent point of the geometry. The combs are
/// tabulated one at a time per thread (a refined comb's table is megabytes).
pub fn wheel_pressure(
    combs: &[Comb],
    f0: f64,
    geometry: &WheelGeometry,
    motion: Motion,
    samples: Samples,
) -> Result<Vec<f64>, AudioError> {
    let [yr, zr] = geometry.receiver;
    let points: Vec<(f64, f64)> = geometry
        .points()
        .into_iter()
        .map(|(y, z, w)| ((y - yr).hypot(z - zr), w))
        .collect();
    let scale = motion.rho0 / (4.0 * PI);
    // One accumulator per thread, not per split: each is a signal's length.
    let per_thread = combs.len().div_ceil(rayon::current_num_threads()).max(1);
    let parts = combs
        .par_iter()
        .with_min_len(per_thread)
        .try_fold(
            || vec![0.0; samples.len],
            |mut out, comb| {
                let signal = PeriodicSignal::new(&comb.harmonics, f0)?;
                for (i, o) in out.iter_mut().enumerate() {
                    let t = samples.at(i);
                    let x_now = comb.x0 + motion.speed * t;
                    for &(d, w) in &points {
                        let g = Retarded::at(t, x_now, d, motion);
                        let (q, dq) = signal.at(g.tau);
                        let rs2 = g.r_star * g.r_star;
                        *o += scale
                            * w
                            * (g.r / rs2 * dq + motion.speed * g.x / (rs2 * g.r_star) * q);
                    }
                }
                Ok(out)
            },
        )
        .collect::<Result<Vec<_>, AudioError>>()?;
    Ok(sum(parts, samples.len))
}

/// The sample-wise sum of equally long signals.
fn sum(parts: Vec<Vec<f64>>, len: usize) -> Vec<f64> {
    let mut out = vec![0.0; len];
    for part in parts {
        for (o, v) in out.iter_mut().zip(part) {
            *o += v;
        }
    }
    out
}

/// The FFT length of a signal of `len` samples: the next 2^a 3^b 5^c ≥ len.
fn fft_len(len: usize) -> usize {
    (len.max(2)..)
        .find(|&n| {
            let mut m = n;
            for p in [2, 3, 5] {
                while m % p == 0 {
                    m /= p;
                }
            }
            m == 1
        })
        .expect("a smooth length exists")
}

/// The FFT bins `k` of a length-n transform at rate f_s inside `[lower, upper)` Hz.
fn band_bins(band: &Band, n: usize, rate: f64) -> std::ops::Range<usize> {
    let df = rate / n as f64;
    let lo = (band.lower_hz / df).ceil() as usize;
    let hi = ((band.upper_hz / df).ceil() as usize).min(n / 2);
    lo.max(1)..hi.max(lo.max(1))
}

/// Every target is one finite mean square ≥ 0 per sample.
fn check_targets(targets: &[Vec<f64>], len: usize) -> Result<(), AudioError> {
    for (b, t) in targets.iter().enumerate() {
        if t.len() != len {
            return Err(AudioError::Target {
                band: b,
                what: format!("{} mean squares for {len} samples", t.len()),
            });
        }
        if let Some(v) = t.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
            return Err(AudioError::Target {
                band: b,
                what: format!("mean square {v} (must be finite and >= 0)"),
            });
        }
    }
    Ok(())
}

/// The highest band is resolved: `f_s ≥ 2.2 × its upper edge`.
fn check_rate(bands: &[Band], rate: f64) -> Result<(), AudioError> {
    let upper = bands.iter().map(|b| b.upper_hz).fold(0.0, f64::max);
    let needed = 2.2 * upper;
    if rate.is_finite() && rate >= needed {
        Ok(())
    } else {
        Err(AudioError::Rate {
            rate,
            upper,
            needed,
        })
    }
}

/// Band noise of the track: in each band b a stationary noise of unit mean square (uniform
/// random phases on the band's FFT bins, stream b of `seed`) times `√envelopes[b](t)` (Pa² per
/// sample), summed over the bands.
pub fn band_noise(
    bands: &[Band],
    envelopes: &[Vec<f64>],
    rate: f64,
    seed: u64,
) -> Result<Vec<f64>, AudioError> {
    check_rate(bands, rate)?;
    let len = envelopes.first().map_or(0, Vec::len);
    check_targets(envelopes, len)?;
    let n = fft_len(len);
    let fft = FftPlanner::new().plan_fft_inverse(n);
    let parts: Vec<Vec<f64>> = bands
        .par_iter()
        .zip(envelopes)
        .enumerate()
        .map(|(b, (band, env))| {
            let bins = band_bins(band, n, rate);
            let mut x = vec![C64::new(0.0, 0.0); n];
            let a = (2.0 / bins.len().max(1) as f64).sqrt();
            let mut phases = Phases::new(seed, b as u64);
            for k in bins {
                x[k] = a * phases.next_phase();
            }
            fft.process(&mut x);
            x.iter().zip(env).map(|(z, e)| z.re * e.sqrt()).collect()
        })
        .collect();
    Ok(sum(parts, len))
}

/// The largest factor [`gains`] scales by (20 dB): where a band's own envelope vanishes (a
/// tone between bands) it is not blown up to the target.
pub const MAX_GAIN: f64 = 10.0;

/// What [`calibrate`] did: the spread of its gains, weighted by the target mean square (dB).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Calibration {
    /// RMS of the slow band gains `20 lg g_b(t)`.
    pub band_gain_db: f64,
    /// RMS of the fast broadband gain `20 lg G(t)`.
    pub level_gain_db: f64,
}

/// A moving average of `x` over `w` samples (centred, shortened at the ends).
fn moving_average(x: &[f64], w: usize) -> Vec<f64> {
    let (n, half) = (x.len(), w / 2);
    let mut prefix = Vec::with_capacity(n + 1);
    let mut sum = 0.0;
    prefix.push(0.0);
    for v in x {
        sum += v;
        prefix.push(sum);
    }
    let edge = |i: usize| {
        let (lo, hi) = (i.saturating_sub(half), (i + half + 1).min(n));
        (prefix[hi] - prefix[lo]) / (hi - lo) as f64
    };
    if n <= 2 * half + 1 {
        return (0..n).map(edge).collect();
    }
    let scale = 1.0 / (2 * half + 1) as f64;
    let mut out: Vec<f64> = (0..half).map(edge).collect();
    out.extend(
        prefix[2 * half + 1..]
            .iter()
            .zip(&prefix[..n - 2 * half])
            .map(|(hi, lo)| (hi - lo) * scale),
    );
    out.extend((n - half..n).map(edge));
    out
}

/// How many times [`gains`] corrects its gains.
pub const GAIN_PASSES: usize = 3;

/// The band gains' smoothing, `W_b/2 = max(8/B_b, τ_F/4)` (s): slow enough not to spread a
/// band into its neighbours (the gains modulate it by ~B_b/16) or to flatten its texture.
fn band_half_width(band: &Band) -> f64 {
    (8.0 / (band.upper_hz - band.lower_hz)).max(0.25 * TAU_FAST_S)
}

/// A band wide enough for the broadband gain, `B_b ≥ 8/τ_F` (64 Hz: from the 315 Hz band up),
/// which the gain's modulation (by ~2/τ_F) does not spread into its neighbours.
fn follows_the_level(band: &Band) -> bool {
    band.upper_hz - band.lower_hz >= 8.0 / TAU_FAST_S
}

/// The broadband gain's smoothing, `τ_F/4` (s): the two passes make a triangle of base τ_F,
/// fast enough for the F weighting.
const LEVEL_HALF_WIDTH_S: f64 = 0.25 * TAU_FAST_S;

/// The gains `g(t)` that bring an envelope mean square `e(t)` to `target(t)` on the scale of
/// the smoothing window (`half` samples, twice: a triangle): `g ← g √(target / S[g² e])`,
/// [`GAIN_PASSES`] times, so that the smoothed envelope the gains produce (not the one they
/// were computed from, which an envelope's own peaks bias) is the target. At most
/// [`MAX_GAIN`]; zero where the envelope vanishes.
pub fn gains(envelope: &[f64], target: &[f64], half: usize) -> Vec<f64> {
    let mut g = vec![1.0; envelope.len()];
    for _ in 0..GAIN_PASSES {
        let shaped: Vec<f64> = envelope.iter().zip(&g).map(|(e, g)| g * g * e).collect();
        let smooth = moving_average(&moving_average(&shaped, half), half);
        for ((g, m), t) in g.iter_mut().zip(&smooth).zip(target) {
            *g = if *m > 0.0 && *g > 0.0 {
                (*g * (t / m).sqrt()).min(MAX_GAIN)
            } else {
                0.0
            };
        }
    }
    g
}

/// The gains `g = √(S[target] / S[e])` of a band's envelope mean square e: both smoothed
/// alike (`half` samples, twice), so that the band's energy is the target's (`∫g²e ≈ ∫S[target]
/// = ∫target`) and its course the target's on the window's scale. At most [`MAX_GAIN`].
pub fn slow_gains(envelope: &[f64], target: &[f64], half: usize) -> Vec<f64> {
    let smooth = |x: &[f64]| moving_average(&moving_average(x, half), half);
    smooth(target)
        .iter()
        .zip(smooth(envelope))
        .map(|(t, e)| {
            if e > 0.0 {
                (t / e).sqrt().min(MAX_GAIN)
            } else {
                0.0
            }
        })
        .collect()
}

/// `(Σ t (20 lg g)², Σ t)` over the samples where the gain is positive.
fn gain_spread(g: &[f64], target: &[f64]) -> [f64; 2] {
    g.iter()
        .zip(target)
        .filter(|(g, _)| **g > 0.0)
        .fold([0.0, 0.0], |[a, b], (g, t)| {
            let db = 20.0 * g.log10();
            [a + t * db * db, b + t]
        })
}

fn rms([a, b]: [f64; 2]) -> f64 {
    if b > 0.0 {
        (a / b).sqrt()
    } else {
        0.0
    }
}

/// The signal `x` (samples at `rate`) held to the target mean squares `targets[b][i]` (Pa²)
/// of `bands` (see the module docs), in two passes:
///
/// 1. each band b (its FFT bins, analytic signal `z_b`) slowly, over `2 W_b`
///    ([`band_half_width`], [`slow_gains`]): its energy and its slow course are the target's;
/// 2. the bands wide enough ([`follows_the_level`]) by one broadband gain G(t), fast (over
///    τ_F, [`gains`]), so that their A-weighted envelope `|Σ_b √w_b g_b z_b|²/2` (w_b the A
///    weighting at the band's exact centre, as the history's levels) is `Σ_b w_b target_b(t)`:
///    the file's L_pAF(t) is the history's where those bands carry it.
///
/// Content outside the bands is removed.
pub fn calibrate(
    x: &[f64],
    rate: f64,
    bands: &[Band],
    targets: &[Vec<f64>],
) -> Result<(Vec<f64>, Calibration), AudioError> {
    check_rate(bands, rate)?;
    check_targets(targets, x.len())?;
    let spectrum = Spectrum::of(x);
    let len = x.len();
    let samples = |seconds: f64| ((rate * seconds).round() as usize).max(1);
    let zero = || {
        let c = vec![C64::new(0.0, 0.0); len];
        (c.clone(), c, vec![0.0; len], [0.0; 2])
    };
    let per_thread = bands.len().div_ceil(rayon::current_num_threads()).max(1);
    // y: the slow bands' sum as its real part, the fast bands' as its imaginary part (until
    // the broadband gain); za: the fast bands' A-weighted analytic sum, ta its target.
    let (y, za, ta, band_spread) = bands
        .par_iter()
        .zip(targets)
        .with_min_len(per_thread)
        .fold(zero, |(mut y, mut za, mut ta, spread), (band, target)| {
            let z = spectrum.analytic(band_bins(band, spectrum.n, rate));
            let envelope: Vec<f64> = z.iter().map(|v| 0.5 * v.norm_sqr()).collect();
            let g = slow_gains(&envelope, target, samples(band_half_width(band)));
            if follows_the_level(band) {
                let w = 10f64.powf(a_weighting_db(band.exact_hz) / 10.0);
                for i in 0..len {
                    let v = g[i] * z[i];
                    y[i].im += v.re;
                    za[i] += w.sqrt() * v;
                    ta[i] += w * target[i];
                }
            } else {
                for i in 0..len {
                    y[i].re += g[i] * z[i].re;
                }
            }
            let s = gain_spread(&g, target);
            (y, za, ta, [spread[0] + s[0], spread[1] + s[1]])
        })
        .reduce(zero, |mut a, b| {
            for i in 0..len {
                a.0[i] += b.0[i];
                a.1[i] += b.1[i];
                a.2[i] += b.2[i];
            }
            (a.0, a.1, a.2, [a.3[0] + b.3[0], a.3[1] + b.3[1]])
        });
    let envelope: Vec<f64> = za.iter().map(|v| 0.5 * v.norm_sqr()).collect();
    let level = gains(&envelope, &ta, samples(LEVEL_HALF_WIDTH_S));
    let out = y.iter().zip(&level).map(|(v, g)| v.re + g * v.im).collect();
    let spread = [band_spread, gain_spread(&level, &ta)];
    Ok((
        out,
        Calibration {
            band_gain_db: rms(spread[0]),
            level_gain_db: rms(spread[1]),
        },
    ))
}

/// A real signal's FFT, zero-padded to a smooth length, and its inverse.
struct Spectrum {
    n: usize,
    len: usize,
    bins: Vec<C64>,
    inverse: std::sync::Arc<dyn rustfft::Fft<f64>>,
}

impl Spectrum {
    fn of(x: &[f64]) -> Self {
        let n = fft_len(x.len());
        let mut planner = FftPlanner::new();
        let mut bins: Vec<C64> = x.iter().map(|v| C64::new(*v, 0.0)).collect();
        bins.resize(n, C64::new(0.0, 0.0));
        planner.plan_fft_forward(n).process(&mut bins);
        Spectrum {
            n,
            len: x.len(),
            bins,
            inverse: planner.plan_fft_inverse(n),
        }
    }

    /// The analytic signal `z` of the bins `range` (positive frequencies): its real part is the
    /// signal's content there, `|z|²/2` its envelope's mean square.
    fn analytic(&self, range: std::ops::Range<usize>) -> Vec<C64> {
        let mut z = vec![C64::new(0.0, 0.0); self.n];
        for k in range {
            z[k] = self.bins[k] * (2.0 / self.n as f64);
        }
        self.inverse.process(&mut z);
        z.truncate(self.len);
        z
    }
}

/// `x` with its content outside the bands removed (no gains: [`Calibration`] of zeros).
pub fn band_limited(
    x: &[f64],
    rate: f64,
    bands: &[Band],
) -> Result<(Vec<f64>, Calibration), AudioError> {
    check_rate(bands, rate)?;
    let spectrum = Spectrum::of(x);
    let (Some(lo), Some(hi)) = (bands.first(), bands.last()) else {
        return Ok((vec![0.0; x.len()], Calibration::default()));
    };
    let range = band_bins(lo, spectrum.n, rate).start..band_bins(hi, spectrum.n, rate).end;
    let z = spectrum.analytic(range);
    Ok((z.iter().map(|v| v.re).collect(), Calibration::default()))
}

/// A band's history `⟨p_b²⟩` on its time axis, linearly interpolated at the samples (zero
/// outside the axis).
pub fn at_samples(history: &[f64], axis: TimeAxis, samples: Samples) -> Vec<f64> {
    (0..samples.len)
        .map(|i| {
            let u = (samples.at(i) - axis.start) / axis.step;
            if !(0.0..=(axis.len - 1) as f64).contains(&u) {
                return 0.0;
            }
            let j = (u.floor() as usize).min(axis.len.saturating_sub(2));
            let s = u - j as f64;
            history[j] * (1.0 - s) + history.get(j + 1).copied().unwrap_or(history[j]) * s
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::history::monopole_amplitude;
    use crate::passby::WheelPole;
    use rnpipe_numerics::bands::bands_between;

    const MOTION: Motion = Motion {
        speed: 350.0 / 3.6,
        c0: 343.0,
        rho0: 1.2,
    };

    fn free_field(d: f64) -> WheelGeometry {
        WheelGeometry {
            source: [0.0, d],
            receiver: [0.0, 0.0],
            ground: false,
            pole: WheelPole::Monopole,
        }
    }

    #[test]
    fn the_tabulated_signal_is_the_sum_of_its_harmonics() {
        let f0 = 3.0;
        let mut phases = Phases::new(7, 0);
        let q: Vec<C64> = (1..=60).map(|k| phases.next_phase() / k as f64).collect();
        let signal = PeriodicSignal::new(&q, f0).unwrap();
        let (mut scale_q, mut scale_dq, mut worst) = (0.0, 0.0, [0.0f64; 2]);
        for (k, v) in q.iter().enumerate() {
            scale_q += 2.0 * v.norm();
            scale_dq += 2.0 * v.norm() * 2.0 * PI * f0 * (k + 1) as f64;
        }
        for i in 0..500 {
            let tau = -2.0 + 0.01371 * i as f64;
            let (mut q_ref, mut dq_ref) = (0.0, 0.0);
            for (k, v) in q.iter().enumerate() {
                let w = 2.0 * PI * f0 * (k + 1) as f64;
                let e = C64::from_polar(1.0, w * tau);
                q_ref += 2.0 * (v * e).re;
                dq_ref += 2.0 * (v * e * C64::new(0.0, w)).re;
            }
            let (q_i, dq_i) = signal.at(tau);
            worst[0] = worst[0].max((q_i - q_ref).abs() / scale_q);
            worst[1] = worst[1].max((dq_i - dq_ref).abs() / scale_dq);
        }
        assert!(worst[0] < 1e-3 && worst[1] < 1e-3, "{worst:?}");
    }

    /// The emission time of a source at `x0 + cτ`, heard at the origin at t, a distance d
    /// across: `t − τ = |r(τ)|/c₀` by fixed-point iteration (M < 1 contracts it).
    fn emission_time(t: f64, x0: f64, d: f64) -> f64 {
        let mut tau = t;
        for _ in 0..200 {
            let x = x0 + MOTION.speed * tau;
            tau = t - x.hypot(d) / MOTION.c0;
        }
        tau
    }

    #[test]
    fn a_passing_tone_is_heard_at_f_over_one_minus_m_cos_theta() {
        let (f, d) = (500.0, 7.5);
        let comb = Comb {
            x0: 0.0,
            harmonics: vec![C64::new(1e-3, 0.0)],
        };
        let samples = Samples {
            start: -1.5,
            rate: 48_000.0,
            len: 144_000,
        };
        let p = wheel_pressure(&[comb], f, &free_field(d), MOTION, samples).unwrap();
        // Up-crossings, linearly interpolated; the frequency of each period at its middle.
        let crossings: Vec<f64> = (1..p.len())
            .filter(|&i| p[i - 1] < 0.0 && p[i] >= 0.0)
            .map(|i| samples.at(i - 1) + p[i - 1] / (p[i - 1] - p[i]) / samples.rate)
            .collect();
        let mut worst = 0.0f64;
        for w in crossings.windows(2) {
            let t = 0.5 * (w[0] + w[1]);
            let tau = emission_time(t, 0.0, d);
            let x = MOTION.speed * tau;
            let cos_theta = -x / x.hypot(d);
            let expected = f / (1.0 - MOTION.mach() * cos_theta);
            worst = worst.max((1.0 / (w[1] - w[0]) / expected - 1.0).abs());
        }
        assert!(crossings.len() > 1400, "{} crossings", crossings.len());
        assert!(worst < 1e-3, "instantaneous frequency off by {worst}");
    }

    #[test]
    fn a_passing_tone_has_the_mean_square_of_the_closed_form() {
        let (f, d) = (800.0, 5.0);
        let q = C64::new(0.0, 2e-3);
        let comb = Comb {
            x0: -20.0,
            harmonics: vec![q],
        };
        let samples = Samples {
            start: 0.0,
            rate: 48_000.0,
            len: 30_000,
        };
        let p = wheel_pressure(&[comb], f, &free_field(d), MOTION, samples).unwrap();
        for centre in [4_000, 10_000, 20_000, 26_000] {
            let window = 240;
            let ms: f64 = p[centre - window..centre + window]
                .iter()
                .map(|v| v * v)
                .sum::<f64>()
                / (2 * window) as f64;
            let g = Retarded::at(
                samples.at(centre),
                -20.0 + MOTION.speed * samples.at(centre),
                d,
                MOTION,
            );
            let expected =
                2.0 * q.norm_sqr() * monopole_amplitude(&g, 2.0 * PI * f, MOTION).norm_sqr();
            assert!(
                (ms / expected - 1.0).abs() < 0.02,
                "{centre}: {ms} vs {expected}"
            );
        }
    }

    #[test]
    fn the_moving_average_is_the_mean_over_its_window() {
        let x: Vec<f64> = (0..50).map(|i| ((i * 37) % 11) as f64).collect();
        for w in [1, 2, 5, 9, 49, 120] {
            let half = w / 2;
            let got = moving_average(&x, w);
            for (i, g) in got.iter().enumerate() {
                let window = &x[i.saturating_sub(half)..(i + half + 1).min(x.len())];
                let mean = window.iter().sum::<f64>() / window.len() as f64;
                assert!((g - mean).abs() < 1e-12, "w = {w}, i = {i}: {g} vs {mean}");
            }
        }
    }

    fn flat(bands: &[Band], len: usize) -> Vec<Vec<f64>> {
        vec![vec![1.0; len]; bands.len()]
    }

    #[test]
    fn band_noise_has_unit_mean_square_in_each_band_and_nothing_outside() {
        let bands = bands_between(100.0, 1000.0);
        let len = 48_000;
        let x = band_noise(&bands, &flat(&bands, len), 48_000.0, 3).unwrap();
        let spectrum = Spectrum::of(&x);
        assert_eq!(spectrum.n, len);
        for band in &bands {
            let z = spectrum.analytic(band_bins(band, len, 48_000.0));
            let ms = z.iter().map(|v| 0.5 * v.norm_sqr()).sum::<f64>() / len as f64;
            assert!((ms - 1.0).abs() < 1e-9, "{}: {ms}", band.nominal_hz);
        }
        let total = x.iter().map(|v| v * v).sum::<f64>() / len as f64;
        assert!((total - bands.len() as f64).abs() < 1e-9, "{total}");
        let again = band_noise(&bands, &flat(&bands, len), 48_000.0, 3).unwrap();
        let other = band_noise(&bands, &flat(&bands, len), 48_000.0, 4).unwrap();
        assert_eq!(x, again);
        assert!(x.iter().zip(&other).any(|(a, b)| a != b));
    }

    #[test]
    fn calibration_holds_every_band_to_its_target_and_removes_the_rest() {
        let bands = bands_between(63.0, 2000.0);
        let (rate, len) = (16_000.0, 64_000);
        // Each band's target: a pass-by's bump in time, a few dB from its neighbours' (a
        // spectrum's bands differ smoothly), its centre later by 0.05 s per band.
        let targets: Vec<Vec<f64>> = (0..bands.len())
            .map(|b| {
                let (centre, level) = (1.5 + 0.05 * b as f64, 10f64.powf(-0.3 * (b % 4) as f64));
                (0..len)
                    .map(|i| {
                        let t = i as f64 / rate;
                        level * (1e-3 + (-((t - centre) / 1.0).powi(2)).exp())
                    })
                    .collect()
            })
            .collect();
        // The raw signal: the bands' noise shaped by twice the targets (3 dB too loud), and
        // a tone below the bands, which must go.
        let doubled: Vec<Vec<f64>> = targets
            .iter()
            .map(|t| t.iter().map(|v| 2.0 * v).collect())
            .collect();
        let mut x = band_noise(&bands, &doubled, rate, 5).unwrap();
        for (i, v) in x.iter_mut().enumerate() {
            *v += 3.0 * (2.0 * PI * 30.0 * i as f64 / rate).sin();
        }
        let (y, report) = calibrate(&x, rate, &bands, &targets).unwrap();
        let spectrum = Spectrum::of(&y);
        let df = rate / spectrum.n as f64;
        // (the bands' own gains spread them by ~1/W_b, 50 dB down at 30 Hz)
        let tone = spectrum.analytic((29.5 / df) as usize..(30.5 / df) as usize);
        let left = tone.iter().map(|v| 0.5 * v.norm_sqr()).sum::<f64>() / len as f64;
        assert!(left < 1e-6 * 4.5, "the 30 Hz tone is left: {left} Pa²");
        // Each band's energy over the signal, and the signal's level over 0.25 s (the F
        // weighting's span), against the targets'. (A band's own level over 0.25 s is not a
        // measurable thing below ~100 Hz: B × 0.25 s is a few, and the gains spread each band
        // by ~1/W_b into its neighbours.)
        let w = (0.25 * rate) as usize;
        let total: Vec<f64> = y.iter().map(|v| v * v).collect();
        let mut wanted = vec![0.0; len];
        let mut worst_band = 0.0f64;
        for (band, target) in bands.iter().zip(&targets) {
            let z = spectrum.analytic(band_bins(band, spectrum.n, rate));
            let e: Vec<f64> = z.iter().map(|v| 0.5 * v.norm_sqr()).collect();
            let ratio = e.iter().sum::<f64>() / target.iter().sum::<f64>();
            worst_band = worst_band.max((10.0 * ratio.log10()).abs());
            for (s, t) in wanted.iter_mut().zip(target) {
                *s += t;
            }
        }
        let mut worst_level = 0.0f64;
        for start in (w..len - 2 * w).step_by(w / 2) {
            let got: f64 = total[start..start + w].iter().sum();
            let want: f64 = wanted[start..start + w].iter().sum();
            let db = 10.0 * (got / want).log10();
            worst_level = worst_level.max(db.abs());
        }
        assert!(
            worst_band < 1.0,
            "a band's energy is {worst_band} dB off its target's"
        );
        assert!(
            worst_level < 0.5,
            "the 0.25 s level is {worst_level} dB off the target's"
        );
        assert!(report.band_gain_db > 0.0 && report.level_gain_db > 0.0);
    }

    #[test]
    fn a_rate_that_does_not_resolve_the_bands_is_refused() {
        let bands = bands_between(100.0, 5000.0);
        let e = band_noise(&bands, &flat(&bands, 100), 8000.0, 1).unwrap_err();
        assert!(matches!(e, AudioError::Rate { .. }), "{e}");
        let bad = vec![vec![f64::NAN; 100]; bands.len()];
        assert!(matches!(
            calibrate(&[0.0; 100], 48_000.0, &bands, &bad),
            Err(AudioError::Target { .. })
        ));
    }
}
