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

use crate::study::stage::{col, dim, shared, Layout, PublicTable, StageEntry};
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
            layout: Layout {
                dims: &[dim("frequency_hz", "frequency")],
                complex: "receptance",
                columns: &[
                    shared::FREQUENCY,
                    col("re", "m/N", "the rail's receptance under the moving harmonic load, at x' ahead of it (Eq. 2)"),
                ],
            },
        },
        PublicTable {
            name: "track.decay",
            build: |_, g, st, _, _| export::decay_table(g, st),
            options: &[],
            layout: Layout {
                dims: &[dim("band_hz", "band")],
                complex: "",
                columns: &[
                    shared::BAND,
                    col("decay_db_per_m", "dB/m", "track decay rate of the rail's vertical vibration (EN 15461 from the transfer receptances)"),
                ],
            },
        },
        PublicTable {
            name: "track.slab_modes",
            build: |_, g, st, _, _| export::slab_modes_table(g, st),
            options: &[],
            layout: Layout {
                dims: &[],
                complex: "",
                columns: &[
                    col("mode", "1", "mode number, in order of frequency"),
                    col("frequency_free_hz", "Hz", "natural frequency of the free slab"),
                    col("frequency_on_ca_hz", "Hz", "natural frequency of the slab on its CA layer"),
                ],
            },
        },
    ],
    figures: figures::track_figures,
};
