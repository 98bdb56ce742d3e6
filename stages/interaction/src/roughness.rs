//! Roughness: 1/3-octave wavelength spectra, the default synthesis of Section III.A, the contact
//! filter (Eq. 32) and the periodic narrow-band roughness of period N L (Eq. 10).
//!
//! The default synthesis (the paper's recipe; its measured spectrum is not published):
//! - wavelengths up to 0.5 m: the ISO 3095:2013 rail roughness limit (Figure 2 of the standard,
//!   17.1 dB at 40 cm down to −11.0 dB at 3.15 mm; held at 17.1 dB at 50 cm as CNOSSOS-EU does)
//!   combined incoherently with a typical disc-braked wheel, the CNOSSOS-EU Table G-1a spectrum
//!   for non-tread-braked wheels (Directive (EU) 2015/996, Annex II, Appendix G);
//! - wavelengths from 2 m: the ERRI B176 ("ORE") low-level vertical track irregularity, the
//!   one-sided PSD `S(Ω) = A Ω_c² / ((Ω² + Ω_r²)(Ω² + Ω_c²))` with A = 4.032e-7 m rad,
//!   Ω_c = 0.8246 rad/m, Ω_r = 0.0206 rad/m, integrated over each band;
//! - between 0.5 m and 2 m the level in dB is linear in the wavelength (as the paper says).
//!
//! Narrow band: component q of `z(X) = Σ_q z_q e^{i2πqX/(NL)}` has wavelength NL/|q|. A smooth
//! density (band levels interpolated linearly in dB against log wavelength) gives each harmonic
//! its share, then each band is scaled so that its harmonics carry exactly the band's mean
//! square (`Σ_{q in band, both signs} |z_q|² = r_b²`). `z_{−q} = conj(z_q)`; phases are
//! uniform from a SplitMix64 stream of the seed (a fixed, documented generator, so that a seed
//! gives the same roughness in every version).

use num_complex::Complex64 as C64;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// A 1/3-octave wavelength spectrum: band centre wavelengths (m, any order) and levels
/// (dB re 1 µm).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BandSpectrum {
    /// Centre wavelengths (m).
    pub wavelengths_m: Vec<f64>,
    /// Levels (dB re 1 µm).
    pub levels_db: Vec<f64>,
}

/// ISO 3095:2013 rail roughness limit (Figure 2): wavelength (cm), level (dB re 1 µm).
pub const ISO3095_LIMIT: [(f64, f64); 22] = [
    (40.0, 17.1),
    (31.5, 15.0),
    (25.0, 13.0),
    (20.0, 11.0),
    (16.0, 9.0),
    (12.5, 7.0),
    (10.0, 4.9),
    (8.0, 2.9),
    (6.3, 0.9),
    (5.0, -1.1),
    (4.0, -3.2),
    (3.15, -5.0),
    (2.5, -5.6),
    (2.0, -6.2),
    (1.6, -6.8),
    (1.25, -7.4),
    (1.0, -8.0),
    (0.8, -8.6),
    (0.63, -9.2),
    (0.5, -9.8),
    (0.4, -10.4),
    (0.315, -11.0),
];

/// CNOSSOS-EU Table G-1a wheel roughness, non-tread braked (disc brakes): wavelength (mm),
/// level (dB re 1 µm), from 500 mm down to 3.2 mm.
pub const CNOSSOS_DISC_WHEEL: [(f64, f64); 24] = [
    (500.0, -5.9),
    (400.0, -5.9),
    (315.0, -5.9),
    (250.0, 2.3),
    (200.0, 2.8),
    (160.0, 2.6),
    (120.0, 1.2),
    (100.0, 2.1),
    (80.0, 0.9),
    (63.0, -0.3),
    (50.0, -1.6),
    (40.0, -2.9),
    (31.5, -4.9),
    (25.0, -7.0),
    (20.0, -8.6),
    (16.0, -9.3),
    (12.0, -9.5),
    (10.0, -10.1),
    (8.0, -10.3),
    (6.3, -10.3),
    (5.0, -10.8),
    (4.0, -10.9),
    (3.2, -9.5),
    (2.5, -9.5),
];

