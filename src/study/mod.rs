//! The railway study: `pipeline.toml`, its validation, the DAG of stage nodes, exports and plots.

pub mod chart;
pub mod config;
pub mod csv;
pub mod differences;
pub mod export;
pub mod frequencies;
pub mod ids;
pub mod interaction;
pub mod loaded;
pub mod noise;
pub mod outline;
pub mod plots;
pub mod receivers;
pub mod report;
pub mod roughness;
pub mod slurm;
pub mod stage;
pub mod sweep;
pub mod table;
pub mod track;
pub mod track_radiation;
pub mod wheel_radiation;
pub mod wheelset;

use crate::config::{ConfigError, ConfigErrors, Layered, Validator};
use crate::runner::{Graph, GraphError};
use config::StudyConfig;
pub use ids::speed_label;
pub use loaded::LoadedStudy;
pub use stage::{FileFacts, PublicTable, StageEntry};
use std::path::{Path, PathBuf};
pub use table::usage_error;

/// The default study, embedded in the binary.
pub const EMBEDDED_PIPELINE: &str = include_str!("../../pipeline.toml");

/// The stages, in the order their nodes, checks, tables and figures are listed. Adding a stage
/// is its folder (`mod.rs` declaring its [`StageEntry`]) and one line here.
pub const STAGES: [StageEntry; 6] = [
    track::STAGE,
    wheelset::STAGE,
    interaction::STAGE,
    track_radiation::STAGE,
    wheel_radiation::STAGE,
    noise::STAGE,
];

/// The DAG of the study: every stage's nodes, in the order of [`STAGES`].
pub fn graph(study: &LoadedStudy) -> Result<Graph, GraphError> {
    let mut nodes = vec![];
    for s in &STAGES {
        (s.add_nodes)(study, &mut nodes);
    }
    Graph::new(nodes)
}

/// Validate every value: the study-wide sections, then each stage's, then the source reach
/// that needs them all.
/// Returns the warnings: the values that are possible but unusual.
pub fn validate(
    c: &StudyConfig,
    layered: &Layered,
    facts: FileFacts,
) -> Result<Vec<ConfigError>, ConfigErrors> {
    let mut v = Validator::new(layered);
    config::check_study(&mut v, c);
    config::check_air(&mut v, c);
    for s in &STAGES {
        (s.check)(&mut v, c, &facts);
    }
    frequencies::check_source_reach(&mut v, c);
    v.finish()
}

/// The public tables of every stage, in the order of [`STAGES`].
pub fn public_tables() -> impl Iterator<Item = &'static PublicTable> {
    STAGES.iter().flat_map(|s| s.tables.iter())
}

/// Every profile of the configuration besides the one applied deserializes too: a typo in
/// `[profile.fast]` is said now, not when someone first runs `--profile fast`.
fn check_other_profiles(name: &str, text: &str, applied: Option<&str>) -> Result<(), ConfigErrors> {
    let Ok(table) = text.parse::<toml::Table>() else {
        return Ok(());
    };
    let Some(toml::Value::Table(profiles)) = table.get("profile") else {
        return Ok(());
    };
    for other in profiles.keys().filter(|p| Some(p.as_str()) != applied) {
        Layered::load(name, text, Some(other), &[])
            .and_then(|l| l.deserialize::<StudyConfig>().map(|_| ()))
            .map_err(|ConfigErrors(errors)| {
                ConfigErrors(
                    errors
                        .into_iter()
                        .map(|mut e| {
                            e.message = format!(
                                "{} (in profile `{other}`, applied with --profile {other})",
                                e.message
                            );
                            e
                        })
                        .collect(),
                )
            })?;
    }
    Ok(())
}

