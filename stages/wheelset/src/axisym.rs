//! Axisymmetric finite elements for one circumferential order n (Section II.A, Ref. 25).
//!
//! The displacement in cylindrical coordinates `(r, y, θ)` of the rotating body frame is expanded
//! as `u(r, y, θ, t) = Σ_n U_n(r, y, t) e^{inθ}`. Writing the circumferential amplitude as
//! `U_θ = i W` makes the order-n problem real: with nodal unknowns `(U_r, U_y, W)` the strains are
//!
//! ```text
//! ε_rr = ∂U_r/∂r          ε_yy = ∂U_y/∂y          ε_θθ = (U_r − n W)/r
//! γ_ry = ∂U_r/∂y + ∂U_y/∂r
//! γ_rθ = i (n U_r/r + ∂W/∂r − W/r)      γ_yθ = i (∂W/∂y + n U_y/r)
//! ```
//!
//! and the matrices below are real and symmetric, integrated over the half cross-section with
//! the volume element `r dr dy` (the factor 2π of the θ integral is left to the load, see
//! [`crate::modal`]). For a body spinning at `Ω` about y (angular velocity `Ω e_y`), the
//! rotating-frame equation of order n at body frequency `ω_b` (time factor `e^{iω_b t}`) is
//!
//! ```text
//! [K_n (1 + iη sgn ω_b) − ω_b² M − 2 ω_b Ω G − Ω² M⊥ + Ω² K_σ,n] U = F,
//! ```
//!
//! with `G = ∫ρ (N_rᵀ N_W + N_Wᵀ N_r) r dA` from the Coriolis acceleration `2 Ω e_y × u̇`,
//! `M⊥` the mass of the components normal to the axis (centrifugal softening `Ω e_y × (Ω e_y ×
//! u)`) and `K_σ,n` the geometric stiffness of the centrifugal pre-stress per unit `Ω²`
//! ([`prestress`]). Order −n is order n with `W → −W`, which flips the sign of `G` only.
//!
//! Nodes on the axis (r = 0) carry the regularity conditions of the Fourier expansion:
//! n = 0: `U_r = W = 0`; |n| = 1: `U_y = 0`, `U_r = n W`; |n| ≥ 2: all zero.

use crate::mesh::Mesh;
use crate::shape::{points, QPoint};
use nalgebra::DMatrix;

/// Isotropic linear elastic material.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Material {
    /// Young's modulus E (Pa).
    pub youngs_modulus: f64,
    /// Poisson's ratio ν.
    pub poisson_ratio: f64,
    /// Density ρ (kg/m³).
    pub density: f64,
}

impl Material {
    /// Lamé constants (λ, μ).
    pub fn lame(&self) -> (f64, f64) {
        let (e, nu) = (self.youngs_modulus, self.poisson_ratio);
        (
            e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)),
            e / (2.0 * (1.0 + nu)),
        )
    }
}

/// Axis regularity tolerance: nodes with r below this are on the axis (m).
pub const AXIS_TOL: f64 = 1e-9;

/// Map from (node, component) to a global degree of freedom of one order, with a factor.
#[derive(Clone, Debug)]
pub struct DofMap {
    /// `map[3 node + c]`: the global dof and its factor, or `None` if constrained to zero.
    pub map: Vec<Option<(usize, f64)>>,
    /// Number of global dofs.
    pub count: usize,
}

impl DofMap {
    /// Dofs of order `n ≥ 0` with the axis conditions and the clamped nodes.
    pub fn new(mesh: &Mesh, n: u32, clamped: &[usize]) -> DofMap {
        let mut map = vec![None; 3 * mesh.nodes.len()];
        let mut count = 0;
        // Nodes that no element uses (geometry points of a Gmsh file) and clamped nodes get no
        // unknowns.
        let mut skip = vec![true; mesh.nodes.len()];
        for el in &mesh.elements {
            for &k in &el.nodes {
                skip[k] = false;
            }
        }
        for &c in clamped {
            skip[c] = true;
        }
        for (k, p) in mesh.nodes.iter().enumerate() {
            if skip[k] {
                continue;
            }
            let axis = p[0] < AXIS_TOL;
            let free = match (axis, n) {
                (false, _) => [true, true, true],
                (true, 0) => [false, true, false],
                (true, 1) => [true, false, false],
                (true, _) => [false, false, false],
            };
            for c in 0..3 {
                if free[c] {
                    map[3 * k + c] = Some((count, 1.0));
                    count += 1;
                }
            }
            if axis && n == 1 {
                // U_r = n W with n = 1: W is the same unknown.
                map[3 * k + 2] = map[3 * k];
            }
        }
        DofMap { map, count }
    }

