//! Quadratic meshes of the half cross-section `r ≥ 0` of an axisymmetric body (Fig. 6).
//!
//! Coordinates are `(r, y)`: radius and axial position (m). Three quadratic element kinds, with
//! the node numbering of Gmsh: the 6-node triangle (corners, then mid-edge nodes 0–1, 1–2, 2–0),
//! the 8-node serendipity quadrilateral (corners, then mid-edges 0–1, 1–2, 2–3, 3–0) and the
//! 9-node Lagrange quadrilateral (the same plus the centre). Named node groups mark the contact
//! points (`contact_right`, `contact_left`) and, for validation models, clamped edges.

use std::collections::{BTreeMap, HashMap};
use thiserror::Error;

pub use crate::element::{Element, ElementKind};

/// A mesh of the half cross-section.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Mesh {
    /// Node coordinates `(r, y)` (m).
    pub nodes: Vec<[f64; 2]>,
    /// Elements.
    pub elements: Vec<Element>,
    /// Named node groups.
    pub groups: BTreeMap<String, Vec<usize>>,
}

/// What is wrong with a mesh.
#[derive(Debug, Error, PartialEq)]
pub enum MeshError {
    /// No elements.
    #[error("the mesh has no 2D elements")]
    Empty,
    /// A node index out of range.
    #[error("element {element} refers to node {node}, but the mesh has {count} nodes")]
    NodeIndex {
        /// Element index.
        element: usize,
        /// Offending node.
        node: usize,
        /// Node count.
        count: usize,
    },
    /// Coordinates must be finite and r ≥ 0.
    #[error("node {node} at (r, y) = ({r}, {y}) m: coordinates must be finite with r ≥ 0 (the half-plane containing the axis)")]
    Coordinates {
        /// Node index.
        node: usize,
        /// Radius.
        r: f64,
        /// Axial position.
        y: f64,
    },
    /// An element whose Jacobian changes sign or vanishes.
    #[error("element {element} is degenerate or tangled (its Jacobian changes sign); check the mid-side nodes")]
    Distorted {
        /// Element index.
        element: usize,
    },
    /// Elements that share no node with the rest: a loose body has rigid-body modes of its own
    /// (it is free to slide axially), so the model's solves are singular.
    #[error("the mesh is {bodies} disconnected bodies (their first elements: {first:?}); a wheelset is one body: join them by shared nodes, or mesh one of them")]
    Disconnected {
        /// Number of bodies.
        bodies: usize,
        /// The first element of each body.
        first: Vec<usize>,
    },
    /// A group names a missing node.
    #[error("node group `{group}` refers to node {node}, which is not in the mesh")]
    Group {
        /// Group name.
        group: String,
        /// Node.
        node: usize,
    },
}

impl Mesh {
    /// Check indices and coordinates, and orient every element counter-clockwise in `(r, y)`
    /// (a clockwise element from a file is renumbered, not rejected).
    pub fn validate(&mut self) -> Result<(), MeshError> {
        if self.elements.is_empty() {
            return Err(MeshError::Empty);
        }
        for (i, p) in self.nodes.iter().enumerate() {
            if !p[0].is_finite() || !p[1].is_finite() || p[0] < -1e-12 {
                return Err(MeshError::Coordinates {
                    node: i,
                    r: p[0],
                    y: p[1],
                });
            }
        }
        let count = self.nodes.len();
        for (e, el) in self.elements.iter_mut().enumerate() {
            if let Some(&node) = el.nodes.iter().find(|&&n| n >= count) {
                return Err(MeshError::NodeIndex {
                    element: e,
                    node,
                    count,
                });
            }
            let jac = crate::shape::jacobian_signs(el, &self.nodes);
            if jac.iter().all(|&j| j < 0.0) {
                reverse(el);
            } else if !jac.iter().all(|&j| j > 0.0) {
                return Err(MeshError::Distorted { element: e });
            }
            let jac = crate::shape::jacobian_signs(el, &self.nodes);
            if !jac.iter().all(|&j| j > 0.0) {
                return Err(MeshError::Distorted { element: e });
            }
        }
        let first = self.bodies();
        if first.len() > 1 {
            return Err(MeshError::Disconnected {
                bodies: first.len(),
                first,
            });
        }
        for (g, nodes) in &self.groups {
            if let Some(&node) = nodes.iter().find(|&&n| n >= count) {
                return Err(MeshError::Group {
                    group: g.clone(),
                    node,
                });
            }
        }
        Ok(())
    }

