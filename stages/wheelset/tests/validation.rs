//! Stage 1 against independent solutions: closed forms, a second formulation, limits.

use rnpipe_wheelset::axisym::Material;
use rnpipe_wheelset::closed_form::{bryan_factor, Beam};
use rnpipe_wheelset::mesh::{rectangle, Mesh};
use rnpipe_wheelset::model::{build, Body, LossFactors, MaxOrder, Reduction, WheelsetModel};
use std::f64::consts::PI;

const STEEL: Material = Material {
    youngs_modulus: 2.1e11,
    poisson_ratio: 0.3,
    density: 7850.0,
};

fn reduction(f_max: f64, orders: u32) -> Reduction {
    Reduction {
        f_max_hz: f_max,
        mode_cutoff_factor: 2.0,
        max_order: MaxOrder::Fixed(orders),
        prestress: true,
        loss: LossFactors {
            order0: 0.002,
            order1: 0.02,
            other: 0.0008,
        },
    }
}

fn body(mesh: Mesh, contacts: &[(f64, f64)], clamp_r: Option<f64>) -> Body {
    let contacts = contacts
        .iter()
        .map(|&(r, y)| {
            let (k, d) = mesh.nearest_node(r, y);
            assert!(d < 1e-12);
            k
        })
        .collect();
    let clamped = match clamp_r {
        Some(a) => (0..mesh.nodes.len())
            .filter(|&k| (mesh.nodes[k][0] - a).abs() < 1e-12)
            .collect(),
        None => vec![],
    };
    Body {
        mesh,
        material: STEEL,
        contacts,
        clamped,
    }
}

fn elastic_hz(m: &WheelsetModel, n: usize) -> Vec<f64> {
    m.orders[n]
        .lambda
        .iter()
        .map(|l| l.sqrt() / (2.0 * PI))
        .filter(|f| *f > 1.0)
        .collect()
}

/// Must show 3b: the n = ±1 bending modes of a free solid cylinder (L/D = 10) vs the free-free
/// Timoshenko beam with Cowper's shear coefficient.
#[test]
fn solid_cylinder_bending_matches_free_free_timoshenko_beam() {
    let (a, l) = (0.05, 1.0);
    let mesh = rectangle([0.0, a], [-0.5 * l, 0.5 * l], 4, 60);
    let b = body(mesh, &[(a, 0.5 * l)], None);
    let m = build(&b, &reduction(2500.0, 1)).unwrap();
    let fe = elastic_hz(&m, 1);
    let beam = Beam::solid_cylinder(2.1e11, 0.3, 7850.0, a, l);
    let tb = beam.free_free_frequencies(4, 5000.0);
    println!("FE {fe:?}\nTimoshenko {tb:?}");
    assert_eq!(m.rigid_modes(1), 2, "translation and tilt");
    for (f, t) in fe.iter().zip(&tb) {
        assert!((f / t - 1.0).abs() < 0.01, "{f} vs {t}");
    }
}

/// A thin ring of mean radius 0.5 m, 10 mm thick radially and 40 mm wide (its out-of-plane modes
/// are well above the in-plane ones), loaded radially at mid-width (so they are not excited).
fn thin_ring() -> Body {
    let (rm, t, w) = (0.5, 0.01, 0.04);
    let mesh = rectangle([rm - 0.5 * t, rm + 0.5 * t], [-0.5 * w, 0.5 * w], 2, 4);
    body(mesh, &[(rm + 0.5 * t, 0.0)], None)
}

/// The lowest in-plane (radial/circumferential) mode of order n: index and ω (rad/s).
fn in_plane_mode(m: &WheelsetModel, n: usize) -> (usize, f64) {
    let o = &m.orders[n];
    let j = (0..o.lambda.len())
        .find(|&j| o.energy_fractions[j][1] < 0.05 && o.lambda[j].sqrt() > 2.0 * PI)
        .expect("an in-plane mode");
    (j, o.lambda[j].sqrt())
}

/// Must show 4a: Bryan's factor. In the rotating frame, the in-plane bending mode of order n of a
/// thin ring splits into `ω_n ∓ 2nΩ/(n² + 1)`.
#[test]
fn thin_ring_shows_bryans_coriolis_splitting() {
    let m = build(&thin_ring(), &reduction(2000.0, 4)).unwrap();
    for n in 2..=4 {
        let (_, w0) = in_plane_mode(&m, n);
        let spin = 0.01 * w0;
        let near = |list: Vec<f64>| {
            list.into_iter()
                .min_by(|a, b| (a - w0).abs().total_cmp(&(b - w0).abs()))
                .unwrap()
        };
        let lower = near(m.rotating_frequencies(n as i32, spin));
        let upper = near(m.rotating_frequencies(-(n as i32), spin));
        let g = (upper - lower) / (2.0 * spin);
        println!("n = {n}: f0 = {:.2} Hz, split factor {g:.5} vs Bryan {:.5}", w0 / (2.0 * PI), bryan_factor(n as u32));
        assert!((g / bryan_factor(n as u32) - 1.0).abs() < 0.01, "n = {n}: {g}");
    }
}

