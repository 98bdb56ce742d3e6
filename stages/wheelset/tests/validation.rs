//! Stage 1 against independent solutions: closed forms, a second formulation, limits.

use num_complex::Complex64 as C64;
use rnpipe_wheelset::axisym::Material;
use rnpipe_wheelset::closed_form::{bryan_factor, Beam};
use rnpipe_wheelset::mesh::{mesh_blocks, rectangle, Block, Mesh};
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
        max_spin: 0.0,
        prestress: true,
        residual_flexibility: true,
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

/// The n = ±1 bending modes of a free solid cylinder (L/D = 10) vs the free-free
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

/// Bryan's factor. In the rotating frame, the in-plane bending mode of order n of a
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
        println!(
            "n = {n}: f0 = {:.2} Hz, split factor {g:.5} vs Bryan {:.5}",
            w0 / (2.0 * PI),
            bryan_factor(n as u32)
        );
        assert!(
            (g / bryan_factor(n as u32) - 1.0).abs() < 0.01,
            "n = {n}: {g}"
        );
    }
}

/// A ring of square section (20 mm, mean radius 0.5 m): its in-plane and out-of-plane bending
/// modes of order 2 are 5 % apart (51 and 48.6 Hz), and the section's mid-plane symmetry keeps
/// them uncoupled.
fn square_ring() -> Body {
    let (rm, t) = (0.5, 0.02);
    let mesh = rectangle([rm - 0.5 * t, rm + 0.5 * t], [-0.5 * t, 0.5 * t], 2, 2);
    body(mesh, &[(rm + 0.5 * t, 0.0)], None)
}

/// Close modes keep their own branches. Spun until the in-plane mode's lower Coriolis branch
/// (Bryan: `ω − 2nΩ/(n² + 1)`) has crossed the out-of-plane mode, the roots assigned by nearest
/// frequency give the in-plane row the out-of-plane mode's root, while the branches followed by
/// continuation (`branches::follow`) keep four distinct roots: the in-plane pair split by Bryan's
/// factor, the out-of-plane pair unsplit.
#[test]
fn close_modes_keep_their_branches_through_a_crossing() {
    use rnpipe_wheelset::branches::follow;
    let m = build(&square_ring(), &reduction(500.0, 2)).unwrap();
    let n = 2;
    let o = &m.orders[n];
    let (ip, w_ip) = in_plane_mode(&m, n);
    let op = (0..o.lambda.len())
        .find(|&j| o.energy_fractions[j][1] > 0.5 && o.lambda[j].sqrt() > 2.0 * PI)
        .expect("an out-of-plane mode");
    let w_op = o.lambda[op].sqrt();
    println!(
        "in-plane {:.2} Hz, out-of-plane {:.2} Hz",
        w_ip / (2.0 * PI),
        w_op / (2.0 * PI)
    );
    assert!(
        w_op < w_ip && w_op > 0.9 * w_ip,
        "the modes are close: {w_op} vs {w_ip}"
    );
    // Bryan's lower branch crosses ω_op at Ω = (ω_ip − ω_op)/g; spin to twice that.
    let g = bryan_factor(n as u32);
    let spin = 2.0 * (w_ip - w_op) / g;
    let [lower, upper] = [n as i32, -(n as i32)].map(|s| follow(&m, s, &[0.0, spin]));
    let at = |b: &Vec<Vec<Option<f64>>>, j: usize| b[j][1].expect("a real root");
    assert_eq!(lower[ip][0], Some(w_ip));
    let (ip_lo, ip_hi, op_lo, op_hi) = (
        at(&lower, ip),
        at(&upper, ip),
        at(&lower, op),
        at(&upper, op),
    );
    println!(
        "branches (Hz): in-plane {:.3} {:.3}, out-of-plane {:.3} {:.3}",
        ip_lo / (2.0 * PI),
        ip_hi / (2.0 * PI),
        op_lo / (2.0 * PI),
        op_hi / (2.0 * PI)
    );
    assert!(
        ip_lo < op_lo,
        "the in-plane branch has crossed: {ip_lo} vs {op_lo}"
    );
    assert!(ip_lo != op_lo && ip_hi != op_hi);
    let split = (ip_hi - ip_lo) / (2.0 * spin);
    assert!(
        (split / g - 1.0).abs() < 0.01,
        "in-plane split {split} vs Bryan {g}"
    );
    // The out-of-plane mode has no Coriolis split (the mid-plane symmetry), only the
    // centrifugal stiffening common to both signs (3 % here).
    assert!(
        (op_hi - op_lo).abs() < 0.01 * (ip_hi - ip_lo),
        "{op_lo} {op_hi}"
    );
    assert!(
        op_lo > w_op && op_lo < 1.05 * w_op,
        "out-of-plane branch {op_lo} vs {w_op}"
    );
    // Nearest value: the in-plane mode would be given a root nearer its own ω_ip, which for
    // the lower branch is now the out-of-plane root: the two rows would share it.
    let roots = m.rotating_frequencies(n as i32, spin);
    let nearest = |w0: f64| {
        roots
            .iter()
            .copied()
            .min_by(|a, b| (a - w0).abs().total_cmp(&(b - w0).abs()))
            .unwrap()
    };
    assert_eq!(nearest(w_ip), nearest(w_op), "the case needs continuation");
}

