//! The railway study: `pipeline.toml`, its validation, the DAG of stage nodes, exports and plots.

pub mod chart;
pub mod config;
pub mod csv;
pub mod export;
pub mod force_stages;
pub mod ids;
pub mod noise_stages;
pub mod outline;
pub mod plots;
pub mod radiation_stages;
pub mod receivers;
pub mod report;
pub mod roughness;
pub mod slurm;
pub mod sweep;
pub mod table;
pub mod track_stages;
pub mod wheel_stages;
pub mod wheelset_stages;

use crate::config::{ConfigError, ConfigErrors, Layered};
use crate::runner::{Graph, GraphError, Node};
use config::StudyConfig;
use rnpipe_numerics::bands::upper_edge_base2;
use rnpipe_numerics::grid::log_grid;
use rnpipe_track::decay::en15461_positions;
use rnpipe_track::moving::BetaQuadrature;
use rnpipe_track::periodic::{Foundation, Track};
use rnpipe_track::slab_modes::{RitzOrder, Slab};
use rnpipe_track::timoshenko::Rail;
use std::path::{Path, PathBuf};
use track_stages::*;

/// The default study, embedded in the binary.
pub const EMBEDDED_PIPELINE: &str = include_str!("../../pipeline.toml");

/// A loaded, validated study.
#[derive(Clone, Debug)]
pub struct LoadedStudy {
    /// The typed configuration.
    pub config: StudyConfig,
    /// Where it came from (file name or `<embedded pipeline.toml>`).
    pub source: String,
    /// The user's wheelset cross-section (`wheelset.mesh = "file.msh"`), read and checked.
    pub wheelset_mesh: Option<rnpipe_wheelset::mesh::Mesh>,
    /// The roughness of `[roughness] table`.
    pub roughness: rnpipe_interaction::roughness::RoughnessSource,
    /// The contact filter table of `[roughness] contact_filter` (None: Eq. 32).
    pub filter_table: Option<Vec<(f64, f64)>>,
    /// The right rail's outline of `[radiation] rail_outline`, subdivided into panels.
    pub rail_outline: Vec<[f64; 2]>,
}

