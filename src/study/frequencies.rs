//! The study's two frequency reaches. The receiver's bands run from `frequency_min_hz` to
//! `frequency_max_hz` (nominal), so every receiver-side grid (the track's radiation tables) ends at
//! the top band's exact upper edge. The sources move: a harmonic of the forces is heard
//! Doppler-shifted, so the forces and everything that feeds them (the wheel and track receptances,
//! the wheelset's modes, the wheel's radiation) reach the *source ceiling* of each speed,
//! [`rnpipe_noise::passby::source_frequency_ceiling`] (7.4 kHz for the 5 kHz band at 400 km/h).

use super::config::{SourceReach, StudyConfig};
use crate::config::Validator;

/// The exact upper edge of the top band (Hz): the reach of the receiver-side grids.
pub fn band_top_edge_hz(c: &StudyConfig) -> f64 {
    let s = &c.study;
    rnpipe_numerics::bands::top_edge_hz(s.frequency_min_hz, s.frequency_max_hz)
        .unwrap_or(s.frequency_max_hz)
}

/// The highest source frequency (Hz) at `speed_kmh`: the forces, the track's moving-load
/// receptance and the wheel's power reach it. `"auto"`: the source ceiling of the top band
/// ([`rnpipe_noise::passby::source_frequency_ceiling`]) plus the reach of the Fourier-series
/// coupling, `J f_sp` (each force harmonic is coupled to those `j f_sp` away, |j| ≤ J, so the
/// forces up to the ceiling do not feel where the system is cut).
pub fn source_max_hz(c: &StudyConfig, speed_kmh: f64) -> f64 {
    match c.study.source_frequency_max_hz {
        SourceReach::Fixed(f) => f,
        SourceReach::Auto => {
            let top = band_top_edge_hz(c);
            let r = &c.track;
            let n = &c.noise;
            let beta_cut = rnpipe_noise::track_field::beta_cut(
                top,
                r.rail_density_kg_per_m3 * r.rail_area_m2,
                r.rail_youngs_modulus_pa * r.rail_second_moment_m4,
                n.beta_min_per_m,
                n.beta_bending_factor,
            );
            let v = speed_kmh / 3.6;
            let coupling = c.track.numerics.space_harmonics as f64 * v / c.track.bay_length_m;
            rnpipe_noise::passby::source_frequency_ceiling(
                top,
                v,
                c.air.sound_speed_m_per_s,
                beta_cut,
            ) + coupling
        }
    }
}

/// The force harmonics at `speed_kmh` with `bays` bays per roughness period N: their spacing
/// `f₀ = c/(M N L)` (Hz, M the comb refinement) and the highest k, whole periods `σ M N`
/// reaching [`source_max_hz`]. `wheel.power@v` and `noise.wheel_transfer@v` are computed at
/// exactly these `k f₀`, where `forces@v` puts its comb.
pub fn force_harmonics(c: &StudyConfig, speed_kmh: f64, bays: u32) -> (f64, usize) {
    let nb = bays * c.study.comb_refinement;
    let df = speed_kmh / 3.6 / c.track.bay_length_m / nb as f64;
    let f_top = source_max_hz(c, speed_kmh);
    (df, (f_top / df / nb as f64).ceil() as usize * nb as usize)
}

/// The highest source frequency over the study's speeds (Hz): the reach of the speed-independent
/// source nodes (the wheelset's modes, the wheel's radiation).
pub fn source_max_all_hz(c: &StudyConfig) -> f64 {
    c.study
        .speeds_kmh
        .iter()
        .map(|v| source_max_hz(c, *v))
        .fold(c.study.frequency_max_hz, f64::max)
}

/// `study.source_frequency_max_hz`: a fixed reach lies in `[frequency_max_hz, 40 kHz]`.
pub(crate) fn check_source_reach(v: &mut Validator<'_>, c: &StudyConfig) {
    if let SourceReach::Fixed(f) = c.study.source_frequency_max_hz {
        v.check(
            f.is_finite() && f >= c.study.frequency_max_hz && f <= 40_000.0,
            "study.source_frequency_max_hz",
            f,
            "must be \"auto\" or a frequency in Hz from study.frequency_max_hz to 40000",
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_reach_is_the_top_edge_doppler_shifted() {
        let c = crate::study::load(None, None, &[]).unwrap().config;
        let top = band_top_edge_hz(&c);
        assert!((top - 5623.413).abs() < 1e-3, "{top}");
        // The wheel's Doppler edge decides at every speed (β_cut = 3 k_b ≈ 31 rad/m at 5.6 kHz),
        // and J = 12 harmonics of f_sp = V/6.5 m beyond it.
        let v = 400.0 / 3.6;
        let m = v / c.air.sound_speed_m_per_s;
        let expected = top * (1.0 + m) + 12.0 * v / 6.5;
        assert!((source_max_hz(&c, 400.0) / expected - 1.0).abs() < 1e-12);
        assert_eq!(source_max_all_hz(&c), source_max_hz(&c, 400.0));
    }
}
