//! Timings of the stage-2 kernels (`cargo bench -p rnpipe-track`): one Floquet solve per (β, ω),
//! the closed-form lattice sum, the slab's seat receptance and the seat system's LU and solves,
//! a moving-load receptance at one load frequency (β-line integral)
//! and a stationary one (Brillouin-zone integral), and the folded integral of a whole
//! load-frequency grid against the same grid by line integrals. Plain timing loops: median of
//! repeated runs.

use num_complex::Complex64 as C64;
use rnpipe_numerics::small_lu::SmallLu;
use rnpipe_track::fixtures::{table1_ritz, table1_slab, table1_track};
use rnpipe_track::folded::{FoldedGrid, LoadFrequencyGrid, MovingLoadIntegral};
use rnpipe_track::moving::{receptance_at, receptance_on_line, BetaQuadrature, ReceptanceRequest};
use rnpipe_track::periodic::{harmonic_phases, Foundation, LatticeSum, Loading, SeatModes};
use rnpipe_track::sampled::{receptances_on_grid, Work};
use rnpipe_track::slab_modes::free_plate_modes;
use std::f64::consts::PI;
use std::hint::black_box;
use std::time::Instant;

fn median_ns<F: FnMut()>(reps: usize, inner: usize, mut f: F) -> f64 {
    let mut t: Vec<f64> = (0..reps)
        .map(|_| {
            let s = Instant::now();
            for _ in 0..inner {
                f();
            }
            s.elapsed().as_nanos() as f64 / inner as f64
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[reps / 2]
}

fn main() {
    let slab = table1_slab();
    let t = Instant::now();
    let modes = free_plate_modes(&slab, table1_ritz(), 3.25);
    println!(
        "slab modes, Ritz 24 x 12 ({} modes):         {:10.1} ms",
        modes.len(),
        t.elapsed().as_secs_f64() * 1e3
    );
    let track = table1_track(Foundation::Slab);
    let seats = SeatModes::new(
        &track,
        &modes,
        slab.ca_stiffness,
        slab.ca_loss_factor,
        0.0,
        1000.0,
    );
    let w = 2.0 * PI * 900.0;
    let waves = track.rail.at(w).free_waves();
    let lat = LatticeSum::new(waves, 1.3, track.bay_length);
    let ns = median_ns(9, 20_000, || {
        black_box(lat.eval(black_box(2.6)));
    });
    println!("lattice sum S(y), one point:                 {ns:10.0} ns");
    let ph = harmonic_phases(&track, 12);
    let mut a = vec![num_complex::Complex64::new(0.0, 0.0); 25];
    let ns = median_ns(9, 2_000, || {
        let s = track.solve(black_box(1.3), w, Loading::Symmetric, Some(&seats));
        s.harmonics(&track, 12, &ph, &mut a);
        black_box(&a);
    });
    println!("Floquet solve + 25 harmonics (slab, S = 10): {ns:10.0} ns");
    seat_system_kernels(&track, &seats, w);
    let xp = [0.0, 2.5, 4.5, 7.0, 9.5, -2.5, -4.5, -7.0, -9.5];
    for (name, speed, probes, x) in [
        (
            "moving 350 km/h, 9 x', |j| <= 12",
            350.0 / 3.6,
            &[][..],
            &xp[..],
        ),
        (
            "stationary, 3 probe positions",
            0.0,
            &[(0.0, 0.0), (0.0, 0.325), (0.0, 0.65)][..],
            &[][..],
        ),
    ] {
        let req = ReceptanceRequest {
            track: &track,
            seats: Some(&seats),
            speed,
            loading: Loading::Symmetric,
            x_primes: x,
            j_max: if x.is_empty() { 0 } else { 12 },
            probes,
            quadrature: BetaQuadrature::default(),
        };
        let mut evals = 0;
        let ns = median_ns(3, 4, || {
            evals = receptance_at(&req, black_box(w)).stats.evaluations;
        });
        println!(
            "receptance at 900 Hz, {name}: {:8.2} ms ({evals} evaluations)",
            ns * 1e-6
        );
    }
    folded_grid(&track, &seats, &xp);
    folded_full_grid(&track, &seats, &xp);
    sampled_full_grid(&track, &seats, &xp);
}

/// The slab's seat receptance `H(ω)` and the factorisation and solves of a seat system
/// (`I/k_p* + H`, S = 10) by `rnpipe_numerics::small_lu` and, for comparison, by nalgebra's LU.
fn seat_system_kernels(track: &rnpipe_track::periodic::Track, seats: &SeatModes, w: f64) {
    let s = track.fasteners.len();
    let mut h = vec![C64::new(0.0, 0.0); s * s];
    let ns = median_ns(9, 20_000, || {
        seats.seat_receptance(black_box(w), Loading::Symmetric, &mut h);
        black_box(&h);
    });
    println!("seat receptance H(ω), S = {s}:              {ns:10.0} ns");
    let kp_inv = 1.0 / track.pad(w);
    for a in 0..s {
        h[a + a * s] += kp_inv;
    }
    let ns_small = median_ns(9, 20_000, || {
        black_box(SmallLu::new(s, black_box(h.clone())));
    });
    let dense = nalgebra::DMatrix::from_column_slice(s, s, &h);
    let ns_nalgebra = median_ns(9, 20_000, || {
        black_box(black_box(dense.clone()).lu());
    });
    println!("seat system LU: small_lu {ns_small:6.0} ns, nalgebra {ns_nalgebra:6.0} ns");
    let lu = SmallLu::new(s, h.clone());
    let nlu = dense.lu();
    for m in [1, 10] {
        let b: Vec<C64> = (0..s * m).map(|k| C64::new(1.0, k as f64)).collect();
        let ns_small = median_ns(9, 20_000, || {
            let mut x = b.clone();
            black_box(lu.solve_mut(&mut x));
            black_box(x);
        });
        let rhs = nalgebra::DMatrix::from_column_slice(s, m, &b);
        let ns_nalgebra = median_ns(9, 20_000, || {
            let mut x = rhs.clone();
            black_box(nlu.solve_mut(&mut x));
            black_box(x);
        });
        println!(
            "seat system, {m:2} right-hand sides: small_lu {ns_small:6.0} ns, nalgebra {ns_nalgebra:6.0} ns"
        );
    }
}

/// The whole grid of `track.receptance@350kmh` in the default study (N = 8, 3 958 load
/// frequencies to 7.4 kHz, |j| ≤ 12, symmetric loading): what one loading of that node costs.
fn folded_full_grid(track: &rnpipe_track::periodic::Track, seats: &SeatModes, xp: &[f64]) {
    let req = default_request(track, seats, xp);
    let grid = LoadFrequencyGrid {
        bays_per_period: 8,
        count: 3958,
    };
    let t = Instant::now();
    let folded = FoldedGrid::new(&req, grid).run(&|| {}).expect("folded");
    black_box(&folded);
    println!(
        "folded grid, 350 km/h, the default study's {} load frequencies to 7.4 kHz: {:6.2} s",
        grid.count,
        t.elapsed().as_secs_f64()
    );
}

/// The same grid integrated where interpolation in Ω would not do (`track.receptance@v` with the
/// default `load_frequency_tolerance = 1e-4`).
fn sampled_full_grid(track: &rnpipe_track::periodic::Track, seats: &SeatModes, xp: &[f64]) {
    let req = default_request(track, seats, xp);
    let grid = LoadFrequencyGrid {
        bays_per_period: 8,
        count: 3958,
    };
    let work = Work {
        planned: &|_| {},
        done: &|| {},
    };
    let t = Instant::now();
    let sampled =
        receptances_on_grid(&req, grid, MovingLoadIntegral::Folded, 1e-4, &work).expect("sampled");
    let integrated = sampled.integrated.iter().filter(|&&i| i).count();
    black_box(&sampled);
    println!(
        "sampled grid, 350 km/h, the same {} load frequencies, {integrated} integrated: {:6.2} s",
        grid.count,
        t.elapsed().as_secs_f64()
    );
}

/// The Fourier-series grid of the default study at 350 km/h (N = 8, Δf = 1.87 Hz) up to 1 kHz,
/// `beta_rel_tol` as in pipeline.toml: the folded integral (both cores) against line integrals
/// (timed on every 40th load frequency, one core each, scaled to the grid).
fn folded_grid(track: &rnpipe_track::periodic::Track, seats: &SeatModes, xp: &[f64]) {
    let speed = 350.0 / 3.6;
    let req = default_request(track, seats, xp);
    let grid = LoadFrequencyGrid {
        bays_per_period: 8,
        count: 536,
    };
    let t = Instant::now();
    let folded = FoldedGrid::new(&req, grid).run(&|| {}).expect("folded");
    let tf = t.elapsed().as_secs_f64();
    let d_omega = grid.spacing(speed, track.bay_length);
    let t = Instant::now();
    let sample: Vec<usize> = (0..grid.count).step_by(40).collect();
    for &q in &sample {
        black_box(receptance_on_line(&req, q as f64 * d_omega));
    }
    let tl = t.elapsed().as_secs_f64() / sample.len() as f64;
    let mean_evals =
        folded.iter().map(|r| r.stats.evaluations).sum::<usize>() as f64 / grid.count as f64;
    println!(
        "folded grid, 350 km/h, {} load frequencies to 1 kHz: {:6.2} s ({:.2} ms per frequency, {:.0} integrand reads each); line integrals: {:.1} ms per frequency on one core ({:.0} s for the grid)",
        grid.count,
        tf,
        tf / grid.count as f64 * 1e3,
        mean_evals,
        tl * 1e3,
        tl * grid.count as f64
    );
}

/// The request of `track.receptance@350kmh` in the default study, symmetric loading.
fn default_request<'a>(
    track: &'a rnpipe_track::periodic::Track,
    seats: &'a SeatModes,
    xp: &'a [f64],
) -> ReceptanceRequest<'a> {
    ReceptanceRequest {
        track,
        seats: Some(seats),
        speed: 350.0 / 3.6,
        loading: Loading::Symmetric,
        x_primes: xp,
        j_max: 12,
        probes: &[],
        quadrature: BetaQuadrature {
            rel_tol: 1e-4,
            ..BetaQuadrature::default()
        },
    }
}
