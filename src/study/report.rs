//! `rnpipe report`: a self-contained folder (`index.html`, `report.md`, the figures as SVG and
//! PNG) that regenerates the paper's Figs. 7–13 and 15–18 and Table 2 from the artifacts in the
//! store, with the configuration and the artifact keys behind every figure and table.

use super::chart::FigureError;
use super::config::StudyConfig;
use super::ids::PerSpeed;
use super::noise::export::noise_levels;
use super::noise::fit::{fit_slopes, paper_slopes, slopes, Sweep, PAPER_FIG16};
use super::noise::nodes::ReceiverLevels;
use super::table::ExportOptions;
use crate::runner::Graph;
use crate::store::Store;
use crate::study::loaded::LoadedStudy;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What a figure shows and which nodes it is drawn from (node-id prefixes).
const FIGURES: [(&str, &str, &[&str]); 21] = [
    (
        "roughness",
        "Fig. 7: combined roughness and the contact filter",
        &[PerSpeed::Forces.prefix()],
    ),
    (
        "wheelset_mesh",
        "Fig. 6: the wheelset's cross-section mesh",
        &["wheelset.model"],
    ),
    (
        "wheelset_receptance",
        "Fig. 8: wheelset point receptance, not rotating, rotating, rigid",
        &[PerSpeed::WheelsetReceptance.prefix()],
    ),
    (
        "wheelset_campbell",
        "Contact-frame resonances of the rotating wheelset over speed",
        &["wheelset.model"],
    ),
    (
        "track_point_receptance",
        "Fig. 9: rail receptance under stationary and moving loads",
        &[PerSpeed::PointReceptance.prefix()],
    ),
    (
        "track_decay",
        "Track decay rate (EN 15461 method)",
        &["track.decay"],
    ),
    (
        "wheel_power",
        "Fig. 10: sound power of one wheel per unit force",
        &[PerSpeed::WheelPower.prefix(), "wheel.radiation"],
    ),
    (
        "wheel_radiation_efficiency",
        "Radiation efficiency of the wheel",
        &[PerSpeed::WheelPower.prefix()],
    ),
    (
        "wheel_power_models",
        "Wheel power: BEM against the per-mode efficiency model",
        &[PerSpeed::WheelPower.prefix()],
    ),
    (
        "forces_single",
        "Fig. 11: wheel/rail force of a single wheelset",
        &[PerSpeed::Forces.prefix()],
    ),
    (
        "forces_group",
        "Figs. 12-13: four wheelsets against one",
        &[PerSpeed::Forces.prefix()],
    ),
    (
        "track_rail_radiation_ratio",
        "Radiation ratio of the rail at beta = 0",
        &["track.rail_boundary"],
    ),
    (
        "noise_train_bands",
        "Fig. 15: 1/3-octave L_Aeq over the train's passing time",
        &[PerSpeed::Noise.prefix()],
    ),
    (
        "noise_train_overall",
        "Fig. 16: overall L_Aeq of the train against speed",
        &[PerSpeed::Noise.prefix()],
    ),
    (
        "noise_group_overall",
        "Fig. 17 and Table 2: the group's overall levels by source",
        &[PerSpeed::Noise.prefix()],
    ),
    (
        "noise_group_bands",
        "Fig. 18: the group's band spectra by source",
        &[PerSpeed::Noise.prefix()],
    ),
    (
        "noise_slope_bands",
        "Which bands carry the slopes of Table 2 (noise.slope_bands)",
        &[PerSpeed::Noise.prefix()],
    ),
    (
        "noise_source_ranking",
        "Fig. 18's source ranking band by band: wheel − rail and the slab against the louder, 350 km/h",
        &[PerSpeed::Noise.prefix()],
    ),
    (
        "noise_history",
        "Pass-by time history of the whole train (ISO 3095: L_pAF(t), F weighting) by source",
        &[PerSpeed::History.prefix()],
    ),
    (
        "noise_spectrogram",
        "The whole train's A-weighted band levels against time (F weighting)",
        &[PerSpeed::History.prefix()],
    ),
    (
        "cnossos_transfer",
        "CNOSSOS-EU transfer functions L_H,TR and L_H,VEH of the study's track and vehicle",
        &[PerSpeed::TrackPower.prefix(), PerSpeed::WheelPower.prefix()],
    ),
];

