//! The receivers: as the configuration lists them ([`Receiver`], `[[receivers]]`), as the
//! track's radiation and the noise place them ([`ReceiverPoint`]), and the nodes split per
//! receiver.
//!
//! Everything that depends on a receiver is one node per receiver, `<base>/<receiver name>`:
//! `track.rstf/…`, `track.sstf/…`, `track.noise_transfer/…` and `noise@<v>kmh/…`. A receiver's
//! results are therefore the same whichever other receivers the study has, and adding one builds
//! only its own nodes. The whole-study artifacts that exports, figures and the report read
//! (`track.rstf`, `track.sstf`, `noise@<v>kmh`) join the parts along their `receiver` axis
//! ([`MergeStage`], a copy of bytes: no arithmetic).

use crate::runner::{Ctx, Node, StageError, TypedStage};
use crate::store::Payload;
use serde::{Deserialize, Serialize};

/// `[[receivers]]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Receiver {
    /// Name used in tables and in the receiver's node ids (`noise@350kmh/<name>`): ASCII
    /// letters, digits and `. _ + -`.
    pub name: String,
    /// Horizontal distance from the track centre line (m).
    pub distance_m: f64,
    /// Height above the rail top (m).
    pub height_above_rail_m: f64,
}

/// A receiver in the track cross-section: y from the track centre line (towards the right
/// rail, rail 0), z above the slab surface.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct ReceiverPoint {
    /// Name.
    pub name: String,
    /// Lateral position (m).
    pub y_m: f64,
    /// Height above the slab surface (m).
    pub z_m: f64,
}

impl ReceiverPoint {
    /// Distance from the track centre on the slab surface (the tables' reference R).
    pub fn r_ref(&self) -> f64 {
        self.y_m.hypot(self.z_m)
    }

    /// The receivers of the configuration placed on the track: `y` the distance from the
    /// centre line, `z` the height above the rail top plus the rail top's height above the slab
    /// surface `rail_top_m`.
    pub fn place(receivers: &[Receiver], rail_top_m: f64) -> Vec<ReceiverPoint> {
        receivers
            .iter()
            .map(|r| ReceiverPoint {
                name: r.name.clone(),
                y_m: r.distance_m,
                z_m: rail_top_m + r.height_above_rail_m,
            })
            .collect()
    }
}

/// Stage name of the merge nodes.
pub const MERGE: &str = "receivers.merge";
/// Name of the structured array that lists a payload's receivers.
const RECEIVERS: &str = "receivers";
/// Name of the receiver axis of the arrays.
const AXIS: &str = "receiver";

/// Id of receiver `name`'s part of node `base`.
pub fn part_id(base: &str, name: &str) -> String {
    format!("{base}/{name}")
}

/// Parameters of a merge node.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct MergeParams {
    /// The parts' node ids, in the study's receiver order.
    pub parts: Vec<String>,
}

/// The node `base` that joins the parts `base/<receiver>` of `receivers`, in their order.
pub fn merge_node(base: &str, receivers: &[ReceiverPoint]) -> Node {
    let parts: Vec<String> = receivers.iter().map(|r| part_id(base, &r.name)).collect();
    Node::typed(
        base,
        MergeStage,
        &MergeParams {
            parts: parts.clone(),
        },
        parts,
    )
}

/// Joins per-receiver payloads: the receiver lists end to end, every array with a `receiver`
/// axis concatenated along it, every other array checked equal in all parts and kept once.
pub struct MergeStage;

impl TypedStage for MergeStage {
    type Params = MergeParams;
    fn name(&self) -> &str {
        MERGE
    }
    fn version(&self) -> u32 {
        1
    }
    fn run(&self, ctx: &Ctx<'_>, p: MergeParams) -> Result<Payload, StageError> {
        let invalid = |e: String| StageError::Invalid(e);
        let mut receivers: Vec<ReceiverPoint> = vec![];
        let mut rest = vec![];
        let mut at = 0;
        for id in &p.parts {
            let payload = &ctx.input(id)?.payload;
            let rs: Vec<ReceiverPoint> = payload
                .bincode(RECEIVERS)
                .map_err(|e| invalid(format!("{id}: {e}")))?;
            receivers.extend(rs);
            let mut q = payload.clone();
            at = q
                .arrays
                .iter()
                .position(|a| a.name == RECEIVERS)
                .expect("decoded above");
            q.arrays.remove(at);
            rest.push(q);
        }
        let refs: Vec<&Payload> = rest.iter().collect();
        let mut out = Payload::concat(&refs, AXIS).map_err(|e| invalid(e.to_string()))?;
        out.push_bincode(RECEIVERS, &receivers);
        let list = out.arrays.pop().expect("just pushed");
        out.arrays.insert(at, list);
        Ok(out)
    }
}
