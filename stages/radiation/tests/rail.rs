//! Rail radiation: radiation ratio limits, reciprocity, convergence with the element size.

use num_complex::Complex64 as C64;
use rnpipe_radiation::bem2p5d::{k0_k1, kappa};
use rnpipe_radiation::rail::RailPair;
use rnpipe_radiation::rail_section::chn60_outline;
use std::f64::consts::PI;

const C0: f64 = 343.0;
const RHO0: f64 = 1.21;

/// Radiation ratio `σ` of a vertically vibrating rail at β = 0 from the BEM solution, free field
/// (one rail) or over the slab (both rails, ground image).
fn sigma_free(f: f64) -> f64 {
    use rnpipe_radiation::bem2p5d::{panels, Problem};
    let single = panels(&[chn60_outline(0.004)]);
    let ch = vec![[0.011, 0.15], [-0.017, 0.145], [0.003, 0.08]];
    let prob = Problem {
        panels: &single,
        kappa: kappa(0.0, 2.0 * PI * f / C0),
        ground_z: None,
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
    let rails = RailPair::new(&chn60_outline(0.004), [0.75, -0.75], 0.1);
    let s = |f: f64, b: f64| rails.radiation_ratio(0, f, b, C0, RHO0);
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
#[test]
fn reciprocity_with_a_line_source() {
    let rails = RailPair::new(&chn60_outline(0.004), [0.75, -0.75], 0.1);
    let (f, beta) = (800.0, 3.0);
    let k = kappa(beta, 2.0 * PI * f / C0);
    let prob = rails.problem(f, beta, C0);
    let x = [4.0, 1.6];
    // (a) rail 0 vibrates: pressure at x.
    let (p, dpdn) = rails.solve(0, f, beta, C0, RHO0);
    let pa = prob.field(x, &p, &dpdn);
    // (b) a line source at x (with its ground image) scattered by the rigid rails: total
    // pressure on the rails p_b = incident + scattered, with ∂p_b/∂n = 0. Reciprocity:
    // p_a(x) = −∫_rail0 p_b ∂p_a/∂n ds (unit-strength source G).
    // Incident field of a unit line source at x with its ground image.
    let g = |y: [f64; 2]| -> C64 {
        [x, [x[0], -x[1]]]
            .iter()
            .map(|xs| {
                let r = ((y[0] - xs[0]).powi(2) + (y[1] - xs[1]).powi(2)).sqrt();
                k0_k1(k * r).0 / (2.0 * PI)
            })
            .sum()
    };
    // Incident normal derivative on the panels; scattered field with −∂p_inc/∂n.
    let dinc: Vec<C64> = rails
        .panels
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
    for (i, pan) in rails.panels.iter().enumerate() {
        let pb = g(pan.mid) + ps[i];
        integral += pb * dpdn[i] * pan.len;
    }
    let pb_rec = -integral;
    let e = (pb_rec - pa).norm() / pa.norm();
    println!("reciprocity: {pa:.4e} vs {pb_rec:.4e} ({e:.1e})");
    assert!(e < 2e-3, "{e}");
}

/// Convergence with element size: the pressure at a receiver 7.5 m away changes by less than
/// 0.1 dB from 4 mm to 2 mm panels at 2 kHz.
#[test]
fn convergence_with_element_size() {
    let x = [7.5, 3.5 + 0.276];
    let p = |h: f64| {
        let rails = RailPair::new(&chn60_outline(h), [0.75, -0.75], 0.1);
        let (s, d) = rails.solve(0, 2000.0, 5.0, C0, RHO0);
        rails.problem(2000.0, 5.0, C0).field(x, &s, &d)
    };
    let (a, b) = (p(0.004), p(0.002));
    let db = 20.0 * (a.norm() / b.norm()).log10();
    println!("4 mm vs 2 mm panels: {db:.4} dB");
    assert!(db.abs() < 0.1, "{db}");
}
