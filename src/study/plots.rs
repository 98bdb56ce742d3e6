//! Figures, as SVG and PNG: the point receptance of the rail (magnitude and phase, stationary
//! and moving loads; the rail curve of the paper's Fig. 9), the track decay rate, the wheelset
//! mesh (Fig. 6), the wheelset receptance (Fig. 8: not rotating, rotating, rigid body) and a
//! Campbell diagram of the wheelset's contact-frame resonances over speed; the rail's radiation
//! ratio at β = 0 and maps of |RSTF| and |SSTF| over (f, β) (stage 5); the wheel's sound power
//! (Fig. 10, stage 4); the pass-by levels (Figs. 15–18, stage 6).

use super::chart::{both, both_x, ensure_font, Curve, Line};
use super::{speed_label, track_stages, LoadedStudy};
use crate::runner::Graph;
use crate::store::Store;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Write every figure whose artifacts are in the store; returns the files written.
pub fn write_figures(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    out: &Path,
) -> Result<Vec<PathBuf>, String> {
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let mut files = vec![];
    let mut mag = vec![];
    let mut phase = vec![];
    for v in &study.config.track.numerics.plot_speeds_kmh {
        let id = super::ids::PerSpeed::PointReceptance.at(*v);
        let Ok(key) = graph.key(&id) else { continue };
        let Ok(a) = store.read(key) else { continue };
        let (Ok((_, f)), Ok((shape, q))) = (
            a.payload.f64s("frequency_hz"),
            a.payload.c128s("receptance"),
        ) else {
            continue;
        };
        let nf = shape[2];
        // Symmetric loading, load above the joint (position 0) at t = 0, as in Fig. 9.
        let label = if *v == 0.0 {
            "stationary load".to_string()
        } else {
            format!("load moving at {v} km/h")
        };
        mag.push((
            label.clone(),
            (0..nf)
                .map(|i| (f[i], 20.0 * (q[i].norm() / 1e-9).log10()))
                .collect(),
        ));
        phase.push((
            label,
            (0..nf).map(|i| (f[i], q[i].arg().to_degrees())).collect(),
        ));
    }
    if !mag.is_empty() {
        let panels = [
            ("receptance (dB re 1e-9 m/N)", false, mag),
            ("phase (degrees)", false, phase),
        ];
        files.extend(both(
            out,
            "track_point_receptance",
            "Rail receptance, symmetric loading, load above a slab joint at t = 0",
            &panels,
            (900, 900),
        )?);
    }
    if let Ok(key) = graph.key(track_stages::DECAY) {
        if let Ok(a) = store.read(key) {
            if let (Ok((_, b)), Ok((_, d))) =
                (a.payload.f64s("band_hz"), a.payload.f64s("decay_db_per_m"))
            {
                let curve = vec![(
                    "EN 15461 from transfer receptances".to_string(),
                    b.iter().zip(&d).map(|(x, y)| (*x, *y)).collect(),
                )];
                files.extend(both(
                    out,
                    "track_decay",
                    "Vertical track decay rate (single rail excited)",
                    &[("decay rate (dB/m)", true, curve)],
                    (900, 500),
                )?);
            }
        }
    }
    files.extend(wheelset_figures(study, graph, store, out)?);
    files.extend(force_figures(study, graph, store, out)?);
    files.extend(radiation_figures(study, graph, store, out)?);
    files.extend(wheel_figures(study, graph, store, out)?);
    files.extend(noise_figures(study, graph, store, out)?);
    Ok(files)
}

