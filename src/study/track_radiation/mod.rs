//! Stage 5, track radiation (Section II.E): the rail and slab parts of `rnpipe-radiation` bound to the runner.
//!
//! `config.rs` is the stage's sections of `pipeline.toml`, `check.rs` their checks, `graph.rs`
//! its nodes with their parameters, `nodes.rs` its stages, `export.rs` its public tables and
//! `figures.rs` its figures; [`STAGE`] lists them for [`crate::study::STAGES`].

pub mod check;
pub mod config;
pub mod export;
pub mod figures;
pub mod graph;
pub mod nodes;

use crate::study::stage::{PublicTable, StageEntry};
use crate::study::table::ExportFlag;

/// Stage 5.
pub const STAGE: StageEntry = StageEntry {
    name: "track_radiation",
    add_nodes: graph::add_nodes,
    check: check::check,
    tables: &[
        PublicTable {
            name: "track.rstf",
            build: export::transfer_table,
            options: &[ExportFlag::Frequency, ExportFlag::Order, ExportFlag::Rail],
        },
        PublicTable {
            name: "track.sstf",
            build: export::transfer_table,
            options: &[ExportFlag::Frequency, ExportFlag::Order, ExportFlag::Rail],
        },
    ],
    figures: figures::radiation_figures,
};
