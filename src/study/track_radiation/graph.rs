//! Stage 5's part of the DAG: its nodes and their parameters from the configuration.

use super::nodes::*;
use crate::runner::Node;
use crate::study::config::StudyConfig;
use crate::study::loaded::LoadedStudy;
use crate::study::receivers;

/// Stage 5's nodes: the rails' boundary solutions, the track's power form, and each receiver's
/// rail and slab tables with their merges.
pub fn add_nodes(study: &LoadedStudy, nodes: &mut Vec<Node>) {
    let c = &study.config;
    let r = &c.radiation;
    let grid = rnpipe_radiation::transfer::KappaGrid::new(
        r.boundary_step_per_m,
        // The receiver tables' grid (step receiver_step_per_m, two points to spare above k₀)
        // lies inside it, whatever the two steps.
        k0_max(c) + 3.0 * r.receiver_step_per_m,
        r.evanescent_kappa_max_per_m,
    );
    let bp = RailBoundaryParams {
        outline: study.rail_outline.clone(),
        rail_y_m: 0.5 * c.track.rail_centre_distance_m,
        foot_height_m: c.track.rail_height_above_slab_m,
        ground: r.ground == crate::study::config::SlabGround::Rigid,
        grid,
    };
    nodes.push(Node::typed(RAIL_BOUNDARY, RailBoundaryStage, &bp, vec![]));
    let sstf_grid = rnpipe_radiation::transfer::KappaGrid::new(
        r.receiver_step_per_m,
        k0_max(c),
        r.evanescent_kappa_max_per_m,
    );
    let receivers = study.receiver_points();
    for rec in &receivers {
        nodes.push(Node::typed(
            receivers::part_id(RSTF, &rec.name),
            RstfStage,
            &RstfParams {
                receivers: vec![rec.clone()],
                step_per_m: r.receiver_step_per_m,
            },
            vec![RAIL_BOUNDARY.into()],
        ));
        nodes.push(Node::typed(
            receivers::part_id(SSTF, &rec.name),
            SstfStage,
            &SstfParams {
                receivers: vec![rec.clone()],
                slab_width_m: c.track.slab_width_m,
                functions: c.track.numerics.ritz_across,
                grid: sstf_grid,
            },
            vec![],
        ));
    }
    nodes.push(Node::typed(
        POWER_GRAM,
        PowerGramStage,
        &PowerGramParams {
            slab_width_m: c.track.slab_width_m,
            functions: c.track.numerics.ritz_across,
            step_per_m: r.receiver_step_per_m,
            gamma_max_per_m: k0_max(c),
        },
        vec![RAIL_BOUNDARY.into()],
    ));
    nodes.push(receivers::merge_node(RSTF, &receivers));
    nodes.push(receivers::merge_node(SSTF, &receivers));
}

/// Highest acoustic wavenumber the tables cover: the upper edge of the top 1/3-octave band.
pub fn k0_max(c: &StudyConfig) -> f64 {
    2.0 * std::f64::consts::PI * crate::study::frequencies::band_top_edge_hz(c)
        / c.air.sound_speed_m_per_s
}
