//! The moving monopole: Eqs. 13 and 19 against the retarded-time solution, Fourier transformed
//! numerically; Parseval; the stationary limit; Eq. 11 against the monopole's power.

use num_complex::Complex64 as C64;
use rayon::prelude::*;
use rnpipe_numerics::quadrature::{integrate_adaptive, AdaptiveOptions};
use rnpipe_radiation::moving_source::{
    dipole_moment, dipole_power, image_power_factor, monopole_power, volume_velocity, MovingSource,
};
use std::f64::consts::PI;

const RHO0: f64 = 1.21;
const C0: f64 = 343.0;

fn adaptive(f: impl Fn(f64) -> C64, bps: &[f64]) -> C64 {
    integrate_adaptive(
        |x, out| out[0] = f(x),
        bps,
        1,
        AdaptiveOptions {
            rel_tol: 1e-9,
            abs_tol: 0.0,
            max_panels: 200_000,
        },
    )
    .0[0]
}

/// Eq. 11: the power of the stationary monopole `p = iΩρ₀Q e^{−ikR}/4πR` integrated over a
/// sphere, and its inverse.
#[test]
fn eq11_is_the_monopole_power() {
    let (omega, q) = (2.0 * PI * 500.0, 2e-3);
    let k = omega / C0;
    let r = 3.0;
    let p = (C64::new(0.0, omega * RHO0 * q) * C64::new(0.0, -k * r).exp() / (4.0 * PI * r)).norm();
    let w = p * p / (2.0 * RHO0 * C0) * 4.0 * PI * r * r;
    assert!((w / monopole_power(q, omega, RHO0, C0) - 1.0).abs() < 1e-12);
    assert!((volume_velocity(w, omega, RHO0, C0) / q - 1.0).abs() < 1e-12);
}

/// Mach 0.3, source 0.43 m above a rigid ground, receiver 7.5 m to the side at 1.2 m (Eq. 19
/// with its image): the spectrum of Eq. 19 against the DFT of the retarded-time signal over
/// ±30 s. Parseval (energy) within 1 %, the 1 Hz band of highest level within 0.5 dB.
#[test]
fn eq19_matches_the_time_domain_solution_at_mach_03() {
    let f_src = 200.0;
    let omega = 2.0 * PI * f_src;
    let mach = 0.3;
    let s = MovingSource {
        speed: mach * C0,
        start: [0.0, 0.0, 0.43],
        ground: true,
        rho0: RHO0,
        c0: C0,
    };
    let rec = [0.0, 7.5, 1.2];
    let (dt, t_max) = (1.0 / 2000.0, 30.0);
    let n = (2.0 * t_max / dt) as usize;
    let ts: Vec<f64> = (0..n).map(|i| -t_max + (i as f64 + 0.5) * dt).collect();
    let p: Vec<C64> = ts
        .par_iter()
        .map(|t| s.time_signal(*t, omega, rec))
        .collect();
    let e_time: f64 = p.iter().map(|v| v.norm_sqr()).sum::<f64>() * dt;
    let (f_lo, f_hi) = (f_src / (1.0 + mach), f_src / (1.0 - mach));
    let e_freq = adaptive(
        |f| C64::new(s.spectrum(f, omega, rec).norm_sqr(), 0.0),
        &[1.0, f_lo, f_hi, 3.0 * f_hi],
    )
    .re;
    let parseval = e_freq / e_time - 1.0;
    println!("energy: spectrum {e_freq:.6e}, time signal {e_time:.6e} ({parseval:+.2e})");
    assert!(parseval.abs() < 0.01, "{parseval}");
    // 1 Hz bands across the Doppler band.
    let bands: Vec<f64> = ((f_lo - 10.0) as usize..(f_hi + 10.0) as usize)
        .map(|b| b as f64)
        .collect();
    let dft = |f: f64| -> C64 {
        p.iter()
            .zip(&ts)
            .map(|(v, t)| v * C64::new(0.0, -2.0 * PI * f * t).exp())
            .sum::<C64>()
            * dt
    };
    let levels: Vec<(f64, f64, f64)> = bands
        .par_iter()
        .map(|b| {
            let m = 16;
            let e_dft: f64 = (0..m)
                .map(|i| dft(b + (i as f64 + 0.5) / m as f64).norm_sqr() / m as f64)
                .sum();
            let e_eq = adaptive(
                |f| C64::new(s.spectrum(f, omega, rec).norm_sqr(), 0.0),
                &[*b, b + 1.0],
            )
            .re;
            (*b, 10.0 * e_eq.log10(), 10.0 * e_dft.log10())
        })
        .collect();
    let peak = levels
        .iter()
        .copied()
        .fold((0.0, f64::MIN, 0.0), |a, l| if l.1 > a.1 { l } else { a });
    println!(
        "peak band {} Hz: Eq. 19 {:.3} dB, DFT {:.3} dB",
        peak.0, peak.1, peak.2
    );
    assert!((peak.1 - peak.2).abs() < 0.5, "{peak:?}");
    let worst = levels
        .iter()
        .filter(|l| l.1 > peak.1 - 20.0)
        .map(|l| (l.1 - l.2).abs())
        .fold(0.0, f64::max);
    println!("worst band within 20 dB of the peak: {worst:.3} dB");
    assert!(worst < 1.0, "{worst}");
}

