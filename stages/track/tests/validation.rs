//! Stage 2 validation against independent solutions.
//!
//! Tolerances are far tighter than the (0.1 dB, 0.5 dB) because the methods agree to
//! the quadrature tolerance; they are still loose enough not to flake with it.

use num_complex::Complex64 as C64;
use rnpipe_track::decay::{decay_rate, en15461_positions};
use rnpipe_track::fixtures::{table1_seats, table1_track};
use rnpipe_track::moving::{
    receptance_at, receptance_from_coefficients, receptance_on_line, BetaQuadrature,
    ReceptanceRequest,
};
use rnpipe_track::periodic::{Foundation, Loading, SeatModes, Track};
use rnpipe_track::validation::{
    continuous_decay_rate, continuous_receptance, continuous_transfer, finite_row_receptance,
};
use std::f64::consts::PI;

fn db(a: C64, b: C64) -> f64 {
    (20.0 * (a.norm() / b.norm()).log10()).abs()
}

fn log_freqs(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| 20.0 * (250f64).powf(i as f64 / (n - 1) as f64))
        .collect()
}

fn req<'a>(
    track: &'a Track,
    seats: Option<&'a SeatModes>,
    speed: f64,
    xp: &'a [f64],
    j: usize,
    probes: &'a [(f64, f64)],
) -> ReceptanceRequest<'a> {
    ReceptanceRequest {
        track,
        seats,
        speed,
        loading: Loading::Symmetric,
        x_primes: xp,
        j_max: j,
        probes,
        quadrature: BetaQuadrature::default(),
    }
}

/// Check 1: the `continuous` foundation vs the closed-form Timoshenko beam on an elastic foundation,
/// stationary and moving loads, 20 Hz – 5 kHz.
#[test]
fn continuous_foundation_matches_closed_form() {
    let track = table1_track(Foundation::Continuous);
    let kf = track.pad_stiffness / track.fastener_spacing();
    for speed in [0.0, 250.0 / 3.6, 350.0 / 3.6] {
        for f in log_freqs(14) {
            let w = 2.0 * PI * f;
            let r = receptance_at(&req(&track, None, speed, &[], 0, &[(0.0, 0.0)]), w);
            let exact = continuous_receptance(&track.rail, kf, track.pad_loss_factor, w, speed);
            assert!(
                db(r.probes[0], exact) < 0.01,
                "c={speed} f={f}: {} vs {exact}",
                r.probes[0]
            );
            assert!(
                (r.probes[0] / exact).arg().abs().to_degrees() < 0.1,
                "phase at c={speed} f={f}"
            );
        }
    }
    // Stationary transfer receptance 2.5 m away, through the space-harmonic route.
    for f in [60.0, 400.0, 3000.0] {
        let w = 2.0 * PI * f;
        let r = receptance_at(&req(&track, None, 0.0, &[2.5], 0, &[]), w);
        let exact = continuous_transfer(&track.rail, kf, track.pad_loss_factor, w, 2.5);
        assert!(
            (r.q_tilde[0][0] - exact).norm() < 1e-3 * exact.norm(),
            "transfer at {f} Hz"
        );
    }
}

/// Check 2: the `rigid` foundation vs a long finite row of fasteners (superposition of free-beam Green's
/// functions), load at mid-span and above a fastener, point and transfer receptances.
#[test]
fn rigid_foundation_matches_finite_row_of_fasteners() {
    let track = table1_track(Foundation::Rigid);
    for f in log_freqs(16) {
        let w = 2.0 * PI * f;
        for x_load in [0.0, 0.325] {
            let probes = [(0.0, x_load), (3.0, x_load)];
            let r = receptance_at(&req(&track, None, 0.0, &[], 0, &probes), w);
            let row = finite_row_receptance(&track, w, x_load, &[x_load, x_load + 3.0], 30);
            #[allow(clippy::needless_range_loop)]
            for k in 0..2 {
                assert!(
                    db(r.probes[k], row[k]) < 0.02,
                    "f={f} X={x_load} k={k}: {} vs {}",
                    r.probes[k],
                    row[k]
                );
            }
        }
    }
    // The integral over the whole β line (the moving-load code path at c = 0) agrees as well.
    for f in [100.0, 940.0, 2580.0] {
        let w = 2.0 * PI * f;
        let r = receptance_on_line(&req(&track, None, 0.0, &[], 0, &[(0.0, 0.0)]), w);
        let row = finite_row_receptance(&track, w, 0.0, &[0.0], 30);
        assert!(db(r.probes[0], row[0]) < 0.02, "line integral at {f} Hz");
    }
}

