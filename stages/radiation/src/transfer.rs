//! Sound transfer functions tabulated over κ, the one parameter they depend on.
//!
//! Both the rail (2.5D BEM) and the slab (Eq. 22) give, for a travelling velocity wave of unit
//! amplitude at (f, β), a pressure amplitude `p̃ = iωρ₀ Z(κ)` at a receiver, where
//! `κ = √(β² − k₀²)` on the radiating branch and Z depends on the geometry and the receiver only
//! (see [`crate::rail`] and [`crate::rayleigh`]). A [`KappaGrid`] samples κ = iγ for
//! γ ∈ [0, γ_max] (|β| ≤ k₀: sound reaches the far field) and κ ∈ [0, κ_max] (|β| > k₀: a field
//! decaying like `e^{−κr}`); beyond κ_max the transfer function is taken as zero, which the
//! configuration keeps below `e^{−κ_max r}` ≤ 1e−9 of the near field at the nearest receiver.
//!
//! **Interpolation.** Z oscillates like `e^{−κR}` with the receiver distance R (a period
//! 2π/R in γ), too fast to interpolate directly at far receivers; and a strip with net
//! volume flux (the slab's uniform lateral function) has `Z ~ c K₀(κR)`, logarithmic at κ = 0.
//! The table holds the smooth remainder `W(κ) = (Z(κ) − c K₀(κR)) e^{κR}`, R the distance from
//! the receiver to the track centre on the slab surface and `c = (1/π) ∫ Φ dy'` the net source
//! strength (zero for the rail: a rigidly translating section has no net flux), and
//! interpolates W by 4-point Lagrange polynomials (cubic) on each branch separately: W is not
//! analytic across κ = 0. The residual phase of W varies with the source's lateral extent
//! (≤ 1.5 m for the rail pair and 2.55 m for the slab), not with R, except near κ = 0
//! (|κ|R ≲ 3), where Z is smooth and W takes the factor's `e^{iγR}`: there the step must be
//! below about 2/R. Receiver tables therefore use a finer step than the boundary solutions.

use crate::bem2p5d::k0;
use num_complex::Complex64 as C64;
use serde::{Deserialize, Serialize};

/// Uniform samples of both branches of κ. Index 0 of each branch is κ = 0 (computed at
/// γ = [`KAPPA_ZERO`]); the radiating branch has `radiating + 1` points γ_i = i h, the evanescent
/// `evanescent + 1` points κ_i = i h.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct KappaGrid {
    /// Step h (rad/m).
    pub step: f64,
    /// Radiating intervals.
    pub radiating: usize,
    /// Evanescent intervals.
    pub evanescent: usize,
}

/// The κ at which "κ = 0" is evaluated: the limits exist (a log for the slab is subtracted) and
/// this is close enough to reach them to 1e−12.
pub const KAPPA_ZERO: f64 = 1e-9;

impl KappaGrid {
    /// A grid with step h covering γ up to at least `gamma_max` and κ up to `kappa_max`, with
    /// two points to spare at the radiating end for the interpolation stencil.
    pub fn new(step: f64, gamma_max: f64, kappa_max: f64) -> KappaGrid {
        KappaGrid {
            step,
            radiating: (gamma_max / step).ceil() as usize + 2,
            evanescent: (kappa_max / step).ceil().max(3.0) as usize,
        }
    }

    /// Largest γ on the grid.
    pub fn gamma_max(&self) -> f64 {
        self.step * self.radiating as f64
    }

    /// Largest κ on the grid.
    pub fn kappa_max(&self) -> f64 {
        self.step * self.evanescent as f64
    }

    /// The sample points: the radiating branch from κ ≈ 0 up, then the evanescent branch from
    /// its first nonzero point (κ = 0 is shared).
    pub fn kappas(&self) -> Vec<C64> {
        let h = self.step;
        (0..=self.radiating)
            .map(|i| C64::new(0.0, (i as f64 * h).max(KAPPA_ZERO)))
            .chain((1..=self.evanescent).map(|i| C64::new(i as f64 * h, 0.0)))
            .collect()
    }

    /// Number of sample points.
    pub fn len(&self) -> usize {
        self.radiating + 1 + self.evanescent
    }

