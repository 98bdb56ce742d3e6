//! The wheelset at one spin Ω, each order's response at any frequency from the eigenvectors of
//! its rotating-frame problem: the same receptances as [`WheelsetModel::receptance`] without a
//! factorisation per frequency.
//!
//! In modal coordinates the rotating-frame dynamic stiffness of order n
//! ([`WheelsetModel::modal_dynamic_stiffness`]) is quadratic in the body frequency ω:
//!
//! `A(ω) = K_s − ω C − ω² I`, `K_s = diag(λ_i (1 + iη s)) + Ω²(K_σ − M⊥)`, `C = 2Ω sgn(n) G`,
//!
//! with s = sgn ω (hysteretic damping), constant on each half-axis. With `z = [q; ωq]`,
//! `A(ω) q = b` is `(L − ω I) z = [0; b]`, `L = [[0, I], [K_s, −C]]` (solved balanced:
//! `z = [q; ωq/ω_s]`, `L = [[0, ω_s I], [K_s/ω_s, −C]]`, `[0; b/ω_s]`, ω_s² the largest λ_i).
//! From one eigendecomposition `L = V diag(μ) V⁻¹` per order and sign,
//!
//! `q(ω) = V_q diag(1/(μ_r − ω)) y`, `y = V⁻¹ [0; b/ω_s]`,
//!
//! (V_q the upper half of V): 2m divisions and a 2m-term sum per coordinate, against an LU of
//! the m × m stiffness at every frequency. Where the eigenvectors are not a basis to
//! [`RESIDUAL_TOLERANCE`] (the reconstruction `V V⁻¹ = I` or the residual `‖L V − V diag(μ)‖`
//! is off: a defective pencil, as the rigid-body modes of orders 0 and ±1 make it, with a
//! double root at ω = 0 and one eigenvector), the order is solved through its complex Schur
//! form `L = Z T Z^H` instead, unitary and so always stable: one triangular solve of 2m
//! unknowns per frequency. At ω = 0 (no damping sign) the factorisation is used.

use crate::model::{ModelError, OrderModel, OrderResponse, WheelsetModel};
use faer::linalg::solvers::Solve;
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64 as C64;
use rayon::prelude::*;
use std::f64::consts::PI;

/// Largest relative residual of an eigendecomposition that is used.
pub const RESIDUAL_TOLERANCE: f64 = 1e-10;

/// How the state-space solve `(L − ωI) z = y` is done for one order and damping sign.
enum Factor {
    /// `L = V diag(μ) V⁻¹`: z = y ./ (μ − ω) in the eigenvector basis.
    Eigen {
        /// μ_r, r < 2m.
        mu: Vec<C64>,
    },
    /// `L = Z T Z^H`: back substitution with T − ωI in the Schur basis.
    Schur {
        /// T: 2m × 2m, upper triangular.
        t: Split,
    },
}

/// A complex matrix by columns with its real and imaginary parts apart, so that a column times
/// a scalar, the kernel of the solves below, runs on contiguous `f64`s (vectorised). Each
/// operation is written as `num_complex` writes it, so the results are the same to the bit.
struct Split {
    rows: usize,
    re: Vec<f64>,
    im: Vec<f64>,
}

impl Split {
    fn new(a: &DMatrix<C64>) -> Split {
        Split {
            rows: a.nrows(),
            re: a.iter().map(|z| z.re).collect(),
            im: a.iter().map(|z| z.im).collect(),
        }
    }

    fn at(&self, i: usize, j: usize) -> C64 {
        let k = j * self.rows + i;
        C64::new(self.re[k], self.im[k])
    }

    /// `y[..len] += A[..len, j] · x`, or `−=` with `sub`; y by parts.
    #[inline]
    fn axpy(&self, j: usize, len: usize, x: C64, y_re: &mut [f64], y_im: &mut [f64], sub: bool) {
        let col = j * self.rows;
        let (a_re, a_im) = (&self.re[col..col + len], &self.im[col..col + len]);
        let (y_re, y_im) = (&mut y_re[..len], &mut y_im[..len]);
        if sub {
            for i in 0..len {
                y_re[i] -= a_re[i] * x.re - a_im[i] * x.im;
                y_im[i] -= a_re[i] * x.im + a_im[i] * x.re;
            }
        } else {
            for i in 0..len {
                y_re[i] += a_re[i] * x.re - a_im[i] * x.im;
                y_im[i] += a_re[i] * x.im + a_im[i] * x.re;
            }
        }
    }
}