/// Stage 4: Fig. 10 (sound power level of one wheel per unit force, symmetric loading, at the
/// plot speeds, with the point receptance of the wheelset below) and the radiation efficiency.
fn wheel_figures(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    out: &Path,
) -> Result<Vec<PathBuf>, String> {
    let c = &study.config;
    let read = |id: &str| graph.key(id).ok().and_then(|k| store.read(k).ok());
    let (mut lw, mut rec, mut sig) = (vec![], vec![], vec![]);
    let mut cmp: Vec<Curve> = vec![];
    for v in &c.wheel_radiation.plot_speeds_kmh {
        let Some(a) = read(&super::ids::PerSpeed::WheelPower.at(*v)) else {
            continue;
        };
        let (Ok((_, f)), Ok((_, w)), Ok((_, s))) = (
            a.payload.f64s("frequency_hz"),
            a.payload.f64s("power_w"),
            a.payload.f64s("radiation_efficiency"),
        ) else {
            continue;
        };
        let nf = f.len();
        if cmp.is_empty() {
            if let Ok((_, e)) = a.payload.f64s("power_efficiency_model_w") {
                for (li, name) in [(0, "sym"), (1, "anti")] {
                    let lv = |x: &[f64]| -> Line {
                        (0..nf)
                            .filter(|i| x[li * nf + i] > 0.0)
                            .map(|i| (f[i], 10.0 * (x[li * nf + i] / 1e-12).log10()))
                            .collect()
                    };
                    let label =
                        if c.wheel_radiation.model == super::config::WheelRadiationModel::Bem {
                            "BEM"
                        } else {
                            "model"
                        };
                    cmp.push((format!("{v} km/h, {name}, {label}"), lv(&w)));
                    cmp.push((format!("{v} km/h, {name}, efficiency model"), lv(&e)));
                }
            }
        }
        lw.push((
            format!("{v} km/h"),
            (0..nf)
                .filter(|i| w[*i] > 0.0)
                .map(|i| (f[i], 10.0 * (w[i] / 1e-12).log10()))
                .collect::<Line>(),
        ));
        for (li, name) in [(0, "sym"), (1, "anti")] {
            sig.push((
                format!("{v} km/h, {name}"),
                (0..nf)
                    .filter(|i| s[li * nf + i] > 0.0)
                    .map(|i| (f[i], s[li * nf + i]))
                    .collect::<Line>(),
            ));
        }
        if let Some(r) = read(&super::ids::PerSpeed::WheelsetReceptance.at(*v)) {
            if let (Ok((_, fr)), Ok((_, a11)), Ok((_, a21))) = (
                r.payload.f64s("frequency_hz"),
                r.payload.c128s("a11"),
                r.payload.c128s("a21"),
            ) {
                rec.push((
                    format!("{v} km/h"),
                    fr.iter()
                        .zip(a11.iter().zip(&a21))
                        .map(|(f, (a, b))| (*f, 20.0 * ((a + b).norm() / 1e-9).log10()))
                        .collect::<Line>(),
                ));
            }
        }
    }
    let mut files = vec![];
    if !lw.is_empty() {
        let mut panels = vec![("sound power level (dB re 1e-12 W, 1 N)", false, lw)];
        if !rec.is_empty() {
            panels.push(("receptance a11 + a21 (dB re 1e-9 m/N)", false, rec));
        }
        files.extend(both(
            out,
            "wheel_power",
            "Fig. 10: sound power of one wheel per unit symmetric contact force (axisymmetric BEM)",
            &panels,
            (900, 900),
        )?);
        if !cmp.is_empty() {
            files.extend(both(
                out,
                "wheel_power_models",
                "Sound power of one wheel per unit force: axisymmetric BEM vs the per-mode efficiency model",
                &[("sound power level (dB re 1e-12 W, 1 N)", false, cmp)],
                (900, 600),
            )?);
        }
        files.extend(both(
            out,
            "wheel_radiation_efficiency",
            "Radiation efficiency of the wheel (axisymmetric BEM)",
            &[("radiation efficiency", true, sig)],
            (900, 500),
        )?);
    }
    Ok(files)
}

