//! 2.5D acoustic boundary element method (paper Section II.E, Refs. 34, 36).
//!
//! A body uniform along x radiates a travelling wave `p(y, z) e^{i(ωt + βx)}`; its amplitude
//! satisfies `∇²p − κ²p = 0` in the (y, z) plane with `κ = √(β² − k₀²)`, `k₀ = ω/c₀`. The
//! Green's function is `G = K₀(κr)/2π`. Branch: `Re κ ≥ 0`; for |β| < k₀, `κ = i√(k₀² − β²)`, so
//! that `K₀(κr) = −(iπ/2) H₀⁽²⁾(√(k₀² − β²) r)`, an outgoing wave for `e^{+iωt}`; for |β| > k₀ the
//! field decays (no radiation).
//!
//! With n the unit normal pointing out of the body into the air, Green's second identity gives
//! for x in the air `p(x) = ∫_Γ [p ∂G/∂n_y − G ∂p/∂n_y] dΓ_y` and, for x on a smooth part of Γ,
//! `½ p(x) = PV∫_Γ [p ∂G/∂n_y − G ∂p/∂n_y] dΓ_y`. The Neumann datum is the normal velocity:
//! `∂p/∂n = −iωρ₀ v_n`. A rigid plane z = z_g is represented by adding the image of the Green's
//! function (`G(x, y) + G(x, ȳ)`, ȳ mirrored in the plane).
//!
//! Discretisation: straight panels with constant p and v_n, collocation at panel midpoints,
//! Gauss–Legendre on every panel (subdivided near the collocation point), the logarithmic
//! singularity of the self panel integrated analytically (`K₀(κr) + ln r` is smooth). For
//! |β| < k₀ the surface equation fails at the interior Dirichlet eigenfrequencies; CHIEF points
//! inside the body add `0 = ∫ [p ∂G/∂n − G ∂p/∂n]` and the system is solved by least squares
//! (QR).

use complex_bessel::besselk_scaled;
use faer::linalg::solvers::SolveLstsq;
use num_complex::Complex64 as C64;
use std::f64::consts::PI;

/// A straight panel of the boundary.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Panel {
    /// Start (y, z).
    pub a: [f64; 2],
    /// End (y, z).
    pub b: [f64; 2],
    /// Midpoint (the collocation point).
    pub mid: [f64; 2],
    /// Unit normal out of the body.
    pub normal: [f64; 2],
    /// Length.
    pub len: f64,
}

/// Panels of closed polygons given counter-clockwise in (y, z) (the body to the left of the
/// direction of travel), one polygon per body.
pub fn panels(polygons: &[Vec<[f64; 2]>]) -> Vec<Panel> {
    let mut out = vec![];
    for poly in polygons {
        let n = poly.len();
        for i in 0..n {
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            let (dy, dz) = (b[0] - a[0], b[1] - a[1]);
            let len = (dy * dy + dz * dz).sqrt();
            out.push(Panel {
                a,
                b,
                mid: [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])],
                normal: [dz / len, -dy / len],
                len,
            });
        }
    }
    out
}

/// `κ = √(β² − k₀²)` on the radiating branch (Re κ ≥ 0; +i√(k₀² − β²) for |β| < k₀).
pub fn kappa(beta: f64, k0: f64) -> C64 {
    let d = beta * beta - k0 * k0;
    if d >= 0.0 {
        C64::new(d.sqrt(), 0.0)
    } else {
        C64::new(0.0, (-d).sqrt())
    }
}

/// `K₀(z)` and `K₁(z)` by the exponentially scaled Amos routines (no underflow for large Re z).
pub fn k0_k1(z: C64) -> (C64, C64) {
    let e = (-z).exp();
    let k0 = besselk_scaled(0.0, z).unwrap_or(C64::new(0.0, 0.0)) * e;
    let k1 = besselk_scaled(1.0, z).unwrap_or(C64::new(0.0, 0.0)) * e;
    (k0, k1)
}