/// One order at one spin and damping sign in a basis X of the state space (V or Z): the modal
/// coordinates `q = X_q x`, the contacts' modal displacement `Φ_cᵀ X_q x`, and each contact's
/// unit load in the basis, `X⁻¹ [0; Φ_c[:, d]/2πω_s]`; a load `w` is `Σ_d w_d` of them.
struct OrderSolver {
    factor: Factor,
    /// `X_q`: m × 2m.
    xq: Split,
    /// `Φ_cᵀ X_q`: contacts × 2m.
    contact: DMatrix<C64>,
    /// Unit loads at the contacts: 2m × contacts.
    unit: Split,
}

impl OrderSolver {
    /// The eigendecomposition of the balanced pencil, or its Schur form where the eigenvectors
    /// are not a basis to [`RESIDUAL_TOLERANCE`].
    fn new(o: &OrderModel, n: i32, spin: f64, s: f64) -> Option<OrderSolver> {
        let (l, ws) = pencil(o, n, spin, s);
        let m = o.lambda.len();
        // [0; Φ_c/2πω_s]: the state-space loads of unit forces at the contacts.
        let nc = o.contact.ncols();
        let loads = faer::Mat::<C64>::from_fn(2 * m, nc, |i, d| {
            let v = if i >= m {
                o.contact[(i - m, d)] / (2.0 * PI * ws)
            } else {
                0.0
            };
            C64::new(v, 0.0)
        });
        let (factor, x, unit) = match eigen(&l, &loads) {
            Some((mu, v, unit)) => (Factor::Eigen { mu }, v, unit),
            None => {
                let a = DMatrix::from_fn(2 * m, 2 * m, |i, j| l[(i, j)]);
                // Deflation relative to the neighbouring diagonal entries (nalgebra's
                // criterion): to rounding, so that the rigid-body roots near 0 keep their digits.
                let (z, t) = nalgebra::linalg::Schur::try_new(a, f64::EPSILON, 100_000)?.unpack();
                let unit = z.adjoint() * DMatrix::from_fn(2 * m, nc, |i, d| loads[(i, d)]);
                (Factor::Schur { t: Split::new(&t) }, z, unit)
            }
        };
        let xq = x.rows(0, m).into_owned();
        let phi_c = DMatrix::from_fn(nc, m, |d, j| C64::new(o.contact[(j, d)], 0.0));
        Some(OrderSolver {
            factor,
            contact: phi_c * &xq,
            xq: Split::new(&xq),
            unit: Split::new(&unit),
        })
    }

    /// x = (T − ωI)⁻¹ y or y ./ (μ − ω), in place, x by parts; none if singular.
    fn solve_in_place(&self, re: &mut [f64], im: &mut [f64], omega_b: f64) -> Option<()> {
        match &self.factor {
            Factor::Eigen { mu } => {
                // x / (μ − ω) as num_complex divides: x·conj(d)/|d|².
                for ((re, im), mu) in re.iter_mut().zip(im.iter_mut()).zip(mu) {
                    let (d_re, d_im) = (mu.re - omega_b, mu.im);
                    let norm = d_re * d_re + d_im * d_im;
                    let (a, b) = (*re, *im);
                    *re = (a * d_re + b * d_im) / norm;
                    *im = (b * d_re - a * d_im) / norm;
                }
            }
            Factor::Schur { t } => {
                // Back substitution by columns: x_j, then its column out of the rows above.
                for j in (0..re.len()).rev() {
                    let d = t.at(j, j) - omega_b;
                    if d == C64::new(0.0, 0.0) {
                        return None;
                    }
                    let xj = C64::new(re[j], im[j]) / d;
                    (re[j], im[j]) = (xj.re, xj.im);
                    t.axpy(j, j, xj, re, im, true);
                }
            }
        }
        re.iter()
            .chain(im.iter())
            .all(|v| v.is_finite())
            .then_some(())
    }

    /// The state x of the load `weights` at ω, by parts.
    fn state(&self, weights: &[f64], omega_b: f64) -> Option<(Vec<f64>, Vec<f64>)> {
        let n2 = self.unit.rows;
        let (mut re, mut im) = (vec![0.0; n2], vec![0.0; n2]);
        for (d, w) in weights.iter().enumerate() {
            let col = d * n2;
            let (u_re, u_im) = (&self.unit.re[col..col + n2], &self.unit.im[col..col + n2]);
            for i in 0..n2 {
                re[i] += u_re[i] * w;
                im[i] += u_im[i] * w;
            }
        }
        self.solve_in_place(&mut re, &mut im, omega_b)?;
        Some((re, im))
    }

