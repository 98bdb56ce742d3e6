//! Shape functions and quadrature of the quadratic elements.
//!
//! Quadrilaterals use 3 × 3 Gauss points (full integration of the quadratic serendipity and
//! Lagrange elements); triangles the 7-point degree-5 rule of Dunavant (1985). The weight of a
//! point is the area element `det J · w` (the factor `r` of the volume element is applied by the
//! caller).

use crate::element::{Element, ElementKind};

/// A quadrature point of an element with its shape functions and their `(r, y)` gradients.
#[derive(Clone, Debug)]
pub struct QPoint {
    /// Radius (m).
    pub r: f64,
    /// Axial coordinate (m).
    pub y: f64,
    /// Area weight `det J · w` (m²).
    pub weight: f64,
    /// Shape functions.
    pub n: Vec<f64>,
    /// ∂N/∂r.
    pub dr: Vec<f64>,
    /// ∂N/∂y.
    pub dy: Vec<f64>,
}

/// Natural coordinates of the corner and mid-side nodes of the quadrilaterals (Gmsh order).
pub const QUAD_NODES: [(f64, f64); 8] = [
    (-1.0, -1.0),
    (1.0, -1.0),
    (1.0, 1.0),
    (-1.0, 1.0),
    (0.0, -1.0),
    (1.0, 0.0),
    (0.0, 1.0),
    (-1.0, 0.0),
];

/// Shape functions and natural derivatives at `(ξ, η)`.
pub fn natural(kind: ElementKind, xi: f64, eta: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    match kind {
        ElementKind::Tri6 => {
            let (l1, l2, l3) = (1.0 - xi - eta, xi, eta);
            let n = vec![
                l1 * (2.0 * l1 - 1.0),
                l2 * (2.0 * l2 - 1.0),
                l3 * (2.0 * l3 - 1.0),
                4.0 * l1 * l2,
                4.0 * l2 * l3,
                4.0 * l3 * l1,
            ];
            // d/dξ: dl1 = −1, dl2 = 1, dl3 = 0; d/dη: dl1 = −1, dl2 = 0, dl3 = 1.
            let dxi = vec![
                -(4.0 * l1 - 1.0),
                4.0 * l2 - 1.0,
                0.0,
                4.0 * (l1 - l2),
                4.0 * l3,
                -4.0 * l3,
            ];
            let deta = vec![
                -(4.0 * l1 - 1.0),
                0.0,
                4.0 * l3 - 1.0,
                -4.0 * l2,
                4.0 * l2,
                4.0 * (l1 - l3),
            ];
            (n, dxi, deta)
        }
        ElementKind::Quad8 => {
            const C: [(f64, f64); 8] = QUAD_NODES;
            let mut n = vec![0.0; 8];
            let mut dx = vec![0.0; 8];
            let mut de = vec![0.0; 8];
            for (i, &(a, b)) in C.iter().enumerate() {
                if i < 4 {
                    n[i] = 0.25 * (1.0 + a * xi) * (1.0 + b * eta) * (a * xi + b * eta - 1.0);
                    dx[i] = 0.25 * a * (1.0 + b * eta) * (2.0 * a * xi + b * eta);
                    de[i] = 0.25 * b * (1.0 + a * xi) * (a * xi + 2.0 * b * eta);
                } else if a == 0.0 {
                    n[i] = 0.5 * (1.0 - xi * xi) * (1.0 + b * eta);
                    dx[i] = -xi * (1.0 + b * eta);
                    de[i] = 0.5 * b * (1.0 - xi * xi);
                } else {
                    n[i] = 0.5 * (1.0 + a * xi) * (1.0 - eta * eta);
                    dx[i] = 0.5 * a * (1.0 - eta * eta);
                    de[i] = -eta * (1.0 + a * xi);
                }
            }
            (n, dx, de)
        }
        ElementKind::Quad9 => {
            let l = |t: f64| [0.5 * t * (t - 1.0), 1.0 - t * t, 0.5 * t * (t + 1.0)];
            let dl = |t: f64| [t - 0.5, -2.0 * t, t + 0.5];
            // (index in ξ, index in η) of each node: −1 → 0, 0 → 1, +1 → 2.
            const IJ: [(usize, usize); 9] = [
                (0, 0),
                (2, 0),
                (2, 2),
                (0, 2),
                (1, 0),
                (2, 1),
                (1, 2),
                (0, 1),
                (1, 1),
            ];
            let (lx, le, dlx, dle) = (l(xi), l(eta), dl(xi), dl(eta));
            let n = IJ.iter().map(|&(i, j)| lx[i] * le[j]).collect();
            let dx = IJ.iter().map(|&(i, j)| dlx[i] * le[j]).collect();
            let de = IJ.iter().map(|&(i, j)| lx[i] * dle[j]).collect();
            (n, dx, de)
        }
    }
}

