use rnpipe_track::fixtures::{table1_ritz, table1_slab, table1_track};
use rnpipe_track::moving::{breakpoints, receptance_at, BetaQuadrature, ReceptanceRequest};
use rnpipe_track::periodic::{Foundation, LatticeSum, Loading, SeatModes};
use rnpipe_track::slab_modes::free_plate_modes;
use std::f64::consts::PI;
use std::hint::black_box;
use std::time::Instant;
fn main() {
    let slab = table1_slab();
    let modes = free_plate_modes(&slab, table1_ritz(), 3.25);
    let track = table1_track(Foundation::Slab);
    let seats = SeatModes::new(
        &track,
        &modes,
        slab.ca_stiffness,
        slab.ca_loss_factor,
        0.0,
        1000.0,
    );
    println!(
        "modes {} outer sym {} anti {}",
        modes.len(),
        seats.outer[0].len(),
        seats.outer[1].len()
    );
    let w = 2.0 * PI * 900.0;
    let n = 200000;
    let t = Instant::now();
    for i in 0..n {
        black_box(seats.seat_receptance(black_box(w + i as f64 * 1e-6), Loading::Symmetric));
    }
    println!("H: {:.2} us", t.elapsed().as_secs_f64() / n as f64 * 1e6);
    let t = Instant::now();
    for i in 0..n {
        let waves = track.rail.at(w).free_waves();
        black_box(LatticeSum::new(waves, 1.3 + i as f64 * 1e-9, 6.5));
    }
    println!(
        "waves+lattice new: {:.2} us",
        t.elapsed().as_secs_f64() / n as f64 * 1e6
    );
    let t = Instant::now();
    for i in 0..n {
        black_box(track.solve(1.3 + i as f64 * 1e-9, w, Loading::Symmetric, Some(&seats)));
    }
    println!(
        "solve: {:.2} us",
        t.elapsed().as_secs_f64() / n as f64 * 1e6
    );
    let xp = [0.0, 2.5, 4.5, 7.0, 9.5, -2.5, -4.5, -7.0, -9.5];
    let mut q = BetaQuadrature::default();
    q.rel_tol = 1e-4;
    let speed = 350.0 / 3.6;
    for f in [5.0, 50.0, 200.0, 800.0, 2000.0, 4500.0] {
        let bp = breakpoints(&track, 2.0 * PI * f, speed, &q);
        let req = ReceptanceRequest {
            track: &track,
            seats: Some(&seats),
            speed,
            loading: Loading::Symmetric,
            x_primes: &xp,
            j_max: 12,
            probes: &[],
            quadrature: q,
        };
        let t = Instant::now();
        let r = receptance_at(&req, 2.0 * PI * f);
        println!(
            "f {f}: evals {} panels {} bc? {:.1} bmax {:.1} nbp {} {:.1} ms",
            r.stats.evaluations,
            r.stats.panels,
            bp.iter().cloned().fold(0. / 0., f64::max),
            bp[0],
            bp.len(),
            t.elapsed().as_secs_f64() * 1e3
        );
    }
}
pub fn compare() {}
