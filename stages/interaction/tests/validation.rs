//! Stage 3 against independent solutions: the single-frequency formula on a homogeneous track,
//! structure of the parametric excitation, convergence, linearity, determinism, and the paper's
//! Peak A / Dip B on the default slab track.

use num_complex::Complex64 as C64;
use rayon::prelude::*;
use rnpipe_interaction::fourier_series::{sigma_for, solve, Problem, TrackCoefficients};
use rnpipe_interaction::hertz::{contact, ContactGeometry};
use rnpipe_interaction::roughness::harmonics;
use rnpipe_track::fixtures::{table1_ritz, table1_slab, table1_track};
use rnpipe_track::moving::{receptance_at, BetaQuadrature, ReceptanceRequest};
use rnpipe_track::periodic::{Foundation, Loading, SeatModes, Track};
use rnpipe_track::slab_modes::free_plate_modes;
use rnpipe_track::validation::continuous_receptance;
use std::f64::consts::PI;

const MASS: f64 = 1105.6;
const P0: f64 = 78_400.0;

fn geometry() -> ContactGeometry {
    ContactGeometry {
        wheel_radius_m: 0.43,
        wheel_transverse_radius_m: None,
        rail_crown_radius_m: 0.3,
        wheel_modulus_pa: 2.1e11,
        wheel_poisson: 0.3,
        rail_modulus_pa: 2.1e11,
        rail_poisson: 0.3,
    }
}

/// A rigid wheelset under symmetric loading: `α11 + α21 = −2/(m ω²)`.
fn rigid_wheel(q_max: usize, df: f64) -> Vec<C64> {
    (0..=q_max)
        .map(|q| {
            if q == 0 {
                C64::new(0.0, 0.0)
            } else {
                let w = 2.0 * PI * q as f64 * df;
                C64::new(-2.0 / (MASS * w * w), 0.0)
            }
        })
        .collect()
}

/// Track coefficients from stage 2 at Ω_q = 2π q df, q = 0..=q_max.
fn stage2(
    track: &Track,
    seats: Option<&SeatModes>,
    speed: f64,
    df: f64,
    q_max: usize,
    x_primes: &[f64],
    j_max: usize,
) -> TrackCoefficients {
    let req = ReceptanceRequest {
        track,
        seats,
        speed,
        loading: Loading::Symmetric,
        x_primes,
        j_max,
        probes: &[],
        quadrature: BetaQuadrature::default(),
    };
    let rows: Vec<Vec<Vec<C64>>> = (0..=q_max)
        .into_par_iter()
        .map(|q| receptance_at(&req, 2.0 * PI * q as f64 * df).q_tilde)
        .collect();
    let mut data = vec![];
    for r in rows {
        for k in r {
            data.extend(k);
        }
    }
    TrackCoefficients {
        bay_length_m: track.bay_length,
        x_primes_m: x_primes.to_vec(),
        j_max,
        data,
    }
}

fn unit_roughness(q_max: usize, seed: u64) -> Vec<C64> {
    harmonics(&vec![1e-6; q_max], seed)
}

/// On a homogeneous (continuous) track the method reproduces Eq. 33 at every
/// harmonic, `F = z / (α_W + α_R + α_C)`: to machine precision with the closed-form track
/// receptance, and to the quadrature precision of stage 2 with its own coefficients (where the
/// j ≠ 0 terms are numerically zero).
#[test]
fn continuous_track_reproduces_the_single_frequency_formula() {
    let track = table1_track(Foundation::Continuous);
    let kf = track.pad_stiffness / track.fastener_spacing();
    let (speed, nb) = (350.0 / 3.6, 3u32);
    let df = speed / track.bay_length / nb as f64;
    let q_max = (400.0 / df) as usize;
    let alpha_c = contact(&geometry(), P0).receptance_m_per_n;
    let wheel = rigid_wheel(q_max, df);
    let z = unit_roughness(q_max, 3);
    let exact_r = |q: i64| {
        let w = 2.0 * PI * q as f64 * df;
        continuous_receptance(&track.rail, kf, track.pad_loss_factor, w, speed)
    };
    // Closed-form coefficients: j = 0 only.
    let closed = TrackCoefficients {
        bay_length_m: track.bay_length,
        x_primes_m: vec![0.0],
        j_max: 0,
        data: (0..=q_max).map(|q| exact_r(q as i64)).collect(),
    };
    let sigma = sigma_for(q_max, nb);
    fn prob<'a>(
        t: &'a TrackCoefficients,
        nb: u32,
        wheel: &'a [C64],
        alpha_c: f64,
        z: &'a [C64],
        sigma: usize,
    ) -> Problem<'a> {
        Problem {
            track: t,
            bays_per_period: nb,
            wheel,
            contact_receptance: alpha_c,
            positions_m: &[1.234],
            roughness: z,
            static_load_n: P0,
            sigma_max: sigma,
        }
    }
    let f = solve(&prob(&closed, nb, &wheel, alpha_c, &z, sigma)).unwrap();
    let model = stage2(&track, None, speed, df, q_max, &[0.0], 2);
    let g = solve(&prob(&model, nb, &wheel, alpha_c, &z, sigma)).unwrap();
    let (mut worst_exact, mut worst_model): (f64, f64) = (0.0, 0.0);
    let qn = (sigma as i64) * nb as i64;
    for q in -qn..=qn {
        if q == 0 {
            continue;
        }
        let w = if q > 0 {
            wheel[q as usize]
        } else {
            wheel[(-q) as usize].conj()
        };
        let r = if q > 0 {
            exact_r(q)
        } else {
            exact_r(-q).conj()
        };
        let zq = z[(q + q_max as i64) as usize]
            * C64::from_polar(
                1.0,
                2.0 * PI * q as f64 * 1.234 / (nb as f64 * track.bay_length),
            );
        let eq33 = zq / (w + r + alpha_c);
        let i = (q + f.q_offset as i64) as usize;
        worst_exact = worst_exact.max((f.forces[0][i] - eq33).norm() / eq33.norm());
        worst_model = worst_model.max((g.forces[0][i] - eq33).norm() / eq33.norm());
    }
    println!("continuous track: Eq. 33 vs Fourier series {worst_exact:.1e} (closed-form Q̃), {worst_model:.1e} (stage-2 Q̃)");
    assert!(worst_exact < 1e-12, "{worst_exact}");
    assert!(worst_model < 1e-4, "{worst_model}");
}

