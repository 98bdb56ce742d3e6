//! Stage 3, wheel/rail interaction (Section II.C): `rnpipe-interaction` bound to the runner.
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

use crate::study::stage::{col, dim, shared, Layout, PublicTable, StageEntry};
use crate::study::table::ExportFlag;

/// Stage 3.
pub const STAGE: StageEntry = StageEntry {
    name: "interaction",
    add_nodes: graph::add_nodes,
    check: check::check,
    tables: &[PublicTable {
        name: "forces",
        build: |s, g, st, _, o| export::forces_table(s, g, st, o),
        options: &[ExportFlag::Speed, ExportFlag::Loading, ExportFlag::Group],
        layout: Layout {
            dims: &[dim("wheelset", "wheelset"), dim("frequency_hz", "frequency")],
            complex: "force",
            columns: &[
                shared::FREQUENCY,
                col("wheelset", "m", "the wheelset's position along the train"),
                col("re", "N", "wheel/rail contact force of the harmonic, per wheelset (the Fourier-series method, Section II.C)"),
                col("abs", "N", "magnitude of the contact force"),
            ],
        },
    }],
    figures: figures::force_figures,
};
