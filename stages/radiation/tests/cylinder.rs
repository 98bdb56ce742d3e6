//! The 2.5D BEM against closed forms: an infinite circular cylinder with an axial wavenumber β,
//! pulsating (order 0) and oscillating (order 1), below and above k₀, at and near the irregular
//! frequencies of the interior; a cylinder over a rigid plane vs the cylinder and its explicit
//! mirror twin; β = 0 against the 2D Hankel solution.

use num_complex::Complex64 as C64;
use rnpipe_radiation::bem2p5d::{k0_k1, kappa, panels, Panel, Problem};
use std::f64::consts::PI;

fn circle(c: [f64; 2], a: f64, n: usize) -> Vec<[f64; 2]> {
    (0..n)
        .map(|i| {
            let t = 2.0 * PI * i as f64 / n as f64;
            [c[0] + a * t.cos(), c[1] + a * t.sin()]
        })
        .collect()
}

fn chief(c: [f64; 2], a: f64) -> Vec<[f64; 2]> {
    [
        (0.31, 0.4),
        (0.53, 2.2),
        (0.17, 4.1),
        (0.44, 5.3),
        (0.62, 1.1),
    ]
    .iter()
    .map(|&(r, t): &(f64, f64)| [c[0] + r * a * t.cos(), c[1] + r * a * t.sin()])
    .collect()
}

/// Closed-form surface pressure of order m for ∂p/∂n = cos(mφ) on a cylinder of radius a:
/// p = K_m(κr)/(κ K_m'(κa)) cos(mφ).
fn exact(m: u32, k: C64, a: f64, r: f64) -> C64 {
    let km = |z: C64, order: u32| {
        let (k0, k1) = k0_k1(z);
        match order {
            0 => k0,
            1 => k1,
            _ => unreachable!(),
        }
    };
    let z = k * a;
    let dk = match m {
        0 => -km(z, 1),
        _ => -km(z, 0) - km(z, 1) / z,
    };
    km(k * r, m) / (k * dk)
}

fn db(a: C64, b: C64) -> f64 {
    (20.0 * (a.norm() / b.norm()).log10()).abs()
}

fn run(m: u32, k0a: f64, beta_over_k0: f64, n: usize) -> (f64, f64) {
    run_with(m, k0a, beta_over_k0, n, true)
}

fn run_with(m: u32, k0a: f64, beta_over_k0: f64, n: usize, use_chief: bool) -> (f64, f64) {
    let a = 0.1;
    let k0 = k0a / a;
    let k = kappa(beta_over_k0 * k0, k0);
    let poly = circle([0.0, 0.0], a, n);
    let pans = panels(&[poly]);
    let ch = if use_chief {
        chief([0.0, 0.0], a)
    } else {
        vec![]
    };
    let prob = Problem {
        panels: &pans,
        kappa: k,
        ground_z: None,
        mirror_y: None,
        chief: &ch,
    };
    let phi = |p: &Panel| p.mid[1].atan2(p.mid[0]);
    let q: Vec<C64> = pans
        .iter()
        .map(|p| C64::new((m as f64 * phi(p)).cos(), 0.0))
        .collect();
    let sol = prob.solve(&q);
    // Surface: compare at panel midpoints of maximal cos(mφ) (φ near 0); field at 3a.
    let rm = pans[0].mid[0].hypot(pans[0].mid[1]);
    let surf = db(
        sol[0] / (m as f64 * phi(&pans[0])).cos(),
        exact(m, k, a, rm),
    );
    let x = [3.0 * a * 0.3f64.cos(), 3.0 * a * 0.3f64.sin()];
    let far = db(
        prob.field(x, &sol, &q) / (m as f64 * 0.3).cos(),
        exact(m, k, a, 3.0 * a),
    );
    (surf, far)
}