/// On a discretely supported track (rigid foundation, cheap): without
/// roughness the forces are only at multiples of f_sp (the n = 0 family), they scale with P₀ and
/// grow with the pad stiffness (the stiffness variation between fasteners and mid-spans); the
/// response is linear in the roughness; Σ and J converge; the same seed gives the same forces.
#[test]
fn parametric_excitation_linearity_and_convergence() {
    let (speed, nb) = (350.0 / 3.6, 2u32);
    let alpha_c = contact(&geometry(), P0).receptance_m_per_n;
    let run = |kp: f64, zscale: f64, p0: f64, sigma: Option<usize>, j_max: usize, seed: u64| {
        let mut track = table1_track(Foundation::Rigid);
        track.pad_stiffness = kp;
        let df = speed / track.bay_length / nb as f64;
        let q_max = (500.0 / df) as usize;
        let coeffs = stage2(&track, None, speed, df, q_max, &[0.0], j_max);
        let wheel = rigid_wheel(q_max, df);
        let z: Vec<C64> = unit_roughness(q_max, seed)
            .iter()
            .map(|v| v * zscale)
            .collect();
        let s = sigma.unwrap_or(sigma_for(q_max, nb));
        let f = solve(&Problem {
            track: &coeffs,
            bays_per_period: nb,
            wheel: &wheel,
            contact_receptance: alpha_c,
            positions_m: &[0.0],
            roughness: &z,
            static_load_n: p0,
            sigma_max: s,
        })
        .unwrap();
        (f, df)
    };
    let kp = 5.44e7;
    let (f, df) = run(kp, 0.0, P0, None, 12, 1);
    let off = f.q_offset as i64;
    let fsp_q = nb as i64; // q of f_sp
                           // Only multiples of f_sp carry force; the fastener-passing harmonic (10 f_sp) is strong.
    for q in -off..=off {
        let v = f.forces[0][(q + off) as usize].norm();
        if q % fsp_q != 0 {
            assert!(v == 0.0, "q = {q}: {v}");
        }
    }
    let fp = |f: &rnpipe_interaction::fourier_series::Forces, h: i64| {
        f.forces[0][(h * fsp_q + off) as usize].norm()
    };
    println!(
        "parametric force at 10 f_sp = {:.1} Hz: {:.1} N",
        10.0 * fsp_q as f64 * df,
        fp(&f, 10)
    );
    assert!(fp(&f, 10) > 10.0 * fp(&f, 7), "fastener passing dominates");
    // Linear in P0.
    let (f2, _) = run(kp, 0.0, 2.0 * P0, None, 12, 1);
    assert!((fp(&f2, 10) / fp(&f, 10) - 2.0).abs() < 1e-9);
    // Stiffer pads: a larger stiffness variation along the bay, a larger parametric force.
    let (fs, _) = run(4.0 * kp, 0.0, P0, None, 12, 1);
    println!("with 4x pad stiffness: {:.1} N", fp(&fs, 10));
    assert!(fp(&fs, 10) > 1.5 * fp(&f, 10));
    // Linearity in roughness: F(2z) − F(0) = 2 (F(z) − F(0)).
    let (f1, _) = run(kp, 1.0, P0, None, 12, 1);
    let (f3, _) = run(kp, 2.0, P0, None, 12, 1);
    for i in 0..f1.forces[0].len() {
        let a = f3.forces[0][i] - f.forces[0][i];
        let b = 2.0 * (f1.forces[0][i] - f.forces[0][i]);
        assert!((a - b).norm() <= 1e-9 * b.norm().max(1e-12));
    }
    // Same seed, same forces; another seed differs.
    assert_eq!(run(kp, 1.0, P0, None, 12, 1).0, f1);
    assert_ne!(run(kp, 1.0, P0, None, 12, 2).0, f1);
    // Σ convergence: truncating at 3/4 Σ (375 Hz) leaves the force below 375 Hz − J f_sp
    // (the reach of the coupling) unchanged; J: 12 vs 22 (which holds the second fastener
    // harmonic).
    let sig = sigma_for((500.0 / df) as usize, nb);
    let (fl, _) = run(kp, 1.0, P0, Some(sig * 3 / 4), 12, 1);
    let (fj, _) = run(kp, 1.0, P0, None, 22, 1);
    let reach = 375.0 - 12.0 * speed / 6.5;
    let (mut es, mut ej): (f64, f64) = (0.0, 0.0);
    for q in 1..=((reach / df) as i64) {
        let a = f1.forces[0][(q + off) as usize];
        let b = fl.forces[0][(q + fl.q_offset as i64) as usize];
        let c = fj.forces[0][(q + off) as usize];
        es = es.max((a - b).norm() / a.norm());
        ej = ej.max((a - c).norm() / a.norm());
    }
    println!("Σ: 3/4 Σ changes F below {reach:.0} Hz by {es:.1e}; J = 12 vs 22: {ej:.1e}");
    assert!(es < 1e-3 && ej < 2e-2, "{es} {ej}");
}

