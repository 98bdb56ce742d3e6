//! The transfer-function library: receiver tables built from boundary solutions stored on a κ
//! grid (cubic interpolation of the boundary solution, then of the receiver table) against
//! direct solutions at κ between the grid points, at the default steps (0.125 rad/m for the
//! boundary, 0.05 rad/m for the receivers) and the default receivers; and the slab tables
//! against Eq. 22 evaluated directly.

use num_complex::Complex64 as C64;
use rnpipe_radiation::rail::{RailLibrary, RailPair};
use rnpipe_radiation::rail_section::chn60_outline;
use rnpipe_radiation::rayleigh::{net_strengths, strip_integrals};
use rnpipe_radiation::transfer::{KappaGrid, KappaTable};
use std::f64::consts::PI;

/// Receivers 7.5 m / 3.5 m and 25 m / 1.2 m above the rail top (0.276 m above the slab).
const RECEIVERS: [[f64; 2]; 2] = [[7.5, 3.776], [25.0, 1.476]];

fn db(a: C64, b: C64) -> f64 {
    20.0 * (a.norm() / b.norm()).log10()
}

/// Off-grid check up to γ = 30 rad/m (1.6 kHz at β = 0) and through the evanescent branch:
/// worst level error 0.034 dB, worst complex error 5e−3 of the largest value at that receiver
/// and branch, both at γ = 13.37 rad/m at the far receiver, where its level dips by 7 dB. With
/// a boundary step of 0.25 rad/m the same point errs by 0.87 dB: the boundary solutions vary
/// faster there than the rail spacing suggests, hence the default 0.125.
#[test]
fn rail_tables_match_direct_solutions_between_grid_points() {
    let rails = RailPair::new(&chn60_outline(0.004), 0.75, 0.1, true);
    let lib = RailLibrary::solve(rails, KappaGrid::new(0.125, 30.0, 4.0), || {});
    let tables = lib.receiver_tables(&RECEIVERS, 0.05, || {});
    // κ between boundary grid points and between receiver grid points.
    let mut probes: Vec<C64> = (0..24)
        .map(|i| C64::new(0.0, 0.137 + 1.2031 * i as f64))
        .collect();
    probes.extend((0..6).map(|i| C64::new(0.113 + 0.61 * i as f64, 0.0)));
    let mut worst_db: f64 = 0.0;
    let mut worst_rel: f64 = 0.0;
    for (ri, x) in RECEIVERS.iter().enumerate() {
        let direct: Vec<C64> = probes
            .iter()
            .map(|k| -lib.rails.field(*k, &lib.rails.boundary(*k), *x)[0])
            .collect();
        let scale = |radiating: bool| {
            probes
                .iter()
                .zip(&direct)
                .filter(|(k, _)| (k.re == 0.0) == radiating)
                .map(|(_, d)| d.norm())
                .fold(0.0, f64::max)
        };
        for (k, d) in probes.iter().zip(&direct) {
            let t = tables[ri][0].eval(*k).unwrap();
            let rel = (t - d).norm() / scale(k.re == 0.0);
            let e = db(t, *d);
            if d.norm() > 0.1 * scale(k.re == 0.0) {
                worst_db = worst_db.max(e.abs());
            }
            worst_rel = worst_rel.max(rel);
            println!("receiver {ri}, κ = {k:.3}: {e:+.4} dB, {rel:.1e}");
        }
    }
    println!("worst: {worst_db:.4} dB, {worst_rel:.2e} relative");
    assert!(worst_db < 0.05, "{worst_db}");
    assert!(worst_rel < 0.01, "{worst_rel}");
}

/// The slab table at the default receiver step reproduces Eq. 22 between its grid points to
/// 3.4e−3 of the largest value of each function, including near κ = 0 where the uniform
/// function's integral diverges like a logarithm.
#[test]
fn slab_tables_match_eq22_between_grid_points() {
    let (b, n) = (2.55, 6);
    let grid = KappaGrid::new(0.05, 40.0, 4.0);
    let c = net_strengths(b, n);
    let mut worst: f64 = 0.0;
    for x in RECEIVERS {
        let z: Vec<Vec<C64>> = grid
            .kappas()
            .iter()
            .map(|k| {
                strip_integrals(*k, b, n, x)
                    .into_iter()
                    .map(|v| v / PI)
                    .collect()
            })
            .collect();
        let tables: Vec<KappaTable> = (0..n)
            .map(|j| {
                let s: Vec<C64> = z.iter().map(|r| r[j]).collect();
                KappaTable::from_samples(grid, x[0].hypot(x[1]), c[j], &s)
            })
            .collect();
        let probes: Vec<C64> = (0..40)
            .map(|i| C64::new(0.0, 1e-4 + 0.9987 * i as f64))
            .chain((0..8).map(|i| C64::new(0.0123 + 0.4871 * i as f64, 0.0)))
            .collect();
        for (j, table) in tables.iter().enumerate() {
            let scale = probes
                .iter()
                .map(|k| strip_integrals(*k, b, n, x)[j].norm() / PI)
                .fold(0.0, f64::max);
            for k in &probes {
                let d = strip_integrals(*k, b, n, x)[j] / PI;
                let e = (table.eval(*k).unwrap() - d).norm() / scale;
                worst = worst.max(e);
            }
        }
    }
    println!("slab tables: worst error {worst:.2e} of the largest value");
    assert!(worst < 5e-3, "{worst}");
}

/// Every point of the receiver tables' grid is within the boundary library's interpolation
/// range, for any pair of steps and reaches (a receiver step that does not divide the
/// library's reach included).
#[test]
fn the_receiver_grid_lies_inside_the_boundary_grid() {
    let rails = RailPair::new(&chn60_outline(0.004), 0.75, 0.1, true);
    for (boundary_step, gamma, receiver_step) in [
        (0.125, 103.01, 0.05),
        (0.125, 102.95, 0.05),
        (0.5, 21.3, 0.08),
        (0.25, 7.77, 0.03),
    ] {
        let grid = KappaGrid::new(boundary_step, gamma, 4.0);
        let lib = RailLibrary {
            rails: rails.clone(),
            grid,
            boundaries: vec![],
        };
        let r = lib.receiver_grid(receiver_step);
        assert!(r.gamma_max() <= grid.gamma_max() * (1.0 + 1e-12));
        assert!(r.gamma_max() > grid.gamma_max() - receiver_step);
        for k in r.kappas() {
            let st = grid.stencil(k).expect("inside the radiating range");
            assert!(st.is_some(), "{k} beyond the evanescent range");
        }
    }
}