/// In the contact-fixed frame, the receptance peaks of the rotating ring sit at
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
            .map(|w| (w, m.receptance(w, spin).unwrap()[(0, 0)].norm()))
            .collect();
        (1..pts.len() - 1)
            .filter(|&i| pts[i].1 > pts[i - 1].1 && pts[i].1 >= pts[i + 1].1)
            .map(|i| pts[i])
            .min_by(|a, b| (a.0 - centre).abs().total_cmp(&(b.0 - centre).abs()))
            .expect("a peak near the prediction")
    };
    for e in expected {
        let (w, amp) = peak(e);
        println!(
            "predicted {:.3} Hz, peak at {:.3} Hz ({amp:.3e} m/N)",
            e / (2.0 * PI),
            w / (2.0 * PI)
        );
        assert!((w / e - 1.0).abs() < 2e-4, "{w} vs {e}");
    }
    // Between the pair, at the non-rotating frequency, the response is far below the peaks.
    let at_w0 = m.receptance(w0, spin).unwrap()[(0, 0)].norm();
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
    println!(
        "space-frame low roots of order 1 (Hz): {:?}",
        space.iter().map(|w| w / (2.0 * PI)).collect::<Vec<_>>()
    );
    let nut = space
        .iter()
        .copied()
        .filter(|w| w.abs() > 1e-3 * spin)
        .collect::<Vec<_>>();
    assert_eq!(nut.len(), 1, "{space:?}");
    assert!(
        (nut[0].abs() / (ratio * spin) - 1.0).abs() < 0.005,
        "{} vs {}",
        nut[0],
        ratio * spin
    );
    assert_eq!(
        space.len(),
        4,
        "translation (double) and static tilt at 0, nutation"
    );
    for w in space.iter().filter(|w| w.abs() <= 1e-3 * spin) {
        assert!(w.abs() < 1e-3 * spin);
    }
}

/// On a free cylinder (the default wheelset has its own test): far below the first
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
            let r = m.receptance(w, spin).unwrap();
            let sym = r[(0, 0)] + r[(0, 1)];
            (sym / rnpipe_wheelset::closed_form::rigid_symmetric_receptance(w, mass) - 1.0).norm()
        };
        let (d10, d20) = (dev(10.0), dev(20.0));
        println!("spin {spin}: deviation at 10 Hz {d10:.2e}, at 20 Hz {d20:.2e}");
        assert!(d10 < 5e-3, "{d10}");
        let ratio = d20 / d10;
        assert!(
            (ratio - 4.0).abs() < 0.2,
            "deviation should grow as f²: ratio {ratio}"
        );
    }
}