/// Findings of Section III.E.3 computed from the band levels of one receiver: where the slab
/// matters, where the rail and the wheel dominate.
pub fn findings(l: &ReceiverLevels) -> Vec<String> {
    let nb = l.bands_hz.len();
    let [_, w, r, s] = &l.bands_dba;
    let mut out = vec![];
    // The slab is "significant" where it is within 3 dB of the loudest source.
    let slab_sig: Vec<f64> = (0..nb)
        .filter(|&b| s[b] >= w[b].max(r[b]) - 3.0)
        .map(|b| l.bands_hz[b])
        .collect();
    match slab_sig.last() {
        Some(f) => out.push(format!(
            "slab within 3 dB of the loudest source up to {f} Hz"
        )),
        None => out.push("slab never within 3 dB of the loudest source".into()),
    }
    let slab_over_rail = (0..nb).rev().find(|&b| s[b] > r[b]).map(|b| l.bands_hz[b]);
    if let Some(f) = slab_over_rail {
        out.push(format!("slab above the rail up to {f} Hz"));
    }
    let rail_top: Vec<f64> = (0..nb)
        .filter(|&b| r[b] >= w[b] && r[b] >= s[b])
        .map(|b| l.bands_hz[b])
        .collect();
    if let (Some(a), Some(b)) = (rail_top.first(), rail_top.last()) {
        out.push(format!(
            "rail the loudest in {} bands between {a} and {b} Hz",
            rail_top.len()
        ));
    }
    // Wheel from some band to the top.
    let mut k = nb;
    while k > 0 && w[k - 1] >= r[k - 1] && w[k - 1] >= s[k - 1] {
        k -= 1;
    }
    if k < nb {
        out.push(format!(
            "wheel the loudest from {} Hz upwards",
            l.bands_hz[k]
        ));
    }
    let o = &l.overall_dba;
    let dom = if o[1] >= o[2] && o[1] >= o[3] {
        "wheel"
    } else if o[2] >= o[3] {
        "rail"
    } else {
        "slab"
    };
    out.push(format!(
        "overall: {dom} dominant (wheel {:.1}, rail {:.1}, slab {:.1} dB(A))",
        o[1], o[2], o[3]
    ));
    out
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Why the report was not written.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// An artifact in the store fails its verification.
    #[error("{node}: {source}; {fate}")]
    Unreadable {
        /// The node.
        node: String,
        /// What the store found.
        source: Box<crate::store::StoreError>,
        /// What became of it: moved to quarantine, or why not.
        fate: String,
    },
    /// A figure was not written.
    #[error(transparent)]
    Figure(#[from] FigureError),
    /// The noise levels could not be read.
    #[error("the report cannot read the noise levels: {0}")]
    Levels(super::table::ExportError),
    /// A pass-by file could not be made.
    #[error("the report's pass-by files: {0}")]
    Audio(String),
    /// A file could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
}

/// Write the report into `dir`; returns the files written.
pub fn write(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    variants: &[super::differences::Variant],
    dir: &Path,
) -> Result<Vec<PathBuf>, ReportError> {
    refuse_unreadable(graph, store)?;
    let mut files = super::plots::write_figures(study, graph, store, dir)?;
    let c = &study.config;
    let opts = ExportOptions::default();
    let mut sweeps: Vec<Option<Sweep>> = vec![];
    for set in 0..2 {
        sweeps.push(match noise_levels(study, graph, store, &opts, set) {
            Ok(sw) => Some(sw),
            Err(super::table::ExportError::NotBuilt(_)) => None,
            Err(e) => return Err(ReportError::Levels(e)),
        });
    }
    let mut md = String::new();
    let _ = writeln!(md, "# rnpipe report: {}\n", c.study.name);
    let _ = writeln!(
        md,
        "Configuration: `{}`. Every number and figure below is read from the artifact store; the artifact keys are listed at the end.\n",
        study.source
    );
    md.push_str(&table2(c, &sweeps[1]));
    md.push_str(&overall_levels(c, &sweeps));
    md.push_str(&findings_section(c, &sweeps[1]));
    md.push_str(&passby_section(c, graph, store, &sweeps[0]));
    let listening = super::noise::listening::listening(study, graph, store, dir)
        .map_err(|e| ReportError::Audio(e.to_string()))?;
    md.push_str(&listening.markdown);
    files.extend(listening.files);
    md.push_str(&cnossos_section(study, graph, store));
    md.push_str(&super::differences::section(study, graph, store, variants));
    let (fig_md, fig_html) = figure_sections(graph, &files);
    md.push_str(&fig_md);
    md.push_str(&unusual_values(study));
    md.push_str(&artifacts(c, graph, store));
    let html = html_page(c, &md, &listening.html, &fig_html);
    let index = dir.join("index.html");
    let summary = dir.join("report.md");
    for (p, text) in [(&index, &html), (&summary, &md)] {
        let tmp = p.with_extension("tmp");
        let write = |path: &Path, source| ReportError::Write {
            path: path.to_path_buf(),
            source,
        };
        std::fs::write(&tmp, text).map_err(|e| write(&tmp, e))?;
        std::fs::rename(&tmp, p).map_err(|e| write(p, e))?;
    }
    files.push(index);
    files.push(summary);
    Ok(files)
}

/// Every artifact of the graph that is present must verify: a section is left out only when its
/// nodes are not built, never because an artifact is unreadable. A corrupt one is quarantined
/// (the next build rebuilds it) and the report fails naming it.
fn refuse_unreadable(graph: &Graph, store: &Store) -> Result<(), ReportError> {
    for n in graph.nodes() {
        let Ok(key) = graph.key(&n.id) else { continue };
        if !store.exists(key) {
            continue;
        }
        if let Err(e) = store.verify(key) {
            let fate = if !matches!(e, crate::store::StoreError::Corrupt { .. }) {
                "run `rnpipe build` to rebuild it".to_string()
            } else {
                match store.quarantine(key) {
                    Ok(()) => "moved to quarantine, run `rnpipe build` to rebuild it".into(),
                    Err(q) => {
                        format!("left in place ({q}); a build on a writable store rebuilds it")
                    }
                }
            };
            return Err(ReportError::Unreadable {
                node: n.id.clone(),
                source: Box::new(e),
                fate,
            });
        }
    }
    Ok(())
}

/// Table 2: the slopes a of the group's levels against lg V, with the paper's beside them.
fn table2(c: &StudyConfig, group: &Option<Sweep>) -> String {
    let mut md = String::new();
    let [lo, hi] = c.noise.fit_range_kmh;
    let _ = writeln!(
        md,
        "## Table 2: a in L = a lg V + b (four-wheelset group, L_Aeq over 9.5 m / V, the study speeds in {lo}-{hi} km/h)\n"
    );
    match group.as_ref().and_then(|sw| fit_slopes(c, sw)) {
        Some((a, speeds)) => {
            let _ = writeln!(md, "| receiver | | total | wheel | rail | slab |");
            let _ = writeln!(md, "|---|---|---|---|---|---|");
            for (r, rec) in c.receivers.iter().enumerate() {
                let _ = writeln!(
                    md,
                    "| {} | rnpipe | {:.1} | {:.1} | {:.1} | {:.1} |",
                    rec.name, a[r][0], a[r][1], a[r][2], a[r][3]
                );
                if let Some(p) = paper_slopes(rec) {
                    let _ = writeln!(
                        md,
                        "| {} | paper | {} | {} | {} | {} |",
                        rec.name, p[0], p[1], p[2], p[3]
                    );
                }
            }
            let speeds: Vec<String> = speeds.iter().map(|v| format!("{v}")).collect();
            let _ = writeln!(md, "\nSpeeds (km/h): {}.", speeds.join(", "));
        }
        None => {
            let _ = writeln!(
                md,
                "Not available: build `noise@<v>kmh` for at least two speeds in noise.fit_range_kmh."
            );
        }
    }
    md
}

/// The overall levels of the group and of the train, and the Fig. 16 slope.
fn overall_levels(c: &StudyConfig, sweeps: &[Option<Sweep>]) -> String {
    let mut md = String::new();
    for (set, name) in [
        (1usize, "four-wheelset group (9.5 m / V)"),
        (0, "whole train (train.length_m / V)"),
    ] {
        let Some(sw) = &sweeps[set] else { continue };
        let _ = writeln!(md, "\n## Overall L_Aeq, {name}, dB(A)\n");
        let _ = writeln!(
            md,
            "| receiver | speed (km/h) | total | wheel | rail | slab |"
        );
        let _ = writeln!(md, "|---|---|---|---|---|---|");
        for (v, recs) in sw {
            for (r, l) in recs.iter().enumerate() {
                let o = l.overall_dba;
                let _ = writeln!(
                    md,
                    "| {} | {v} | {:.1} | {:.1} | {:.1} | {:.1} |",
                    c.receivers[r].name, o[0], o[1], o[2], o[3]
                );
            }
        }
        if set == 0 && sw.len() >= 2 {
            let a = slopes(sw);
            for (r, rec) in c.receivers.iter().enumerate() {
                let _ = writeln!(md, "\nFig. 16 slope at {}: a = {:.1} (paper, 25 m / 1.2 m: {} predicted, {} measured).", rec.name, a[r][0], PAPER_FIG16.0, PAPER_FIG16.1);
            }
        }
    }
    md
}

/// The ISO 3095 quantities of the whole train's pass-by at every speed and receiver, from the
/// time histories, beside the paper's L_Aeq over the passing time.
fn passby_section(c: &StudyConfig, graph: &Graph, store: &Store, train: &Option<Sweep>) -> String {
    use super::noise::export::receiver_history;
    let mut md = String::new();
    let _ = writeln!(
        md,
        "\n## Pass-by of the whole train (ISO 3095:2013), dB(A)\n\n\
         From the time histories `noise.history@<v>kmh/<receiver>` (t = 0 when the front passes; \
         Tp = train.length_m / V): L_pAFmax, the maximum of the F-weighted level; L_pAeq,Tp, over \
         Tp from the front to the end passing the receiver; TEL, the history's whole energy over \
         Tp; and L_Aeq,T, the pass-by spectrum's energy over Tp (the tables above), which TEL \
         equals but for the energy outside the history's window.\n"
    );
    let _ = writeln!(
        md,
        "| receiver | speed (km/h) | L_pAFmax total | wheel | rail | slab | L_pAeq,Tp | TEL | L_Aeq,T |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|");
    let mut rows = 0;
    for v in &c.study.speeds_kmh {
        for (r, rec) in c.receivers.iter().enumerate() {
            let Ok(h) = receiver_history(graph, store, *v, &rec.name, 0) else {
                continue;
            };
            let q = &h.quantities;
            let leq = train
                .as_ref()
                .and_then(|sw| sw.iter().find(|x| x.0 == *v))
                .map(|x| format!("{:.1}", x.1[r].overall_dba[0]))
                .unwrap_or_else(|| "-".into());
            let _ = writeln!(
                md,
                "| {} | {v} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {leq} |",
                rec.name,
                q[0].lpafmax,
                q[1].lpafmax,
                q[2].lpafmax,
                q[3].lpafmax,
                q[0].lpaeq_tp,
                q[0].tel
            );
            rows += 1;
        }
    }
    if rows == 0 {
        let _ = writeln!(
            md,
            "\nNot available: build `noise.history@<v>kmh/<receiver>`."
        );
    }
    md
}

/// The study's CNOSSOS-EU source terms (`rnpipe export cnossos`): the transfer functions'
/// means over the study speeds, their spread, and what reading the roughness from the spectra
/// changes, per band.
fn cnossos_section(study: &LoadedStudy, graph: &Graph, store: &Store) -> String {
    use super::noise::cnossos::{cnossos_table, COLUMNS};
    let mut md = String::new();
    let _ = writeln!(
        md,
        "\n## CNOSSOS-EU source terms (rnpipe export cnossos)\n\n\
         The track's and the vehicle's transfer functions L_H (dB re 1 pW/µm² per axle; the \
         directive's L_W,0 = L_R,TOT + L_H + 10 lg N_a, N_a = {} axles per vehicle) derived from \
         the study's sound powers and the roughness that drove them: their mean over the study \
         speeds, the spread over the speeds (largest minus smallest), and the largest difference \
         between the roughness read from the spectra at λ = V/f and the study's harmonics.\n",
        study.config.train.axles_per_vehicle
    );
    let Ok(t) = cnossos_table(study, graph, store, "cnossos", &ExportOptions::default()) else {
        let _ = writeln!(
            md,
            "Not available: build `track.power@<v>kmh` and `wheel.power@<v>kmh`."
        );
        return md;
    };
    let col = |name: &str| COLUMNS.iter().position(|c| *c == name).expect("a column");
    let _ = writeln!(
        md,
        "| band (Hz) | L_H,TR mean | spread | L_H,VEH mean | spread | spectrum − study (dB) |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|");
    let mut bands: Vec<f64> = t.rows.iter().map(|r| r[col("band_hz")]).collect();
    bands.sort_by(f64::total_cmp);
    bands.dedup();
    for b in bands {
        let rows: Vec<&Vec<f64>> = t.rows.iter().filter(|r| r[col("band_hz")] == b).collect();
        let spread = |name: &str| {
            let v = rows.iter().map(|r| r[col(name)]);
            v.clone().fold(f64::MIN, f64::max) - v.fold(f64::MAX, f64::min)
        };
        let worst = rows
            .iter()
            .map(|r| r[col("spectrum_error_db")])
            .fold(0.0, |a: f64, x| if x.abs() > a.abs() { x } else { a });
        let _ = writeln!(
            md,
            "| {b} | {:.1} | {:.1} | {:.1} | {:.1} | {worst:+.2} |",
            rows[0][col("l_h_tr_mean_db")],
            spread("l_h_tr_db"),
            rows[0][col("l_h_veh_mean_db")],
            spread("l_h_veh_db"),
        );
    }
    md
}

/// Section III.E.3's findings at the highest plot speed.
fn findings_section(c: &StudyConfig, group: &Option<Sweep>) -> String {
    let mut md = String::new();
    if let Some(sw) = group {
        let v = c
            .noise
            .plot_speeds_kmh
            .iter()
            .copied()
            .filter(|v| sw.iter().any(|s| s.0 == *v))
            .fold(f64::NAN, f64::max);
        if let Some((_, recs)) = sw.iter().find(|s| s.0 == v) {
            let _ = writeln!(md, "\n## Findings (Section III.E.3), group at {v} km/h\n");
            for (r, l) in recs.iter().enumerate() {
                let _ = writeln!(
                    md,
                    "- **{}**: {}",
                    c.receivers[r].name,
                    findings(l).join("; ")
                );
            }
        }
    }
    md
}

/// Every figure with its caption and the keys of the nodes it is drawn from, as Markdown and
/// as HTML.
fn figure_sections(graph: &Graph, files: &[PathBuf]) -> (String, String) {
    let mut md = String::new();
    let _ = writeln!(md, "\n## Figures\n");
    let mut fig_html = String::new();
    let mut stems: Vec<String> = files
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "svg"))
        .filter_map(|p| p.file_stem().map(|s| s.to_string_lossy().to_string()))
        .collect();
    stems.sort_by_key(|s| {
        FIGURES
            .iter()
            .position(|f| s.starts_with(f.0))
            .unwrap_or(usize::MAX)
    });
    for stem in &stems {
        let (caption, prefixes) = FIGURES
            .iter()
            .find(|f| stem.starts_with(f.0))
            .map(|f| (f.1, f.2))
            .unwrap_or(("", &[]));
        let keys: Vec<String> = graph
            .nodes()
            .iter()
            // Whole-study nodes, and the parts of those without a merge (the histories): any
            // other per-receiver part is in its merge's key.
            .filter(|n| {
                (!n.id.contains('/') || n.id.starts_with(PerSpeed::History.prefix()))
                    && prefixes.iter().any(|p| n.id.starts_with(p))
            })
            .filter_map(|n| {
                graph
                    .key(&n.id)
                    .ok()
                    .map(|k| format!("{} {}", n.id, &k[..12.min(k.len())]))
            })
            .collect();
        let _ = writeln!(
            md,
            "### {stem}\n\n{caption}\n\n![{stem}]({stem}.png)\n\nFrom: {}\n",
            keys.join(", ")
        );
        let _ = writeln!(
            fig_html,
            "<figure><img src=\"{stem}.svg\" alt=\"{stem}\"><figcaption><b>{}</b>: {}<br><small>From: {}</small></figcaption></figure>",
            html_escape(stem),
            html_escape(caption),
            html_escape(&keys.join(", "))
        );
    }
    (md, fig_html)
}

