//! The load-frequency grid integrated where interpolation would not do
//! ([`rnpipe_track::sampled`]) against the whole grid integrated ([`FoldedGrid::new`]), and a
//! part of the grid folded on its own ([`FoldedGrid::at`]) against the same load frequencies of
//! the whole grid: the default comb (N = 8) on the slab track of Table 1, through the pinned-pinned peak.

use rnpipe_track::fixtures::{table1_seats, table1_track};
use rnpipe_track::folded::{FoldedGrid, LoadFrequencyGrid, MovingLoadIntegral};
use rnpipe_track::moving::{BetaQuadrature, ReceptanceAt, ReceptanceRequest};
use rnpipe_track::periodic::{Foundation, Loading};
use rnpipe_track::sampled::{receptances_on_grid, Work};

const X_PRIMES: [f64; 5] = [-9.5, -2.5, 0.0, 4.5, 7.0];
/// The β quadrature's tolerance: ten times tighter than the default study's, so that the
/// reference's own error stays an order below the interpolation's.
const QUADRATURE_TOL: f64 = 1e-5;

/// Largest difference over (x', j) relative to the largest coefficient of the reference at the
/// same q, over the given q.
fn worst(a: &[ReceptanceAt], b: &[ReceptanceAt]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(a, b)| {
            let scale = b
                .q_tilde
                .iter()
                .flatten()
                .map(|v| v.norm())
                .fold(0.0, f64::max);
            a.q_tilde
                .iter()
                .flatten()
                .zip(b.q_tilde.iter().flatten())
                .map(|(x, y)| (x - y).norm() / scale)
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max)
}

#[test]
fn the_sampled_grid_matches_the_whole_grid_within_its_tolerance() {
    let track = table1_track(Foundation::Slab);
    let seats = table1_seats(&track, 1000.0);
    for (speed_kmh, f_max, loading) in [
        (350.0, 1200.0, Loading::Symmetric),
        (200.0, 500.0, Loading::Antisymmetric),
    ] {
        let req = ReceptanceRequest {
            track: &track,
            seats: Some(&seats),
            speed: speed_kmh / 3.6,
            loading,
            x_primes: &X_PRIMES,
            j_max: 6,
            probes: &[],
            quadrature: BetaQuadrature {
                rel_tol: QUADRATURE_TOL,
                ..BetaQuadrature::default()
            },
        };
        let df = speed_kmh / 3.6 / track.bay_length / 8.0;
        let grid = LoadFrequencyGrid {
            bays_per_period: 8,
            count: (f_max / df) as usize,
        };
        let whole = FoldedGrid::new(&req, grid).run(&|| {}).expect("folded");
        let work = Work {
            planned: &|_| {},
            done: &|| {},
        };
        let tol = 1e-4;
        let sampled = receptances_on_grid(&req, grid, MovingLoadIntegral::Folded, tol, &work)
            .expect("sampled");
        let integrated = sampled.integrated.iter().filter(|&&i| i).count();
        let err = worst(&sampled.at, &whole);
        println!(
            "{speed_kmh} km/h: {integrated} of {} integrated, worst {err:e}",
            grid.count
        );
        // Measured 1–4 times the tolerance on the default grids; a cubic at the coarse stride
        // alone is off by 1e-2 near the pinned-pinned peak.
        assert!(err < 5.0 * tol, "{speed_kmh} km/h: {err:e} of the scale");
        assert!(
            integrated < grid.count / 2,
            "{speed_kmh} km/h: {integrated} of {} integrated",
            grid.count
        );
        // The integrated load frequencies are the folded integrals of those q alone: within the
        // quadrature's tolerance of the whole grid's, whose segments were refined for more
        // targets.
        let qs: Vec<usize> = (0..grid.count).filter(|&q| sampled.integrated[q]).collect();
        let part = FoldedGrid::at(&req, grid, &qs).run(&|| {}).expect("part");
        let same: Vec<ReceptanceAt> = qs.iter().map(|&q| whole[q].clone()).collect();
        let direct = worst(&part, &same);
        assert!(
            direct < 3.0 * QUADRATURE_TOL,
            "{speed_kmh} km/h: part against whole {direct:e}"
        );
    }
}

#[test]
fn zero_tolerance_integrates_every_load_frequency() {
    let track = table1_track(Foundation::Rigid);
    let req = ReceptanceRequest {
        track: &track,
        seats: None,
        speed: 300.0 / 3.6,
        loading: Loading::Symmetric,
        x_primes: &X_PRIMES,
        j_max: 3,
        probes: &[],
        quadrature: BetaQuadrature::default(),
    };
    let grid = LoadFrequencyGrid {
        bays_per_period: 4,
        count: 90,
    };
    let work = Work {
        planned: &|_| {},
        done: &|| {},
    };
    let all = receptances_on_grid(&req, grid, MovingLoadIntegral::Folded, 0.0, &work).expect("all");
    assert!(all.integrated.iter().all(|&i| i));
    let whole = FoldedGrid::new(&req, grid).run(&|| {}).expect("folded");
    for (a, b) in all.at.iter().zip(&whole) {
        assert_eq!(a.q_tilde, b.q_tilde);
    }
}
