//! Stage 6, rolling noise (Section II.F): `rnpipe-noise` bound to the runner.
//!
//! `config.rs` is the stage's sections of `pipeline.toml`, `check.rs` their checks, `graph.rs`
//! its nodes with their parameters, `nodes.rs` its stages, `export.rs` its public tables and
//! `figures.rs` its figures; [`STAGE`] lists them for [`crate::study::STAGES`]. Stage 6 also
//! has the stages `history.rs` (the pass-by time histories) and `wheel_transfer.rs` (the wheel's
//! band integrals per unit source), `fit.rs` (Table 2's level–speed fits) and `ranking.rs`
//! (Section III.E's source ranking, as band-by-band checks).

pub mod check;
pub mod config;
pub mod export;
pub mod figures;
pub mod fit;
pub mod graph;
pub mod history;
pub mod nodes;
pub mod ranking;
pub mod wheel_transfer;

use crate::study::stage::{PublicTable, StageEntry};
use crate::study::table::ExportFlag;

/// Stage 6.
pub const STAGE: StageEntry = StageEntry {
    name: "noise",
    add_nodes: graph::add_nodes,
    check: check::check,
    tables: &[
        PublicTable {
            name: "noise.bands",
            build: export::noise_table,
            options: &[ExportFlag::Speed, ExportFlag::Group],
        },
        PublicTable {
            name: "noise.overall",
            build: export::noise_table,
            options: &[ExportFlag::Speed, ExportFlag::Group],
        },
        PublicTable {
            name: "noise.history",
            build: export::history_table,
            options: &[ExportFlag::Speed, ExportFlag::Group, ExportFlag::Receiver],
        },
        PublicTable {
            name: "noise.history_bands",
            build: export::history_table,
            options: &[ExportFlag::Speed, ExportFlag::Group, ExportFlag::Receiver],
        },
        PublicTable {
            name: "noise.fit",
            build: export::noise_table,
            options: &[ExportFlag::Speed, ExportFlag::Group, ExportFlag::Speeds],
        },
        PublicTable {
            name: "noise.slope_bands",
            build: export::noise_table,
            options: &[ExportFlag::Speed, ExportFlag::Group, ExportFlag::Speeds],
        },
    ],
    figures: figures::figures,
};
