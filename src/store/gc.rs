//! Which objects a garbage collection removes.
//!
//! An object is a candidate when no kept key names it (temporary files left by a killed build
//! have no key and are always candidates) and it is at least `min_age_seconds` old. Without a
//! size limit every candidate goes; with one, the oldest candidates go first, and only until the
//! whole store is within the limit.

use super::ObjectInfo;
use std::cmp::Reverse;
use std::collections::HashSet;

/// What to keep.
#[derive(Clone, Debug, Default)]
pub struct GcPolicy {
    /// Keys still referenced (by the configurations to keep).
    pub keep: HashSet<String>,
    /// Only objects at least this old may go (s).
    pub min_age_seconds: u64,
    /// Remove only as much as needed for the store to hold at most this many bytes.
    pub max_bytes: Option<u64>,
}

/// The objects of `objects` (the whole store) that `policy` removes, oldest first when a size
/// limit applies.
pub fn select(objects: &[ObjectInfo], policy: &GcPolicy) -> Vec<ObjectInfo> {
    let mut candidates: Vec<ObjectInfo> = objects
        .iter()
        .filter(|o| {
            o.key.as_ref().is_none_or(|k| !policy.keep.contains(k))
                && o.age_seconds >= policy.min_age_seconds
        })
        .cloned()
        .collect();
    let Some(limit) = policy.max_bytes else {
        return candidates;
    };
    candidates.sort_by_key(|o| Reverse(o.age_seconds));
    let mut total: u64 = objects.iter().map(|o| o.bytes).sum();
    candidates
        .into_iter()
        .take_while(|o| {
            let go = total > limit;
            total = total.saturating_sub(o.bytes);
            go
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn obj(key: Option<&str>, bytes: u64, age_seconds: u64) -> ObjectInfo {
        ObjectInfo {
            key: key.map(str::to_string),
            path: PathBuf::from(key.unwrap_or("tmp")),
            bytes,
            age_seconds,
        }
    }

    fn keys(v: &[ObjectInfo]) -> Vec<&str> {
        v.iter().map(|o| o.key.as_deref().unwrap_or("-")).collect()
    }

    #[test]
    fn kept_and_young_objects_stay_and_temporaries_go() {
        let objects = [
            obj(Some("a"), 10, 100),
            obj(Some("b"), 10, 5),
            obj(Some("c"), 10, 100),
            obj(None, 10, 100),
        ];
        let policy = GcPolicy {
            keep: HashSet::from(["a".to_string()]),
            min_age_seconds: 50,
            max_bytes: None,
        };
        assert_eq!(keys(&select(&objects, &policy)), ["c", "-"]);
    }

    #[test]
    fn a_size_limit_removes_the_oldest_until_the_store_fits() {
        let objects = [
            obj(Some("new"), 40, 10),
            obj(Some("old"), 30, 300),
            obj(Some("mid"), 20, 200),
            obj(Some("kept"), 50, 999),
        ];
        let policy = |max| GcPolicy {
            keep: HashSet::from(["kept".to_string()]),
            min_age_seconds: 0,
            max_bytes: Some(max),
        };
        // 140 bytes in all: 110 needs "old" only, 90 "old" and "mid", 0 every candidate.
        assert_eq!(keys(&select(&objects, &policy(110))), ["old"]);
        assert_eq!(keys(&select(&objects, &policy(90))), ["old", "mid"]);
        assert_eq!(keys(&select(&objects, &policy(0))), ["old", "mid", "new"]);
        assert!(select(&objects, &policy(140)).is_empty());
    }
}
