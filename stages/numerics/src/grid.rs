//! Sample grids.

/// `n` frequencies from `f0` to `f1` (both included) in geometric progression,
/// `f_i = f0 (f1/f0)^{i/(n−1)}` (one point, `f0`, for n = 1).
pub fn log_grid(f0: f64, f1: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| f0 * (f1 / f0).powf(i as f64 / (n.max(2) - 1) as f64))
        .collect()
}

/// The fractional-octave grid `f0 · 2^{i/per_octave}`, i = 0, 1, …, up to the first point at or
/// above `f1`: nested under a change of `f1` (a higher reach adds points, moves none).
pub fn octave_grid(f0: f64, f1: f64, per_octave: usize) -> Vec<f64> {
    let n = ((f1 / f0).log2() * per_octave as f64 - 1e-9)
        .ceil()
        .max(0.0) as usize;
    (0..=n)
        .map(|i| f0 * 2f64.powf(i as f64 / per_octave as f64))
        .collect()
}

/// A log grid refined where curves change fast: curves sampled at `freqs` by `eval` (one
/// `Vec` of curve values per frequency, in dB, so that a tolerance in dB means the same at every
/// level) are refined by inserting the geometric midpoint of every interval in which any curve
/// changes by more than `tol_db`, and of both intervals beside a peak or trough whose parabola
/// (in log f) rises more than `tol_db / 4` beyond the sample, and evaluating there, for at most
/// `rounds` rounds (an interval is halved at most `rounds` times). Returns the frequencies, ascending, and the
/// values at each. Deterministic: `eval` gets each round's new frequencies in ascending order.
///
/// A resonance of half-power bandwidth b is sampled at spacing ≤ b/2 around its peak once the
/// curve's change between neighbours is below 1–3 dB there, so the drawn peak is within a
/// fraction of a dB of the true one; a peak narrower than the initial spacing over 2^rounds can
/// still fall between samples.
pub fn refine_where_steep<E>(
    freqs: Vec<f64>,
    tol_db: f64,
    rounds: usize,
    mut eval: impl FnMut(&[f64]) -> Result<Vec<Vec<f64>>, E>,
) -> Result<(Vec<f64>, Vec<Vec<f64>>), E> {
    let mut values = eval(&freqs)?;
    let mut freqs = freqs;
    for _ in 0..rounds {
        let mut split = vec![false; freqs.len()];
        for i in 1..freqs.len() {
            let steep = values[i - 1]
                .iter()
                .zip(&values[i])
                .any(|(x, y)| (x - y).abs() > tol_db);
            split[i] |= steep;
            if i + 1 < freqs.len() && peak_between(&freqs, &values, i, tol_db / 4.0) {
                split[i] = true;
                split[i + 1] = true;
            }
        }
        let mids: Vec<f64> = (1..freqs.len())
            .filter(|&i| split[i])
            .map(|i| (freqs[i - 1] * freqs[i]).sqrt())
            .collect();
        if mids.is_empty() {
            break;
        }
        let new = eval(&mids)?;
        let mut merged: Vec<(f64, Vec<f64>)> = freqs
            .into_iter()
            .zip(values)
            .chain(mids.into_iter().zip(new))
            .collect();
        merged.sort_by(|a, b| a.0.total_cmp(&b.0));
        (freqs, values) = merged.into_iter().unzip();
    }
    Ok((freqs, values))
}

