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

/// Largest relative residual of an eigendecomposition that is used.
pub const RESIDUAL_TOLERANCE: f64 = 1e-10;

/// One order's eigenvectors at one spin and damping sign.
struct OrderSpectrum {
    /// μ_r, r < 2m.
    mu: Vec<C64>,
    /// `V_q`: m × 2m.
    vq: DMatrix<C64>,
    /// `V⁻¹ [0; I/ω_s]`: 2m × m (y = this · b).
    w: DMatrix<C64>,
}

impl OrderSpectrum {
    /// The eigendecomposition of the balanced L ([`pencil`]); none if it is not accurate to
    /// [`RESIDUAL_TOLERANCE`].
    fn new(l: &faer::Mat<C64>, ws: f64) -> Option<OrderSpectrum> {
        let (n2, m) = (l.nrows(), l.nrows() / 2);
        let eig = l.eigen().ok()?;
        let (u, mu) = (eig.U(), eig.S());
        let mu: Vec<C64> = (0..n2).map(|r| mu[r]).collect();
        let scale = l.norm_max().max(1e-300);
        let lv = l * u;
        let worst = (0..n2)
            .flat_map(|r| (0..n2).map(move |i| (i, r)))
            .map(|(i, r)| (lv[(i, r)] - u[(i, r)] * mu[r]).norm() / (scale * u.col(r).norm_l2()))
            .fold(0.0, f64::max);
        let e = faer::Mat::<C64>::from_fn(n2, m, |i, j| {
            C64::new(if i == m + j { 1.0 } else { 0.0 }, 0.0)
        });
        let w = u.partial_piv_lu().solve(&e);
        let back = (u * &w - &e).norm_max();
        if !(worst <= RESIDUAL_TOLERANCE && back <= RESIDUAL_TOLERANCE) {
            return None;
        }
        let w = w * faer::Scale(C64::new(1.0 / ws, 0.0));
        Some(OrderSpectrum {
            mu,
            vq: DMatrix::from_fn(m, n2, |i, r| u[(i, r)]),
            w: DMatrix::from_fn(n2, m, |r, j| w[(r, j)]),
        })
    }

    /// `q(ω)` for the modal load b.
    fn solve(&self, b: &DVector<C64>, omega_b: f64) -> Option<DVector<C64>> {
        let y = &self.w * b;
        let z = DVector::from_iterator(
            y.len(),
            y.iter().zip(&self.mu).map(|(y, mu)| y / (mu - omega_b)),
        );
        let q = &self.vq * z;
        q.iter()
            .all(|v| v.re.is_finite() && v.im.is_finite())
            .then_some(q)
    }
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

/// One order's complex Schur form `L = Z T Z^H` (T upper triangular, Z unitary), for the orders
/// whose pencil is defective (the rigid-body modes: a double root at ω = 0 with one
/// eigenvector): `q(ω) = Z_q (T − ωI)⁻¹ Z^H [0; b/ω_s]`, one triangular solve per frequency.
struct OrderSchur {
    /// T: 2m × 2m.
    t: DMatrix<C64>,
    /// `Z_q`: m × 2m.
    zq: DMatrix<C64>,
    /// `Z^H [0; I/ω_s]`: 2m × m.
    w: DMatrix<C64>,
}

impl OrderSchur {
    fn new(l: &faer::Mat<C64>, ws: f64) -> Option<OrderSchur> {
        let (n2, m) = (l.nrows(), l.nrows() / 2);
        let a = DMatrix::from_fn(n2, n2, |i, j| l[(i, j)]);
        // Deflation relative to the neighbouring diagonal entries (nalgebra's criterion): to
        // rounding, so that the rigid-body roots near 0 keep their digits.
        let (z, t) = nalgebra::linalg::Schur::try_new(a, f64::EPSILON, 100_000)?.unpack();
        Some(OrderSchur {
            zq: z.rows(0, m).into_owned(),
            w: DMatrix::from_fn(n2, m, |r, j| z[(m + j, r)].conj() / ws),
            t,
        })
    }

