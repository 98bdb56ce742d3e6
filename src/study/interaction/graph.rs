//! Stage 3's part of the DAG: its nodes and their parameters from the configuration.

use crate::runner::Node;
use crate::study::config::StudyConfig;
use crate::study::loaded::LoadedStudy;
use crate::study::{ids, wheelset};

/// Stage 3's nodes: the forces of each speed.
pub fn add_nodes(study: &LoadedStudy, nodes: &mut Vec<Node>) {
    let c = &study.config;
    for (v, nb) in c
        .study
        .speeds_kmh
        .iter()
        .zip(&c.study.bays_per_roughness_period)
    {
        let fp = super::nodes::ForcesParams {
            speed_m_per_s: v / 3.6,
            running_radius_m: c.wheelset.running_radius_m,
            bays_per_period: *nb,
            comb_refinement: c.study.comb_refinement,
            bay_length_m: c.track.bay_length_m,
            static_wheel_load_n: c.wheelset.static_wheel_load_n,
            contact: contact_geometry(c),
            hertz_constant: c.contact.hertz_constant_m_per_n23,
            roughness: study.roughness.clone(),
            seed: c.roughness.seed,
            filter_table: study.filter_table.clone(),
            groups: force_groups(c),
            train_rest: c
                .train
                .wheelset_positions_m
                .iter()
                .skip(6)
                .copied()
                .collect(),
            f_max_hz: crate::study::frequencies::source_max_hz(c, *v),
        };
        nodes.push(Node::typed(
            ids::PerSpeed::Forces.at(*v),
            super::nodes::ForcesStage,
            &fp,
            vec![
                ids::PerSpeed::TrackReceptance.at(*v),
                wheelset::graph::MODEL_ID.into(),
            ],
        ));
    }
}

/// The Hertz contact geometry of the study.
pub fn contact_geometry(c: &StudyConfig) -> rnpipe_interaction::hertz::ContactGeometry {
    rnpipe_interaction::hertz::ContactGeometry {
        wheel_radius_m: c.wheelset.running_radius_m,
        wheel_transverse_radius_m: Some(c.contact.wheel_transverse_radius_m)
            .filter(|r| r.is_finite()),
        rail_crown_radius_m: c.contact.rail_crown_radius_m,
        wheel_modulus_pa: c.wheelset.youngs_modulus_pa,
        wheel_poisson: c.wheelset.poisson_ratio,
        rail_modulus_pa: c.track.rail_youngs_modulus_pa,
        rail_poisson: c.track.rail_poisson_ratio,
    }
}

/// Wheelset positions of the force groups solved directly: `single`, `group`, `lead`,
/// `block` (wheelsets 3–6 of the train, the paper's strategy) and the extra groups.
pub fn force_groups(c: &StudyConfig) -> Vec<Vec<f64>> {
    let t = &c.train.wheelset_positions_m;
    let lead: Vec<f64> = t.iter().take(2).copied().collect();
    let block: Vec<f64> = t.iter().skip(2).take(4).copied().collect();
    let mut g = vec![vec![0.0], c.train.group_positions_m.clone(), lead, block];
    g.extend(c.forces.extra_groups_m.iter().cloned());
    g
}
