//! Wheel radiation (Section II.D): the acoustic surface of the wheelset from its FE
//! cross-section, and the modal radiation matrices of every circumferential order.
//!
//! **Surface.** The boundary of the stage-1 cross-section (quadratic edges, counter-clockwise)
//! is chained into a polyline and regrouped into acoustic panels no longer than a target length
//! (a fraction of the wavelength), never across a corner sharper than 10°; a panel's normal
//! velocity is the length-weighted mean over its pieces of the nodes' displacement (u_r, u_y)
//! projected on each piece's own normal (exact on both faces at a corner, unlike the
//! node-averaged normal). A hollow axle's bore is closed for
//! the acoustics: the bore line is dropped and the axle end faces are continued to the axis with
//! zero velocity (a 40 mm bore open at both ends would add organ-pipe resonances of a 2 m duct
//! that carry no power to the far field worth the cost; its end caps are 0.1 % of the surface).
//!
//! **Modal radiation.** With the surface velocity of order n written in the order's modes,
//! `v_n = V_n ν_n` (ν = iω q, the modal velocities of stage 1), the power radiated by the order is
//! `W_n = ν_n^H R_n(ω) ν_n` with the Hermitian, positive semi-definite matrix
//! `R_n = (1/2ρ₀c₀) ∫ F^H F dΩ`, F the far-field amplitudes of the modes' unit velocities from the
//! BEM of [`crate::bem_axisym`]. R_n depends on the frequency only, not on the speed: the BEM
//! runs once, and every speed and loading case is a product of small matrices.

use crate::bem_axisym::{
    is_mirror_image, mirror_tolerance_of, ring_panels, AxisymProblem, RingPanel,
};
use num_complex::Complex64 as C64;
use std::collections::HashMap;

/// A panel's weights on the boundary rows' displacement components: `(row, w_r, w_y)`.
pub type PanelWeights = Vec<(usize, f64, f64)>;

/// The acoustic surface.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct WheelSurface {
    /// Panels of the generating curve.
    pub panels: Vec<RingPanel>,
    /// Per panel: `(boundary row, w_r, w_y)`; the panel's normal velocity is
    /// `Σ (w_r u_r + w_y u_y)` of the rows' motion.
    pub weights: Vec<PanelWeights>,
}

/// A piece of the boundary polyline with the weights of its end values.
#[derive(Clone, Debug)]
struct Piece {
    a: [f64; 2],
    b: [f64; 2],
    wa: Vec<(usize, f64)>,
    wb: Vec<(usize, f64)>,
}

impl Piece {
    fn len(&self) -> f64 {
        (self.b[0] - self.a[0]).hypot(self.b[1] - self.a[1])
    }
    fn dir(&self) -> [f64; 2] {
        let l = self.len();
        [(self.b[0] - self.a[0]) / l, (self.b[1] - self.a[1]) / l]
    }
}

/// Why a surface cannot be built.
#[derive(Debug, thiserror::Error)]
#[error("wheelset boundary: {0}")]
pub struct SurfaceError(pub String);

