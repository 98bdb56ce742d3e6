//! The modally reduced rotating wheelset: per circumferential order, the non-rotating modes of
//! `(K_n, M)` up to a cut-off, with the Coriolis, centrifugal and pre-stress matrices projected
//! on them, and the residual (quasi-static) flexibility of the truncated modes at the contacts.
//!
//! Response to a force fixed in space (Section II.A). The body spins with angular velocity
//! `Ω e_y`, so a material point at body angle θ_b is at space angle `θ_b − Ωt`; a force
//! `P e^{iωt}` fixed at space angle θ_c is seen in the body at `θ_c + Ωt`, and its order-n
//! component acts at the body frequency `ω_b = ω − nΩ`. Order n responds with
//! `U_n = (1/2π) A_n(ω_b)⁻¹ b e^{−inθ_c}` (b the nodal load), and at a point fixed in space the
//! response `Σ_n U_n e^{in θ}` is harmonic at ω: the receptance of the rotating wheelset is
//! `α(ω) = (1/2π) Σ_n H_n(ω − nΩ)` with `H_n` the order-n transfer at the contact dofs.

use crate::axisym::{
    all_points, element_matrices, geometric_matrix, order0_stress, DofMap, Material, Stress,
};
use crate::eigen::{lowest_modes, EigenError, ShiftedSolver, SparseSym};
use crate::mesh::{Mesh, MeshError};
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64 as C64;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use thiserror::Error;

/// Loss factors per circumferential order (Section III.A).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LossFactors {
    /// Order 0.
    pub order0: f64,
    /// Orders ±1.
    pub order1: f64,
    /// Other orders.
    pub other: f64,
}

impl LossFactors {
    /// η of order n.
    pub fn of(&self, n: u32) -> f64 {
        match n {
            0 => self.order0,
            1 => self.order1,
            _ => self.other,
        }
    }
}

/// A body of revolution ready for the FE model.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Body {
    /// Mesh of the half cross-section.
    pub mesh: Mesh,
    /// Material.
    pub material: Material,
    /// Force/response points (node indices): for a wheelset `[right, left]` contact.
    pub contacts: Vec<usize>,
    /// Clamped nodes (all three components zero, every order); empty for a free wheelset.
    pub clamped: Vec<usize>,
}

/// How many orders to keep.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum MaxOrder {
    /// Orders 0..=n.
    Fixed(u32),
    /// Up to and including the first order whose lowest mode is above `factor × f_max`.
    Auto {
        /// Margin over the highest frequency of interest.
        factor: f64,
    },
}

/// Options of the reduction.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Reduction {
    /// Highest frequency of interest f_max (Hz).
    pub f_max_hz: f64,
    /// Modes are kept up to `mode_cutoff_factor × f_max`; the rest enter as residual flexibility.
    pub mode_cutoff_factor: f64,
    /// Number of orders.
    pub max_order: MaxOrder,
    /// Highest spin Ω the model will be used at (rad/s): with [`MaxOrder::Auto`], an order is
    /// the last when its lowest mode, lowered by `nΩ` in the contact-fixed frame, is still above
    /// `factor × f_max`.
    pub max_spin: f64,
    /// Centrifugal pre-stress stiffening (with the centrifugal softening always present).
    pub prestress: bool,
    /// Add the residual (quasi-static) flexibility of the truncated modes at the contacts. For a
    /// point force this is mostly the local compliance under the load, which grows without bound
    /// as the mesh is refined (the displacement under a point force is singular) and which the
    /// Hertzian contact spring already represents; off by default in the study, as in TWINS.
    pub residual_flexibility: bool,
    /// Loss factors.
    pub loss: LossFactors,
}