/// 3a. c → 0: the moving receptance (integral over the β line with ω = Ω − cβ) tends to the
/// stationary one (Brillouin-zone integral, a different route).
#[test]
fn moving_receptance_tends_to_stationary() {
    let track = table1_track(Foundation::Slab);
    let seats = table1_seats(&track, 2500.0);
    for f in [80.0, 190.0, 940.0, 2000.0] {
        let w = 2.0 * PI * f;
        let stat =
            receptance_at(&req(&track, Some(&seats), 0.0, &[], 0, &[(0.0, 0.0)]), w).probes[0];
        let mut last = f64::MAX;
        for c in [10.0, 1.0, 0.1] {
            let mov =
                receptance_at(&req(&track, Some(&seats), c, &[], 0, &[(0.0, 0.0)]), w).probes[0];
            let e = db(mov, stat);
            assert!(
                e <= last + 1e-3,
                "not converging at {f} Hz: {e} after {last}"
            );
            last = e;
        }
        assert!(last < 0.01, "c = 0.1 m/s at {f} Hz differs by {last} dB");
    }
}

/// 3b. Q is L-periodic in the load position and the stationary transfer receptance is reciprocal.
#[test]
fn periodic_in_load_position_and_reciprocal() {
    let track = table1_track(Foundation::Slab);
    let seats = table1_seats(&track, 2500.0);
    let w = 2.0 * PI * 700.0;
    let c = 300.0 / 3.6;
    let r = receptance_at(
        &req(
            &track,
            Some(&seats),
            c,
            &[],
            0,
            &[(0.0, 0.2), (0.0, 0.2 + 6.5), (1.1, 0.2), (1.1, 0.2 - 13.0)],
        ),
        w,
    );
    assert!((r.probes[0] - r.probes[1]).norm() < 1e-6 * r.probes[0].norm());
    assert!((r.probes[2] - r.probes[3]).norm() < 1e-6 * r.probes[2].norm());
    // Reciprocity: response at X + x' to a load at X equals response at X to a load at X + x'.
    for f in [150.0, 940.0, 3000.0] {
        let w = 2.0 * PI * f;
        let r = receptance_at(
            &req(
                &track,
                Some(&seats),
                0.0,
                &[],
                0,
                &[(1.3, 0.1), (-1.3, 1.4), (4.0, 0.5), (-4.0, 4.5)],
            ),
            w,
        );
        assert!(
            (r.probes[0] - r.probes[1]).norm() < 1e-4 * r.probes[0].norm(),
            "reciprocity at {f} Hz"
        );
        assert!(
            (r.probes[2] - r.probes[3]).norm() < 1e-4 * r.probes[2].norm(),
            "reciprocity at {f} Hz"
        );
    }
}

/// 4a. Convergence in the number of slab modes.
#[test]
fn converges_in_slab_modes() {
    let track = table1_track(Foundation::Slab);
    for f in [40.0, 150.0, 400.0] {
        let w = 2.0 * PI * f;
        let q: Vec<C64> = [300.0, 1000.0, 2500.0, 5000.0]
            .iter()
            .map(|&m| {
                let seats = table1_seats(&track, m);
                receptance_at(&req(&track, Some(&seats), 0.0, &[], 0, &[(0.0, 0.325)]), w).probes[0]
            })
            .collect();
        let d: Vec<f64> = q.windows(2).map(|p| db(p[0], p[1])).collect();
        assert!(
            d[2] < 0.02,
            "{f} Hz: modes to 2.5 kHz vs 5 kHz differ by {} dB",
            d[2]
        );
        assert!(d[2] <= d[0] + 1e-3, "{f} Hz: not converging {d:?}");
    }
}