/// Build the surface from the boundary: `points[row]` = (r, y) of each boundary row, `edges` as
/// `[a, m, b]` rows in the FE orientation (counter-clockwise), panels at most `target` long.
pub fn surface(
    points: &[[f64; 2]],
    edges: &[[usize; 3]],
    target: f64,
    close_bore: bool,
) -> Result<WheelSurface, SurfaceError> {
    if edges.is_empty() {
        return Err(SurfaceError("no boundary edges".into()));
    }
    // Chain the edges into loops (a node where the section touches itself starts two edges:
    // either continuation is a valid walk, and every edge is used once).
    let mut out_edges: HashMap<usize, Vec<usize>> = HashMap::new();
    let mut ends: HashMap<usize, usize> = HashMap::new();
    for (i, e) in edges.iter().enumerate() {
        out_edges.entry(e[0]).or_default().push(i);
        *ends.entry(e[2]).or_default() += 1;
    }
    let mut used = vec![false; edges.len()];
    let mut chains: Vec<(Vec<usize>, bool)> = vec![];
    loop {
        // Open chains (ending on the axis) first: they start where no edge ends.
        let start = (0..edges.len())
            .filter(|&i| !used[i])
            .min_by_key(|&i| (ends.contains_key(&edges[i][0]), i));
        let Some(start) = start else { break };
        let mut chain = vec![start];
        used[start] = true;
        let mut cur = edges[start][2];
        loop {
            let next = out_edges
                .get(&cur)
                .and_then(|v| v.iter().copied().find(|&i| !used[i]));
            match next {
                Some(i) => {
                    used[i] = true;
                    chain.push(i);
                    cur = edges[i][2];
                }
                None => break,
            }
        }
        let closed = cur == edges[start][0];
        chains.push((chain, closed));
    }
    let one = |r: usize| vec![(r, 1.0)];
    let mut all_pieces: Vec<Vec<Piece>> = vec![];
    let rmin = points.iter().map(|p| p[0]).fold(f64::MAX, f64::min);
    let rmax = points.iter().map(|p| p[0]).fold(0.0, f64::max);
    for (order, closed) in &chains {
        let mut pieces: Vec<Piece> = order
            .iter()
            .flat_map(|&i| {
                let [a, m, b] = edges[i];
                [
                    Piece {
                        a: points[a],
                        b: points[m],
                        wa: one(a),
                        wb: one(m),
                    },
                    Piece {
                        a: points[m],
                        b: points[b],
                        wa: one(m),
                        wb: one(b),
                    },
                ]
            })
            .collect();
        let tol = 1e-6 * rmax;
        if close_bore && *closed && rmin > tol {
            let on = |p: &Piece| (p.a[0] - rmin).abs() < tol && (p.b[0] - rmin).abs() < tol;
            // The longest circular run of pieces on r = r_min is the bore.
            let n = pieces.len();
            let mut best = (0, 0);
            for s in 0..n {
                if on(&pieces[s]) && !on(&pieces[(s + n - 1) % n]) {
                    let mut l = 0;
                    while l < n && on(&pieces[(s + l) % n]) {
                        l += 1;
                    }
                    if l > best.1 {
                        best = (s, l);
                    }
                }
            }
            if best.1 > 0 {
                // Rotate so the chain starts after the bore and ends before it.
                let (s, l) = best;
                let mut rest: Vec<Piece> = (0..n - l)
                    .map(|k| pieces[(s + l + k) % n].clone())
                    .collect();
                let first = rest[0].a;
                let last = rest[n - l - 1].b;
                rest.insert(
                    0,
                    Piece {
                        a: [0.0, first[1]],
                        b: first,
                        wa: vec![],
                        wb: vec![],
                    },
                );
                rest.push(Piece {
                    a: last,
                    b: [0.0, last[1]],
                    wa: vec![],
                    wb: vec![],
                });
                pieces = rest;
            }
        }
        all_pieces.push(pieces);
    }
    let mut panels = vec![];
    let mut weights = vec![];
    let mut chains: Vec<Vec<Piece>> = all_pieces
        .into_iter()
        .map(|p| split_long(p, target))
        .collect();
    let mut runs: Vec<Vec<std::ops::Range<usize>>> = vec![];
    for i in 0..chains.len() {
        let image = (0..i).find_map(|j| image_rotation(&chains[j], &chains[i]).map(|s| (j, s)));
        let r = match image {
            Some((j, s)) => {
                // Panels that are the images of chain j's.
                chains[i].rotate_left(s);
                let n = chains[i].len();
                runs[j]
                    .iter()
                    .rev()
                    .map(|r| n - r.end..n - r.start)
                    .collect()
            }
            None => {
                if let Some(s) = self_image_rotation(&chains[i]) {
                    chains[i].rotate_left(s);
                }
                panel_runs(&chains[i], target)
            }
        };
        runs.push(r);
    }
    for (fine, r) in chains.iter().zip(runs) {
        let (p, w) = group_pieces(fine, r);
        panels.extend(p);
        weights.extend(w);
    }
    Ok(WheelSurface { panels, weights })
}

