//! Figures, as SVG and PNG: every stage's (each in its folder's `figures.rs`), written in the
//! order of the paper's steps, and the sweep's.

use super::chart::{both_x, linear_panels, Curve};
use super::interaction::figures::force_figures;
use super::noise::figures::{history_figures, noise_figures};
use super::track::figures::track_figures;
use super::track_radiation::figures::radiation_figures;
use super::wheel_radiation::figures::wheel_figures;
use super::wheelset::figures::wheelset_figures;
use super::LoadedStudy;
use crate::runner::Graph;
use crate::store::Store;
use std::path::{Path, PathBuf};

/// Write every figure whose artifacts are in the store; returns the files written.
pub fn write_figures(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    out: &Path,
) -> Result<Vec<PathBuf>, String> {
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let mut files = track_figures(study, graph, store, out)?;
    files.extend(wheelset_figures(study, graph, store, out)?);
    files.extend(force_figures(study, graph, store, out)?);
    files.extend(radiation_figures(study, graph, store, out)?);
    files.extend(wheel_figures(study, graph, store, out)?);
    files.extend(noise_figures(study, graph, store, out)?);
    files.extend(history_figures(study, graph, store, out)?);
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
