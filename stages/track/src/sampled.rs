//! The moving-load receptances of a whole load-frequency grid, computed where interpolation in
//! Ω would not do.
//!
//! The Fourier-series method (Section II.C) reads `Q̃_j(x', Ω_q)` (Eqs. 2–3) on the uniform grid
//! `Ω_q = 2π q f_sp / N`. At the default `N = 8` its spacing, under 2 Hz, is a small fraction of
//! the width of every track resonance (the pads' η ≈ 0.25, the pinned-pinned peak tens of Hz
//! wide), so most of the grid follows from its neighbours. [`receptances_on_grid`] integrates
//! the β integrals on a sub-grid of stride 8 and then at the midpoints, level by level, where
//! the sixth- and fourth-order Lagrange interpolants of the `(x', j)` coefficients differ by more
//! than the tolerance relative to the largest coefficient of that load frequency
//! ([`rnpipe_numerics::sampling`]); the rest is interpolated. Each level's load frequencies are
//! integrated together: folded ([`FoldedGrid::at`]), their segments are the ones those load
//! frequencies need, so the cost falls with their number.
//!
//! On the default grid at 350 km/h a tolerance of 1e-4 integrates 28 % of the load frequencies,
//! and the largest error of an interpolated coefficient, against the whole grid integrated, is
//! 3.5e-4 of the largest coefficient of its load frequency (0.0002 dB on `Q̃₀(0)`); the tests
//! compare the two on a reduced grid (`tests/sampled.rs`).

use crate::folded::{FoldError, FoldedGrid, LoadFrequencyGrid, MovingLoadIntegral};
use crate::moving::{receptance_at, ReceptanceAt, ReceptanceRequest};
use num_complex::Complex64 as C64;
use rayon::prelude::*;
use rnpipe_numerics::quadrature::QuadratureStats;
pub use rnpipe_numerics::sampling::Sampling;
use rnpipe_numerics::sampling::{relative_to_largest, sample_uniform_grid};

/// Stride of the first sub-grid of load frequencies.
pub const COARSE_STRIDE: usize = 8;

/// `Q̃_j(x', Ω_q)` on a whole grid.
pub struct GridReceptances {
    /// Per q: the coefficients, with the quadrature's statistics where q was integrated
    /// (zero evaluations where it was interpolated).
    pub at: Vec<ReceptanceAt>,
    /// Whether q was integrated.
    pub integrated: Vec<bool>,
}

/// How the work of [`receptances_on_grid`] is reported: `planned(units)` before each level's
/// integrals, `done()` once per unit.
pub struct Work<'a> {
    /// More units of work planned.
    pub planned: &'a (dyn Fn(u64) + Sync),
    /// One unit done.
    pub done: &'a (dyn Fn() + Sync),
}

/// `Q̃_j(x', Ω_q)` for q = 0..grid.count, integrated (by `integral`) where interpolation would
/// miss `rel_tol` and interpolated elsewhere (see the module). `rel_tol = 0` integrates every
/// load frequency. `req` is a moving load without probes.
pub fn receptances_on_grid(
    req: &ReceptanceRequest<'_>,
    grid: LoadFrequencyGrid,
    integral: MovingLoadIntegral,
    rel_tol: f64,
    work: &Work<'_>,
) -> Result<GridReceptances, FoldError> {
    let nj = 2 * req.j_max + 1;
    let d_omega = grid.spacing(req.speed, req.track.bay_length);
    // An interpolated q has no quadrature of its own: no evaluations, nothing unconverged.
    let mut stats = vec![
        QuadratureStats {
            converged: true,
            ..QuadratureStats::default()
        };
        grid.count
    ];
    let sampling = Sampling {
        coarse_stride: COARSE_STRIDE,
        rel_tol,
    };
    let sampled = sample_uniform_grid(
        grid.count,
        sampling,
        relative_to_largest,
        |qs: &[usize]| {
            let at = integrate(req, grid, integral, qs, d_omega, work)?;
            Ok(at
                .into_iter()
                .zip(qs)
                .map(|(r, &q)| {
                    stats[q] = r.stats;
                    r.q_tilde.concat()
                })
                .collect())
        },
    )?;
    let at = sampled
        .values
        .into_iter()
        .zip(stats)
        .map(|(flat, stats)| ReceptanceAt {
            q_tilde: flat.chunks(nj).map(<[C64]>::to_vec).collect(),
            probes: vec![],
            stats,
        })
        .collect();
    Ok(GridReceptances {
        at,
        integrated: sampled.evaluated,
    })
}

/// The integrals at the load frequencies `qs`.
fn integrate(
    req: &ReceptanceRequest<'_>,
    grid: LoadFrequencyGrid,
    integral: MovingLoadIntegral,
    qs: &[usize],
    d_omega: f64,
    work: &Work<'_>,
) -> Result<Vec<ReceptanceAt>, FoldError> {
    match integral {
        MovingLoadIntegral::Folded => {
            let plan = FoldedGrid::at(req, grid, qs);
            (work.planned)(plan.work());
            plan.run(work.done)
        }
        MovingLoadIntegral::Line => {
            (work.planned)(qs.len() as u64);
            Ok(qs
                .par_iter()
                .map(|&q| {
                    let r = receptance_at(req, q as f64 * d_omega);
                    (work.done)();
                    r
                })
                .collect())
        }
    }
}