/// Errors of the FE model.
#[derive(Debug, Error)]
pub enum ModelError {
    /// The mesh is invalid.
    #[error(transparent)]
    Mesh(#[from] MeshError),
    /// The eigen-solution failed.
    #[error("order {order}: {source}")]
    Eigen {
        /// Order.
        order: u32,
        /// Cause.
        source: EigenError,
    },
    /// A contact node is on the axis or missing.
    #[error("contact node {0} is not a valid node off the axis")]
    Contact(usize),
    /// The modal dynamic stiffness of an order cannot be solved (an undamped resonance hit
    /// exactly).
    #[error("order {order}: the modal dynamic stiffness is singular at body frequency {omega_b} rad/s (an undamped resonance; give the order a loss factor)")]
    Singular {
        /// Signed order.
        order: i32,
        /// Body frequency ω_b (rad/s).
        omega_b: f64,
    },
    /// Auto order selection did not terminate.
    #[error("no circumferential order up to {0} has its lowest mode above the cut-off; set an explicit max_order")]
    Orders(u32),
}

/// The reduced model of one order n ≥ 0 (order −n follows by the sign of G).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct OrderModel {
    /// n.
    pub order: u32,
    /// Loss factor η_n.
    pub loss_factor: f64,
    /// Non-rotating eigenvalues λ_i = ω_i² (ascending).
    pub lambda: Vec<f64>,
    /// Lowest eigenvalue of the order (also when it is above the cut-off).
    pub lowest_lambda: f64,
    /// Projected Coriolis matrix Φᵀ G Φ.
    pub g: DMatrix<f64>,
    /// Projected normal mass Φᵀ M⊥ Φ.
    pub m_perp: DMatrix<f64>,
    /// Projected geometric stiffness per unit Ω² (zero without pre-stress).
    pub k_sigma: DMatrix<f64>,
    /// Radial modal displacement at each contact: `m × contacts`.
    pub contact: DMatrix<f64>,
    /// Residual flexibility of the truncated modes at the contacts, `Σ φφᵀ/(λ − σ)` (m/N,
    /// without 2π).
    pub residual: DMatrix<f64>,
    /// Its first-order frequency correction `Σ φφᵀ/(λ − σ)²`: the truncated modes contribute
    /// `R₀ + (ω_b² − σ) R₁` (a Taylor expansion of `1/(λ − ω_b²)` about the shift).
    pub residual_mass: DMatrix<f64>,
    /// The shift σ of the eigen-solution (rad²/s²).
    pub shift: f64,
    /// Outward normal modal displacement at the boundary nodes: `boundary × m`.
    pub boundary_normal: DMatrix<f64>,
    /// Modal displacement components (u_r, u_y) at the boundary nodes: `2·boundary × m`, rows
    /// `2i` and `2i + 1` (for surfaces whose own normal differs from the node-averaged one, at
    /// corners).
    pub boundary_disp: DMatrix<f64>,
    /// Kinetic-energy fractions of each mode in (r, y, θ).
    pub energy_fractions: Vec<[f64; 3]>,
}

impl OrderModel {
    /// The modal load `Φ_cᵀ w / 2π` of radial forces `weights` (N) at the contacts.
    pub fn modal_load(&self, weights: &[f64]) -> DVector<C64> {
        DVector::<C64>::from_iterator(
            self.lambda.len(),
            (0..self.lambda.len()).map(|j| {
                C64::new(
                    (0..weights.len())
                        .map(|c| self.contact[(j, c)] * weights[c])
                        .sum::<f64>()
                        / (2.0 * PI),
                    0.0,
                )
            }),
        )
    }

    /// The response to `weights` from its modal coordinates q at body frequency `ω_b`: the
    /// contacts' displacement, modal part plus the truncated modes' residual flexibility
    /// `R₀/(1 + iη) + (ω_b² − σ) R₁/(1 + iη)²`.
    pub fn response(&self, q: DVector<C64>, weights: &[f64], omega_b: f64) -> OrderResponse {
        let m = self.lambda.len();
        let contact = (0..weights.len())
            .map(|c| {
                let modal: C64 = (0..m).map(|j| q[j] * self.contact[(j, c)]).sum();
                modal + self.residual_contact(c, weights, omega_b)
            })
            .collect();
        OrderResponse { q, contact }
    }

    /// The truncated modes' share of contact c's displacement under `weights` at `ω_b`:
    /// `(R₀ w/(1 + iη) + (ω_b² − σ) R₁ w/(1 + iη)²)_c / 2π`.
    pub fn residual_contact(&self, c: usize, weights: &[f64], omega_b: f64) -> C64 {
        let s = if omega_b >= 0.0 { 1.0 } else { -1.0 };
        let damp = C64::new(1.0, self.loss_factor * s);
        let (r0, r1) = (0..weights.len()).fold((0.0, 0.0), |(a, b), d| {
            (
                a + self.residual[(c, d)] * weights[d],
                b + self.residual_mass[(c, d)] * weights[d],
            )
        });
        (r0 / damp + (omega_b * omega_b - self.shift) * r1 / (damp * damp)) / (2.0 * PI)
    }
}