    /// The connected bodies (elements joined through shared nodes), each by its first element,
    /// in element order.
    pub fn bodies(&self) -> Vec<usize> {
        // Union-find over nodes: every element joins its nodes.
        let mut parent: Vec<usize> = (0..self.nodes.len()).collect();
        fn root(parent: &mut [usize], mut i: usize) -> usize {
            while parent[i] != i {
                parent[i] = parent[parent[i]];
                i = parent[i];
            }
            i
        }
        for el in &self.elements {
            let a = root(&mut parent, el.nodes[0]);
            for &n in &el.nodes[1..] {
                let b = root(&mut parent, n);
                parent[b] = a;
            }
        }
        let mut seen = std::collections::BTreeSet::new();
        let mut first = vec![];
        for (e, el) in self.elements.iter().enumerate() {
            if seen.insert(root(&mut parent, el.nodes[0])) {
                first.push(e);
            }
        }
        first
    }

    /// Area of the half cross-section (m²).
    pub fn area(&self) -> f64 {
        self.integrate(|_, _| 1.0)
    }

    /// Volume of the body of revolution (m³): `2π ∫ r dA`.
    pub fn volume(&self) -> f64 {
        2.0 * std::f64::consts::PI * self.integrate(|r, _| r)
    }

    /// `∫ g(r, y) dA` over the cross-section by the element quadrature.
    pub fn integrate(&self, g: impl Fn(f64, f64) -> f64) -> f64 {
        let mut s = 0.0;
        for el in &self.elements {
            for q in crate::shape::points(el, &self.nodes) {
                s += q.weight * g(q.r, q.y);
            }
        }
        s
    }

