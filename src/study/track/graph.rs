//! Stage 2's part of the DAG: its nodes and their parameters from the configuration.

use super::nodes::*;
use crate::runner::Node;
use crate::study::config::StudyConfig;
use crate::study::ids;
use crate::study::loaded::LoadedStudy;
use rnpipe_track::decay::en15461_positions;
use rnpipe_track::moving::BetaQuadrature;
use rnpipe_track::periodic::{Foundation, Track};
use rnpipe_track::slab_modes::{RitzOrder, Slab};
use rnpipe_track::timoshenko::Rail;

/// The input of every node that reads the slab's modes: `track.slab_modes`, or none without a
/// slab foundation.
pub fn slab_inputs(model: &TrackModel) -> Vec<String> {
    if model.track.foundation == Foundation::Slab {
        vec![SLAB_MODES.into()]
    } else {
        vec![]
    }
}

/// Stage 2's nodes: the slab's modes, the point receptances for the figures, the decay rates and
/// the moving-load receptance of each speed.
pub fn add_nodes(study: &LoadedStudy, nodes: &mut Vec<Node>) {
    let c = &study.config;
    let model = &track_model(c);
    let n = &c.track.numerics;
    let slab_inputs = slab_inputs(model);
    if model.track.foundation == Foundation::Slab {
        let p = SlabModesParams {
            slab: model.slab.clone(),
            ritz: RitzOrder {
                along: n.ritz_along,
                across: n.ritz_across,
            },
            slab_centre_m: 0.5 * c.track.bay_length_m,
        };
        nodes.push(Node::typed(SLAB_MODES, SlabModesStage, &p, vec![]));
    }
    let d = c.track.fastener_spacing_m;
    let x0 = c.track.first_fastener_m;
    let positions = vec![
        ("joint".to_string(), 0.0),
        ("fastener".to_string(), x0),
        ("midspan".to_string(), x0 + 0.5 * d),
    ];
    for v in &n.plot_speeds_kmh {
        let p = PointReceptanceParams {
            model: model.clone(),
            speed_m_per_s: v / 3.6,
            f_min_hz: c.study.frequency_min_hz,
            f_max_hz: c.study.frequency_max_hz,
            points: n.plot_points,
            positions: positions.clone(),
        };
        nodes.push(Node::typed(
            ids::PerSpeed::PointReceptance.at(*v),
            PointReceptanceStage,
            &p,
            slab_inputs.clone(),
        ));
    }
    // Decay: excitation at the mid-span of the joint bay end (x = 0 is a mid-span between fasteners).
    let dp = DecayParams {
        model: model.clone(),
        f_min_hz: c.study.frequency_min_hz,
        f_max_hz: c.study.frequency_max_hz,
        points_per_band: n.decay_points_per_band,
        excitation_m: 0.0,
        distances_m: en15461_positions(d),
    };
    nodes.push(Node::typed(DECAY, DecayStage, &dp, slab_inputs.clone()));
    let seps = wheelset_separations(c);
    for (v, nb) in c
        .study
        .speeds_kmh
        .iter()
        .zip(&c.study.bays_per_roughness_period)
    {
        let p = ReceptanceParams {
            model: model.clone(),
            speed_m_per_s: v / 3.6,
            bays_per_period: *nb,
            f_max_hz: crate::study::frequencies::source_max_hz(c, *v),
            x_primes_m: seps.clone(),
            space_harmonics: n.space_harmonics,
            integral: n.moving_load_integral,
            interpolation_tolerance: n.load_frequency_tolerance,
        };
        nodes.push(Node::typed(
            ids::PerSpeed::TrackReceptance.at(*v),
            ReceptanceStage,
            &p,
            slab_inputs.clone(),
        ));
    }
}

/// The typed track model of the configuration.
pub fn track_model(c: &StudyConfig) -> TrackModel {
    let t = &c.track;
    let s_count = (t.bay_length_m / t.fastener_spacing_m).round() as usize;
    let foundation = t.foundation;
    let track = Track {
        rail: Rail {
            youngs_modulus: t.rail_youngs_modulus_pa,
            poisson_ratio: t.rail_poisson_ratio,
            density: t.rail_density_kg_per_m3,
            area: t.rail_area_m2,
            second_moment: t.rail_second_moment_m4,
            shear_coefficient: t.rail_shear_coefficient,
            loss_factor: t.rail_loss_factor,
        },
        pad_stiffness: t.pad_stiffness_n_per_m,
        pad_loss_factor: t.pad_loss_factor,
        bay_length: t.bay_length_m,
        fasteners: (0..s_count)
            .map(|s| t.first_fastener_m + s as f64 * t.fastener_spacing_m)
            .collect(),
        rail_y: [
            0.5 * t.rail_centre_distance_m,
            -0.5 * t.rail_centre_distance_m,
        ],
        foundation,
    };
    let slab = Slab {
        length: t.slab_length_m,
        width: t.slab_width_m,
        thickness: t.slab_thickness_m,
        youngs_modulus: t.slab_youngs_modulus_pa,
        poisson_ratio: t.slab_poisson_ratio,
        density: t.slab_density_kg_per_m3,
        loss_factor: t.slab_loss_factor,
        ca_stiffness: t.ca_stiffness_n_per_m3,
        ca_loss_factor: t.ca_loss_factor,
    };
    let n = &t.numerics;
    let quadrature = BetaQuadrature {
        rel_tol: n.beta_rel_tol,
        core_panel: n.beta_core_panel_per_m,
        beta_max: n.beta_max_per_m,
        ..BetaQuadrature::default()
    };
    TrackModel {
        track,
        slab,
        quadrature,
        slab_dynamic_max_hz: n.slab_mode_max_hz,
    }
}

/// Wheelset separations x' = x_l − x_m needed for the interaction of the train's wheelsets (the
/// four-wheelset group and the leading pair), including 0, rounded to 1 mm.
pub fn wheelset_separations(c: &StudyConfig) -> Vec<f64> {
    let mut out = vec![0.0];
    let lead: Vec<f64> = c
        .train
        .wheelset_positions_m
        .iter()
        .take(2)
        .copied()
        .collect();
    let block: Vec<f64> = c
        .train
        .wheelset_positions_m
        .iter()
        .skip(2)
        .take(4)
        .copied()
        .collect();
    let mut lists = vec![c.train.group_positions_m.clone(), lead, block];
    lists.extend(c.forces.extra_groups_m.iter().cloned());
    for list in &lists {
        for a in list.iter() {
            for b in list.iter() {
                let d = ((a - b) * 1000.0).round() / 1000.0;
                if !out.iter().any(|x: &f64| (x - d).abs() < 1e-9) {
                    out.push(d);
                }
            }
        }
    }
    out.sort_by(f64::total_cmp);
    out
}
