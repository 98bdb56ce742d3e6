//! Stage 3's figures: roughness and contact filter (Fig. 7), the forces (Figs. 11-13).

use crate::runner::Graph;
use crate::store::Store;
use crate::study::chart::FigureError;
use crate::study::chart::{both, both_x};
use crate::study::loaded::LoadedStudy;
use std::path::{Path, PathBuf};

/// Figs. 7, 11, 12 and 13: roughness, single-wheelset forces at two speeds, four wheelsets vs
/// one and their ratio.
pub(crate) fn force_figures(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    out: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    let c = &study.config;
    let mut files = vec![];
    let read = |v: f64| -> Option<crate::store::Artifact> {
        let key = graph.key(&crate::study::ids::PerSpeed::Forces.at(v)).ok()?;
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
