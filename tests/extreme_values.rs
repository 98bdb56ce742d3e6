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
    let (fields, sets) = extreme_sets();
    assert!(fields > 60, "{fields} numeric fields");
    let (mut accepted, mut warned, mut refused) = (0, 0, 0);
    let mut failures = vec![];
    for set in &sets {
        let start = Instant::now();
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            match rnpipe::study::load(None, None, std::slice::from_ref(set)) {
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
    println!(
        "{fields} fields × {} values: {accepted} accepted ({warned} with warnings), {refused} refused",
        VALUES.len()
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // NaN and the infinities are never a physical value: refused wherever a number is read.
    assert!(refused >= 3 * fields, "{refused} refused");
}

/// The numeric fields of the embedded configuration, and every `--set FIELD=V` of them at the
/// extremes (an array of numbers as a one-element array).
fn extreme_sets() -> (usize, Vec<String>) {
    let table: toml::Table = include_str!("../pipeline.toml")
        .parse()
        .expect("the embedded configuration parses");
    let mut fields = vec![];
    numbers(&table, "", &mut fields);
    let sets = fields
        .iter()
        .flat_map(|(field, array)| {
            VALUES.iter().map(move |v| match array {
                true => format!("{field}=[{v}]"),
                false => format!("{field}={v}"),
            })
        })
        .collect();
    (fields.len(), sets)
}

/// Every extreme of [`extreme_sets`] that loads with the smoke profile.
fn accepted_on_smoke() -> Vec<String> {
    extreme_sets()
        .1
        .into_iter()
        .filter(|set| {
            let loads = catch_unwind(AssertUnwindSafe(|| {
                rnpipe::study::load(None, Some("smoke"), std::slice::from_ref(set)).is_ok()
            }));
            matches!(loads, Ok(true))
        })
        .collect()
}

/// The accepted extremes built: each study of the smoke profile with one of them, on one store
/// (what it does not change is reused), ends in a built study or a clean failure (exit 1, an
/// `error:` line), never a panic, and no artifact holds a non-finite number (the runner refuses
/// to store one; `rnpipe status` then finds every artifact it built intact). Long (a smoke
/// build each): run by `scripts/reliability`.
#[test]
#[ignore]
fn accepted_extremes_build_or_fail_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let store = dir.path().join("store");
    let run = |sets: &[&str]| {
        let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_rnpipe"));
        c.arg("--store").arg(&store).args(["--profile", "smoke"]);
        for s in sets {
            c.arg("--set").arg(s);
        }
        c.args(["build", "--no-plots"]).env_remove("RNPIPE_REMOTE");
        c.output().unwrap()
    };
    let base = run(&[]);
    assert!(
        base.status.success(),
        "{}",
        String::from_utf8_lossy(&base.stderr)
    );
    let cases = accepted_on_smoke();
    let (mut built, mut failed) = (0, 0);
    let mut defects = vec![];
    for set in &cases {
        let o = run(&[set.as_str()]);
        let err = String::from_utf8_lossy(&o.stderr);
        match o.status.code() {
            Some(0) => built += 1,
            Some(1) if err.contains("error:") && !err.contains("panicked") => failed += 1,
            code => defects.push(format!("{set}: exit {code:?}: {err}")),
        }
    }
    println!(
        "accepted extremes built: {} cases, {built} built, {failed} failed cleanly",
        cases.len()
    );
    assert!(defects.is_empty(), "{}", defects.join("\n"));
    assert!(cases.len() >= 10, "{} accepted cases", cases.len());
}