fn default_wheelset(size: f64) -> Body {
    let mesh = rnpipe_wheelset::geometry::WheelsetShape::default()
        .mesh(size)
        .unwrap();
    let contacts = vec![
        mesh.groups["contact_right"][0],
        mesh.groups["contact_left"][0],
    ];
    Body {
        mesh,
        material: STEEL,
        contacts,
        clamped: vec![],
    }
}

/// The defaults of Section III.A: mass 1105 kg within 1 %, first bending near
/// 68 Hz, and below it the symmetric receptance of the rigid mass `2/((2πf)² m)`, rotating or not.
#[test]
fn default_wheelset_mass_first_bending_and_rigid_limit() {
    let b = default_wheelset(0.015);
    let m = build(&b, &reduction(1000.0, 2)).unwrap();
    assert!((m.mass / 1105.0 - 1.0).abs() < 0.01, "mass {}", m.mass);
    // First elastic mode of order 1 that is symmetric about the axle centre.
    let o = &m.orders[1];
    let f1 = (0..o.lambda.len())
        .filter(|&j| o.lambda[j].sqrt() > 2.0 * PI && o.contact[(j, 0)] * o.contact[(j, 1)] > 0.0)
        .map(|j| o.lambda[j].sqrt() / (2.0 * PI))
        .next()
        .unwrap();
    println!("mass {:.1} kg, first bending {f1:.1} Hz", m.mass);
    assert!((f1 - 68.0).abs() < 2.0, "{f1}");
    let spin = 350.0 / 3.6 / 0.43;
    for s in [0.0, spin] {
        let dev = |f: f64| {
            let w = 2.0 * PI * f;
            let r = m.receptance(w, s).unwrap();
            let rigid = rnpipe_wheelset::closed_form::rigid_symmetric_receptance(w, m.mass);
            ((r[(0, 0)] + r[(0, 1)]) / rigid - 1.0).norm()
        };
        let (d5, d10) = (dev(5.0), dev(10.0));
        println!("spin {s:.1} rad/s: deviation from rigid at 5 Hz {d5:.2e}, 10 Hz {d10:.2e}, 30 Hz {:.2e}", dev(30.0));
        assert!(d5 < 0.01 && d10 < 0.03, "{d5} {d10}");
        assert!((d10 / d5 - 4.0).abs() < 0.4, "deviation grows as f²");
    }
}

/// Kirchhoff annular plate, clamped at r = a and free at r = b: the frequency determinant of
/// `W = A J_n(kr) + B Y_n(kr) + C I_n(kr) + D K_n(kr)` (I and K scaled to avoid overflow).
fn annular_plate_determinant(n: u32, k: f64, a: f64, b: f64, nu: f64) -> f64 {
    use complex_bessel::{besseli_scaled, besselj, besselk_scaled, bessely};
    let nf = n as f64;
    let z = |x: f64| num_complex::Complex64::new(x, 0.0);
    // (Z, Z') at x for the four families, times the column scale.
    let vals = |x: f64, r: f64| -> [(f64, f64, f64); 4] {
        let jn = besselj(nf, z(x)).unwrap().re;
        let jn1 = besselj(nf + 1.0, z(x)).unwrap().re;
        let yn = bessely(nf, z(x)).unwrap().re;
        let yn1 = bessely(nf + 1.0, z(x)).unwrap().re;
        let si = (k * r - k * b).exp();
        let sk = (-k * r + k * a).exp();
        let inn = besseli_scaled(nf, z(x)).unwrap().re * si;
        let in1 = besseli_scaled(nf + 1.0, z(x)).unwrap().re * si;
        let kn = besselk_scaled(nf, z(x)).unwrap().re * sk;
        let kn1 = besselk_scaled(nf + 1.0, z(x)).unwrap().re * sk;
        let d_jy = |zn: f64, zn1: f64| nf / x * zn - zn1;
        let ddj = |zn: f64, dz: f64| -dz / x - (1.0 - nf * nf / (x * x)) * zn;
        let ddi = |zn: f64, dz: f64| -dz / x + (1.0 + nf * nf / (x * x)) * zn;
        let (dj, dy) = (d_jy(jn, jn1), d_jy(yn, yn1));
        let di = in1 + nf / x * inn;
        let dk = -kn1 + nf / x * kn;
        [
            (jn, dj, ddj(jn, dj)),
            (yn, dy, ddj(yn, dy)),
            (inn, di, ddi(inn, di)),
            (kn, dk, ddi(kn, dk)),
        ]
    };
    let mut m = nalgebra::Matrix4::zeros();
    let va = vals(k * a, a);
    let vb = vals(k * b, b);
    for c in 0..4 {
        let (w, dw, _) = va[c];
        m[(0, c)] = w;
        m[(1, c)] = k * dw;
        let (w, dw, ddw) = vb[c];
        let (w1, w2) = (k * dw, k * k * ddw);
        m[(2, c)] = w2 + nu * (w1 / b - nf * nf * w / (b * b));
        // (∇²W)' = ∓k³ Z' for J, Y (−) and I, K (+).
        let lap = if c < 2 { -k * k * w1 } else { k * k * w1 };
        m[(3, c)] = lap - (1.0 - nu) * nf * nf / (b * b) * (w1 - w / b);
    }
    m.determinant()
}