/// Stage 5: the rail's radiation ratio at β = 0 and maps of |RSTF| and |SSTF_0| over (f, β) at
/// the first receiver.
fn radiation_figures(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    out: &Path,
) -> Result<Vec<PathBuf>, String> {
    use super::radiation_stages::{Tables, RAIL_BOUNDARY, RSTF, SSTF};
    let c = &study.config;
    let c0 = c.air.sound_speed_m_per_s;
    let mut files = vec![];
    let read = |id: &str| graph.key(id).ok().and_then(|k| store.read(k).ok());
    if let Some(a) = read(RAIL_BOUNDARY) {
        if let (Ok((_, k0)), Ok((_, sigma))) = (
            a.payload.f64s("k0_per_m"),
            a.payload.f64s("radiation_ratio"),
        ) {
            let f_lo = c.study.frequency_min_hz;
            let curve: Line = k0
                .iter()
                .zip(&sigma)
                .map(|(k, s)| (k * c0 / (2.0 * std::f64::consts::PI), *s))
                .filter(|(f, s)| *f >= f_lo && *s > 0.0)
                .collect();
            let ground = if c.radiation.ground == super::config::SlabGround::Rigid {
                "both rails over the rigid slab"
            } else {
                "both rails in free field"
            };
            files.extend(both(
                out,
                "track_rail_radiation_ratio",
                &format!("Radiation ratio of the right rail, vertical motion, beta = 0 ({ground})"),
                &[(
                    "radiation ratio",
                    true,
                    vec![("2.5D BEM".to_string(), curve)],
                )],
                (900, 500),
            )?);
        }
    }
    for (id, stem, what) in [
        (RSTF, "track_rstf_map", "|RSTF| of the right rail"),
        (
            SSTF,
            "track_sstf_map",
            "|SSTF_0| of the slab (uniform lateral function)",
        ),
    ] {
        let Some(a) = read(id) else { continue };
        let t = Tables::read(&a).map_err(|e| e.to_string())?;
        let Some(tab) = t.tables.first().map(|r| &r[0]) else {
            continue;
        };
        let rec = &t.receivers[0];
        let n = c.radiation.map_points;
        let (f0, f1) = (c.study.frequency_min_hz, c.study.frequency_max_hz);
        let kmax = c.radiation.evanescent_kappa_max_per_m;
        let bmax = ((2.0 * std::f64::consts::PI * f1 / c0).powi(2) + kmax * kmax).sqrt();
        let mut cells = vec![];
        for i in 0..n {
            let fa = f0 * (f1 / f0).powf(i as f64 / n as f64);
            let fb = f0 * (f1 / f0).powf((i + 1) as f64 / n as f64);
            let f = (fa * fb).sqrt();
            for j in 0..n {
                let (ba, bb) = (bmax * j as f64 / n as f64, bmax * (j + 1) as f64 / n as f64);
                let p = tab
                    .pressure(f, 0.5 * (ba + bb), c0, c.air.density_kg_per_m3)
                    .map_err(|e| format!("{e:?}"))?;
                cells.push(((fa, fb, ba, bb), 20.0 * p.norm().max(1e-30).log10()));
            }
        }
        let title = format!(
            "{what} at receiver {} (y = {:.2} m, z = {:.2} m), dB re 1 Pa/(m/s)",
            rec.name, rec.y_m, rec.z_m
        );
        if !ensure_font() {
            return Err(
                "no font found for the figures; install fonts-dejavu-core or use --no-plots".into(),
            );
        }
        let svg = out.join(format!("{stem}.svg"));
        draw_map(
            SVGBackend::new(&svg, (900, 700)).into_drawing_area(),
            &title,
            &cells,
            c0,
            (f0, f1, bmax),
        )?;
        let png = out.join(format!("{stem}.png"));
        draw_map(
            BitMapBackend::new(&png, (900, 700)).into_drawing_area(),
            &title,
            &cells,
            c0,
            (f0, f1, bmax),
        )?;
        files.extend([svg, png]);
    }
    Ok(files)
}

type Cell = ((f64, f64, f64, f64), f64);