/// Load a study from a file (or the embedded default), with a profile and overrides.
pub fn load(
    file: Option<&Path>,
    profile: Option<&str>,
    sets: &[String],
) -> Result<LoadedStudy, ConfigErrors> {
    let (name, text, dir) = match file {
        Some(p) => {
            let text = std::fs::read_to_string(p).map_err(|e| {
                ConfigErrors(vec![ConfigError {
                    origin: None,
                    field: "--config".into(),
                    value: p.display().to_string(),
                    message: format!("cannot read the file: {e}"),
                }])
            })?;
            (
                p.display().to_string(),
                text,
                p.parent().map(Path::to_path_buf).unwrap_or_default(),
            )
        }
        None => (
            "<embedded pipeline.toml>".to_string(),
            EMBEDDED_PIPELINE.to_string(),
            PathBuf::from("."),
        ),
    };
    let layered = Layered::load(&name, &text, profile, sets)?;
    let config: StudyConfig = layered.deserialize()?;
    // An error in a file the configuration names: the field, its value, the file's problem.
    let file_error = |field: &str, value: &str| {
        let origin = layered.origin(field);
        let (field, value) = (field.to_string(), format!("\"{value}\""));
        move |message: String| {
            ConfigErrors(vec![ConfigError {
                origin,
                field,
                value,
                message,
            }])
        }
    };
    let range = roughness::wavelength_range(&config.roughness, &dir)
        .map_err(file_error("roughness.table", &config.roughness.table))?;
    config::validate(&config, &layered, range)?;
    let wheelset_mesh = if config.wheelset.mesh == "default" {
        None
    } else {
        let w = &config.wheelset;
        let path = dir.join(&w.mesh);
        let err = |message: String| {
            ConfigErrors(vec![ConfigError {
                origin: layered.origin("wheelset.mesh"),
                field: "wheelset.mesh".into(),
                value: format!("\"{}\"", w.mesh),
                message,
            }])
        };
        let text = std::fs::read_to_string(&path).map_err(|e| {
            err(format!(
                "cannot read {}: {e} (\"default\" or a Gmsh .msh v4 ASCII file)",
                path.display()
            ))
        })?;
        let mut mesh = rnpipe_wheelset::gmsh::parse(&text)
            .map_err(|e| err(format!("{}: {e}", path.display())))?;
        mesh.validate()
            .map_err(|e| err(format!("{}: {e}", path.display())))?;
        let one = |name: &str| -> Result<Option<[f64; 2]>, ConfigErrors> {
            match mesh.groups.get(name).map(|g| g.as_slice()) {
                None => Ok(None),
                Some([k]) => Ok(Some(mesh.nodes[*k])),
                Some(g) => Err(err(format!(
                    "physical group {name} must hold exactly one node, it has {}",
                    g.len()
                ))),
            }
        };
        let right = one("contact_right")?.ok_or_else(|| {
            err("the mesh has no physical point contact_right (the node under the right-hand contact force)".into())
        })?;
        if (right[0] - w.running_radius_m).abs() > 1e-3 {
            return Err(err(format!(
                "contact_right is at r = {} m but wheelset.running_radius_m = {} m (they must agree within 1 mm)",
                right[0], w.running_radius_m
            )));
        }
        if let Some(left) = one("contact_left")? {
            if ((right[1] - left[1]).abs() - w.contact_spacing_m).abs() > 1e-3 {
                return Err(err(format!(
                    "contact_left and contact_right are {} m apart but wheelset.contact_spacing_m = {} m",
                    (right[1] - left[1]).abs(),
                    w.contact_spacing_m
                )));
            }
        }
        Some(mesh)
    };
    let roughness = roughness::source(&config.roughness, &dir)
        .map_err(file_error("roughness.table", &config.roughness.table))?;
    let filter_table = roughness::filter_table(&config.roughness.contact_filter, &dir).map_err(
        file_error("roughness.contact_filter", &config.roughness.contact_filter),
    )?;
    let rail_outline = outline::rail_outline(
        &config.radiation.rail_outline,
        &dir,
        config.radiation.panel_size_m,
        0.5 * config.track.rail_centre_distance_m,
    )
    .map_err(file_error(
        "radiation.rail_outline",
        &config.radiation.rail_outline,
    ))?;
    config::validate_receivers(&config, &layered, outline::height(&rail_outline))?;
    Ok(LoadedStudy {
        config,
        source: name,
        wheelset_mesh,
        roughness,
        filter_table,
        rail_outline,
    })
}