    /// `q(ω)` of the load `weights`.
    fn modal(&self, weights: &[f64], omega_b: f64) -> Option<DVector<C64>> {
        let (x_re, x_im) = self.state(weights, omega_b)?;
        let m = self.xq.rows;
        let (mut re, mut im) = (vec![0.0; m], vec![0.0; m]);
        for (r, xr) in x_re.iter().zip(&x_im).enumerate() {
            self.xq
                .axpy(r, m, C64::new(*xr.0, *xr.1), &mut re, &mut im, false);
        }
        Some(DVector::from_iterator(
            m,
            re.into_iter().zip(im).map(|(a, b)| C64::new(a, b)),
        ))
    }

    /// The contacts' modal displacement under a unit force at contact d, at ω.
    fn contact_column(&self, d: usize, omega_b: f64) -> Option<Vec<C64>> {
        let n2 = self.unit.rows;
        let col = d * n2;
        let mut re = self.unit.re[col..col + n2].to_vec();
        let mut im = self.unit.im[col..col + n2].to_vec();
        self.solve_in_place(&mut re, &mut im, omega_b)?;
        Some(
            (0..self.contact.nrows())
                .map(|c| {
                    let row = self.contact.row(c);
                    row.iter()
                        .zip(re.iter().zip(&im))
                        .map(|(a, (x, y))| a * C64::new(*x, *y))
                        .sum()
                })
                .collect(),
        )
    }
}

/// The eigendecomposition of L: (μ, V, V⁻¹ loads); none if V is not a basis to
/// [`RESIDUAL_TOLERANCE`] (`‖L V − V diag(μ)‖` or `‖V V⁻¹ − I‖`).
#[allow(clippy::type_complexity)]
fn eigen(
    l: &faer::Mat<C64>,
    loads: &faer::Mat<C64>,
) -> Option<(Vec<C64>, DMatrix<C64>, DMatrix<C64>)> {
    let n2 = l.nrows();
    let eig = l.eigen().ok()?;
    let (u, mu) = (eig.U(), eig.S());
    let mu: Vec<C64> = (0..n2).map(|r| mu[r]).collect();
    let scale = l.norm_max().max(1e-300);
    let lv = l * u;
    let worst = (0..n2)
        .flat_map(|r| (0..n2).map(move |i| (i, r)))
        .map(|(i, r)| (lv[(i, r)] - u[(i, r)] * mu[r]).norm() / (scale * u.col(r).norm_l2()))
        .fold(0.0, f64::max);
    let lu = u.partial_piv_lu();
    let identity = faer::Mat::<C64>::identity(n2, n2);
    let back = (u * lu.solve(&identity) - &identity).norm_max();
    if !(worst <= RESIDUAL_TOLERANCE && back <= RESIDUAL_TOLERANCE) {
        return None;
    }
    let unit = lu.solve(loads);
    Some((
        mu,
        DMatrix::from_fn(n2, n2, |i, r| u[(i, r)]),
        DMatrix::from_fn(n2, loads.ncols(), |r, d| unit[(r, d)]),
    ))
}

/// The balanced linearisation `L = [[0, ω_s I], [K_s/ω_s, −C]]` of order n (signed) at spin Ω
/// and damping sign s (see the module docs), and ω_s.
fn pencil(o: &OrderModel, n: i32, spin: f64, s: f64) -> (faer::Mat<C64>, f64) {
    let m = o.lambda.len();
    let sg = if n < 0 { -1.0 } else { 1.0 };
    let ws = o.lambda.iter().copied().fold(1.0, f64::max).sqrt();
    let l = faer::Mat::<C64>::from_fn(2 * m, 2 * m, |i, j| match (i < m, j < m) {
        (true, true) => C64::new(0.0, 0.0),
        (true, false) => C64::new(if j - m == i { ws } else { 0.0 }, 0.0),
        (false, true) => {
            let (i, j) = (i - m, j);
            let mut v = C64::new(spin * spin * (o.k_sigma[(i, j)] - o.m_perp[(i, j)]), 0.0);
            if i == j {
                v += C64::new(o.lambda[i], o.lambda[i] * o.loss_factor * s);
            }
            v / ws
        }
        (false, false) => C64::new(-2.0 * spin * sg * o.g[(i - m, j - m)], 0.0),
    });
    (l, ws)
}

/// A wheelset at one spin with each order's eigenvectors, for responses at many frequencies.
pub struct SpinningWheelset<'a> {
    model: &'a WheelsetModel,
    spin: f64,
    /// `[n + n_max][s]`, s = 0 for ω > 0 and 1 for ω < 0; none where the factorisation is used.
    solvers: Vec<[Option<OrderSolver>; 2]>,
}

