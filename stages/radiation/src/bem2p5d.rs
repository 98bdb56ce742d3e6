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

use faer::linalg::solvers::SolveLstsq;
use num_complex::Complex64 as C64;
use std::f64::consts::PI;

/// A straight panel of the boundary.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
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
    let mut out = [C64::new(0.0, 0.0); 2];
    k0_k1_into(z, &mut out);
    (out[0], out[1])
}

/// `K₀(z)` alone, zero where [`k0_k1_into`] gives zero ([`rnpipe_numerics::bessel_k::k0`]).
pub fn k0(z: C64) -> C64 {
    let v = rnpipe_numerics::bessel_k::k0(z);
    if v.is_finite() {
        v
    } else {
        C64::new(0.0, 0.0)
    }
}

/// `[K₀(z), K₁(z)]` ([`rnpipe_numerics::bessel_k`], checked against the Amos routines of
/// `complex-bessel` in the tests); zero below the normal range (Re z ≳ 708) and at z = 0,
/// where the functions are infinite (the κ = 0 entry of a grid: its callers take that limit
/// themselves, the value here only has to be finite).
pub fn k0_k1_into(z: C64, out: &mut [C64; 2]) {
    *out = rnpipe_numerics::bessel_k::k0_k1(z);
    if !(out[0].is_finite() && out[1].is_finite()) {
        *out = [C64::new(0.0, 0.0); 2];
    }
}

/// The problem: panels, κ, an optional rigid plane z = z_g, an optional mirror plane y = 0,
/// CHIEF points.
#[derive(Clone, Debug)]
pub struct Problem<'a> {
    /// Boundary panels.
    pub panels: &'a [Panel],
    /// κ.
    pub kappa: C64,
    /// Rigid plane z = z_g (image sources), or `None` for the free field.
    pub ground_z: Option<f64>,
    /// Symmetry about the plane y = 0: the panels are one half of a body (or of a pair of bodies)
    /// whose other half is their mirror image, and the data are even (`Some(1.0)`) or odd
    /// (`Some(−1.0)`) in y. Halves the unknowns and the kernel evaluations of the full problem.
    pub mirror_y: Option<f64>,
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

/// An image of the boundary: optionally mirrored in y = 0 (its strength then takes the parity
/// sign), optionally mirrored in the ground plane.
#[derive(Clone, Copy, Debug)]
struct Image {
    flip_y: bool,
    flip_z: bool,
}