/// 4b. Convergence in the space harmonics: Eq. 2 summed to J approaches the exact receptance.
#[test]
fn converges_in_space_harmonics() {
    let track = table1_track(Foundation::Rigid);
    for f in [300.0, 1500.0] {
        let w = 2.0 * PI * f;
        let c = 350.0 / 3.6;
        let exact = receptance_at(&req(&track, None, c, &[], 0, &[(0.0, 0.0)]), w).probes[0];
        let errs: Vec<f64> = [4usize, 16, 64]
            .iter()
            .map(|&j| {
                let r = receptance_at(&req(&track, None, c, &[0.0], j, &[]), w);
                (receptance_from_coefficients(&r.q_tilde[0], 0.0, 0.0, track.bay_length) - exact)
                    .norm()
                    / exact.norm()
            })
            .collect();
        assert!(errs[2] < errs[1] && errs[1] < errs[0], "{f} Hz: {errs:?}");
        assert!(errs[2] < 5e-3, "{f} Hz: J = 64 still {}", errs[2]);
    }
}

/// 4c. Convergence in the β quadrature tolerance.
#[test]
fn converges_in_beta_quadrature() {
    let track = table1_track(Foundation::Rigid);
    let w = 2.0 * PI * 940.0;
    let run = |tol: f64| {
        let mut r = req(&track, None, 350.0 / 3.6, &[0.0, 2.5], 4, &[]);
        r.quadrature.rel_tol = tol;
        receptance_at(&r, w).q_tilde
    };
    let reference = run(1e-9);
    let mut last = f64::MAX;
    for tol in [1e-2, 1e-4, 1e-6] {
        let q = run(tol);
        let err = q
            .iter()
            .flatten()
            .zip(reference.iter().flatten())
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max)
            / reference[0][4].norm();
        assert!(err < 10.0 * tol, "tol {tol}: error {err}");
        assert!(err <= last, "tol {tol}: error {err} grew from {last}");
        last = err;
    }
}

/// EN 15461 decay from the model's transfer receptances (continuous foundation, β-line route)
/// equals the EN 15461 decay from the closed-form transfer receptances.
#[test]
fn decay_rate_from_model_matches_closed_form() {
    let track = table1_track(Foundation::Continuous);
    let kf = track.pad_stiffness / track.fastener_spacing();
    let pos = en15461_positions(track.fastener_spacing());
    for f in [400.0, 1000.0, 3000.0] {
        let w = 2.0 * PI * f;
        let exact: Vec<f64> = pos
            .iter()
            .map(|&x| continuous_transfer(&track.rail, kf, track.pad_loss_factor, w, x).norm_sqr())
            .collect();
        let r = receptance_at(&req(&track, None, 0.0, &pos, 0, &[]), w);
        let model: Vec<f64> = r.q_tilde.iter().map(|q| q[0].norm_sqr()).collect();
        let (a, b) = (decay_rate(&model, &pos), decay_rate(&exact, &pos));
        assert!(
            (a / b - 1.0).abs() < 0.01,
            "{f} Hz: model {a} vs closed form {b} dB/m"
        );
        // The EN 15461 estimate includes the near field at the load, so it exceeds the decay of
        // the least attenuated free wave.
        assert!(b > continuous_decay_rate(&track.rail, kf, track.pad_loss_factor, w));
    }
}

fn local_max(xs: &[f64], ys: &[f64], lo: f64, hi: f64) -> Vec<f64> {
    (1..ys.len() - 1)
        .filter(|&i| xs[i] >= lo && xs[i] <= hi && ys[i] > ys[i - 1] && ys[i] > ys[i + 1])
        .map(|i| xs[i])
        .collect()
}