/// Exact 1/3-octave (base-10) band centre `10^{k/10}` m nearest to a nominal wavelength.
impl BandSpectrum {
    /// The level (dB re 1 µm) at wavelength λ (m): linear in lg λ between the band centres,
    /// flat beyond the ends (the interpolation [`harmonic_amplitudes`] uses).
    pub fn level_db(&self, lambda_m: f64) -> f64 {
        interp(&self.log_table(), lambda_m.log10())
    }

    /// `(lg λ, level)` in ascending λ.
    pub(crate) fn log_table(&self) -> Vec<(f64, f64)> {
        let mut t: Vec<(f64, f64)> = self
            .wavelengths_m
            .iter()
            .map(|l| l.log10())
            .zip(self.levels_db.iter().copied())
            .collect();
        t.sort_by(|a, b| a.0.total_cmp(&b.0));
        t
    }
}

pub(crate) fn exact(nominal_m: f64) -> f64 {
    10f64.powf((10.0 * nominal_m.log10()).round() / 10.0)
}

/// Linear interpolation of a table (x ascending) with flat extension.
pub(crate) fn interp(table: &[(f64, f64)], x: f64) -> f64 {
    if x <= table[0].0 {
        return table[0].1;
    }
    for w in table.windows(2) {
        if x <= w[1].0 {
            let t = (x - w[0].0) / (w[1].0 - w[0].0);
            return w[0].1 + t * (w[1].1 - w[0].1);
        }
    }
    table[table.len() - 1].1
}

/// Band level (dB re 1 µm) of the ERRI B176 low-level vertical irregularity in the 1/3-octave
/// band of centre wavelength λ.
pub fn erri_low_level_db(lambda_m: f64) -> f64 {
    let (a, wc, wr) = (4.032e-7, 0.8246, 0.0206);
    let s = |w: f64| a * wc * wc / ((w * w + wr * wr) * (w * w + wc * wc));
    let w0 = 2.0 * PI / lambda_m;
    let (lo, hi) = (w0 * 10f64.powf(-0.05), w0 * 10f64.powf(0.05));
    // Gauss–Legendre, 8 points, on a log scale: smooth integrand.
    let x = [
        -0.960_289_856_497_536,
        -0.796_666_477_413_627,
        -0.525_532_409_916_329,
        -0.183_434_642_495_650,
        0.183_434_642_495_650,
        0.525_532_409_916_329,
        0.796_666_477_413_627,
        0.960_289_856_497_536,
    ];
    let wts = [
        0.101_228_536_290_376,
        0.222_381_034_453_374,
        0.313_706_645_877_887,
        0.362_683_783_378_362,
        0.362_683_783_378_362,
        0.313_706_645_877_887,
        0.222_381_034_453_374,
        0.101_228_536_290_376,
    ];
    let (u0, u1) = (lo.ln(), hi.ln());
    let ms: f64 = x
        .iter()
        .zip(wts)
        .map(|(xi, wi)| {
            let u = 0.5 * (u0 + u1) + 0.5 * (u1 - u0) * xi;
            let w = u.exp();
            0.5 * (u1 - u0) * wi * s(w) * w
        })
        .sum();
    10.0 * (ms / 1e-12).log10()
}

/// How the default synthesis joins its short-wave part (up to 0.5 m) to the ERRI B176
/// spectrum (from 2 m).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Join {
    /// The level in dB linear in the wavelength λ (the paper's words, Section III.A).
    #[default]
    Wavelength,
    /// The level in dB linear in lg λ: the same end levels, the straight line of a
    /// 1/3-octave band plot.
    LogWavelength,
}

impl Join {
    /// The fraction of the way from 0.5 m (`lo`) to 2 m (`hi`) at λ.
    pub(crate) fn fraction(self, lam: f64, lo: f64, hi: f64) -> f64 {
        match self {
            Join::Wavelength => (lam - lo) / (hi - lo),
            Join::LogWavelength => (lam / lo).ln() / (hi / lo).ln(),
        }
    }
}

/// The default combined (rail + wheel) roughness spectrum, 3.15 mm to 10 m, joined between
/// 0.5 m and 2 m as the paper says ([`Join::Wavelength`]).
pub fn default_combined() -> BandSpectrum {
    synthesis(Join::Wavelength)
}

