//! Stage 6's figures: the pass-by levels (Figs. 15-18).

use crate::runner::Graph;
use crate::store::Store;
use crate::study::chart::{both, both_x, linear_panels, Curve};
use crate::study::chart::{drawing, FigureError};
use crate::study::ids::speed_label;
use crate::study::loaded::LoadedStudy;
use std::path::{Path, PathBuf};

/// Stage 6's figures: the pass-by spectra and levels, then the time histories.
pub(crate) fn figures(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    out: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    let mut files = noise_figures(study, graph, store, out)?;
    files.extend(history_figures(study, graph, store, out)?);
    files.extend(cnossos_figure(study, graph, store, out)?);
    Ok(files)
}

/// CNOSSOS-EU's transfer functions of the study (`rnpipe export cnossos`): L_H,TR and L_H,VEH
/// per axle and unit roughness at every study speed, with their mean over the speeds; drawn
/// when every speed's `track.power@v`, `wheel.power@v` and `forces@v` are in the store.
fn cnossos_figure(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    out: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    use crate::study::noise::cnossos::{cnossos_table, COLUMNS};
    let opts = crate::study::table::ExportOptions::default();
    let Ok(t) = cnossos_table(study, graph, store, "cnossos", &opts) else {
        return Ok(vec![]);
    };
    let col = |name: &str| COLUMNS.iter().position(|c| *c == name).expect("a column");
    let (v, f) = (col("speed_kmh"), col("band_hz"));
    let panel = |name: &str, mean: &str| -> Vec<Curve> {
        let mut curves: Vec<Curve> = study
            .config
            .study
            .speeds_kmh
            .iter()
            .map(|s| {
                let pts = t
                    .rows
                    .iter()
                    .filter(|r| r[v] == *s)
                    .map(|r| (r[f], r[col(name)]));
                (format!("{s} km/h"), pts.collect())
            })
            .collect();
        let first = study.config.study.speeds_kmh[0];
        let pts = t
            .rows
            .iter()
            .filter(|r| r[v] == first)
            .map(|r| (r[f], r[col(mean)]));
        curves.push(("mean over the speeds".to_string(), pts.collect()));
        curves
    };
    let panels = vec![
        (
            "L_H,TR (dB re 1 pW/µm² per axle)".to_string(),
            panel("l_h_tr_db", "l_h_tr_mean_db"),
        ),
        (
            "L_H,VEH (dB re 1 pW/µm² per axle)".to_string(),
            panel("l_h_veh_db", "l_h_veh_mean_db"),
        ),
    ];
    let refs = linear_panels(&panels);
    both(
        out,
        "cnossos_transfer",
        "CNOSSOS-EU transfer functions of the track and the vehicle, from the study (rnpipe export cnossos)",
        &refs,
        (900, 700),
    )
}

