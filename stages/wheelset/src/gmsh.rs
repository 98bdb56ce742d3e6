//! Gmsh `.msh` version 4 ASCII: import of a user's cross-section mesh, and export of ours.
//!
//! Conventions: Gmsh `x` is the radius r ≥ 0, Gmsh `y` the axial coordinate, `z` must be 0 (the
//! usual axisymmetric convention of Gmsh). 2D elements must be quadratic: 6-node triangles
//! (type 9), 8-node quadrilaterals (type 16, `Mesh.SecondOrderIncomplete = 1`) or 9-node
//! quadrilaterals (type 10). Physical groups of points or curves become node groups by name;
//! `contact_right` (and, for a wheelset, `contact_left`) name the contact nodes. When a file has
//! physical groups Gmsh saves only their elements, so give the surface a physical group too.

use crate::mesh::{Element, ElementKind, Mesh, MeshError};
use std::collections::{BTreeMap, HashMap};
use thiserror::Error;

/// A problem in a `.msh` file, with its line number (1-based) where known.
#[derive(Debug, Error, PartialEq)]
#[error("{}{message}", line.map(|l| format!("line {l}: ")).unwrap_or_default())]
pub struct MshError {
    /// Line number.
    pub line: Option<usize>,
    /// What is wrong and what is allowed.
    pub message: String,
}

fn err<T>(line: Option<usize>, message: impl Into<String>) -> Result<T, MshError> {
    Err(MshError {
        line,
        message: message.into(),
    })
}

struct Lines<'a> {
    lines: Vec<(usize, &'a str)>,
    pos: usize,
}

impl<'a> Lines<'a> {
    fn next(&mut self) -> Result<(usize, &'a str), MshError> {
        while self.pos < self.lines.len() {
            let (n, l) = self.lines[self.pos];
            self.pos += 1;
            if !l.trim().is_empty() {
                return Ok((n, l.trim()));
            }
        }
        err(
            Some(self.lines.last().map_or(1, |l| l.0)),
            "unexpected end of file",
        )
    }
    fn numbers<T: std::str::FromStr>(&mut self, want: usize) -> Result<(usize, Vec<T>), MshError> {
        let (n, l) = self.next()?;
        let v: Result<Vec<T>, _> = l.split_whitespace().map(str::parse).collect();
        match v {
            Ok(v) if v.len() >= want => Ok((n, v)),
            _ => err(
                Some(n),
                format!("expected at least {want} numbers, found `{l}`"),
            ),
        }
    }
    /// A block's entry count from the file: not negative, and no more entries than the lines
    /// left (each entry takes at least one), so that no allocation or loop is driven by a count
    /// the file cannot hold.
    fn count(&self, value: i64, line: usize, what: &str) -> Result<usize, MshError> {
        let left = self.lines.len() - self.pos;
        match usize::try_from(value) {
            Ok(c) if c <= left => Ok(c),
            _ => err(
                Some(line),
                format!("{what} = {value}: must be a count of entries between 0 and the {left} lines left in the file"),
            ),
        }
    }
    fn skip_section(&mut self, name: &str) -> Result<(), MshError> {
        let end = format!("$End{name}");
        loop {
            let (_, l) = self.next()?;
            if l == end {
                return Ok(());
            }
        }
    }
}

/// Where the nodes, elements and physical groups of a parsed mesh are defined in the file: its
/// tags and 1-based lines, so that messages about the mesh point into the file.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sources {
    /// `(tag, line)` of each node, by node index.
    pub nodes: Vec<(u64, usize)>,
    /// `(tag, line)` of each 2D element, by element index.
    pub elements: Vec<(u64, usize)>,
    /// The line naming each physical group.
    pub groups: BTreeMap<String, usize>,
    /// The file's last line.
    pub last_line: usize,
}

