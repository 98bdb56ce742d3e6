//! Wheel radiation on the smoke-profile wheelset (20 mm elements, orders to the smoke f_max):
//! convergence of the sound power with the acoustic mesh density, and the sum over the
//! circumferential orders converged (the highest order carries a negligible share).

use rnpipe::study::wheel_radiation::nodes::{
    chief, chief_candidates, modes, surface_at, wheel_power, Radiation, RadiationParams,
};
use rnpipe::study::wheelset::nodes::body;
use rnpipe_radiation::wheel::{modal_radiation, velocity_gram};
use std::f64::consts::PI;

fn setup() -> (
    rnpipe_wheelset::model::WheelsetModel,
    rnpipe_wheelset::mesh::Mesh,
) {
    let study = rnpipe::study::load(None, Some("smoke"), &[]).expect("embedded study loads");
    let p = rnpipe::study::wheelset::graph::wheelset_model_params(&study);
    let b = body(&p.section, p.material).unwrap();
    let model = rnpipe_wheelset::model::build(&b, &p.reduction).unwrap();
    (model, b.mesh)
}

fn radiation(
    model: &rnpipe_wheelset::model::WheelsetModel,
    mesh: &rnpipe_wheelset::mesh::Mesh,
    freqs: &[f64],
    max_panel: f64,
) -> Radiation {
    let p = RadiationParams {
        frequencies_hz: freqs.to_vec(),
        panels_per_wavelength: 20.0,
        max_panel_m: max_panel,
        close_bore: true,
        chief_points: 12,
        rho0: 1.21,
        c0: 343.0,
    };
    let md = modes(model);
    let candidates = chief_candidates(mesh);
    let mut r = vec![vec![]; md.len()];
    for f in freqs {
        let s = surface_at(model, mesh, &p, *f).unwrap();
        let chief = chief(&candidates, &s, &p, *f);
        for (n, m) in modal_radiation(&s, &md, 2.0 * PI * f / 343.0, 1.21, 343.0, &chief)
            .into_iter()
            .enumerate()
        {
            r[n].push(m);
        }
    }
    let s = surface_at(model, mesh, &p, *freqs.last().unwrap()).unwrap();
    Radiation::new(freqs.to_vec(), r, velocity_gram(&s, &md))
}

/// Panels of 40, 20 and 10 mm (the wavelength criterion relaxed so that the size governs): the
/// power levels converge, 20 vs 10 mm within 0.2 dB. Orders: the power of the highest order that
/// has modes below the cut-off is a small share of the total.
#[test]
fn power_converges_with_the_acoustic_mesh_and_over_orders() {
    let (model, mesh) = setup();
    let freqs = [150.0, 400.0, 900.0];
    let spin = 350.0 / 3.6 / 0.43;
    let sizes = [0.04, 0.02, 0.01];
    let levels: Vec<Vec<f64>> = sizes
        .iter()
        .map(|h| {
            let rad = radiation(&model, &mesh, &freqs, *h);
            freqs
                .iter()
                .map(|f| {
                    10.0 * wheel_power(&model, &rad, *f, spin, &[1.0, 1.0])
                        .unwrap()
                        .0
                        .log10()
                })
                .collect()
        })
        .collect();
    for (i, f) in freqs.iter().enumerate() {
        println!(
            "{f} Hz: L_W with 40/20/10 mm panels: {:.4} / {:.4} / {:.4} dB",
            levels[0][i], levels[1][i], levels[2][i]
        );
        let (d1, d2) = (
            (levels[0][i] - levels[2][i]).abs(),
            (levels[1][i] - levels[2][i]).abs(),
        );
        assert!(d2 < 0.2, "{f} Hz: 20 vs 10 mm {d2} dB");
        assert!(d2 <= d1 + 1e-3, "{f} Hz: not converging ({d1}, {d2})");
    }
    let rad = radiation(&model, &mesh, &freqs, 0.02);
    let nmax = model.max_order() as usize;
    let top = (0..=nmax)
        .rev()
        .find(|n| !model.orders[*n].lambda.is_empty())
        .unwrap();
    for f in freqs {
        let (total, per, _) = wheel_power(&model, &rad, f, spin, &[1.0, 1.0]).unwrap();
        let share: Vec<f64> = (0..=nmax)
            .map(|n| (per[nmax + n] + if n > 0 { per[nmax - n] } else { 0.0 }) / total)
            .collect();
        let txt: Vec<String> = share.iter().map(|x| format!("{x:.2e}")).collect();
        println!(
            "{f} Hz: share of the power per order |n| = 0..{nmax}: {}",
            txt.join(" ")
        );
        assert!(
            share[top] < 0.02,
            "{f} Hz: order {top} carries {}",
            share[top]
        );
        assert!((share.iter().sum::<f64>() - 1.0).abs() < 1e-9);
    }
}

/// The acoustic panels take the nodes' displacement components on their own normals, so the
/// rigid translations of the wheelset (axial: order 0, `v_n = n_y`; lateral: order 1,
/// `v_n = n_r cos φ`) radiate as with the exact panel velocity. Through the node-averaged normal
/// components instead (what stage 1 stored before) the power differed by up to 0.26 dB at the
/// section's corners.
#[test]
fn rigid_translations_radiate_with_the_exact_panel_velocity() {
    use num_complex::Complex64 as C64;
    use rnpipe_radiation::bem_axisym::AxisymProblem;
    let (model, mesh) = setup();
    let p = RadiationParams {
        frequencies_hz: vec![1000.0],
        panels_per_wavelength: 8.0,
        max_panel_m: 0.02,
        close_bore: true,
        chief_points: 12,
        rho0: 1.21,
        c0: 343.0,
    };
    let candidates = chief_candidates(&mesh);
    let md: Vec<(usize, Vec<f64>)> = vec![
        (1, model.boundary.iter().flat_map(|_| [0.0, 1.0]).collect()),
        (1, model.boundary.iter().flat_map(|_| [1.0, 0.0]).collect()),
    ];
    for f in [100.0, 400.0, 1000.0, 2000.0] {
        let s = surface_at(&model, &mesh, &p, f).unwrap();
        let ch = chief(&candidates, &s, &p, f);
        let k = 2.0 * PI * f / 343.0;
        let via_nodes = modal_radiation(&s, &md, k, 1.21, 343.0, &ch);
        let prob = AxisymProblem {
            panels: &s.panels,
            k,
            max_order: 1,
            chief: &ch,
        };
        let q = C64::new(0.0, -2.0 * PI * f * 1.21);
        let exact: Vec<Vec<C64>> = (0..2)
            .map(|n| {
                s.panels
                    .iter()
                    .zip(&s.weights)
                    .map(|(pan, w)| {
                        if w.is_empty() {
                            C64::new(0.0, 0.0)
                        } else {
                            q * pan.normal[1 - n]
                        }
                    })
                    .collect()
            })
            .collect();
        let sol = prob.solve(&exact);
        let w_exact = prob.far_field_power(&sol, &exact, 1.21, 343.0);
        for n in 0..2 {
            let d = 10.0 * (via_nodes[n][0].re / w_exact[n]).log10();
            println!("{f} Hz, order {n}: through the nodes vs exact panel normals {d:+.4} dB");
            assert!(d.abs() < 0.02, "{f} Hz order {n}: {d}");
        }
    }
}
