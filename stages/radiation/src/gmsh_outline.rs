//! A rail outline from a Gmsh `.msh` v4 ASCII file: Gmsh x is the lateral coordinate y, Gmsh y
//! the height z. Either 1D line elements (2-node type 1 or 3-node type 8) drawing the outline, or a
//! 2D mesh of the section (triangles 2/9, quadrilaterals 3/10/16), whose boundary edges (those of
//! one element only) are taken. The segments must form one closed loop.

use std::collections::HashMap;

/// A 2D element edge (sorted corner tags) → (how many elements share it, its pieces, the line of
/// the first element that has it).
type EdgeMap = HashMap<(u64, u64), (usize, Vec<[u64; 2]>, usize)>;

/// A corner of the outline: `[y, z]` and the line of the file that defines its node.
pub type Corner = ([f64; 2], usize);

fn numbers<T: std::str::FromStr>(line: &str, n: usize, at: usize) -> Result<Vec<T>, String> {
    let v: Vec<T> = line
        .split_whitespace()
        .map(|s| s.parse::<T>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("line {at}: `{line}` is not a list of numbers"))?;
    if v.len() < n {
        return Err(format!(
            "line {at}: expected at least {n} numbers in `{line}`"
        ));
    }
    Ok(v)
}

/// The outline's corners in loop order (orientation as found), or a message with the line.
pub fn parse_outline(text: &str) -> Result<Vec<Corner>, String> {
    let lines: Vec<&str> = text.lines().map(str::trim).collect();
    let last = lines.len().max(1);
    let mut i = 0;
    let mut nodes: HashMap<u64, Corner> = HashMap::new();
    let mut segs_1d: Vec<([u64; 2], usize)> = vec![];
    let mut edges_2d: EdgeMap = HashMap::new();
    let mut format = false;
    let next = |i: &mut usize| -> Result<(usize, &str), String> {
        let l = lines
            .get(*i)
            .ok_or_else(|| format!("line {last}: unexpected end of file"))?;
        *i += 1;
        Ok((*i, l))
    };
    while i < lines.len() {
        let (_, l) = next(&mut i)?;
        match l {
            "$MeshFormat" => {
                let (n, l) = next(&mut i)?;
                let v = numbers::<f64>(l, 3, n)?;
                if !(4.0..5.0).contains(&v[0]) {
                    return Err(format!(
                        "line {n}: MSH version {} is not supported: save as version 4 ASCII",
                        v[0]
                    ));
                }
                if v[1] != 0.0 {
                    return Err(format!(
                        "line {n}: binary .msh is not supported: save as ASCII"
                    ));
                }
                format = true;
            }
            "$Nodes" => {
                let (n, l) = next(&mut i)?;
                let h = numbers::<u64>(l, 4, n)?;
                for _ in 0..h[0] {
                    let (n, l) = next(&mut i)?;
                    let b = numbers::<i64>(l, 4, n)?;
                    let count = b[3] as usize;
                    let mut tags = vec![];
                    for _ in 0..count {
                        let (n, l) = next(&mut i)?;
                        tags.push(numbers::<u64>(l, 1, n)?[0]);
                    }
                    for t in tags {
                        let (n, l) = next(&mut i)?;
                        let x = numbers::<f64>(l, 3, n)?;
                        if x[2].abs() > 1e-9 {
                            return Err(format!("line {n}: node {t} has z = {}: the outline must lie in the plane z = 0 (x = lateral, y = height)", x[2]));
                        }
                        nodes.insert(t, ([x[0], x[1]], n));
                    }
                }
            }
            "$Elements" => {
                let (n, l) = next(&mut i)?;
                let h = numbers::<u64>(l, 4, n)?;
                for _ in 0..h[0] {
                    let (n, l) = next(&mut i)?;
                    let b = numbers::<i64>(l, 4, n)?;
                    let (dim, ty, count) = (b[0], b[2], b[3] as usize);
                    for k in 0..count {
                        let (n, l) = next(&mut i)?;
                        let v = numbers::<u64>(l, 2, n)?;
                        let t = &v[1..];
                        // Edges as (corner, corner, optional mid-side node).
                        let (corners, mids): (&[usize], &[usize]) = match (dim, ty) {
                            (1, 1) => (&[0, 1], &[]),
                            (1, 8) => (&[0, 1], &[2]),
                            (2, 2) => (&[0, 1, 2], &[]),
                            (2, 9) => (&[0, 1, 2], &[3, 4, 5]),
                            (2, 3) => (&[0, 1, 2, 3], &[]),
                            (2, 10) | (2, 16) => (&[0, 1, 2, 3], &[4, 5, 6, 7]),
                            (0, _) => (&[], &[]),
                            (d, ty) => return Err(format!("line {n}: element type {ty} of dimension {d} is not supported (lines 1, 8; triangles 2, 9; quadrilaterals 3, 10, 16)")),
                        };
                        if t.len() < corners.len() + mids.len() {
                            return Err(format!("line {n}: element has too few nodes"));
                        }
                        let nc = corners.len();
                        let closed = dim == 2;
                        for e in 0..if closed { nc } else { nc.min(1) } {
                            let (a, b) = (t[corners[e]], t[corners[(e + 1) % nc]]);
                            let pieces = match mids.get(e) {
                                Some(&m) => vec![[a, t[m]], [t[m], b]],
                                None => vec![[a, b]],
                            };
                            if dim == 1 {
                                segs_1d.extend(pieces.into_iter().map(|p| (p, n)));
                            } else {
                                let key = (a.min(b), a.max(b));
                                let entry = edges_2d.entry(key).or_insert((0, pieces, n));
                                entry.0 += 1;
                            }
                        }
                        let _ = k;
                    }
                }
            }
            s if s.starts_with('$') && !s.starts_with("$End") => {
                let end = format!("$End{}", &s[1..]);
                while next(&mut i)?.1 != end {}
            }
            _ => {}
        }
    }
    if !format {
        return Err("line 1: not a Gmsh .msh file (the file has no $MeshFormat section)".into());
    }
    let segs: Vec<([u64; 2], usize)> = if !segs_1d.is_empty() {
        segs_1d
    } else {
        let mut v: Vec<_> = edges_2d
            .into_iter()
            .filter(|(_, (c, _, _))| *c == 1)
            .map(|(k, (_, p, n))| (k, p, n))
            .collect();
        v.sort_by_key(|(k, _, _)| *k);
        v.into_iter()
            .flat_map(|(_, p, n)| p.into_iter().map(move |q| (q, n)))
            .collect()
    };
    if segs.is_empty() {
        return Err(format!(
            "line {last}: no line or surface elements in the file: mesh the outline (1D) or the section (2D)"
        ));
    }
    chain(&segs, &nodes)
}