impl Sources {
    /// A mesh check's failure told by the file's lines and tags rather than by indices.
    pub fn describe(&self, e: &MeshError) -> String {
        let node = |k: usize| {
            self.nodes
                .get(k)
                .copied()
                .unwrap_or((k as u64, self.last_line))
        };
        let element = |k: usize| {
            self.elements
                .get(k)
                .copied()
                .unwrap_or((k as u64, self.last_line))
        };
        match e {
            MeshError::Coordinates { node: k, r, y } => {
                let (tag, line) = node(*k);
                format!("line {line}: node {tag} at (r, y) = ({r}, {y}) m: coordinates must be finite with r ≥ 0 (the half-plane containing the axis)")
            }
            MeshError::Distorted { element: k } => {
                let (tag, line) = element(*k);
                format!("line {line}: element {tag} is degenerate or tangled (its Jacobian changes sign); check the mid-side nodes")
            }
            MeshError::Disconnected { bodies, first } => {
                let at: Vec<String> = first
                    .iter()
                    .map(|&k| {
                        let (tag, line) = element(k);
                        format!("element {tag} on line {line}")
                    })
                    .collect();
                let line = first.get(1).map_or(self.last_line, |&k| element(k).1);
                format!("line {line}: the mesh is {bodies} disconnected bodies (their first elements: {}); a wheelset is one body: join them by shared nodes, or mesh one of them", at.join(", "))
            }
            MeshError::Group { group, .. } => {
                let line = self.groups.get(group).copied().unwrap_or(self.last_line);
                format!("line {line}: {e}")
            }
            MeshError::Empty | MeshError::NodeIndex { .. } => {
                format!("line {}: {e}", self.last_line)
            }
        }
    }
}

/// Parse a `.msh` v4 ASCII file.
pub fn parse(text: &str) -> Result<Mesh, MshError> {
    parse_with_sources(text).map(|(mesh, _)| mesh)
}

/// Parse a `.msh` v4 ASCII file, with where each node, element and group is defined.
pub fn parse_with_sources(text: &str) -> Result<(Mesh, Sources), MshError> {
    let mut sources = Sources {
        last_line: text.lines().count().max(1),
        ..Sources::default()
    };
    let mut lines = Lines {
        lines: text.lines().enumerate().map(|(i, l)| (i + 1, l)).collect(),
        pos: 0,
    };
    let mut names: HashMap<(i32, i32), String> = HashMap::new();
    let mut entity_phys: HashMap<(i32, i32), Vec<i32>> = HashMap::new();
    let mut node_index: HashMap<u64, usize> = HashMap::new();
    let mut mesh = Mesh::default();
    let mut groups: BTreeMap<String, Vec<usize>> = BTreeMap::new();
    let mut seen_format = false;
    let mut pending: Vec<(usize, i32, i32, i32, Vec<u64>)> = vec![];
    while lines.pos < lines.lines.len() {
        let Ok((n, l)) = lines.next() else { break };
        match l {
            "$MeshFormat" => {
                let (n, v) = lines.numbers::<f64>(3)?;
                if !(4.0..5.0).contains(&v[0]) {
                    return err(
                        Some(n),
                        format!("MSH version {} is not supported: save as version 4 ASCII (Gmsh: File > Export, or -format msh4)", v[0]),
                    );
                }
                if v[1] != 0.0 {
                    return err(Some(n), "binary .msh is not supported: save as ASCII");
                }
                seen_format = true;
                lines.skip_section("MeshFormat")?;
            }
            "$PhysicalNames" => {
                let (cn, c) = lines.numbers::<i64>(1)?;
                for _ in 0..lines.count(c[0], cn, "the number of physical names")? {
                    let (n, l) = lines.next()?;
                    let mut it = l.splitn(3, char::is_whitespace);
                    let dim = it.next().and_then(|s| s.parse::<i32>().ok());
                    let tag = it.next().and_then(|s| s.trim().parse::<i32>().ok());
                    let name = it.next().map(|s| s.trim().trim_matches('"').to_string());
                    match (dim, tag, name) {
                        (Some(d), Some(t), Some(nm)) => {
                            sources.groups.insert(nm.clone(), n);
                            names.insert((d, t), nm);
                        }
                        _ => return err(Some(n), format!("bad physical name line `{l}`")),
                    }
                }
                lines.skip_section("PhysicalNames")?;
            }
            "$Entities" => {
                let (cn, c) = lines.numbers::<i64>(4)?;
                for dim in 0..4 {
                    for _ in 0..lines.count(c[dim], cn, "the number of entities")? {
                        let (n, v) = lines.numbers::<f64>(1)?;
                        let tag = v[0] as i32;
                        // Points: tag x y z nphys ...; others: tag 6 box values nphys ...
                        let at = if dim == 0 { 4 } else { 7 };
                        if v.len() <= at {
                            return err(Some(n), "truncated entity line");
                        }
                        let np = v[at] as usize;
                        if v.len() < at + 1 + np {
                            return err(Some(n), "truncated entity line");
                        }
                        let phys = v[at + 1..at + 1 + np]
                            .iter()
                            .map(|x| x.abs() as i32)
                            .collect();
                        entity_phys.insert((dim as i32, tag), phys);
                    }
                }
                lines.skip_section("Entities")?;
            }
            "$Nodes" => read_nodes(&mut lines, &mut mesh, &mut node_index, &mut sources)?,
            "$Elements" => {
                let (hn, h) = lines.numbers::<i64>(4)?;
                let blocks = lines.count(h[0], hn, "the number of element blocks")?;
                for _ in 0..blocks {
                    let (n, b) = lines.numbers::<i32>(4)?;
                    let (dim, tag, ty) = (b[0], b[1], b[2]);
                    let count =
                        lines.count(b[3] as i64, n, "the number of elements in the block")?;
                    for _ in 0..count {
                        let (ln, v) = lines.numbers::<u64>(2)?;
                        pending.push((ln.max(n), dim, tag, ty, v.to_vec()));
                    }
                }
                lines.skip_section("Elements")?;
            }
            s if s.starts_with('$') && !s.starts_with("$End") => {
                let name = s[1..].to_string();
                lines.skip_section(&name)?;
            }
            other => return err(Some(n), format!("unexpected line `{other}`")),
        }
    }
    if !seen_format {
        return err(
            Some(1),
            "not a Gmsh .msh file (the file has no $MeshFormat section)",
        );
    }
    let node = |t: u64, line: usize| -> Result<usize, MshError> {
        node_index.get(&t).copied().ok_or(MshError {
            line: Some(line),
            message: format!("element refers to node {t}, which is not defined"),
        })
    };
    for (line, dim, tag, ty, tagged) in pending {
        let (element_tag, tags) = (tagged[0], &tagged[1..]);
        let kind = element_kind(ty, line)?;
        if dim == 2 {
            let Some(kind) = kind else {
                return err(Some(line), format!("2D element type {ty} is not supported (allowed: 9 = 6-node triangle, 16 = 8-node quadrilateral, 10 = 9-node quadrilateral)"));
            };
            if tags.len() < kind.nodes() {
                return err(Some(line), "element has too few nodes");
            }
            let nodes = tags[..kind.nodes()]
                .iter()
                .map(|&t| node(t, line))
                .collect::<Result<_, _>>()?;
            mesh.elements.push(Element { kind, nodes });
            sources.elements.push((element_tag, line));
        } else if dim < 2 {
            for p in entity_phys.get(&(dim, tag)).into_iter().flatten() {
                if let Some(name) = names.get(&(dim, *p)) {
                    let g = groups.entry(name.clone()).or_default();
                    for &t in tags {
                        let k = node(t, line)?;
                        if !g.contains(&k) {
                            g.push(k);
                        }
                    }
                }
            }
        }
    }
    mesh.groups = groups;
    Ok((mesh, sources))
}