/// A colour map of dB values over (f, β) cells, 60 dB range, with the sonic line β = k₀.
fn draw_map<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    cells: &[Cell],
    c0: f64,
    (f0, f1, bmax): (f64, f64, f64),
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    use plotters::style::colors::colormaps::{ColorMap, ViridisRGB};
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let (plot, bar) = root.split_horizontally(800);
    let top = cells.iter().map(|c| c.1).fold(f64::MIN, f64::max);
    let floor = top - 60.0;
    let mut chart = ChartBuilder::on(&plot)
        .caption(title, ("sans-serif", 15))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(56)
        .build_cartesian_2d((f0..f1).log_scale(), 0.0..bmax)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("frequency f (Hz)")
        .y_desc("wavenumber beta (rad/m)")
        .draw()
        .map_err(|e| e.to_string())?;
    let colour = |db: f64| ViridisRGB.get_color(((db - floor) / 60.0).clamp(0.0, 1.0) as f32);
    chart
        .draw_series(cells.iter().map(|((fa, fb, ba, bb), db)| {
            Rectangle::new([(*fa, *ba), (*fb, *bb)], colour(*db).filled())
        }))
        .map_err(|e| e.to_string())?;
    let sonic: Line = (0..=200)
        .map(|i| {
            let f = f0 * (f1 / f0).powf(i as f64 / 200.0);
            (f, 2.0 * std::f64::consts::PI * f / c0)
        })
        .collect();
    chart
        .draw_series(std::iter::once(PathElement::new(
            sonic,
            WHITE.stroke_width(2),
        )))
        .map_err(|e| e.to_string())?
        .label("beta = k0 (sonic)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], WHITE.stroke_width(2)));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.7))
        .border_style(BLACK)
        .draw()
        .map_err(|e| e.to_string())?;
    // Colour bar.
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(40)
        .margin_bottom(52)
        .margin_left(4)
        .set_label_area_size(LabelAreaPosition::Right, 56)
        .build_cartesian_2d(0.0..1.0, floor..top)
        .map_err(|e| e.to_string())?;
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(7)
        .y_label_formatter(&|v| format!("{v:.0} dB"))
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(|e| e.to_string())?;
    cb.draw_series((0..60).map(|k| {
        let a = floor + k as f64;
        Rectangle::new([(0.0, a), (1.0, a + 1.0)], colour(a + 0.5).filled())
    }))
    .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())
}

fn wheelset_figures(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    out: &Path,
) -> Result<Vec<PathBuf>, String> {
    let mut files = vec![];
    let Ok((model, mesh)) = super::export::wheelset_model(graph, store) else {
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
            draw_mesh(
                BitMapBackend::new(&path, (1400, 520)).into_drawing_area(),
                &title,
                &mesh,
            )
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
        let id = super::ids::PerSpeed::WheelsetReceptance.at(v);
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
    for v in &speeds {
        for row in super::export::mode_rows(&model, *v, c.wheelset.running_radius_m) {
            let (n, j, f0) = (row[1] as i64, row[2] as i64, row[3]);
            if n < 1 || f0 > c.study.frequency_max_hz {
                continue;
            }
            let e = table.entry((n, j)).or_default();
            e[0].push((*v, row[6]));
            e[1].push((*v, row[7]));
        }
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
                draw_campbell(
                    BitMapBackend::new(&path, (1000, 800)).into_drawing_area(),
                    title,
                    &lines,
                    c.study.frequency_max_hz,
                )
            };
            r?;
            files.push(path);
        }
    }
    Ok(files)
}

fn draw_mesh<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    mesh: &rnpipe_wheelset::mesh::Mesh,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    if !ensure_font() {
        return Err(
            "no font found for the figures; install fonts-dejavu-core or use --no-plots".into(),
        );
    }
    root.fill(&WHITE).map_err(|e| e.to_string())?;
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
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("axial position y (m)")
        .y_desc("radius r (m)")
        .draw()
        .map_err(|e| e.to_string())?;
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
            .map_err(|e| e.to_string())?;
    }
    for (name, nodes) in &mesh.groups {
        for &k in nodes {
            let p = mesh.nodes[k];
            chart
                .draw_series(std::iter::once(Circle::new((p[1], p[0]), 5, RED.filled())))
                .map_err(|e| e.to_string())?;
            chart
                .draw_series(std::iter::once(Text::new(
                    name.clone(),
                    (p[1], p[0] + 0.02),
                    ("sans-serif", 14),
                )))
                .map_err(|e| e.to_string())?;
        }
    }
    root.present().map_err(|e| e.to_string())
}