/// Within 0.2 dB from k₀a = 0.05 to 20 (panels: 10 per wavelength at least), β
/// below (0, 0.5 k₀) and above (2 k₀) k₀, orders 0 and 1.
#[test]
fn cylinder_matches_closed_form_both_sides_of_k0() {
    for m in [0u32, 1] {
        for k0a in [0.05f64, 0.5, 2.0, 7.0, 20.0] {
            for ratio in [0.0, 0.5, 2.0] {
                let n = ((20.0 * k0a).max(64.0) as usize)
                    .next_power_of_two()
                    .min(512);
                let (s, f) = run(m, k0a, ratio, n);
                println!("m = {m}, k0a = {k0a}, beta/k0 = {ratio}, {n} panels: surface {s:.4} dB, field {f:.4} dB");
                assert!(
                    s < 0.2 && f < 0.2,
                    "m = {m} k0a = {k0a} β/k0 = {ratio}: {s} {f}"
                );
            }
        }
    }
}

/// Near and at the irregular frequencies of the interior (J₀(k_r a) = 0 at 2.4048,
/// J₁(k_r a) = 0 at 3.8317, k_r = √(k₀² − β²)) the CHIEF points keep the solution right.
#[test]
fn irregular_frequencies_are_suppressed() {
    for (m, kra) in [
        (0u32, 2.404_825_557_695_773),
        (1, 3.831_705_970_207_512),
        (0, 5.520_078_110_286_311),
    ] {
        for ratio in [0.0, 0.6] {
            // k_r a fixed: k₀ a = k_r a / √(1 − ratio²).
            let k0a = kra / (1.0f64 - ratio * ratio).sqrt();
            let (s, f) = run(m, k0a, ratio, 128);
            let (s0, _) = run_with(m, k0a, ratio, 128, false);
            println!("m = {m}, k_r a = {kra:.4}, beta/k0 = {ratio}: surface {s:.4} dB, field {f:.4} dB (without CHIEF: surface {s0:.2} dB)");
            assert!(s < 0.2 && f < 0.2, "{m} {kra} {ratio}: {s} {f}");
            // Without the CHIEF points the surface equation is (nearly) singular here.
            assert!(
                s0 > 1.0,
                "the irregular frequency should show without CHIEF: {s0}"
            );
        }
    }
}

/// A cylinder over a rigid plane (image sources) vs the same cylinder and its mirror
/// twin in the free field, driven symmetrically.
#[test]
fn rigid_plane_equals_mirror_twin() {
    let (a, h) = (0.08, 0.15);
    let k0 = 2.0 * PI * 1000.0 / 343.0;
    for beta in [0.0, 0.7 * k0, 1.5 * k0] {
        let k = kappa(beta, k0);
        let body = circle([0.05, h], a, 96);
        let single = panels(std::slice::from_ref(&body));
        // Twin: mirror in z = 0, reversed to stay counter-clockwise.
        let mut twin: Vec<[f64; 2]> = body.iter().map(|p| [p[0], -p[1]]).collect();
        twin.reverse();
        let both = panels(&[body, twin]);
        let ch = chief([0.05, h], a);
        let ch2: Vec<[f64; 2]> = ch
            .iter()
            .copied()
            .chain(ch.iter().map(|p| [p[0], -p[1]]))
            .collect();
        let q1: Vec<C64> = single
            .iter()
            .map(|p| C64::new(1.0 + p.normal[0], 0.0))
            .collect();
        let q2: Vec<C64> = both
            .iter()
            .map(|p| C64::new(1.0 + p.normal[0], 0.0))
            .collect();
        let ground = Problem {
            panels: &single,
            kappa: k,
            ground_z: Some(0.0),
            mirror_y: None,
            chief: &ch,
        };
        let free = Problem {
            panels: &both,
            kappa: k,
            ground_z: None,
            mirror_y: None,
            chief: &ch2,
        };
        let (s1, s2) = (ground.solve(&q1), free.solve(&q2));
        let mut worst: f64 = 0.0;
        for i in 0..single.len() {
            worst = worst.max((s1[i] - s2[i]).norm() / s2[i].norm());
        }
        let x = [1.2, 0.9];
        let (f1, f2) = (ground.field(x, &s1, &q1), free.field(x, &s2, &q2));
        println!(
            "beta/k0 = {:.2}: surface {worst:.2e}, field {:.2e}",
            beta / k0,
            (f1 - f2).norm() / f2.norm()
        );
        assert!(worst < 1e-6 && (f1 - f2).norm() < 1e-6 * f2.norm());
    }
}
