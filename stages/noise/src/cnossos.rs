//! CNOSSOS-EU's rolling-noise source terms from a study (Directive (EU) 2015/996, Annex II,
//! Section 2.3.2, as amended by Directive (EU) 2021/1226).
//!
//! The directive writes the rolling-noise sound power of one vehicle in 1/3-octave band i
//! (dB re 1 pW) as two sources, the track's and the vehicle's,
//!
//! `L_W,0,TR,i = L_R,TOT,i + L_H,TR,i + 10 lg N_a`,  `L_W,0,VEH,i = L_R,TOT,i + L_H,VEH,i + 10 lg N_a`,
//!
//! N_a the vehicle's axles and `L_R,TOT,i = 10 lg(10^{L_r,TR,i/10} + 10^{L_r,VEH,i/10}) + A_3,i`
//! the total effective roughness (dB re 1 µm): the rail's and the wheel's roughness added in
//! energy, plus the contact filter A_3, each read at the wavelength `λ_i = v/f_i` of the band's
//! centre. L_H,TR and L_H,VEH are therefore the sound power per axle radiated per unit total
//! effective roughness: in dB re 1 pW for 1 µm, `L_H = L_W,axle − L_R,TOT`.
//!
//! A study gives the powers and the roughness that drove them; [`transfer_db`] inverts the
//! formula. The roughness of a study is a comb of harmonics `k f₀` (the Fourier-series method's
//! period); the pass-by integrals treat the comb as the density of its limit (hat functions of
//! unit area, [`crate::passby`]), and [`band_sum`] takes a comb into bands the same way.

use rnpipe_numerics::bands::Band;

/// The share of harmonic k's hat function (unit area, centred at `k f₀`, half-width f₀) that
/// lies in `[lower, upper]`: the weight with which the density form puts a harmonic into a band.
pub fn hat_share(k: usize, f0: f64, lower: f64, upper: f64) -> f64 {
    let cdf = |f: f64| {
        let u = (f - k as f64 * f0) / f0;
        if u <= -1.0 {
            0.0
        } else if u <= 0.0 {
            0.5 * (1.0 + u) * (1.0 + u)
        } else if u < 1.0 {
            1.0 - 0.5 * (1.0 - u) * (1.0 - u)
        } else {
            1.0
        }
    };
    (cdf(upper) - cdf(lower)).max(0.0)
}

/// `Σ_k values[k] · hat_share(k, f₀, band)` for k ≥ 1 (the static line k = 0 is not a density).
pub fn band_sum(values: &[f64], f0: f64, band: &Band) -> f64 {
    let k_lo = ((band.lower_hz / f0).floor() as usize)
        .saturating_sub(1)
        .max(1);
    let k_hi = ((band.upper_hz / f0).ceil() as usize + 1).min(values.len().saturating_sub(1));
    (k_lo..=k_hi)
        .map(|k| values[k] * hat_share(k, f0, band.lower_hz, band.upper_hz))
        .sum()
}

/// `10 lg(x / reference)`.
pub fn level_db(x: f64, reference: f64) -> f64 {
    10.0 * (x / reference).log10()
}

/// The reference sound power of the directive's levels, 1 pW.
pub const POWER_REFERENCE_W: f64 = 1e-12;
/// The reference roughness of the directive's levels, 1 µm (its mean square, m²).
pub const ROUGHNESS_REFERENCE_M2: f64 = 1e-12;

/// `L_H = L_W,0 − L_R,TOT − 10 lg N_a` (dB re 1 pW for 1 µm, per axle): the transfer function
/// from a vehicle's sound power level `l_w_db` (dB re 1 pW) and the total effective roughness
/// `l_r_db` (dB re 1 µm) that drove it.
pub fn transfer_db(l_w_db: f64, l_r_db: f64, axles_per_vehicle: f64) -> f64 {
    l_w_db - l_r_db - 10.0 * axles_per_vehicle.log10()
}

/// The directive's formula `L_W,0 = L_R,TOT + L_H + 10 lg N_a` (dB re 1 pW).
pub fn recombine_db(l_r_db: f64, l_h_db: f64, axles_per_vehicle: f64) -> f64 {
    l_r_db + l_h_db + 10.0 * axles_per_vehicle.log10()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rnpipe_numerics::bands::band;

    #[test]
    fn hats_share_a_harmonic_between_bands_and_keep_its_weight() {
        // A harmonic inside a band away from its edges is wholly in it; on an edge, half on each
        // side; over all bands, the comb's sum.
        let f0 = 3.0;
        assert_eq!(hat_share(10, f0, 0.0, 100.0), 1.0);
        assert!((hat_share(10, f0, 30.0, 100.0) - 0.5).abs() < 1e-15);
        assert!((hat_share(10, f0, 0.0, 30.0) - 0.5).abs() < 1e-15);
        assert!((hat_share(10, f0, 28.5, 31.5) - 0.75).abs() < 1e-15);
        let values: Vec<f64> = (0..400).map(|k| 1.0 + (k % 7) as f64).collect();
        let bands: Vec<Band> = (-3..=9).map(band).collect();
        let (lo, hi) = (bands[0].lower_hz, bands.last().unwrap().upper_hz);
        let total: f64 = bands.iter().map(|b| band_sum(&values, f0, b)).sum();
        let direct: f64 = (1..400).map(|k| values[k] * hat_share(k, f0, lo, hi)).sum();
        assert!((total / direct - 1.0).abs() < 1e-12, "{total} vs {direct}");
    }

    #[test]
    fn the_transfer_function_inverts_the_directive_formula() {
        let (l_r, n_a) = (7.3, 4.0);
        let l_w = 112.6;
        let l_h = transfer_db(l_w, l_r, n_a);
        assert!((l_h - (112.6 - 7.3 - 6.020_599_913_279_624)).abs() < 1e-12);
        assert!((recombine_db(l_r, l_h, n_a) - l_w).abs() < 1e-12);
        assert!((level_db(2e-12, POWER_REFERENCE_W) - 3.010_299_956_639_812).abs() < 1e-12);
    }
}