/// Stage 6: Figs. 15–18. A-weighted 1/3-octave levels over the train's passing time at the plot
/// speeds (Fig. 15) and the overall level against speed with the fit (Fig. 16), per receiver;
/// the four-wheelset group's overall levels of the total, wheel, rail and slab against speed
/// (Fig. 17) and their band spectra at each plot speed (Fig. 18).
pub(crate) fn noise_figures(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    out: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    use crate::study::noise::nodes::{levels, ReceiverLevels, LEVEL_SOURCES};
    let c = &study.config;
    let read = |v: f64, set: usize| -> Option<Vec<ReceiverLevels>> {
        let key = graph.key(&crate::study::ids::PerSpeed::Noise.at(v)).ok()?;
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
    files.extend(slope_figure(study, &speeds, out)?);
    use crate::study::noise::ranking::FIG18_SPEED_KMH;
    if let Some(l) = at(FIG18_SPEED_KMH, 1) {
        files.extend(ranking_figure(study, l, out)?);
    }
    Ok(files)
}

/// The source ranking of Fig. 18 per receiver: wheel − rail and slab − the louder of the two,
/// band by band, with the thresholds the report reads the paper's words with
/// ([`super::ranking`]).
fn ranking_figure(
    study: &LoadedStudy,
    l: &[crate::study::noise::nodes::ReceiverLevels],
    out: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    use crate::study::noise::ranking::{
        margin_curves, FIG18_SPEED_KMH, MUCH_HIGHER_DB, SIMILAR_DB,
    };
    const CLIP_DB: f64 = 25.0;
    let c = &study.config;
    let panels: Vec<(String, Vec<Curve>)> = l
        .iter()
        .enumerate()
        .map(|(r, lr)| {
            let clip = |c: Vec<(f64, f64)>| -> Vec<(f64, f64)> {
                c.into_iter()
                    .map(|(f, d)| (f, d.clamp(-CLIP_DB, CLIP_DB)))
                    .collect()
            };
            let [wr, sl] = margin_curves(lr).map(clip);
            let (f0, f1) = (lr.bands_hz[0], lr.bands_hz[lr.bands_hz.len() - 1]);
            let t = SIMILAR_DB;
            let curves = vec![
                ("wheel − rail".to_string(), wr),
                ("slab − louder of wheel, rail".to_string(), sl),
                (
                    format!("much higher (+{MUCH_HIGHER_DB} dB)"),
                    vec![(f0, MUCH_HIGHER_DB), (f1, MUCH_HIGHER_DB)],
                ),
                (
                    format!("similar (±{t} dB)"),
                    vec![(f0, t), (f1, t), (f1, -t), (f0, -t)],
                ),
            ];
            (format!("{} dB", c.receivers[r].name), curves)
        })
        .collect();
    let refs = linear_panels(&panels);
    crate::study::chart::both_placed(
        out,
        "noise_source_ranking",
        &format!("Which source is loudest, band by band: the group at {FIG18_SPEED_KMH} km/h (Fig. 18; clipped at ±{CLIP_DB} dB)"),
        ("frequency (Hz)", true),
        &refs,
        (900, 320 * l.len() as u32 + 60),
        plotters::prelude::SeriesLabelPosition::UpperLeft,
    )
}

/// Which bands carry the group's slopes (`noise.slope_bands`): per receiver, each source's
/// band contributions `w̄_b a_b` over the fit speeds, labelled with their sum and the slope.
fn slope_figure(
    study: &LoadedStudy,
    speeds: &[(
        f64,
        [Option<Vec<crate::study::noise::nodes::ReceiverLevels>>; 2],
    )],
    out: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    use crate::study::noise::nodes::LEVEL_SOURCES;
    use rnpipe_noise::levels::{fit_log_speed, slope_contributions};
    let c = &study.config;
    let all: Vec<f64> = speeds.iter().map(|s| s.0).collect();
    let Ok(chosen) = crate::study::noise::export::fit_selection(c).select(&all) else {
        return Ok(vec![]);
    };
    let fit: Vec<(f64, &Vec<_>)> = speeds
        .iter()
        .filter(|s| chosen.contains(&s.0))
        .filter_map(|s| s.1[1].as_ref().map(|l| (s.0, l)))
        .collect();
    if fit.len() < 2 {
        return Ok(vec![]);
    }
    let v: Vec<f64> = fit.iter().map(|x| x.0).collect();
    let bands_hz = &fit[0].1[0].bands_hz;
    let panels: Vec<(String, Vec<Curve>)> = (0..c.receivers.len())
        .map(|r| {
            let curves = (1..4)
                .map(|q| {
                    let bands: Vec<Vec<f64>> = (0..bands_hz.len())
                        .map(|b| fit.iter().map(|x| x.1[r].bands_dba[q][b]).collect())
                        .collect();
                    let parts = slope_contributions(&v, &bands);
                    let sum: f64 = parts.iter().map(|p| p.contribution).sum();
                    let overall: Vec<f64> = fit.iter().map(|x| x.1[r].overall_dba[q]).collect();
                    let a = fit_log_speed(&v, &overall).0;
                    let pts = bands_hz
                        .iter()
                        .zip(&parts)
                        .map(|(f, p)| (*f, p.contribution))
                        .collect();
                    (
                        format!("{} (sum {sum:.1}, a = {a:.1})", LEVEL_SOURCES[q]),
                        pts,
                    )
                })
                .collect();
            (format!("{} dB/decade", c.receivers[r].name), curves)
        })
        .collect();
    let refs = linear_panels(&panels);
    let [lo, hi] = c.noise.fit_range_kmh;
    both(
        out,
        "noise_slope_bands",
        &format!("Which bands carry the group's slopes a ({lo}-{hi} km/h): energy share times band slope"),
        &refs,
        (900, 320 * c.receivers.len() as u32 + 60),
    )
}

/// The pass-by time histories (`noise.history@v`): per receiver, the whole train's F-weighted
/// L_pAF(t) of each source at every plot speed (a panel each); and the total's band levels
/// against time at the first 7.5 m receiver at 350 km/h (or the first plot speed).
pub(crate) fn history_figures(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    out: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    use crate::study::noise::export::receiver_history;
    use crate::study::noise::history::level_db;
    use crate::study::noise::nodes::LEVEL_SOURCES;
    use rnpipe_noise::history::f_weighted;
    let c = &study.config;
    let train = 0;
    let mut files = vec![];
    let built = |v: f64, r: &str| receiver_history(graph, store, v, r, train).ok();
    for r in &c.receivers {
        let panels: Vec<(String, Vec<Curve>)> = c
            .noise
            .plot_speeds_kmh
            .iter()
            .filter_map(|v| built(*v, &r.name).map(|h| (*v, h)))
            .map(|(v, h)| {
                let t = h.axis.times();
                let levels: Vec<Vec<f64>> = h
                    .mean_square_a
                    .iter()
                    .map(|m| f_weighted(m, h.axis).into_iter().map(level_db).collect())
                    .collect();
                // Down to 40 dB below the maximum, where the train is far.
                let floor = levels[0].iter().copied().fold(f64::MIN, f64::max) - 40.0;
                let curves = LEVEL_SOURCES
                    .iter()
                    .zip(&levels)
                    .map(|(name, l)| {
                        let pts = t.iter().zip(l).map(|(t, x)| (*t, x.max(floor))).collect();
                        (name.to_string(), pts)
                    })
                    .collect();
                (format!("{v} km/h, L_pAF dB(A)"), curves)
            })
            .collect();
        if panels.is_empty() {
            continue;
        }
        let refs = linear_panels(&panels);
        files.extend(both_x(
            out,
            &format!("noise_history_{}", r.name),
            &format!(
                "Pass-by of the whole train at {} (F weighting; t = 0: the front passes)",
                r.name
            ),
            ("time t (s)", false),
            &refs,
            (900, 300 * panels.len() as u32 + 60),
        )?);
    }
    let near = c
        .receivers
        .iter()
        .find(|r| (r.distance_m - 7.5).abs() < 1e-9)
        .or(c.receivers.first());
    let speed = [350.0]
        .into_iter()
        .chain(c.noise.plot_speeds_kmh.iter().copied())
        .find(|v| c.study.speeds_kmh.contains(v));
    if let (Some(r), Some(v)) = (near, speed) {
        if let Some(h) = built(v, &r.name) {
            files.extend(spectrogram(&h, v, out)?);
        }
    }
    Ok(files)
}

/// The total's A-weighted, F-weighted band levels against time and band (a colour map).
fn spectrogram(
    h: &crate::study::noise::history::ReceiverHistory,
    speed_kmh: f64,
    out: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    use crate::study::chart::require_font;
    use crate::study::noise::history::level_db;
    use plotters::prelude::*;
    use rnpipe_noise::history::f_weighted;
    let levels: Vec<Vec<f64>> = h
        .total_bands_a
        .iter()
        .map(|m| f_weighted(m, h.axis).into_iter().map(level_db).collect())
        .collect();
    let top = levels.iter().flatten().copied().fold(f64::MIN, f64::max);
    let (t0, t1) = (h.axis.start, h.axis.at(h.axis.len - 1));
    // The time span where the total is within 30 dB of its maximum, plus a margin.
    let total: Vec<f64> = (0..h.axis.len)
        .map(|i| h.total_bands_a.iter().map(|b| b[i]).sum::<f64>())
        .map(level_db)
        .collect();
    let tmax = total.iter().copied().fold(f64::MIN, f64::max);
    let inside: Vec<f64> = (0..h.axis.len)
        .filter(|i| total[*i] > tmax - 30.0)
        .map(|i| h.axis.at(i))
        .collect();
    let (a, b) = (
        inside.first().copied().unwrap_or(t0),
        inside.last().copied().unwrap_or(t1),
    );
    let pad = 0.1 * (b - a);
    let (a, b) = ((a - pad).max(t0), (b + pad).min(t1));
    let edges: Vec<(f64, f64)> = h
        .bands_exact_hz
        .iter()
        .map(|f| (f * 10f64.powf(-0.05), f * 10f64.powf(0.05)))
        .collect();
    let title = format!(
        "Band levels L_pAF of the whole train at {}, {speed_kmh} km/h (dB(A))",
        h.receiver.name
    );
    let map = Spectrogram {
        title,
        levels,
        edges,
        span: (a, b),
        top,
        axis: h.axis,
    };
    require_font()?;
    let svg = out.join("noise_spectrogram.svg");
    map.draw(SVGBackend::new(&svg, (900, 600)).into_drawing_area())?;
    let png = out.join("noise_spectrogram.png");
    crate::study::chart::png(&png, (900, 600), |root| map.draw(root))?;
    Ok(vec![svg, png])
}

/// A colour map of band levels against time.
struct Spectrogram {
    title: String,
    /// `[band][time]` dB.
    levels: Vec<Vec<f64>>,
    /// Band edges (Hz).
    edges: Vec<(f64, f64)>,
    /// The time span drawn (s).
    span: (f64, f64),
    /// The top of the colour scale (dB).
    top: f64,
    axis: rnpipe_noise::history::TimeAxis,
}

impl Spectrogram {
    fn draw<DB: plotters::prelude::DrawingBackend>(
        &self,
        root: plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), FigureError>
    where
        DB::ErrorType: 'static,
    {
        use plotters::prelude::*;
        root.fill(&WHITE).map_err(drawing)?;
        let (plot, bar) = root.split_horizontally(800);

        let colour = |db: f64| crate::study::chart::viridis(db, self.top, 50.0);
        let f_lo = self.edges.first().map(|e| e.0).unwrap_or(10.0);
        let f_hi = self.edges.last().map(|e| e.1).unwrap_or(10_000.0);
        let mut chart = ChartBuilder::on(&plot)
            .caption(&self.title, ("sans-serif", 15))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(56)
            .build_cartesian_2d(self.span.0..self.span.1, (f_lo..f_hi).log_scale())
            .map_err(drawing)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("time t (s), t = 0: the front passes")
            .y_desc("1/3-octave band (Hz)")
            .y_label_formatter(&|f| format!("{f:.0}"))
            .draw()
            .map_err(drawing)?;
        let step = self.axis.step;
        let cells = (0..self.axis.len)
            .filter(|i| (self.span.0..=self.span.1).contains(&self.axis.at(*i)))
            .flat_map(|i| {
                let t = self.axis.at(i);
                self.edges.iter().enumerate().map(move |(k, e)| (t, k, *e))
            });
        chart
            .draw_series(cells.map(|(t, k, (lo, hi))| {
                let i = ((t - self.axis.start) / step).round() as usize;
                Rectangle::new(
                    [(t, lo), (t + step, hi)],
                    colour(self.levels[k][i]).filled(),
                )
            }))
            .map_err(drawing)?;
        crate::study::chart::colour_bar(&bar, self.top, 50.0)?;
        root.present().map_err(drawing)
    }
}