/// The default synthesis (module docs) with the join `join` between 0.5 m and 2 m.
pub fn synthesis(join: Join) -> BandSpectrum {
    let mut rail: Vec<(f64, f64)> = ISO3095_LIMIT
        .iter()
        .map(|&(cm, l)| (exact(cm / 100.0), l))
        .collect();
    rail.push((exact(0.5), 17.1));
    rail.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut wheel: Vec<(f64, f64)> = CNOSSOS_DISC_WHEEL
        .iter()
        .map(|&(mm, l)| (exact(mm / 1000.0), l))
        .collect();
    wheel.sort_by(|a, b| a.0.total_cmp(&b.0));
    let at_short = |lam: f64| {
        let r = interp(&rail, lam);
        let w = interp(&wheel, lam);
        10.0 * (10f64.powf(r / 10.0) + 10f64.powf(w / 10.0)).log10()
    };
    joined_to_long_waves(at_short, -25, join)
}

/// The bands `10^{k/10}` m from `k0` to 10 m: `short(λ)` up to 0.5 m, the ERRI B176 low level
/// from 2 m, and `join` between the two (the synthesis' recipe, Section III.A).
pub(crate) fn joined_to_long_waves(
    short: impl Fn(f64) -> f64,
    k0: i32,
    join: Join,
) -> BandSpectrum {
    let mut out = BandSpectrum {
        wavelengths_m: vec![],
        levels_db: vec![],
    };
    let (e05, e2) = (exact(0.5), exact(2.0));
    let (s05, s2) = (short(e05), erri_low_level_db(e2));
    for k in k0..=10 {
        let lam = 10f64.powf(k as f64 / 10.0);
        let level = if lam <= e05 * (1.0 + 1e-9) {
            short(lam)
        } else if lam >= e2 * (1.0 - 1e-9) {
            erri_low_level_db(lam)
        } else {
            s05 + (s2 - s05) * join.fraction(lam, e05, e2)
        };
        out.wavelengths_m.push(lam);
        out.levels_db.push(level);
    }
    out
}

/// Where the roughness comes from: the default synthesis (computed where it is used, so that
/// cache keys hold the choice, not floating-point results) or a user's rail and wheel tables.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum RoughnessSource {
    /// [`default_combined`] (the paper's join).
    Default,
    /// [`synthesis`] with another join (a variant of its own, so that `Default`'s cache keys
    /// stay what they are).
    Synthesis(Join),
    /// Published rail and wheel spectra by name ([`crate::roughness_classes`]).
    Named(crate::roughness_classes::NamedRoughness),
    /// Rail and wheel spectra, combined incoherently.
    Tables {
        /// Rail.
        rail: BandSpectrum,
        /// Wheel.
        wheel: BandSpectrum,
    },
}

impl RoughnessSource {
    /// The combined spectrum.
    pub fn combined(&self) -> BandSpectrum {
        match self {
            RoughnessSource::Default => default_combined(),
            RoughnessSource::Synthesis(join) => synthesis(*join),
            RoughnessSource::Named(named) => named.combined(),
            RoughnessSource::Tables { rail, wheel } => combine(rail, wheel),
        }
    }
}

/// Combine rail and wheel spectra incoherently on the rail's band centres.
pub fn combine(rail: &BandSpectrum, wheel: &BandSpectrum) -> BandSpectrum {
    let tw = wheel.log_table();
    BandSpectrum {
        wavelengths_m: rail.wavelengths_m.clone(),
        levels_db: rail
            .wavelengths_m
            .iter()
            .zip(&rail.levels_db)
            .map(|(l, r)| {
                let w = interp(&tw, l.log10());
                10.0 * (10f64.powf(r / 10.0) + 10f64.powf(w / 10.0)).log10()
            })
            .collect(),
    }
}

/// Contact filter of Eq. 32 (dB, to be subtracted): `20 lg(1 + 0.25π (2πa/λ)³)`.
pub fn contact_filter_db(lambda_m: f64, a_m: f64) -> f64 {
    20.0 * (1.0 + 0.25 * PI * (2.0 * PI * a_m / lambda_m).powi(3)).log10()
}