/// A boundary node of the cross-section with its outward normal in the (r, y) plane.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
pub struct BoundaryNode {
    /// Node index.
    pub node: usize,
    /// Radius (m).
    pub r: f64,
    /// Axial position (m).
    pub y: f64,
    /// Outward normal, r component.
    pub nr: f64,
    /// Outward normal, y component.
    pub ny: f64,
}

/// The reduced wheelset, all orders.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct WheelsetModel {
    /// Orders 0..=n_max.
    pub orders: Vec<OrderModel>,
    /// Total mass (kg).
    pub mass: f64,
    /// Contact points (r, y).
    pub contacts: Vec<[f64; 2]>,
    /// Boundary nodes (counter-clockwise chains around the section, axis excluded).
    pub boundary: Vec<BoundaryNode>,
    /// Mode cut-off (Hz).
    pub mode_cutoff_hz: f64,
    /// Whether the pre-stress is included.
    pub prestress: bool,
}

/// Assemble `K_n` and `M` of an order as sparse matrices.
fn assemble(
    body: &Body,
    qs: &[Vec<crate::shape::QPoint>],
    dofs: &DofMap,
    n: u32,
) -> (SparseSym, SparseSym) {
    let mut tk = vec![];
    let mut tm = vec![];
    for (el, q) in body.mesh.elements.iter().zip(qs) {
        let em = element_matrices(q, n as f64, &body.material);
        let map = dofs.element(&el.nodes);
        for (a, ma) in map.iter().enumerate() {
            let Some((ga, sa)) = ma else { continue };
            for (b, mb) in map.iter().enumerate() {
                let Some((gb, sb)) = mb else { continue };
                let s = sa * sb;
                if em.k[(a, b)] != 0.0 {
                    tk.push((*ga, *gb, s * em.k[(a, b)]));
                }
                if em.m[(a, b)] != 0.0 {
                    tm.push((*ga, *gb, s * em.m[(a, b)]));
                }
            }
        }
    }
    (
        SparseSym::from_triplets(dofs.count, tk),
        SparseSym::from_triplets(dofs.count, tm),
    )
}

/// Centrifugal pre-stress per unit Ω² at every quadrature point: the static order-0 response to
/// the body force `ρ Ω² r e_r` (Pa per (rad/s)²).
pub fn centrifugal_prestress(body: &Body) -> Result<Vec<Vec<Stress>>, ModelError> {
    let qs = all_points(&body.mesh);
    let full = DofMap::new(&body.mesh, 0, &body.clamped);
    // Keep only U_r, U_y (W decouples at n = 0); pin one U_y if the body is free.
    let mut map = vec![None; full.map.len()];
    let mut count = 0;
    let mut pinned = !body.clamped.is_empty();
    for (i, m) in full.map.iter().enumerate() {
        if i % 3 == 2 || m.is_none() {
            continue;
        }
        if i % 3 == 1 && !pinned {
            pinned = true;
            continue;
        }
        map[i] = Some((count, 1.0));
        count += 1;
    }
    let dofs = DofMap { map, count };
    let (k, m) = assemble(body, &qs, &dofs, 0);
    let mut f = vec![0.0; count];
    for (el, q) in body.mesh.elements.iter().zip(&qs) {
        for p in q {
            for (a, &node) in el.nodes.iter().enumerate() {
                if let Some((g, s)) = dofs.map[3 * node] {
                    f[g] += s * body.material.density * p.r * p.n[a] * p.r * p.weight;
                }
            }
        }
    }
    let solver = ShiftedSolver::new(&k, &m, 0.0).map_err(|e| ModelError::Eigen {
        order: 0,
        source: e,
    })?;
    solver.solve(&mut f);
    let nodal =
        |node: usize| [0, 1].map(|c| dofs.map[3 * node + c].map(|(g, s)| s * f[g]).unwrap_or(0.0));
    Ok(body
        .mesh
        .elements
        .iter()
        .zip(&qs)
        .map(|(el, q)| {
            let u: Vec<[f64; 2]> = el.nodes.iter().map(|&n| nodal(n)).collect();
            order0_stress(q, &u, &body.material)
        })
        .collect())
}

