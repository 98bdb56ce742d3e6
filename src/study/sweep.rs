//! Design sweeps: a cartesian set of studies over one store (`rnpipe sweep`).
//!
//! An axis is a `--set KEY=V1,V2,…` whose value is not one TOML value but a comma-separated list
//! of them (`track.pad_stiffness_n_per_m=5e7,8e7`; `study.speeds_kmh=[250.0],[350.0]`); a
//! `--set` whose value is one TOML value (`[250.0, 350.0]`) applies to every study. The studies
//! are built one after the other against the same store: a node whose key is shared by several
//! studies (its parameters and inputs do not depend on the axis) is computed once and reused.

use crate::config::{ConfigError, ConfigErrors};

/// One axis: the key and its values (TOML text).
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// Dotted key.
    pub key: String,
    /// Values, each one TOML value.
    pub values: Vec<String>,
}

/// Split a value at the commas outside brackets, braces and quotes.
fn split_top_level(v: &str) -> Vec<String> {
    let (mut out, mut cur, mut depth, mut quote) = (vec![], String::new(), 0i32, None::<char>);
    for c in v.chars() {
        match (quote, c) {
            (Some(q), _) if c == q => quote = None,
            (Some(_), _) => {}
            (None, '"' | '\'') => quote = Some(c),
            (None, '[' | '{') => depth += 1,
            (None, ']' | '}') => depth -= 1,
            (None, ',') if depth == 0 => {
                out.push(cur.trim().to_string());
                cur.clear();
                continue;
            }
            _ => {}
        }
        cur.push(c);
    }
    out.push(cur.trim().to_string());
    out
}

fn is_toml_value(v: &str) -> bool {
    format!("x = {v}").parse::<toml::Table>().is_ok()
}

/// Separate the axes from the fixed overrides of `--set` arguments.
pub fn axes(sets: &[String]) -> Result<(Vec<Axis>, Vec<String>), ConfigErrors> {
    let mut axes = vec![];
    let mut fixed = vec![];
    for s in sets {
        let Some((k, v)) = s.split_once('=') else {
            fixed.push(s.clone());
            continue;
        };
        if is_toml_value(v) {
            fixed.push(s.clone());
            continue;
        }
        let values = split_top_level(v);
        if values.len() < 2 || !values.iter().all(|x| is_toml_value(x)) {
            return Err(ConfigErrors(vec![ConfigError {
                origin: None,
                field: format!("--set {k}"),
                value: v.into(),
                message: "must be one TOML value, or a sweep axis: TOML values separated by commas (e.g. 5e7,8e7)".into(),
            }]));
        }
        axes.push(Axis {
            key: k.trim().to_string(),
            values,
        });
    }
    Ok((axes, fixed))
}

/// The cartesian product: per study, the `KEY=VALUE` overrides and the value index per axis.
pub fn studies(axes: &[Axis]) -> Vec<(Vec<String>, Vec<usize>)> {
    let mut out = vec![(vec![], vec![])];
    for a in axes {
        let mut next = vec![];
        for (sets, idx) in &out {
            for (i, v) in a.values.iter().enumerate() {
                let mut s = sets.clone();
                s.push(format!("{}={v}", a.key));
                let mut ix = idx.clone();
                ix.push(i);
                next.push((s, ix));
            }
        }
        out = next;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_are_comma_lists_of_toml_values() {
        let sets: Vec<String> = [
            "track.pad_stiffness_n_per_m=5e7,8e7,1.2e8",
            "study.speeds_kmh=[250.0, 350.0]",
            "study.speeds_kmh=[250.0],[350.0]",
            "noise.passby=\"train\",\"group\"",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        let (ax, fixed) = axes(&sets).unwrap();
        assert_eq!(fixed, vec!["study.speeds_kmh=[250.0, 350.0]".to_string()]);
        assert_eq!(ax.len(), 3);
        assert_eq!(ax[0].values, vec!["5e7", "8e7", "1.2e8"]);
        assert_eq!(ax[1].values, vec!["[250.0]", "[350.0]"]);
        assert_eq!(ax[2].values, vec!["\"train\"", "\"group\""]);
        let st = studies(&ax);
        assert_eq!(st.len(), 12);
        assert_eq!(st[5].1, vec![1, 0, 1]);
        assert!(axes(&["a.b=1,,2".to_string()]).is_err());
    }
}
