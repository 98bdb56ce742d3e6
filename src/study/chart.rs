//! Line charts: stacked panels of named curves, linear or logarithmic axes, drawn once as SVG
//! and once as PNG with the same layout; and the colour scale of the maps. The figures of every
//! stage are built on these.

use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// The figures' typeface, DejaVu Sans (Bitstream Vera licence, `assets/fonts/LICENSE`), carried
/// in the binary: the same text on every machine, with no font installed.
pub const FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Register [`FONT`] for bitmap rendering (once); false only if its bytes were not a font.
pub fn ensure_font() -> bool {
    static REGISTERED: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *REGISTERED.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT).is_ok()
    })
}

/// [`ensure_font`] as the error a figure reports (text layout, SVG and PNG alike, needs it).
pub fn require_font() -> Result<(), FigureError> {
    if ensure_font() {
        Ok(())
    } else {
        Err(FigureError::NoFont)
    }
}

/// Why a figure was not written.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// The embedded TrueType font could not be registered.
    #[error("the embedded font (DejaVu Sans) could not be registered for the figures' text; use --no-plots")]
    NoFont,
    /// The drawing backend failed (the message is the backend's).
    #[error("{0}")]
    Draw(String),
    /// An artifact's data does not give the figure (the reader's message).
    #[error("{0}")]
    Data(String),
    /// A folder or file could not be written.
    #[error("cannot create {}: {source}", path.display())]
    Write {
        /// The folder or file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
}

/// Draw a PNG of `size` pixels into `path` with `draw`: plotters' bitmap backend on an RGB
/// buffer, encoded by the `png` crate (8-bit RGB) and written atomically, so a figure on disk is
/// never a part of one.
pub fn png<F>(path: &Path, size: (u32, u32), draw: F) -> Result<(), FigureError>
where
    F: FnOnce(DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>) -> Result<(), FigureError>,
{
    let (w, h) = size;
    let mut rgb = vec![255u8; 3 * w as usize * h as usize];
    draw(BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area())?;
    let mut bytes = Vec::new();
    {
        let mut enc = ::png::Encoder::new(&mut bytes, w, h);
        enc.set_color(::png::ColorType::Rgb);
        enc.set_depth(::png::BitDepth::Eight);
        let mut writer = enc.write_header().map_err(drawing)?;
        writer.write_image_data(&rgb).map_err(drawing)?;
        writer.finish().map_err(drawing)?;
    }
    crate::store::write_atomic(path, &bytes).map_err(|e| FigureError::Write {
        path: path.to_path_buf(),
        source: std::io::Error::other(e.to_string()),
    })
}

/// A drawing backend's error as a [`FigureError::Draw`].
pub fn drawing<E: std::fmt::Display>(e: E) -> FigureError {
    FigureError::Draw(e.to_string())
}

/// A named curve: (label, points).
pub type Curve = (String, Vec<(f64, f64)>);
/// Points of a curve.
pub type Line = Vec<(f64, f64)>;