/// The problem: panels, κ, an optional rigid plane z = z_g, CHIEF points.
#[derive(Clone, Debug)]
pub struct Problem<'a> {
    /// Boundary panels.
    pub panels: &'a [Panel],
    /// κ.
    pub kappa: C64,
    /// Rigid plane z = z_g (image sources), or `None` for the free field.
    pub ground_z: Option<f64>,
    /// Interior points for CHIEF (used when |β| < k₀).
    pub chief: &'a [[f64; 2]],
}

const GL8: [(f64, f64); 8] = [
    (-0.960_289_856_497_536, 0.101_228_536_290_376),
    (-0.796_666_477_413_627, 0.222_381_034_453_374),
    (-0.525_532_409_916_329, 0.313_706_645_877_887),
    (-0.183_434_642_495_650, 0.362_683_783_378_362),
    (0.183_434_642_495_650, 0.362_683_783_378_362),
    (0.525_532_409_916_329, 0.313_706_645_877_887),
    (0.796_666_477_413_627, 0.222_381_034_453_374),
    (0.960_289_856_497_536, 0.101_228_536_290_376),
];

const GL2: [(f64, f64); 2] = [(-0.577_350_269_189_626, 1.0), (0.577_350_269_189_626, 1.0)];

const GL4: [(f64, f64); 4] = [
    (-0.861_136_311_594_053, 0.347_854_845_137_454),
    (-0.339_981_043_584_856, 0.652_145_154_862_546),
    (0.339_981_043_584_856, 0.652_145_154_862_546),
    (0.861_136_311_594_053, 0.347_854_845_137_454),
];

const EULER_GAMMA: f64 = 0.577_215_664_901_532_9;