    /// Never empty.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Cubic (4-point Lagrange) interpolation weights for κ on its branch, as indices into
    /// [`KappaGrid::kappas`]; `Ok(None)` beyond κ_max (the value is taken as zero).
    pub fn stencil(&self, kappa: C64) -> Result<Option<[(usize, f64); 4]>, OutOfRange> {
        let h = self.step;
        let nr = self.radiating;
        // (position in steps, points on the branch, evanescent?): the evanescent branch is κ = 0
        // (index 0), then indices nr + 1...
        let (x, n, evanescent) = if kappa.re <= 0.0 {
            let g = kappa.im.max(0.0);
            if g > self.gamma_max() * (1.0 + 1e-12) {
                return Err(OutOfRange::Radiating(g));
            }
            (g / h, nr + 1, false)
        } else {
            if kappa.re > self.kappa_max() {
                return Ok(None);
            }
            (kappa.re / h, self.evanescent + 1, true)
        };
        let index = |i: usize| if evanescent && i > 0 { nr + i } else { i };
        let i0 = (x.floor() as isize - 1).clamp(0, n as isize - 4) as usize;
        let t = x - i0 as f64;
        let w = [
            -(t - 1.0) * (t - 2.0) * (t - 3.0) / 6.0,
            t * (t - 2.0) * (t - 3.0) / 2.0,
            -t * (t - 1.0) * (t - 3.0) / 2.0,
            t * (t - 1.0) * (t - 2.0) / 6.0,
        ];
        Ok(Some([0, 1, 2, 3].map(|k| (index(i0 + k), w[k]))))
    }
}

/// What [`KappaTable::eval`] computes from κ alone, for one grid and reference distance: the
/// stencil, `e^{−κR}` and `K₀(κR)`. The tables of one receiver share them, so
/// [`KappaTable::eval_with`] computes them once per κ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KappaPoint {
    grid: KappaGrid,
    r_ref: f64,
    /// `None`: beyond κ_max or decayed past `e^{−MAX_DECAY}` (the value is zero).
    at: Option<PreparedKappa>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct PreparedKappa {
    stencil: [(usize, f64); 4],
    inv_phase: C64,
    k0: C64,
}

/// One transfer function at one receiver, tabulated over a [`KappaGrid`].
#[derive(Clone, Debug, PartialEq)]
pub struct KappaTable {
    /// The grid.
    pub grid: KappaGrid,
    /// Reference distance R (m).
    pub r_ref: f64,
    /// Net source strength c (m) of the subtracted `c K₀(κR)`.
    pub monopole: f64,
    /// `W` at the grid points, in [`KappaGrid::kappas`] order.
    pub values: Vec<C64>,
}

/// Why a κ is outside a table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OutOfRange {
    /// γ above the radiating branch (frequency above the table's).
    Radiating(f64),
}

/// Evanescent waves decaying by more than `e^{−MAX_DECAY}` over the reference distance are zero
/// in the tables (a far receiver with the evanescent range of a near one would overflow `e^{κR}`).
const MAX_DECAY: f64 = 600.0;

/// The factor that takes the range dependence out of Z: `e^{κR}`.
fn phase_factor(kappa: C64, r: f64) -> C64 {
    (kappa * r).exp()
}

impl KappaTable {
    /// Tabulate from samples `z` of Z at [`KappaGrid::kappas`].
    pub fn from_samples(grid: KappaGrid, r_ref: f64, monopole: f64, z: &[C64]) -> KappaTable {
        let values = grid
            .kappas()
            .iter()
            .zip(z)
            .map(|(k, z)| {
                if (k * r_ref).re > MAX_DECAY {
                    // Below e^{-MAX_DECAY} of the near field: zero (and e^{κR} would overflow).
                    C64::new(0.0, 0.0)
                } else {
                    (z - monopole * k0(k * r_ref)) * phase_factor(*k, r_ref)
                }
            })
            .collect();
        KappaTable {
            grid,
            r_ref,
            monopole,
            values,
        }
    }

    /// `Z(κ)`, κ on the radiating branch (Re κ = 0, Im κ ≥ 0) or real ≥ 0. Zero beyond κ_max.
    pub fn eval(&self, kappa: C64) -> Result<C64, OutOfRange> {
        Ok(self.eval_at(&self.prepare(kappa)?))
    }

    /// [`KappaTable::eval`] reusing `point` when it was prepared for this table's grid and
    /// reference distance (else preparing it anew, in place).
    pub fn eval_with(&self, kappa: C64, point: &mut Option<KappaPoint>) -> Result<C64, OutOfRange> {
        match point {
            Some(p) if p.grid == self.grid && p.r_ref == self.r_ref => {}
            _ => *point = Some(self.prepare(kappa)?),
        }
        Ok(self.eval_at(point.as_ref().expect("prepared above")))
    }