    /// `q(ω)` for the modal load b.
    fn solve(&self, b: &DVector<C64>, omega_b: f64) -> Option<DVector<C64>> {
        let mut x = &self.w * b;
        let n2 = x.len();
        // Back substitution by columns: x_j, then its column out of the rows above.
        for j in (0..n2).rev() {
            let d = self.t[(j, j)] - omega_b;
            if d == C64::new(0.0, 0.0) {
                return None;
            }
            let xj = x[j] / d;
            x[j] = xj;
            let col = self.t.column(j);
            for i in 0..j {
                x[i] -= col[i] * xj;
            }
        }
        let q = &self.zq * x;
        q.iter()
            .all(|v| v.re.is_finite() && v.im.is_finite())
            .then_some(q)
    }
}

/// How one order and damping sign is solved at a frequency.
enum OrderSolver {
    Eigen(OrderSpectrum),
    Schur(OrderSchur),
}

impl OrderSolver {
    fn new(o: &OrderModel, n: i32, spin: f64, s: f64) -> Option<OrderSolver> {
        let (l, ws) = pencil(o, n, spin, s);
        OrderSpectrum::new(&l, ws)
            .map(OrderSolver::Eigen)
            .or_else(|| OrderSchur::new(&l, ws).map(OrderSolver::Schur))
    }

    fn solve(&self, b: &DVector<C64>, omega_b: f64) -> Option<DVector<C64>> {
        match self {
            OrderSolver::Eigen(e) => e.solve(b, omega_b),
            OrderSolver::Schur(s) => s.solve(b, omega_b),
        }
    }
}

/// A wheelset at one spin with each order's eigenvectors, for responses at many frequencies.
pub struct SpinningWheelset<'a> {
    model: &'a WheelsetModel,
    spin: f64,
    /// `[n + n_max][s]`, s = 0 for ω > 0 and 1 for ω < 0; none where the factorisation is used.
    spectra: Vec<[Option<OrderSolver>; 2]>,
}

impl<'a> SpinningWheelset<'a> {
    /// Decompose every order (−n_max..=n_max, both damping signs) at spin Ω (rad/s).
    pub fn new(model: &'a WheelsetModel, spin: f64) -> SpinningWheelset<'a> {
        let nmax = model.max_order() as i32;
        let spectra = if spin == 0.0 {
            vec![]
        } else {
            (-nmax..=nmax)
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
            spectra,
        }
    }

    /// The same wheelset factorising every order at every frequency
    /// ([`WheelsetModel::order_responses`]): for a few frequencies, where the decompositions
    /// would not pay.
    pub fn factorising(model: &'a WheelsetModel, spin: f64) -> SpinningWheelset<'a> {
        SpinningWheelset {
            model,
            spin,
            spectra: vec![],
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
        let all = self.spectra.iter().flatten();
        let eigen = all
            .clone()
            .filter(|s| matches!(s, Some(OrderSolver::Eigen(_))))
            .count();
        let schur = all
            .filter(|s| matches!(s, Some(OrderSolver::Schur(_))))
            .count();
        (eigen, schur, 2 * self.spectra.len())
    }

    /// [`WheelsetModel::order_responses`] at this spin.
    pub fn order_responses(
        &self,
        n: i32,
        omega_b: f64,
        loads: &[&[f64]],
    ) -> Result<Vec<OrderResponse>, ModelError> {
        let nmax = self.model.max_order() as i32;
        let spectrum = match self.spectra.get((n + nmax) as usize) {
            Some(pair) if omega_b != 0.0 => pair[usize::from(omega_b < 0.0)].as_ref(),
            _ => None,
        };
        let Some(spectrum) = spectrum else {
            return self.model.order_responses(n, omega_b, self.spin, loads);
        };
        let o = &self.model.orders[n.unsigned_abs() as usize];
        loads
            .iter()
            .map(|w| {
                let q = spectrum
                    .solve(&o.modal_load(w), omega_b)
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
            let rs = self.order_responses(n, omega - n as f64 * self.spin, &loads)?;
            for (j, r) in rs.iter().enumerate() {
                for i in 0..nc {
                    out[(i, j)] += r.contact[i];
                }
            }
        }
        Ok(out)
    }
}
