//! Stage 1's part of the DAG: its nodes and their parameters from the configuration.

use crate::runner::Node;
use crate::study::config::StudyConfig;
use crate::study::ids;
use crate::study::loaded::LoadedStudy;

/// Id of the wheelset model node.
pub const MODEL_ID: &str = super::nodes::MODEL;

/// Stage 1's nodes: the model, and the receptances at 0 km/h and each study speed.
pub fn add_nodes(study: &LoadedStudy, nodes: &mut Vec<Node>) {
    let c = &study.config;
    nodes.push(Node::typed(
        super::nodes::MODEL,
        super::nodes::ModelStage,
        &wheelset_model_params(study),
        vec![],
    ));
    for v in wheelset_speeds(c) {
        let p = super::nodes::ReceptanceParams {
            speed_m_per_s: v / 3.6,
            running_radius_m: c.wheelset.running_radius_m,
            f_min_hz: c.study.frequency_min_hz,
            f_max_hz: c.study.frequency_max_hz,
            points: c.wheelset.receptance_points,
        };
        nodes.push(Node::typed(
            ids::PerSpeed::WheelsetReceptance.at(v),
            super::nodes::ReceptanceStage,
            &p,
            vec![super::nodes::MODEL.into()],
        ));
    }
}

/// Parameters of the `wheelset.model` node.
pub fn wheelset_model_params(study: &LoadedStudy) -> super::nodes::ModelParams {
    use rnpipe_wheelset::model::{LossFactors, MaxOrder, Reduction};
    let c = &study.config;
    let w = &c.wheelset;
    let section = match &study.wheelset_mesh {
        Some(m) => super::nodes::Section::Mesh(m.clone()),
        None => super::nodes::Section::Default {
            shape: rnpipe_wheelset::geometry::WheelsetShape {
                running_radius_m: w.running_radius_m,
                contact_spacing_m: w.contact_spacing_m,
                dims: w.shape.clone(),
            },
            size_m: w.mesh_size_m,
        },
    };
    let v_max = c.study.speeds_kmh.iter().fold(0.0f64, |a, b| a.max(*b)) / 3.6;
    super::nodes::ModelParams {
        section,
        material: rnpipe_wheelset::axisym::Material {
            youngs_modulus: w.youngs_modulus_pa,
            poisson_ratio: w.poisson_ratio,
            density: w.density_kg_per_m3,
        },
        reduction: Reduction {
            f_max_hz: crate::study::frequencies::source_max_all_hz(c),
            mode_cutoff_factor: w.mode_cutoff_factor,
            max_order: match &w.max_order {
                crate::study::config::OrderSetting::Fixed(n) => MaxOrder::Fixed(*n),
                crate::study::config::OrderSetting::Auto => MaxOrder::Auto { factor: 1.2 },
            },
            max_spin: v_max / w.running_radius_m,
            prestress: w.prestress,
            residual_flexibility: w.residual_flexibility,
            loss: LossFactors {
                order0: w.loss_factor_order0,
                order1: w.loss_factor_order1,
                other: w.loss_factor_other,
            },
        },
    }
}

/// Speeds (km/h) with a `wheelset.receptance` node: 0 (not rotating) and the study speeds.
pub fn wheelset_speeds(c: &StudyConfig) -> Vec<f64> {
    let mut v = vec![0.0];
    for s in &c.study.speeds_kmh {
        if !v.iter().any(|x: &f64| (x - s).abs() < 1e-9) {
            v.push(*s);
        }
    }
    v
}