/// The configuration's warnings: "Values outside the usual range", each with its field, value,
/// usual range and where it was set (nothing when there are none).
fn unusual_values(study: &LoadedStudy) -> String {
    if study.warnings.is_empty() {
        return String::new();
    }
    let mut md = String::from(
        "\n## Values outside the usual range\n\nPossible, but unusual: each was accepted with a warning at load and is recorded in the metadata of the artifacts built under it.\n\n| field | value | why it is unusual | set in |\n|---|---|---|---|\n",
    );
    for w in &study.warnings {
        let origin = w.origin.as_ref().map(|o| o.to_string()).unwrap_or_default();
        let _ = writeln!(
            md,
            "| `{}` | {} | {} | {} |",
            w.field,
            w.value.replace('|', "/"),
            w.message.replace('|', "/"),
            origin.replace('|', "/")
        );
    }
    md
}

/// The artifact keys and the configuration.
fn artifacts(c: &StudyConfig, graph: &Graph, store: &Store) -> String {
    let mut md = String::new();
    let _ = writeln!(
        md,
        "\n## Artifacts\n\n| node | key | in store |\n|---|---|---|"
    );
    for n in graph.nodes() {
        if let Ok(k) = graph.key(&n.id) {
            let _ = writeln!(
                md,
                "| {} | {} | {} |",
                n.id,
                k,
                if store.exists(k) { "yes" } else { "no" }
            );
        }
    }
    let config = toml::to_string(&c).unwrap_or_default();
    let _ = writeln!(md, "\n## Configuration\n\n```toml\n{config}```");
    md
}

