//! The folded integral ([`rnpipe_track::folded`]) against the independent per-frequency
//! integral over the β line ([`receptance_on_line`]) at a much tighter tolerance, on reduced
//! grids: slab and rigid foundations, both loadings, a non-uniform fastener layout, and the
//! same result with one thread or two.

use num_complex::Complex64 as C64;
use rnpipe_track::fixtures::{table1_seats, table1_track};
use rnpipe_track::folded::{FoldedGrid, LoadFrequencyGrid};
use rnpipe_track::moving::{receptance_on_line, BetaQuadrature, ReceptanceAt, ReceptanceRequest};
use rnpipe_track::periodic::{Foundation, Loading, SeatModes, Track};

const X_PRIMES: [f64; 5] = [-9.5, -2.5, 0.0, 4.5, 7.0];
const REL_TOL: f64 = 1e-4;

fn request<'a>(
    track: &'a Track,
    seats: Option<&'a SeatModes>,
    speed: f64,
    loading: Loading,
    rel_tol: f64,
) -> ReceptanceRequest<'a> {
    ReceptanceRequest {
        track,
        seats,
        speed,
        loading,
        x_primes: &X_PRIMES,
        j_max: 6,
        probes: &[],
        quadrature: BetaQuadrature {
            rel_tol,
            ..BetaQuadrature::default()
        },
    }
}

/// Largest difference over x' and j, relative to the largest component of the reference, and
/// the largest level difference of the components within 20 dB of it, over every `stride`-th q.
fn compare(req: &ReceptanceRequest<'_>, grid: LoadFrequencyGrid, stride: usize) -> (f64, f64) {
    let folded = FoldedGrid::new(req, grid).run(&|| {}).expect("folded");
    assert_eq!(folded.len(), grid.count);
    let mut reference_req = req.clone();
    reference_req.quadrature.rel_tol = 1e-7;
    let d_omega = grid.spacing(req.speed, req.track.bay_length);
    let (mut worst, mut worst_db) = (0.0f64, 0.0f64);
    for q in (0..grid.count).step_by(stride) {
        let reference = receptance_on_line(&reference_req, q as f64 * d_omega);
        let scale = reference
            .q_tilde
            .iter()
            .flatten()
            .map(|v| v.norm())
            .fold(0.0, f64::max);
        for (a, b) in reference
            .q_tilde
            .iter()
            .flatten()
            .zip(folded[q].q_tilde.iter().flatten())
        {
            worst = worst.max((a - b).norm() / scale);
            if a.norm() > 0.1 * scale {
                worst_db = worst_db.max((20.0 * (b.norm() / a.norm()).log10()).abs());
            }
        }
        assert!(folded[q].stats.converged, "q = {q} did not converge");
    }
    (worst, worst_db)
}

#[test]
fn folded_matches_the_line_integral_on_the_slab_track() {
    let track = table1_track(Foundation::Slab);
    let seats = table1_seats(&track, 1000.0);
    for (speed_kmh, n, loading) in [
        (350.0, 2, Loading::Symmetric),
        (160.0, 1, Loading::Antisymmetric),
    ] {
        let req = request(&track, Some(&seats), speed_kmh / 3.6, loading, REL_TOL);
        // 0 to about 700 Hz.
        let df = speed_kmh / 3.6 / track.bay_length / n as f64;
        let grid = LoadFrequencyGrid {
            bays_per_period: n,
            count: (700.0 / df) as usize,
        };
        let (err, err_db) = compare(&req, grid, 5);
        // Both routes meet rel_tol on the summed Kronrod estimate; 3 rel_tol leaves room for
        // the reference's own error and none for a wrong zone, phase or harmonic index.
        println!("{speed_kmh} km/h: {err:e} of the scale, {err_db:.5} dB");
        assert!(
            err < 3.0 * REL_TOL,
            "{speed_kmh} km/h: {err:e} of the scale"
        );
        assert!(err_db < 0.005, "{speed_kmh} km/h: {err_db} dB");
    }
}

#[test]
fn folded_matches_the_line_integral_on_a_rigid_base_with_uneven_fasteners() {
    // Seats not equally spaced (the folding must not rely on a uniform layout).
    let mut track = table1_track(Foundation::Rigid);
    track.fasteners = vec![0.2, 0.9, 1.5, 2.3, 2.9, 3.6, 4.1, 4.9, 5.5, 6.2];
    let req = request(&track, None, 300.0 / 3.6, Loading::Symmetric, REL_TOL);
    let grid = LoadFrequencyGrid {
        bays_per_period: 3,
        count: 160,
    };
    let (err, err_db) = compare(&req, grid, 7);
    println!("rigid, uneven seats: {err:e} of the scale, {err_db:.5} dB");
    assert!(err < 3.0 * REL_TOL, "{err:e} of the scale");
    assert!(err_db < 0.005, "{err_db} dB");
}

#[test]
fn folded_result_does_not_depend_on_the_thread_count() {
    let track = table1_track(Foundation::Slab);
    let seats = table1_seats(&track, 1000.0);
    let req = request(
        &track,
        Some(&seats),
        250.0 / 3.6,
        Loading::Symmetric,
        REL_TOL,
    );
    let grid = LoadFrequencyGrid {
        bays_per_period: 2,
        count: 60,
    };
    let run = |threads: usize| -> Vec<ReceptanceAt> {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool")
            .install(|| FoldedGrid::new(&req, grid).run(&|| {}).expect("folded"))
    };
    let (one, two) = (run(1), run(2));
    let bits = |r: &[ReceptanceAt]| -> Vec<(u64, u64)> {
        r.iter()
            .flat_map(|a| a.q_tilde.iter().flatten())
            .map(|v: &C64| (v.re.to_bits(), v.im.to_bits()))
            .collect()
    };
    assert_eq!(bits(&one), bits(&two));
}
