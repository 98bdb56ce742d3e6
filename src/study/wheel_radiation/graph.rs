//! Stage 4's part of the DAG: its nodes and their parameters from the configuration.

use super::nodes::*;
use crate::runner::Node;
use crate::study::loaded::LoadedStudy;
use crate::study::{ids, outline, wheelset};
use rnpipe_numerics::grid::octave_grid;

/// Stage 4's nodes: the wheel's radiation (BEM model) and its power at each speed.
pub fn add_nodes(study: &LoadedStudy, nodes: &mut Vec<Node>) {
    let c = &study.config;
    let w = &c.wheel_radiation;
    let f0 = c.study.frequency_min_hz;
    let f1 = crate::study::frequencies::source_max_all_hz(c);
    let p = RadiationParams {
        // Nested: a higher source reach adds frequencies and moves none.
        frequencies_hz: octave_grid(f0, f1, w.frequencies_per_octave),
        panels_per_wavelength: w.panels_per_wavelength,
        max_panel_m: w.max_panel_m,
        close_bore: w.close_bore,
        chief_points: w.chief_points,
        rho0: c.air.density_kg_per_m3,
        c0: c.air.sound_speed_m_per_s,
    };
    let bem = w.model == crate::study::config::WheelRadiationModel::Bem;
    if bem {
        nodes.push(Node::typed(
            RADIATION,
            RadiationStage,
            &p,
            vec![wheelset::nodes::MODEL.into()],
        ));
    }
    let height = c.wheelset.running_radius_m
        + c.track.rail_height_above_slab_m
        + outline::height(&study.rail_outline);
    for (v, nb) in c
        .study
        .speeds_kmh
        .iter()
        .zip(&c.study.bays_per_roughness_period)
    {
        let (df, harmonics) = crate::study::frequencies::force_harmonics(c, *v, *nb);
        let pp = PowerParams {
            speed_m_per_s: v / 3.6,
            running_radius_m: c.wheelset.running_radius_m,
            harmonic_spacing_hz: df,
            harmonics,
            ground_height_m: (w.ground == crate::study::config::WheelGround::Image)
                .then_some(height),
            rho0: c.air.density_kg_per_m3,
            c0: c.air.sound_speed_m_per_s,
            model: w.model,
            surface: p.clone(),
        };
        let mut inputs = vec![wheelset::nodes::MODEL.to_string()];
        if bem {
            inputs.insert(0, RADIATION.into());
        }
        nodes.push(Node::typed(
            ids::PerSpeed::WheelPower.at(*v),
            PowerStage,
            &pp,
            inputs,
        ));
    }
}