/// Panels stacked vertically, sharing the x axis `(label, logarithmic)`; each panel is
/// `(y label, logarithmic, curves)`. Few-point curves are marked; the title is on the first.
pub fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    (xlabel, log_x): (&str, bool),
    panels: &[(&str, bool, Vec<Curve>)],
    legend: SeriesLabelPosition,
) -> Result<(), FigureError>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(drawing)?;
    let areas = root.split_evenly((panels.len(), 1));
    let colours = [BLACK, RED, BLUE, GREEN, MAGENTA, CYAN];
    for (pi, ((ylabel, log_y, curves), area)) in panels.iter().zip(areas.iter()).enumerate() {
        let xs = curves.iter().flat_map(|c| c.1.iter().map(|p| p.0));
        let (x0, x1) = xs
            .clone()
            .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)));
        let (mut x0, mut x1) = (x0, x1);
        if x1 <= x0 {
            // One abscissa (a sweep of one study).
            (x0, x1) = if log_x {
                (x0 / 2.0, 2.0 * x0)
            } else {
                (x0 - 1.0, x0 + 1.0)
            };
        } else if !log_x {
            let pad = 0.05 * (x1 - x0);
            (x0, x1) = (x0 - pad, x1 + pad);
        }
        let ys: Vec<f64> = curves
            .iter()
            .flat_map(|c| c.1.iter().map(|p| p.1))
            .filter(|y| y.is_finite())
            .collect();
        let (mut y0, mut y1) = ys
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &y| (a.min(y), b.max(y)));
        if y0 >= y1 {
            y1 = y0 + 1.0;
        }
        if *log_y {
            // Whole decades, so that the axis is labelled below and above the data.
            y0 = 10f64.powf(y0.max(1e-300).log10().floor());
            y1 = 10f64.powf(y1.log10().ceil());
        } else {
            let pad = 0.05 * (y1 - y0);
            y0 -= pad;
            y1 += pad;
        }
        let cap = if pi == 0 { title } else { "" };
        let mut b = ChartBuilder::on(area);
        b.caption(cap, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(70);
        macro_rules! series {
            ($chart:expr) => {{
                let mut chart = $chart;
                chart
                    .configure_mesh()
                    .x_desc(xlabel)
                    .y_desc(*ylabel)
                    .x_labels(8)
                    .x_label_formatter(&|x| {
                        if x.abs() >= 1e5 {
                            format!("{x:.3e}")
                        } else if *x >= 1.0 {
                            format!("{x:.0}")
                        } else {
                            format!("{}", (x * 1000.0).round() / 1000.0)
                        }
                    })
                    .y_label_formatter(&|y| {
                        if *log_y && (y.abs() < 1e-3 || y.abs() >= 1e4) {
                            format!("{y:.0e}")
                        } else {
                            format!("{}", (y * 1000.0).round() / 1000.0)
                        }
                    })
                    .draw()
                    .map_err(drawing)?;
                for (ci, (name, pts)) in curves.iter().enumerate() {
                    let col = colours[ci % colours.len()];
                    if pts.len() <= 12 {
                        // Few points (levels against speed or a swept parameter): mark them.
                        chart
                            .draw_series(pts.iter().map(|p| Circle::new(*p, 3, col.filled())))
                            .map_err(drawing)?;
                    }
                    chart
                        .draw_series(LineSeries::new(pts.iter().copied(), col.stroke_width(2)))
                        .map_err(drawing)?
                        .label(name.clone())
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 16, y)], col.stroke_width(2))
                        });
                }
                chart
                    .configure_series_labels()
                    .position(legend.clone())
                    .background_style(WHITE.mix(0.8))
                    .border_style(BLACK)
                    .draw()
                    .map_err(drawing)?;
            }};
        }
        match (log_x, *log_y) {
            (true, true) => series!(b
                .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
                .map_err(drawing)?),
            (true, false) => series!(b
                .build_cartesian_2d((x0..x1).log_scale(), y0..y1)
                .map_err(drawing)?),
            (false, true) => series!(b
                .build_cartesian_2d(x0..x1, (y0..y1).log_scale())
                .map_err(drawing)?),
            (false, false) => series!(b.build_cartesian_2d(x0..x1, y0..y1).map_err(drawing)?),
        }
    }
    root.present().map_err(drawing)
}

/// [`both_x`] against frequency (Hz, logarithmic).
pub fn both(
    out: &Path,
    stem: &str,
    title: &str,
    panels: &[(&str, bool, Vec<Curve>)],
    size: (u32, u32),
) -> Result<Vec<PathBuf>, FigureError> {
    both_x(out, stem, title, ("frequency (Hz)", true), panels, size)
}

/// The figure `stem` as SVG and PNG in `out`; the files written.
pub fn both_x(
    out: &Path,
    stem: &str,
    title: &str,
    xlabel: (&str, bool),
    panels: &[(&str, bool, Vec<Curve>)],
    size: (u32, u32),
) -> Result<Vec<PathBuf>, FigureError> {
    both_placed(
        out,
        stem,
        title,
        xlabel,
        panels,
        size,
        SeriesLabelPosition::UpperRight,
    )
}

/// [`both_x`] with the legend at `legend`.
pub fn both_placed(
    out: &Path,
    stem: &str,
    title: &str,
    xlabel: (&str, bool),
    panels: &[(&str, bool, Vec<Curve>)],
    size: (u32, u32),
    legend: SeriesLabelPosition,
) -> Result<Vec<PathBuf>, FigureError> {
    require_font()?;
    // Only panels with a finite point: a figure with none is skipped (an empty axis has no
    // range to draw).
    let panels: Vec<(&str, bool, Vec<Curve>)> = panels
        .iter()
        .filter(|p| {
            p.2.iter()
                .flat_map(|c| &c.1)
                .any(|(x, y)| x.is_finite() && y.is_finite() && (!xlabel.1 || *x > 0.0))
        })
        .cloned()
        .collect();
    if panels.is_empty() {
        eprintln!("figure {stem}: no data, skipped");
        return Ok(vec![]);
    }
    let panels = panels.as_slice();
    let svg = out.join(format!("{stem}.svg"));
    draw(
        SVGBackend::new(&svg, size).into_drawing_area(),
        title,
        xlabel,
        panels,
        legend.clone(),
    )?;
    let png_path = out.join(format!("{stem}.png"));
    png(&png_path, size, |root| {
        draw(root, title, xlabel, panels, legend)
    })?;
    Ok(vec![svg, png_path])
}

