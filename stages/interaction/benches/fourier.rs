//! Timings of the Fourier-series solver (`cargo bench -p rnpipe-interaction`) at the size of the
//! default study at 350 km/h (N = 8, f_sp = 14.96 Hz, 5 kHz: Σ = 333, J = 12, 9 separations),
//! for one wheelset and for the four wheelsets of two bogies. The coefficients are synthetic
//! (the solver's cost does not depend on their values; the physics is tested elsewhere).

use num_complex::Complex64 as C64;
use rnpipe_interaction::fourier_series::{sigma_for, solve, Problem, TrackCoefficients};
use rnpipe_interaction::roughness::SplitMix64;
use std::f64::consts::PI;
use std::time::Instant;

fn main() {
    let (nb, speed, l) = (8u32, 350.0 / 3.6, 6.5);
    let df = speed / l / nb as f64;
    let q_max = (5000.0 / df).ceil() as usize;
    let xs = vec![-9.5, -7.0, -4.5, -2.5, 0.0, 2.5, 4.5, 7.0, 9.5];
    let j_max = 12;
    let nj = 2 * j_max + 1;
    let mut rng = SplitMix64::new(3);
    let mut data = vec![C64::new(0.0, 0.0); (q_max + 1) * xs.len() * nj];
    for (i, v) in data.iter_mut().enumerate() {
        let j = (i % nj) as i64 - j_max as i64;
        let scale = if j == 0 { 1e-9 } else { 1e-11 / j.abs() as f64 };
        *v = C64::new(rng.next_f64() - 0.5, rng.next_f64() - 0.5) * scale;
    }
    let track = TrackCoefficients {
        bay_length_m: l,
        x_primes_m: xs,
        j_max,
        data,
    };
    let wheel: Vec<C64> = (0..=q_max)
        .map(|q| {
            let w = 2.0 * PI * (q.max(1)) as f64 * df;
            C64::new(-2.0 / (1105.0 * w * w), -1e-12)
        })
        .collect();
    let z: Vec<C64> = (0..2 * q_max + 1).map(|_| C64::new(1e-6, 0.0)).collect();
    let sigma = sigma_for(q_max, nb);
    for positions in [vec![0.0], vec![-4.75, -2.25, 2.25, 4.75]] {
        let p = Problem {
            track: &track,
            bays_per_period: nb,
            wheel: &wheel,
            contact_receptance: 7.6e-10,
            positions_m: &positions,
            roughness: &z,
            static_load_n: 78_400.0,
            sigma_max: sigma,
        };
        let t = Instant::now();
        let reps = 3;
        for _ in 0..reps {
            std::hint::black_box(solve(&p).unwrap());
        }
        println!(
            "Fourier-series forces, {} wheelset(s), 350 km/h, N = {nb}, Σ = {sigma}, J = {j_max} ({} unknowns per family): {:8.3} s",
            positions.len(),
            positions.len() * (2 * sigma + 1),
            t.elapsed().as_secs_f64() / reps as f64
        );
    }
}