/// Mach → 0: the pressure at t = 0 from the inverse transform of Eq. 13 tends to the stationary
/// monopole `iΩρ₀ e^{−ikR}/4πR` (free field), the difference falling like M² (1.7e−3 at M = 0.01,
/// 1.7e−5 at M = 0.001; the receiver is abeam of the source, so the retardation is second order).
#[test]
fn slow_source_is_the_stationary_monopole() {
    let f_src = 300.0;
    let omega = 2.0 * PI * f_src;
    let rec = [0.0, 6.0, 2.0];
    let r0 = 6f64.hypot(2.0);
    let k = omega / C0;
    let stat = C64::new(0.0, omega * RHO0) * C64::new(0.0, -k * r0).exp() / (4.0 * PI * r0);
    let err: Vec<f64> = [0.01, 0.001]
        .iter()
        .map(|mach| {
            let s = MovingSource {
                speed: mach * C0,
                start: [0.0, 0.0, 0.0],
                ground: false,
                rho0: RHO0,
                c0: C0,
            };
            let (f_lo, f_hi) = (f_src / (1.0 + mach), f_src / (1.0 - mach));
            // Radiating band [f_lo, f_hi] split finely (the integrand turns over k₀r/π times)
            // and the evanescent tails, which decay within c·30/(2πr) of the edges.
            let tail = s.speed * 30.0 / (2.0 * PI * r0);
            let mut bps = vec![f_lo - tail];
            bps.extend((0..=64).map(|i| f_lo + (f_hi - f_lo) * i as f64 / 64.0));
            bps.push(f_hi + tail);
            let p0 = adaptive(|f| s.spectrum(f, omega, rec), &bps);
            let e = (p0 - stat).norm() / stat.norm();
            println!("M = {mach}: p(0) = {p0:.5e}, stationary {stat:.5e}, relative {e:.2e}");
            e
        })
        .collect();
    assert!(err[0] < 0.05 && err[1] < 0.005, "{err:?}");
    assert!(err[1] < 0.02 * err[0], "{err:?}");
}

/// The dipole option: its power formula against the far field of two close monopoles, and its
/// moving spectrum against the time signal of two monopoles ±1/d at y₀ ± d/2 (Mach 0.3, over the
/// ground): Parseval within 1 %.
#[test]
fn moving_dipole_matches_two_monopoles() {
    let (omega, d) = (2.0 * PI * 400.0, 1e-3);
    let k = omega / C0;
    // Stationary: |p| of the pair in the far field, integrated over a sphere.
    let r = 50.0;
    let (mut w, n) = (0.0, 400);
    for i in 0..n {
        let th = PI * (i as f64 + 0.5) / n as f64;
        let at = [r * th.sin(), r * th.cos()];
        let p = |y0: f64, q: f64| {
            let rr = at[0].hypot(at[1] - y0);
            C64::new(0.0, omega * RHO0 * q) * C64::new(0.0, -k * rr).exp() / (4.0 * PI * rr)
        };
        // The pair on the polar axis (the second coordinate): the pattern is axisymmetric.
        let pt = p(0.5 * d, 1.0 / d) + p(-0.5 * d, -1.0 / d);
        w += pt.norm_sqr() / (2.0 * RHO0 * C0) * 2.0 * PI * r * r * th.sin() * PI / n as f64;
    }
    println!(
        "dipole power {w:.6e} vs formula {:.6e}",
        dipole_power(1.0, omega, RHO0, C0)
    );
    assert!((w / dipole_power(1.0, omega, RHO0, C0) - 1.0).abs() < 1e-3);
    assert!(
        (dipole_moment(dipole_power(2.0, omega, RHO0, C0), omega, RHO0, C0) - 2.0).abs() < 1e-12
    );
    // Moving: spectrum energy vs the two-monopole time signal.
    let f_src = 200.0;
    let om = 2.0 * PI * f_src;
    let mach = 0.3;
    let src = |y0: f64| MovingSource {
        speed: mach * C0,
        start: [0.0, y0, 0.43],
        ground: true,
        rho0: RHO0,
        c0: C0,
    };
    let rec = [0.0, 7.5, 1.2];
    let h = 1e-3;
    let (dt, t_max) = (1.0 / 2000.0, 30.0);
    let n = (2.0 * t_max / dt) as usize;
    let e_time: f64 = (0..n)
        .into_par_iter()
        .map(|i| {
            let t = -t_max + (i as f64 + 0.5) * dt;
            let p =
                (src(0.5 * h).time_signal(t, om, rec) - src(-0.5 * h).time_signal(t, om, rec)) / h;
            p.norm_sqr() * dt
        })
        .sum();
    let s = src(0.0);
    let (f_lo, f_hi) = (f_src / (1.0 + mach), f_src / (1.0 - mach));
    let e_freq = adaptive(
        |f| C64::new(s.spectrum_dipole_y(f, om, rec).norm_sqr(), 0.0),
        &[1.0, f_lo, f_hi, 3.0 * f_hi],
    )
    .re;
    let e = e_freq / e_time - 1.0;
    println!("moving dipole energy: spectrum {e_freq:.6e}, two monopoles {e_time:.6e} ({e:+.2e})");
    assert!(e.abs() < 0.01, "{e}");
}

/// The ground correction of a monopole's power: the far field of source and image integrated
/// over the upper half space against `1 + sin(2kh)/2kh`, from 2 (kh → 0) towards 1.
#[test]
fn image_power_factor_matches_the_half_space_integral() {
    for (k, h) in [(0.1, 0.5), (2.0, 0.7), (20.0, 0.8)] {
        let n = 4000;
        let mut s = 0.0;
        for i in 0..n {
            let u = (i as f64 + 0.5) / n as f64; // cos θ over the upper half
            s += 4.0 * (k * h * u).cos().powi(2) / n as f64;
        }
        // Hemisphere integral relative to the free field's full sphere (4π): 2π s / 4π.
        let numeric = 0.5 * s;
        let e = (numeric / image_power_factor(k, h) - 1.0).abs();
        println!(
            "kh = {}: {numeric:.6} vs {:.6}",
            k * h,
            image_power_factor(k, h)
        );
        assert!(e < 1e-6, "{e}");
    }
}
