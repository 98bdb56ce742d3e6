//! Nodes split per receiver.
//!
//! Everything that depends on a receiver is one node per receiver, `<base>/<receiver name>`:
//! `track.rstf/…`, `track.sstf/…`, `track.noise_transfer/…` and `noise@<v>kmh/…`. A receiver's
//! results are therefore the same whichever other receivers the study has, and adding one builds
//! only its own nodes. The whole-study artifacts that exports, figures and the report read
//! (`track.rstf`, `track.sstf`, `noise@<v>kmh`) join the parts along their `receiver` axis
//! ([`MergeStage`], a copy of bytes: no arithmetic).

use super::track_radiation::nodes::ReceiverPoint;
use crate::runner::{Ctx, Node, StageError, TypedStage};
use crate::store::Payload;
use serde::{Deserialize, Serialize};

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
