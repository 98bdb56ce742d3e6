//! Timings of the 2.5D BEM (`cargo bench -p rnpipe-radiation`): one (f, β) solve of the two
//! default rails over the slab (4 mm panels) and one Eq. 22 slab integral; the figures that size
//! the RSTF/SSTF grids of stage 5.

use rnpipe_radiation::bem2p5d::kappa;
use rnpipe_radiation::rail::RailPair;
use rnpipe_radiation::rail_section::chn60_outline;
use rnpipe_radiation::rayleigh::sstf_kappa;
use std::f64::consts::PI;
use std::time::Instant;

fn main() {
    for h in [0.008, 0.004] {
        let rails = RailPair::new(&chn60_outline(h), 0.75, 0.1, true);
        let t = Instant::now();
        let reps = 3;
        let k = kappa(5.0, 2.0 * PI * 2000.0 / 343.0);
        for _ in 0..reps {
            std::hint::black_box(rails.boundary(k));
        }
        println!(
            "rail pair BEM, 2 x {} panels ({} mm), one κ (even and odd): {:8.3} s",
            rails.panels.len(),
            h * 1e3,
            t.elapsed().as_secs_f64() / reps as f64
        );
    }
    let t = Instant::now();
    let k = kappa(5.0, 2.0 * PI * 2000.0 / 343.0);
    for _ in 0..10 {
        std::hint::black_box(sstf_kappa(2000.0, k, 1.21, 2.55, 12, [7.5, 3.8]));
    }
    println!(
        "slab SSTF, 12 lateral functions, one (f, β, receiver): {:8.3} ms",
        t.elapsed().as_secs_f64() * 100.0
    );
}