/// Pieces longer than `target` split into equal ones.
fn split_long(pieces: Vec<Piece>, target: f64) -> Vec<Piece> {
    let mut fine: Vec<Piece> = vec![];
    for p in pieces {
        let m = (p.len() / target).ceil().max(1.0) as usize;
        for k in 0..m {
            let (t0, t1) = (k as f64 / m as f64, (k + 1) as f64 / m as f64);
            let at = |t: f64| {
                [
                    p.a[0] + t * (p.b[0] - p.a[0]),
                    p.a[1] + t * (p.b[1] - p.a[1]),
                ]
            };
            let mix = |t: f64| -> Vec<(usize, f64)> {
                p.wa.iter()
                    .map(|(r, w)| (*r, w * (1.0 - t)))
                    .chain(p.wb.iter().map(|(r, w)| (*r, w * t)))
                    .collect()
            };
            fine.push(Piece {
                a: at(t0),
                b: at(t1),
                wa: mix(t0),
                wb: mix(t1),
            });
        }
    }
    fine
}

/// The panels of a chain of pieces, one per run of [`panel_runs`], with their velocity weights.
fn group_pieces(
    fine: &[Piece],
    runs: Vec<std::ops::Range<usize>>,
) -> (Vec<RingPanel>, Vec<PanelWeights>) {
    let mut panel_pts = vec![fine[0].a];
    let mut weights: Vec<PanelWeights> = vec![];
    for run in runs {
        let group = &fine[run];
        let total: f64 = group.iter().map(|p| p.len()).sum();
        let mut w: HashMap<usize, [f64; 2]> = HashMap::new();
        for p in group {
            let f = 0.5 * p.len() / total;
            // The piece's own outward normal (dy, −dr).
            let d = p.dir();
            let n = [d[1], -d[0]];
            for (r, x) in p.wa.iter().chain(&p.wb) {
                let e = w.entry(*r).or_default();
                e[0] += f * x * n[0];
                e[1] += f * x * n[1];
            }
        }
        let mut w: Vec<(usize, f64, f64)> = w.into_iter().map(|(r, v)| (r, v[0], v[1])).collect();
        w.sort_by_key(|x| x.0);
        weights.push(w);
        panel_pts.push(group[group.len() - 1].b);
    }
    let is_closed = (panel_pts[0][0] - panel_pts.last().unwrap()[0]).abs() < 1e-12
        && (panel_pts[0][1] - panel_pts.last().unwrap()[1]).abs() < 1e-12;
    if is_closed {
        panel_pts.pop();
    }
    (ring_panels(&panel_pts, is_closed), weights)
}

/// The runs of consecutive pieces that make the panels: greedily from the start, a run ending
/// before a corner sharper than 10°, a change between a cap (zero velocity) and the body, or
/// the length `target`. A chain that is its own mirror image in y = 0 (a wheelset's section
/// from axis to axis) is grouped on its first half and the runs mirrored onto the second, so
/// that the panels are too and the BEM solves the two halves apart
/// ([`crate::bem_axisym::AxisymProblem::solve_mirrored`]); a piece across the plane is a
/// panel of its own.
fn panel_runs(fine: &[Piece], target: f64) -> Vec<std::ops::Range<usize>> {
    let n = fine.len();
    if !is_mirrored(fine) {
        return greedy_runs(fine, target);
    }
    let mut runs = greedy_runs(&fine[..n / 2], target);
    let first_half = runs.clone();
    if n % 2 == 1 {
        runs.push(n / 2..n / 2 + 1);
    }
    runs.extend(first_half.iter().rev().map(|r| n - r.end..n - r.start));
    runs
}