/// The quadratic element kind of Gmsh element type `ty` (`None` for a type rnpipe ignores); a
/// linear 2D element is an error, since the model needs quadratic ones.
fn element_kind(ty: i32, line: usize) -> Result<Option<ElementKind>, MshError> {
    Ok(match ty {
        9 => Some(ElementKind::Tri6),
        16 => Some(ElementKind::Quad8),
        10 => Some(ElementKind::Quad9),
        2 | 3 => {
            return err(
                Some(line),
                "linear 2D elements found: rnpipe needs quadratic elements (Gmsh: Mesh.ElementOrder = 2; Mesh.SecondOrderIncomplete = 1 for 8-node quadrilaterals)",
            )
        }
        _ => None,
    })
}

/// The `$Nodes` section (v4: blocks of tags, then coordinates), after its header line.
fn read_nodes(
    lines: &mut Lines<'_>,
    mesh: &mut Mesh,
    node_index: &mut HashMap<u64, usize>,
    sources: &mut Sources,
) -> Result<(), MshError> {
    let (hn, h) = lines.numbers::<i64>(4)?;
    let blocks = lines.count(h[0], hn, "the number of node blocks")?;
    for _ in 0..blocks {
        let (n, b) = lines.numbers::<i64>(4)?;
        let parametric = b[2] != 0;
        let count = lines.count(b[3], n, "the number of nodes in the block")?;
        let mut tags = Vec::with_capacity(count);
        for _ in 0..count {
            let (_, t) = lines.numbers::<u64>(1)?;
            tags.push(t[0]);
        }
        for t in tags {
            let (ln, x) = lines.numbers::<f64>(3)?;
            if x[2].abs() > 1e-12 {
                return err(Some(ln), format!("node {t} has z = {}: the cross-section must lie in the plane z = 0 (x = radius, y = axial)", x[2]));
            }
            if parametric && x.len() < 4 {
                return err(Some(n), "parametric coordinates missing");
            }
            node_index.insert(t, mesh.nodes.len());
            mesh.nodes.push([x[0], x[1]]);
            sources.nodes.push((t, ln));
        }
    }
    lines.skip_section("Nodes")
}