/// Parameters of the `wheelset.model` node.
pub fn wheelset_model_params(study: &LoadedStudy) -> wheelset_stages::ModelParams {
    use rnpipe_wheelset::model::{LossFactors, MaxOrder, Reduction};
    let c = &study.config;
    let w = &c.wheelset;
    let section = match &study.wheelset_mesh {
        Some(m) => wheelset_stages::Section::Mesh(m.clone()),
        None => wheelset_stages::Section::Default {
            shape: rnpipe_wheelset::geometry::WheelsetShape {
                running_radius_m: w.running_radius_m,
                contact_spacing_m: w.contact_spacing_m,
                dims: w.shape.clone(),
            },
            size_m: w.mesh_size_m,
        },
    };
    let v_max = c.study.speeds_kmh.iter().fold(0.0f64, |a, b| a.max(*b)) / 3.6;
    wheelset_stages::ModelParams {
        section,
        material: rnpipe_wheelset::axisym::Material {
            youngs_modulus: w.youngs_modulus_pa,
            poisson_ratio: w.poisson_ratio,
            density: w.density_kg_per_m3,
        },
        reduction: Reduction {
            f_max_hz: c.study.frequency_max_hz,
            mode_cutoff_factor: w.mode_cutoff_factor,
            max_order: match &w.max_order {
                config::OrderSetting::Fixed(n) => MaxOrder::Fixed(*n),
                config::OrderSetting::Auto => MaxOrder::Auto { factor: 1.2 },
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

/// Speed label used in node ids: `350kmh`, `162.5kmh`.
pub use ids::speed_label;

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

/// The DAG of the study.
pub fn graph(study: &LoadedStudy) -> Result<Graph, GraphError> {
    let c = &study.config;
    let model = track_model(c);
    let n = &c.track.numerics;
    let slab_inputs: Vec<String> = if model.track.foundation == Foundation::Slab {
        vec![SLAB_MODES.into()]
    } else {
        vec![]
    };
    let mut nodes = vec![];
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
    nodes.push(Node::typed(
        wheelset_stages::MODEL,
        wheelset_stages::ModelStage,
        &wheelset_model_params(study),
        vec![],
    ));
    for v in wheelset_speeds(c) {
        let p = wheelset_stages::ReceptanceParams {
            speed_m_per_s: v / 3.6,
            running_radius_m: c.wheelset.running_radius_m,
            f_min_hz: c.study.frequency_min_hz,
            f_max_hz: c.study.frequency_max_hz,
            points: c.wheelset.receptance_points,
        };
        nodes.push(Node::typed(
            ids::PerSpeed::WheelsetReceptance.at(v),
            wheelset_stages::ReceptanceStage,
            &p,
            vec![wheelset_stages::MODEL.into()],
        ));
    }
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
            f_max_hz: c.study.frequency_max_hz,
            x_primes_m: seps.clone(),
            space_harmonics: n.space_harmonics,
            integral: n.moving_load_integral,
        };
        let track_id = ids::PerSpeed::TrackReceptance.at(*v);
        nodes.push(Node::typed(
            track_id.clone(),
            ReceptanceStage,
            &p,
            slab_inputs.clone(),
        ));
        let fp = force_stages::ForcesParams {
            speed_m_per_s: v / 3.6,
            running_radius_m: c.wheelset.running_radius_m,
            bays_per_period: *nb,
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
            f_max_hz: c.study.frequency_max_hz,
        };
        nodes.push(Node::typed(
            ids::PerSpeed::Forces.at(*v),
            force_stages::ForcesStage,
            &fp,
            vec![track_id, wheelset_stages::MODEL.into()],
        ));
    }
    radiation_nodes(study, &mut nodes);
    wheel_nodes(study, &mut nodes);
    noise_nodes(study, &model, &slab_inputs, &mut nodes);
    Graph::new(nodes)
}

/// Parameters of `track.noise_transfer`.
pub fn noise_transfer_params(c: &StudyConfig, model: &TrackModel) -> noise_stages::TransferParams {
    let n = &c.noise;
    noise_stages::TransferParams {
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
    }
}

/// The group's extent (m): its passing time is this over the speed (9.5 m in the paper).
pub fn group_extent(c: &StudyConfig) -> f64 {
    let g = &c.train.group_positions_m;
    g.iter().copied().fold(f64::MIN, f64::max) - g.iter().copied().fold(f64::MAX, f64::min)
}

fn noise_nodes(
    study: &LoadedStudy,
    model: &TrackModel,
    slab_inputs: &[String],
    nodes: &mut Vec<Node>,
) {
    use noise_stages::*;
    use radiation_stages::{RSTF, SSTF};
    use receivers::{merge_node, part_id};
    let c = &study.config;
    let tp = noise_transfer_params(c, model);
    let receivers = receiver_points(study);
    // A receiver's tables: its rail and slab transfer functions, and the slab's modes.
    let tables = |name: &str| -> Vec<String> {
        let mut v = slab_inputs.to_vec();
        v.extend([part_id(RSTF, name), part_id(SSTF, name)]);
        v
    };
    for r in &receivers {
        nodes.push(Node::typed(
            part_id(NOISE_TRANSFER, &r.name),
            TransferStage,
            &tp,
            tables(&r.name),
        ));
    }
    let height = c.wheelset.running_radius_m
        + c.track.rail_height_above_slab_m
        + outline::height(&study.rail_outline);
    for v in &c.study.speeds_kmh {
        let p = NoiseParams {
            transfer: tp.clone(),
            speed_m_per_s: v / 3.6,
            static_wheel_load_n: c.wheelset.static_wheel_load_n,
            passby_lengths_m: [c.train.length_m, group_extent(c)],
            wheel_source_m: [0.5 * c.track.rail_centre_distance_m, height],
            left_wheels: c.noise.sides == config::RailSide::Both,
            ground: c.radiation.ground == config::SlabGround::Rigid,
            static_rel_tol: 1e-3,
        };
        let id = ids::PerSpeed::Noise.at(*v);
        for r in &receivers {
            let mut inputs = vec![
                part_id(NOISE_TRANSFER, &r.name),
                ids::PerSpeed::Forces.at(*v),
                ids::PerSpeed::WheelPower.at(*v),
            ];
            inputs.extend(tables(&r.name));
            nodes.push(Node::typed(part_id(&id, &r.name), NoiseStage, &p, inputs));
        }
        nodes.push(merge_node(&id, &receivers));
    }
}

fn wheel_nodes(study: &LoadedStudy, nodes: &mut Vec<Node>) {
    use wheel_stages::*;
    let c = &study.config;
    let w = &c.wheel_radiation;
    let f0 = c.study.frequency_min_hz;
    let f1 = upper_edge_base2(c.study.frequency_max_hz);
    let n = ((f1 / f0).log2() * w.frequencies_per_octave as f64).ceil() as usize + 1;
    let p = RadiationParams {
        frequencies_hz: log_grid(f0, f1, n),
        panels_per_wavelength: w.panels_per_wavelength,
        max_panel_m: w.max_panel_m,
        close_bore: w.close_bore,
        chief_points: w.chief_points,
        rho0: c.air.density_kg_per_m3,
        c0: c.air.sound_speed_m_per_s,
    };
    let bem = w.model == config::WheelRadiationModel::Bem;
    if bem {
        nodes.push(Node::typed(
            RADIATION,
            RadiationStage,
            &p,
            vec![wheelset_stages::MODEL.into()],
        ));
    }
    let height = c.wheelset.running_radius_m
        + c.track.rail_height_above_slab_m
        + outline::height(&study.rail_outline);
    for v in &c.study.speeds_kmh {
        let pp = PowerParams {
            speed_m_per_s: v / 3.6,
            running_radius_m: c.wheelset.running_radius_m,
            f_min_hz: c.study.frequency_min_hz,
            f_max_hz: c.study.frequency_max_hz,
            points: c.wheelset.receptance_points,
            ground_height_m: (w.ground == config::WheelGround::Image).then_some(height),
            rho0: c.air.density_kg_per_m3,
            c0: c.air.sound_speed_m_per_s,
            model: w.model,
            surface: p.clone(),
        };
        let mut inputs = vec![wheelset_stages::MODEL.to_string()];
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

/// The receivers in the track cross-section (y towards the right rail, z above the slab).
pub fn receiver_points(study: &LoadedStudy) -> Vec<radiation_stages::ReceiverPoint> {
    let c = &study.config;
    let top = c.track.rail_height_above_slab_m + outline::height(&study.rail_outline);
    c.receivers
        .iter()
        .map(|r| radiation_stages::ReceiverPoint {
            name: r.name.clone(),
            y_m: r.distance_m,
            z_m: top + r.height_above_rail_m,
        })
        .collect()
}

/// Highest acoustic wavenumber the tables cover: the upper edge of the top 1/3-octave band.
pub fn k0_max(c: &StudyConfig) -> f64 {
    // ω of the edge: the same factor on the nominal ω.
    upper_edge_base2(2.0 * std::f64::consts::PI * c.study.frequency_max_hz)
        / c.air.sound_speed_m_per_s
}

fn radiation_nodes(study: &LoadedStudy, nodes: &mut Vec<Node>) {
    use radiation_stages::*;
    let c = &study.config;
    let r = &c.radiation;
    let grid = rnpipe_radiation::transfer::KappaGrid::new(
        r.boundary_step_per_m,
        k0_max(c) + 2.0 * r.receiver_step_per_m,
        r.evanescent_kappa_max_per_m,
    );
    let bp = RailBoundaryParams {
        outline: study.rail_outline.clone(),
        rail_y_m: 0.5 * c.track.rail_centre_distance_m,
        foot_height_m: c.track.rail_height_above_slab_m,
        ground: r.ground == config::SlabGround::Rigid,
        grid,
    };
    nodes.push(Node::typed(RAIL_BOUNDARY, RailBoundaryStage, &bp, vec![]));
    let sstf_grid = rnpipe_radiation::transfer::KappaGrid::new(
        r.receiver_step_per_m,
        k0_max(c),
        r.evanescent_kappa_max_per_m,
    );
    let receivers = receiver_points(study);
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
    nodes.push(receivers::merge_node(RSTF, &receivers));
    nodes.push(receivers::merge_node(SSTF, &receivers));
}

/// An error in the user's request (not the configuration): exit code 2 at the CLI.
pub fn usage_error(field: &str, value: &str, message: &str) -> ConfigErrors {
    ConfigErrors(vec![ConfigError {
        origin: None,
        field: field.into(),
        value: value.into(),
        message: message.into(),
    }])
}