/// The HTML page: the Markdown's tables re-rendered simply, figures inline.
fn html_page(c: &StudyConfig, md: &str, audio_html: &str, fig_html: &str) -> String {
    let mut html = String::new();
    let _ = write!(
        html,
        "<!doctype html><html><head><meta charset=\"utf-8\"><title>rnpipe report: {}</title><style>body{{font-family:sans-serif;max-width:1000px;margin:auto;padding:1em}}table{{border-collapse:collapse}}td,th{{border:1px solid #999;padding:2px 8px}}img{{max-width:100%}}figure{{margin:2em 0}}pre{{background:#f4f4f4;padding:1em;overflow:auto}}</style></head><body>",
        html_escape(&c.study.name)
    );
    html.push_str(&markdown_to_html(&md_without_figures(md)));
    if !audio_html.is_empty() {
        html.push_str("<h2>Listening: L_pAF(t) and the pass-by</h2>");
        html.push_str(audio_html);
    }
    html.push_str("<h2>Figures</h2>");
    html.push_str(fig_html);
    html.push_str("</body></html>\n");
    html
}

/// The Markdown without its figure section (the HTML shows the figures itself).
fn md_without_figures(md: &str) -> String {
    match (md.find("\n## Figures"), md.find("\n## Artifacts")) {
        (Some(a), Some(b)) => format!("{}{}", &md[..a], &md[b..]),
        _ => md.to_string(),
    }
}