/// A thin annular plate clamped at its inner edge vs Kirchhoff's closed form,
/// the two lowest bending modes of orders 0–3, within 1 %.
#[test]
fn clamped_free_annular_plate_matches_kirchhoff() {
    let (a, b, h, nu) = (0.1, 0.4, 0.005, 0.3);
    let mesh = rectangle([a, b], [-0.5 * h, 0.5 * h], 60, 2);
    let body = body(mesh, &[(b, 0.5 * h)], Some(a));
    let m = build(&body, &reduction(1500.0, 3)).unwrap();
    let d = 2.1e11 * h.powi(3) / (12.0 * (1.0 - nu * nu));
    let to_hz = |k: f64| k * k * (d / (7850.0 * h)).sqrt() / (2.0 * PI);
    for n in 0..=3u32 {
        let mut roots = vec![];
        let (mut k0, dk) = (0.5, 0.01);
        let mut d0 = annular_plate_determinant(n, k0, a, b, nu);
        while roots.len() < 2 {
            let k1 = k0 + dk;
            let d1 = annular_plate_determinant(n, k1, a, b, nu);
            if d0.signum() != d1.signum() {
                let (mut lo, mut hi, mut dlo) = (k0, k1, d0);
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    let dm = annular_plate_determinant(n, mid, a, b, nu);
                    if dm.signum() == dlo.signum() {
                        lo = mid;
                        dlo = dm;
                    } else {
                        hi = mid;
                    }
                }
                roots.push(to_hz(0.5 * (lo + hi)));
            }
            k0 = k1;
            d0 = d1;
        }
        let o = &m.orders[n as usize];
        let fe: Vec<f64> = (0..o.lambda.len())
            .filter(|&j| o.energy_fractions[j][1] > 0.5)
            .map(|j| o.lambda[j].sqrt() / (2.0 * PI))
            .take(2)
            .collect();
        println!("n = {n}: FE {fe:?}, Kirchhoff {roots:?}");
        for (f, k) in fe.iter().zip(&roots) {
            assert!((f / k - 1.0).abs() < 0.01, "n = {n}: {f} vs {k}");
        }
    }
}

/// An asymmetric L-shaped body of revolution (a shaft with a disc at one end) with two radial
/// force/response points.
fn l_body() -> Body {
    let p = vec![
        [0.0, 0.0],
        [0.08, 0.0],
        [0.08, 0.3],
        [0.0, 0.3],
        [0.35, 0.25],
        [0.35, 0.3],
        [0.08, 0.25],
        [0.0, 0.25],
    ];
    let block = |corners| Block {
        corners,
        size: 0.02,
        counts: None,
    };
    let blocks = [
        block([0, 1, 6, 7]),
        block([7, 6, 2, 3]),
        block([6, 4, 5, 2]),
    ];
    body(mesh_blocks(&p, &blocks), &[(0.35, 0.3), (0.08, 0.0)], None)
}

