//! What the study asks of a stage: the [`StageEntry`] each stage folder declares in its
//! `mod.rs`, listed once in [`super::STAGES`].
//!
//! From that list come the DAG ([`super::graph`]), the configuration's validation
//! ([`super::validate`]), the public tables of `rnpipe export` and its `--help`
//! ([`super::export`]), the figures ([`super::plots`]) and the architecture test's list of stage
//! folders.

use super::chart::FigureError;
use super::config::StudyConfig;
use super::loaded::LoadedStudy;
use super::table::{ExportError, ExportFlag, ExportOptions, Table};
use crate::config::Validator;
use crate::runner::{Graph, Node};
use crate::store::Store;
use std::path::{Path, PathBuf};

/// What the configuration's files tell before its values are checked.
#[derive(Clone, Copy, Debug)]
pub struct FileFacts {
    /// The wavelength range of the roughness data (m).
    pub roughness_range_m: (f64, f64),
}

/// Builds a public table: the study, its graph, the store, the table's name, the options.
pub type TableFn =
    fn(&LoadedStudy, &Graph, &Store, &str, &ExportOptions) -> Result<Table, ExportError>;

/// Writes figures: the study, its graph, the store, the folder; the files written.
pub type FiguresFn = fn(&LoadedStudy, &Graph, &Store, &Path) -> Result<Vec<PathBuf>, FigureError>;

/// A public table (`rnpipe export NAME`) and the function that builds it.
#[derive(Clone, Copy)]
pub struct PublicTable {
    /// The table's name (`track.receptance`).
    pub name: &'static str,
    /// Builds it.
    pub build: TableFn,
    /// The options of `rnpipe export` it reads; any other given is a usage error.
    pub options: &'static [ExportFlag],
    /// What its columns are: dimensions, units, complex pairs (for labelled arrays).
    pub layout: Layout,
}

/// How a public table's rows read as labelled arrays (the Python package's `xarray.Dataset`).
///
/// An *array table* names the columns that index its rows (`dims`, outermost first), each with
/// the name of its axis in the artifacts (`frequency_hz` indexes `frequency`): each combination
/// of their values occurs at most once, and every other column is a variable over those
/// dimensions. A *row table* (`dims` empty) is a list of records. A pair of columns
/// `X_re`, `X_im` is one complex variable `X`; the bare pair `re`, `im` is the variable named
/// by `complex`.
#[derive(Clone, Copy, Debug)]
pub struct Layout {
    /// The index columns of an array table and their axes, outermost first; empty for a row
    /// table.
    pub dims: &'static [Dim],
    /// The name of the complex variable of the bare `re`, `im` columns ("" if none).
    pub complex: &'static str,
    /// Every column's unit and meaning; a name `*suffix` covers every column ending so.
    pub columns: &'static [Column],
}

/// A dimension of an array table: the column that holds its coordinates and the axis it is (as
/// the artifacts name it: `frequency`, `band`, `receiver`, `time`).
#[derive(Clone, Copy, Debug)]
pub struct Dim {
    /// The column (`frequency_hz`).
    pub column: &'static str,
    /// The axis (`frequency`).
    pub axis: &'static str,
}

/// Shorthand for a [`Dim`].
pub const fn dim(column: &'static str, axis: &'static str) -> Dim {
    Dim { column, axis }
}

/// A column of a public table: its unit (SI, `1` when dimensionless, "" for names) and what it
/// is, with the paper's equation where there is one.
#[derive(Clone, Copy, Debug)]
pub struct Column {
    /// The column (`frequency_hz`), or `*suffix` for every column ending in `suffix`.
    pub name: &'static str,
    /// Its unit.
    pub unit: &'static str,
    /// What it is.
    pub about: &'static str,
}

/// Shorthand for a [`Column`].
pub const fn col(name: &'static str, unit: &'static str, about: &'static str) -> Column {
    Column { name, unit, about }
}

/// The columns that several public tables share, described once.
pub mod shared {
    use super::{col, Column};

    /// `frequency_hz`.
    pub const FREQUENCY: Column = col("frequency_hz", "Hz", "frequency");
    /// `band_hz`.
    pub const BAND: Column = col("band_hz", "Hz", "1/3-octave band centre frequency");
    /// `receiver`.
    pub const RECEIVER: Column = col("receiver", "", "the receiver's name ([[receivers]])");
    /// `speed_kmh`.
    pub const SPEED: Column = col("speed_kmh", "km/h", "train speed");
    /// `source`.
    pub const SOURCE: Column = col("source", "", "total, wheel, rail or slab");
    /// `time_s`.
    pub const TIME: Column = col(
        "time_s",
        "s",
        "time, 0 when the train's middle passes the receiver",
    );
}

impl Layout {
    /// The description of `column` (for `X_re` and `X_im`, the one of `X_re`); `None` if the
    /// layout does not name it.
    pub fn column(&self, column: &str) -> Option<&Column> {
        self.columns
            .iter()
            .find(|c| match c.name.strip_prefix('*') {
                Some(suffix) => column.ends_with(suffix),
                None => c.name == column,
            })
    }
}

/// A stage of the study: the paper's step, bound to the pipeline.
#[derive(Clone, Copy)]
pub struct StageEntry {
    /// Its folder under `src/study` (`track`).
    pub name: &'static str,
    /// Appends its nodes, each with its parameters from the configuration.
    pub add_nodes: fn(&LoadedStudy, &mut Vec<Node>),
    /// Checks its sections' values (and what they must agree on with the rest).
    pub check: fn(&mut Validator<'_>, &StudyConfig, &FileFacts),
    /// Its public tables.
    pub tables: &'static [PublicTable],
    /// Writes its figures whose artifacts are in the store into a folder; the files written.
    pub figures: FiguresFn,
}