/// Write a mesh as `.msh` 4.1 ASCII (all nodes in one surface entity, groups as physical points).
pub fn write(mesh: &Mesh) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    s.push_str("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n");
    let groups: Vec<(&String, &Vec<usize>)> = mesh.groups.iter().collect();
    let _ = writeln!(s, "$PhysicalNames\n{}", groups.len() + 1);
    for (i, (name, _)) in groups.iter().enumerate() {
        let dim = if groups[i].1.len() == 1 { 0 } else { 1 };
        let _ = writeln!(s, "{dim} {} \"{name}\"", i + 2);
    }
    s.push_str("2 1 \"section\"\n$EndPhysicalNames\n");
    // Entities: one point (or curve) per group, one surface.
    let points: Vec<usize> = (0..groups.len())
        .filter(|&i| groups[i].1.len() == 1)
        .collect();
    let curves: Vec<usize> = (0..groups.len())
        .filter(|&i| groups[i].1.len() != 1)
        .collect();
    let _ = writeln!(s, "$Entities\n{} {} 1 0", points.len(), curves.len());
    for (e, &i) in points.iter().enumerate() {
        let p = mesh.nodes[groups[i].1[0]];
        let _ = writeln!(s, "{} {} {} 0 1 {}", e + 1, p[0], p[1], i + 2);
    }
    for (e, &i) in curves.iter().enumerate() {
        let _ = writeln!(s, "{} 0 0 0 0 0 0 1 {} 0", e + 1, i + 2);
    }
    s.push_str("1 0 0 0 0 0 0 1 1 0\n$EndEntities\n");
    let n = mesh.nodes.len();
    let _ = writeln!(s, "$Nodes\n1 {n} 1 {n}\n2 1 0 {n}");
    for i in 0..n {
        let _ = writeln!(s, "{}", i + 1);
    }
    for p in &mesh.nodes {
        let _ = writeln!(s, "{:.17e} {:.17e} 0", p[0], p[1]);
    }
    s.push_str("$EndNodes\n");
    let lower: usize = groups.iter().map(|(_, g)| g.len()).sum();
    let blocks = groups.len() + 1;
    let total = lower + mesh.elements.len();
    let _ = writeln!(s, "$Elements\n{blocks} {total} 1 {total}");
    let mut tag = 1;
    for (e, &i) in points.iter().enumerate() {
        let _ = writeln!(s, "0 {} 15 1\n{tag} {}", e + 1, groups[i].1[0] + 1);
        tag += 1;
    }
    for (e, &i) in curves.iter().enumerate() {
        let g = groups[i].1;
        let _ = writeln!(s, "1 {} 15 {}", e + 1, g.len());
        for &k in g {
            let _ = writeln!(s, "{tag} {}", k + 1);
            tag += 1;
        }
    }
    // All 2D elements in one block per kind.
    let mut by_kind: BTreeMap<u8, Vec<&Element>> = BTreeMap::new();
    for el in &mesh.elements {
        let ty = match el.kind {
            ElementKind::Tri6 => 9,
            ElementKind::Quad8 => 16,
            ElementKind::Quad9 => 10,
        };
        by_kind.entry(ty).or_default().push(el);
    }
    // Block count must be exact: rewrite the header if there is more than one kind.
    if by_kind.len() > 1 {
        s = s.replacen(
            &format!("$Elements\n{blocks} {total}"),
            &format!("$Elements\n{} {total}", blocks - 1 + by_kind.len()),
            1,
        );
    }
    for (ty, els) in by_kind {
        let _ = writeln!(s, "2 1 {ty} {}", els.len());
        for el in els {
            let nodes: Vec<String> = el.nodes.iter().map(|k| (k + 1).to_string()).collect();
            let _ = writeln!(s, "{tag} {}", nodes.join(" "));
            tag += 1;
        }
    }
    s.push_str("$EndElements\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A hand-written file: one 6-node triangle and one 8-node quadrilateral sharing an edge, a
    /// physical point `contact_right`, clockwise node order in the quadrilateral, nodes split
    /// over a point and a surface entity.
    const SMALL: &str = "$MeshFormat
4.1 0 8
$EndMeshFormat
$PhysicalNames
2
0 2 \"contact_right\"
2 1 \"wheel\"
$EndPhysicalNames
$Entities
1 0 1 0
7 1 1 0 1 2
3 0 0 0 1 1 0 1 1 0
$EndEntities
$Nodes
2 11 1 11
0 7 0 1
11
1 1 0
2 3 0 10
1
2
3
4
5
6
7
8
9
10
0.5 0 0
1 0 0
0.5 1 0
0.75 0 0
0.25 0 0
0.5 0.5 0
1 0.5 0
0.75 1 0
0 0 0
0.25 0.5 0
$EndNodes
$Elements
3 3 1 3
0 7 15 1
1 11
2 3 16 1
2 1 3 11 2 6 8 7 4
2 3 9 1
3 9 1 3 5 6 10
$EndElements
";

    #[test]
    fn hand_written_file_is_read_and_reoriented() {
        // Node 11 is the point entity's node (1, 1): the quad is [0.5, 1] × [0, 1].
        let mut m = parse(SMALL).unwrap();
        assert_eq!(m.elements.len(), 2);
        assert_eq!(m.groups["contact_right"].len(), 1);
        let c = m.groups["contact_right"][0];
        assert_eq!(m.nodes[c], [1.0, 1.0]);
        m.validate().unwrap();
        // Area: quad 0.5 × 1 plus triangle (0,0)-(0.5,0)-(0.5,1): 0.25.
        assert!((m.area() - 0.75).abs() < 1e-12, "{}", m.area());
    }

    #[test]
    fn our_meshes_round_trip() {
        let mut m = crate::geometry::WheelsetShape::default()
            .mesh(0.03)
            .unwrap();
        m.validate().unwrap();
        let mut back = parse(&write(&m)).unwrap();
        back.validate().unwrap();
        assert_eq!(back.nodes, m.nodes);
        assert_eq!(back.elements, m.elements);
        assert_eq!(back.groups, m.groups);
    }

    #[test]
    fn bad_files_say_what_is_wrong() {
        assert!(parse("hello")
            .unwrap_err()
            .message
            .contains("unexpected line"));
        let v2 = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n";
        assert!(parse(v2).unwrap_err().message.contains("version 4"));
        let linear = SMALL.replace("2 3 16 1\n2 1 3 11 2 6 8 7 4", "2 3 3 1\n2 1 3 11 2");
        let e = parse(&linear).unwrap_err();
        assert!(e.message.contains("quadratic"), "{e}");
        let line = linear.lines().position(|l| l == "2 1 3 11 2").unwrap() + 1;
        assert_eq!(e.line, Some(line));
        let z = SMALL.replace("0.25 0 0\n", "0.25 0 0.2\n");
        assert!(parse(&z).unwrap_err().message.contains("z = 0"));
        let missing = SMALL.replace("3 9 1 3 5 6 10", "3 9 1 3 5 6 99");
        assert!(parse(&missing).unwrap_err().message.contains("node 99"));
        // Counts the file cannot hold: refused at their line, before any allocation.
        let nodes_at = SMALL.find("$Nodes\n").unwrap() + "$Nodes\n".len();
        let header_end = nodes_at + SMALL[nodes_at..].find('\n').unwrap() + 1;
        let block_end = header_end + SMALL[header_end..].find('\n').unwrap();
        let block: Vec<&str> = SMALL[header_end..block_end].split_whitespace().collect();
        for bad in ["-1", "100000000000"] {
            let text = format!(
                "{}{} {} {} {bad}{}",
                &SMALL[..header_end],
                block[0],
                block[1],
                block[2],
                &SMALL[block_end..]
            );
            let e = parse(&text).unwrap_err();
            assert!(
                e.message.contains("number of nodes in the block") && e.message.contains(bad),
                "{e:?}"
            );
            assert!(e.line.is_some());
        }
    }
}