impl<'a> SpinningWheelset<'a> {
    /// Decompose every order (−n_max..=n_max, both damping signs) at spin Ω (rad/s), the
    /// orders side by side.
    pub fn new(model: &'a WheelsetModel, spin: f64) -> SpinningWheelset<'a> {
        let nmax = model.max_order() as i32;
        let solvers = if spin == 0.0 {
            vec![]
        } else {
            (-nmax..=nmax)
                .into_par_iter()
                .map(|n| {
                    let o = &model.orders[n.unsigned_abs() as usize];
                    if o.lambda.is_empty() {
                        return [None, None];
                    }
                    [1.0, -1.0].map(|s| OrderSolver::new(o, n, spin, s))
                })
                .collect()
        };
        SpinningWheelset {
            model,
            spin,
            solvers,
        }
    }

    /// The same wheelset factorising every order at every frequency
    /// ([`WheelsetModel::order_responses`]): for a few frequencies, where the decompositions
    /// would not pay.
    pub fn factorising(model: &'a WheelsetModel, spin: f64) -> SpinningWheelset<'a> {
        SpinningWheelset {
            model,
            spin,
            solvers: vec![],
        }
    }

    /// The wheelset.
    pub fn model(&self) -> &'a WheelsetModel {
        self.model
    }

    /// Its spin Ω (rad/s).
    pub fn spin(&self) -> f64 {
        self.spin
    }

    /// How many of the order and sign decompositions are by eigenvectors and by Schur forms
    /// (the rest factorise per frequency), of how many.
    pub fn decomposed(&self) -> (usize, usize, usize) {
        let all: Vec<&OrderSolver> = self.solvers.iter().flatten().flatten().collect();
        let eigen = all
            .iter()
            .filter(|s| matches!(s.factor, Factor::Eigen { .. }))
            .count();
        (eigen, all.len() - eigen, 2 * self.solvers.len())
    }

    /// The decomposition of order n for body frequency ω_b, if there is one.
    fn solver(&self, n: i32, omega_b: f64) -> Option<&OrderSolver> {
        let nmax = self.model.max_order() as i32;
        match self.solvers.get((n + nmax) as usize) {
            Some(pair) if omega_b != 0.0 => pair[usize::from(omega_b < 0.0)].as_ref(),
            _ => None,
        }
    }

    /// [`WheelsetModel::order_responses`] at this spin.
    pub fn order_responses(
        &self,
        n: i32,
        omega_b: f64,
        loads: &[&[f64]],
    ) -> Result<Vec<OrderResponse>, ModelError> {
        let Some(solver) = self.solver(n, omega_b) else {
            return self.model.order_responses(n, omega_b, self.spin, loads);
        };
        let o = &self.model.orders[n.unsigned_abs() as usize];
        loads
            .iter()
            .map(|w| {
                let q = solver
                    .modal(w, omega_b)
                    .ok_or(ModelError::Singular { order: n, omega_b })?;
                Ok(o.response(q, w, omega_b))
            })
            .collect()
    }

    /// [`WheelsetModel::receptance`] at this spin: `α = (1/2π) Σ_n H_n(ω − nΩ)` between the
    /// contacts in the contact-fixed frame.
    pub fn receptance(&self, omega: f64) -> Result<DMatrix<C64>, ModelError> {
        if self.spin == 0.0 {
            return self.model.receptance(omega, 0.0);
        }
        let nc = self.model.contacts.len();
        let mut out = DMatrix::<C64>::zeros(nc, nc);
        let nmax = self.model.max_order() as i32;
        let units: Vec<Vec<f64>> = (0..nc)
            .map(|j| (0..nc).map(|i| if i == j { 1.0 } else { 0.0 }).collect())
            .collect();
        let loads: Vec<&[f64]> = units.iter().map(Vec::as_slice).collect();
        for n in -nmax..=nmax {
            let omega_b = omega - n as f64 * self.spin;
            let Some(solver) = self.solver(n, omega_b) else {
                let rs = self.order_responses(n, omega_b, &loads)?;
                for (j, r) in rs.iter().enumerate() {
                    for i in 0..nc {
                        out[(i, j)] += r.contact[i];
                    }
                }
                continue;
            };
            // Only the contacts: one solve per unit load, no modal coordinates.
            let o = &self.model.orders[n.unsigned_abs() as usize];
            for (j, w) in loads.iter().enumerate() {
                let modal = solver
                    .contact_column(j, omega_b)
                    .ok_or(ModelError::Singular { order: n, omega_b })?;
                for i in 0..nc {
                    out[(i, j)] += modal[i] + o.residual_contact(i, w, omega_b);
                }
            }
        }
        Ok(out)
    }
}
