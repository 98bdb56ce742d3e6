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

/// A band's part in the speed law of an overall level ([`slope_contributions`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlopeShare {
    /// Mean energy share of the band over the speeds, `w̄_b = mean_v E_b(v)/E(v)`.
    pub share: f64,
    /// The band's own slope `a_b` of `L_b = a_b lg V + b_b` ([`fit_log_speed`]); 0 for a band
    /// without energy.
    pub slope: f64,
    /// `w̄_b a_b` (dB per decade of speed).
    pub contribution: f64,
}

/// Which bands carry the slope of an overall level `L = 10 lg Σ_b E_b`: for band levels
/// `bands_db[b][v]` (dB) at `speeds`, each band's mean energy share, its own slope and their
/// product. Since `dL/d lg V = Σ_b (E_b/E) dL_b/d lg V` exactly, the contributions add up to the
/// overall slope to first order in how much the shares change over the speeds.
pub fn slope_contributions(speeds: &[f64], bands_db: &[Vec<f64>]) -> Vec<SlopeShare> {
    let nv = speeds.len();
    let total: Vec<f64> = (0..nv)
        .map(|v| bands_db.iter().map(|b| 10f64.powf(b[v] / 10.0)).sum())
        .collect();
    bands_db
        .iter()
        .map(|b| {
            let share = (0..nv)
                .map(|v| 10f64.powf(b[v] / 10.0) / total[v])
                .filter(|w| w.is_finite())
                .sum::<f64>()
                / nv as f64;
            let slope = if b.iter().all(|l| l.is_finite()) {
                fit_log_speed(speeds, b).0
            } else {
                0.0
            };
            SlopeShare {
                share,
                slope,
                contribution: share * slope,
            }
        })
        .collect()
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

    #[test]
    fn band_contributions_add_up_to_the_overall_slope() {
        // Three bands with their own speed laws.
        let laws = [(40.0, -50.0), (25.0, 0.0), (10.0, 30.0)];
        let level = |v: &[f64]| -> Vec<Vec<f64>> {
            laws.iter()
                .map(|(a, b)| v.iter().map(|x| a * x.log10() + b).collect())
                .collect()
        };
        let overall = |v: &[f64]| -> Vec<f64> {
            let b = level(v);
            (0..v.len())
                .map(|i| sum_db(&b.iter().map(|l| l[i]).collect::<Vec<_>>()))
                .collect()
        };
        // Over a narrow range the shares hardly change: the sum is the slope.
        let narrow = [299.0, 300.0, 301.0];
        let c = slope_contributions(&narrow, &level(&narrow));
        let a = fit_log_speed(&narrow, &overall(&narrow)).0;
        let sum: f64 = c.iter().map(|x| x.contribution).sum();
        assert!((sum - a).abs() < 1e-3, "{sum} vs {a}");
        assert!((c.iter().map(|x| x.share).sum::<f64>() - 1.0).abs() < 1e-12);
        for (x, (law, _)) in c.iter().zip(&laws) {
            assert!((x.slope - law).abs() < 1e-9);
        }
        // Bands of one law carry it in proportion to their shares, at any range.
        let wide = [200.0f64, 250.0, 300.0, 350.0, 400.0];
        let same: Vec<Vec<f64>> = [0.0, -3.0, -10.0]
            .iter()
            .map(|d| wide.iter().map(|x| 30.0 * x.log10() + d).collect())
            .collect();
        let c = slope_contributions(&wide, &same);
        let sum: f64 = c.iter().map(|x| x.contribution).sum();
        assert!((sum - 30.0).abs() < 1e-9, "{sum}");
        assert!((c[0].share / c[1].share - 10f64.powf(0.3)).abs() < 1e-9);
        // A band without energy carries nothing.
        let mut silent = same.clone();
        silent[2] = vec![f64::NEG_INFINITY; wide.len()];
        let c = slope_contributions(&wide, &silent);
        assert_eq!((c[2].share, c[2].contribution), (0.0, 0.0));
    }
}
