//! Timings of the 2.5D BEM (`cargo bench -p rnpipe-radiation`): one (f, β) solve of the two
//! default rails over the slab (4 mm panels) and one Eq. 22 slab integral; the figures that size
//! the RSTF/SSTF grids of stage 5. And the axisymmetric BEM's kernels at the top frequency of
//! `wheel.radiation`: the ring integrals of one collocation row and the far-field kernels at one
//! polar angle, on a wheel-sized section of 900 panels, orders 0–11.

use rnpipe_radiation::bem2p5d::kappa;
use rnpipe_radiation::bem_axisym::{ring_panels, AxisymProblem};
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
    axisymmetric();
}

/// A wheel-sized closed section (axle 0.1 m, web, rim to r = 0.46 m) of 900 panels at 7.7 kHz.
fn axisymmetric() {
    let corners = [
        [0.0, -1.0],
        [0.1, -1.0],
        [0.1, -0.8],
        [0.4, -0.78],
        [0.46, -0.8],
        [0.46, -0.65],
        [0.4, -0.67],
        [0.1, -0.65],
        [0.1, 0.0],
    ];
    let per_edge = 900 / (corners.len() - 1);
    let mut pts = vec![];
    for w in corners.windows(2) {
        for i in 0..per_edge {
            let t = i as f64 / per_edge as f64;
            pts.push([
                w[0][0] + t * (w[1][0] - w[0][0]),
                w[0][1] + t * (w[1][1] - w[0][1]),
            ]);
        }
    }
    pts.push(*corners.last().expect("corners"));
    let panels = ring_panels(&pts, false);
    let problem = AxisymProblem {
        panels: &panels,
        k: 2.0 * PI * 7700.0 / 343.0,
        max_order: 11,
        chief: &[],
    };
    let row = panels.len() / 3;
    let x = panels[row].mid;
    // The fastest of ten rows (the machine's other work only ever adds time).
    let best = (0..10)
        .map(|_| {
            let t = Instant::now();
            for (j, p) in panels.iter().enumerate() {
                std::hint::black_box(problem.ring_integrals(x, p, j == row));
            }
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min);
    println!(
        "axisymmetric BEM, ring integrals of one row ({} panels, 7.7 kHz, orders 0-11): {:8.3} ms",
        panels.len(),
        best * 1e3
    );
    let t = Instant::now();
    let reps = 5;
    for _ in 0..reps {
        std::hint::black_box(problem.far_kernels(1.1));
    }
    println!(
        "axisymmetric BEM, far-field kernels at one polar angle:                   {:8.3} ms",
        t.elapsed().as_secs_f64() * 1e3 / reps as f64
    );
    mirrored(&pts);
}

/// The whole solve of a wheelset (the section above and its image in y = 0, 2 x 200 panels,
/// 12 CHIEF rings, orders 0-8, ten right-hand sides per order) at 2.5 kHz: on the whole surface
/// and as the two mirrored halves.
fn mirrored(half: &[[f64; 2]]) {
    let step = (half.len() / 200).max(1);
    let mut pts: Vec<[f64; 2]> = half.iter().step_by(step).copied().collect();
    if pts.last() != half.last() {
        pts.push(*half.last().expect("points"));
    }
    let image: Vec<[f64; 2]> = pts.iter().rev().skip(1).map(|p| [p[0], -p[1]]).collect();
    pts.extend(image);
    let panels = ring_panels(&pts, false);
    let mirror = rnpipe_radiation::bem_axisym::mirror_images(&panels).expect("a mirrored body");
    let chief: Vec<[f64; 2]> = (0..12)
        .map(|i| [0.05 + 0.03 * i as f64, -0.9 + 0.15 * i as f64])
        .collect();
    let problem = AxisymProblem {
        panels: &panels,
        k: 2.0 * PI * 2500.0 / 343.0,
        max_order: 8,
        chief: &chief,
    };
    let np = panels.len();
    let q: Vec<Vec<num_complex::Complex64>> = (0..=8)
        .map(|n| {
            (0..10 * np)
                .map(|i| num_complex::Complex64::new((i % 7) as f64, n as f64))
                .collect()
        })
        .collect();
    let time = |f: &dyn Fn()| {
        (0..3)
            .map(|_| {
                let t = Instant::now();
                f();
                t.elapsed().as_secs_f64()
            })
            .fold(f64::INFINITY, f64::min)
    };
    let direct = time(&|| {
        std::hint::black_box(problem.solve_direct(&q));
    });
    let halves = time(&|| {
        std::hint::black_box(problem.solve_mirrored(&mirror, &q));
    });
    println!(
        "axisymmetric BEM, solve of a mirrored wheelset ({np} panels, 2.5 kHz): whole {:7.3} s, halves {:7.3} s",
        direct, halves
    );
}
