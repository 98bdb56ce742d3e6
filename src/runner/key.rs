//! Cache keys: blake3 over a canonical encoding of everything a node's output depends on.

use serde_json::Value;

/// Canonical, type-tagged encoding of a JSON value: object keys sorted, floats by their IEEE-754
/// bit pattern (never `Hash` or a decimal rendering), integers and floats kept distinct.
pub fn canonical(v: &Value, out: &mut Vec<u8>) {
    match v {
        Value::Null => out.push(b'n'),
        Value::Bool(b) => {
            out.push(b'b');
            out.push(*b as u8);
        }
        Value::Number(n) => {
            if let Some(i) = n.as_i64() {
                out.push(b'i');
                out.extend(i.to_le_bytes());
            } else if let Some(u) = n.as_u64() {
                out.push(b'u');
                out.extend(u.to_le_bytes());
            } else {
                let f = n.as_f64().unwrap_or(f64::NAN);
                // +0.0 and −0.0 are the same parameter.
                let f = if f == 0.0 { 0.0 } else { f };
                out.push(b'f');
                out.extend(f.to_bits().to_le_bytes());
            }
        }
        Value::String(s) => {
            out.push(b's');
            out.extend((s.len() as u64).to_le_bytes());
            out.extend(s.as_bytes());
        }
        Value::Array(a) => {
            out.push(b'a');
            out.extend((a.len() as u64).to_le_bytes());
            for x in a {
                canonical(x, out);
            }
        }
        Value::Object(o) => {
            out.push(b'o');
            out.extend((o.len() as u64).to_le_bytes());
            let mut keys: Vec<&String> = o.keys().collect();
            keys.sort();
            for k in keys {
                out.extend((k.len() as u64).to_le_bytes());
                out.extend(k.as_bytes());
                canonical(&o[k], out);
            }
        }
    }
}

/// The key of a node: `blake3("rnpipe-node-key-v1" ‖ stage ‖ code version ‖ canonical(params) ‖
/// sorted (input id, input key) pairs)`, as hex.
pub fn node_key(
    stage: &str,
    code_version: &str,
    params: &Value,
    inputs: &[(String, String)],
) -> String {
    let mut buf = Vec::new();
    buf.extend(b"rnpipe-node-key-v1");
    for s in [stage, code_version] {
        buf.extend((s.len() as u64).to_le_bytes());
        buf.extend(s.as_bytes());
    }
    canonical(params, &mut buf);
    let mut ins: Vec<&(String, String)> = inputs.iter().collect();
    ins.sort();
    buf.extend((ins.len() as u64).to_le_bytes());
    for (id, key) in ins {
        for s in [id, key] {
            buf.extend((s.len() as u64).to_le_bytes());
            buf.extend(s.as_bytes());
        }
    }
    blake3::hash(&buf).to_hex().to_string()
}

/// Differences between two parameter trees, as `path: old -> new` lines (for `status`/`why`).
pub fn diff(old: &Value, new: &Value, path: &str, out: &mut Vec<String>) {
    match (old, new) {
        (Value::Object(a), Value::Object(b)) => {
            let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
            keys.sort();
            keys.dedup();
            for k in keys {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                match (a.get(k), b.get(k)) {
                    (Some(x), Some(y)) => diff(x, y, &p, out),
                    (Some(x), None) => out.push(format!("{p}: {x} -> (removed)")),
                    (None, Some(y)) => out.push(format!("{p}: (absent) -> {y}")),
                    (None, None) => {}
                }
            }
        }
        _ => {
            let mut a = vec![];
            let mut b = vec![];
            canonical(old, &mut a);
            canonical(new, &mut b);
            if a != b {
                out.push(format!(
                    "{}: {old} -> {new}",
                    if path.is_empty() { "." } else { path }
                ));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn key_is_order_independent_and_float_exact() {
        let a = node_key(
            "s",
            "1",
            &json!({"x": 1.0, "y": [1, 2]}),
            &[("b".into(), "k2".into()), ("a".into(), "k1".into())],
        );
        let b = node_key(
            "s",
            "1",
            &json!({"y": [1, 2], "x": 1.0}),
            &[("a".into(), "k1".into()), ("b".into(), "k2".into())],
        );
        assert_eq!(a, b);
        let c = node_key(
            "s",
            "1",
            &json!({"x": 1.0000000000000002, "y": [1, 2]}),
            &[("a".into(), "k1".into()), ("b".into(), "k2".into())],
        );
        assert_ne!(a, c, "one ulp changes the key");
        let d = node_key(
            "s",
            "2",
            &json!({"x": 1.0, "y": [1, 2]}),
            &[("a".into(), "k1".into()), ("b".into(), "k2".into())],
        );
        assert_ne!(a, d, "code version enters the key");
        let mut lines = vec![];
        diff(
            &json!({"t": {"k": 1.0, "z": 2}}),
            &json!({"t": {"k": 2.0, "z": 2}}),
            "",
            &mut lines,
        );
        assert_eq!(lines, vec!["t.k: 1.0 -> 2.0".to_string()]);
    }

    /// Parameters read back from an artifact's JSON metadata are the bits that were written
    /// (serde_json's `float_roundtrip`): `why` and `status` compare them with the graph's and
    /// must not report a parameter as changed by a parse one ulp off.
    #[test]
    fn parameters_round_trip_through_json_to_the_bit() {
        let mut x = 0.0f64;
        let mut values = vec![350.0 / 3.6, 0.325 + 0.65, 0.1 + 0.2, 1.0 / 3.0];
        for _ in 0..2000 {
            // A deterministic spread of magnitudes and mantissas.
            x = (x * 1.618_033_988_749_895 + 0.414_213_562_373_095).fract();
            values.push((x - 0.5) * 10f64.powi((x * 40.0) as i32 - 20));
        }
        let v = serde_json::to_value(&values).unwrap();
        let text = serde_json::to_string(&v).unwrap();
        let back: Value = serde_json::from_str(&text).unwrap();
        let mut lines = vec![];
        diff(&v, &back, "", &mut lines);
        assert!(lines.is_empty(), "{lines:?}");
    }
}