    /// The node nearest to `(r, y)` and its distance.
    pub fn nearest_node(&self, r: f64, y: f64) -> (usize, f64) {
        self.nodes
            .iter()
            .enumerate()
            .map(|(i, p)| (i, ((p[0] - r).powi(2) + (p[1] - y).powi(2)).sqrt()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .expect("a validated mesh has nodes")
    }

    /// Boundary edges (corner, mid, corner) not on the axis, counter-clockwise around the body.
    pub fn boundary_edges(&self) -> Vec<[usize; 3]> {
        let mut count: HashMap<(usize, usize), usize> = HashMap::new();
        for el in &self.elements {
            for e in el.kind.edges() {
                let (a, b) = (el.nodes[e[0]], el.nodes[e[2]]);
                *count.entry((a.min(b), a.max(b))).or_default() += 1;
            }
        }
        let mut out = vec![];
        for el in &self.elements {
            for e in el.kind.edges() {
                let (a, m, b) = (el.nodes[e[0]], el.nodes[e[1]], el.nodes[e[2]]);
                let on_axis = self.nodes[a][0].abs() < 1e-9 && self.nodes[b][0].abs() < 1e-9;
                if count[&(a.min(b), a.max(b))] == 1 && !on_axis {
                    out.push([a, m, b]);
                }
            }
        }
        out
    }
}

fn reverse(el: &mut Element) {
    let n = &el.nodes;
    el.nodes = match el.kind {
        ElementKind::Tri6 => vec![n[0], n[2], n[1], n[5], n[4], n[3]],
        ElementKind::Quad8 => vec![n[0], n[3], n[2], n[1], n[7], n[6], n[5], n[4]],
        ElementKind::Quad9 => vec![n[0], n[3], n[2], n[1], n[7], n[6], n[5], n[4], n[8]],
    };
}

/// A quadrilateral block of a multi-block structured mesh: four corner points (indices into the
/// point list, counter-clockwise in `(r, y)`) and a target element size.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Block {
    /// Corner point indices.
    pub corners: [usize; 4],
    /// Target element edge length (m).
    pub size: f64,
    /// Explicit subdivisions along corners 0→1 and 1→2 (overrides `size` for this block).
    pub counts: Option<[usize; 2]>,
}

/// Mesh a set of straight-edged quadrilateral blocks with 8-node elements. Blocks that share an
/// edge (the same two corner points) share its nodes; the subdivision of each edge is the largest
/// that any block in its chain of opposite edges asks for, so the mesh is conforming.
pub fn mesh_blocks(points: &[[f64; 2]], blocks: &[Block]) -> Mesh {
    // Union-find over block edges: edge k of a block is tied to edge k + 2.
    let key = |a: usize, b: usize| (a.min(b), a.max(b));
    let mut edge_ids: HashMap<(usize, usize), usize> = HashMap::new();
    for b in blocks {
        for k in 0..4 {
            let e = key(b.corners[k], b.corners[(k + 1) % 4]);
            let len = edge_ids.len();
            edge_ids.entry(e).or_insert(len);
        }
    }
    let mut parent: Vec<usize> = (0..edge_ids.len()).collect();
    fn find(p: &mut [usize], i: usize) -> usize {
        let mut i = i;
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    for b in blocks {
        for k in 0..2 {
            let e1 = edge_ids[&key(b.corners[k], b.corners[k + 1])];
            let e2 = edge_ids[&key(b.corners[k + 2], b.corners[(k + 3) % 4])];
            let (r1, r2) = (find(&mut parent, e1), find(&mut parent, e2));
            parent[r1] = r2;
        }
    }
    let dist = |a: usize, b: usize| {
        let (p, q) = (points[a], points[b]);
        ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt()
    };
    let mut class_count: HashMap<usize, usize> = HashMap::new();
    for b in blocks {
        for k in 0..4 {
            let (a, c) = (b.corners[k], b.corners[(k + 1) % 4]);
            let id = find(&mut parent, edge_ids[&key(a, c)]);
            let want = match b.counts {
                Some(n) => n[k % 2].max(1),
                None => (dist(a, c) / b.size - 1e-9).ceil().max(1.0) as usize,
            };
            let e = class_count.entry(id).or_insert(1);
            *e = (*e).max(want);
        }
    }
    let mut mesh = Mesh::default();
    let mut point_node: HashMap<usize, usize> = HashMap::new();
    let mut corner_node = |mesh: &mut Mesh, p: usize| -> usize {
        *point_node.entry(p).or_insert_with(|| {
            mesh.nodes.push(points[p]);
            mesh.nodes.len() - 1
        })
    };
    // Edge nodes, stored from the lower to the higher point index (2m − 1 interior nodes).
    let mut edge_nodes: HashMap<(usize, usize), Vec<usize>> = HashMap::new();
    for b in blocks {
        let m = [0, 1].map(|k| {
            let id = find(&mut parent, edge_ids[&key(b.corners[k], b.corners[k + 1])]);
            class_count[&id]
        });
        // Grid of (2 m0 + 1) × (2 m1 + 1) node slots: s along corners 0→1, t along 1→2.
        let (ns, nt) = (2 * m[0] + 1, 2 * m[1] + 1);
        let c = b.corners.map(|p| points[p]);
        let mut grid = vec![usize::MAX; ns * nt];
        let cn = b.corners.map(|p| corner_node(&mut mesh, p));
        grid[0] = cn[0];
        grid[ns - 1] = cn[1];
        grid[ns * nt - 1] = cn[2];
        grid[(nt - 1) * ns] = cn[3];
        // Edges: 0→1 (t = 0), 1→2 (s = 1), 3→2 (t = 1), 0→3 (s = 0); slot of node i along each.
        let slot = |side: usize, i: usize| match side {
            0 => i,
            1 => i * ns + ns - 1,
            2 => (nt - 1) * ns + i,
            _ => i * ns,
        };
        let sides = [(0usize, 1usize), (1, 2), (3, 2), (0, 3)];
        for (side, (a, z)) in sides.iter().enumerate() {
            let (pa, pz) = (b.corners[*a], b.corners[*z]);
            let count = if *a == 0 && *z == 1 || *a == 3 && *z == 2 {
                ns
            } else {
                nt
            };
            let k = key(pa, pz);
            let nodes = edge_nodes.entry(k).or_insert_with(|| {
                let (lo, hi) = (points[k.0], points[k.1]);
                (1..count - 1)
                    .map(|i| {
                        let t = i as f64 / (count - 1) as f64;
                        mesh.nodes
                            .push([lo[0] + t * (hi[0] - lo[0]), lo[1] + t * (hi[1] - lo[1])]);
                        mesh.nodes.len() - 1
                    })
                    .collect()
            });
            for i in 1..count - 1 {
                let idx = if pa < pz { i - 1 } else { count - 2 - i };
                grid[slot(side, i)] = nodes[idx];
            }
        }
        for j in 1..nt - 1 {
            for i in 1..ns - 1 {
                if i % 2 == 1 && j % 2 == 1 {
                    continue; // Quad8: no centre nodes
                }
                let (s, t) = (i as f64 / (ns - 1) as f64, j as f64 / (nt - 1) as f64);
                let p = [0, 1].map(|d| {
                    (1.0 - s) * (1.0 - t) * c[0][d]
                        + s * (1.0 - t) * c[1][d]
                        + s * t * c[2][d]
                        + (1.0 - s) * t * c[3][d]
                });
                mesh.nodes.push(p);
                grid[j * ns + i] = mesh.nodes.len() - 1;
            }
        }
        for j in 0..m[1] {
            for i in 0..m[0] {
                let g = |di: usize, dj: usize| grid[(2 * j + dj) * ns + 2 * i + di];
                mesh.elements.push(Element {
                    kind: ElementKind::Quad8,
                    nodes: vec![
                        g(0, 0),
                        g(2, 0),
                        g(2, 2),
                        g(0, 2),
                        g(1, 0),
                        g(2, 1),
                        g(1, 2),
                        g(0, 1),
                    ],
                });
            }
        }
    }
    mesh
}

/// Mesh a rectangle `[r0, r1] × [y0, y1]` with `nr × ny` 8-node elements (validation models).
pub fn rectangle(r: [f64; 2], y: [f64; 2], nr: usize, ny: usize) -> Mesh {
    let points = vec![[r[0], y[0]], [r[1], y[0]], [r[1], y[1]], [r[0], y[1]]];
    let blocks = [Block {
        corners: [0, 1, 2, 3],
        size: f64::INFINITY,
        counts: Some([nr, ny]),
    }];
    mesh_blocks(&points, &blocks)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `b` appended to `a` as a second body (its nodes renumbered after a's).
    fn two_bodies(a: &Mesh, b: &Mesh) -> Mesh {
        let mut m = a.clone();
        let off = m.nodes.len();
        m.nodes.extend(&b.nodes);
        m.elements.extend(b.elements.iter().map(|e| {
            let mut e = e.clone();
            e.nodes.iter_mut().for_each(|n| *n += off);
            e
        }));
        m
    }

    #[test]
    fn disconnected_bodies_are_named_and_refused() {
        let a = rectangle([0.1, 0.2], [0.0, 0.05], 2, 2);
        let b = rectangle([0.3, 0.4], [0.0, 0.05], 3, 1);
        assert_eq!(a.bodies(), vec![0]);
        let mut two = two_bodies(&a, &b);
        assert_eq!(two.bodies(), vec![0, a.elements.len()]);
        assert_eq!(
            two.validate(),
            Err(MeshError::Disconnected {
                bodies: 2,
                first: vec![0, 4]
            })
        );
        // Touching at one corner node is one body (joined through that node).
        let c = rectangle([0.2, 0.3], [0.05, 0.1], 1, 1);
        let mut touching = a.clone();
        let off = touching.nodes.len();
        touching.nodes.extend(&c.nodes);
        let corner = touching
            .nodes
            .iter()
            .position(|p| (p[0] - 0.2).abs() < 1e-12 && (p[1] - 0.05).abs() < 1e-12)
            .unwrap();
        let c_corner = c
            .nodes
            .iter()
            .position(|p| (p[0] - 0.2).abs() < 1e-12 && (p[1] - 0.05).abs() < 1e-12)
            .unwrap();
        touching.elements.extend(c.elements.iter().map(|e| {
            let mut e = e.clone();
            e.nodes
                .iter_mut()
                .for_each(|n| *n = if *n == c_corner { corner } else { *n + off });
            e
        }));
        assert_eq!(touching.bodies().len(), 1);
    }

    #[test]
    fn blocks_share_edges_and_cover_the_area() {
        // An L-shape of three blocks with different sizes.
        let p = vec![
            [0.0, 0.0],
            [0.1, 0.0],
            [0.1, 0.2],
            [0.0, 0.2],
            [0.3, 0.0],
            [0.3, 0.2],
            [0.1, 0.3],
            [0.0, 0.3],
        ];
        let blocks = vec![
            Block {
                corners: [0, 1, 2, 3],
                size: 0.05,
                counts: None,
            },
            Block {
                corners: [1, 4, 5, 2],
                size: 0.02,
                counts: None,
            },
            Block {
                corners: [3, 2, 6, 7],
                size: 0.05,
                counts: None,
            },
        ];
        let mut m = mesh_blocks(&p, &blocks);
        m.validate().unwrap();
        assert!((m.area() - (0.1 * 0.3 + 0.2 * 0.2)).abs() < 1e-14);
        // Conforming: every interior edge is shared by exactly two elements, so the boundary
        // length equals the perimeter of the L.
        let len: f64 = m
            .boundary_edges()
            .iter()
            .map(|e| {
                let (a, b) = (m.nodes[e[0]], m.nodes[e[2]]);
                ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
            })
            .sum();
        // Bottom 0.3, outer side 0.2, step 0.2 + 0.1, top 0.1; the axis (r = 0) is excluded.
        assert!((len - (0.3 + 0.2 + 0.2 + 0.1 + 0.1)).abs() < 1e-12, "{len}");
        // No duplicate nodes.
        for i in 0..m.nodes.len() {
            for j in 0..i {
                let d =
                    (m.nodes[i][0] - m.nodes[j][0]).abs() + (m.nodes[i][1] - m.nodes[j][1]).abs();
                assert!(d > 1e-12, "nodes {i} and {j} coincide");
            }
        }
    }

    #[test]
    fn clockwise_elements_are_reoriented_and_tangled_ones_rejected() {
        let mut m = rectangle([0.0, 1.0], [0.0, 1.0], 1, 1);
        let v0 = m.volume();
        reverse(&mut m.elements[0]);
        m.validate().unwrap();
        assert!((m.volume() - v0).abs() < 1e-14);
        // Pull a mid-side node across the element.
        let mid = m.elements[0].nodes[4];
        m.nodes[mid] = [0.5, 1.8];
        assert_eq!(m.validate(), Err(MeshError::Distorted { element: 0 }));
    }
}