/// On the default slab track a single wheelset (here rigid, which it is below its
/// first bending mode at 68 Hz) shows Peak A (the P2 resonance) near 66 Hz and Dip B near the
/// pinned rail-on-pad resonance (about 180 Hz), Dip B slightly lower at 350 than at 250 km/h.
#[test]
fn peak_a_and_dip_b_on_the_default_slab_track() {
    let track = table1_track(Foundation::Slab);
    let slab = table1_slab();
    let modes = free_plate_modes(&slab, table1_ritz(), 3.25);
    let seats = SeatModes::new(
        &track,
        &modes,
        slab.ca_stiffness,
        slab.ca_loss_factor,
        slab.loss_factor,
        1000.0,
    );
    let alpha_c = contact(&geometry(), P0).receptance_m_per_n;
    let mut dips = vec![];
    for (kmh, nb) in [(250.0, 6u32), (350.0, 8u32)] {
        let speed = kmh / 3.6;
        let df = speed / track.bay_length / nb as f64;
        let q_max = (300.0 / df) as usize;
        let coeffs = stage2(&track, Some(&seats), speed, df, q_max, &[0.0], 6);
        let wheel = rigid_wheel(q_max, df);
        let z = unit_roughness(q_max, 11);
        let f = solve(&Problem {
            track: &coeffs,
            bays_per_period: nb,
            wheel: &wheel,
            contact_receptance: alpha_c,
            positions_m: &[0.0],
            roughness: &z,
            static_load_n: 0.0,
            sigma_max: sigma_for(q_max, nb),
        })
        .unwrap();
        // |F| per unit roughness, smoothed over ±4 harmonics.
        let off = f.q_offset as i64;
        let qn = off - 4;
        let smooth: Vec<(f64, f64)> = (5..qn)
            .map(|q| {
                let s: f64 = (-4..=4)
                    .map(|d| f.forces[0][(q + d + off) as usize].norm() / 1e-6)
                    .sum::<f64>()
                    / 9.0;
                (q as f64 * df, s)
            })
            .collect();
        let peak = smooth
            .iter()
            .filter(|p| p.0 > 40.0 && p.0 < 120.0)
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        let dip = smooth
            .iter()
            .filter(|p| p.0 > 120.0 && p.0 < 280.0)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        println!(
            "{kmh} km/h: Peak A at {:.1} Hz, Dip B at {:.1} Hz",
            peak.0, dip.0
        );
        assert!((peak.0 - 66.0).abs() < 8.0, "{peak:?}");
        assert!((dip.0 - 180.0).abs() < 25.0, "{dip:?}");
        dips.push(dip.0);
    }
    assert!(
        dips[1] <= dips[0] + 2.0,
        "Dip B should not rise with speed: {dips:?}"
    );
}

