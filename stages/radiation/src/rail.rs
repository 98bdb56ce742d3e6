//! Rail sound transfer functions (Eqs. 23–24): the sound of a travelling wave of unit vertical
//! velocity of one rail, both rails present, the slab surface a rigid plane (image sources,
//! Fig. 5), by the 2.5D BEM.
//!
//! With the Timoshenko rail the section moves rigidly up and down: the normal velocity on its
//! periphery is `v n_z` (one shape function, Ψ(s) = n_z(s)). Geometry: the outline's foot bottom
//! at z = 0 is placed at height `foot_height` above the slab surface z = 0, centred at each
//! rail's y.

use crate::bem2p5d::{kappa, panels, Panel, Problem};
use num_complex::Complex64 as C64;
use std::f64::consts::PI;

/// Two rails over the slab.
#[derive(Clone, Debug)]
pub struct RailPair {
    /// Panels of both rails (rail 0 first).
    pub panels: Vec<Panel>,
    /// Number of panels of rail 0.
    pub split: usize,
    /// CHIEF points inside each rail.
    pub chief: Vec<[f64; 2]>,
}

impl RailPair {
    /// Place the outline (foot bottom at z = 0, centred on y = 0) at each rail position.
    pub fn new(outline: &[[f64; 2]], rail_y: [f64; 2], foot_height: f64) -> RailPair {
        let place = |y0: f64| -> Vec<[f64; 2]> {
            outline
                .iter()
                .map(|p| [p[0] + y0, p[1] + foot_height])
                .collect()
        };
        let polys = vec![place(rail_y[0]), place(rail_y[1])];
        let split = outline.len();
        // Interior points: in the head and the web of each rail (not on symmetry lines of the
        // interior modes).
        let chief = rail_y
            .iter()
            .flat_map(|&y0| {
                [
                    [y0 + 0.011, foot_height + 0.15],
                    [y0 - 0.017, foot_height + 0.145],
                    [y0 + 0.003, foot_height + 0.08],
                    [y0 + 0.031, foot_height + 0.005],
                ]
            })
            .collect();
        RailPair {
            panels: panels(&polys),
            split,
            chief,
        }
    }

    /// Solve for unit vertical velocity of rail `k` (0 or 1) at frequency f (Hz) and wavenumber
    /// β (rad/m): the surface pressure and its normal derivative per panel.
    pub fn solve(
        &self,
        k: usize,
        f_hz: f64,
        beta: f64,
        c0: f64,
        rho0: f64,
    ) -> (Vec<C64>, Vec<C64>) {
        let omega = 2.0 * PI * f_hz;
        let prob = self.problem(f_hz, beta, c0);
        let dpdn: Vec<C64> = self
            .panels
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let on = (i < self.split) == (k == 0);
                if on {
                    C64::new(0.0, -omega * rho0) * p.normal[1]
                } else {
                    C64::new(0.0, 0.0)
                }
            })
            .collect();
        (prob.solve(&dpdn), dpdn)
    }

    /// The BEM problem (rigid slab surface z = 0).
    pub fn problem(&self, f_hz: f64, beta: f64, c0: f64) -> Problem<'_> {
        Problem {
            panels: &self.panels,
            kappa: kappa(beta, 2.0 * PI * f_hz / c0),
            ground_z: Some(0.0),
            chief: &self.chief,
        }
    }

    /// Radiation ratio of rail k for a vertical velocity wave at (f, β):
    /// `σ = W / (ρ₀ c₀ ½ ∫ |v_n|² ds)`, `W = ½ Re ∫ p v_n* ds` per unit length.
    pub fn radiation_ratio(&self, k: usize, f_hz: f64, beta: f64, c0: f64, rho0: f64) -> f64 {
        let omega = 2.0 * PI * f_hz;
        let (p, dpdn) = self.solve(k, f_hz, beta, c0, rho0);
        let (mut w, mut v2) = (0.0, 0.0);
        for (i, pan) in self.panels.iter().enumerate() {
            // v_n = −(∂p/∂n)/(iωρ₀).
            let vn = -dpdn[i] / C64::new(0.0, omega * rho0);
            w += 0.5 * (p[i] * vn.conj()).re * pan.len;
            v2 += 0.5 * vn.norm_sqr() * pan.len;
        }
        w / (rho0 * c0 * v2)
    }
}
