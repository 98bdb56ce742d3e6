//! Stage 5's figures: the rail's radiation ratio and the |RSTF|, |SSTF| maps.

use crate::runner::Graph;
use crate::store::Store;
use crate::study::chart::{both, require_font, Line};
use crate::study::chart::{drawing, FigureError};
use crate::study::loaded::LoadedStudy;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Stage 5: the rail's radiation ratio at β = 0 and maps of |RSTF| and |SSTF_0| over (f, β) at
/// the first receiver.
pub(crate) fn radiation_figures(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    out: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    use crate::study::track_radiation::nodes::{Tables, RAIL_BOUNDARY, RSTF, SSTF};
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
            let ground = if c.radiation.ground == crate::study::config::SlabGround::Rigid {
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
        let t = Tables::read(&a).map_err(drawing)?;
        let Some(tab) = t.tables.first().map(|r| &r[0]) else {
            continue;
        };
        let rec = &t.receivers[0];
        let n = c.radiation.map_points;
        // To the tables' reach: the top band's upper edge.
        let (f0, f1) = (
            c.study.frequency_min_hz,
            crate::study::frequencies::band_top_edge_hz(c),
        );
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
                    .map_err(|e| FigureError::Data(format!("{e:?}")))?;
                cells.push(((fa, fb, ba, bb), 20.0 * p.norm().max(1e-30).log10()));
            }
        }
        let title = format!(
            "{what} at receiver {} (y = {:.2} m, z = {:.2} m), dB re 1 Pa/(m/s)",
            rec.name, rec.y_m, rec.z_m
        );
        require_font()?;
        let svg = out.join(format!("{stem}.svg"));
        draw_map(
            SVGBackend::new(&svg, (900, 700)).into_drawing_area(),
            &title,
            &cells,
            c0,
            (f0, f1, bmax),
        )?;
        let png = out.join(format!("{stem}.png"));
        crate::study::chart::png(&png, (900, 700), |root| {
            draw_map(root, &title, &cells, c0, (f0, f1, bmax))
        })?;
        files.extend([svg, png]);
    }
    Ok(files)
}

pub(crate) type Cell = ((f64, f64, f64, f64), f64);

/// A colour map of dB values over (f, β) cells, 60 dB range, with the sonic line β = k₀.
pub(crate) fn draw_map<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    cells: &[Cell],
    c0: f64,
    (f0, f1, bmax): (f64, f64, f64),
) -> Result<(), FigureError>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(drawing)?;
    let (plot, bar) = root.split_horizontally(800);
    let top = cells.iter().map(|c| c.1).fold(f64::MIN, f64::max);

    let mut chart = ChartBuilder::on(&plot)
        .caption(title, ("sans-serif", 15))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(56)
        .build_cartesian_2d((f0..f1).log_scale(), 0.0..bmax)
        .map_err(drawing)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("frequency f (Hz)")
        .y_desc("wavenumber beta (rad/m)")
        .draw()
        .map_err(drawing)?;
    let colour = |db: f64| crate::study::chart::viridis(db, top, 60.0);
    chart
        .draw_series(cells.iter().map(|((fa, fb, ba, bb), db)| {
            Rectangle::new([(*fa, *ba), (*fb, *bb)], colour(*db).filled())
        }))
        .map_err(drawing)?;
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
        .map_err(drawing)?
        .label("beta = k0 (sonic)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], WHITE.stroke_width(2)));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.7))
        .border_style(BLACK)
        .draw()
        .map_err(drawing)?;
    crate::study::chart::colour_bar(&bar, top, 60.0)?;
    root.present().map_err(drawing)
}