/// Whether some curve has a discrete extremum at sample i whose parabola through samples
/// i − 1, i, i + 1 (in log f) peaks more than `tol_db` beyond the sample: the extremum is not
/// resolved yet.
fn peak_between(freqs: &[f64], values: &[Vec<f64>], i: usize, tol_db: f64) -> bool {
    let x = [freqs[i - 1].ln(), freqs[i].ln(), freqs[i + 1].ln()];
    (0..values[i].len()).any(|c| {
        let y = [values[i - 1][c], values[i][c], values[i + 1][c]];
        let extremum = (y[1] - y[0]) * (y[1] - y[2]) > 0.0;
        if !extremum {
            return false;
        }
        // Divided differences: y = y1 + d1 (x − x1) + d2 (x − x0)(x − x1)... in Newton form,
        // vertex excess = (slope at x1)² / (4 |a|) for the parabola a x² + b x + c.
        let s01 = (y[1] - y[0]) / (x[1] - x[0]);
        let s12 = (y[2] - y[1]) / (x[2] - x[1]);
        let a = (s12 - s01) / (x[2] - x[0]);
        let slope = s01 + a * (x[1] - x[0]);
        a != 0.0 && slope * slope / (4.0 * a.abs()) > tol_db
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn octave_grids_nest() {
        let a = octave_grid(20.0, 5623.4, 12);
        let b = octave_grid(20.0, 7446.0, 12);
        assert_eq!(a[..], b[..a.len()]);
        assert!(*a.last().unwrap() >= 5623.4 && a[a.len() - 2] < 5623.4);
        assert!((a[12] - 40.0).abs() < 1e-12);
        assert_eq!(octave_grid(20.0, 40.0, 3).len(), 4);
    }

    /// |H| in dB of a single resonance at f0 with loss factor η.
    fn resonance(f: f64, f0: f64, eta: f64) -> f64 {
        let x = f / f0;
        -10.0 * ((1.0 - x * x).powi(2) + (eta * x).powi(2)).log10()
    }

    #[test]
    fn refinement_resolves_a_resonance_narrower_than_the_grid() {
        // 40 points over 20 Hz-5 kHz: 15 % steps; a 1 % wide peak between two of them.
        let (f0, eta) = (1003.0, 0.01);
        let peak = resonance(f0, f0, eta);
        let coarse = log_grid(20.0, 5000.0, 40);
        let coarse_max = coarse
            .iter()
            .map(|f| resonance(*f, f0, eta))
            .fold(f64::MIN, f64::max);
        assert!(peak - coarse_max > 10.0, "the coarse grid misses the peak");
        let eval = |fs: &[f64]| -> Result<Vec<Vec<f64>>, ()> {
            Ok(fs.iter().map(|f| vec![resonance(*f, f0, eta)]).collect())
        };
        let (fs, vs) = refine_where_steep(coarse.clone(), 1.0, 8, eval).unwrap();
        assert!(fs.windows(2).all(|w| w[0] < w[1]));
        let got = vs.iter().map(|v| v[0]).fold(f64::MIN, f64::max);
        assert!(peak - got < 0.5, "peak {peak} dB, refined {got} dB");
        // Neighbours differ by at most the tolerance, save the top rounds' limit.
        let worst = vs
            .windows(2)
            .map(|w| (w[0][0] - w[1][0]).abs())
            .fold(0.0, f64::max);
        assert!(worst <= 1.0 + 1e-12, "{worst} dB between neighbours");
        // Flat curves add nothing; an error stops the refinement.
        let (flat, _) = refine_where_steep(coarse.clone(), 1.0, 8, |fs: &[f64]| {
            Ok::<_, ()>(fs.iter().map(|_| vec![0.0]).collect())
        })
        .unwrap();
        assert_eq!(flat, coarse);
        assert!(
            refine_where_steep(coarse, 1.0, 8, |_: &[f64]| Err::<Vec<Vec<f64>>, _>("x")).is_err()
        );
    }

    #[test]
    fn ends_are_kept_and_ratios_are_constant() {
        let g = log_grid(20.0, 5000.0, 9);
        assert_eq!((g[0], g.len()), (20.0, 9));
        assert!((g[8] / 5000.0 - 1.0).abs() < 1e-15);
        let r = (5000.0f64 / 20.0).powf(1.0 / 8.0);
        assert!(g.windows(2).all(|w| (w[1] / w[0] / r - 1.0).abs() < 1e-14));
        assert_eq!(log_grid(20.0, 5000.0, 1), vec![20.0]);
    }
}
