//! What every public table shares: the [`Table`] of named columns the writers take, the
//! options of `rnpipe export`, its errors, and reading a node's artifact for it.

use super::usage_error;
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
