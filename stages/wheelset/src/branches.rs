//! The rotating-frame frequency of each non-rotating mode, followed in spin: the branches of the
//! Campbell diagram (Section III.B).
//!
//! At rest, order n's modes are `ω_j = √λ_j` with modal vector `e_j`. Spinning at Ω, the
//! undamped rotating-frame problem of [`WheelsetModel::rotating_roots`],
//!
//! `D(ω, Ω) x = [Λ + Ω²(K_σ − M⊥) − ω² I − 2ωΩ s G] x = 0`  (s the sign of n),
//!
//! has roots that move with Ω. Two close modes of one order (an in-plane and an out-of-plane one
//! a few Hz apart, as on a thin rim or a ring) can cross or veer, so a root assigned to the mode
//! of nearest frequency can be given to both and the other branch lost. Here each branch is
//! followed by continuation from Ω = 0 in small steps instead: at each step every positive root
//! ω_r gets its modal vector (the null vector of `D(ω_r, Ω)`, by inverse iteration), and is
//! matched to the branch whose vector at the previous step it overlaps most, `|x_prev · x_r|`
//! for unit vectors (the modal assurance criterion in the mass-normalised modal basis), pairs
//! taken in decreasing overlap so that no root serves two branches (and none below an overlap of
//! 0.3: a branch whose vector no root shares has lost its real root).

use crate::model::WheelsetModel;
use nalgebra::{DMatrix, DVector};

/// Continuation steps from rest to the highest spin, at least.
pub const MIN_STEPS: usize = 48;

/// The least overlap of a match: below it a branch has lost its real root (its vector is not
/// among the roots' at the step).
const MIN_OVERLAP: f64 = 0.3;

/// The rotating-frame frequency (rad/s) of every mode j of order `n` (signed) at each spin of
/// `spins` (rad/s, any order, ≥ 0): `out[j][i]`, `None` where no root matches mode j's branch
/// (a gyroscopic instability, not met by a wheelset at train speeds).
pub fn follow(model: &WheelsetModel, n: i32, spins: &[f64]) -> Vec<Vec<Option<f64>>> {
    let o = &model.orders[n.unsigned_abs() as usize];
    let m = o.lambda.len();
    let mut out = vec![vec![None; spins.len()]; m];
    let path = continuation_path(spins);
    // Each branch's current frequency and unit modal vector.
    let mut state: Vec<Option<(f64, DVector<f64>)>> = (0..m)
        .map(|j| {
            let mut e = DVector::zeros(m);
            e[j] = 1.0;
            Some((o.lambda[j].max(0.0).sqrt(), e))
        })
        .collect();
    for spin in path {
        // A branch without a match at this step has no value here and keeps its last state,
        // to be matched again at the next.
        let found = if spin > 0.0 {
            step(model, n, spin, &state)
        } else {
            state.clone()
        };
        for (i, _) in spins.iter().enumerate().filter(|(_, s)| **s == spin) {
            for j in 0..m {
                out[j][i] = found[j].as_ref().map(|s| s.0);
            }
        }
        for (s, f) in state.iter_mut().zip(found) {
            if f.is_some() {
                *s = f;
            }
        }
    }
    out
}

/// The requested spins and enough intermediate ones that no step exceeds `max / MIN_STEPS`,
/// ascending from 0.
fn continuation_path(spins: &[f64]) -> Vec<f64> {
    let max = spins.iter().copied().fold(0.0f64, f64::max);
    let mut path: Vec<f64> = (0..=MIN_STEPS)
        .map(|i| max * i as f64 / MIN_STEPS as f64)
        .chain(spins.iter().copied())
        .collect();
    path.sort_by(f64::total_cmp);
    path.dedup();
    path
}

/// One continuation step: the positive roots at `spin` matched to the branches of `prev`.
/// Roots within 1e-6 of each other (a repeated mode, like the two wheels' identical modes) form
/// one cluster whose vectors span its null space; a branch matched to a cluster keeps the part of
/// its vector in that space.
fn step(
    model: &WheelsetModel,
    n: i32,
    spin: f64,
    prev: &[Option<(f64, DVector<f64>)>],
) -> Vec<Option<(f64, DVector<f64>)>> {
    let clusters: Vec<(Vec<f64>, DMatrix<f64>)> = clusters(&positive_roots(model, n, spin))
        .into_iter()
        .map(|ws| {
            let mean = ws.iter().sum::<f64>() / ws.len() as f64;
            let basis = null_space(&dynamic_matrix(model, n, mean, spin), ws.len());
            (ws, basis)
        })
        .collect();
    let mut pairs: Vec<(f64, usize, usize)> = vec![];
    for (j, p) in prev.iter().enumerate() {
        if let Some((w0, x0)) = p {
            for (c, (ws, basis)) in clusters.iter().enumerate() {
                // Overlap first; of equal overlaps, the nearer frequency.
                let key = (basis.transpose() * x0).norm() - 1e-9 * (ws[0] - w0).abs() / w0.max(1.0);
                pairs.push((key, j, c));
            }
        }
    }
    pairs.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut next: Vec<Option<(f64, DVector<f64>)>> = vec![None; prev.len()];
    let mut taken = vec![0usize; clusters.len()];
    for (key, j, c) in pairs {
        let (ws, basis) = &clusters[c];
        if key >= MIN_OVERLAP && next[j].is_none() && taken[c] < ws.len() {
            let x0 = &prev[j].as_ref().expect("paired").1;
            let x = basis * (basis.transpose() * x0);
            next[j] = Some((ws[taken[c]], &x / x.norm()));
            taken[c] += 1;
        }
    }
    next
}

