//! The rail outline of `[radiation] rail_outline`: the default 60 kg/m section, a user's CSV file
//! `y_m,z_m` or a Gmsh `.msh` (x = y_m, y = z_m; line elements or a surface mesh, whose boundary
//! is taken), checked like any file a user hands in.

use super::csv::FileError;
use rnpipe_radiation::gmsh_outline::Corner;
use rnpipe_radiation::rail_section::{chn60_outline, polygon_area, self_intersection, subdivide};
use std::path::Path;

/// The right rail's outline in its own frame, counter-clockwise, lowest point at z = 0,
/// subdivided into panels of at most `panel_size` (m); or a message naming the file, line and
/// problem. `half_gauge` (m) bounds how far the outline may reach towards the track centre.
pub fn rail_outline(
    value: &str,
    config_dir: &Path,
    panel_size: f64,
    half_gauge: f64,
) -> Result<Vec<[f64; 2]>, FileError> {
    if value == "default" {
        return Ok(chn60_outline(panel_size));
    }
    let path = config_dir.join(value);
    let pts = if value.ends_with(".msh") {
        let text = super::csv::read_text(&path, "the rail outline")?;
        rnpipe_radiation::gmsh_outline::parse_outline(&text)
            .map_err(|e| FileError::Contents(format!("{}: {e}", path.display())))?
    } else {
        csv_points(&path)?
    };
    checked(pts, &path, panel_size, half_gauge)
}

fn csv_points(path: &Path) -> Result<Vec<Corner>, FileError> {
    let mut pts: Vec<Corner> = super::csv::rows(path, 2, "y_m,z_m", "the rail outline")?
        .into_iter()
        .map(|(line, v)| ([v[0], v[1]], line))
        .collect();
    // A repeated first point closes the polygon explicitly.
    if pts.len() > 1 && pts.first().map(|c| c.0) == pts.last().map(|c| c.0) {
        pts.pop();
    }
    Ok(pts)
}

/// The lines `a-b` of the file the corners come from, for messages about the whole outline.
fn span(corners: &[Corner]) -> String {
    let lo = corners.iter().map(|c| c.1).min().unwrap_or(1);
    let hi = corners.iter().map(|c| c.1).max().unwrap_or(1);
    if lo == hi {
        format!("{lo}")
    } else {
        format!("{lo}-{hi}")
    }
}

fn checked(
    corners: Vec<Corner>,
    path: &Path,
    panel_size: f64,
    half_gauge: f64,
) -> Result<Vec<[f64; 2]>, FileError> {
    let file = path.display();
    let lines = span(&corners);
    if corners.len() < 3 {
        return Err(FileError::Contents(format!(
            "{file}:{lines}: the outline needs at least three corners, it has {}",
            corners.len()
        )));
    }
    let n = corners.len();
    let line = |k: usize| corners[k % n].1;
    let mut pts: Vec<[f64; 2]> = corners.iter().map(|c| c.0).collect();
    for w in 0..n {
        let (a, b) = (pts[w], pts[(w + 1) % n]);
        if (a[0] - b[0]).hypot(a[1] - b[1]) < 1e-6 {
            return Err(FileError::Contents(format!(
                "{file}:{}: the corner coincides with the next one, on line {} (closer than 1 µm)",
                line(w),
                line(w + 1)
            )));
        }
    }
    if let Some((i, j)) = self_intersection(&pts) {
        return Err(FileError::Contents(format!(
            "{file}:{}: the outline crosses itself: the edge from line {} to line {} crosses the edge from line {} to line {}",
            line(i),
            line(i),
            line(i + 1),
            line(j),
            line(j + 1)
        )));
    }
    let area = polygon_area(&pts);
    if area < 0.0 {
        pts.reverse();
    }
    let area = area.abs();
    if !(1e-4..=0.05).contains(&area) {
        return Err(FileError::Contents(format!(
            "{file}:{lines}: the outline encloses {area:.3e} m²; a rail section is between 1e-4 and 0.05 m² (are the coordinates in metres?)"
        )));
    }
    let zmin = pts.iter().map(|p| p[1]).fold(f64::MAX, f64::min);
    for p in &mut pts {
        p[1] -= zmin;
    }
    let inward = pts.iter().map(|p| -p[0]).fold(f64::MIN, f64::max);
    if inward >= half_gauge {
        return Err(FileError::Contents(format!(
            "{file}:{lines}: the outline reaches {inward:.3} m towards the track centre, more than half the rail spacing ({half_gauge} m): the two rails would overlap"
        )));
    }
    Ok(subdivide(&pts, panel_size))
}

/// Height of an outline (m).
pub fn height(outline: &[[f64; 2]]) -> f64 {
    outline.iter().map(|p| p[1]).fold(0.0, f64::max)
}