/// Named panels with a linear y axis, in the form [`both`] takes.
pub fn linear_panels(panels: &[(String, Vec<Curve>)]) -> Vec<(&str, bool, Vec<Curve>)> {
    panels
        .iter()
        .map(|(n, cv)| (n.as_str(), false, cv.clone()))
        .collect()
}

/// The colour of `db` on a Viridis scale from `top − range` (dark) to `top` (bright), clamped.
pub fn viridis(db: f64, top: f64, range: f64) -> RGBColor {
    use plotters::style::colors::colormaps::{ColorMap, ViridisRGB};
    ViridisRGB.get_color(((db - (top - range)) / range).clamp(0.0, 1.0) as f32)
}

/// The colour bar of [`viridis`] in 1 dB steps, labelled every 10 dB, on `area`.
pub fn colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    top: f64,
    range: f64,
) -> Result<(), FigureError>
where
    DB::ErrorType: 'static,
{
    let floor = top - range;
    let mut cb = ChartBuilder::on(area)
        .margin_top(40)
        .margin_bottom(52)
        .margin_left(4)
        .set_label_area_size(LabelAreaPosition::Right, 56)
        .build_cartesian_2d(0.0..1.0, floor..top)
        .map_err(drawing)?;
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels((range / 10.0) as usize + 1)
        .y_label_formatter(&|v| format!("{v:.0} dB"))
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(drawing)?;
    cb.draw_series((0..range as usize).map(|k| {
        let a = floor + k as f64;
        Rectangle::new(
            [(0.0, a), (1.0, a + 1.0)],
            viridis(a + 0.5, top, range).filled(),
        )
    }))
    .map_err(drawing)?;
    Ok(())
}

#[cfg(test)]
mod font_tests {
    use super::*;

    /// The embedded font registers and draws: text on a white bitmap darkens pixels, with no
    /// font installed on the machine needed.
    #[test]
    fn the_embedded_font_draws_text() {
        assert!(ensure_font(), "DejaVu Sans registers");
        let (w, h) = (120u32, 40u32);
        let mut buf = vec![255u8; (w * h * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
            let style = ("sans-serif", 24).into_font().color(&BLACK);
            root.draw_text("250 Hz", &style, (4, 8)).unwrap();
            root.present().unwrap();
        }
        let dark = buf.chunks(3).filter(|px| px[0] < 128).count();
        assert!(dark > 100, "{dark} dark pixels");
    }

    /// [`png`] writes what was drawn: the file decodes as an 8-bit RGB PNG of the size asked,
    /// white where nothing was drawn and the rectangle's colour inside it; a drawing that fails
    /// leaves no file.
    #[test]
    fn a_png_holds_what_was_drawn_and_a_failed_drawing_no_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f.png");
        png(&path, (64, 32), |root| {
            root.draw(&Rectangle::new(
                [(8, 4), (24, 12)],
                RGBColor(10, 20, 30).filled(),
            ))
            .map_err(drawing)?;
            root.present().map_err(drawing)
        })
        .unwrap();
        let decoder =
            ::png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).unwrap()));
        let mut reader = decoder.read_info().unwrap();
        let mut rgb = vec![0u8; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut rgb).unwrap();
        assert_eq!((info.width, info.height), (64, 32));
        assert_eq!(info.color_type, ::png::ColorType::Rgb);
        let px = |x: usize, y: usize| &rgb[3 * (y * 64 + x)..3 * (y * 64 + x) + 3];
        assert_eq!(px(0, 0), [255, 255, 255]);
        assert_eq!(px(16, 8), [10, 20, 30]);
        let failed = dir.path().join("g.png");
        let r = png(&failed, (8, 8), |_| Err(FigureError::Draw("no".into())));
        assert!(r.is_err() && !failed.exists());
    }
}
