//! Stage 1's figures: the mesh (Fig. 6), the receptance (Fig. 8) and the Campbell diagram.

use crate::runner::Graph;
use crate::store::Store;
use crate::study::chart::{both, require_font, Line};
use crate::study::chart::{drawing, FigureError};
use crate::study::loaded::LoadedStudy;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

pub(crate) fn wheelset_figures(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    out: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    let mut files = vec![];
    let Ok((model, mesh)) = crate::study::wheelset::export::wheelset_model(graph, store) else {
        return Ok(files);
    };
    let c = &study.config;
    // Fig. 6: the mesh.
    for (path, svg) in [
        (out.join("wheelset_mesh.svg"), true),
        (out.join("wheelset_mesh.png"), false),
    ] {
        let title = format!(
            "Wheelset cross-section: {} elements, {} nodes, mass {:.1} kg",
            mesh.elements.len(),
            mesh.nodes.len(),
            model.mass
        );
        let r = if svg {
            draw_mesh(
                SVGBackend::new(&path, (1400, 520)).into_drawing_area(),
                &title,
                &mesh,
            )
        } else {
            crate::study::chart::png(&path, (1400, 520), |root| draw_mesh(root, &title, &mesh))
        };
        r?;
        files.push(path);
    }
    // Fig. 8: symmetric receptance, not rotating and rotating, with the rigid body.
    let mut curves = vec![];
    // The paper's Fig. 8 is at 350 km/h; otherwise the fastest study speed.
    let fast = if c.study.speeds_kmh.iter().any(|v| (v - 350.0).abs() < 1e-9) {
        350.0
    } else {
        c.study.speeds_kmh.iter().fold(0.0f64, |a, b| a.max(*b))
    };
    for v in [0.0, fast] {
        let id = crate::study::ids::PerSpeed::WheelsetReceptance.at(v);
        let Ok(key) = graph.key(&id) else { continue };
        let Ok(a) = store.read(key) else { continue };
        let (Ok((_, f)), Ok((_, a11)), Ok((_, a21))) = (
            a.payload.f64s("frequency_hz"),
            a.payload.c128s("a11"),
            a.payload.c128s("a21"),
        ) else {
            continue;
        };
        let label = if v == 0.0 {
            "wheelset not rotating".to_string()
        } else {
            format!("wheelset rotating at {v} km/h")
        };
        curves.push((
            label,
            (0..f.len())
                .map(|i| (f[i], (a11[i] + a21[i]).norm()))
                .collect::<Vec<_>>(),
        ));
        if v == 0.0 {
            let w = |f: f64| 2.0 * std::f64::consts::PI * f;
            curves.push((
                "rigid body 2/((2πf)² m)".to_string(),
                f.iter()
                    .map(|f| (*f, 2.0 / (w(*f).powi(2) * model.mass)))
                    .collect(),
            ));
        }
    }
    if !curves.is_empty() {
        files.extend(both(
            out,
            "wheelset_receptance",
            "Wheelset receptance at the contact point, symmetric loading (Fig. 8)",
            &[("receptance (m/N)", true, curves)],
            (1000, 600),
        )?);
    }
    // Campbell diagram: contact-frame resonances ω⁻ + nΩ and ω⁺ − nΩ over speed.
    let speeds: Vec<f64> = (0..=40)
        .map(|i| fast.max(100.0) * i as f64 / 40.0)
        .collect();
    // (order, index) → (low line, high line)
    let mut table: std::collections::BTreeMap<(i64, i64), [Line; 2]> = Default::default();
    for row in
        crate::study::wheelset::export::mode_rows(&model, &speeds, c.wheelset.running_radius_m)
    {
        let (v, n, j, f0) = (row[0], row[1] as i64, row[2] as i64, row[3]);
        if n < 1 || f0 > c.study.frequency_max_hz {
            continue;
        }
        let e = table.entry((n, j)).or_default();
        e[0].push((v, row[6]));
        e[1].push((v, row[7]));
    }
    let mut lines: Vec<(i64, Vec<(f64, f64)>)> = vec![];
    for ((n, _), [low, high]) in table {
        lines.push((n, low));
        lines.push((n, high));
    }
    if !lines.is_empty() {
        for (path, svg) in [
            (out.join("wheelset_campbell.svg"), true),
            (out.join("wheelset_campbell.png"), false),
        ] {
            let title = "Wheelset resonances in the contact-fixed frame: ω⁻ + nΩ and ω⁺ − nΩ";
            let r = if svg {
                draw_campbell(
                    SVGBackend::new(&path, (1000, 800)).into_drawing_area(),
                    title,
                    &lines,
                    c.study.frequency_max_hz,
                )
            } else {
                crate::study::chart::png(&path, (1000, 800), |root| {
                    draw_campbell(root, title, &lines, c.study.frequency_max_hz)
                })
            };
            r?;
            files.push(path);
        }
    }
    Ok(files)
}

