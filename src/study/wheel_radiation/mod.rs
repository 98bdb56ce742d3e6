//! Stage 4, wheel radiation (Section II.D): the wheel part of `rnpipe-radiation` bound to the runner.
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

/// Stage 4.
pub const STAGE: StageEntry = StageEntry {
    name: "wheel_radiation",
    add_nodes: graph::add_nodes,
    check: check::check,
    tables: &[PublicTable {
        name: "wheel.power",
        build: |s, g, st, _, o| export::wheel_power_table(s, g, st, o),
        options: &[ExportFlag::Speed, ExportFlag::Loading, ExportFlag::Order],
        layout: Layout {
            dims: &[dim("frequency_hz", "frequency")],
            complex: "",
            columns: &[
                shared::FREQUENCY,
                col("power_w", "W/N^2", "sound power of one wheel per unit squared contact force, from the axisymmetric BEM (Section II.D)"),
                col("radiation_efficiency", "1", "radiation efficiency of the wheel"),
            ],
        },
    }],
    figures: figures::wheel_figures,
};
