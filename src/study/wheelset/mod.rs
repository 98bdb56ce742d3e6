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

use crate::study::stage::{col, dim, shared, Layout, PublicTable, StageEntry};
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
            layout: Layout {
                dims: &[dim("frequency_hz", "frequency")],
                complex: "",
                columns: &[
                    shared::FREQUENCY,
                    col("a11_re", "m/N", "vertical point receptance at a contact, rotating wheelset (Section II.A)"),
                    col("a21_re", "m/N", "vertical cross receptance: the other contact per unit force at this one"),
                    col("sym_re", "m/N", "a11 + a21: both contacts loaded in phase"),
                    col("anti_re", "m/N", "a11 - a21: the contacts loaded in antiphase"),
                ],
            },
        },
        PublicTable {
            name: "wheelset.modes",
            build: |s, g, st, _, o| export::wheelset_modes_table(s, g, st, o),
            options: &[ExportFlag::Speed],
            layout: Layout {
                dims: &[],
                complex: "",
                columns: &[
                    shared::SPEED,
                    col("order", "1", "circumferential order n >= 0"),
                    col("index", "1", "mode index within the order"),
                    col("f0_hz", "Hz", "natural frequency, not rotating"),
                    col("f_minus_hz", "Hz", "rotating-frame frequency of the forward wave (order +n)"),
                    col("f_plus_hz", "Hz", "rotating-frame frequency of the backward wave (order -n)"),
                    col("peak_low_hz", "Hz", "contact-frame peak f_minus + n Omega / 2 pi (Section III.B)"),
                    col("peak_high_hz", "Hz", "contact-frame peak f_plus - n Omega / 2 pi (Section III.B)"),
                    col("energy_r", "1", "fraction of the kinetic energy in radial motion"),
                    col("energy_y", "1", "fraction of the kinetic energy in axial motion"),
                    col("energy_theta", "1", "fraction of the kinetic energy in circumferential motion"),
                ],
            },
        },
        PublicTable {
            name: "wheelset.surface_velocity",
            build: |s, g, st, _, o| export::surface_velocity_table(s, g, st, o),
            options: &[ExportFlag::Speed, ExportFlag::Frequency, ExportFlag::Order],
            layout: Layout {
                dims: &[dim("order", "order"), dim("node", "node")],
                complex: "",
                columns: &[
                    col("order", "1", "circumferential order n in the contact-fixed frame"),
                    col("node", "1", "boundary node of the cross-section"),
                    col("r_m", "m", "radial coordinate of the node"),
                    col("y_m", "m", "axial coordinate of the node"),
                    col("normal_r", "1", "radial component of the outward unit normal"),
                    col("normal_y", "1", "axial component of the outward unit normal"),
                    col("sym_re", "m/(s N)", "outward normal velocity per unit contact forces in phase (v_n of v = sum v_n e^{in(theta - theta_c)})"),
                    col("anti_re", "m/(s N)", "outward normal velocity per unit contact forces in antiphase"),
                ],
            },
        },
    ],
    figures: figures::wheelset_figures,
};