/// SplitMix64: the phase generator (Steele, Lea & Flood 2014), fixed here for reproducibility.
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A stream from a seed.
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }
    /// Next 64 bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The contact filter applied to the roughness.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum ContactFilter {
    /// None.
    None,
    /// Eq. 32 with the contact half-length a (m).
    Eq32 {
        /// Half-length of the contact patch along the track (m).
        a_m: f64,
    },
    /// A user's table `(wavelength m, attenuation dB)`, interpolated in log wavelength (flat
    /// outside).
    Table(Vec<(f64, f64)>),
}

impl ContactFilter {
    /// Attenuation (dB, ≥ 0 means reduction) at wavelength λ.
    pub fn db(&self, lambda_m: f64) -> f64 {
        match self {
            ContactFilter::None => 0.0,
            ContactFilter::Eq32 { a_m } => contact_filter_db(lambda_m, *a_m),
            ContactFilter::Table(t) => {
                let mut t: Vec<(f64, f64)> = t.iter().map(|(l, d)| (l.log10(), *d)).collect();
                t.sort_by(|a, b| a.0.total_cmp(&b.0));
                interp(&t, lambda_m.log10())
            }
        }
    }
}

/// Amplitudes `|z_q|` (m) for q = 1..=q_max of a roughness of period `period_m`, from a band
/// spectrum, with the contact filter applied per harmonic.
pub fn harmonic_amplitudes(
    spec: &BandSpectrum,
    period_m: f64,
    q_max: usize,
    filter: &ContactFilter,
) -> Vec<f64> {
    let t = spec.log_table();
    let dln = 0.1 * std::f64::consts::LN_10;
    let ms = |db: f64| (1e-6 * 10f64.powf(db / 20.0)).powi(2);
    // Smooth density share: 2|z_q|² = G(ln k_q) ln((q + ½)/(q − ½)).
    let mut two_z2: Vec<f64> = (1..=q_max)
        .map(|q| {
            let lam = period_m / q as f64;
            let g = ms(interp(&t, lam.log10())) / dln;
            g * ((q as f64 + 0.5) / (q as f64 - 0.5)).ln()
        })
        .collect();
    // Scale each band to its exact mean square.
    for (lam_b, db) in spec.wavelengths_m.iter().zip(&spec.levels_db) {
        let (lo, hi) = (lam_b * 10f64.powf(-0.05), lam_b * 10f64.powf(0.05));
        let idx: Vec<usize> = (0..q_max)
            .filter(|&i| {
                let lam = period_m / (i + 1) as f64;
                lam > lo && lam <= hi
            })
            .collect();
        let sum: f64 = idx.iter().map(|&i| two_z2[i]).sum();
        if sum > 0.0 {
            let s = ms(*db) / sum;
            for &i in &idx {
                two_z2[i] *= s;
            }
        }
    }
    (0..q_max)
        .map(|i| {
            let lam = period_m / (i + 1) as f64;
            let filt = 10f64.powf(-filter.db(lam) / 20.0);
            (0.5 * two_z2[i]).sqrt() * filt
        })
        .collect()
}

/// Complex harmonics `z_q`, q = −q_max..=q_max (index q + q_max), with uniform random phases.
pub fn harmonics(amplitudes: &[f64], seed: u64) -> Vec<C64> {
    let q_max = amplitudes.len();
    let mut rng = SplitMix64::new(seed);
    let mut z = vec![C64::new(0.0, 0.0); 2 * q_max + 1];
    for q in 1..=q_max {
        let phi = 2.0 * PI * rng.next_f64();
        let v = C64::from_polar(amplitudes[q - 1], phi);
        z[q_max + q] = v;
        z[q_max - q] = v.conj();
    }
    z
}