/// Must show 4b: in the contact-fixed frame, the receptance peaks of the rotating ring sit at
/// `ω⁺ − nΩ` and `ω⁻ + nΩ` (Section III.B), and none is left at the non-rotating ω_n.
#[test]
fn contact_frame_peaks_split_into_pairs() {
    let m = build(&thin_ring(), &reduction(2000.0, 4)).unwrap();
    let n = 3;
    let (_, w0) = in_plane_mode(&m, n);
    let spin = 0.05 * w0;
    let near = |list: Vec<f64>| {
        list.into_iter()
            .min_by(|a, b| (a - w0).abs().total_cmp(&(b - w0).abs()))
            .unwrap()
    };
    let w_minus = near(m.rotating_frequencies(n as i32, spin));
    let w_plus = near(m.rotating_frequencies(-(n as i32), spin));
    let expected = [w_plus - n as f64 * spin, w_minus + n as f64 * spin];
    let peak = |centre: f64| {
        // The local maximum of |α11| nearest to the centre, on a fine grid of ±3 %.
        let pts: Vec<(f64, f64)> = (0..6001)
            .map(|i| centre * (0.97 + 0.06 * i as f64 / 6000.0))
            .map(|w| (w, m.receptance(w, spin)[(0, 0)].norm()))
            .collect();
        (1..pts.len() - 1)
            .filter(|&i| pts[i].1 > pts[i - 1].1 && pts[i].1 >= pts[i + 1].1)
            .map(|i| pts[i])
            .min_by(|a, b| (a.0 - centre).abs().total_cmp(&(b.0 - centre).abs()))
            .expect("a peak near the prediction")
    };
    for e in expected {
        let (w, amp) = peak(e);
        println!("predicted {:.3} Hz, peak at {:.3} Hz ({amp:.3e} m/N)", e / (2.0 * PI), w / (2.0 * PI));
        assert!((w / e - 1.0).abs() < 2e-4, "{w} vs {e}");
    }
    // Between the pair, at the non-rotating frequency, the response is far below the peaks.
    let at_w0 = m.receptance(w0, spin)[(0, 0)].norm();
    let (_, pk) = peak(expected[0]);
    assert!(at_w0 < 0.05 * pk, "{at_w0} vs {pk}");
}

/// The centrifugal terms are consistent: a free, nearly rigid spinning cylinder has, in the
/// inertial frame, the nutation frequency of Euler's equations `ω = (I_p/I_t) Ω` and the static
/// tilt and translation at zero frequency. This needs both the centrifugal softening and the
/// pre-stress stiffening.
#[test]
fn free_spinning_cylinder_nutates_at_euler_frequency() {
    let (a, l) = (0.05, 0.3);
    let mesh = rectangle([0.0, a], [-0.5 * l, 0.5 * l], 3, 12);
    let b = body(mesh, &[(a, 0.5 * l)], None);
    let m = build(&b, &reduction(3000.0, 1)).unwrap();
    let spin = 2.0 * PI * 50.0;
    let ratio = (a * a / 2.0) / ((3.0 * a * a + l * l) / 12.0);
    let space: Vec<f64> = m
        .rotating_roots(1, spin)
        .into_iter()
        .map(|w| w + spin)
        .filter(|w| w.abs() < 0.5 * spin)
        .collect();
    println!("space-frame low roots of order 1 (Hz): {:?}", space.iter().map(|w| w / (2.0 * PI)).collect::<Vec<_>>());
    let nut = space
        .iter()
        .copied()
        .filter(|w| w.abs() > 1e-3 * spin)
        .collect::<Vec<_>>();
    assert_eq!(nut.len(), 1, "{space:?}");
    assert!((nut[0].abs() / (ratio * spin) - 1.0).abs() < 0.005, "{} vs {}", nut[0], ratio * spin);
    assert_eq!(space.len(), 4, "translation (double) and static tilt at 0, nutation");
    for w in space.iter().filter(|w| w.abs() <= 1e-3 * spin) {
        assert!(w.abs() < 1e-3 * spin);
    }
}

/// Must show 1 (on a free cylinder; the default wheelset has its own test): far below the first
/// bending mode the symmetric receptance is that of the rigid mass, `−2/(ω² m)`, rotating or not,
/// and the deviation grows as f².
#[test]
fn symmetric_receptance_tends_to_rigid_mass() {
    let (a, l) = (0.05, 1.0);
    let mesh = rectangle([0.0, a], [-0.5 * l, 0.5 * l], 4, 40);
    let b = body(mesh, &[(a, 0.5 * l), (a, -0.5 * l)], None);
    let m = build(&b, &reduction(2000.0, 1)).unwrap();
    let mass = 7850.0 * PI * a * a * l;
    assert!((m.mass / mass - 1.0).abs() < 1e-12);
    for spin in [0.0, 2.0 * PI * 30.0] {
        let dev = |f: f64| {
            let w = 2.0 * PI * f;
            let r = m.receptance(w, spin);
            let sym = r[(0, 0)] + r[(0, 1)];
            (sym / rnpipe_wheelset::closed_form::rigid_symmetric_receptance(w, mass) - 1.0).norm()
        };
        let (d10, d20) = (dev(10.0), dev(20.0));
        println!("spin {spin}: deviation at 10 Hz {d10:.2e}, at 20 Hz {d20:.2e}");
        assert!(d10 < 5e-3, "{d10}");
        let ratio = d20 / d10;
        assert!((ratio - 4.0).abs() < 0.2, "deviation should grow as f²: ratio {ratio}");
    }
}