/// Outward normals at boundary nodes (averaged over the adjacent edges).
pub fn boundary_nodes(mesh: &Mesh) -> Vec<BoundaryNode> {
    let edges = mesh.boundary_edges();
    let mut acc: std::collections::BTreeMap<usize, [f64; 2]> = Default::default();
    for e in &edges {
        let (a, b) = (mesh.nodes[e[0]], mesh.nodes[e[2]]);
        // Counter-clockwise boundary in (r, y): the outward normal is (dy, −dr) rotated.
        let (dr, dy) = (b[0] - a[0], b[1] - a[1]);
        let len = (dr * dr + dy * dy).sqrt();
        let nrm = [dy / len, -dr / len];
        for &k in e {
            let v = acc.entry(k).or_insert([0.0, 0.0]);
            v[0] += nrm[0];
            v[1] += nrm[1];
        }
    }
    acc.into_iter()
        .map(|(k, v)| {
            let l = (v[0] * v[0] + v[1] * v[1]).sqrt().max(1e-300);
            BoundaryNode {
                node: k,
                r: mesh.nodes[k][0],
                y: mesh.nodes[k][1],
                nr: v[0] / l,
                ny: v[1] / l,
            }
        })
        .collect()
}

/// Build the reduced model of one order.
fn build_order(
    body: &Body,
    qs: &[Vec<crate::shape::QPoint>],
    stress: Option<&[Vec<Stress>]>,
    boundary: &[BoundaryNode],
    n: u32,
    opts: &Reduction,
) -> Result<OrderModel, ModelError> {
    let err = |source| ModelError::Eigen { order: n, source };
    let dofs = DofMap::new(&body.mesh, n, &body.clamped);
    let (k, m) = assemble(body, qs, &dofs, n);
    let f_cut = opts.mode_cutoff_factor * opts.f_max_hz;
    let lambda_cut = (2.0 * PI * f_cut).powi(2);
    let sigma = -(2.0 * PI * 10.0f64).powi(2);
    let solver = ShiftedSolver::new(&k, &m, sigma).map_err(err)?;
    let modes = lowest_modes(&k, &m, &solver, lambda_cut, 1).map_err(err)?;
    let lowest_lambda = modes.values[0];
    let kept: Vec<usize> = (0..modes.values.len())
        .filter(|&i| modes.values[i] <= lambda_cut)
        .collect();
    let mm = kept.len();
    // Nodal value of mode j, component c of node k.
    let nodal = |j: usize, node: usize, c: usize| -> f64 {
        dofs.map[3 * node + c]
            .map(|(g, s)| s * modes.vectors[kept[j]][g])
            .unwrap_or(0.0)
    };
    let mut g = DMatrix::zeros(mm, mm);
    let mut m_perp = DMatrix::zeros(mm, mm);
    let mut k_sigma = DMatrix::zeros(mm, mm);
    let mut energy = vec![[0.0; 3]; mm];
    for (e, (el, q)) in body.mesh.elements.iter().zip(qs).enumerate() {
        let em = element_matrices(q, n as f64, &body.material);
        let nd = 3 * el.nodes.len();
        let mut phi = DMatrix::zeros(nd, mm);
        for (a, &node) in el.nodes.iter().enumerate() {
            for c in 0..3 {
                for j in 0..mm {
                    phi[(3 * a + c, j)] = nodal(j, node, c);
                }
            }
        }
        let pt = phi.transpose();
        g += &pt * &em.g * &phi;
        m_perp += &pt * &em.m_perp * &phi;
        if let Some(s) = stress {
            let kg = geometric_matrix(q, n as f64, &s[e]);
            k_sigma += &pt * &kg * &phi;
        }
        for j in 0..mm {
            for c in 0..3 {
                let mut s = 0.0;
                for a in 0..el.nodes.len() {
                    for b in 0..el.nodes.len() {
                        s += phi[(3 * a + c, j)]
                            * em.m[(3 * a + c, 3 * b + c)]
                            * phi[(3 * b + c, j)];
                    }
                }
                energy[j][c] += s;
            }
        }
    }
    for e in energy.iter_mut() {
        let t: f64 = e.iter().sum();
        e.iter_mut().for_each(|x| *x /= t.max(1e-300));
    }
    let nc = body.contacts.len();
    let mut contact = DMatrix::zeros(mm, nc);
    for (c, &node) in body.contacts.iter().enumerate() {
        for j in 0..mm {
            contact[(j, c)] = nodal(j, node, 0);
        }
    }
    // Residual flexibility. x_j = (K − σM)⁻¹ e_j holds every mode; its truncated part x̃_j is
    // left after M-orthogonal projection off the kept modes (done on the vector: the rigid modes
    // dominate x by (λ/σ) and would swamp a subtraction of scalars). Then
    // R₀ = e_iᵀ x̃_j = Σ_trunc φφᵀ/(λ − σ) and R₁ = x̃_iᵀ M x̃_j = Σ_trunc φφᵀ/(λ − σ)².
    let mut xs = vec![];
    for &nj in body.contacts.iter().filter(|_| opts.residual_flexibility) {
        let Some((gj, sj)) = dofs.map[3 * nj] else {
            return Err(ModelError::Contact(nj));
        };
        let mut x = vec![0.0; dofs.count];
        x[gj] = sj;
        solver.solve(&mut x);
        let mut mx = vec![0.0; dofs.count];
        for _ in 0..2 {
            m.mul(&x, &mut mx);
            for &k in &kept {
                let phi = &modes.vectors[k];
                let c: f64 = phi.iter().zip(&mx).map(|(a, b)| a * b).sum();
                for (xv, pv) in x.iter_mut().zip(phi) {
                    *xv -= c * pv;
                }
            }
        }
        xs.push(x);
    }
    let mut residual = DMatrix::zeros(nc, nc);
    let mut residual_mass = DMatrix::zeros(nc, nc);
    if !opts.residual_flexibility {
        for (c, &n) in body.contacts.iter().enumerate() {
            if dofs.map[3 * n].is_none() {
                return Err(ModelError::Contact(body.contacts[c]));
            }
        }
    }
    for (cj, xj) in xs.iter().enumerate() {
        for (ci, (&ni, xi)) in body.contacts.iter().zip(&xs).enumerate() {
            let Some((gi, si)) = dofs.map[3 * ni] else {
                return Err(ModelError::Contact(ni));
            };
            residual[(ci, cj)] = si * xj[gi];
            residual_mass[(ci, cj)] = m.form(xi, xj);
        }
    }
    // Symmetrise (equal up to round-off).
    residual = 0.5 * (&residual + residual.transpose());
    residual_mass = 0.5 * (&residual_mass + residual_mass.transpose());
    let mut boundary_normal = DMatrix::zeros(boundary.len(), mm);
    let mut boundary_disp = DMatrix::zeros(2 * boundary.len(), mm);
    for (i, bn) in boundary.iter().enumerate() {
        for j in 0..mm {
            let (ur, uy) = (nodal(j, bn.node, 0), nodal(j, bn.node, 1));
            boundary_normal[(i, j)] = bn.nr * ur + bn.ny * uy;
            boundary_disp[(2 * i, j)] = ur;
            boundary_disp[(2 * i + 1, j)] = uy;
        }
    }
    Ok(OrderModel {
        order: n,
        loss_factor: opts.loss.of(n),
        lambda: kept.iter().map(|&i| modes.values[i].max(0.0)).collect(),
        lowest_lambda: lowest_lambda.max(0.0),
        g,
        m_perp,
        k_sigma,
        contact,
        residual,
        residual_mass,
        shift: sigma,
        boundary_normal,
        boundary_disp,
        energy_fractions: energy,
    })
}

