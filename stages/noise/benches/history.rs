//! Timings of the pass-by history kernels (`cargo bench -p rnpipe-noise`), each against the
//! direct form it replaced: the wheels of one bogie (two wheelsets, harmonics 1.35 Hz apart to
//! 7.6 kHz, the ground image) at the 7.5 m receiver over 4 s at 10 ms, and the track's pattern
//! of a whole train (32 wheelsets) in one band at 350 km/h over the history window of
//! `noise.history` (3 train lengths either side: 27 s); and the wheel's band integrals per unit
//! source that `noise.wheel_transfer` computes (both wheels, the ground image, 20 Hz–5 kHz
//! bands) for 400 harmonics to 7.4 kHz at 350 km/h.

use rnpipe_noise::history::{
    track_history, track_history_direct, wheel_history, wheel_history_direct, LineGeometry, Motion,
    Pattern, TimeAxis, WheelGeometry, WheelsetSource,
};
use rnpipe_noise::passby::{wheel_pair_band_integrals, WheelPole};
use rnpipe_numerics::bands::bands_between;
use rnpipe_radiation::moving_source::MovingSource;
use std::hint::black_box;
use std::time::Instant;

fn main() {
    let motion = Motion {
        speed: 350.0 / 3.6,
        c0: 343.0,
        rho0: 1.21,
    };
    let f0 = 1.35;
    let q2: Vec<f64> = (1..=(7600.0 / f0) as usize)
        .map(|k| 1e-6 / (1.0 + (k as f64 * f0 / 500.0).powi(2)))
        .collect();
    let wheelsets = [0.0, -2.5].map(|x0| WheelsetSource { x0, q2: q2.clone() });
    let bands = bands_between(20.0, 5000.0);
    let axis = TimeAxis::covering(-2.0, 2.0, 0.01);
    let geometry = WheelGeometry {
        source: [0.75, 0.9],
        receiver: [7.5, 4.4],
        ground: true,
        pole: WheelPole::Monopole,
    };
    let time = |f: &dyn Fn() -> Vec<f64>| {
        let t = Instant::now();
        black_box(f());
        t.elapsed().as_secs_f64()
    };
    let fast = time(&|| wheel_history(&wheelsets, f0, geometry, motion, &bands, axis));
    let direct = time(&|| wheel_history_direct(&wheelsets, f0, geometry, motion, &bands, axis));
    println!(
        "wheel history, 2 wheelsets x {} harmonics x {} steps: {:8.3} s by pairs, {:8.3} s term by term",
        q2.len(),
        axis.len,
        fast,
        direct
    );
    let source = MovingSource {
        speed: motion.speed,
        start: [0.0, 0.75, 0.9],
        ground: true,
        rho0: motion.rho0,
        c0: motion.c0,
    };
    let harmonics = 400;
    let spacing = 7400.0 / harmonics as f64;
    let integrals = time(&|| {
        (1..=harmonics)
            .flat_map(|k| {
                let omega = 2.0 * std::f64::consts::PI * k as f64 * spacing;
                wheel_pair_band_integrals(
                    WheelPole::Monopole,
                    source,
                    true,
                    [7.5, 4.4],
                    omega,
                    &bands,
                )
            })
            .map(|(_, e)| e)
            .collect()
    });
    println!(
        "wheel band integrals, {harmonics} harmonics to 7.4 kHz, both wheels: {:8.3} s ({:.2} ms per harmonic)",
        integrals,
        1e3 * integrals / harmonics as f64
    );
    let pattern = Pattern {
        wheelsets: (0..32).map(|l| (-(l as f64) * 6.0, 1.0)).collect(),
        energy_decay_per_m: 0.1,
    };
    let line = LineGeometry {
        distance: 7.2,
        image_distance: 7.6,
    };
    let axis = TimeAxis::covering(-6.5, 8.6, 0.01);
    let fast = time(&|| track_history(&pattern, line, motion, 1e-3, axis, 1000.0));
    let direct = time(&|| track_history_direct(&pattern, line, motion, 1e-3, axis, 1000.0));
    println!(
        "track history, one band, 32 wheelsets, {} steps: {:8.4} s by correlation, {:8.4} s pair by pair",
        axis.len, fast, direct
    );
}
