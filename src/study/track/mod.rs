//! Stage 2, track dynamics (Section II.B): `rnpipe-track` bound to the runner.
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

/// Stage 2.
pub const STAGE: StageEntry = StageEntry {
    name: "track",
    add_nodes: graph::add_nodes,
    check: check::check,
    tables: &[
        PublicTable {
            name: "track.receptance",
            build: |s, g, st, _, o| export::receptance_table(s, g, st, o),
            options: &[
                ExportFlag::Speed,
                ExportFlag::Loading,
                ExportFlag::At,
                ExportFlag::XPrime,
            ],
        },
        PublicTable {
            name: "track.decay",
            build: |_, g, st, _, _| export::decay_table(g, st),
            options: &[],
        },
        PublicTable {
            name: "track.slab_modes",
            build: |_, g, st, _, _| export::slab_modes_table(g, st),
            options: &[],
        },
    ],
    figures: figures::track_figures,
};
