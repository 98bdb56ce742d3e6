//! Every number of the embedded configuration, one at a time, set to NaN, ±∞, 0, −1 and 1e300
//! (`--set FIELD=V`; an array of numbers as a one-element array, a list of tables skipped):
//! each case is either accepted, possibly with warnings, and gives a graph with keys, or refused
//! with configuration errors (exit 2 at the CLI) that name a field and say what is allowed.
//! Never a panic, and within a second a case (the load and the graph; nothing is built).
//! `scripts/reliability` counts the cases.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::{Duration, Instant};

const VALUES: [&str; 6] = ["nan", "inf", "-inf", "0.0", "-1.0", "1e300"];

/// A case that takes longer is a hang.
const CASE_LIMIT: Duration = Duration::from_secs(1);

/// The dotted paths of the numbers (and arrays of numbers) of `table`, but the profiles and
/// the sweep's studies (overrides of the same fields).
fn numbers(table: &toml::Table, prefix: &str, out: &mut Vec<(String, bool)>) {
    for (k, v) in table {
        let path = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            toml::Value::Table(t) if path != "profile" && path != "sweep" => numbers(t, &path, out),
            toml::Value::Float(_) | toml::Value::Integer(_) => out.push((path, false)),
            toml::Value::Array(a)
                if !a.is_empty()
                    && a.iter()
                        .all(|x| matches!(x, toml::Value::Float(_) | toml::Value::Integer(_))) =>
            {
                out.push((path, true))
            }
            _ => {}
        }
    }
}

#[test]
fn every_number_at_every_extreme_is_accepted_or_refused_naming_a_field() {
    let text = include_str!("../pipeline.toml");
    let table: toml::Table = text.parse().expect("the embedded configuration parses");
    let mut fields = vec![];
    numbers(&table, "", &mut fields);
    assert!(fields.len() > 60, "{} numeric fields", fields.len());
    let (mut accepted, mut warned, mut refused) = (0, 0, 0);
    let mut failures = vec![];
    for (field, array) in &fields {
        for v in VALUES {
            let value = if *array {
                format!("[{v}]")
            } else {
                v.to_string()
            };
            let set = format!("{field}={value}");
            let start = Instant::now();
            let outcome = catch_unwind(AssertUnwindSafe(|| {
                match rnpipe::study::load(None, None, std::slice::from_ref(&set)) {
                    Ok(study) => rnpipe::study::graph(&study)
                        .map(|g| (g.nodes().len(), !study.warnings.is_empty()))
                        .map_err(|e| vec![format!("graph: {e}")]),
                    Err(errors) => Err(errors
                        .0
                        .iter()
                        .map(|e| {
                            if e.field.is_empty() || e.message.is_empty() {
                                format!("an error without a field or a message: {e}")
                            } else {
                                String::new()
                            }
                        })
                        .collect()),
                }
            }));
            let took = start.elapsed();
            if took > CASE_LIMIT {
                failures.push(format!("{set}: {took:?}"));
            }
            match outcome {
                Err(_) => failures.push(format!("{set}: panicked")),
                Ok(Ok((nodes, warnings))) => {
                    accepted += 1;
                    warned += usize::from(warnings);
                    if nodes == 0 {
                        failures.push(format!("{set}: accepted with an empty graph"));
                    }
                }
                Ok(Err(messages)) => {
                    refused += 1;
                    let bad: Vec<String> = messages.into_iter().filter(|m| !m.is_empty()).collect();
                    if !bad.is_empty() {
                        failures.push(format!("{set}: {}", bad.join("; ")));
                    }
                }
            }
        }
    }
    println!(
        "{} fields × {} values: {accepted} accepted ({warned} with warnings), {refused} refused",
        fields.len(),
        VALUES.len()
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // NaN and the infinities are never a physical value: refused wherever a number is read.
    assert!(refused >= 3 * fields.len(), "{refused} refused");
}
