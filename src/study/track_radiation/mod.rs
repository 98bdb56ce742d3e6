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

use crate::study::stage::{col, dim, shared, Column, Dim, Layout, PublicTable, StageEntry};
use crate::study::table::ExportFlag;

/// The index of both transfer tables: frequency, wavenumber, receiver.
const TRANSFER_DIMS: &[Dim] = &[
    dim("frequency_hz", "frequency"),
    dim("beta_per_m", "beta"),
    dim("receiver", "receiver"),
];

/// `beta_per_m`.
const BETA: Column = col("beta_per_m", "rad/m", "wavenumber beta along the track");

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
                dims: TRANSFER_DIMS,
                complex: "transfer",
                columns: &[
                    shared::FREQUENCY,
                    BETA,
                    shared::RECEIVER,
                    col("re", "Pa s/m", "rail sound transfer function: pressure per unit vertical velocity amplitude of the rail's travelling wave (2.5D BEM, Section II.E)"),
                ],
            },
        },
        PublicTable {
            name: "track.sstf",
            build: export::transfer_table,
            options: &[ExportFlag::Frequency, ExportFlag::Order, ExportFlag::Rail],
            layout: Layout {
                dims: TRANSFER_DIMS,
                complex: "transfer",
                columns: &[
                    shared::FREQUENCY,
                    BETA,
                    shared::RECEIVER,
                    col("re", "Pa s/m", "slab sound transfer function: pressure per unit vertical velocity amplitude of the slab's travelling wave (Rayleigh integral, Section II.E)"),
                ],
            },
        },
    ],
    figures: figures::radiation_figures,
};
