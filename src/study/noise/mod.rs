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

use crate::study::stage::{col, dim, shared, Layout, PublicTable, StageEntry};
use crate::study::table::ExportFlag;

/// Stage 6.
/// The unit of an A-weighted sound pressure level.
const LEVEL: &str = "dB(A) re 20 uPa";
/// The unit of a level's slope against lg V: dB(A) per decade of speed.
const SLOPE: &str = "dB(A) per decade of V";

pub const STAGE: StageEntry = StageEntry {
    name: "noise",
    add_nodes: graph::add_nodes,
    check: check::check,
    tables: &[
        PublicTable {
            name: "noise.bands",
            build: export::noise_table,
            options: &[ExportFlag::Speed, ExportFlag::Group],
            layout: Layout {
                dims: &[dim("speed_kmh", "speed"), dim("receiver", "receiver"), dim("band_hz", "band")],
                complex: "",
                columns: &[
                    shared::RECEIVER,
                    shared::SPEED,
                    shared::BAND,
                    col("*_dba", LEVEL, "A-weighted sound pressure level of the source at the receiver (Eqs. 30-31)"),
                ],
            },
        },
        PublicTable {
            name: "noise.overall",
            build: export::noise_table,
            options: &[ExportFlag::Speed, ExportFlag::Group],
            layout: Layout {
                dims: &[],
                complex: "",
                columns: &[
                    shared::RECEIVER,
                    shared::SPEED,
                    col("*_lpafmax_dba", LEVEL, "maximum A-weighted, F-weighted level of the pass-by (ISO 3095)"),
                    col("*_lpaeq_tp_dba", LEVEL, "A-weighted equivalent level over the pass-by time T_p (ISO 3095)"),
                    col("*_tel_dba", LEVEL, "transit exposure level (ISO 3095)"),
                    col("*_dba", LEVEL, "A-weighted sound pressure level of the source at the receiver (Eqs. 30-31)"),
                ],
            },
        },
        PublicTable {
            name: "noise.history",
            build: export::history_table,
            options: &[ExportFlag::Speed, ExportFlag::Group, ExportFlag::Receiver],
            layout: Layout {
                dims: &[dim("time_s", "time")],
                complex: "",
                columns: &[
                    shared::TIME,
                    col("*_dba", LEVEL, "A-weighted, F-weighted level L_pAF(t) of the source"),
                ],
            },
        },
        PublicTable {
            name: "noise.history_bands",
            build: export::history_table,
            options: &[ExportFlag::Speed, ExportFlag::Group, ExportFlag::Receiver],
            layout: Layout {
                dims: &[dim("time_s", "time"), dim("band_hz", "band")],
                complex: "",
                columns: &[
                    shared::TIME,
                    shared::BAND,
                    col("*_dba", LEVEL, "A-weighted, F-weighted band level of the whole train"),
                ],
            },
        },
        PublicTable {
            name: "noise.fit",
            build: export::noise_table,
            options: &[ExportFlag::Speed, ExportFlag::Group, ExportFlag::Speeds],
            layout: Layout {
                dims: &[],
                complex: "",
                columns: &[
                    shared::RECEIVER,
                    shared::SOURCE,
                    col("a", SLOPE, "slope of L = a lg(V / 1 km/h) + b over the fitted speeds (Table 2)"),
                    col("b", LEVEL, "intercept of the fit L = a lg(V / 1 km/h) + b (Table 2)"),
                ],
            },
        },
        PublicTable {
            name: "noise.slope_bands",
            build: export::noise_table,
            options: &[ExportFlag::Speed, ExportFlag::Group, ExportFlag::Speeds],
            layout: Layout {
                dims: &[dim("receiver", "receiver"), dim("source", "source"), dim("band_hz", "band")],
                complex: "",
                columns: &[
                    shared::RECEIVER,
                    shared::SOURCE,
                    shared::BAND,
                    col("share", "1", "the band's share of the overall energy, averaged over the fitted speeds"),
                    col("band_slope", SLOPE, "slope a of the band's own level-speed fit"),
                    col("contribution", SLOPE, "share times band slope: the band's part of the overall slope"),
                ],
            },
        },
    ],
    figures: figures::figures,
};
