//! Lowest modes of the generalized symmetric problem `K φ = λ M φ` by shift-invert Lanczos.
//!
//! The operator `(K − σM)⁻¹ M` with a negative shift σ is self-adjoint and positive in the
//! M-inner product even for a free body (K positive semi-definite, M positive definite): its
//! eigenvalues `θ = 1/(λ − σ)` are largest for the lowest λ, rigid-body modes included. The
//! Lanczos basis is fully re-orthogonalised (twice, in the M-inner product); the run stops when
//! every Ritz value below the cut-off and the first one above it have converged (Ritz values
//! approach the extreme eigenvalues monotonically, so no wanted mode can still be missing except
//! a repeated one). A second run orthogonal to everything found then picks up any copies of
//! repeated eigenvalues. The sparse factorisation is faer's supernodal Cholesky.

use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, Triplet};
use faer::{MatMut, Side};
use nalgebra::{DMatrix, SymmetricEigen};
use thiserror::Error;

/// A symmetric sparse matrix in compressed rows (duplicates summed).
#[derive(Clone, Debug)]
pub struct SparseSym {
    /// Dimension.
    pub n: usize,
    row_ptr: Vec<usize>,
    col: Vec<usize>,
    val: Vec<f64>,
}

impl SparseSym {
    /// From `(row, col, value)` triplets of the full (both triangles) matrix.
    pub fn from_triplets(n: usize, mut t: Vec<(usize, usize, f64)>) -> SparseSym {
        t.sort_unstable_by_key(|&(i, j, _)| (i, j));
        let mut row_ptr = vec![0; n + 1];
        let mut col = Vec::with_capacity(t.len());
        let mut val: Vec<f64> = Vec::with_capacity(t.len());
        let mut last = (usize::MAX, usize::MAX);
        for (i, j, v) in t {
            if (i, j) == last {
                *val.last_mut().expect("a previous entry") += v;
            } else {
                col.push(j);
                val.push(v);
                row_ptr[i + 1] += 1;
                last = (i, j);
            }
        }
        for i in 0..n {
            row_ptr[i + 1] += row_ptr[i];
        }
        SparseSym {
            n,
            row_ptr,
            col,
            val,
        }
    }

    /// The stored entries `(row, col, value)`.
    pub fn entries(&self) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
        (0..self.n).flat_map(move |i| {
            (self.row_ptr[i]..self.row_ptr[i + 1]).map(move |p| (i, self.col[p], self.val[p]))
        })
    }

    /// `y = A x`.
    pub fn mul(&self, x: &[f64], y: &mut [f64]) {
        for i in 0..self.n {
            let mut s = 0.0;
            for p in self.row_ptr[i]..self.row_ptr[i + 1] {
                s += self.val[p] * x[self.col[p]];
            }
            y[i] = s;
        }
    }

    /// `xᵀ A y`.
    pub fn form(&self, x: &[f64], y: &[f64]) -> f64 {
        let mut s = 0.0;
        for i in 0..self.n {
            let mut r = 0.0;
            for p in self.row_ptr[i]..self.row_ptr[i + 1] {
                r += self.val[p] * y[self.col[p]];
            }
            s += x[i] * r;
        }
        s
    }

    /// Entries of `A + c B` as faer triplets.
    fn combined(&self, c: f64, b: &SparseSym) -> Vec<Triplet<usize, usize, f64>> {
        let mut t = vec![];
        for (a, s) in [(self, 1.0), (b, c)] {
            for i in 0..a.n {
                for p in a.row_ptr[i]..a.row_ptr[i + 1] {
                    t.push((i, a.col[p], s * a.val[p]));
                }
            }
        }
        let sum = SparseSym::from_triplets(self.n, t);
        let mut out = vec![];
        for i in 0..sum.n {
            for p in sum.row_ptr[i]..sum.row_ptr[i + 1] {
                out.push(Triplet::new(i, sum.col[p], sum.val[p]));
            }
        }
        out
    }
}

/// Why an eigen-solution failed.
#[derive(Debug, Error)]
pub enum EigenError {
    /// K − σM is not positive definite: the model has a mechanism beyond rigid-body motion.
    #[error("the stiffness matrix is not positive semi-definite (a mechanism or a negative-volume element): {0}")]
    Factorization(String),
    /// No convergence within the step budget.
    #[error("Lanczos did not converge in {0} steps")]
    NoConvergence(usize),
}

/// A sparse Cholesky factorisation of `K − σ M`.
pub struct ShiftedSolver {
    llt: faer::sparse::linalg::solvers::Llt<usize, f64>,
    /// The shift σ.
    pub sigma: f64,
}

impl ShiftedSolver {
    /// Factor `K − σ M`.
    pub fn new(k: &SparseSym, m: &SparseSym, sigma: f64) -> Result<ShiftedSolver, EigenError> {
        let t = k.combined(-sigma, m);
        let a = SparseColMat::<usize, f64>::try_new_from_triplets(k.n, k.n, &t)
            .map_err(|e| EigenError::Factorization(format!("{e:?}")))?;
        let llt = a
            .sp_cholesky(Side::Lower)
            .map_err(|e| EigenError::Factorization(format!("{e:?}")))?;
        Ok(ShiftedSolver { llt, sigma })
    }

