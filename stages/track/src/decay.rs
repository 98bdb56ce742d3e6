//! Track decay rates from transfer receptances along the rail, the EN 15461 way:
//!
//! `Δ = 10 lg(e) / Σ_{n=0}^{N} (|A(x_n)|² / |A(x_0)|²) Δx_n` (dB/m), with `A(x_n)` the band-averaged
//! transfer receptance from the excitation point `x_0 = 0` to the response point `x_n`, and
//! `Δx_n` the length each point represents (half the distance to its neighbours). For a single
//! wave `|A|² ∝ e^{−2κx}` the sum tends to `1/(2κ)` and Δ to `8.686 κ`.
//!
//! The measurement excites one rail of a stationary track ([`single_rail_receptances`]) and
//! averages `|A|²` over each 1/3-octave band at [`band_frequencies`].

use crate::moving::{receptance_at, BetaQuadrature, ReceptanceRequest};
use crate::periodic::{Loading, SeatModes, Track};
use num_complex::Complex64 as C64;

/// `n` frequencies of a band `[lower, upper]` (Hz) for its average: the centres, on a log
/// scale, of n equal log sub-bands, `f_i = lower (upper/lower)^{(i + 1/2)/n}`.
pub fn band_frequencies(lower_hz: f64, upper_hz: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| lower_hz * (upper_hz / lower_hz).powf((i as f64 + 0.5) / n as f64))
        .collect()
}

/// Stationary transfer receptances (m/N) at angular frequency ω from a load on one rail to the
/// `probes` (x', X) on that rail: the half-sum of the symmetric and antisymmetric loadings (the
/// other rail unloaded), as a decay measurement excites the track.
pub fn single_rail_receptances(
    track: &Track,
    seats: Option<&SeatModes>,
    quadrature: BetaQuadrature,
    probes: &[(f64, f64)],
    omega: f64,
) -> Vec<C64> {
    let mut sum = vec![C64::new(0.0, 0.0); probes.len()];
    for loading in [Loading::Symmetric, Loading::Antisymmetric] {
        let req = ReceptanceRequest {
            track,
            seats,
            speed: 0.0,
            loading,
            x_primes: &[],
            j_max: 0,
            probes,
            quadrature,
        };
        for (s, v) in sum.iter_mut().zip(&receptance_at(&req, omega).probes) {
            *s += 0.5 * v;
        }
    }
    sum
}

/// Response positions (m from the excitation point) on the EN 15461-style grid: every half
/// fastener spacing to 4 d, then widening to 66 d (excitation and response at mid-span points and
/// above fasteners alternately).
pub fn en15461_positions(d: f64) -> Vec<f64> {
    let steps = [
        0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0, 12.0, 14.0, 16.0,
        20.0, 24.0, 30.0, 36.0, 42.0, 48.0, 54.0, 66.0,
    ];
    steps.iter().map(|s| s * d).collect()
}

/// Decay rate (dB/m) from band-averaged `|A(x_n)|²` at `positions` (ascending, first is 0).
pub fn decay_rate(mag2: &[f64], positions: &[f64]) -> f64 {
    let n = positions.len();
    let mut sum = 0.0;
    for i in 0..n {
        let left = if i == 0 {
            0.0
        } else {
            positions[i] - positions[i - 1]
        };
        let right = if i + 1 == n {
            0.0
        } else {
            positions[i + 1] - positions[i]
        };
        sum += mag2[i] / mag2[0] * 0.5 * (left + right);
    }
    10.0 * std::f64::consts::LOG10_E / sum
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn band_frequencies_split_the_band_evenly_on_a_log_scale() {
        let f = band_frequencies(891.0, 1122.0, 4);
        let r = (1122.0f64 / 891.0).powf(0.25);
        assert!((f[0] / 891.0 - r.sqrt()).abs() < 1e-14);
        for w in f.windows(2) {
            assert!((w[1] / w[0] / r - 1.0).abs() < 1e-14);
        }
        assert!((f[3] * r.sqrt() / 1122.0 - 1.0).abs() < 1e-14);
    }

    #[test]
    fn single_exponential_wave_gives_its_decay() {
        let pos = en15461_positions(0.65);
        for &db_per_m in &[0.5, 2.0, 10.0] {
            let kappa = db_per_m / 8.686;
            let m2: Vec<f64> = pos.iter().map(|x| (-2.0 * kappa * x).exp()).collect();
            let got = decay_rate(&m2, &pos);
            // Trapezoidal sum of a decaying exponential: within a few per cent on this grid.
            assert!((got / db_per_m - 1.0).abs() < 0.06, "{db_per_m}: {got}");
        }
    }
}
