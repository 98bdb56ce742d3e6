//! Timings of stage 1 (`cargo bench -p rnpipe-wheelset`) for the default wheelset of
//! `pipeline.toml` (10 mm elements, modes to 10 kHz, orders up to the automatic n_max for
//! 5 kHz and 400 km/h, pre-stress on): the cold build of the reduced model (mesh, pre-stress,
//! per-order assembly and Lanczos, projections), then what a speed costs once the model is
//! cached (the 4000-point receptance table of `wheelset.receptance@v`, by a factorisation per
//! order and frequency and from each order's eigenvectors; the modal coordinates that
//! `wheel.power@v` needs), and the kernels.

use rnpipe_wheelset::axisym::Material;
use rnpipe_wheelset::geometry::WheelsetShape;
use rnpipe_wheelset::model::{build, Body, LossFactors, MaxOrder, Reduction};
use rnpipe_wheelset::spinning::SpinningWheelset;
use std::f64::consts::PI;
use std::hint::black_box;
use std::time::Instant;

fn main() {
    let t = Instant::now();
    let mesh = WheelsetShape::default().mesh(0.01).unwrap();
    let t_mesh = t.elapsed().as_secs_f64();
    let contacts = vec![
        mesh.groups["contact_right"][0],
        mesh.groups["contact_left"][0],
    ];
    let nodes = mesh.nodes.len();
    let elements = mesh.elements.len();
    let body = Body {
        mesh,
        material: Material {
            youngs_modulus: 2.1e11,
            poisson_ratio: 0.3,
            density: 7850.0,
        },
        contacts,
        clamped: vec![],
    };
    let opts = Reduction {
        f_max_hz: 5000.0,
        mode_cutoff_factor: 2.0,
        max_order: MaxOrder::Auto { factor: 1.2 },
        max_spin: 400.0 / 3.6 / 0.43,
        prestress: true,
        residual_flexibility: false,
        loss: LossFactors {
            order0: 0.002,
            order1: 0.02,
            other: 0.0008,
        },
    };
    let t = Instant::now();
    let model = build(&body, &opts).unwrap();
    let t_build = t.elapsed().as_secs_f64();
    let modes: usize = model.orders.iter().map(|o| o.lambda.len()).sum();
    println!(
        "mesh: {elements} elements, {nodes} nodes ({:.0} dofs per order), generated in {:.1} ms",
        3.0 * nodes as f64,
        t_mesh * 1e3
    );
    println!(
        "cold build of the reduced model (orders 0..={}, {modes} modes to 10 kHz): {:8.2} s",
        model.max_order(),
        t_build
    );
    let freqs: Vec<f64> = (0..4000)
        .map(|i| 20.0 * (250.0f64).powf(i as f64 / 3999.0))
        .collect();
    for (label, speed) in [("not rotating", 0.0), ("350 km/h", 350.0)] {
        let spin = speed / 3.6 / 0.43;
        let t = Instant::now();
        use rayon::prelude::*;
        let s: f64 = freqs
            .par_iter()
            .map(|f| model.receptance(2.0 * PI * f, spin).unwrap()[(0, 0)].norm())
            .sum();
        black_box(s);
        println!(
            "a new speed with the model cached ({label}): 4000 frequencies {:8.3} s ({:.1} µs per frequency)",
            t.elapsed().as_secs_f64(),
            t.elapsed().as_secs_f64() * 1e6 / 4000.0
        );
    }
    // The same table at 350 km/h from each order's eigenvectors (Schur forms for the
    // rigid-body orders), the decomposition counted in.
    let spin = 350.0 / 3.6 / 0.43;
    let t = Instant::now();
    let spinning = SpinningWheelset::new(&model, spin);
    let t_decompose = t.elapsed().as_secs_f64();
    let (eigen, schur, all) = spinning.decomposed();
    use rayon::prelude::*;
    let s: f64 = freqs
        .par_iter()
        .map(|f| spinning.receptance(2.0 * PI * f).unwrap()[(0, 0)].norm())
        .sum();
    black_box(s);
    println!(
        "the same from the eigenvectors ({eigen} of {all} order/sign pencils; {schur} by Schur forms): \
         {:8.3} s with the decomposition ({:.1} ms of it)",
        t.elapsed().as_secs_f64(),
        t_decompose * 1e3
    );
    // What `wheel.power@v` asks at each force harmonic: every order's modal coordinates under
    // both loadings (symmetric and antisymmetric contact forces).
    let loads: [&[f64]; 2] = [&[1.0, 1.0], &[1.0, -1.0]];
    let nmax = model.max_order() as i32;
    let t = Instant::now();
    let s: f64 = freqs
        .par_iter()
        .map(|f| {
            let omega = 2.0 * PI * f;
            (-nmax..=nmax)
                .map(|n| {
                    let r = spinning.order_responses(n, omega - n as f64 * spin, &loads);
                    r.unwrap().iter().map(|x| x.q[0].norm()).sum::<f64>()
                })
                .sum::<f64>()
        })
        .sum();
    black_box(s);
    println!(
        "modal coordinates of every order, both loadings, 4000 frequencies at 350 km/h: {:8.3} s",
        t.elapsed().as_secs_f64()
    );
    let t = Instant::now();
    let mut count = 0;
    for n in -(model.max_order() as i32)..=model.max_order() as i32 {
        count += model.rotating_frequencies(n, spin).len();
    }
    println!(
        "rotating-frame natural frequencies, every order at 350 km/h ({count} roots): {:.1} ms",
        t.elapsed().as_secs_f64() * 1e3
    );
}