fn draw_campbell<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    lines: &[(i64, Vec<(f64, f64)>)],
    f_max: f64,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    if !ensure_font() {
        return Err(
            "no font found for the figures; install fonts-dejavu-core or use --no-plots".into(),
        );
    }
    root.fill(&WHITE).map_err(|e| e.to_string())?;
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
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("train speed (km/h)")
        .y_desc("frequency (Hz)")
        .draw()
        .map_err(|e| e.to_string())?;
    let colours = [BLACK, RED, BLUE, GREEN, MAGENTA, CYAN];
    let mut labelled = std::collections::BTreeSet::new();
    for (n, pts) in lines {
        let col = colours[(*n as usize) % colours.len()];
        let series = chart
            .draw_series(LineSeries::new(pts.iter().copied(), col.stroke_width(1)))
            .map_err(|e| e.to_string())?;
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
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())
}

/// Figs. 7, 11, 12 and 13: roughness, single-wheelset forces at two speeds, four wheelsets vs
/// one and their ratio.
fn force_figures(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    out: &Path,
) -> Result<Vec<PathBuf>, String> {
    let c = &study.config;
    let mut files = vec![];
    let read = |v: f64| -> Option<crate::store::Artifact> {
        let key = graph.key(&super::ids::PerSpeed::Forces.at(v)).ok()?;
        store.read(key).ok()
    };
    let fig_speeds: Vec<f64> = [250.0, 350.0]
        .into_iter()
        .filter(|v| c.study.speeds_kmh.iter().any(|s| (s - v).abs() < 1e-9))
        .collect();
    let fig_speeds = if fig_speeds.is_empty() {
        c.study.speeds_kmh.iter().copied().take(2).collect()
    } else {
        fig_speeds
    };
    // Fig. 7: roughness bands, raw and contact-filtered.
    if let Some(a) = fig_speeds.first().and_then(|v| read(*v)) {
        if let (Ok((_, wl)), Ok((_, db)), Ok((_, filt))) = (
            a.payload.f64s("roughness_band_wavelength_m"),
            a.payload.f64s("roughness_band_db"),
            a.payload.f64s("contact_filter_db"),
        ) {
            let mut raw: Vec<(f64, f64)> = wl.iter().zip(&db).map(|(l, d)| (*l, *d)).collect();
            raw.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut fl: Vec<(f64, f64)> = wl
                .iter()
                .zip(db.iter().zip(&filt))
                .map(|(l, (d, f))| (*l, d - f))
                .collect();
            fl.sort_by(|a, b| a.0.total_cmp(&b.0));
            files.extend(both_x(
                out,
                "roughness",
                "Combined wheel/rail roughness, 1/3-octave bands (Fig. 7)",
                ("wavelength (m)", true),
                &[(
                    "level (dB re 1 um)",
                    false,
                    vec![
                        ("roughness".into(), raw),
                        ("contact-filtered (Eq. 32)".into(), fl),
                    ],
                )],
                (900, 550),
            )?);
        }
    }
    let mag = |a: &crate::store::Artifact, g: &str| -> Option<(Vec<f64>, Vec<Vec<f64>>)> {
        let (_, f) = a.payload.f64s("frequency_hz").ok()?;
        let (shape, v) = a.payload.c128s(&format!("forces_{g}")).ok()?;
        let (nw, nf) = (shape[1], shape[2]);
        Some((
            f,
            (0..nw)
                .map(|w| (0..nf).map(|i| v[w * nf + i].norm()).collect())
                .collect(),
        ))
    };
    let skip0 = |f: &[f64], y: &[f64]| -> Vec<(f64, f64)> {
        f.iter()
            .zip(y)
            .filter(|(x, v)| **x >= c.study.frequency_min_hz && **v > 0.0)
            .map(|(x, v)| (*x, *v))
            .collect()
    };
    // Fig. 11: single wheelset, symmetric case, at the figure speeds.
    let mut curves = vec![];
    for v in &fig_speeds {
        if let Some((f, m)) = read(*v).and_then(|a| mag(&a, "single")) {
            curves.push((format!("{v} km/h"), skip0(&f, &m[0])));
        }
    }
    if !curves.is_empty() {
        files.extend(both(
            out,
            "forces_single",
            "Wheel/rail force, single wheelset, symmetric roughness and parametric (Fig. 11)",
            &[("force (N)", true, curves)],
            (1000, 600),
        )?);
    }
    // Figs. 12 and 13: the four wheelsets vs one, at the first figure speed.
    if let Some(a) = fig_speeds.first().and_then(|v| read(*v)) {
        if let (Some((f, one)), Some((_, four))) = (mag(&a, "single"), mag(&a, "group")) {
            let avg: Vec<f64> = (0..f.len())
                .map(|i| four.iter().map(|w| w[i]).sum::<f64>() / four.len() as f64)
                .collect();
            let ratio: Vec<f64> = (0..f.len())
                .map(|i| {
                    if one[0][i] > 0.0 {
                        avg[i] / one[0][i]
                    } else {
                        0.0
                    }
                })
                .collect();
            let v = fig_speeds[0];
            files.extend(both(
                out,
                "forces_group",
                &format!("Average force of the four wheelsets of two bogies vs a single wheelset, {v} km/h (Figs. 12, 13)"),
                &[
                    (
                        "force (N)",
                        true,
                        vec![
                            ("single wheelset".into(), skip0(&f, &one[0])),
                            ("average of four".into(), skip0(&f, &avg)),
                        ],
                    ),
                    ("ratio four / single", true, vec![("ratio".into(), skip0(&f, &ratio))]),
                ],
                (1000, 900),
            )?);
        }
    }
    Ok(files)
}