/// Natural coordinates and weights of the quadrature rule of an element kind.
pub fn rule(kind: ElementKind) -> Vec<(f64, f64, f64)> {
    match kind {
        ElementKind::Tri6 => {
            let (a1, b1) = (0.059_715_871_789_770, 0.470_142_064_105_115);
            let (a2, b2) = (0.797_426_985_353_087, 0.101_286_507_323_456);
            let (w0, w1, w2) = (0.225, 0.132_394_152_788_506, 0.125_939_180_544_827);
            let mut v = vec![(1.0 / 3.0, 1.0 / 3.0, 0.5 * w0)];
            for (a, b, w) in [(a1, b1, w1), (a2, b2, w2)] {
                // Barycentric (a, b, b) and permutations; ξ = L2, η = L3.
                v.push((b, b, 0.5 * w));
                v.push((a, b, 0.5 * w));
                v.push((b, a, 0.5 * w));
            }
            v
        }
        _ => {
            let g = (0.6f64).sqrt();
            let p = [(-g, 5.0 / 9.0), (0.0, 8.0 / 9.0), (g, 5.0 / 9.0)];
            let mut v = vec![];
            for &(x, wx) in &p {
                for &(e, we) in &p {
                    v.push((x, e, wx * we));
                }
            }
            v
        }
    }
}

fn map(el: &Element, nodes: &[[f64; 2]], xi: f64, eta: f64) -> (QPoint, f64) {
    let (n, dxi, deta) = natural(el.kind, xi, eta);
    let (mut r, mut y) = (0.0, 0.0);
    let (mut j11, mut j12, mut j21, mut j22) = (0.0, 0.0, 0.0, 0.0);
    for (k, &id) in el.nodes.iter().enumerate() {
        let p = nodes[id];
        r += n[k] * p[0];
        y += n[k] * p[1];
        j11 += dxi[k] * p[0];
        j12 += dxi[k] * p[1];
        j21 += deta[k] * p[0];
        j22 += deta[k] * p[1];
    }
    let det = j11 * j22 - j12 * j21;
    let (i11, i12, i21, i22) = (j22 / det, -j12 / det, -j21 / det, j11 / det);
    let dr = (0..n.len()).map(|k| i11 * dxi[k] + i12 * deta[k]).collect();
    let dy = (0..n.len()).map(|k| i21 * dxi[k] + i22 * deta[k]).collect();
    (
        QPoint {
            r,
            y,
            weight: det,
            n,
            dr,
            dy,
        },
        det,
    )
}

/// Quadrature points of an element.
pub fn points(el: &Element, nodes: &[[f64; 2]]) -> Vec<QPoint> {
    rule(el.kind)
        .into_iter()
        .map(|(xi, eta, w)| {
            let (mut q, det) = map(el, nodes, xi, eta);
            q.weight = det * w;
            q
        })
        .collect()
}

/// Signs of det J at the quadrature points and the corners (orientation and distortion check).
pub fn jacobian_signs(el: &Element, nodes: &[[f64; 2]]) -> Vec<f64> {
    let corners: &[(f64, f64)] = match el.kind {
        ElementKind::Tri6 => &[(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)],
        _ => &[(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)],
    };
    rule(el.kind)
        .into_iter()
        .map(|(x, e, _)| (x, e))
        .chain(corners.iter().copied())
        .map(|(x, e)| map(el, nodes, x, e).1)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn partition_of_unity_and_nodal_interpolation() {
        for kind in [ElementKind::Tri6, ElementKind::Quad8, ElementKind::Quad9] {
            let nat: Vec<(f64, f64)> = match kind {
                ElementKind::Tri6 => vec![
                    (0.0, 0.0),
                    (1.0, 0.0),
                    (0.0, 1.0),
                    (0.5, 0.0),
                    (0.5, 0.5),
                    (0.0, 0.5),
                ],
                _ => {
                    let mut v = QUAD_NODES.to_vec();
                    if kind == ElementKind::Quad9 {
                        v.push((0.0, 0.0));
                    }
                    v
                }
            };
            for (i, &(x, e)) in nat.iter().enumerate() {
                let (n, dx, de) = natural(kind, x, e);
                for (k, v) in n.iter().enumerate() {
                    assert!((v - if k == i { 1.0 } else { 0.0 }).abs() < 1e-14);
                }
                assert!(dx.iter().sum::<f64>().abs() < 1e-13);
                assert!(de.iter().sum::<f64>().abs() < 1e-13);
            }
            // Derivatives against central differences at an interior point.
            let (x, e, h) = (0.21, 0.13, 1e-6);
            let (_, dx, de) = natural(kind, x, e);
            let (np, _, _) = natural(kind, x + h, e);
            let (nm, _, _) = natural(kind, x - h, e);
            let (ep, _, _) = natural(kind, x, e + h);
            let (em, _, _) = natural(kind, x, e - h);
            for k in 0..kind.nodes() {
                assert!((dx[k] - (np[k] - nm[k]) / (2.0 * h)).abs() < 1e-8);
                assert!((de[k] - (ep[k] - em[k]) / (2.0 * h)).abs() < 1e-8);
            }
        }
    }

    #[test]
    fn rules_integrate_polynomials() {
        // ∫ ξ^4 η over the reference triangle = 4! 1! / 7! = 1/210; over the square ∫ξ^4 η^4 = 4/25.
        let t: f64 = rule(ElementKind::Tri6)
            .iter()
            .map(|(x, e, w)| w * x.powi(4) * e)
            .sum();
        assert!((t - 1.0 / 210.0).abs() < 1e-12);
        let q: f64 = rule(ElementKind::Quad8)
            .iter()
            .map(|(x, e, w)| w * x.powi(4) * e.powi(4))
            .sum();
        assert!((q - 4.0 / 25.0).abs() < 1e-12);
    }
}
