//! Stage 6, rolling noise (Section II.F): `rnpipe-noise` bound to the runner.
//!
//! `config.rs` is the stage's sections of `pipeline.toml`, `check.rs` their checks, `graph.rs`
//! its nodes with their parameters, `nodes.rs` its stages, `export.rs` its public tables and
//! `figures.rs` its figures; [`STAGE`] lists them for [`crate::study::STAGES`]. Stage 6 also
//! has the stages `history.rs` (the pass-by time histories) and `wheel_transfer.rs` (the wheel's
//! band integrals per unit source), `power.rs` (the track's sound power), `fit.rs` (Table 2's level–speed fits) and `ranking.rs`
//! (Section III.E's source ranking, as band-by-band checks).

pub mod audio;
pub mod check;
pub mod cnossos;
pub mod config;
pub mod export;
pub mod figures;
pub mod fit;
pub mod graph;
pub mod history;
pub mod listening;
pub mod nodes;
pub mod power;
pub mod ranking;
pub mod wav;
pub mod wheel_transfer;

use crate::study::stage::{col, dim, shared, Layout, PublicTable, StageEntry};
use crate::study::table::ExportFlag;

/// Stage 6.
/// The unit of an A-weighted sound pressure level.
const LEVEL: &str = "dB(A) re 20 uPa";
/// The unit of a roughness level.
const ROUGHNESS: &str = "dB re 1 um";
/// The unit of a sound power level.
const POWER: &str = "dB re 1 pW";
/// The unit of CNOSSOS-EU's transfer functions L_H: sound power per axle for 1 um of roughness.
const TRANSFER: &str = "dB re 1 pW/um^2 per axle";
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
        PublicTable {
            name: "cnossos",
            build: cnossos::cnossos_table,
            options: &[],
            layout: Layout {
                dims: &[dim("speed_kmh", "speed"), dim("band_hz", "band")],
                complex: "",
                columns: &[
                    shared::SPEED,
                    shared::BAND,
                    col("wavelength_m", "m", "roughness wavelength of the band's centre, lambda = V / f (CNOSSOS-EU 2.3.2)"),
                    col("l_r_tot_db", ROUGHNESS, "total effective roughness L_R,TOT that drove the study in the band: the contact-filtered roughness harmonics of forces@v"),
                    col("l_r_spectrum_db", ROUGHNESS, "L_R,TOT by the directive's route: the combined rail and wheel spectrum minus the contact filter at lambda"),
                    col("l_w_tr_db", POWER, "the track's sound power per vehicle L_W,0,TR (both rails and the slab, track.power@v)"),
                    col("l_w_veh_db", POWER, "the wheels' sound power per vehicle L_W,0,VEH (both wheels of each axle)"),
                    col("l_h_tr_db", TRANSFER, "track transfer function L_H,TR = L_W,0,TR - L_R,TOT - 10 lg N_a, per axle"),
                    col("l_h_veh_db", TRANSFER, "vehicle transfer function L_H,VEH = L_W,0,VEH - L_R,TOT - 10 lg N_a, per axle"),
                    col("l_h_tr_mean_db", TRANSFER, "L_H,TR averaged (in dB) over the study speeds: the speed-independent transfer function of a map"),
                    col("l_h_veh_mean_db", TRANSFER, "L_H,VEH averaged (in dB) over the study speeds"),
                    col("recombined_tr_db", POWER, "the directive's formula L_R,TOT + L_H,TR + 10 lg N_a: equals l_w_tr_db"),
                    col("recombined_veh_db", POWER, "the directive's formula L_R,TOT + L_H,VEH + 10 lg N_a: equals l_w_veh_db"),
                    col("spectrum_error_db", "dB", "l_r_spectrum_db - l_r_tot_db: what reading the roughness from the spectra adds to both sources"),
                    col("mean_tr_error_db", "dB", "L_R,TOT + l_h_tr_mean_db + 10 lg N_a - L_W,0,TR: what the speed-averaged transfer function misses"),
                    col("mean_veh_error_db", "dB", "the same for the vehicle"),
                    col("track_static_share", "1", "share of the track's power from the static load's parametric excitation, which no roughness drives"),
                ],
            },
        },
    ],
    figures: figures::figures,
};