/// Build the reduced model: pre-stress, then the orders in parallel.
pub fn build(body: &Body, opts: &Reduction) -> Result<WheelsetModel, ModelError> {
    build_with_progress(body, opts, &|| {})
}

/// [`build`], calling `order_done` after each order.
pub fn build_with_progress(
    body: &Body,
    opts: &Reduction,
    order_done: &(dyn Fn() + Sync),
) -> Result<WheelsetModel, ModelError> {
    let mut body = body.clone();
    body.mesh.validate()?;
    for &c in &body.contacts {
        if c >= body.mesh.nodes.len() || body.mesh.nodes[c][0] < crate::axisym::AXIS_TOL {
            return Err(ModelError::Contact(c));
        }
    }
    let qs = all_points(&body.mesh);
    let stress = if opts.prestress {
        Some(centrifugal_prestress(&body)?)
    } else {
        None
    };
    let boundary = boundary_nodes(&body.mesh);
    let f_limit = |o: &OrderModel, factor: f64| {
        (o.lowest_lambda.sqrt() - o.order as f64 * opts.max_spin) / (2.0 * PI)
            > factor * opts.f_max_hz
    };
    let mut orders: Vec<OrderModel> = vec![];
    match opts.max_order {
        MaxOrder::Fixed(nmax) => {
            orders = (0..=nmax)
                .into_par_iter()
                .map(|n| {
                    let o = build_order(&body, &qs, stress.as_deref(), &boundary, n, opts);
                    order_done();
                    o
                })
                .collect::<Result<_, _>>()?;
        }
        MaxOrder::Auto { factor } => {
            const CHUNK: u32 = 4;
            const LIMIT: u32 = 64;
            let mut start = 0;
            'outer: loop {
                let chunk: Vec<OrderModel> = (start..start + CHUNK)
                    .into_par_iter()
                    .map(|n| {
                        let o = build_order(&body, &qs, stress.as_deref(), &boundary, n, opts);
                        order_done();
                        o
                    })
                    .collect::<Result<_, _>>()?;
                for o in chunk {
                    // Orders 0 and 1 hold the rigid-body modes: never the last.
                    let done = o.order >= 2 && f_limit(&o, factor);
                    orders.push(o);
                    if done {
                        break 'outer;
                    }
                }
                start += CHUNK;
                if start > LIMIT {
                    return Err(ModelError::Orders(LIMIT));
                }
            }
        }
    }
    Ok(WheelsetModel {
        orders,
        mass: body.material.density * body.mesh.volume(),
        contacts: body.contacts.iter().map(|&c| body.mesh.nodes[c]).collect(),
        boundary,
        mode_cutoff_hz: opts.mode_cutoff_factor * opts.f_max_hz,
        prestress: opts.prestress,
    })
}

