//! Frequency weighting A of IEC 61672-1:2013 (Annex E): the analytic form with the standard's
//! pole frequencies, normalised to 0 dB at 1 kHz,
//! `A(f) = 20 lg[f₄² f⁴ / ((f² + f₁²) √(f² + f₂²) √(f² + f₃²) (f² + f₄²))] − A₁₀₀₀`,
//! f₁ = 20.598997 Hz, f₂ = 107.65265 Hz, f₃ = 737.86223 Hz, f₄ = 12194.217 Hz.

const F1: f64 = 20.598_997;
const F2: f64 = 107.652_65;
const F3: f64 = 737.862_23;
const F4: f64 = 12_194.217;

fn raw(f: f64) -> f64 {
    let f2 = f * f;
    20.0 * (F4 * F4 * f2 * f2
        / ((f2 + F1 * F1) * (f2 + F2 * F2).sqrt() * (f2 + F3 * F3).sqrt() * (f2 + F4 * F4)))
        .log10()
}

/// The A-weighting (dB) at frequency f (Hz).
pub fn a_weighting_db(f: f64) -> f64 {
    raw(f) - raw(1000.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rnpipe_numerics::bands::band;

    /// IEC 61672-1:2013 Table 3: A-weighting at the nominal 1/3-octave frequencies 10 Hz–20 kHz,
    /// rounded to 0.1 dB (the values are those of the formula at the exact base-10 mid-band
    /// frequencies).
    const TABLE: [f64; 34] = [
        -70.4, -63.4, -56.7, -50.5, -44.7, -39.4, -34.6, -30.2, -26.2, -22.5, -19.1, -16.1, -13.4,
        -10.9, -8.6, -6.6, -4.8, -3.2, -1.9, -0.8, 0.0, 0.6, 1.0, 1.2, 1.3, 1.2, 1.0, 0.5, -0.1,
        -1.1, -2.5, -4.3, -6.6, -9.3,
    ];

    #[test]
    fn a_weighting_matches_the_standard_table() {
        for (i, want) in TABLE.iter().enumerate() {
            let b = band(i as i32 - 20);
            let a = a_weighting_db(b.exact_hz);
            assert!(
                (a - want).abs() <= 0.05 + 1e-9,
                "{} Hz: {a:.3} vs {want}",
                b.nominal_hz
            );
        }
        assert!(a_weighting_db(1000.0).abs() < 1e-12);
    }
}
