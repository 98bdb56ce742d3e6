//! The study as the stages read it: the typed configuration and the user files it names, read
//! and checked by [`super::load`].

use super::config::StudyConfig;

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
