//! What the history's kernels ([`crate::history`]) are fed with, from the pass-by's results:
//! the wheels' harmonics binned to the frequencies they are heard at, and the track's moving
//! vibration pattern of each band.
//!
//! - **Wheels.** A refined comb (f₀ below the history's bin) is heard in bins of `bin`
//!   harmonics at the bin's top frequency `b · bin · f₀`. The far field of a monopole grows as
//!   Ω²|Q|² and that of a dipole as Ω⁴|D|², so harmonic k's strength is scaled by
//!   `(k / (b bin))²` (or to the 4th power) into bin `b = ⌈k / bin⌉`. That keeps its energy; only
//!   its Doppler sweep moves, by less than one bin.
//! - **Track.** A band's energy E_b (of `noise@v`, Eq. 29) is spread by the moving pattern: each
//!   wheelset carries a share of the dynamic part `max(E_b − E_b,static, 0)` in proportion to the
//!   force power of the harmonics whose Doppler range `[f/(1 + M), f/(1 − M)]` reaches the band
//!   (equal shares when none does), and an equal share of the static line's part. The rail and
//!   the slab are spread separately; the track, which radiates them coherently, keeps its own
//!   energy on their joint shape.

use crate::history::Pattern;
use crate::passby::WheelPole;
use rnpipe_numerics::bands::Band;

/// The strengths `|Q|²` (or `|D|²`) of the bins `b = 1..=⌊k_max / bin⌋` (index b − 1): harmonic
/// k's `strength(k)` (both loadings added) scaled by `(k / (b bin))²` for a monopole,
/// `(k / (b bin))⁴` for a dipole. Harmonics above the last whole bin are left out.
pub fn binned_strengths(
    pole: WheelPole,
    k_max: usize,
    bin: usize,
    strength: impl Fn(usize) -> f64,
) -> Vec<f64> {
    assert!(bin > 0, "a bin holds at least one harmonic");
    let mut q2 = vec![0.0; k_max / bin];
    for k in 1..=bin * q2.len() {
        let b = k.div_ceil(bin);
        let ratio = k as f64 / (b * bin) as f64;
        let scale = match pole {
            WheelPole::Monopole => ratio.powi(2),
            WheelPole::DipoleY => ratio.powi(4),
        };
        q2[b - 1] += scale * strength(k);
    }
    q2
}

/// The harmonics `k_lo..=k_hi` of the comb `k f₀` whose Doppler range
/// `[k f₀ / (1 + M), k f₀ / (1 − M)]` reaches the band (k ≥ 1; empty when `k_hi < k_lo`).
pub fn harmonics_heard_in(band: &Band, mach: f64, f0: f64) -> (usize, usize) {
    (
        (band.lower_hz / (1.0 + mach) / f0).ceil().max(1.0) as usize,
        (band.upper_hz / (1.0 - mach) / f0).floor() as usize,
    )
}

/// The moving pattern of one band: wheelset l at `x0[l]` (m, t = 0) weighs
/// `max(E − E_static, 0) · w_l / Σw + E_static / L`, its force power `w_l` of the harmonics heard
/// in the band ([`harmonics_heard_in`]) taking `1 / L` each when they sum to zero; `decay` is the
/// band's energy decay rate 2α (1/m).
pub fn band_pattern(
    x0: &[f64],
    power: &[f64],
    energy: f64,
    static_energy: f64,
    decay: f64,
) -> Pattern {
    assert_eq!(x0.len(), power.len(), "one force power per wheelset");
    let nl = x0.len() as f64;
    let total: f64 = power.iter().sum();
    let dynamic = (energy - static_energy).max(0.0);
    let wheelsets = x0
        .iter()
        .zip(power)
        .map(|(x, w)| {
            let share = if total > 0.0 { w / total } else { 1.0 / nl };
            (*x, dynamic * share + static_energy / nl)
        })
        .collect();
    Pattern {
        wheelsets,
        energy_decay_per_m: decay,
    }
}