    /// Local-to-global map of an element: per local dof `3 k + c`.
    pub fn element(&self, nodes: &[usize]) -> Vec<Option<(usize, f64)>> {
        nodes
            .iter()
            .flat_map(|&k| (0..3).map(move |c| 3 * k + c))
            .map(|i| self.map[i])
            .collect()
    }
}

/// The 6 × 3 strain operator of node k at a point (rows ε_rr, ε_yy, ε_θθ, γ_ry, γ_rθ/i, γ_yθ/i).
fn strain_block(q: &QPoint, k: usize, n: f64) -> [[f64; 3]; 6] {
    let (nk, dr, dy) = (q.n[k], q.dr[k], q.dy[k]);
    let nr = nk / q.r;
    [
        [dr, 0.0, 0.0],
        [0.0, dy, 0.0],
        [nr, 0.0, -n * nr],
        [dy, dr, 0.0],
        [n * nr, 0.0, dr - nr],
        [0.0, n * nr, dy],
    ]
}

fn elasticity(m: &Material) -> [[f64; 6]; 6] {
    let (l, mu) = m.lame();
    let mut d = [[0.0; 6]; 6];
    for i in 0..3 {
        for j in 0..3 {
            d[i][j] = if i == j { l + 2.0 * mu } else { l };
        }
        d[i + 3][i + 3] = mu;
    }
    d
}

/// Element matrices of one order: stiffness `K_n`, mass `M`, normal mass `M⊥` and Coriolis `G`,
/// over local dofs `3 k + c` (c = r, y, W).
pub struct ElementMatrices {
    /// Stiffness.
    pub k: DMatrix<f64>,
    /// Mass.
    pub m: DMatrix<f64>,
    /// Mass of the r and θ components.
    pub m_perp: DMatrix<f64>,
    /// Coriolis coupling (r–W).
    pub g: DMatrix<f64>,
}

/// Element matrices at the quadrature points `qs` for order `n`.
pub fn element_matrices(qs: &[QPoint], n: f64, mat: &Material) -> ElementMatrices {
    let nn = qs[0].n.len();
    let nd = 3 * nn;
    let d = elasticity(mat);
    let mut k = DMatrix::zeros(nd, nd);
    let mut m = DMatrix::zeros(nd, nd);
    let mut m_perp = DMatrix::zeros(nd, nd);
    let mut g = DMatrix::zeros(nd, nd);
    let mut b = vec![[[0.0; 3]; 6]; nn];
    for q in qs {
        let wr = q.weight * q.r;
        for a in 0..nn {
            b[a] = strain_block(q, a, n);
        }
        for a in 0..nn {
            // D B_a (6 × 3).
            let mut db = [[0.0; 3]; 6];
            for i in 0..6 {
                for c in 0..3 {
                    db[i][c] = (0..6).map(|j| d[i][j] * b[a][j][c]).sum();
                }
            }
            for bb in 0..nn {
                for c1 in 0..3 {
                    for c2 in 0..3 {
                        let v: f64 = (0..6).map(|i| b[bb][i][c1] * db[i][c2]).sum();
                        k[(3 * bb + c1, 3 * a + c2)] += wr * v;
                    }
                }
                let mm = mat.density * wr * q.n[a] * q.n[bb];
                for c in 0..3 {
                    m[(3 * bb + c, 3 * a + c)] += mm;
                }
                m_perp[(3 * bb, 3 * a)] += mm;
                m_perp[(3 * bb + 2, 3 * a + 2)] += mm;
                g[(3 * bb, 3 * a + 2)] += mm;
                g[(3 * bb + 2, 3 * a)] += mm;
            }
        }
    }
    ElementMatrices { k, m, m_perp, g }
}