/// Response of one order.
pub struct OrderResponse {
    /// Modal coordinates q (the order-n amplitude is `Φ q`, including the 1/2π).
    pub q: DVector<C64>,
    /// Radial displacement at each contact, residual flexibility included (m).
    pub contact: Vec<C64>,
}

impl WheelsetModel {
    /// Highest order n_max.
    pub fn max_order(&self) -> u32 {
        self.orders.last().map(|o| o.order).unwrap_or(0)
    }

    /// The rotating-frame dynamic stiffness of order `n` (signed) in modal coordinates at body
    /// frequency `ω_b`, spin `Ω` (rad/s).
    pub fn modal_dynamic_stiffness(&self, n: i32, omega_b: f64, spin: f64) -> DMatrix<C64> {
        let o = &self.orders[n.unsigned_abs() as usize];
        let sg = if n < 0 { -1.0 } else { 1.0 };
        let s = if omega_b > 0.0 {
            1.0
        } else if omega_b < 0.0 {
            -1.0
        } else {
            0.0
        };
        let m = o.lambda.len();
        let mut a = DMatrix::<C64>::zeros(m, m);
        for i in 0..m {
            for j in 0..m {
                let v = -2.0 * omega_b * spin * sg * o.g[(i, j)] - spin * spin * o.m_perp[(i, j)]
                    + spin * spin * o.k_sigma[(i, j)];
                a[(i, j)] = C64::new(v, 0.0);
            }
            a[(i, i)] += C64::new(
                o.lambda[i] - omega_b * omega_b,
                o.lambda[i] * o.loss_factor * s,
            );
        }
        a
    }

    /// Order-n response (n signed) at body frequency `ω_b` to radial forces `weights` (N) at the
    /// contacts, fixed in space at the same angle θ_c (the phase `e^{−inθ_c}` is left out).
    pub fn order_response(
        &self,
        n: i32,
        omega_b: f64,
        spin: f64,
        weights: &[f64],
    ) -> Result<OrderResponse, ModelError> {
        let mut r = self.order_responses(n, omega_b, spin, &[weights])?;
        Ok(r.pop().expect("one load case in, one response out"))
    }