/// The paper's strategy for the whole train is exact for the time shift: a group shifted by any
/// Δ (here a car pitch, 24.5 m, not a whole number of bays) has forces `F[q] e^{i2πqΔ/(NL)}`,
/// parametric excitation included; two wheelsets interact through the rail (the pair differs from
/// two single wheelsets).
#[test]
fn shifted_group_is_a_time_shift_and_wheelsets_interact() {
    let (speed, nb) = (300.0 / 3.6, 2u32);
    let track = table1_track(Foundation::Rigid);
    let df = speed / track.bay_length / nb as f64;
    let q_max = (400.0 / df) as usize;
    let coeffs = stage2(&track, None, speed, df, q_max, &[-2.5, 0.0, 2.5], 12);
    let wheel = rigid_wheel(q_max, df);
    let z = unit_roughness(q_max, 5);
    let alpha_c = contact(&geometry(), P0).receptance_m_per_n;
    let run = |pos: &[f64]| {
        solve(&Problem {
            track: &coeffs,
            bays_per_period: nb,
            wheel: &wheel,
            contact_receptance: alpha_c,
            positions_m: pos,
            roughness: &z,
            static_load_n: P0,
            sigma_max: sigma_for(q_max, nb),
        })
        .unwrap()
    };
    let delta = 24.5;
    let a = run(&[0.0, 2.5]);
    let b = run(&[delta, delta + 2.5]);
    let period = nb as f64 * track.bay_length;
    let mut worst: f64 = 0.0;
    for l in 0..2 {
        for (i, (fa, fb)) in a.forces[l].iter().zip(&b.forces[l]).enumerate() {
            let q = i as f64 - a.q_offset as f64;
            let shifted = fa * C64::from_polar(1.0, 2.0 * PI * q * delta / period);
            worst = worst.max((shifted - fb).norm() / fa.norm().max(1e-12));
        }
    }
    println!("time shift of a pair by 24.5 m: {worst:.1e}");
    assert!(worst < 1e-9, "{worst}");
    // Interaction: the leading wheelset of the pair differs from a single wheelset.
    let s = run(&[0.0]);
    let diff: f64 = s.forces[0]
        .iter()
        .zip(&a.forces[0])
        .map(|(x, y)| (x - y).norm() / x.norm().max(1e-12))
        .fold(0.0, f64::max);
    assert!(diff > 0.05, "{diff}");
}

/// Convergence in N: the force's mean square per 1/3-octave band does not depend
/// on the roughness period N L (harmonics are denser for larger N and each carries less
/// roughness power). Rigid foundation, 350 km/h, default roughness, N = 6 vs 12, within 1.5 dB (the
/// P2 peak is sampled by a few harmonics per band).
#[test]
fn band_force_levels_converge_in_n() {
    use rnpipe_interaction::roughness::{default_combined, harmonic_amplitudes, ContactFilter};
    let speed = 350.0 / 3.6;
    let track = table1_track(Foundation::Rigid);
    let alpha_c = contact(&geometry(), P0);
    let spec = default_combined();
    let band = |nb: u32| -> Vec<f64> {
        let df = speed / track.bay_length / nb as f64;
        let q_max = (450.0 / df) as usize;
        let coeffs = stage2(&track, None, speed, df, q_max, &[0.0], 12);
        let wheel = rigid_wheel(q_max, df);
        let amp = harmonic_amplitudes(
            &spec,
            nb as f64 * track.bay_length,
            q_max,
            &ContactFilter::Eq32 { a_m: alpha_c.a_m },
        );
        let z = harmonics(&amp, 21);
        let f = solve(&Problem {
            track: &coeffs,
            bays_per_period: nb,
            wheel: &wheel,
            contact_receptance: alpha_c.receptance_m_per_n,
            positions_m: &[0.0],
            roughness: &z,
            static_load_n: 0.0,
            sigma_max: sigma_for(q_max, nb),
        })
        .unwrap();
        [50.0, 63.0, 80.0, 100.0, 125.0, 160.0, 200.0, 250.0]
            .iter()
            .map(|fc: &f64| {
                let (lo, hi) = (fc * 2f64.powf(-1.0 / 6.0), fc * 2f64.powf(1.0 / 6.0));
                let ms: f64 = f.forces[0]
                    .iter()
                    .enumerate()
                    .map(|(i, v)| ((i as f64 - f.q_offset as f64) * df, v))
                    .filter(|(fr, _)| fr.abs() >= lo && fr.abs() < hi)
                    .map(|(_, v)| v.norm_sqr())
                    .sum();
                10.0 * ms.log10()
            })
            .collect()
    };
    let (a, b) = (band(6), band(12));
    let worst = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    println!("band force levels, N = 6 vs 12: largest difference {worst:.2} dB");
    assert!(worst < 1.5, "{a:?} vs {b:?}");
}
