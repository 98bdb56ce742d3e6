//! The track part of the pass-by spectrum (Eqs. 27–28, 30) by the density form that
//! `noise@v` uses, against the exact comb of force harmonics summed on a fine frequency grid,
//! for the periodic track of Table 1 on a rigid base and a line-source transfer function; and the
//! convergence of the density form's β grid (step and cut-off) and of its frequency nodes.
//! Measured: density − comb −0.006 dB (630 Hz band), 0.000 dB (250 Hz band).

use num_complex::Complex64 as C64;
use rayon::prelude::*;
use rnpipe_noise::passby::{comb_spectrum, dynamic_spectrum, BetaGrid, ForceComb};
use rnpipe_noise::track_field::{beta_cut, transfer, Air, RailSide, ReceiverTables};
use rnpipe_numerics::bands::band;
use rnpipe_numerics::quadrature::gauss_legendre;
use rnpipe_radiation::bem2p5d::k0_k1;
use rnpipe_radiation::transfer::{KappaGrid, KappaTable};
use rnpipe_track::fixtures::table1_track;
use rnpipe_track::periodic::{Foundation, Loading};
use rnpipe_track::spectra::TrackSystem;
use std::f64::consts::PI;

const AIR: Air = Air {
    rho0: 1.21,
    c0: 343.0,
};

/// A line monopole at the rail, 7.5 m away: `Z = K₀(κr)/2π` tabulated like the rail's tables.
fn line_source_table(f_max: f64, r: f64) -> KappaTable {
    let grid = KappaGrid::new(0.02, 2.0 * PI * f_max / AIR.c0 + 0.1, 4.0);
    let z: Vec<C64> = grid
        .kappas()
        .iter()
        .map(|k| k0_k1(k * r).0 / (2.0 * PI))
        .collect();
    KappaTable::from_samples(grid, r, 0.0, &z)
}

struct Case {
    comb: ForceComb,
    speed: f64,
    table: KappaTable,
}

impl Case {
    fn new() -> Case {
        let speed = 300.0 / 3.6;
        // N = 7: f0 = c / NL = 1.83 Hz; a smooth force spectrum with a resonance-like bump.
        let f0 = speed / (7.0 * 6.5);
        let power: Vec<f64> = (0..1200)
            .map(|k| {
                let f = k as f64 * f0;
                1e4 / (1.0 + (f / 400.0).powi(2))
                    * (1.0 + 3.0 / (1.0 + ((f - 700.0) / 40.0).powi(2)))
            })
            .collect();
        Case {
            comb: ForceComb { f0, power },
            speed,
            table: line_source_table(1200.0, 7.5),
        }
    }

    fn h2(&self, sys: &TrackSystem<'_>, f: f64, beta: f64) -> f64 {
        let rec = [ReceiverTables {
            rail: [&self.table, &self.table],
            slab: &[],
        }];
        transfer(sys, f, beta, 12, &rec, RailSide::Right, AIR).unwrap()[0]
            .0
            .norm_sqr()
    }

    /// Band energy 2∫|p̂|² by the density form: `n` Gauss nodes, β step and cut factor.
    fn density(&self, sys: &TrackSystem<'_>, x: i32, n: usize, step: f64, factor: f64) -> f64 {
        let b = band(x);
        let (gx, gw) = gauss_legendre(n);
        let (m, h) = (
            0.5 * (b.lower_hz + b.upper_hz),
            0.5 * (b.upper_hz - b.lower_hz),
        );
        let r = &sys.track.rail;
        gx.par_iter()
            .zip(&gw)
            .map(|(xi, wi)| {
                let f = m + h * xi;
                let cut = beta_cut(
                    f,
                    r.density * r.area,
                    r.youngs_modulus * r.second_moment,
                    8.0,
                    factor,
                );
                let g = BetaGrid::symmetric(cut, step);
                let v: Vec<f64> = (0..g.len).map(|i| self.h2(sys, f, g.beta(i))).collect();
                2.0 * h * wi * dynamic_spectrum(&self.comb, self.speed, f, g, &v)
            })
            .sum()
    }

    /// Band energy of the exact comb, midpoint rule on a grid of `df`.
    fn comb(&self, sys: &TrackSystem<'_>, x: i32, df: f64) -> f64 {
        let b = band(x);
        let n = ((b.upper_hz - b.lower_hz) / df).ceil() as usize;
        let d = (b.upper_hz - b.lower_hz) / n as f64;
        (0..n)
            .into_par_iter()
            .map(|i| {
                let f = b.lower_hz + (i as f64 + 0.5) * d;
                2.0 * d
                    * comb_spectrum(&self.comb, self.speed, f, 30.0, |beta| {
                        self.h2(sys, f, beta)
                    })
            })
            .sum()
    }
}

fn db(a: f64, b: f64) -> f64 {
    10.0 * (a / b).log10()
}

#[test]
fn density_form_equals_the_comb_in_a_band() {
    let case = Case::new();
    let track = table1_track(Foundation::Rigid);
    let sys = TrackSystem {
        track: &track,
        seats: None,
        slab: None,
        loading: Loading::Symmetric,
    };
    // 630 Hz band (562–708 Hz: 80 harmonics wide) and the 250 Hz band (32 harmonics).
    for (x, tol) in [(-2, 0.05), (-6, 0.05)] {
        let d = case.density(&sys, x, 8, 0.04, 3.0);
        let c = case.comb(&sys, x, 0.02);
        let e = db(d, c);
        println!("band {x}: density {d:.4e} comb {c:.4e}: {e:+.3} dB");
        assert!(e.abs() < tol, "band {x}: {e} dB");
    }
}

#[test]
fn density_form_converges_in_its_grid() {
    let case = Case::new();
    let track = table1_track(Foundation::Rigid);
    let sys = TrackSystem {
        track: &track,
        seats: None,
        slab: None,
        loading: Loading::Symmetric,
    };
    for x in [-6, 0] {
        let base = case.density(&sys, x, 8, 0.04, 3.0);
        let fine = case.density(&sys, x, 8, 0.02, 3.0);
        let wide = case.density(&sys, x, 8, 0.04, 6.0);
        let more = case.density(&sys, x, 16, 0.04, 3.0);
        let (a, b, c) = (db(base, fine), db(base, wide), db(base, more));
        println!("band {x}: step {a:+.4} dB, cut {b:+.4} dB, nodes {c:+.4} dB");
        // Measured: step and cut ≤ 0.002 dB; 8 → 16 nodes 0.065 dB in the 1 kHz band.
        assert!(
            a.abs() < 0.02 && b.abs() < 0.02 && c.abs() < 0.1,
            "{a} {b} {c}"
        );
    }
}