/// The track's history (rail and slab radiated coherently) from the rail's `rail` and the
/// slab's `slab`: their sum scaled from their energies `e_rail + e_slab` to the track's own
/// `e_track` (zero when both are silent).
pub fn coherent_track(
    rail: &[f64],
    slab: &[f64],
    e_rail: f64,
    e_slab: f64,
    e_track: f64,
) -> Vec<f64> {
    let scale = if e_rail + e_slab > 0.0 {
        e_track / (e_rail + e_slab)
    } else {
        0.0
    };
    rail.iter()
        .zip(slab)
        .map(|(a, b)| scale * (a + b))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Binning keeps the far field's energy: for a monopole, Σ_b Ω_b² q2_b equals Σ_k Ω_k² |Q_k|²
    /// (Ω_b the bin's frequency); for a dipole the same with Ω⁴.
    #[test]
    fn binning_keeps_the_far_fields_energy() {
        let strength = |k: usize| 1.0 / (1.0 + k as f64);
        let (k_max, bin) = (23, 4);
        for (pole, power) in [(WheelPole::Monopole, 2), (WheelPole::DipoleY, 4)] {
            let q2 = binned_strengths(pole, k_max, bin, strength);
            assert_eq!(q2.len(), 5);
            let heard: f64 = q2
                .iter()
                .enumerate()
                .map(|(i, q)| (((i + 1) * bin) as f64).powi(power) * q)
                .sum();
            let direct: f64 = (1..=20).map(|k| (k as f64).powi(power) * strength(k)).sum();
            assert!(
                (heard / direct - 1.0).abs() < 1e-14,
                "{pole:?}: {heard} vs {direct}"
            );
        }
        // One harmonic per bin: the strengths as given.
        assert_eq!(
            binned_strengths(WheelPole::Monopole, 3, 1, strength),
            vec![0.5, 1.0 / 3.0, 0.25]
        );
    }

    #[test]
    fn a_band_hears_the_harmonics_its_doppler_range_reaches() {
        let band = Band {
            nominal_hz: 1000.0,
            exact_hz: 1000.0,
            lower_hz: 891.0,
            upper_hz: 1122.0,
        };
        // M = 0.2 and f₀ = 10 Hz: 891/1.2 = 742.5 → k = 75; 1122/0.8 = 1402.5 → k = 140.
        assert_eq!(harmonics_heard_in(&band, 0.2, 10.0), (75, 140));
        // At rest: the band itself.
        assert_eq!(harmonics_heard_in(&band, 0.0, 10.0), (90, 112));
    }

    /// The pattern's weights sum to the band energy (when it exceeds the static part), the
    /// dynamic part follows the force power and the static part is shared equally.
    #[test]
    fn the_pattern_shares_the_band_energy() {
        let p = band_pattern(&[0.0, 2.5, 20.0], &[1.0, 3.0, 0.0], 10.0, 2.0, 0.1);
        let w: Vec<f64> = p.wheelsets.iter().map(|x| x.1).collect();
        assert!((w.iter().sum::<f64>() - 10.0).abs() < 1e-12);
        assert!(
            (w[0] - (2.0 + 2.0 / 3.0)).abs() < 1e-12 && (w[1] - (6.0 + 2.0 / 3.0)).abs() < 1e-12
        );
        assert!((w[2] - 2.0 / 3.0).abs() < 1e-12);
        assert_eq!(p.wheelsets[2].0, 20.0);
        // No force power heard in the band: equal shares.
        let q = band_pattern(&[0.0, 1.0], &[0.0, 0.0], 4.0, 0.0, 0.1);
        assert_eq!(q.wheelsets, vec![(0.0, 2.0), (1.0, 2.0)]);
        // A static part above the band energy (rounding): no negative dynamic part.
        let r = band_pattern(&[0.0, 1.0], &[1.0, 1.0], 1.0, 1.5, 0.1);
        assert_eq!(r.wheelsets, vec![(0.0, 0.75), (1.0, 0.75)]);
    }

    #[test]
    fn the_track_keeps_its_own_energy_on_the_joint_shape() {
        let t = coherent_track(&[1.0, 2.0], &[3.0, 0.0], 2.0, 6.0, 4.0);
        assert_eq!(t, vec![2.0, 1.0]);
        assert_eq!(coherent_track(&[0.0], &[0.0], 0.0, 0.0, 1.0), vec![0.0]);
    }
}
