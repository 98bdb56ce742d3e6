//! Table 2: the overall levels' fits `L = a lg V + b` over a set of speeds, and the paper's
//! slopes to compare them with.

use super::export::fit_selection;
use super::nodes::ReceiverLevels;
use crate::study::config::{Receiver, StudyConfig};

/// Table 2 of the paper: (receiver distance m, height above rail m, [total, wheel, rail, slab]).
pub const PAPER_TABLE2: [(f64, f64, [f64; 4]); 2] = [
    (7.5, 3.5, [26.2, 32.2, 25.1, 13.6]),
    (25.0, 3.5, [27.9, 32.4, 20.2, 14.1]),
];

/// The paper's Table 2 slopes `[total, wheel, rail, slab]` for a receiver at its place, if it
/// is one of the paper's.
pub fn paper_slopes(r: &Receiver) -> Option<[f64; 4]> {
    PAPER_TABLE2
        .iter()
        .find(|p| (p.0 - r.distance_m).abs() < 1e-6 && (p.1 - r.height_above_rail_m).abs() < 1e-6)
        .map(|p| p.2)
}

/// The paper's Fig. 16 slope (whole train, 25 m, 1.2 m above the rail): prediction, measurement.
pub const PAPER_FIG16: (f64, f64) = (27.9, 27.7);

/// Levels per speed for one pass-by set: `(speed km/h, per receiver)`.
pub(crate) type Sweep = Vec<(f64, Vec<ReceiverLevels>)>;

/// Fitted slopes `[receiver][source]`.
pub(crate) fn slopes(sweep: &Sweep) -> Vec<[f64; 4]> {
    let speeds: Vec<f64> = sweep.iter().map(|s| s.0).collect();
    let nr = sweep.first().map(|s| s.1.len()).unwrap_or(0);
    (0..nr)
        .map(|r| {
            [0, 1, 2, 3].map(|q| {
                let l: Vec<f64> = sweep.iter().map(|s| s.1[r].overall_dba[q]).collect();
                rnpipe_noise::levels::fit_log_speed(&speeds, &l).0
            })
        })
        .collect()
}

/// Table 2's slopes `[receiver][source]` over the speeds `noise.fit` uses by default (the study
/// speeds in `noise.fit_range_kmh`), and those speeds; `None` with fewer than two built.
pub(crate) fn fit_slopes(c: &StudyConfig, sweep: &Sweep) -> Option<(Vec<[f64; 4]>, Vec<f64>)> {
    let in_range = fit_sweep(c, sweep)?;
    Some((slopes(&in_range), in_range.iter().map(|s| s.0).collect()))
}

/// The levels at the speeds `noise.fit` uses by default; `None` with fewer than two built.
pub(crate) fn fit_sweep(c: &StudyConfig, sweep: &Sweep) -> Option<Sweep> {
    let speeds: Vec<f64> = sweep.iter().map(|s| s.0).collect();
    let chosen = fit_selection(c).select(&speeds).ok()?;
    let in_range: Sweep = sweep
        .iter()
        .filter(|s| chosen.contains(&s.0))
        .cloned()
        .collect();
    (in_range.len() >= 2).then_some(in_range)
}