/// The truncation error: modal receptances vs a direct solve of the full FE
/// system (non-rotating), reciprocity `α12 = α21` of the direct solve, at frequencies up to 5 kHz.
#[test]
fn modal_truncation_error_and_reciprocity_against_direct_solve() {
    let b = l_body();
    let opts = Reduction {
        max_order: MaxOrder::Fixed(4),
        ..reduction(5000.0, 0)
    };
    let m = build(&b, &opts).unwrap();
    for f in [30.0, 300.0, 1234.0, 3000.0, 4900.0] {
        let w = 2.0 * PI * f;
        let modal = m.receptance(w, 0.0).unwrap();
        let direct = rnpipe_wheelset::model::direct_receptance(&b, &opts, w).unwrap();
        let rec = (direct[(0, 1)] - direct[(1, 0)]).norm() / direct[(0, 1)].norm();
        assert!(rec < 1e-9, "reciprocity {rec}");
        for i in 0..2 {
            for j in 0..2 {
                let e = (modal[(i, j)] - direct[(i, j)]).norm() / direct[(i, j)].norm();
                println!("{f} Hz α{}{}: truncation error {e:.2e}", i + 1, j + 1);
                assert!(e < 3e-3, "{f} Hz ({i},{j}): {e}");
            }
        }
    }
}

/// Power balance. Per order, the power the force puts into the material through
/// the modes (at the body frequency ω_b = ω − nΩ) equals the power dissipated by hysteretic
/// damping, `½ |ω_b| η 2π Σ λ_i |q_i|²`; also for negative ω_b under rotation, where the loss
/// factor must change sign with ω_b, and the Coriolis, centrifugal and pre-stress terms must do
/// no work.
#[test]
fn power_input_equals_dissipation_rotating_or_not() {
    let b = default_wheelset(0.02);
    let m = build(&b, &reduction(3000.0, 6)).unwrap();
    let spin = 350.0 / 3.6 / 0.43;
    for s in [0.0, spin] {
        for f in [40.0, 150.0, 900.0, 2500.0] {
            let w = 2.0 * PI * f;
            let (mut p_in, mut p_diss) = (0.0, 0.0);
            let nmax = m.max_order() as i32;
            for n in -nmax..=nmax {
                let wb = w - n as f64 * s;
                let o = &m.orders[n.unsigned_abs() as usize];
                let weights = [1.0, 1.0];
                let r = m.order_response(n, wb, s, &weights).unwrap();
                // Material power of the two unit forces through the modes.
                let u: C64 = (0..o.lambda.len())
                    .map(|j| r.q[j] * (o.contact[(j, 0)] + o.contact[(j, 1)]))
                    .sum();
                p_in += -0.5 * wb * u.im;
                let modal: f64 = (0..o.lambda.len())
                    .map(|i| o.lambda[i] * r.q[i].norm_sqr())
                    .sum();
                p_diss += 0.5 * wb.abs() * o.loss_factor * 2.0 * PI * modal;
                assert!(wb.abs() * o.loss_factor * modal >= 0.0);
            }
            println!("spin {s:.0}, {f} Hz: power in {p_in:.4e} W, dissipated {p_diss:.4e} W");
            assert!((p_in / p_diss - 1.0).abs() < 1e-6, "{p_in} vs {p_diss}");
            if s == 0.0 {
                // The contact-frame receptance gives the same input power.
                let a = m.receptance(w, 0.0).unwrap();
                let p = -0.5 * w * (a[(0, 0)] + a[(0, 1)] + a[(1, 0)] + a[(1, 1)]).im;
                // The contact-frame receptance adds the residual flexibility of the truncated
                // modes, which must dissipate too.
                println!(
                    "    receptance power {p:.4e} W (residual share {:.2e})",
                    p / p_in - 1.0
                );
                assert!(p >= p_in, "{p} vs {p_in}");
            }
        }
    }
}