/// Ascending roots grouped where neighbours are within 1e-6 (relative).
fn clusters(roots: &[f64]) -> Vec<Vec<f64>> {
    let mut out: Vec<Vec<f64>> = vec![];
    for w in roots {
        match out.last_mut() {
            Some(c) if (w - c[c.len() - 1]).abs() <= 1e-6 * w.abs() => c.push(*w),
            _ => out.push(vec![*w]),
        }
    }
    out
}

/// An orthonormal basis (columns) of the `k`-dimensional null space of a numerically singular
/// matrix: the inverse-iteration vector for k = 1, else the last k right singular vectors.
fn null_space(d: &DMatrix<f64>, k: usize) -> DMatrix<f64> {
    if k == 1 {
        let x = null_vector(d);
        return DMatrix::from_column_slice(x.len(), 1, x.as_slice());
    }
    let svd = d.clone().svd(false, true);
    let v_t = svd.v_t.expect("requested");
    let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
    order.sort_by(|a, b| svd.singular_values[*a].total_cmp(&svd.singular_values[*b]));
    // A cluster of more roots than the matrix has dimensions (rigid-body roots near zero) spans
    // the whole space.
    let k = k.min(order.len());
    let cols: Vec<DVector<f64>> = order[..k].iter().map(|i| v_t.row(*i).transpose()).collect();
    DMatrix::from_columns(&cols)
}

/// The positive roots at `spin`, ascending, a nearly real complex pair (|Im| below 1e-6 of the
/// root: two close real roots that rounding in the non-symmetric Schur form paired) counted as
/// two real roots at its real part.
fn positive_roots(model: &WheelsetModel, n: i32, spin: f64) -> Vec<f64> {
    let mut w: Vec<f64> = model
        .rotating_eigenvalues(n, spin)
        .iter()
        .filter(|z| z.re > 0.0 && z.im.abs() <= 1e-6 * z.re)
        .map(|z| z.re)
        .collect();
    w.sort_by(f64::total_cmp);
    w
}

/// `D(ω, Ω)` of order n (signed), real and undamped.
fn dynamic_matrix(model: &WheelsetModel, n: i32, omega: f64, spin: f64) -> DMatrix<f64> {
    let o = &model.orders[n.unsigned_abs() as usize];
    let sg = if n < 0 { -1.0 } else { 1.0 };
    let m = o.lambda.len();
    DMatrix::from_fn(m, m, |i, j| {
        let diag = if i == j {
            o.lambda[i] - omega * omega
        } else {
            0.0
        };
        diag + spin * spin * (o.k_sigma[(i, j)] - o.m_perp[(i, j)])
            - 2.0 * omega * spin * sg * o.g[(i, j)]
    })
}

/// The unit null vector of a (numerically) singular matrix: two steps of inverse iteration, or
/// the last right singular vector when the LU factorisation is exactly singular.
fn null_vector(d: &DMatrix<f64>) -> DVector<f64> {
    let m = d.nrows();
    let lu = d.clone().lu();
    let mut x = DVector::from_fn(m, |i, _| 1.0 + 0.1 * ((i * 7919) % 13) as f64);
    for _ in 0..2 {
        match lu.solve(&x) {
            Some(y) if y.iter().all(|v| v.is_finite()) && y.norm() > 0.0 => x = &y / y.norm(),
            _ => return smallest_singular_vector(d),
        }
    }
    x
}

fn smallest_singular_vector(d: &DMatrix<f64>) -> DVector<f64> {
    let svd = d.clone().svd(false, true);
    let v_t = svd.v_t.expect("requested");
    let k = svd
        .singular_values
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))
        .map(|(k, _)| k)
        .unwrap_or(0);
    v_t.row(k).transpose()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_path_holds_the_requested_spins_in_small_steps() {
        let p = continuation_path(&[30.0, 0.0, 12.345]);
        assert_eq!(p[0], 0.0);
        assert_eq!(*p.last().unwrap(), 30.0);
        assert!(p.contains(&12.345));
        assert!(p
            .windows(2)
            .all(|w| w[1] > w[0] && w[1] - w[0] <= 30.0 / 48.0 + 1e-12));
    }

    #[test]
    fn repeated_roots_share_a_null_space() {
        assert_eq!(
            clusters(&[1.0, 2.0, 2.0 + 1e-9, 3.0]),
            vec![vec![1.0], vec![2.0, 2.0 + 1e-9], vec![3.0]]
        );
        // diag(0, 0, 2): the null space is span(e₁, e₂).
        let d = DMatrix::from_diagonal(&DVector::from_vec(vec![0.0, 1e-14, 2.0]));
        let b = null_space(&d, 2);
        assert!(
            b.row(2).norm() < 1e-9 && (b.transpose() * &b - DMatrix::identity(2, 2)).norm() < 1e-9
        );
    }

    #[test]
    fn inverse_iteration_finds_the_null_vector() {
        // diag(1, 0, 3) rotated: the null vector is the rotated e₂.
        let (c, s) = (0.6f64, 0.8f64);
        let q = DMatrix::from_row_slice(3, 3, &[c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0]);
        let d =
            &q * DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, 1e-13, 3.0])) * q.transpose();
        let x = null_vector(&d);
        assert!((x.dot(&q.column(1)).abs() - 1.0).abs() < 1e-9, "{x}");
    }
}
