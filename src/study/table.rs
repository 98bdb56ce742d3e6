//! What every public table shares: the [`Table`] of named columns the writers take, the
//! options of `rnpipe export`, its errors, and reading a node's artifact for it.

use crate::config::{ConfigError, ConfigErrors};
use crate::runner::Graph;
use crate::store::{Artifact, Store};
use crate::study::loaded::LoadedStudy;

/// A table of named columns: real values, or names (a column with labels holds indices into
/// them, and the writers write the names: `receiver = 7.5m_3.5m`, `source = wheel`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    /// Column names.
    pub columns: Vec<String>,
    /// Rows.
    pub rows: Vec<Vec<f64>>,
    /// The names of the named columns, by column index.
    pub labels: std::collections::BTreeMap<usize, Vec<String>>,
}

impl Table {
    /// Column `column` holds indices into `names`: write the names.
    pub fn with_labels(mut self, column: &str, names: Vec<String>) -> Table {
        let i = self
            .columns
            .iter()
            .position(|c| c == column)
            .expect("a column of the table");
        self.labels.insert(i, names);
        self
    }

    /// The name in row `r`, column `c`, if the column is named; an index outside its names is
    /// an error naming the place.
    pub fn label(&self, r: usize, c: usize) -> Result<Option<&str>, String> {
        let Some(names) = self.labels.get(&c) else {
            return Ok(None);
        };
        let v = self.rows[r][c];
        names
            .get(v as usize)
            .filter(|_| v >= 0.0 && v.fract() == 0.0)
            .map(|s| Some(s.as_str()))
            .ok_or_else(|| format!("row {r}, column {}: no name {v}", self.columns[c]))
    }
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
    /// The speeds of a fit (`noise.fit`).
    pub speeds: Option<SpeedSelection>,
    /// A receiver by name (`noise.history`, `noise.history_bands`).
    pub receiver: Option<String>,
}

/// An option of `rnpipe export`, as a public table declares the ones it reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExportFlag {
    /// `--speed-kmh`.
    Speed,
    /// `--loading`.
    Loading,
    /// `--at`.
    At,
    /// `--x-prime`.
    XPrime,
    /// `--frequency-hz`.
    Frequency,
    /// `--order`.
    Order,
    /// `--group`.
    Group,
    /// `--rail`.
    Rail,
    /// `--speeds`.
    Speeds,
    /// `--receiver`.
    Receiver,
}

impl ExportFlag {
    /// The flag as typed.
    pub const fn flag(self) -> &'static str {
        match self {
            ExportFlag::Speed => "--speed-kmh",
            ExportFlag::Loading => "--loading",
            ExportFlag::At => "--at",
            ExportFlag::XPrime => "--x-prime",
            ExportFlag::Frequency => "--frequency-hz",
            ExportFlag::Order => "--order",
            ExportFlag::Group => "--group",
            ExportFlag::Rail => "--rail",
            ExportFlag::Speeds => "--speeds",
            ExportFlag::Receiver => "--receiver",
        }
    }
}

impl ExportOptions {
    /// The options given.
    pub fn given(&self) -> Vec<ExportFlag> {
        use ExportFlag::*;
        [
            (self.speed_kmh.is_some(), Speed),
            (self.loading.is_some(), Loading),
            (self.at.is_some(), At),
            (self.x_prime.is_some(), XPrime),
            (self.frequency_hz.is_some(), Frequency),
            (self.order.is_some(), Order),
            (self.group.is_some(), Group),
            (self.rail.is_some(), Rail),
            (self.speeds.is_some(), Speeds),
            (self.receiver.is_some(), Receiver),
        ]
        .into_iter()
        .filter_map(|(given, f)| given.then_some(f))
        .collect()
    }
}

/// Which study speeds a fit uses: a list, or every study speed in a closed range.
#[derive(Clone, Debug, PartialEq)]
pub enum SpeedSelection {
    /// These speeds (km/h), each a study speed.
    List(Vec<f64>),
    /// The study speeds in `[lo, hi]` (km/h).
    Range(f64, f64),
}

impl SpeedSelection {
    /// Parse `200,250,300` or `200..400` (km/h).
    pub fn parse(text: &str) -> Result<Self, String> {
        let num = |s: &str| -> Result<f64, String> {
            s.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite() && *v > 0.0)
                .ok_or_else(|| format!("`{s}` is not a speed in km/h"))
        };
        if let Some((lo, hi)) = text.split_once("..") {
            let (lo, hi) = (num(lo)?, num(hi)?);
            if lo >= hi {
                return Err(format!("the range {lo}..{hi} is empty"));
            }
            return Ok(SpeedSelection::Range(lo, hi));
        }
        let v = text.split(',').map(num).collect::<Result<Vec<_>, _>>()?;
        Ok(SpeedSelection::List(v))
    }

    /// The study speeds it selects, in study order; a listed speed that is not a study speed is
    /// an error naming it.
    pub fn select(&self, study_speeds: &[f64]) -> Result<Vec<f64>, String> {
        let is_study = |v: f64| study_speeds.iter().any(|s| (s - v).abs() < 1e-9);
        match self {
            SpeedSelection::List(v) => {
                if let Some(x) = v.iter().find(|x| !is_study(**x)) {
                    return Err(format!(
                        "{x} km/h is not a study speed (study.speeds_kmh = {study_speeds:?})"
                    ));
                }
                Ok(study_speeds
                    .iter()
                    .copied()
                    .filter(|s| v.iter().any(|x| (s - x).abs() < 1e-9))
                    .collect())
            }
            SpeedSelection::Range(lo, hi) => Ok(study_speeds
                .iter()
                .copied()
                .filter(|s| *s >= lo - 1e-9 && *s <= hi + 1e-9)
                .collect()),
        }
    }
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

/// An error in the user's request (not the configuration): exit code 2 at the CLI.
pub fn usage_error(field: &str, value: &str, message: &str) -> ConfigErrors {
    ConfigErrors(vec![ConfigError {
        origin: None,
        field: field.into(),
        value: value.into(),
        message: message.into(),
    }])
}