    /// Solve in place.
    pub fn solve(&self, x: &mut [f64]) {
        let n = x.len();
        self.llt
            .solve_in_place(MatMut::from_column_major_slice_mut(x, n, 1));
    }
}

/// Eigenpairs, ascending, M-orthonormal.
#[derive(Clone, Debug, Default)]
pub struct Modes {
    /// Eigenvalues λ = ω² (rad²/s²).
    pub values: Vec<f64>,
    /// Eigenvectors.
    pub vectors: Vec<Vec<f64>>,
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Deterministic start vector (xorshift).
fn start_vector(n: usize, seed: u64) -> Vec<f64> {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    (0..n)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
        .collect()
}

/// All modes with `λ ≤ lambda_cut`, and at least the `min_count` lowest.
pub fn lowest_modes(
    k: &SparseSym,
    m: &SparseSym,
    solver: &ShiftedSolver,
    lambda_cut: f64,
    min_count: usize,
) -> Result<Modes, EigenError> {
    let sigma = solver.sigma;
    let mut found = Modes::default();
    let mut found_m: Vec<Vec<f64>> = vec![];
    for pass in 0..4u64 {
        let want = min_count.saturating_sub(found.values.len());
        let new = lanczos_pass(
            k,
            m,
            solver,
            sigma,
            lambda_cut,
            want,
            &found.vectors,
            &found_m,
            pass,
        )?;
        if new.values.is_empty() {
            break;
        }
        for (l, v) in new.values.into_iter().zip(new.vectors) {
            let mut mv = vec![0.0; v.len()];
            m.mul(&v, &mut mv);
            found.values.push(l);
            found.vectors.push(v);
            found_m.push(mv);
        }
    }
    let mut idx: Vec<usize> = (0..found.values.len()).collect();
    idx.sort_by(|&a, &b| found.values[a].total_cmp(&found.values[b]));
    Ok(Modes {
        values: idx.iter().map(|&i| found.values[i]).collect(),
        vectors: idx.iter().map(|&i| found.vectors[i].clone()).collect(),
    })
}

#[allow(clippy::too_many_arguments)]
fn lanczos_pass(
    k: &SparseSym,
    m: &SparseSym,
    solver: &ShiftedSolver,
    sigma: f64,
    lambda_cut: f64,
    min_count: usize,
    locked: &[Vec<f64>],
    locked_m: &[Vec<f64>],
    seed: u64,
) -> Result<Modes, EigenError> {
    let n = k.n;
    let max_steps = n.saturating_sub(locked.len()).min(3000);
    let theta_cut = 1.0 / (lambda_cut - sigma);
    let mut q: Vec<Vec<f64>> = vec![];
    let mut mq: Vec<Vec<f64>> = vec![];
    let mut alpha: Vec<f64> = vec![];
    let mut beta: Vec<f64> = vec![];
    let orthogonalise = |w: &mut Vec<f64>, q: &[Vec<f64>], mq: &[Vec<f64>]| {
        for _ in 0..2 {
            for (b, mb) in locked.iter().zip(locked_m).chain(q.iter().zip(mq)) {
                let c = dot(mb, w);
                for (x, y) in w.iter_mut().zip(b) {
                    *x -= c * y;
                }
            }
        }
    };
    let normalise = |w: &mut Vec<f64>| -> (f64, Vec<f64>) {
        let mut mw = vec![0.0; n];
        m.mul(w, &mut mw);
        let nrm = dot(w, &mw).max(0.0).sqrt();
        if nrm > 0.0 {
            w.iter_mut().for_each(|x| *x /= nrm);
            mw.iter_mut().for_each(|x| *x /= nrm);
        }
        (nrm, mw)
    };
    let mut v = start_vector(n, seed + 1);
    orthogonalise(&mut v, &q, &mq);
    let (_, mv) = normalise(&mut v);
    q.push(v);
    mq.push(mv);
    let mut steps = 0;
    loop {
        let j = q.len() - 1;
        let mut w = mq[j].clone();
        solver.solve(&mut w);
        let a = dot(&mq[j], &w);
        alpha.push(a);
        orthogonalise(&mut w, &q, &mq);
        let (b, mw) = normalise(&mut w);
        steps += 1;
        let exhausted = q.len() + locked.len() >= n;
        let check = exhausted || (steps >= 10 && steps % 10 == 0);
        if check || b <= 1e-10 * a.abs() {
            // Ritz values of the tridiagonal T.
            let kk = alpha.len();
            let mut t = DMatrix::zeros(kk, kk);
            for i in 0..kk {
                t[(i, i)] = alpha[i];
                if i + 1 < kk {
                    t[(i, i + 1)] = beta[i];
                    t[(i + 1, i)] = beta[i];
                }
            }
            let eig = SymmetricEigen::new(t);
            let mut order: Vec<usize> = (0..kk).collect();
            order.sort_by(|&x, &y| eig.eigenvalues[y].total_cmp(&eig.eigenvalues[x]));
            let conv = |i: usize| {
                let th = eig.eigenvalues[i];
                (b * eig.eigenvectors[(kk - 1, i)]).abs() <= 1e-10 * th.abs()
            };
            let above = order
                .iter()
                .filter(|&&i| eig.eigenvalues[i] >= theta_cut)
                .count()
                .max(min_count);
            let need = (above + 1).min(kk);
            let all_conv = order[..need].iter().all(|&i| conv(i));
            if all_conv || exhausted || b <= 1e-10 * a.abs() {
                if !all_conv && !exhausted {
                    // Invariant subspace before convergence: continue from a fresh vector.
                } else {
                    let mut out = Modes::default();
                    for &i in order.iter().take(above.min(kk)) {
                        if !conv(i) && !exhausted {
                            continue;
                        }
                        let mut x = vec![0.0; n];
                        for (c, qi) in q.iter().enumerate() {
                            let s = eig.eigenvectors[(c, i)];
                            for (xv, qv) in x.iter_mut().zip(qi) {
                                *xv += s * qv;
                            }
                        }
                        let (_, mx) = normalise(&mut x);
                        let lam = {
                            let mut kx = vec![0.0; n];
                            k.mul(&x, &mut kx);
                            dot(&x, &kx) / dot(&x, &mx)
                        };
                        out.values.push(lam);
                        out.vectors.push(x);
                    }
                    return Ok(out);
                }
            }
        }
        if steps >= max_steps {
            return Err(EigenError::NoConvergence(steps));
        }
        if b <= 1e-10 * a.abs() {
            let mut v = start_vector(n, seed * 7919 + steps as u64);
            orthogonalise(&mut v, &q, &mq);
            let (_, mv) = normalise(&mut v);
            beta.push(0.0);
            q.push(v);
            mq.push(mv);
        } else {
            beta.push(b);
            q.push(w);
            mq.push(mw);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A free-free chain of springs and masses: eigenvalues 4 k/m sin²(jπ/2N), rigid mode at 0.
    #[test]
    fn free_chain_matches_closed_form_including_the_rigid_mode() {
        let n = 400;
        let (kk, mm) = (3.0, 2.0);
        let mut tk = vec![];
        let mut tm = vec![];
        for i in 0..n {
            tm.push((i, i, mm));
            if i + 1 < n {
                tk.push((i, i, kk));
                tk.push((i + 1, i + 1, kk));
                tk.push((i, i + 1, -kk));
                tk.push((i + 1, i, -kk));
            }
        }
        let k = SparseSym::from_triplets(n, tk);
        let m = SparseSym::from_triplets(n, tm);
        let cut = 4.0 * kk / mm
            * (30.0 * std::f64::consts::PI / (2.0 * n as f64))
                .sin()
                .powi(2);
        let s = ShiftedSolver::new(&k, &m, -0.01).unwrap();
        let modes = lowest_modes(&k, &m, &s, cut * 1.0001, 0).unwrap();
        assert_eq!(modes.values.len(), 31);
        for (j, l) in modes.values.iter().enumerate() {
            let exact = 4.0 * kk / mm
                * (j as f64 * std::f64::consts::PI / (2.0 * n as f64))
                    .sin()
                    .powi(2);
            assert!(
                (l - exact).abs() <= 1e-9 * (exact + 1e-3),
                "{j}: {l} vs {exact}"
            );
        }
        // M-orthonormal.
        let mut mv = vec![0.0; n];
        m.mul(&modes.vectors[3], &mut mv);
        assert!((dot(&modes.vectors[3], &mv) - 1.0).abs() < 1e-12);
        assert!(dot(&modes.vectors[5], &mv).abs() < 1e-10);
    }

    /// Two identical uncoupled chains: every eigenvalue is double; the deflated pass finds both.
    #[test]
    fn repeated_eigenvalues_are_all_found() {
        let n = 120;
        let mut tk = vec![];
        let mut tm = vec![];
        for off in [0, n] {
            for i in 0..n {
                tm.push((off + i, off + i, 1.0));
                tk.push((off + i, off + i, 2.0));
                if i + 1 < n {
                    tk.push((off + i, off + i + 1, -1.0));
                    tk.push((off + i + 1, off + i, -1.0));
                }
            }
        }
        let k = SparseSym::from_triplets(2 * n, tk);
        let m = SparseSym::from_triplets(2 * n, tm);
        let s = ShiftedSolver::new(&k, &m, -0.001).unwrap();
        let modes = lowest_modes(&k, &m, &s, 0.05, 0).unwrap();
        // Fixed-fixed chain: 2 − 2 cos(jπ/(n+1)) ≤ 0.05 for j = 1..8.
        let count = (1..=n)
            .filter(|&j| {
                2.0 - 2.0 * (j as f64 * std::f64::consts::PI / (n + 1) as f64).cos() <= 0.05
            })
            .count();
        assert_eq!(modes.values.len(), 2 * count);
    }
}
