//! Stage 1, the rotating wheelset (Section II.A): `rnpipe-wheelset` bound to the runner.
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

/// Stage 1.
pub const STAGE: StageEntry = StageEntry {
    name: "wheelset",
    add_nodes: graph::add_nodes,
    check: check::check,
    tables: &[
        PublicTable {
            name: "wheelset.receptance",
            build: |s, g, st, _, o| export::wheelset_receptance_table(s, g, st, o),
            options: &[ExportFlag::Speed],
        },
        PublicTable {
            name: "wheelset.modes",
            build: |s, g, st, _, o| export::wheelset_modes_table(s, g, st, o),
            options: &[ExportFlag::Speed],
        },
        PublicTable {
            name: "wheelset.surface_velocity",
            build: |s, g, st, _, o| export::surface_velocity_table(s, g, st, o),
            options: &[ExportFlag::Speed, ExportFlag::Frequency, ExportFlag::Order],
        },
    ],
    figures: figures::wheelset_figures,
};
