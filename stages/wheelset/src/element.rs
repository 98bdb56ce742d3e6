//! The quadratic elements of the cross-section meshes, with the node numbering of Gmsh: the
//! 6-node triangle (corners, then mid-edge nodes 0–1, 1–2, 2–0), the 8-node serendipity
//! quadrilateral (corners, then mid-edges 0–1, 1–2, 2–3, 3–0) and the 9-node Lagrange
//! quadrilateral (the same plus the centre). [`crate::shape`] holds their shape functions and
//! [`crate::mesh`] the meshes made of them.

/// Quadratic element kinds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum ElementKind {
    /// 6-node triangle.
    Tri6,
    /// 8-node serendipity quadrilateral.
    Quad8,
    /// 9-node Lagrange quadrilateral.
    Quad9,
}

impl ElementKind {
    /// Nodes per element.
    pub fn nodes(self) -> usize {
        match self {
            ElementKind::Tri6 => 6,
            ElementKind::Quad8 => 8,
            ElementKind::Quad9 => 9,
        }
    }
    /// Corner count.
    pub fn corners(self) -> usize {
        match self {
            ElementKind::Tri6 => 3,
            _ => 4,
        }
    }
    /// The three nodes (corner, mid, corner) of each edge, counter-clockwise.
    pub fn edges(self) -> Vec<[usize; 3]> {
        match self {
            ElementKind::Tri6 => vec![[0, 3, 1], [1, 4, 2], [2, 5, 0]],
            _ => vec![[0, 4, 1], [1, 5, 2], [2, 6, 3], [3, 7, 0]],
        }
    }
}

/// One element: its kind and node indices.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Element {
    /// Kind.
    pub kind: ElementKind,
    /// Node indices into [`crate::mesh::Mesh::nodes`].
    pub nodes: Vec<usize>,
}