/// The segments' nodes in loop order: one closed loop without branches, gaps or a second loop.
fn chain(segs: &[([u64; 2], usize)], nodes: &HashMap<u64, Corner>) -> Result<Vec<Corner>, String> {
    let mut adj: HashMap<u64, Vec<u64>> = HashMap::new();
    for ([a, b], n) in segs {
        for t in [a, b] {
            if !nodes.contains_key(t) {
                return Err(format!(
                    "line {n}: the element refers to node {t}, which is not defined"
                ));
            }
        }
        adj.entry(*a).or_default().push(*b);
        adj.entry(*b).or_default().push(*a);
    }
    let mut ends: Vec<(&u64, &Vec<u64>)> = adj.iter().filter(|(_, n)| n.len() != 2).collect();
    ends.sort_by_key(|(t, _)| **t);
    if let Some((t, n)) = ends.first() {
        return Err(format!(
            "line {}: node {t} ends {} outline segments (every outline node must join exactly two: one closed loop without branches or gaps)",
            nodes[t].1,
            n.len()
        ));
    }
    let start = *adj.keys().min().expect("segments exist");
    let mut order = vec![start];
    let mut prev = start;
    let mut cur = adj[&start][0];
    while cur != start {
        order.push(cur);
        let n = &adj[&cur];
        let nxt = if n[0] == prev { n[1] } else { n[0] };
        prev = cur;
        cur = nxt;
        if order.len() > adj.len() {
            break;
        }
    }
    if order.len() != adj.len() {
        return Err(format!(
            "line {}: the outline segments form more than one loop ({} of {} nodes in the loop of node {start}): give the outer outline only",
            nodes[&start].1,
            order.len(),
            adj.len()
        ));
    }
    Ok(order.iter().map(|t| nodes[t]).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square_lines() -> String {
        "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 4 1 4\n1 1 0 4\n1\n2\n3\n4\n0 0 0\n0.1 0 0\n0.1 0.1 0\n0 0.1 0\n$EndNodes\n$Elements\n1 4 1 4\n1 1 1 4\n1 1 2\n2 2 3\n3 3 4\n4 4 1\n$EndElements\n".into()
    }

    #[test]
    fn line_elements_form_the_loop() {
        let p = parse_outline(&square_lines()).unwrap();
        // Each corner with the line of its node: nodes 1-4 are on lines 11-14.
        assert_eq!(
            p,
            vec![
                ([0.0, 0.0], 11),
                ([0.1, 0.0], 12),
                ([0.1, 0.1], 13),
                ([0.0, 0.1], 14)
            ]
        );
    }

    #[test]
    fn boundary_of_a_surface_mesh() {
        // Two triangles of the unit square: the diagonal is interior.
        let t = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 4 1 4\n2 1 0 4\n1\n2\n3\n4\n0 0 0\n0.1 0 0\n0.1 0.1 0\n0 0.1 0\n$EndNodes\n$Elements\n1 2 1 2\n2 1 2 2\n1 1 2 3\n2 1 3 4\n$EndElements\n";
        let p: Vec<[f64; 2]> = parse_outline(t).unwrap().into_iter().map(|c| c.0).collect();
        assert_eq!(p.len(), 4);
        assert!(p.contains(&[0.1, 0.1]) && p.contains(&[0.0, 0.1]));
    }

    #[test]
    fn gaps_and_bad_files_are_reported() {
        let open = square_lines()
            .replace(
                "1 1 1 4\n1 1 2\n2 2 3\n3 3 4\n4 4 1\n",
                "1 1 1 3\n1 1 2\n2 2 3\n3 3 4\n",
            )
            .replace("1 4 1 4\n1 1 1", "1 3 1 3\n1 1 1");
        let e = parse_outline(&open).unwrap_err();
        // Node 1, defined on line 11, ends one segment only.
        assert!(
            e.contains("exactly two") && e.starts_with("line 11: node 1"),
            "{e}"
        );
        assert!(parse_outline("hello").unwrap_err().contains("not a Gmsh"));
        let bin = square_lines().replace("4.1 0 8", "4.1 1 8");
        assert!(parse_outline(&bin).unwrap_err().contains("binary"));
    }
}
