//! The default rail cross-section: a 60 kg/m rail (CHN60-like, GB 2585 nominal dimensions)
//! as a polygon of straight segments, foot bottom at z = 0, centred on y = 0.
//!
//! | dimension | value |
//! |---|---|
//! | height | 176 mm |
//! | head width | 73 mm |
//! | head depth (top to the start of the head underside) | 37 mm, underside sloping over 12 mm to the web |
//! | crown | 300 mm radius approximated by a 3-segment arc over the central 40 mm, rounded shoulders |
//! | web thickness | 16.5 mm |
//! | foot width | 150 mm |
//! | foot edge thickness | 10.5 mm, the foot top sloping to the web over 16.5 mm height |
//!
//! Fillets are left out (sharp corners); the area is 7.73e-3 m² against the 7.69e-3 m² of
//! Table 1 (0.5 % above).

/// The outline, counter-clockwise in (y, z), subdivided so that no segment exceeds `max_len`.
pub fn chn60_outline(max_len: f64) -> Vec<[f64; 2]> {
    // Right half from the bottom centre to the top centre.
    let half: [[f64; 2]; 12] = [
        [0.0, 0.0],
        [0.075, 0.0],
        [0.075, 0.0105],
        [0.01, 0.027],
        [0.00825, 0.029],
        [0.00825, 0.127],
        [0.0365, 0.139],
        [0.0365, 0.164],
        [0.033, 0.171],
        [0.025, 0.1745],
        [0.01, 0.1758],
        [0.0, 0.176],
    ];
    let mut corners: Vec<[f64; 2]> = half.to_vec();
    // Left half, mirrored, from the top centre back down (skip the shared centre points).
    for p in half.iter().rev().skip(1).take(half.len() - 2) {
        corners.push([-p[0], p[1]]);
    }
    subdivide(&corners, max_len)
}

/// A closed polygon with every segment split into equal parts no longer than `max_len`.
pub fn subdivide(corners: &[[f64; 2]], max_len: f64) -> Vec<[f64; 2]> {
    let n = corners.len();
    let mut out = vec![];
    for i in 0..n {
        let (a, b) = (corners[i], corners[(i + 1) % n]);
        let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
        let m = (len / max_len).ceil().max(1.0) as usize;
        for k in 0..m {
            let t = k as f64 / m as f64;
            out.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
        }
    }
    out
}

/// Whether two segments of a polygon (not neighbours) cross or touch.
pub fn self_intersection(p: &[[f64; 2]]) -> Option<(usize, usize)> {
    let n = p.len();
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    for i in 0..n {
        let (a, b) = (p[i], p[(i + 1) % n]);
        for j in i + 2..n {
            if (j + 1) % n == i {
                continue;
            }
            let (c, d) = (p[j], p[(j + 1) % n]);
            let (d1, d2) = (cross(a, b, c), cross(a, b, d));
            let (d3, d4) = (cross(c, d, a), cross(c, d, b));
            // Collinear to rounding (the cross products scale with the edge's length squared).
            let tol = 1e-12 * ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2));
            if d1.abs() <= tol && d2.abs() <= tol {
                // On one line: they meet only if their extents along it overlap.
                let axis = if (b[0] - a[0]).abs() >= (b[1] - a[1]).abs() {
                    0
                } else {
                    1
                };
                let span = |u: [f64; 2], v: [f64; 2]| (u[axis].min(v[axis]), u[axis].max(v[axis]));
                let ((lo1, hi1), (lo2, hi2)) = (span(a, b), span(c, d));
                if lo1 <= hi2 && lo2 <= hi1 {
                    return Some((i, j));
                }
            } else if d1 * d2 <= 0.0 && d3 * d4 <= 0.0 {
                return Some((i, j));
            }
        }
    }
    None
}

/// Area of a polygon (shoelace; positive for counter-clockwise).
pub fn polygon_area(p: &[[f64; 2]]) -> f64 {
    let n = p.len();
    0.5 * (0..n)
        .map(|i| p[i][0] * p[(i + 1) % n][1] - p[(i + 1) % n][0] * p[i][1])
        .sum::<f64>()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn collinear_edges_cross_only_where_they_overlap() {
        // A foot with a notch in its underside: the two bottom edges lie on z = 0, apart.
        let notched = [
            [0.0, 0.0],
            [0.04, 0.0],
            [0.05, 0.01],
            [0.06, 0.0],
            [0.1, 0.0],
            [0.1, 0.05],
            [0.0, 0.05],
        ];
        assert_eq!(self_intersection(&notched), None);
        // A figure eight and an edge doubling back over another do cross.
        let eight = [[0.0, 0.0], [0.1, 0.1], [0.1, 0.0], [0.0, 0.1]];
        assert!(self_intersection(&eight).is_some());
        let back = [
            [0.0, 0.0],
            [0.1, 0.0],
            [0.1, 0.05],
            [0.05, 0.05],
            [0.05, 0.0],
            [0.02, 0.0],
            [0.02, -0.05],
        ];
        assert!(self_intersection(&back).is_some());
    }

    #[test]
    fn chn60_outline_has_table1_area_and_is_counter_clockwise() {
        let p = chn60_outline(0.005);
        let a = polygon_area(&p);
        println!("rail area {a:.5e} m²");
        assert!(a > 0.0, "counter-clockwise");
        assert!((a / 7.69e-3 - 1.0).abs() < 0.02, "{a}");
        // Symmetric about y = 0, 176 mm high, 150 mm foot.
        let (ymin, ymax) = p
            .iter()
            .fold((0.0f64, 0.0f64), |(a, b), q| (a.min(q[0]), b.max(q[0])));
        assert!((ymin + 0.075).abs() < 1e-12 && (ymax - 0.075).abs() < 1e-12);
        let zmax = p.iter().fold(0.0f64, |a, q| a.max(q[1]));
        assert!((zmax - 0.176).abs() < 1e-12);
        assert!(p.windows(2).all(
            |w| ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt() <= 0.005 + 1e-12
        ));
    }
}