/// Named panels with a linear y axis, in the form [`both`] takes.
fn linear_panels(panels: &[(String, Vec<Curve>)]) -> Vec<(&str, bool, Vec<Curve>)> {
    panels
        .iter()
        .map(|(n, cv)| (n.as_str(), false, cv.clone()))
        .collect()
}

/// Stage 6: Figs. 15–18. A-weighted 1/3-octave levels over the train's passing time at the plot
/// speeds (Fig. 15) and the overall level against speed with the fit (Fig. 16), per receiver;
/// the four-wheelset group's overall levels of the total, wheel, rail and slab against speed
/// (Fig. 17) and their band spectra at each plot speed (Fig. 18).
fn noise_figures(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    out: &Path,
) -> Result<Vec<PathBuf>, String> {
    use super::noise_stages::{levels, ReceiverLevels, LEVEL_SOURCES};
    let c = &study.config;
    let read = |v: f64, set: usize| -> Option<Vec<ReceiverLevels>> {
        let key = graph.key(&super::ids::PerSpeed::Noise.at(v)).ok()?;
        levels(&store.read(key).ok()?.payload, set).ok()
    };
    let mut files = vec![];
    let speeds: Vec<(f64, [Option<Vec<ReceiverLevels>>; 2])> = c
        .study
        .speeds_kmh
        .iter()
        .map(|v| (*v, [read(*v, 0), read(*v, 1)]))
        .collect();
    let built: Vec<f64> = speeds
        .iter()
        .filter(|s| s.1[0].is_some())
        .map(|s| s.0)
        .collect();
    if built.is_empty() {
        return Ok(files);
    }
    let nr = c.receivers.len();
    let at = |v: f64, set: usize| {
        speeds
            .iter()
            .find(|s| s.0 == v)
            .and_then(|s| s.1[set].as_ref())
    };
    let plot_speeds: Vec<f64> = c
        .noise
        .plot_speeds_kmh
        .iter()
        .copied()
        .filter(|v| built.contains(v))
        .collect();
    let band_curve = |l: &ReceiverLevels, q: usize| -> Vec<(f64, f64)> {
        l.bands_hz
            .iter()
            .zip(&l.bands_dba[q])
            .map(|(f, x)| (*f, *x))
            .collect()
    };
    // Fig. 15: train, total, per receiver.
    let panels: Vec<(String, Vec<Curve>)> = (0..nr)
        .map(|r| {
            let curves = plot_speeds
                .iter()
                .filter_map(|v| at(*v, 0).map(|l| (format!("{v} km/h"), band_curve(&l[r], 0))))
                .collect();
            (format!("{} dB(A)", c.receivers[r].name), curves)
        })
        .collect();
    let refs = linear_panels(&panels);
    files.extend(both(
        out,
        "noise_train_bands",
        "A-weighted 1/3-octave L_Aeq over the train's passing time (Fig. 15)",
        &refs,
        (900, 320 * nr as u32 + 60),
    )?);
    // Fig. 16 and 17: overall levels against speed.
    let overall = |set: usize, r: usize, q: usize| -> Vec<(f64, f64)> {
        built
            .iter()
            .filter_map(|v| at(*v, set).map(|l| (*v, l[r].overall_dba[q])))
            .collect()
    };
    let fit_label = |name: &str, pts: &[(f64, f64)]| -> String {
        if pts.len() < 2 {
            return name.to_string();
        }
        let (x, y): (Vec<f64>, Vec<f64>) = pts.iter().copied().unzip();
        let (a, _) = rnpipe_noise::levels::fit_log_speed(&x, &y);
        format!("{name} (a = {a:.1})")
    };
    let panels: Vec<(String, Vec<Curve>)> = (0..nr)
        .map(|r| {
            let pts = overall(0, r, 0);
            (
                format!("{} dB(A)", c.receivers[r].name),
                vec![(fit_label("total", &pts), pts)],
            )
        })
        .collect();
    let refs = linear_panels(&panels);
    files.extend(both_x(
        out,
        "noise_train_overall",
        "Overall L_Aeq over the train's passing time against speed, L = a lg V + b (Fig. 16)",
        ("train speed (km/h)", true),
        &refs,
        (900, 300 * nr as u32 + 60),
    )?);
    let panels: Vec<(String, Vec<Curve>)> = (0..nr)
        .map(|r| {
            let curves = (0..4)
                .map(|q| {
                    let pts = overall(1, r, q);
                    (fit_label(LEVEL_SOURCES[q], &pts), pts)
                })
                .collect();
            (format!("{} dB(A)", c.receivers[r].name), curves)
        })
        .collect();
    let refs = linear_panels(&panels);
    files.extend(both_x(
        out,
        "noise_group_overall",
        "Overall L_Aeq over the four-wheelset group's passing time: total, wheel, rail, slab (Fig. 17, Table 2)",
        ("train speed (km/h)", true),
        &refs,
        (900, 320 * nr as u32 + 60),
    )?);
    // Fig. 18 at each plot speed.
    for v in &plot_speeds {
        let Some(l) = at(*v, 1) else { continue };
        let panels: Vec<(String, Vec<Curve>)> = (0..nr)
            .map(|r| {
                let curves = (0..4)
                    .map(|q| (LEVEL_SOURCES[q].to_string(), band_curve(&l[r], q)))
                    .collect();
                (format!("{} dB(A)", c.receivers[r].name), curves)
            })
            .collect();
        let refs = linear_panels(&panels);
        files.extend(both(
            out,
            &format!("noise_group_bands_{}", speed_label(*v)),
            &format!("A-weighted 1/3-octave L_Aeq of the four-wheelset group by source, {v} km/h (Fig. 18)"),
            &refs,
            (900, 320 * nr as u32 + 60),
        )?);
    }
    Ok(files)
}

/// The sweep's figure (`rnpipe sweep`): per receiver, the total overall L_Aeq of every study
/// against the swept parameter ([`super::sweep::Results::curves`]).
pub fn sweep_figure(
    out: &Path,
    xlabel: (&str, bool),
    panels: &[(String, Vec<Curve>)],
) -> Result<Vec<PathBuf>, String> {
    let h = 80 + 260 * panels.len() as u32;
    both_x(
        out,
        "sweep_results",
        "Sweep: overall L_Aeq of the total, per receiver",
        xlabel,
        &linear_panels(panels),
        (900, h),
    )
}
