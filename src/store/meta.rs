//! An artifact's metadata: what made it, from what, and the hash of its payload.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Artifact metadata (the MCAP metadata record `rnpipe.artifact`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Meta {
    /// Stage name, e.g. `track.receptance`.
    pub stage: String,
    /// Node id, e.g. `track.receptance@350kmh`.
    pub node: String,
    /// Cache key (hex blake3).
    pub key: String,
    /// The parameters the stage read (canonical JSON).
    pub params: serde_json::Value,
    /// Input node ids and their keys.
    pub inputs: BTreeMap<String, String>,
    /// Stage code version (`<stage version>+<crate version>`).
    pub code_version: String,
    /// [`super::FORMAT_VERSION`].
    pub format_version: u32,
    /// rnpipe version that wrote the artifact.
    pub rnpipe_version: String,
    /// Creation time, seconds since the Unix epoch (UTC).
    pub created_unix: u64,
    /// Wall time of the stage run (s).
    pub wall_seconds: f64,
    /// blake3 of the payload ([`super::Payload::hash`]).
    pub payload_blake3: String,
    /// What the configuration it was built under had that is unusual (values outside their
    /// usual ranges), as the warnings said them; empty for most artifacts (and then not written).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
}
