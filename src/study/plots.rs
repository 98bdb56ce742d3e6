//! Figures, as SVG and PNG: every stage's (each in its folder's `figures.rs`), written in the
//! order of [`super::STAGES`], and the sweep's.

use super::chart::{both_x, linear_panels, Curve};
use crate::runner::Graph;
use crate::store::Store;
use crate::study::chart::FigureError;
use crate::study::loaded::LoadedStudy;
use std::path::{Path, PathBuf};

/// Write every figure whose artifacts are in the store, each stage's in the order of
/// [`super::STAGES`]; returns the files written.
pub fn write_figures(
    study: &LoadedStudy,
    graph: &Graph,
    store: &Store,
    out: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    std::fs::create_dir_all(out).map_err(|source| FigureError::Write {
        path: out.to_path_buf(),
        source,
    })?;
    let mut files = vec![];
    for s in &super::STAGES {
        files.extend((s.figures)(study, graph, store, out)?);
    }
    Ok(files)
}

/// The sweep's figure (`rnpipe sweep`): per receiver, the total overall L_Aeq of every study
/// against the swept parameter ([`super::sweep::Results::curves`]).
pub fn sweep_figure(
    out: &Path,
    xlabel: (&str, bool),
    panels: &[(String, Vec<Curve>)],
) -> Result<Vec<PathBuf>, FigureError> {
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