    /// The κ-only part of [`KappaTable::eval`].
    pub fn prepare(&self, kappa: C64) -> Result<KappaPoint, OutOfRange> {
        let point = |at| KappaPoint {
            grid: self.grid,
            r_ref: self.r_ref,
            at,
        };
        let Some(stencil) = self.grid.stencil(kappa)? else {
            return Ok(point(None));
        };
        let k = if kappa.norm() < KAPPA_ZERO {
            C64::new(0.0, KAPPA_ZERO)
        } else {
            kappa
        };
        if (k * self.r_ref).re > MAX_DECAY {
            return Ok(point(None));
        }
        Ok(point(Some(PreparedKappa {
            stencil,
            inv_phase: 1.0 / phase_factor(k, self.r_ref),
            k0: k0(k * self.r_ref),
        })))
    }

    /// `Z` at a prepared κ (of this table's grid and reference distance).
    fn eval_at(&self, point: &KappaPoint) -> C64 {
        debug_assert!(point.grid == self.grid && point.r_ref == self.r_ref);
        let Some(p) = &point.at else {
            return C64::new(0.0, 0.0);
        };
        let w: C64 = p.stencil.iter().map(|(i, wt)| self.values[*i] * *wt).sum();
        w * p.inv_phase + self.monopole * p.k0
    }

    /// The pressure amplitude `p̃ = iωρ₀ Z(κ(f, β))` (Pa per m/s of the wave's velocity).
    pub fn pressure(&self, f_hz: f64, beta: f64, c0: f64, rho0: f64) -> Result<C64, OutOfRange> {
        let omega = 2.0 * std::f64::consts::PI * f_hz;
        let k = crate::bem2p5d::kappa(beta, omega / c0);
        Ok(C64::new(0.0, omega * rho0) * self.eval(k)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A line monopole `Z = K₀(κ r)` 0.75 m off the reference (its net strength subtracted at
    /// the reference, as for the slab) is reproduced between the nodes with h = 0.25 rad/m at
    /// r = 25 m, where Z itself oscillates with a period of 0.25 rad/m in γ: to 6e−3 relative
    /// (0.06 dB) with h = 0.25 rad/m, the worst in the first interval; to 5e−4 with the receiver
    /// tables' 0.05 rad/m.
    #[test]
    fn interpolation_of_an_offset_line_source() {
        for (h, tol) in [(0.25, 7e-3), (0.05, 1e-3)] {
            let worst = offset_line_source(h);
            println!("h = {h}: worst relative interpolation error {worst:.2e}");
            assert!(worst < tol, "{worst}");
        }
    }

    fn offset_line_source(h: f64) -> f64 {
        let grid = KappaGrid::new(h, 100.0, 4.0);
        let (src, rec): ([f64; 2], [f64; 2]) = ([0.75, 0.2], [25.0, 3.7]);
        let r = (rec[0] - src[0]).hypot(rec[1] - src[1]);
        let r_ref = rec[0].hypot(rec[1]);
        let z: Vec<C64> = grid.kappas().iter().map(|k| k0(k * r)).collect();
        let t = KappaTable::from_samples(grid, r_ref, 1.0, &z);
        let mut worst: f64 = 0.0;
        let midpoints = |top: f64| (0..(top / h) as usize).map(move |i| (i as f64 + 0.5) * h);
        for g in midpoints(100.0) {
            let k = C64::new(0.0, g);
            let e = (t.eval(k).unwrap() - k0(k * r)).norm() / k0(k * r).norm();
            worst = worst.max(e);
        }
        for x in midpoints(4.0) {
            let k = C64::new(x, 0.0);
            let exact = k0(k * r);
            let e = (t.eval(k).unwrap() - exact).norm() / exact.norm();
            worst = worst.max(e);
        }
        assert!(matches!(
            t.eval(C64::new(0.0, grid.gamma_max() + 1.0)),
            Err(OutOfRange::Radiating(_))
        ));
        assert_eq!(t.eval(C64::new(5.0, 0.0)), Ok(C64::new(0.0, 0.0)));
        worst
    }

    /// A net source `c K₀(κR)` is exact, including at κ → 0.
    #[test]
    fn monopole_part_is_exact() {
        let grid = KappaGrid::new(0.5, 20.0, 4.0);
        let z: Vec<C64> = grid.kappas().iter().map(|k| 2.0 * k0(k * 7.0)).collect();
        let t = KappaTable::from_samples(grid, 7.0, 2.0, &z);
        for k in [C64::new(0.0, 1e-7), C64::new(0.0, 3.3), C64::new(0.31, 0.0)] {
            let e = (t.eval(k).unwrap() - 2.0 * k0(k * 7.0)).norm();
            assert!(e < 1e-12, "{k}: {e}");
        }
    }
}