/// Natural frequencies of every order up to 5 kHz change by less than 0.5 % when
/// the element size is halved (10 mm → 5 mm). And why the study leaves the residual flexibility
/// out: at the contact, the quasi-static share of the truncated modes is the local compliance
/// under a point force, which grows as the mesh is refined, whereas the receptance of the kept
/// modes converges.
#[test]
fn default_wheelset_mesh_convergence() {
    let opts = Reduction {
        max_order: MaxOrder::Fixed(9),
        residual_flexibility: true,
        ..reduction(5000.0, 0)
    };
    let coarse = build(&default_wheelset(0.01), &opts).unwrap();
    let fine = build(&default_wheelset(0.005), &opts).unwrap();
    let mut worst: f64 = 0.0;
    for (oc, of) in coarse.orders.iter().zip(&fine.orders) {
        for (lc, lf) in oc.lambda.iter().zip(&of.lambda) {
            let (fc, ff) = (lc.sqrt() / (2.0 * PI), lf.sqrt() / (2.0 * PI));
            if ff > 1.0 && ff < 5000.0 {
                worst = worst.max((fc / ff - 1.0).abs());
            }
        }
    }
    println!("natural frequencies: largest relative change below 5 kHz {worst:.2e}");
    assert!(worst < 0.005, "{worst}");
    let without = |m: &WheelsetModel| {
        let mut m = m.clone();
        for o in m.orders.iter_mut() {
            o.residual.fill(0.0);
            o.residual_mass.fill(0.0);
        }
        m
    };
    let sym = |m: &WheelsetModel, f: f64| {
        let a = m.receptance(2.0 * PI * f, 0.0).unwrap();
        (a[(0, 0)] + a[(0, 1)]).norm()
    };
    let (mc, mf) = (without(&coarse), without(&fine));
    for f in [100.0, 1000.0, 1500.0] {
        let modal = sym(&mf, f) / sym(&mc, f) - 1.0;
        let with_res = sym(&fine, f) / sym(&coarse, f) - 1.0;
        println!("{f} Hz: receptance change on halving h, modes only {modal:+.2e}, with residual {with_res:+.2e}");
        assert!(modal.abs() < 0.03, "{f}: {modal}");
        if f >= 1000.0 {
            assert!(with_res > 0.05, "{f}: {with_res}");
        }
    }
}

/// The sum over circumferential orders is converged at the automatic n_max: two more orders
/// change the contact-frame receptance (350 km/h) up to 5 kHz by less than 1 % where it exceeds
/// 5e-10 m/N, and everywhere by less than 1 % of the Hertzian contact receptance
/// (`(2/3) C P₀^{-1/3}` ≈ 6e-10 m/N for the default wheel and rail): what the orders above n_max
/// add is quasi-static, the local compliance under the point force.
#[test]
fn sum_over_orders_is_converged_at_auto_max_order() {
    let b = default_wheelset(0.02);
    let spin = 350.0 / 3.6 / 0.43;
    let auto = Reduction {
        max_order: MaxOrder::Auto { factor: 1.2 },
        max_spin: 400.0 / 3.6 / 0.43,
        residual_flexibility: false,
        ..reduction(5000.0, 0)
    };
    let m = build(&b, &auto).unwrap();
    let more = build(
        &b,
        &Reduction {
            max_order: MaxOrder::Fixed(m.max_order() + 2),
            ..auto
        },
    )
    .unwrap();
    let (mut worst_rel, mut worst_abs): (f64, f64) = (0.0, 0.0);
    for i in 0..400 {
        let f = 20.0 * (250.0f64).powf(i as f64 / 399.0);
        let (a, b) = (
            m.receptance(2.0 * PI * f, spin).unwrap(),
            more.receptance(2.0 * PI * f, spin).unwrap(),
        );
        let (sa, sb) = (a[(0, 0)] + a[(0, 1)], b[(0, 0)] + b[(0, 1)]);
        worst_abs = worst_abs.max((sa - sb).norm());
        if sb.norm() > 5e-10 {
            worst_rel = worst_rel.max((sa - sb).norm() / sb.norm());
        }
    }
    println!(
        "n_max = {}: two more orders change the receptance by at most {worst_rel:.2e} (relative, where > 5e-10 m/N) and {worst_abs:.2e} m/N",
        m.max_order()
    );
    assert!(worst_rel < 0.01, "{worst_rel}");
    assert!(worst_abs < 0.01 * 6e-10, "{worst_abs}");
}

