//! Stage 6's part of the DAG: its nodes and their parameters from the configuration.

use super::nodes::*;
use crate::runner::Node;
use crate::study::config::StudyConfig;
use crate::study::loaded::LoadedStudy;
use crate::study::track::nodes::TrackModel;
use crate::study::{ids, outline, receivers, track, track_radiation};

/// Stage 6's nodes: each receiver's transfer table, the pass-by energies of each speed and
/// receiver, their merges, each speed's and receiver's time history, and the track's power
/// table and its sound power at each speed.
pub fn add_nodes(study: &LoadedStudy, nodes: &mut Vec<Node>) {
    use receivers::{merge_node, part_id};
    use track_radiation::nodes::{RSTF, SSTF};
    let c = &study.config;
    let model = &track::graph::track_model(c);
    let slab_inputs = track::graph::slab_inputs(model);
    let tp = noise_transfer_params(c, model);
    let receivers = study.receiver_points();
    // A receiver's tables: its rail and slab transfer functions, and the slab's modes.
    let tables = |name: &str| -> Vec<String> {
        let mut v = slab_inputs.to_vec();
        v.extend([part_id(RSTF, name), part_id(SSTF, name)]);
        v
    };
    // The receivers' transfer tables are built together: they share the track's waves.
    for r in &receivers {
        nodes.push(
            Node::typed(
                part_id(NOISE_TRANSFER, &r.name),
                TransferStage,
                &tp,
                tables(&r.name),
            )
            .batched(NOISE_TRANSFER),
        );
    }
    let mut power_inputs = slab_inputs.to_vec();
    power_inputs.push(track_radiation::nodes::POWER_GRAM.into());
    nodes.push(
        Node::typed(
            super::power::POWER_TRANSFER,
            TransferStage,
            &TransferParams {
                power: true,
                ..tp.clone()
            },
            power_inputs,
        )
        .batched(NOISE_TRANSFER),
    );
    let height = c.wheelset.running_radius_m
        + c.track.rail_height_above_slab_m
        + outline::height(&study.rail_outline);
    let wheel_source_m = [0.5 * c.track.rail_centre_distance_m, height];
    let left_wheels = c.noise.sides == crate::study::config::RailSide::Both;
    let ground = c.radiation.ground == crate::study::config::SlabGround::Rigid;
    for (v, bays) in c
        .study
        .speeds_kmh
        .iter()
        .zip(&c.study.bays_per_roughness_period)
    {
        let p = NoiseParams {
            transfer: tp.clone(),
            speed_m_per_s: v / 3.6,
            static_wheel_load_n: c.wheelset.static_wheel_load_n,
            passby_lengths_m: [c.train.length_m, group_extent(c)],
            static_rel_tol: 1e-3,
            wheel_source: c.noise.wheel_source,
        };
        let mut inputs = slab_inputs.to_vec();
        inputs.extend(super::power::inputs(*v));
        nodes.push(Node::typed(
            ids::PerSpeed::TrackPower.at(*v),
            super::power::TrackPowerStage,
            &super::power::PowerParams {
                transfer: tp.clone(),
                speed_m_per_s: p.speed_m_per_s,
                static_wheel_load_n: p.static_wheel_load_n,
                static_rel_tol: p.static_rel_tol,
            },
            inputs,
        ));
        let (harmonic_spacing_hz, harmonics) =
            crate::study::frequencies::force_harmonics(c, *v, *bays);
        let wid = ids::PerSpeed::WheelTransfer.at(*v);
        let id = ids::PerSpeed::Noise.at(*v);
        for r in &receivers {
            let wp = super::wheel_transfer::WheelTransferParams {
                speed_m_per_s: v / 3.6,
                harmonic_spacing_hz,
                harmonics,
                f_min_hz: c.study.frequency_min_hz,
                f_max_hz: c.study.frequency_max_hz,
                receiver_m: [r.y_m, r.z_m],
                wheel_source_m,
                left_wheels,
                ground,
                air: tp.air,
                wheel_source: c.noise.wheel_source,
                interpolation_tolerance: c.noise.harmonic_tolerance,
            };
            nodes.push(Node::typed(
                part_id(&wid, &r.name),
                super::wheel_transfer::WheelTransferStage,
                &wp,
                vec![],
            ));
            let mut inputs = vec![
                part_id(NOISE_TRANSFER, &r.name),
                ids::PerSpeed::Forces.at(*v),
                ids::PerSpeed::WheelPower.at(*v),
                part_id(&wid, &r.name),
            ];
            inputs.extend(tables(&r.name));
            nodes.push(Node::typed(part_id(&id, &r.name), NoiseStage, &p, inputs));
        }
        nodes.push(merge_node(&id, &receivers));
        let hp = super::history::HistoryParams {
            f_min_hz: c.study.frequency_min_hz,
            f_max_hz: c.study.frequency_max_hz,
            speed_m_per_s: v / 3.6,
            lengths_m: [c.train.length_m, group_extent(c)],
            window_train_lengths: c.noise.history_train_lengths,
            max_step_s: c.noise.history_step_s,
            wheel_source_m,
            left_wheels,
            ground,
            rail_m: [
                0.5 * c.track.rail_centre_distance_m,
                c.track.rail_height_above_slab_m + outline::height(&study.rail_outline),
            ],
            air: p.transfer.air,
            wheel_source: p.wheel_source,
        };
        let hid = ids::PerSpeed::History.at(*v);
        for r in &receivers {
            let inputs = vec![
                part_id(&id, &r.name),
                ids::PerSpeed::Forces.at(*v),
                ids::PerSpeed::WheelPower.at(*v),
                track::nodes::DECAY.to_string(),
            ];
            nodes.push(Node::typed(
                part_id(&hid, &r.name),
                super::history::HistoryStage,
                &hp,
                inputs,
            ));
        }
    }
}

/// Parameters of `track.noise_transfer`.
pub fn noise_transfer_params(c: &StudyConfig, model: &TrackModel) -> super::nodes::TransferParams {
    let n = &c.noise;
    super::nodes::TransferParams {
        model: model.clone(),
        space_harmonics: c.track.numerics.space_harmonics,
        f_min_hz: c.study.frequency_min_hz,
        f_max_hz: c.study.frequency_max_hz,
        frequencies_per_band: n.frequencies_per_band,
        beta_step_per_m: n.beta_step_per_m,
        beta_min_per_m: n.beta_min_per_m,
        beta_bending_factor: n.beta_bending_factor,
        rails: n.sides,
        air: rnpipe_noise::track_field::Air {
            rho0: c.air.density_kg_per_m3,
            c0: c.air.sound_speed_m_per_s,
        },
        power: false,
    }
}

/// The group's extent (m): its passing time is this over the speed (9.5 m in the paper).
pub fn group_extent(c: &StudyConfig) -> f64 {
    let g = &c.train.group_positions_m;
    g.iter().copied().fold(f64::MIN, f64::max) - g.iter().copied().fold(f64::MAX, f64::min)
}
