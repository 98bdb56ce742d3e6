//! What every public table shares: the [`Table`] of named columns the writers take, the
//! options of `rnpipe export`, its errors, and reading a node's artifact for it.

use super::{usage_error, LoadedStudy};
use crate::config::ConfigErrors;
use crate::runner::Graph;
use crate::store::{Artifact, Store};

/// A table of named real columns.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    /// Column names.
    pub columns: Vec<String>,
    /// Rows.
    pub rows: Vec<Vec<f64>>,
}

/// The loading case of `--loading`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum LoadingCase {
    /// Both rails loaded in phase.
    Sym,
    /// The rails loaded in antiphase.
    Anti,
    /// One rail loaded: the half-sum of the two cases (`track.receptance` only).
    Single,
}

/// The vibrating rail of `--rail`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum RailChoice {
    /// The rail nearer the receivers.
    Right,
    /// The far rail.
    Left,
}

/// Options of `rnpipe export`.
#[derive(Clone, Debug, Default)]
pub struct ExportOptions {
    /// Load speed (km/h).
    pub speed_kmh: Option<f64>,
    /// Loading case (default sym).
    pub loading: Option<LoadingCase>,
    /// Load position at t = 0.
    pub at: Option<String>,
    /// Distance ahead of the load (m).
    pub x_prime: Option<f64>,
    /// Frequency (Hz).
    pub frequency_hz: Option<f64>,
    /// Circumferential order.
    pub order: Option<i32>,
    /// Force group.
    pub group: Option<String>,
    /// Vibrating rail (default right).
    pub rail: Option<RailChoice>,
}

/// Why an export failed.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// The request is wrong (exit code 2).
    #[error("{0}")]
    Usage(ConfigErrors),
    /// The artifact is not there (build first).
    #[error("{0}")]
    NotBuilt(String),
    /// The artifact is unreadable.
    #[error("{0}")]
    Store(String),
    /// A quantity evaluated from a stored model could not be computed.
    #[error("{0}")]
    Compute(String),
}

/// The artifact of `node` in the current configuration (not built: a message saying how).
pub fn artifact(graph: &Graph, store: &Store, node: &str) -> Result<Artifact, ExportError> {
    let key = graph
        .key(node)
        .map_err(|e| ExportError::Usage(usage_error("NODE", node, &e.to_string())))?;
    store.read(key).map_err(|e| match e {
        crate::store::StoreError::Missing(_) => ExportError::NotBuilt(format!(
            "{node} is not built for this configuration; run `rnpipe build --only {node}`"
        )),
        other => ExportError::Store(other.to_string()),
    })
}

/// An unreadable artifact.
pub fn st(e: impl std::fmt::Display) -> ExportError {
    ExportError::Store(e.to_string())
}

pub(crate) fn speed_arg(opts: &ExportOptions) -> Result<f64, ExportError> {
    let v = opts.speed_kmh.unwrap_or(0.0);
    if !(v.is_finite() && (0.0..=600.0).contains(&v)) {
        return Err(ExportError::Usage(usage_error(
            "--speed-kmh",
            &v.to_string(),
            "must lie in [0, 600] km/h",
        )));
    }
    Ok(v)
}

/// `--speed-kmh` (default: the first study speed), which must be a study speed.
pub(crate) fn study_speed(
    study: &LoadedStudy,
    opts: &ExportOptions,
    what: &str,
) -> Result<f64, ExportError> {
    let speeds = &study.config.study.speeds_kmh;
    let speed = opts.speed_kmh.unwrap_or(speeds[0]);
    if speeds.iter().any(|v| (v - speed).abs() < 1e-9) {
        Ok(speed)
    } else {
        Err(ExportError::Usage(usage_error(
            "--speed-kmh",
            &speed.to_string(),
            &format!("{what} computed at the study speeds: {speeds:?}"),
        )))
    }
}

/// `--loading sym|anti` (default sym) as 0 or 1.
pub(crate) fn loading_index(opts: &ExportOptions) -> Result<usize, ExportError> {
    match opts.loading.unwrap_or(LoadingCase::Sym) {
        LoadingCase::Sym => Ok(0),
        LoadingCase::Anti => Ok(1),
        LoadingCase::Single => Err(ExportError::Usage(usage_error(
            "--loading",
            "single",
            "must be sym or anti (single is for track.receptance)",
        ))),
    }
}