/// Orders with no mode below the cut-off (high orders on a low f_max) are harmless.
#[test]
fn orders_without_kept_modes_are_harmless() {
    let m = build(&thin_ring(), &reduction(30.0, 6)).unwrap();
    assert!(m.orders[6].lambda.is_empty());
    assert!(m.rotating_frequencies(6, 10.0).is_empty());
    assert!(m.rotating_frequencies(-6, 10.0).is_empty());
    let a = m.receptance(2.0 * PI * 20.0, 10.0).unwrap();
    assert!(a[(0, 0)].re.is_finite() && a[(0, 0)].norm() > 0.0);
}

/// The receptance from each order's eigenvectors at a fixed spin (`SpinningWheelset`) against
/// the factorisation at every frequency (`WheelsetModel::receptance`): the default wheelset at
/// 160 and 400 km/h, and the thin ring whose pairs of modes Coriolis splits (the nearest to a
/// defective pencil), on a grid dense through the resonances, and the order responses of the
/// wheel power's two loadings.
#[test]
fn spinning_receptances_from_eigenvectors_equal_the_factorisation() {
    use rnpipe_wheelset::spinning::SpinningWheelset;
    let wheelset = build(&default_wheelset(0.02), &reduction(3000.0, 4)).unwrap();
    let ring = build(&thin_ring(), &reduction(2000.0, 4)).unwrap();
    for (m, spins) in [
        (&wheelset, vec![160.0 / 3.6 / 0.43, 400.0 / 3.6 / 0.43]),
        (&ring, vec![2.0 * PI * 5.0, 2.0 * PI * 40.0]),
    ] {
        for spin in spins {
            let fast = SpinningWheelset::new(m, spin);
            let (eigen, schur, all) = fast.decomposed();
            assert_eq!(eigen + schur, all, "every order decomposes at spin {spin}");
            // The rigid-body orders 0 and ±1 (both signs) through their Schur forms.
            assert!(
                eigen > 0 && schur <= 6,
                "{eigen} by eigenvectors, {schur} by Schur"
            );
            let mut worst: f64 = 0.0;
            for i in 0..3000 {
                let w = 2.0 * PI * (1.0 + 0.997 * i as f64);
                let (a, b) = (fast.receptance(w).unwrap(), m.receptance(w, spin).unwrap());
                let scale = b.iter().map(|x| x.norm()).fold(0.0, f64::max);
                let r = (a - &b).iter().map(|x| x.norm()).fold(0.0, f64::max) / scale;
                worst = worst.max(r);
            }
            // Relative to the matrix's largest entry: the linearisation costs (ω_s/ω)² ε at the
            // lowest frequencies (5e-10 at 1 Hz), elsewhere rounding.
            assert!(worst < 5e-9, "spin {spin}: {worst:.2e}");
            let loads: Vec<&[f64]> = if m.contacts.len() == 2 {
                vec![&[1.0, 1.0], &[1.0, -1.0]]
            } else {
                vec![&[1.0]]
            };
            for n in [-2, 0, 3] {
                for wb in [-2.0 * PI * 700.0, 2.0 * PI * 35.0, 2.0 * PI * 1234.5] {
                    let a = fast.order_responses(n, wb, &loads).unwrap();
                    let b = m.order_responses(n, wb, spin, &loads).unwrap();
                    for (x, y) in a.iter().zip(&b) {
                        let scale = y.q.norm().max(1e-300);
                        assert!((&x.q - &y.q).norm() < 1e-8 * scale, "q, n {n}, ω {wb}");
                    }
                }
            }
            println!("spin {spin:.1} rad/s: largest relative difference {worst:.2e}");
        }
    }
}
