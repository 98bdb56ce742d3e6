//! One-third-octave bands of IEC 61260-1:2014 (base-10 system).
//!
//! Exact mid-band frequencies `f_m = 1000 · 10^{x/10}` Hz for band index `x` (x = 0 is 1 kHz);
//! band edges `f_m · 10^{∓1/20}`. Nominal (labelled) frequencies are the standard's rounded
//! values, e.g. 20, 25, 31.5, …, 5000 Hz.

/// The nominal mid-band frequencies from 10 Hz to 20 kHz (IEC 61260-1, Table E.1 style labels).
pub const NOMINAL_HZ: [f64; 34] = [
    10.0, 12.5, 16.0, 20.0, 25.0, 31.5, 40.0, 50.0, 63.0, 80.0, 100.0, 125.0, 160.0, 200.0, 250.0,
    315.0, 400.0, 500.0, 630.0, 800.0, 1000.0, 1250.0, 1600.0, 2000.0, 2500.0, 3150.0, 4000.0,
    5000.0, 6300.0, 8000.0, 10000.0, 12500.0, 16000.0, 20000.0,
];

/// A one-third-octave band.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Band {
    /// Nominal mid-band frequency (the label), Hz.
    pub nominal_hz: f64,
    /// Exact mid-band frequency `1000 · 10^{x/10}`, Hz.
    pub exact_hz: f64,
    /// Lower edge `f_m 10^{-1/20}`, Hz.
    pub lower_hz: f64,
    /// Upper edge `f_m 10^{+1/20}`, Hz.
    pub upper_hz: f64,
}

/// The band with index `x` (x = 0 is 1 kHz; x = -17 is 20 Hz).
pub fn band(x: i32) -> Band {
    let fm = 1000.0 * 10f64.powf(x as f64 / 10.0);
    let idx = (x + 20) as usize;
    Band {
        nominal_hz: NOMINAL_HZ.get(idx).copied().unwrap_or(fm),
        exact_hz: fm,
        lower_hz: fm * 10f64.powf(-0.05),
        upper_hz: fm * 10f64.powf(0.05),
    }
}

/// The exact upper edge of the highest band whose nominal frequency lies in `[f_lo, f_hi]`
/// (5623.4 Hz for a study up to 5 kHz): the reach of every grid that feeds the bands. `None`
/// when no band lies in the range.
pub fn top_edge_hz(f_lo: f64, f_hi: f64) -> Option<f64> {
    bands_between(f_lo, f_hi).last().map(|b| b.upper_hz)
}

/// The bands whose nominal frequencies lie in `[f_lo, f_hi]`.
pub fn bands_between(f_lo: f64, f_hi: f64) -> Vec<Band> {
    (-20..=13)
        .map(band)
        .filter(|b| b.nominal_hz >= f_lo * 0.999 && b.nominal_hz <= f_hi * 1.001)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_top_edge_is_the_exact_edge_of_the_last_band() {
        let e = top_edge_hz(20.0, 5000.0).unwrap();
        assert!((e - 1000.0 * 10f64.powf(0.75)).abs() < 1e-9, "{e}");
        // A range ending between nominal frequencies stops at the last band inside it.
        assert_eq!(top_edge_hz(20.0, 4900.0), Some(band(6).upper_hz));
        assert_eq!(top_edge_hz(6000.0, 6200.0), None);
    }

    #[test]
    fn exact_midbands_round_to_nominal() {
        // IEC 61260-1: the nominal frequencies are the exact ones rounded to three significant
        // figures, with 31.5 (not 31.6) and 315 and 3150 by convention.
        for x in -20..=13 {
            let b = band(x);
            let rel = (b.exact_hz - b.nominal_hz).abs() / b.nominal_hz;
            assert!(rel < 0.013, "band {x}: {} vs {}", b.exact_hz, b.nominal_hz);
        }
        let b = band(0);
        assert!((b.lower_hz - 891.25).abs() < 0.01 && (b.upper_hz - 1122.02).abs() < 0.01);
        // Adjacent bands share edges.
        assert!((band(1).lower_hz - band(0).upper_hz).abs() < 1e-9);
        assert_eq!(bands_between(20.0, 5000.0).len(), 25);
    }
}
