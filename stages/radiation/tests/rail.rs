//! Rail radiation: radiation ratio limits, reciprocity, convergence with the element size.

use num_complex::Complex64 as C64;
use rnpipe_radiation::bem2p5d::{k0_k1, kappa, Problem};
use rnpipe_radiation::rail::RailPair;
use rnpipe_radiation::rail_section::chn60_outline;
use std::f64::consts::PI;

const C0: f64 = 343.0;
const RHO0: f64 = 1.21;

/// Radiation ratio `σ` of a vertically vibrating rail at β = 0 from the BEM solution, free field
/// (one rail) or over the slab (both rails, ground image).
fn sigma_free(f: f64) -> f64 {
    use rnpipe_radiation::bem2p5d::panels;
    let single = panels(&[chn60_outline(0.004)]);
    let ch = vec![[0.011, 0.15], [-0.017, 0.145], [0.003, 0.08]];
    let prob = Problem {
        panels: &single,
        kappa: kappa(0.0, 2.0 * PI * f / C0),
        ground_z: None,
        mirror_y: None,
        chief: &ch,
    };
    let w = 2.0 * PI * f;
    let q: Vec<C64> = single
        .iter()
        .map(|p| C64::new(0.0, -w * RHO0) * p.normal[1])
        .collect();
    let p = prob.solve(&q);
    let (mut pw, mut v2) = (0.0, 0.0);
    for (i, pan) in single.iter().enumerate() {
        let vn = -q[i] / C64::new(0.0, w * RHO0);
        pw += 0.5 * (p[i] * vn.conj()).re * pan.len;
        v2 += 0.5 * vn.norm_sqr() * pan.len;
    }
    pw / (RHO0 * C0 * v2)
}

/// Low frequencies: the free rail is a 2D dipole, σ ∝ f³; over the rigid slab the rail and its
/// mirror image form a quadrupole, σ ∝ f⁵. Above k₀ nothing radiates. At high frequency σ
/// scatters about 1 (0.65, 0.81, 1.59 at 3, 4, 5 kHz for the free rail; a peak of 1.86 at
/// 2 kHz, stable under mesh and CHIEF changes).
#[test]
fn radiation_ratio_limits() {
    let rails = RailPair::new(&chn60_outline(0.004), 0.75, 0.1, true);
    let s = |f: f64, b: f64| {
        let k0 = 2.0 * PI * f / C0;
        rails.radiation_ratio(k0, &rails.boundary(kappa(b, k0)))
    };
    let slope_ground = (s(100.0, 0.0) / s(50.0, 0.0)).log2();
    let slope_free = (sigma_free(100.0) / sigma_free(50.0)).log2();
    println!("low-frequency slopes: free {slope_free:.2}, over the slab {slope_ground:.2}");
    assert!((slope_free - 3.0).abs() < 0.3, "{slope_free}");
    assert!((slope_ground - 5.0).abs() < 0.3, "{slope_ground}");
    let high: f64 = [3000.0, 4000.0, 5000.0]
        .iter()
        .map(|f| sigma_free(*f))
        .sum::<f64>()
        / 3.0;
    println!("mean σ of the free rail over 3-5 kHz: {high:.3}");
    assert!(high > 0.7 && high < 1.3, "{high}");
    let k0 = 2.0 * PI * 1000.0 / C0;
    let ev = s(1000.0, 1.5 * k0);
    assert!(ev.abs() < 1e-9, "{ev}");
}

/// Reciprocity: the pressure at x radiated by the vibrating rail equals, with source and receiver
/// swapped, the pressure that a unit line source at x (with its ground image) produces on the
/// rigid rails, weighted by the rail's normal derivative: `p_a(x) = −∫ p_b ∂p_a/∂n ds` (both rails
/// and the ground present in both problems).
/// CHIEF points of both rails (rail 0's and their mirror images), for the unreduced problem.
fn both_chief(rails: &RailPair) -> Vec<[f64; 2]> {
    rails
        .chief
        .iter()
        .flat_map(|c| [*c, [-c[0], c[1]]])
        .collect()
}