impl Problem<'_> {
    /// The images of every panel: itself, its ground image, its mirror in y = 0 and the ground
    /// image of that mirror, as configured.
    fn images(&self) -> impl Iterator<Item = Image> + '_ {
        let parity = self.mirror_y;
        let ground = self.ground_z.is_some();
        [
            Some(Image {
                flip_y: false,
                flip_z: false,
            }),
            ground.then_some(Image {
                flip_y: false,
                flip_z: true,
            }),
            parity.map(|_| Image {
                flip_y: true,
                flip_z: false,
            }),
            parity.filter(|_| ground).map(|_| Image {
                flip_y: true,
                flip_z: true,
            }),
        ]
        .into_iter()
        .flatten()
    }

    fn map(&self, img: Image, p: [f64; 2]) -> [f64; 2] {
        let zg = self.ground_z.unwrap_or(0.0);
        [
            if img.flip_y { -p[0] } else { p[0] },
            if img.flip_z { 2.0 * zg - p[1] } else { p[1] },
        ]
    }

    /// `(∫_panel G dΓ, ∫_panel ∂G/∂n_y dΓ)` for the field point x (x may be the panel's own
    /// midpoint: `own`), the kernel including every image.
    ///
    /// Quadrature by the distance d from x to each (image) panel of length L: the self panel in
    /// two halves of 8 Gauss points with the logarithm of `K₀(κr) ~ −ln r` integrated exactly;
    /// d < 1.5 L: 8 × 8 points; d < 4 L: 2 × 8; otherwise 8, 4 or 2 points as d/L grows past 4
    /// and 12 (8 whenever |κ| L ≥ 1). With |κ| L < 1, two points at 12 panel lengths err by less
    /// than 1e-6 relative.
    pub fn panel_integrals(&self, x: [f64; 2], p: &Panel, own: bool) -> (C64, C64) {
        let [(g0, h0), (g1, h1)] = self.panel_integral_groups(x, p, own);
        let s = self.mirror_y.unwrap_or(0.0);
        (g0 + s * g1, h0 + s * h1)
    }

    /// The panel integrals split into the images not mirrored in y = 0 (the panel and its
    /// ground image) and the mirrored ones (without the parity sign): the even and the odd
    /// problem share these kernel evaluations.
    fn panel_integral_groups(&self, x: [f64; 2], p: &Panel, own: bool) -> [(C64, C64); 2] {
        let k = self.kappa;
        let fine = (k.norm() * p.len) < 1.0;
        let mut groups = [(C64::new(0.0, 0.0), C64::new(0.0, 0.0)); 2];
        let mut bessel = [C64::new(0.0, 0.0); 2];
        for (ii, img) in self.images().enumerate() {
            let (a, b) = (self.map(img, p.a), self.map(img, p.b));
            let nn = [
                if img.flip_y {
                    -p.normal[0]
                } else {
                    p.normal[0]
                },
                if img.flip_z {
                    -p.normal[1]
                } else {
                    p.normal[1]
                },
            ];
            let mid = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
            let dist = ((x[0] - mid[0]).powi(2) + (x[1] - mid[1]).powi(2)).sqrt();
            let singular = own && ii == 0;
            let rel = dist / p.len;
            let subs = if singular {
                2
            } else if rel < 1.5 {
                8
            } else if rel < 4.0 {
                2
            } else {
                1
            };
            let rule: &[(f64, f64)] = if singular || !fine || rel < 4.0 {
                &GL8
            } else if rel < 12.0 {
                &GL4
            } else {
                &GL2
            };
            let (mut g, mut h) = (C64::new(0.0, 0.0), C64::new(0.0, 0.0));
            for s in 0..subs {
                let (t0, t1) = (s as f64 / subs as f64, (s + 1) as f64 / subs as f64);
                let w_len = p.len * (t1 - t0);
                for &(xi, w) in rule {
                    let t = t0 + (t1 - t0) * 0.5 * (xi + 1.0);
                    let y = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
                    let d = [y[0] - x[0], y[1] - x[1]];
                    let r = (d[0] * d[0] + d[1] * d[1]).sqrt();
                    let wt = 0.5 * w * w_len;
                    k0_k1_into(k * r, &mut bessel);
                    let [k0v, k1v] = bessel;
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
            let grp = &mut groups[usize::from(img.flip_y)];
            grp.0 += g / (2.0 * PI);
            grp.1 += h / (2.0 * PI);
        }
        groups
    }

    /// Surface pressure per panel for the normal derivative `dpdn` (= −iωρ₀ v_n) per panel.
    pub fn solve(&self, dpdn: &[C64]) -> Vec<C64> {
        let s = self.mirror_y.unwrap_or(0.0);
        let [x] = self.solve_with(dpdn, &[s]);
        x
    }

    /// With the mirror plane y = 0: the even and the odd solution for the same datum on the
    /// given half, from one set of kernel evaluations.
    pub fn solve_parities(&self, dpdn: &[C64]) -> [Vec<C64>; 2] {
        assert!(
            self.mirror_y.is_some(),
            "solve_parities needs a mirror plane"
        );
        self.solve_with(dpdn, &[1.0, -1.0])
    }

    fn solve_with<const P: usize>(&self, dpdn: &[C64], parities: &[f64; P]) -> [Vec<C64>; P] {
        let n = self.panels.len();
        let radiating = self.kappa.re.abs() < 1e-12 * self.kappa.norm().max(1e-300);
        let points: Vec<([f64; 2], Option<usize>)> = self
            .panels
            .iter()
            .enumerate()
            .map(|(i, p)| (p.mid, Some(i)))
            .chain(self.chief.iter().filter(|_| radiating).map(|&c| (c, None)))
            .collect();
        let rows = points.len();
        use rayon::prelude::*;
        // Per collocation point: the two image groups' G and H rows.
        let data: Vec<[(Vec<C64>, Vec<C64>); 2]> = points
            .par_iter()
            .map(|(x, own)| {
                let mut out = [
                    (vec![C64::new(0.0, 0.0); n], vec![C64::new(0.0, 0.0); n]),
                    (vec![C64::new(0.0, 0.0); n], vec![C64::new(0.0, 0.0); n]),
                ];
                for (j, p) in self.panels.iter().enumerate() {
                    let gr = self.panel_integral_groups(*x, p, *own == Some(j));
                    for (o, (g, h)) in out.iter_mut().zip(gr) {
                        o.0[j] = g;
                        o.1[j] = h;
                    }
                }
                out
            })
            .collect();
        parities.map(|s| {
            let mut a = faer::Mat::<C64>::zeros(rows, n);
            let mut rhs = faer::Mat::<C64>::zeros(rows, 1);
            for (row, ((_, own), d)) in points.iter().zip(&data).enumerate() {
                let mut b = C64::new(0.0, 0.0);
                for j in 0..n {
                    a[(row, j)] = d[0].1[j] + s * d[1].1[j];
                    b += (d[0].0[j] + s * d[1].0[j]) * dpdn[j];
                }
                if let Some(i) = own {
                    a[(row, *i)] -= C64::new(0.5, 0.0);
                }
                rhs[(row, 0)] = b;
            }
            // ½p − ∫p ∂G/∂n = −∫G q, i.e. (H − ½I) p = G q.
            let x = a.qr().solve_lstsq(&rhs);
            (0..n).map(|i| x[(i, 0)]).collect()
        })
    }

    /// With the mirror plane y = 0: the field of the even and of the odd solution at x, from one
    /// set of kernel evaluations.
    pub fn field_parities(&self, x: [f64; 2], p: [&[C64]; 2], dpdn: &[C64]) -> [C64; 2] {
        let mut out = [C64::new(0.0, 0.0); 2];
        for (j, pan) in self.panels.iter().enumerate() {
            let [(g0, h0), (g1, h1)] = self.panel_integral_groups(x, pan, false);
            for (k, s) in [1.0, -1.0].into_iter().enumerate() {
                out[k] += (h0 + s * h1) * p[k][j] - (g0 + s * g1) * dpdn[j];
            }
        }
        out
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

impl Problem<'_> {
    /// Far-field directivities of the even and the odd solution in the direction
    /// `r̂ = (cos θ, sin θ)` of the (y, z) plane: the field at `x = R r̂` is, as R → ∞,
    /// `U(x) = √(π/2κR) e^{−κR} D̂(θ)`, with (from `K₀(κ|x − y|) → √(π/2κR) e^{−κR} e^{κ r̂·y}`)
    ///
    /// `D̂(θ) = (1/2π) Σ_panels Σ_images ∫ [κ (r̂·n) p − ∂p/∂n] e^{κ r̂·y} dΓ_y`,
    ///
    /// each panel's integral in closed form (`p`, `∂p/∂n` constant on it, the phase linear).
    /// On the radiating branch `κ = iγ`, `|√(π/2κR)|² R = π/2γ`.
    pub fn far_field_parities(&self, theta: f64, p: [&[C64]; 2], dpdn: &[C64]) -> [C64; 2] {
        let k = self.kappa;
        let inv_k = k.inv();
        let dir = [theta.cos(), theta.sin()];
        let zg = self.ground_z.unwrap_or(0.0);
        let ground_phase = (k * (2.0 * zg * dir[1])).exp();
        let mut images = [Image {
            flip_y: false,
            flip_z: false,
        }; 4];
        let mut ni = 0;
        for img in self.images() {
            images[ni] = img;
            ni += 1;
        }
        let images = &images[..ni];
        // e^{κ r̂·y} at every image of a point from two exponentials: a mirror in y = 0 inverts
        // the first factor, the ground image z ↦ 2z_g − z the second (times e^{2κ z_g sin θ}).
        let phases = |x: [f64; 2]| -> [C64; 4] {
            let (fy, fz) = ((k * (x[0] * dir[0])).exp(), (k * (x[1] * dir[1])).exp());
            let (gy, gz) = (fy.inv(), ground_phase / fz);
            let mut out = [C64::new(0.0, 0.0); 4];
            for (o, img) in out.iter_mut().zip(images) {
                *o = if img.flip_y { gy } else { fy } * if img.flip_z { gz } else { fz };
            }
            out
        };
        let mut groups = [[C64::new(0.0, 0.0); 2]; 2];
        let mut last: Option<([f64; 2], [C64; 4])> = None;
        for (j, pan) in self.panels.iter().enumerate() {
            let ea = match last {
                Some((x, e)) if x == pan.a => e,
                _ => phases(pan.a),
            };
            let eb = phases(pan.b);
            last = Some((pan.b, eb));
            let (dy, dzz) = (pan.b[0] - pan.a[0], pan.b[1] - pan.a[1]);
            for (i, img) in images.iter().enumerate() {
                let (sy, sz) = (
                    if img.flip_y { -1.0 } else { 1.0 },
                    if img.flip_z { -1.0 } else { 1.0 },
                );
                // r̂·(b − a) and r̂·n of the image panel.
                let t = sy * dir[0] * dy + sz * dir[1] * dzz;
                let rn = sy * dir[0] * pan.normal[0] + sz * dir[1] * pan.normal[1];
                let dz = k * t;
                // ∫ e^{κ r̂·y} dΓ over the straight panel: L (e_b − e_a)/(κt).
                let integral = pan.len
                    * if dz.norm_sqr() < 1e-8 {
                        ea[i] * (1.0 + dz * (0.5 + dz / 6.0))
                    } else {
                        (eb[i] - ea[i]) * (inv_k / t)
                    };
                let g = &mut groups[usize::from(img.flip_y)];
                for (gk, pk) in g.iter_mut().zip(p) {
                    *gk += integral * (k * rn * pk[j] - dpdn[j]);
                }
            }
        }
        [1.0, -1.0].map(|s| {
            let i = usize::from(s < 0.0);
            (groups[0][i] + s * groups[1][i]) / (2.0 * PI)
        })
    }
}

/// Euler's constant, exposed for tests of the small-argument expansion.
pub const GAMMA: f64 = EULER_GAMMA;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn k0_k1_match_the_amos_routines_over_the_right_half_plane() {
        // Moduli 1e-6 .. 700, arguments −π/2 .. π/2 (the imaginary axis is the propagating
        // branch), against complex-bessel's scaled K_ν sequence.
        let mut worst: f64 = 0.0;
        for i in 0..=60 {
            let r = 1e-6 * (7e8f64).powf(i as f64 / 60.0);
            for k in 0..=24 {
                let th = -0.5 * PI + PI * k as f64 / 24.0;
                let z = C64::from_polar(r, th);
                let mut amos = [C64::new(0.0, 0.0); 2];
                complex_bessel::besselk_seq_into(
                    0.0,
                    z,
                    complex_bessel::Scaling::Exponential,
                    &mut amos,
                )
                .unwrap();
                let ours = rnpipe_numerics::bessel_k::k0_k1(z);
                for n in 0..2 {
                    // Compare the scaled values e^{z} K_ν(z) (no underflow).
                    let scaled = ours[n] * z.exp();
                    if z.re < 700.0 {
                        let e = (scaled - amos[n]).norm() / amos[n].norm();
                        worst = worst.max(e);
                        assert!(e < 5e-13, "K{n}({z}): {scaled} vs {}", amos[n]);
                    }
                }
            }
        }
        println!("largest relative difference from Amos: {worst:e}");
    }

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