/// [`panel_runs`] greedily from the start.
fn greedy_runs(fine: &[Piece], target: f64) -> Vec<std::ops::Range<usize>> {
    let cos_corner = 10f64.to_radians().cos();
    let mut runs = vec![];
    let mut start = 0;
    let mut len = 0.0;
    for (i, p) in fine.iter().enumerate() {
        if i > start {
            let (d0, d1) = (fine[start].dir(), p.dir());
            let cap_change = fine[start].wa.is_empty() != p.wa.is_empty();
            if d0[0] * d1[0] + d0[1] * d1[1] < cos_corner
                || len + p.len() > target * (1.0 + 1e-9)
                || cap_change
            {
                runs.push(start..i);
                start = i;
                len = 0.0;
            }
        }
        len += p.len();
    }
    if start < fine.len() {
        runs.push(start..fine.len());
    }
    runs
}

/// Whether the chain of pieces is its own mirror image in y = 0, traversed backwards: piece k
/// the image of piece n − 1 − k (within 1e-9 of the section's size), caps onto caps.
fn is_mirrored(fine: &[Piece]) -> bool {
    !fine.is_empty() && is_image_of(fine, fine, 0)
}

/// Whether chain `b`, started at its piece `s`, is the image of chain `a` traversed backwards:
/// `b[(s + k) mod n]` the image of `a[n − 1 − k]` (within 1e-9 of the section's size), caps
/// onto caps.
fn is_image_of(a: &[Piece], b: &[Piece], s: usize) -> bool {
    let tol = mirror_tolerance_of(a.iter().chain(b).flat_map(|p| [p.a, p.b]));
    let image = |u: [f64; 2], v: [f64; 2]| is_mirror_image(u, v, tol);
    let n = a.len();
    n == b.len()
        && (0..n).all(|k| {
            let (p, q) = (&b[(s + k) % n], &a[n - 1 - k]);
            image(p.a, q.b) && image(p.b, q.a) && p.wa.is_empty() == q.wa.is_empty()
        })
}

/// Whether a chain of pieces closes on itself.
fn is_loop(c: &[Piece]) -> bool {
    match (c.first(), c.last()) {
        (Some(f), Some(l)) => (f.a[0] - l.b[0]).abs() < 1e-12 && (f.a[1] - l.b[1]).abs() < 1e-12,
        _ => false,
    }
}

/// The start `s` at which the chain `b` is the image of the chain `a` ([`is_image_of`]): any
/// piece of a loop, the first of an open chain.
fn image_rotation(a: &[Piece], b: &[Piece]) -> Option<usize> {
    if a.len() != b.len() || is_loop(a) != is_loop(b) {
        return None;
    }
    let starts = if is_loop(b) { b.len() } else { 1 };
    (0..starts).find(|&s| is_image_of(a, b, s))
}

/// The start at which a loop is its own image ([`is_mirrored`]): a piece that begins on the
/// plane y = 0. `None` for an open chain or a loop that is not its own image.
fn self_image_rotation(c: &[Piece]) -> Option<usize> {
    if !is_loop(c) {
        return None;
    }
    let tol = mirror_tolerance_of(c.iter().map(|p| p.a));
    (0..c.len()).find(|&s| {
        c[s].a[1].abs() <= tol && {
            let mut turned = c.to_vec();
            turned.rotate_left(s);
            is_mirrored(&turned)
        }
    })
}