/// Symmetric and antisymmetric roughness `0.5 (z_R ± z_L)` of independent right and left rails
/// (seeds `seed` and `seed + 1`) with the same spectrum.
pub fn symmetric_antisymmetric(amplitudes: &[f64], seed: u64) -> (Vec<C64>, Vec<C64>) {
    let r = harmonics(amplitudes, seed);
    let l = harmonics(amplitudes, seed.wrapping_add(1));
    (
        r.iter().zip(&l).map(|(a, b)| 0.5 * (a + b)).collect(),
        r.iter().zip(&l).map(|(a, b)| 0.5 * (a - b)).collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn band_energy_is_kept_and_the_spectrum_is_conjugate_symmetric() {
        let spec = default_combined();
        let period = 8.0 * 6.5;
        let q_max = 20_000;
        let amp = harmonic_amplitudes(&spec, period, q_max, &ContactFilter::None);
        // Every band fully inside the harmonic range holds its level exactly.
        for (lam, db) in spec.wavelengths_m.iter().zip(&spec.levels_db) {
            if *lam > period / 4.0 || *lam < period / q_max as f64 * 2.0 {
                continue;
            }
            let (lo, hi) = (lam * 10f64.powf(-0.05), lam * 10f64.powf(0.05));
            let ms: f64 = (1..=q_max)
                .filter(|&q| {
                    let l = period / q as f64;
                    l > lo && l <= hi
                })
                .map(|q| 2.0 * amp[q - 1].powi(2))
                .sum();
            let level = 10.0 * (ms / 1e-12).log10();
            assert!((level - db).abs() < 1e-9, "{lam}: {level} vs {db}");
        }
        let z = harmonics(&amp, 7);
        for q in 1..=q_max {
            assert_eq!(z[q_max + q], z[q_max - q].conj());
            assert!((z[q_max + q].norm() - amp[q - 1]).abs() < 1e-18);
        }
        // The same seed gives the same phases; another seed does not.
        assert_eq!(harmonics(&amp, 7), z);
        assert_ne!(harmonics(&amp, 8), z);
    }

    #[test]
    fn the_two_joins_meet_the_same_ends_and_differ_by_their_abscissa() {
        let (lin, log) = (synthesis(Join::Wavelength), synthesis(Join::LogWavelength));
        assert_eq!(lin, default_combined());
        let at = |s: &BandSpectrum, k: i32| s.levels_db[(k + 25) as usize];
        // Outside 0.5-2 m (k = -3 and 3 are the ends) the two are one spectrum.
        for k in (-25..=-3).chain(3..=10) {
            assert_eq!(at(&lin, k), at(&log, k), "10^{k}/10 m");
        }
        let (lo, hi) = (at(&lin, -3), at(&lin, 3));
        let (e05, e2) = (10f64.powf(-0.3), 10f64.powf(0.3));
        for k in -2..=2 {
            let lam = 10f64.powf(k as f64 / 10.0);
            let t_lin = (lam - e05) / (e2 - e05);
            let t_log = (k as f64 + 3.0) / 6.0;
            assert!((at(&lin, k) - (lo + (hi - lo) * t_lin)).abs() < 1e-12);
            assert!((at(&log, k) - (lo + (hi - lo) * t_log)).abs() < 1e-12);
        }
        // 1 m, the geometric middle: halfway in lg λ, a third of the way in λ.
        assert!((at(&log, 0) - 0.5 * (lo + hi)).abs() < 1e-12);
        assert!(((at(&lin, 0) - lo) / (hi - lo) - (1.0 - e05) / (e2 - e05)).abs() < 1e-12);
    }

    #[test]
    fn default_synthesis_joins_its_pieces() {
        let s = default_combined();
        let at = |lam: f64| {
            let i = s
                .wavelengths_m
                .iter()
                .position(|l| (l / lam - 1.0).abs() < 0.01)
                .unwrap();
            s.levels_db[i]
        };
        // 10 cm: ISO 4.9 dB with the wheel's 2.1 dB: 10 lg(10^0.49 + 10^0.21) = 6.73 dB.
        assert!((at(0.1) - 6.735).abs() < 0.01, "{}", at(0.1));
        // 2 m and beyond: the ERRI low level; 1 m halfway-ish between.
        assert!((at(10f64.powf(0.3)) - erri_low_level_db(10f64.powf(0.3))).abs() < 1e-12);
        let (a, b, c) = (at(10f64.powf(-0.3)), at(1.0), at(10f64.powf(0.3)));
        assert!(a < b && b < c, "{a} {b} {c}");
    }

    #[test]
    fn contact_filter_limits() {
        // Long waves pass; at λ = 2πa the filter is 20 lg(1 + π/4) = 5.03 dB.
        assert!(contact_filter_db(10.0, 0.00672) < 1e-6);
        let a = 0.00672;
        assert!(
            (contact_filter_db(2.0 * PI * a, a) - 20.0 * (1.0 + 0.25 * PI).log10()).abs() < 1e-12
        );
    }
}
