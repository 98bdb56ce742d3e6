use rnpipe_track::fixtures::{table1_ritz, table1_slab, table1_track};
use rnpipe_track::folded::{FoldedGrid, LoadFrequencyGrid};
use rnpipe_track::moving::{receptance_on_line, BetaQuadrature, ReceptanceRequest};
use rnpipe_track::periodic::{Foundation, Loading, SeatModes};
use rnpipe_track::slab_modes::free_plate_modes;
use std::f64::consts::PI;
use std::time::Instant;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let fmax: f64 = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(300.0);
    let kmh: f64 = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(350.0);
    let nb: u32 = args.get(3).map(|s| s.parse().unwrap()).unwrap_or(8);
    let stride: usize = args.get(4).map(|s| s.parse().unwrap()).unwrap_or(7);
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
    let xp = [-9.5, -7.0, -4.5, -2.5, 0.0, 2.5, 4.5, 7.0, 9.5];
    let mut quad = BetaQuadrature::default();
    quad.rel_tol = 1e-4;
    let speed = kmh / 3.6;
    let req = ReceptanceRequest {
        track: &track,
        seats: Some(&seats),
        speed,
        loading: Loading::Symmetric,
        x_primes: &xp,
        j_max: 12,
        probes: &[],
        quadrature: quad,
    };
    let df = speed / 6.5 / nb as f64;
    let count = (fmax / df).ceil() as usize + 1;
    let t = Instant::now();
    let fg = FoldedGrid::new(
        &req,
        LoadFrequencyGrid {
            bays_per_period: nb,
            count,
        },
    );
    let res = fg.run(&|| {}).unwrap();
    let tf = t.elapsed().as_secs_f64();
    println!(
        "folded: {count} freqs in {tf:.2} s ({:.2} ms/freq), evals mean {:.0}",
        tf / count as f64 * 1e3,
        res.iter().map(|r| r.stats.evaluations as f64).sum::<f64>() / count as f64
    );
    let mut worst = 0.0f64;
    let mut tl = 0.0;
    let mut worst_db = 0.0f64;
    for q in (0..count).step_by(stride) {
        let t = Instant::now();
        let r = receptance_on_line(&req, 2.0 * PI * q as f64 * df);
        tl += t.elapsed().as_secs_f64();
        let scale = r
            .q_tilde
            .iter()
            .flatten()
            .map(|v| v.norm())
            .fold(0.0, f64::max);
        let mut e = 0.0f64;
        for (a, b) in r
            .q_tilde
            .iter()
            .flatten()
            .zip(res[q].q_tilde.iter().flatten())
        {
            e = e.max((a - b).norm() / scale);
            if a.norm() > 0.01 * scale {
                worst_db = worst_db.max((20.0 * (b.norm() / a.norm()).log10()).abs());
            }
        }
        worst = worst.max(e);
        if q % (stride * 10) == 0 {
            println!(
                "q {q} f {:.1}: rel err {e:.2e} line evals {} folded {}",
                q as f64 * df,
                r.stats.evaluations,
                res[q].stats.evaluations
            );
        }
    }
    let nl = (0..count).step_by(stride).count();
    println!("line: {:.2} ms/freq; worst rel err {worst:.2e}; worst dB (components > -40 dB) {worst_db:.4}", tl / nl as f64 * 1e3);
}