/// CHIEF rings for one frequency's surface: `n` of the interior points `candidates` (r, y),
/// spread evenly through their order, among those at least `min_depth` from every panel; if
/// fewer are that deep, the n deepest.
///
/// A ring close to the surface makes a poor interior equation: its integrals over the nearest
/// panel are nearly singular, the least accurate of the system, and their size gives the row
/// the most weight in the least squares. With rings anywhere in the steel (element centroids,
/// some 0.3–3 mm inside the surface), the default wheelset's power moved by up to 0.5 dB between
/// 80 and 100 rings.
pub fn chief_rings(
    candidates: &[[f64; 2]],
    panels: &[RingPanel],
    n: usize,
    min_depth: f64,
) -> Vec<[f64; 2]> {
    let depth: Vec<f64> = candidates
        .iter()
        .map(|&x| {
            panels
                .iter()
                .map(|p| p.distance(x))
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    let mut pool: Vec<usize> = (0..candidates.len())
        .filter(|&i| depth[i] >= min_depth)
        .collect();
    if pool.len() < n {
        pool = (0..candidates.len()).collect();
        pool.sort_by(|&a, &b| depth[b].total_cmp(&depth[a]).then(a.cmp(&b)));
        pool.truncate(n);
        pool.sort_unstable();
    }
    let m = pool.len();
    (0..n.min(m))
        .map(|k| candidates[pool[(k * m) / n + m / (2 * n)]])
        .collect()
}

/// Modal radiation matrices `R_n` (row-major `M_n × M_n`, W per (m/s)² of modal velocity) at
/// wavenumber k for each order's modal displacements at the boundary rows (`modes[n]`:
/// `(M_n, 2·rows × M_n)` row-major, rows 2i and 2i + 1 the components u_r and u_y), by the BEM
/// with CHIEF rings at `chief`.
pub fn modal_radiation(
    s: &WheelSurface,
    modes: &[(usize, Vec<f64>)],
    k: f64,
    rho0: f64,
    c0: f64,
    chief: &[[f64; 2]],
) -> Vec<Vec<C64>> {
    let np = s.panels.len();
    let omega = k * c0;
    let prob = AxisymProblem {
        panels: &s.panels,
        k,
        max_order: modes.len().saturating_sub(1),
        chief,
    };
    // Unit modal velocity of mode j: v = V[:, j]; ∂p/∂n = −iωρ₀ v.
    let vel: Vec<Vec<C64>> = modes
        .iter()
        .map(|(m, phi)| {
            let mut out = vec![C64::new(0.0, 0.0); m * np];
            for j in 0..*m {
                for (i, w) in s.weights.iter().enumerate() {
                    let v = panel_velocity(w, phi, *m, j);
                    out[j * np + i] = C64::new(0.0, -omega * rho0) * v;
                }
            }
            out
        })
        .collect();
    let p = prob.solve(&vel);
    prob.far_field_gram(&p, &vel, rho0, c0)
}

/// The normal displacement of a panel in mode j from the rows' components.
fn panel_velocity(w: &[(usize, f64, f64)], phi: &[f64], m: usize, j: usize) -> f64 {
    w.iter()
        .map(|(r, wr, wy)| wr * phi[2 * r * m + j] + wy * phi[(2 * r + 1) * m + j])
        .sum()
}

/// `∫ |v|² dS` of unit modal velocities: the matrix `S_n = V_n^T diag(2πr ds) V_n` (row-major),
/// for the radiation efficiency `σ = W / (ρ₀c₀ ½ ν^H S ν)`.
pub fn velocity_gram(s: &WheelSurface, modes: &[(usize, Vec<f64>)]) -> Vec<Vec<f64>> {
    modes
        .iter()
        .map(|(m, phi)| {
            let v: Vec<Vec<f64>> = s
                .weights
                .iter()
                .map(|w| (0..*m).map(|j| panel_velocity(w, phi, *m, j)).collect())
                .collect();
            let mut g = vec![0.0; m * m];
            for (i, p) in s.panels.iter().enumerate() {
                let ds = 2.0 * std::f64::consts::PI * p.mid[0] * p.len;
                for a in 0..*m {
                    for b in 0..*m {
                        g[a * m + b] += v[i][a] * v[i][b] * ds;
                    }
                }
            }
            g
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Appends a closed loop of quadratic edges through `corners` (counter-clockwise), `n`
    /// edges per side.
    fn add_loop(
        corners: &[[f64; 2]],
        n: usize,
        pts: &mut Vec<[f64; 2]>,
        edges: &mut Vec<[usize; 3]>,
    ) {
        let start = pts.len();
        for i in 0..corners.len() {
            let (a, b) = (corners[i], corners[(i + 1) % corners.len()]);
            for k in 0..2 * n {
                let t = k as f64 / (2 * n) as f64;
                pts.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
            }
        }
        let count = pts.len() - start;
        for i in (0..count).step_by(2) {
            edges.push([start + i, start + i + 1, start + (i + 2) % count]);
        }
    }

    /// A section that is its own mirror image in y = 0: a hollow axle with an uneven rim, and
    /// two separate loops, images of each other, traversed from unrelated corners. Its panels
    /// come in image pairs (with the bore closed: an open chain from axis to axis; open: one
    /// loop around the bore), which the greedy grouping alone does not give; a section that
    /// is not its own image is grouped greedily, within the target length.
    #[test]
    fn a_mirrored_section_gives_mirrored_panels() {
        let axle = [
            [0.02, -0.5],
            [0.1, -0.5],
            [0.13, -0.37],
            [0.1, -0.3],
            [0.1, 0.3],
            [0.13, 0.37],
            [0.1, 0.5],
            [0.02, 0.5],
        ];
        let disc = [[0.2, 0.2], [0.31, 0.21], [0.3, 0.27], [0.2, 0.26]];
        // The image, counter-clockwise again, from another corner.
        let image: Vec<[f64; 2]> = [2, 1, 0, 3]
            .iter()
            .map(|&i| [disc[i][0], -disc[i][1]])
            .collect();
        let (mut pts, mut edges) = (vec![], vec![]);
        add_loop(&axle, 3, &mut pts, &mut edges);
        add_loop(&disc, 2, &mut pts, &mut edges);
        add_loop(&image, 2, &mut pts, &mut edges);
        let target = 0.037;
        for close_bore in [true, false] {
            let s = surface(&pts, &edges, target, close_bore).unwrap();
            let mirror = crate::bem_axisym::mirror_images(&s.panels);
            assert!(
                mirror.is_some(),
                "close_bore = {close_bore}: panels not mirrored"
            );
            assert!(s.panels.iter().all(|p| p.len <= target * (1.0 + 1e-9)));
        }
        // Five equal pieces on a line across the plane, panels up to two pieces long: greedily
        // 2 + 2 + 1, mirrored 2 + 1 + 2.
        let line: Vec<Piece> = (0..5)
            .map(|k| Piece {
                a: [0.1, -0.05 + 0.02 * k as f64],
                b: [0.1, -0.03 + 0.02 * k as f64],
                wa: vec![(k, 1.0)],
                wb: vec![(k + 1, 1.0)],
            })
            .collect();
        assert_eq!(greedy_runs(&line, 0.045), [0..2, 2..4, 4..5]);
        assert_eq!(panel_runs(&line, 0.045), [0..2, 2..3, 3..5]);
        // Not its own image: grouped greedily, still within the target.
        let mut lopsided = pts.clone();
        lopsided[13][1] += 0.003;
        let s = surface(&lopsided, &edges, target, true).unwrap();
        assert!(crate::bem_axisym::mirror_images(&s.panels).is_none());
        assert!(s.panels.iter().all(|p| p.len <= target * (1.0 + 1e-9)));
    }

    /// A hollow cylinder section (annulus r ∈ [0.02, 0.1], y ∈ [−0.5, 0.5]) as one closed
    /// chain of quadratic edges: the bore is closed, the end faces reach the axis, panels obey
    /// the target length and corners.
    #[test]
    fn hollow_section_gives_an_open_curve_from_axis_to_axis() {
        // Corners counter-clockwise in (r, y): (0.02,−0.5) → (0.1,−0.5) → (0.1,0.5) → (0.02,0.5).
        let c = [[0.02, -0.5], [0.1, -0.5], [0.1, 0.5], [0.02, 0.5]];
        let mut pts = vec![];
        let mut edges = vec![];
        for i in 0..4 {
            let (a, b) = (c[i], c[(i + 1) % 4]);
            let n = 4;
            for k in 0..n {
                let t0 = k as f64 / n as f64;
                let t1 = (k as f64 + 0.5) / n as f64;
                pts.push([a[0] + t0 * (b[0] - a[0]), a[1] + t0 * (b[1] - a[1])]);
                pts.push([a[0] + t1 * (b[0] - a[0]), a[1] + t1 * (b[1] - a[1])]);
            }
        }
        let n = pts.len();
        for i in (0..n).step_by(2) {
            edges.push([i, i + 1, (i + 2) % n]);
        }
        let s = surface(&pts, &edges, 0.05, true).unwrap();
        let first = s.panels.first().unwrap();
        let last = s.panels.last().unwrap();
        assert_eq!(first.a, [0.0, -0.5]);
        assert_eq!(last.b, [0.0, 0.5]);
        assert!(s.panels.iter().all(|p| p.len <= 0.05 + 1e-12));
        // Outward normals: bottom face −y, outer face +r, top face +y.
        assert!((first.normal[1] + 1.0).abs() < 1e-12);
        assert!(s.panels.iter().any(|p| (p.normal[0] - 1.0).abs() < 1e-12));
        assert!((last.normal[1] - 1.0).abs() < 1e-12);
        // No panel on the bore; a rigid motion (u_r, u_y) = (a, b) gives every panel off the
        // caps exactly its own normal component a n_r + b n_y, corners included.
        assert!(s
            .panels
            .iter()
            .all(|p| p.mid[0] > 0.019 || p.mid[1].abs() > 0.49));
        let (a, b) = (0.3, -0.7);
        let phi: Vec<f64> = (0..pts.len()).flat_map(|_| [a, b]).collect();
        for (p, w) in s.panels.iter().zip(&s.weights) {
            if !w.is_empty() {
                let v = panel_velocity(w, &phi, 1, 0);
                let want = a * p.normal[0] + b * p.normal[1];
                assert!((v - want).abs() < 1e-12, "{v} vs {want}");
            }
        }
        // Without closing: a closed loop including the bore.
        let open = surface(&pts, &edges, 0.05, false).unwrap();
        assert!(open.panels.iter().any(|p| (p.mid[0] - 0.02).abs() < 1e-12));
    }

    /// A square section 0.1 m on a side (r from 0.1 to 0.2): of a grid of candidates, the rings
    /// are the requested number, spread through the candidates' order, and each at least the
    /// depth asked for; when too few are that deep, the deepest.
    #[test]
    fn chief_rings_keep_away_from_the_surface() {
        let corners = [[0.1, -0.05], [0.2, -0.05], [0.2, 0.05], [0.1, 0.05]];
        let outline: Vec<[f64; 2]> = (0..40)
            .map(|k| {
                let (side, t) = (k / 10, (k % 10) as f64 / 10.0);
                let (a, b) = (corners[side], corners[(side + 1) % 4]);
                [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
            })
            .collect();
        let panels = ring_panels(&outline, true);
        let candidates: Vec<[f64; 2]> = (0..19)
            .flat_map(|i| {
                (0..19).map(move |j| [0.105 + 0.005 * i as f64, -0.045 + 0.005 * j as f64])
            })
            .collect();
        let depth = |x: [f64; 2]| {
            panels
                .iter()
                .map(|p| p.distance(x))
                .fold(f64::INFINITY, f64::min)
        };
        let rings = chief_rings(&candidates, &panels, 12, 0.02);
        assert_eq!(rings.len(), 12);
        assert!(rings.iter().all(|&x| depth(x) >= 0.02 - 1e-12));
        // Spread: rings on several radii of the 13 × 13 candidates at least 2 cm deep.
        let rows: std::collections::BTreeSet<i64> =
            rings.iter().map(|x| (x[0] * 1e4).round() as i64).collect();
        assert!(rows.len() >= 4, "{rings:?}");
        // Only the centre is 5 cm deep: asked for three, the three deepest (4.5 cm or more).
        let deepest = chief_rings(&candidates, &panels, 3, 0.05);
        assert_eq!(deepest.len(), 3);
        assert!(
            deepest.iter().all(|&x| depth(x) >= 0.045 - 1e-12),
            "{deepest:?}"
        );
        // Fewer candidates than rings: every candidate.
        assert_eq!(chief_rings(&candidates[..5], &panels, 12, 0.0).len(), 5);
    }
}
