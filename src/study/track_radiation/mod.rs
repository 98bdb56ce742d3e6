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

use crate::study::stage::{col, dim, Layout, PublicTable, StageEntry};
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
            layout: Layout {
                dims: &[dim("frequency_hz", "frequency"), dim("beta_per_m", "beta"), dim("receiver", "receiver")],
                complex: "transfer",
                columns: &[
                    col("frequency_hz", "Hz", "frequency"),
                    col("beta_per_m", "rad/m", "wavenumber beta along the track"),
                    col("receiver", "", "the receiver's name ([[receivers]])"),
                    col("re", "Pa s/m", "rail sound transfer function: pressure per unit vertical velocity amplitude of the rail's travelling wave (2.5D BEM, Section II.E)"),
                ],
            },
        },
        PublicTable {
            name: "track.sstf",
            build: export::transfer_table,
            options: &[ExportFlag::Frequency, ExportFlag::Order, ExportFlag::Rail],
            layout: Layout {
                dims: &[dim("frequency_hz", "frequency"), dim("beta_per_m", "beta"), dim("receiver", "receiver")],
                complex: "transfer",
                columns: &[
                    col("frequency_hz", "Hz", "frequency"),
                    col("beta_per_m", "rad/m", "wavenumber beta along the track"),
                    col("receiver", "", "the receiver's name ([[receivers]])"),
                    col("re", "Pa s/m", "slab sound transfer function: pressure per unit vertical velocity amplitude of the slab's travelling wave (Rayleigh integral, Section II.E)"),
                ],
            },
        },
    ],
    figures: figures::radiation_figures,
};