    /// [`Self::order_response`] for several load cases at once: the modal dynamic stiffness is
    /// factorised once (its LU is most of the cost when the wheelset spins) and solved for each.
    pub fn order_responses(
        &self,
        n: i32,
        omega_b: f64,
        spin: f64,
        loads: &[&[f64]],
    ) -> Result<Vec<OrderResponse>, ModelError> {
        let o = &self.orders[n.unsigned_abs() as usize];
        let m = o.lambda.len();
        let singular = || ModelError::Singular { order: n, omega_b };
        let qs: Vec<DVector<C64>> = if spin == 0.0 {
            let a = self.modal_dynamic_stiffness(n, omega_b, 0.0);
            if (0..m).any(|j| a[(j, j)] == C64::new(0.0, 0.0)) {
                return Err(singular());
            }
            loads
                .iter()
                .map(|w| {
                    let b = o.modal_load(w);
                    DVector::from_iterator(m, (0..m).map(|j| b[j] / a[(j, j)]))
                })
                .collect()
        } else if m == 0 {
            loads.iter().map(|_| DVector::zeros(0)).collect()
        } else {
            let lu = self.modal_dynamic_stiffness(n, omega_b, spin).lu();
            loads
                .iter()
                .map(|w| lu.solve(&o.modal_load(w)).ok_or_else(singular))
                .collect::<Result<_, _>>()?
        };
        Ok(loads
            .iter()
            .zip(qs)
            .map(|(weights, q)| o.response(q, weights, omega_b))
            .collect())
    }

    /// Receptance matrix `α_ij(ω)` (m/N) between the contacts in the contact-fixed frame, with
    /// the wheelset spinning at `Ω` (rad/s): `α = (1/2π) Σ_{n=−N}^{N} H_n(ω − nΩ)`.
    pub fn receptance(&self, omega: f64, spin: f64) -> Result<DMatrix<C64>, ModelError> {
        let nc = self.contacts.len();
        let mut out = DMatrix::<C64>::zeros(nc, nc);
        let nmax = self.max_order() as i32;
        let units: Vec<Vec<f64>> = (0..nc)
            .map(|j| (0..nc).map(|i| if i == j { 1.0 } else { 0.0 }).collect())
            .collect();
        let loads: Vec<&[f64]> = units.iter().map(Vec::as_slice).collect();
        for n in -nmax..=nmax {
            if spin == 0.0 && n < 0 {
                continue;
            }
            let mult = if spin == 0.0 && n > 0 { 2.0 } else { 1.0 };
            let rs = self.order_responses(n, omega - n as f64 * spin, spin, &loads)?;
            for (j, r) in rs.iter().enumerate() {
                for i in 0..nc {
                    out[(i, j)] += mult * r.contact[i];
                }
            }
        }
        Ok(out)
    }

    /// Natural frequencies (rad/s, positive) of order n (signed) in the rotating frame at spin
    /// Ω, from the undamped gyroscopic problem `[Λ − Ω²M⊥ + Ω²K_σ − ω² I − 2ωΩG] x = 0`.
    pub fn rotating_frequencies(&self, n: i32, spin: f64) -> Vec<f64> {
        self.rotating_roots(n, spin)
            .into_iter()
            .filter(|w| *w > 0.0)
            .collect()
    }

    /// All real roots ω_b (rad/s, both signs, ascending) of the undamped rotating-frame problem of
    /// order n; a root at body frequency ω_b is seen in the contact-fixed frame at `ω_b + nΩ`.
    pub fn rotating_roots(&self, n: i32, spin: f64) -> Vec<f64> {
        let o = &self.orders[n.unsigned_abs() as usize];
        let scale = o.lambda.last().copied().unwrap_or(1.0).sqrt().max(1.0);
        let mut w: Vec<f64> = self
            .rotating_eigenvalues(n, spin)
            .iter()
            .filter(|z| z.im.abs() <= 1e-6 * scale)
            .map(|z| z.re)
            .collect();
        w.sort_by(f64::total_cmp);
        w
    }

    /// Every eigenvalue ω of the undamped rotating-frame problem of order n (signed), complex as
    /// the state-space Schur form gives them: real for a stable body, up to rounding, which can
    /// pair two nearly equal real roots into a complex pair of small imaginary part.
    pub fn rotating_eigenvalues(&self, n: i32, spin: f64) -> Vec<C64> {
        let o = &self.orders[n.unsigned_abs() as usize];
        let sg = if n < 0 { -1.0 } else { 1.0 };
        let m = o.lambda.len();
        if m == 0 {
            return vec![];
        }
        // ω [x; ωx] = [[0, I], [K̃, −2ΩG]] [x; ωx].
        let mut a = DMatrix::<f64>::zeros(2 * m, 2 * m);
        for i in 0..m {
            a[(i, m + i)] = 1.0;
            for j in 0..m {
                a[(m + i, j)] = spin * spin * (o.k_sigma[(i, j)] - o.m_perp[(i, j)])
                    + if i == j { o.lambda[i] } else { 0.0 };
                a[(m + i, m + j)] = -2.0 * spin * sg * o.g[(i, j)];
            }
        }
        let Some(schur) = nalgebra::linalg::Schur::try_new(a, 1e-14, 100_000) else {
            return vec![];
        };
        schur
            .complex_eigenvalues()
            .iter()
            .map(|z| C64::new(z.re, z.im))
            .collect()
    }

