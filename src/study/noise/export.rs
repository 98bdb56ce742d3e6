//! Stage 6's public tables: `noise.bands`, `noise.overall`, `noise.fit`, `noise.slope_bands`.

use crate::runner::Graph;
use crate::store::Store;
use crate::study::config::StudyConfig;
use crate::study::noise::nodes::ReceiverLevels;
use crate::study::table::{
    artifact, st, study_speed, ExportError, ExportOptions, SpeedSelection, Table,
};
use crate::study::{usage_error, LoadedStudy};

/// `--group train|group` of the noise tables (default `noise.passby`) as the set index.
pub fn passby_set(study: &LoadedStudy, opts: &ExportOptions) -> Result<usize, ExportError> {
    let g = opts
        .group
        .clone()
        .unwrap_or_else(|| study.config.noise.passby.name().to_string());
    crate::study::noise::nodes::SETS
        .iter()
        .position(|s| *s == g)
        .ok_or_else(|| {
            ExportError::Usage(usage_error(
                "--group",
                &g,
                "the noise tables' pass-by is train (the whole train, train.length_m / V) or group (the four wheelsets of train.group_positions_m)",
            ))
        })
}

/// Levels at every study speed (or `--speed-kmh`): `(speed_kmh, levels per receiver)`.
pub fn noise_levels(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    opts: &ExportOptions,
    set: usize,
) -> Result<Vec<(f64, Vec<crate::study::noise::nodes::ReceiverLevels>)>, ExportError> {
    let speeds = match opts.speed_kmh {
        Some(_) => vec![study_speed(study, opts, "noise is")?],
        None => study.config.study.speeds_kmh.clone(),
    };
    speeds
        .iter()
        .map(|v| {
            let a = artifact(graph, store, &crate::study::ids::PerSpeed::Noise.at(*v))?;
            Ok((
                *v,
                crate::study::noise::nodes::levels(&a.payload, set).map_err(st)?,
            ))
        })
        .collect()
}

/// The speeds `noise.fit` and Table 2 use by default: the study speeds in
/// `noise.fit_range_kmh`.
pub fn fit_selection(c: &StudyConfig) -> SpeedSelection {
    let [lo, hi] = c.noise.fit_range_kmh;
    SpeedSelection::Range(lo, hi)
}

/// `noise.bands`, `noise.overall` and `noise.fit`, the receivers and sources by name.
pub(crate) fn noise_table(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    name: &str,
    opts: &ExportOptions,
) -> Result<Table, ExportError> {
    let fits = name == "noise.fit" || name == "noise.slope_bands";
    if opts.speeds.is_some() && !fits {
        return Err(ExportError::Usage(usage_error(
            "--speeds",
            name,
            "only for noise.fit and noise.slope_bands (the other tables take --speed-kmh)",
        )));
    }
    let set = passby_set(study, opts)?;
    let all = noise_levels(study, graph, store, opts, set)?;
    let receivers = study.config.receivers.iter().map(|r| r.name.clone());
    let t = noise_rows(study, all, name, opts)?.with_labels("receiver", receivers.collect());
    Ok(if fits {
        let sources = crate::study::noise::nodes::LEVEL_SOURCES.map(String::from);
        t.with_labels("source", sources.to_vec())
    } else {
        t
    })
}