impl Problem<'_> {
    /// Source points of the kernel for a field point y: y itself and its image.
    fn images(&self, y: [f64; 2], n: [f64; 2]) -> Vec<([f64; 2], [f64; 2])> {
        let mut v = vec![(y, n)];
        if let Some(zg) = self.ground_z {
            v.push(([y[0], 2.0 * zg - y[1]], [n[0], -n[1]]));
        }
        v
    }

    /// `(∫_panel G dΓ, ∫_panel ∂G/∂n_y dΓ)` for the field point x (x may be the panel's own
    /// midpoint: `own`).
    pub fn panel_integrals(&self, x: [f64; 2], p: &Panel, own: bool) -> (C64, C64) {
        let k = self.kappa;
        let (mut g, mut h) = (C64::new(0.0, 0.0), C64::new(0.0, 0.0));
        // Subdivide when x is close to the panel; fewer points far away (the kernel is smooth
        // there; with k₀ L < 1 per panel, 2 points at 12 panel lengths err by < 1e-6).
        let dist = ((x[0] - p.mid[0]).powi(2) + (x[1] - p.mid[1]).powi(2)).sqrt();
        let subs = if own {
            2
        } else if dist < 1.5 * p.len {
            8
        } else if dist < 4.0 * p.len {
            2
        } else {
            1
        };
        let far = (dist / p.len, (k.norm() * p.len) < 1.0);
        let rule: &[(f64, f64)] = if own || !far.1 || far.0 < 4.0 {
            &GL8
        } else if far.0 < 12.0 {
            &GL4
        } else {
            &GL2
        };
        for (img, (_, nn)) in self.images(p.a, p.normal).into_iter().enumerate() {
            // The image of a panel is as far as the panel itself or farther.
            let rule = if img == 0 { rule } else { &GL4[..] };
            let (a, b) = if img == 0 {
                (p.a, p.b)
            } else {
                let zg = self.ground_z.unwrap_or(0.0);
                ([p.a[0], 2.0 * zg - p.a[1]], [p.b[0], 2.0 * zg - p.b[1]])
            };
            let singular = own && img == 0;
            for s in 0..subs {
                let (t0, t1) = (s as f64 / subs as f64, (s + 1) as f64 / subs as f64);
                let w_len = p.len * (t1 - t0);
                for &(xi, w) in rule {
                    let t = t0 + (t1 - t0) * 0.5 * (xi + 1.0);
                    let y = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
                    let d = [y[0] - x[0], y[1] - x[1]];
                    let r = (d[0] * d[0] + d[1] * d[1]).sqrt();
                    let wt = 0.5 * w * w_len;
                    let (k0v, k1v) = k0_k1(k * r);
                    if singular {
                        // K₀(κr) + ln r is smooth; −ln r is integrated exactly below.
                        g += wt * (k0v + r.ln());
                    } else {
                        g += wt * k0v;
                        // ∂G/∂n_y = −κ K₁(κr) (d·n)/r.
                        let dn = (d[0] * nn[0] + d[1] * nn[1]) / r;
                        h += wt * (-k * k1v * dn);
                    }
                }
            }
            if singular {
                // ∫_{−L/2}^{L/2} −ln|s| ds = −L (ln(L/2) − 1); the double layer vanishes on the
                // straight self panel.
                g += -p.len * ((0.5 * p.len).ln() - 1.0);
            }
        }
        (g / (2.0 * PI), h / (2.0 * PI))
    }

    /// Surface pressure per panel for the normal derivative `dpdn` (= −iωρ₀ v_n) per panel.
    pub fn solve(&self, dpdn: &[C64]) -> Vec<C64> {
        let n = self.panels.len();
        let radiating = self.kappa.re.abs() < 1e-12 * self.kappa.norm().max(1e-300);
        let rows = n + if radiating { self.chief.len() } else { 0 };
        let mut a = faer::Mat::<C64>::zeros(rows, n);
        let mut rhs = faer::Mat::<C64>::zeros(rows, 1);
        let points: Vec<([f64; 2], Option<usize>)> = self
            .panels
            .iter()
            .enumerate()
            .map(|(i, p)| (p.mid, Some(i)))
            .chain(self.chief.iter().filter(|_| radiating).map(|&c| (c, None)))
            .collect();
        use rayon::prelude::*;
        let rows_data: Vec<(Vec<C64>, C64)> = points
            .par_iter()
            .map(|(x, own)| {
                let mut b = C64::new(0.0, 0.0);
                let mut h_row = vec![C64::new(0.0, 0.0); n];
                for (j, p) in self.panels.iter().enumerate() {
                    let (g, h) = self.panel_integrals(*x, p, *own == Some(j));
                    h_row[j] = h;
                    b += g * dpdn[j];
                }
                if let Some(i) = own {
                    h_row[*i] -= C64::new(0.5, 0.0);
                }
                (h_row, b)
            })
            .collect();
        for (row, (h_row, b)) in rows_data.into_iter().enumerate() {
            for j in 0..n {
                a[(row, j)] = h_row[j];
            }
            rhs[(row, 0)] = b;
        }
        // ½p − ∫p ∂G/∂n = −∫G q, i.e. (H − ½I) p = G q.
        let x = a.qr().solve_lstsq(&rhs);
        (0..n).map(|i| x[(i, 0)]).collect()
    }

    /// Pressure at a point of the air from the surface solution.
    pub fn field(&self, x: [f64; 2], p: &[C64], dpdn: &[C64]) -> C64 {
        self.panels
            .iter()
            .enumerate()
            .map(|(j, pan)| {
                let (g, h) = self.panel_integrals(x, pan, false);
                h * p[j] - g * dpdn[j]
            })
            .sum()
    }
}

/// Euler's constant, exposed for tests of the small-argument expansion.
pub const GAMMA: f64 = EULER_GAMMA;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kernel_branch_and_small_argument() {
        // Radiating branch: K₀(κr) = −(iπ/2) H₀⁽²⁾(kr) for κ = ik.
        let k = kappa(0.0, 3.0);
        assert_eq!(k, C64::new(0.0, 3.0));
        let (k0v, _) = k0_k1(k * 0.7);
        let h2 = complex_bessel::hankel2(0.0, C64::new(2.1, 0.0)).unwrap();
        assert!((k0v - C64::new(0.0, -0.5 * PI) * h2).norm() < 1e-13);
        // Evanescent branch is real and decays.
        assert_eq!(kappa(5.0, 3.0), C64::new(4.0, 0.0));
        // K₀(z) + ln(z/2) + γ → 0.
        let z = C64::new(1e-6, 0.0);
        let (k0s, _) = k0_k1(z);
        assert!((k0s + (z / 2.0).ln() + GAMMA).norm() < 1e-10);
    }
}