/// Check 5: the default track: rail-on-pad resonance, pinned-pinned peak and its split under a moving
/// load, second pinned-pinned dip.
#[test]
fn default_track_features() {
    let track = table1_track(Foundation::Slab);
    let seats = table1_seats(&track, 2500.0);
    let fs: Vec<f64> = (0..=160)
        .map(|i| 120.0 + 2.0 * i as f64)
        .chain((0..=80).map(|i| 800.0 + 4.0 * i as f64))
        .collect();
    let mag = |speed: f64, x_load: f64, fs: &[f64]| -> Vec<f64> {
        fs.iter()
            .map(|f| {
                receptance_at(
                    &req(&track, Some(&seats), speed, &[], 0, &[(0.0, x_load)]),
                    2.0 * PI * f,
                )
                .probes[0]
                    .norm()
            })
            .collect()
    };
    // Stationary, load above the joint (a mid-span): resonance near 180 Hz, pinned-pinned near 940.
    let low: Vec<f64> = fs.iter().copied().filter(|f| *f <= 440.0).collect();
    let m = mag(0.0, 0.0, &low);
    let peak = low[m
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .unwrap()
        .0];
    assert!(
        (170.0..=200.0).contains(&peak),
        "rail-on-pad resonance at {peak} Hz"
    );
    let high: Vec<f64> = fs.iter().copied().filter(|f| *f >= 800.0).collect();
    let stat = mag(0.0, 0.0, &high);
    let pp = local_max(&high, &stat, 880.0, 1000.0);
    assert_eq!(
        pp.len(),
        1,
        "one pinned-pinned peak when stationary: {pp:?}"
    );
    assert!(
        (900.0..=980.0).contains(&pp[0]),
        "pinned-pinned peak at {}",
        pp[0]
    );
    let mov = mag(350.0 / 3.6, 0.0, &high);
    let split = local_max(&high, &mov, 820.0, 1080.0);
    assert!(
        split.len() >= 2 && split[0] < pp[0] && *split.last().unwrap() > pp[0],
        "moving load splits the peak: {split:?}"
    );
    // Second pinned-pinned frequency: a dip at mid-span.
    let dip_f: Vec<f64> = (0..=60).map(|i| 2300.0 + 10.0 * i as f64).collect();
    let dips = mag(0.0, 0.0, &dip_f);
    let dip = dip_f[dips
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))
        .unwrap()
        .0];
    assert!(
        (2450.0..=2700.0).contains(&dip),
        "second pinned-pinned dip at {dip} Hz"
    );
    // Decay rate, single rail excited at a mid-span, EN 15461 positions: minimum near 0.5 dB/m.
    let pos = en15461_positions(track.fastener_spacing());
    let probes: Vec<(f64, f64)> = pos.iter().map(|&x| (x, 0.0)).collect();
    let mut min = f64::MAX;
    for band in rnpipe_numerics::bands::bands_between(500.0, 2500.0) {
        let mut m2 = vec![0.0; pos.len()];
        for k in 0..3 {
            let f = band.lower_hz * (band.upper_hz / band.lower_hz).powf((k as f64 + 0.5) / 3.0);
            let mut q = vec![C64::new(0.0, 0.0); pos.len()];
            for loading in [Loading::Symmetric, Loading::Antisymmetric] {
                let mut r = req(&track, Some(&seats), 0.0, &[], 0, &probes);
                r.loading = loading;
                for (acc, v) in q.iter_mut().zip(receptance_at(&r, 2.0 * PI * f).probes) {
                    *acc += 0.5 * v;
                }
            }
            for (a, v) in m2.iter_mut().zip(&q) {
                *a += v.norm_sqr();
            }
        }
        min = min.min(decay_rate(&m2, &pos));
    }
    assert!(
        (0.35..=0.65).contains(&min),
        "minimum decay rate {min} dB/m"
    );
}

/// A real structure: `Q̃_j(x', −Ω) = conj(Q̃_{−j}(x', Ω))` (so stage 3 needs Ω ≥ 0 only). This
/// holds only with the hysteretic damping `η sgn ω`.
#[test]
fn negative_load_frequencies_are_conjugates() {
    let track = table1_track(Foundation::Slab);
    let seats = table1_seats(&track, 1000.0);
    let xp = [0.0, 2.5];
    for f in [70.0, 650.0] {
        let w = 2.0 * PI * f;
        let r = |om: f64| {
            receptance_at(&req(&track, Some(&seats), 300.0 / 3.6, &xp, 3, &[]), om).q_tilde
        };
        let (pos, neg) = (r(w), r(-w));
        for k in 0..xp.len() {
            for j in 0..7 {
                let a = neg[k][j];
                let b = pos[k][6 - j].conj();
                assert!(
                    (a - b).norm() < 1e-3 * pos[k][3].norm(),
                    "f={f} x'={} j={}: {a} vs {b}",
                    xp[k],
                    j as i64 - 3
                );
            }
        }
    }
}