/// Axisymmetric pre-stress `(σ_rr, σ_yy, σ_θθ, σ_ry)` at one quadrature point (Pa).
pub type Stress = [f64; 4];

/// Geometric (stress-stiffening) matrix of order n from the pre-stress at each quadrature point:
/// the second-order strain energy `½ ∫ σ⁰_ij (∂u_k/∂x_i)* (∂u_k/∂x_j) dV` with the displacement
/// gradient in physical cylindrical components.
pub fn geometric_matrix(qs: &[QPoint], n: f64, stress: &[Stress]) -> DMatrix<f64> {
    let nn = qs[0].n.len();
    let nd = 3 * nn;
    let mut kg = DMatrix::zeros(nd, nd);
    for (q, s) in qs.iter().zip(stress) {
        let wr = q.weight * q.r;
        // For each gradient row (component k = r, y, θ): operators a = ∂/∂r, b = ∂/∂y and
        // c = the θ-derivative column, each a vector over local dofs.
        let mut rows = vec![[vec![0.0; nd], vec![0.0; nd], vec![0.0; nd]]; 3];
        for a in 0..nn {
            let (nk, dr, dy) = (q.n[a], q.dr[a], q.dy[a]);
            let nr = nk / q.r;
            // Row r: G_rr = ∂U_r/∂r, G_ry = ∂U_r/∂y, G_rθ = i (n U_r − W)/r.
            rows[0][0][3 * a] = dr;
            rows[0][1][3 * a] = dy;
            rows[0][2][3 * a] = n * nr;
            rows[0][2][3 * a + 2] = -nr;
            // Row y: ∂U_y/∂r, ∂U_y/∂y, i n U_y / r.
            rows[1][0][3 * a + 1] = dr;
            rows[1][1][3 * a + 1] = dy;
            rows[1][2][3 * a + 1] = n * nr;
            // Row θ: i ∂W/∂r, i ∂W/∂y, (U_r − n W)/r.
            rows[2][0][3 * a + 2] = dr;
            rows[2][1][3 * a + 2] = dy;
            rows[2][2][3 * a] = nr;
            rows[2][2][3 * a + 2] = -n * nr;
        }
        for [ga, gb, gc] in &rows {
            for i in 0..nd {
                for j in 0..nd {
                    kg[(i, j)] += wr
                        * (s[0] * ga[i] * ga[j]
                            + s[1] * gb[i] * gb[j]
                            + s[2] * gc[i] * gc[j]
                            + s[3] * (ga[i] * gb[j] + gb[i] * ga[j]));
                }
            }
        }
    }
    kg
}

/// Stress at the quadrature points from an order-0 displacement `(U_r, U_y)` per node.
pub fn order0_stress(qs: &[QPoint], u: &[[f64; 2]], mat: &Material) -> Vec<Stress> {
    let (l, mu) = mat.lame();
    qs.iter()
        .map(|q| {
            let (mut err, mut eyy, mut ett, mut gry) = (0.0, 0.0, 0.0, 0.0);
            for (a, ua) in u.iter().enumerate() {
                err += q.dr[a] * ua[0];
                eyy += q.dy[a] * ua[1];
                ett += q.n[a] * ua[0] / q.r;
                gry += q.dy[a] * ua[0] + q.dr[a] * ua[1];
            }
            let tr = err + eyy + ett;
            [
                l * tr + 2.0 * mu * err,
                l * tr + 2.0 * mu * eyy,
                l * tr + 2.0 * mu * ett,
                mu * gry,
            ]
        })
        .collect()
}

/// Quadrature points of every element (cached: the geometry is the same for all orders).
pub fn all_points(mesh: &Mesh) -> Vec<Vec<QPoint>> {
    mesh.elements
        .iter()
        .map(|e| points(e, &mesh.nodes))
        .collect()
}
