//! Stage 6's public tables: `noise.bands`, `noise.overall`, `noise.fit`, `noise.slope_bands`,
//! `noise.history`, `noise.history_bands`.

use crate::runner::Graph;
use crate::store::Store;
use crate::study::config::StudyConfig;
use crate::study::ids::PerSpeed;
use crate::study::loaded::LoadedStudy;
use crate::study::noise::history::{histories, level_db, ReceiverHistory};
use crate::study::noise::nodes::ReceiverLevels;
use crate::study::noise::nodes::LEVEL_SOURCES;
use crate::study::receivers::part_id;
use crate::study::table::usage_error;
use crate::study::table::{
    artifact, st, study_speed, ExportError, ExportOptions, SpeedSelection, Table,
};
use rnpipe_noise::history::f_weighted;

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
    let speeds: Vec<f64> = all.iter().map(|x| x.0).collect();
    let mut t = noise_rows(study, all, name, opts)?;
    if name == "noise.overall" {
        add_passby_quantities(&mut t, study, graph, store, &speeds, set)?;
    }
    let t = t.with_labels("receiver", receivers.collect());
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

/// The receiver asked for by name (`--receiver`; default the study's first), which must be one
/// of the study's.
pub(crate) fn study_receiver<'a>(
    study: &'a LoadedStudy,
    asked: Option<&'a str>,
) -> Result<&'a str, ExportError> {
    let names: Vec<&str> = study
        .config
        .receivers
        .iter()
        .map(|r| r.name.as_str())
        .collect();
    let receiver = asked.unwrap_or(names[0]);
    if names.contains(&receiver) {
        Ok(receiver)
    } else {
        Err(ExportError::Usage(usage_error(
            "--receiver",
            receiver,
            &format!("the study's receivers are {}", names.join(", ")),
        )))
    }
}

/// The history of one speed and receiver (`noise.history@v/<receiver>`) for pass-by set `set`.
pub fn receiver_history(
    graph: &Graph,
    store: &Store,
    speed_kmh: f64,
    receiver: &str,
    set: usize,
) -> Result<ReceiverHistory, ExportError> {
    let id = part_id(&PerSpeed::History.at(speed_kmh), receiver);
    let a = artifact(graph, store, &id)?;
    histories(&a.payload, set).map_err(st)
}

/// `noise.overall`'s ISO 3095 columns: L_pAFmax, L_pAeq,Tp and TEL of each source, from the
/// histories of each row's speed and receiver (rows by speed, then receiver).
fn add_passby_quantities(
    t: &mut Table,
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    speeds: &[f64],
    set: usize,
) -> Result<(), ExportError> {
    let receivers = &study.config.receivers;
    for what in ["lpafmax", "lpaeq_tp", "tel"] {
        for source in LEVEL_SOURCES {
            t.columns.push(format!("{source}_{what}_dba"));
        }
    }
    let mut i = 0;
    for v in speeds {
        for r in receivers {
            let h = receiver_history(graph, store, *v, &r.name, set)?;
            let row = &mut t.rows[i];
            row.extend(h.quantities.iter().map(|q| q.lpafmax));
            row.extend(h.quantities.iter().map(|q| q.lpaeq_tp));
            row.extend(h.quantities.iter().map(|q| q.tel));
            i += 1;
        }
    }
    Ok(())
}

/// `noise.history` (the F-weighted L_pAF(t) of each source) and `noise.history_bands` (the
/// total's A-weighted band levels at every time) at one speed and receiver.
pub(crate) fn history_table(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    name: &str,
    opts: &ExportOptions,
) -> Result<Table, ExportError> {
    let set = passby_set(study, opts)?;
    let v = study_speed(study, opts, "the histories are")?;
    let receiver = study_receiver(study, opts.receiver.as_deref())?;
    let h = receiver_history(graph, store, v, receiver, set)?;
    let times = h.axis.times();
    let cols = |c: &[&str]| c.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    if name == "noise.history" {
        let fast = h.mean_square_a.clone().map(|m| f_weighted(&m, h.axis));
        let rows = times
            .iter()
            .enumerate()
            .map(|(i, t)| {
                let mut row = vec![*t];
                row.extend(fast.iter().map(|f| level_db(f[i])));
                row
            })
            .collect();
        return Ok(Table {
            columns: cols(&["time_s", "total_dba", "wheel_dba", "rail_dba", "slab_dba"]),
            rows,
            labels: Default::default(),
        });
    }
    let mut rows = vec![];
    for (i, t) in times.iter().enumerate() {
        for (b, f) in h.bands_hz.iter().enumerate() {
            rows.push(vec![*t, *f, level_db(h.total_bands_a[b][i])]);
        }
    }
    Ok(Table {
        columns: cols(&["time_s", "band_hz", "total_dba"]),
        rows,
        labels: Default::default(),
    })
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