    /// Outward normal velocity of order n (signed) on the boundary nodes, in the contact-fixed
    /// frame at frequency ω, for radial forces `weights` at the contacts: the field at space
    /// angle θ is `Σ_n v_n e^{in(θ − θ_c)} e^{iωt}` with `v_n = iω Φ_b q_n(ω − nΩ)` (m/s per N).
    /// Residual flexibility is not included (it is quasi-static and radiates little).
    pub fn surface_normal_velocity(
        &self,
        n: i32,
        omega: f64,
        spin: f64,
        weights: &[f64],
    ) -> Result<Vec<C64>, ModelError> {
        let o = &self.orders[n.unsigned_abs() as usize];
        let r = self.order_response(n, omega - n as f64 * spin, spin, weights)?;
        let iw = C64::new(0.0, omega);
        Ok((0..self.boundary.len())
            .map(|b| {
                let s: C64 = (0..o.lambda.len())
                    .map(|j| r.q[j] * o.boundary_normal[(b, j)])
                    .sum();
                iw * s
            })
            .collect())
    }

    /// Rigid-body count below 1 Hz per order (diagnostic).
    pub fn rigid_modes(&self, n: u32) -> usize {
        self.orders[n as usize]
            .lambda
            .iter()
            .filter(|l| l.sqrt() < 2.0 * PI)
            .count()
    }
}

/// Receptance matrix between the contacts of the non-rotating body by a direct sparse solve of
/// the full FE system of every order (no modal truncation): the reference for the truncation
/// error of [`WheelsetModel::receptance`]. Orders 0..=n_max as in `opts` (a fixed count).
pub fn direct_receptance(
    body: &Body,
    opts: &Reduction,
    omega: f64,
) -> Result<DMatrix<C64>, ModelError> {
    use faer::linalg::solvers::Solve;
    use faer::sparse::{SparseColMat, Triplet};
    let mut body = body.clone();
    body.mesh.validate()?;
    let qs = all_points(&body.mesh);
    let nmax = match opts.max_order {
        MaxOrder::Fixed(n) => n,
        MaxOrder::Auto { .. } => return Err(ModelError::Orders(0)),
    };
    let nc = body.contacts.len();
    let mut out = DMatrix::<C64>::zeros(nc, nc);
    for n in 0..=nmax {
        let dofs = DofMap::new(&body.mesh, n, &body.clamped);
        let (k, m) = assemble(&body, &qs, &dofs, n);
        let eta = opts.loss.of(n);
        let mut t = vec![];
        for (a, s) in [
            (&k, C64::new(1.0, eta)),
            (&m, C64::new(-omega * omega, 0.0)),
        ] {
            for (i, j, v) in a.entries() {
                t.push(Triplet::new(i, j, s * v));
            }
        }
        let a = SparseColMat::<usize, C64>::try_new_from_triplets(dofs.count, dofs.count, &t)
            .map_err(|e| ModelError::Eigen {
                order: n,
                source: EigenError::Factorization(format!("{e:?}")),
            })?;
        let lu = a.sp_lu().map_err(|e| ModelError::Eigen {
            order: n,
            source: EigenError::Factorization(format!("{e:?}")),
        })?;
        let mult = if n == 0 { 1.0 } else { 2.0 };
        for (j, &cj) in body.contacts.iter().enumerate() {
            let (gj, sj) = dofs.map[3 * cj].ok_or(ModelError::Contact(cj))?;
            let mut x = vec![C64::new(0.0, 0.0); dofs.count];
            x[gj] = C64::new(sj, 0.0);
            lu.solve_in_place(faer::MatMut::from_column_major_slice_mut(
                &mut x, dofs.count, 1,
            ));
            for (i, &ci) in body.contacts.iter().enumerate() {
                let (gi, si) = dofs.map[3 * ci].ok_or(ModelError::Contact(ci))?;
                out[(i, j)] += mult * si * x[gi] / (2.0 * PI);
            }
        }
    }
    Ok(out)
}