/// The small Markdown subset the report writes: headings, pipe tables, lists, code fences and
/// paragraphs.
fn markdown_to_html(md: &str) -> String {
    let mut out = String::new();
    let mut in_table = false;
    let mut in_code = false;
    let mut in_list = false;
    for line in md.lines() {
        if line.starts_with("```") {
            out.push_str(if in_code { "</pre>" } else { "<pre>" });
            in_code = !in_code;
            continue;
        }
        if in_code {
            out.push_str(&html_escape(line));
            out.push('\n');
            continue;
        }
        let inline = |s: &str| {
            let e = html_escape(s);
            let mut o = String::new();
            for (i, part) in e.split("**").enumerate() {
                if i % 2 == 1 {
                    let _ = write!(o, "<b>{part}</b>");
                } else {
                    o.push_str(part);
                }
            }
            o.split('`')
                .enumerate()
                .map(|(i, p)| {
                    if i % 2 == 1 {
                        format!("<code>{p}</code>")
                    } else {
                        p.to_string()
                    }
                })
                .collect::<String>()
        };
        if line.starts_with('|') {
            if line.starts_with("|---") {
                continue;
            }
            if !in_table {
                out.push_str("<table>");
                in_table = true;
            }
            let cells: Vec<&str> = line.trim_matches('|').split('|').collect();
            out.push_str("<tr>");
            for c in cells {
                let _ = write!(out, "<td>{}</td>", inline(c.trim()));
            }
            out.push_str("</tr>");
            continue;
        } else if in_table {
            out.push_str("</table>");
            in_table = false;
        }
        if let Some(item) = line.strip_prefix("- ") {
            if !in_list {
                out.push_str("<ul>");
                in_list = true;
            }
            let _ = write!(out, "<li>{}</li>", inline(item));
            continue;
        } else if in_list {
            out.push_str("</ul>");
            in_list = false;
        }
        if let Some(h) = line.strip_prefix("### ") {
            let _ = write!(out, "<h3>{}</h3>", inline(h));
        } else if let Some(h) = line.strip_prefix("## ") {
            let _ = write!(out, "<h2>{}</h2>", inline(h));
        } else if let Some(h) = line.strip_prefix("# ") {
            let _ = write!(out, "<h1>{}</h1>", inline(h));
        } else if !line.trim().is_empty() {
            let _ = write!(out, "<p>{}</p>", inline(line));
        }
    }
    if in_table {
        out.push_str("</table>");
    }
    if in_list {
        out.push_str("</ul>");
    }
    out
}