pub(crate) fn draw_mesh<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    mesh: &rnpipe_wheelset::mesh::Mesh,
) -> Result<(), FigureError>
where
    DB::ErrorType: 'static,
{
    require_font()?;
    root.fill(&WHITE).map_err(drawing)?;
    let (mut y0, mut y1, mut r1) = (f64::MAX, f64::MIN, 0.0f64);
    for p in &mesh.nodes {
        y0 = y0.min(p[1]);
        y1 = y1.max(p[1]);
        r1 = r1.max(p[0]);
    }
    // Equal scales: the plot box follows the aspect ratio of the section.
    let pad = 0.03 * (y1 - y0);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d((y0 - pad)..(y1 + pad), 0.0..(r1 + pad))
        .map_err(drawing)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("axial position y (m)")
        .y_desc("radius r (m)")
        .draw()
        .map_err(drawing)?;
    for el in &mesh.elements {
        let mut pts = vec![];
        for e in el.kind.edges() {
            for k in [e[0], e[1]] {
                let p = mesh.nodes[el.nodes[k]];
                pts.push((p[1], p[0]));
            }
        }
        pts.push(pts[0]);
        chart
            .draw_series(std::iter::once(PathElement::new(pts, BLUE.stroke_width(1))))
            .map_err(drawing)?;
    }
    for (name, nodes) in &mesh.groups {
        for &k in nodes {
            let p = mesh.nodes[k];
            chart
                .draw_series(std::iter::once(Circle::new((p[1], p[0]), 5, RED.filled())))
                .map_err(drawing)?;
            chart
                .draw_series(std::iter::once(Text::new(
                    name.clone(),
                    (p[1], p[0] + 0.02),
                    ("sans-serif", 14),
                )))
                .map_err(drawing)?;
        }
    }
    root.present().map_err(drawing)
}

pub(crate) fn draw_campbell<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    lines: &[(i64, Vec<(f64, f64)>)],
    f_max: f64,
) -> Result<(), FigureError>
where
    DB::ErrorType: 'static,
{
    require_font()?;
    root.fill(&WHITE).map_err(drawing)?;
    let v1 = lines
        .iter()
        .flat_map(|l| l.1.iter().map(|p| p.0))
        .fold(0.0f64, f64::max);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(64)
        .build_cartesian_2d(0.0..v1, 0.0..f_max)
        .map_err(drawing)?;
    chart
        .configure_mesh()
        .x_desc("train speed (km/h)")
        .y_desc("frequency (Hz)")
        .draw()
        .map_err(drawing)?;
    let colours = [BLACK, RED, BLUE, GREEN, MAGENTA, CYAN];
    let mut labelled = std::collections::BTreeSet::new();
    for (n, pts) in lines {
        let col = colours[(*n as usize) % colours.len()];
        let series = chart
            .draw_series(LineSeries::new(pts.iter().copied(), col.stroke_width(1)))
            .map_err(drawing)?;
        if labelled.insert(*n) {
            series.label(format!("n = ±{n}")).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 16, y)], col.stroke_width(2))
            });
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(drawing)?;
    root.present().map_err(drawing)
}
