//! The study as the stages read it: the typed configuration and the user files it names, read
//! and checked by [`super::load`].

use super::config::StudyConfig;
use super::outline;
use super::receivers::ReceiverPoint;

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
    /// What is possible but unusual in the configuration (values outside their usual ranges):
    /// said at load, recorded in the metadata of the nodes built and listed in the report.
    pub warnings: Vec<crate::config::ConfigError>,
}

impl LoadedStudy {
    /// The warnings as they are said: `origin: `field` = value: message`.
    pub fn warning_lines(&self) -> Vec<String> {
        self.warnings.iter().map(|w| w.to_string()).collect()
    }
}

impl LoadedStudy {
    /// The receivers placed on the track ([`ReceiverPoint::place`]): heights from the slab
    /// surface, through the rail's height above it and the rail outline's height.
    pub fn receiver_points(&self) -> Vec<ReceiverPoint> {
        let c = &self.config;
        let top = c.track.rail_height_above_slab_m + outline::height(&self.rail_outline);
        ReceiverPoint::place(&c.receivers, top)
    }
}