/// Load a study from a file (or the embedded default), with a profile and overrides.
pub fn load(
    file: Option<&Path>,
    profile: Option<&str>,
    sets: &[String],
) -> Result<LoadedStudy, ConfigErrors> {
    let (name, text, dir) = match file {
        Some(p) => {
            let text = csv::read_text(p, "the configuration").map_err(|e| {
                ConfigErrors(vec![ConfigError {
                    origin: None,
                    field: "--config".into(),
                    value: p.display().to_string(),
                    message: e.to_string(),
                }])
            })?;
            (
                p.display().to_string(),
                text,
                p.parent().map(Path::to_path_buf).unwrap_or_default(),
            )
        }
        None => (
            crate::config::EMBEDDED.to_string(),
            EMBEDDED_PIPELINE.to_string(),
            PathBuf::from("."),
        ),
    };
    let layered = Layered::load(&name, &text, profile, sets)?;
    let config: StudyConfig = layered.deserialize()?;
    check_other_profiles(&name, &text, profile)?;
    // An error in a file the configuration names: the field, its value, the file's problem.
    let file_error = |field: &str, value: &str| {
        let origin = layered.origin(field);
        let (field, value) = (field.to_string(), format!("\"{value}\""));
        move |e: csv::FileError| {
            ConfigErrors(vec![ConfigError {
                origin,
                field,
                value,
                message: e.to_string(),
            }])
        }
    };
    let range = roughness::wavelength_range(&config.roughness, &dir)
        .map_err(file_error("roughness.table", &config.roughness.table))?;
    let mut warnings = validate(
        &config,
        &layered,
        FileFacts {
            roughness_range_m: range,
        },
    )?;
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
        let text = csv::read_text(&path, "the wheelset mesh")
            .map_err(|e| err(format!("{e} (\"default\" or a Gmsh .msh v4 ASCII file)")))?;
        let file = path.display();
        let (mut mesh, sources) = rnpipe_wheelset::gmsh::parse_with_sources(&text)
            .map_err(|e| err(format!("{file}: {e}")))?;
        mesh.validate()
            .map_err(|e| err(format!("{file}: {}", sources.describe(&e))))?;
        // The line naming a group (the file's last line for a group it lacks).
        let at = |name: &str| {
            sources
                .groups
                .get(name)
                .copied()
                .unwrap_or(sources.last_line)
        };
        let one = |name: &str| -> Result<Option<[f64; 2]>, ConfigErrors> {
            match mesh.groups.get(name).map(|g| g.as_slice()) {
                None => Ok(None),
                Some([k]) => Ok(Some(mesh.nodes[*k])),
                Some(g) => Err(err(format!(
                    "{file}:{}: physical group {name} must hold exactly one node, it has {}",
                    at(name),
                    g.len()
                ))),
            }
        };
        let right = one("contact_right")?.ok_or_else(|| {
            err(format!("{file}:{}: the mesh has no physical point contact_right (the node under the right-hand contact force)", at("contact_right")))
        })?;
        if (right[0] - w.running_radius_m).abs() > 1e-3 {
            return Err(err(format!(
                "{file}:{}: contact_right is at r = {} m but wheelset.running_radius_m = {} m (they must agree within 1 mm)",
                at("contact_right"), right[0], w.running_radius_m
            )));
        }
        if let Some(left) = one("contact_left")? {
            // The mesh's contacts are the model's; `contact_spacing_m` only shapes the default
            // wheelset. A mesh that disagrees (a test ring, a rig) is unusual, not wrong.
            let apart = (right[1] - left[1]).abs();
            if (apart - w.contact_spacing_m).abs() > 1e-3 {
                warnings.push(ConfigError {
                    origin: layered.origin("wheelset.mesh"),
                    field: "wheelset.contact_spacing_m".into(),
                    value: w.contact_spacing_m.to_string(),
                    message: format!(
                        "{file}:{}: the mesh's contact_left and contact_right are {apart} m apart: the mesh's contacts are used",
                        at("contact_left")
                    ),
                });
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
    warnings.extend(noise::check::validate_receivers(
        &config,
        &layered,
        outline::height(&rail_outline),
    )?);
    Ok(LoadedStudy {
        warnings,
        config,
        source: name,
        wheelset_mesh,
        roughness,
        filter_table,
        rail_outline,
    })
}