#[test]
fn reciprocity_with_a_line_source() {
    let rails = RailPair::new(&chn60_outline(0.004), 0.75, 0.1, true);
    let (f, beta) = (800.0, 3.0);
    let k = kappa(beta, 2.0 * PI * f / C0);
    let full = rails.full_panels();
    let ch = both_chief(&rails);
    let prob = Problem {
        panels: &full,
        kappa: k,
        ground_z: Some(0.0),
        mirror_y: None,
        chief: &ch,
    };
    let x = [4.0, 1.6];
    // (a) rail 0 vibrates (∂u/∂n = n_z on rail 0, 0 on rail 1): u at x.
    let b = rails.boundary(k);
    let ua = rails.field(k, &b, x)[0];
    let u_surf = rails.full_surface(&b, 0);
    let dudn: Vec<C64> = full
        .iter()
        .enumerate()
        .map(|(i, p)| {
            C64::new(
                if i < rails.panels.len() {
                    p.normal[1]
                } else {
                    0.0
                },
                0.0,
            )
        })
        .collect();
    let ua_full = prob.field(x, &u_surf, &dudn);
    // (b) a line source at x (with its ground image) scattered by the rigid rails: total
    // pressure on the rails p_b = incident + scattered, with ∂p_b/∂n = 0. Reciprocity:
    // u_a(x) = −∫_rail0 p_b ∂u_a/∂n ds (unit-strength source G).
    let g = |y: [f64; 2]| -> C64 {
        [x, [x[0], -x[1]]]
            .iter()
            .map(|xs| {
                let r = ((y[0] - xs[0]).powi(2) + (y[1] - xs[1]).powi(2)).sqrt();
                k0_k1(k * r).0 / (2.0 * PI)
            })
            .sum()
    };
    let dinc: Vec<C64> = full
        .iter()
        .map(|pan| {
            let mut s = C64::new(0.0, 0.0);
            for xs in [x, [x[0], -x[1]]] {
                let d = [pan.mid[0] - xs[0], pan.mid[1] - xs[1]];
                let r = (d[0] * d[0] + d[1] * d[1]).sqrt();
                let (_, k1v) = k0_k1(k * r);
                s += -k * k1v * (d[0] * pan.normal[0] + d[1] * pan.normal[1]) / r / (2.0 * PI);
            }
            s
        })
        .collect();
    let neg: Vec<C64> = dinc.iter().map(|v| -v).collect();
    let ps = prob.solve(&neg);
    let mut integral = C64::new(0.0, 0.0);
    for (i, pan) in full.iter().enumerate() {
        integral += (g(pan.mid) + ps[i]) * dudn[i] * pan.len;
    }
    let ub = -integral;
    let e = (ub - ua).norm() / ua.norm();
    let e_sym = (ua_full - ua).norm() / ua.norm();
    println!("reciprocity: {ua:.4e} vs {ub:.4e} ({e:.1e}); half vs full field {e_sym:.1e}");
    assert!(e < 2e-3, "{e}");
    assert!(e_sym < 1e-10, "{e_sym}");
}

/// The even/odd reduction on one rail's panels gives the same surface solution as the explicit
/// two-rail problem, radiating and evanescent, with and without the ground.
#[test]
fn symmetry_reduction_equals_the_two_rail_problem() {
    for ground in [true, false] {
        let rails = RailPair::new(&chn60_outline(0.006), 0.75, 0.1, ground);
        let full = rails.full_panels();
        let ch = both_chief(&rails);
        for k in [kappa(0.0, 20.0), kappa(12.0, 20.0), kappa(25.0, 20.0)] {
            let prob = Problem {
                panels: &full,
                kappa: k,
                ground_z: ground.then_some(0.0),
                mirror_y: None,
                chief: &ch,
            };
            let b = rails.boundary(k);
            for rail in 0..2 {
                let n = rails.panels.len();
                let q: Vec<C64> = full
                    .iter()
                    .enumerate()
                    .map(|(i, p)| {
                        C64::new(
                            if (i < n) == (rail == 0) {
                                p.normal[1]
                            } else {
                                0.0
                            },
                            0.0,
                        )
                    })
                    .collect();
                let direct = prob.solve(&q);
                let reduced = rails.full_surface(&b, rail);
                let scale = direct.iter().map(|v| v.norm()).fold(0.0, f64::max);
                let worst = direct
                    .iter()
                    .zip(&reduced)
                    .map(|(a, b)| (a - b).norm())
                    .fold(0.0, f64::max)
                    / scale;
                println!("ground {ground}, κ = {k:.2}, rail {rail}: {worst:.1e}");
                assert!(worst < 1e-6, "{worst}");
            }
        }
    }
}

/// Convergence with element size: the pressure at a receiver 7.5 m away changes by less than
/// 0.1 dB from 4 mm to 2 mm panels at 2 kHz.
#[test]
fn convergence_with_element_size() {
    let x = [7.5, 3.5 + 0.276];
    let p = |h: f64| {
        let rails = RailPair::new(&chn60_outline(h), 0.75, 0.1, true);
        let k = kappa(5.0, 2.0 * PI * 2000.0 / C0);
        rails.field(k, &rails.boundary(k), x)[0]
    };
    let (a, b) = (p(0.004), p(0.002));
    let db = 20.0 * (a.norm() / b.norm()).log10();
    println!("4 mm vs 2 mm panels: {db:.4} dB");
    assert!(db.abs() < 0.1, "{db}");
}