/// The rows of a noise table from the levels at each speed (receivers by index).
fn noise_rows(
    study: &LoadedStudy,
    all: Vec<(f64, Vec<ReceiverLevels>)>,
    name: &str,
    opts: &ExportOptions,
) -> Result<Table, ExportError> {
    let cols = |c: &[&str]| c.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let mut rows = vec![];
    match name {
        "noise.bands" => {
            for (v, recs) in &all {
                for (r, l) in recs.iter().enumerate() {
                    for (b, f) in l.bands_hz.iter().enumerate() {
                        let mut row = vec![r as f64, *v, *f];
                        row.extend(l.bands_dba.iter().map(|x| x[b]));
                        rows.push(row);
                    }
                }
            }
            Ok(Table {
                columns: cols(&[
                    "receiver",
                    "speed_kmh",
                    "band_hz",
                    "total_dba",
                    "wheel_dba",
                    "rail_dba",
                    "slab_dba",
                ]),
                rows,
                labels: Default::default(),
            })
        }
        "noise.overall" => {
            for (v, recs) in &all {
                for (r, l) in recs.iter().enumerate() {
                    let mut row = vec![r as f64, *v];
                    row.extend(l.overall_dba);
                    rows.push(row);
                }
            }
            Ok(Table {
                columns: cols(&[
                    "receiver",
                    "speed_kmh",
                    "total_dba",
                    "wheel_dba",
                    "rail_dba",
                    "slab_dba",
                ]),
                rows,
                labels: Default::default(),
            })
        }
        "noise.slope_bands" => {
            let all = fit_speeds(study, all, opts, name)?;
            let speeds: Vec<f64> = all.iter().map(|x| x.0).collect();
            for r in 0..all[0].1.len() {
                for q in 0..4 {
                    let bands: Vec<Vec<f64>> = (0..all[0].1[r].bands_hz.len())
                        .map(|b| all.iter().map(|x| x.1[r].bands_dba[q][b]).collect())
                        .collect();
                    let c = rnpipe_noise::levels::slope_contributions(&speeds, &bands);
                    for (f, x) in all[0].1[r].bands_hz.iter().zip(c) {
                        rows.push(vec![
                            r as f64,
                            q as f64,
                            *f,
                            x.share,
                            x.slope,
                            x.contribution,
                        ]);
                    }
                }
            }
            Ok(Table {
                columns: cols(&[
                    "receiver",
                    "source",
                    "band_hz",
                    "share",
                    "band_slope",
                    "contribution",
                ]),
                rows,
                labels: Default::default(),
            })
        }
        _ => {
            let all = fit_speeds(study, all, opts, name)?;
            let speeds: Vec<f64> = all.iter().map(|x| x.0).collect();
            for r in 0..all[0].1.len() {
                for q in 0..4 {
                    let l: Vec<f64> = all.iter().map(|x| x.1[r].overall_dba[q]).collect();
                    let (a, b) = rnpipe_noise::levels::fit_log_speed(&speeds, &l);
                    rows.push(vec![r as f64, q as f64, a, b]);
                }
            }
            Ok(Table {
                columns: cols(&["receiver", "source", "a", "b"]),
                rows,
                labels: Default::default(),
            })
        }
    }
}

/// The levels at the speeds of a fit: those of `--speeds`, else the study speeds in
/// `noise.fit_range_kmh`; at least two.
fn fit_speeds(
    study: &LoadedStudy,
    all: Vec<(f64, Vec<ReceiverLevels>)>,
    opts: &ExportOptions,
    name: &str,
) -> Result<Vec<(f64, Vec<ReceiverLevels>)>, ExportError> {
    let (field, selection) = match &opts.speeds {
        Some(s) => ("--speeds", s.clone()),
        None => ("noise.fit_range_kmh", fit_selection(&study.config)),
    };
    let chosen = selection
        .select(&study.config.study.speeds_kmh)
        .map_err(|e| ExportError::Usage(usage_error(field, &format!("{selection:?}"), &e)))?;
    let all: Vec<_> = all
        .into_iter()
        .filter(|(v, _)| chosen.iter().any(|c| (c - v).abs() < 1e-9))
        .collect();
    if all.len() < 2 {
        return Err(ExportError::Usage(usage_error(
            field,
            &format!("{selection:?}"),
            &format!(
                "{name} needs at least two speeds (and no --speed-kmh); the study speeds {:?} give {:?}",
                study.config.study.speeds_kmh, chosen
            ),
        )));
    }
    Ok(all)
}
