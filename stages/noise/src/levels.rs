//! Levels from pressure spectra at a ground-fixed receiver (Section II.F).
//!
//! Conventions: the pressure p(t) is real; its spectrum `p̂(f) = ∫ p e^{−i2πft} dt` (Eq. 12) is
//! given for f > 0 (the negative frequencies are conjugates), so Parseval reads
//! `∫ p² dt = 2 ∫_0^∞ |p̂(f)|² df`. The equivalent level over the passing time T is
//! `L_eq,T = 10 lg(∫ p² dt / (T p_ref²))`, p_ref = 20 µPa: the whole pass-by's energy spread
//! over T (the train's length over its speed, or 9.5 m / V for the four-wheelset group). Band
//! levels restrict the f integral to the band. Independent sources (wheelsets, force harmonics,
//! the wheel against the track) add in energy (Eqs. 30–31).

use num_complex::Complex64 as C64;
use rnpipe_numerics::bands::Band;
use rnpipe_numerics::quadrature::{integrate_adaptive, AdaptiveOptions};

/// Reference pressure (Pa).
pub const P_REF: f64 = 2e-5;

/// `∫ p² dt` (Pa² s) carried by the band [f_lo, f_hi]: `2 ∫ |p̂|² df` for the one-sided spectral
/// density `spectrum(f) = |p̂(f)|²` (Pa² s²), by adaptive Gauss–Kronrod with extra breakpoints
/// (the Doppler edges, where a moving source's spectrum has integrable logarithmic peaks,
/// `|K₀(κr)|² ~ ln²|f − f_e|`).
///
/// Each panel [a, b] between breakpoints is mapped by `f = a + (b − a) s(t)`, t ∈ [0, 1], with
/// the quintic `s(t) = t³(10 − 15t + 6t²)`, `s'(t) = 30t²(1 − t)²`: the logarithmic peaks at the
/// panel ends become `t² ln² t`, which the rule resolves in a few panels instead of bisecting
/// towards each edge (a smooth integrand stays smooth).
pub fn band_energy(spectrum: impl Fn(f64) -> f64, f_lo: f64, f_hi: f64, breaks: &[f64]) -> f64 {
    let mut bps = vec![f_lo];
    bps.extend(breaks.iter().copied().filter(|b| *b > f_lo && *b < f_hi));
    bps.push(f_hi);
    bps.sort_by(f64::total_cmp);
    // Panel i is t ∈ [i, i + 1].
    let panels: Vec<f64> = (0..bps.len()).map(|i| i as f64).collect();
    let (v, _) = integrate_adaptive(
        |t, out| {
            let i = (t.floor() as usize).min(bps.len() - 2);
            let (a, b) = (bps[i], bps[i + 1]);
            let u = t - i as f64;
            let s = u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
            let ds = 30.0 * u * u * (1.0 - u) * (1.0 - u);
            out[0] = C64::new(spectrum(a + (b - a) * s) * (b - a) * ds, 0.0);
        },
        &panels,
        1,
        AdaptiveOptions {
            rel_tol: 1e-8,
            abs_tol: 0.0,
            max_panels: 100_000,
        },
    );
    2.0 * v[0].re
}

/// `L_eq,T` (dB re 20 µPa) of the energy `∫ p² dt` spread over T (s).
pub fn leq_db(energy: f64, t: f64) -> f64 {
    10.0 * (energy / (t * P_REF * P_REF)).log10()
}

/// Energetic sum of levels (dB).
pub fn sum_db(levels: &[f64]) -> f64 {
    10.0 * levels
        .iter()
        .map(|l| 10f64.powf(l / 10.0))
        .sum::<f64>()
        .log10()
}

/// A-weighted overall level from 1/3-octave band levels: `10 lg Σ 10^{(L_b + A(f_b))/10}`, the
/// weighting at each band's exact mid-band frequency (IEC 61672-1 Table 3 practice).
pub fn a_weighted_total_db(bands: &[Band], levels: &[f64]) -> f64 {
    let w: Vec<f64> = bands
        .iter()
        .zip(levels)
        .map(|(b, l)| l + crate::weighting::a_weighting_db(b.exact_hz))
        .collect();
    sum_db(&w)
}

/// Least-squares fit `L = a lg V + b` over speeds V (any unit: b shifts) (Table 2).
pub fn fit_log_speed(speeds: &[f64], levels: &[f64]) -> (f64, f64) {
    let n = speeds.len() as f64;
    let x: Vec<f64> = speeds.iter().map(|v| v.log10()).collect();
    let mx = x.iter().sum::<f64>() / n;
    let my = levels.iter().sum::<f64>() / n;
    let sxy: f64 = x.iter().zip(levels).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = x.iter().map(|x| (x - mx) * (x - mx)).sum();
    let a = sxy / sxx;
    (a, my - a * mx)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sums_and_fits() {
        // Two equal independent sources: +3.01 dB; a 10 dB weaker one adds 0.41 dB.
        assert!((sum_db(&[70.0, 70.0]) - 73.0103).abs() < 1e-4);
        assert!((sum_db(&[70.0, 60.0]) - 70.4139).abs() < 1e-4);
        // The fit recovers a synthetic speed law.
        let v = [200.0, 250.0, 300.0, 350.0];
        let l: Vec<f64> = v.iter().map(|v: &f64| 27.5 * v.log10() + 21.0).collect();
        let (a, b) = fit_log_speed(&v, &l);
        assert!((a - 27.5).abs() < 1e-10 && (b - 21.0).abs() < 1e-9);
        // A flat spectrum of 1 Pa² s² over 1 Hz carries 2 Pa² s; over 1 s that is 10 lg(2/4e-10).
        // Logarithmic peaks at an inner break: ∫₀¹ ln²x dx = 2 on each side.
        let peaks = band_energy(
            |f: f64| (f - 100.0).abs().ln().powi(2),
            99.0,
            101.0,
            &[100.0],
        );
        assert!((peaks - 8.0).abs() < 1e-7, "{peaks}");
        let e = band_energy(|_| 1.0, 100.0, 101.0, &[]);
        assert!((e - 2.0).abs() < 1e-12);
        assert!((leq_db(e, 1.0) - 10.0 * (2.0f64 / 4e-10).log10()).abs() < 1e-12);
    }
}
