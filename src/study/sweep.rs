//! Design sweeps: a set of studies over one store (`rnpipe sweep`).
//!
//! A sweep is defined by `[sweep]` in the configuration or on the command line (which replaces
//! it). Its studies are the listed ones (each a set of overrides; none listed: the study itself),
//! each crossed with the cartesian product of the axes. On the command line an axis is a
//! `--set KEY=V1,V2,…` whose value is not one TOML value but a comma-separated list of them
//! (`track.pad_stiffness_n_per_m=5e7,8e7`; `study.speeds_kmh=[250.0],[350.0]`); a `--set` whose
//! value is one TOML value (`[250.0, 350.0]`) applies to every study; a listed study is
//! `--study 'KEY=V;KEY=V'`.
//!
//! Every study is a full study with its own graph; a node whose key is shared by several studies
//! (its parameters and inputs do not depend on what the sweep changes) is one artifact in the
//! store, computed once. [`layers`] orders the distinct nodes of all studies by dependency depth
//! for a cluster ([`super::slurm`]); [`results`] reads every study's levels into one table
//! (`sweep.results`: a row per study, its parameters and overall levels).

use super::config::SweepConfig;
use super::noise::nodes::{levels, ReceiverLevels, LEVEL_SOURCES};
use crate::config::{ConfigError, ConfigErrors};
use crate::runner::{Action, BuildReport, Graph};
use crate::store::Store;
use crate::study::ids::speed_label;
use crate::study::loaded::LoadedStudy;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// One axis: the key and its values (TOML text).
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// Dotted key.
    pub key: String,
    /// Values, each one TOML value.
    pub values: Vec<String>,
}

/// A sweep: listed studies crossed with cartesian axes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Definition {
    /// Listed studies, each a list of `(key, TOML value)` overrides, in the order written.
    pub listed: Vec<Vec<(String, String)>>,
    /// Cartesian axes.
    pub axes: Vec<Axis>,
}

/// One study of a sweep: its number and the overrides that make it.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    /// Position in the sweep (0-based).
    pub index: usize,
    /// `(key, TOML value)` in the order of [`Definition::columns`]; keys a listed study leaves
    /// alone are absent.
    pub params: Vec<(String, String)>,
}

impl Point {
    /// The `KEY=VALUE` overrides, in the form `--set` takes.
    pub fn sets(&self) -> Vec<String> {
        self.params
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect()
    }

    /// A short label: `k=v k=v`.
    pub fn label(&self) -> String {
        self.sets().join(" ")
    }
}

fn error(field: &str, value: &str, message: &str) -> ConfigErrors {
    ConfigErrors(vec![ConfigError {
        origin: None,
        field: field.into(),
        value: value.into(),
        message: message.into(),
    }])
}

/// Split a value at the commas (or another separator) outside brackets, braces and quotes.
fn split_top_level(v: &str, sep: char) -> Vec<String> {
    let (mut out, mut cur, mut depth, mut quote) = (vec![], String::new(), 0i32, None::<char>);
    for c in v.chars() {
        match (quote, c) {
            (Some(q), _) if c == q => quote = None,
            (Some(_), _) => {}
            (None, '"' | '\'') => quote = Some(c),
            (None, '[' | '{') => depth += 1,
            (None, ']' | '}') => depth -= 1,
            (None, s) if s == sep && depth == 0 => {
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
        let values = split_top_level(v, ',');
        if values.len() < 2 || !values.iter().all(|x| is_toml_value(x)) {
            return Err(error(
                &format!("--set {k}"),
                v,
                "must be one TOML value, or a sweep axis: TOML values separated by commas (e.g. 5e7,8e7)",
            ));
        }
        axes.push(Axis {
            key: k.trim().to_string(),
            values,
        });
    }
    Ok((axes, fixed))
}

/// A listed study of the command line: `KEY=VALUE;KEY=VALUE` (each value one TOML value).
pub fn listed_study(text: &str) -> Result<Vec<(String, String)>, ConfigErrors> {
    let mut out = vec![];
    for part in split_top_level(text, ';') {
        let Some((k, v)) = part.split_once('=') else {
            return Err(error(
                "--study",
                text,
                "must be KEY=VALUE pairs separated by ';' (e.g. 'track.pad_stiffness_n_per_m=8e7;roughness.seed=2')",
            ));
        };
        if !is_toml_value(v) {
            return Err(error(
                &format!("--study {}", k.trim()),
                v,
                "must be one TOML value",
            ));
        }
        out.push((k.trim().to_string(), v.trim().to_string()));
    }
    Ok(out)
}

impl Definition {
    /// The sweep of `[sweep]`.
    pub fn from_config(c: &SweepConfig) -> Result<Self, ConfigErrors> {
        let mut axes = vec![];
        for (i, a) in c.axes.iter().enumerate() {
            if a.values.is_empty() {
                return Err(error(
                    &format!("sweep.axes[{i}].values"),
                    "[]",
                    "needs at least one value",
                ));
            }
            axes.push(Axis {
                key: a.key.clone(),
                values: a.values.iter().map(|v| v.to_string()).collect(),
            });
        }
        let listed = c
            .studies
            .iter()
            .map(|t| t.iter().map(|(k, v)| (k.clone(), v.to_string())).collect())
            .collect();
        let d = Definition { listed, axes };
        d.check("sweep")?;
        Ok(d)
    }

    /// The sweep of the command line: axes of `--set` and `--study` lists.
    pub fn from_args(axes: Vec<Axis>, studies: &[String]) -> Result<Self, ConfigErrors> {
        let listed = studies
            .iter()
            .map(|s| listed_study(s))
            .collect::<Result<Vec<_>, _>>()?;
        let d = Definition { listed, axes };
        d.check("--set")?;
        Ok(d)
    }

    fn check(&self, origin: &str) -> Result<(), ConfigErrors> {
        let mut seen = std::collections::HashSet::new();
        for a in &self.axes {
            if !seen.insert(a.key.as_str()) {
                return Err(error(
                    &format!("{origin} axis {}", a.key),
                    &a.values.join(","),
                    "is given twice: one axis per key",
                ));
            }
        }
        for l in &self.listed {
            for (k, v) in l {
                if seen.contains(k.as_str()) {
                    return Err(error(
                        &format!("{origin} study {k}"),
                        v,
                        "is also an axis: a key is either swept by an axis or set by the listed studies",
                    ));
                }
            }
        }
        Ok(())
    }

    /// True when the sweep has a single study with nothing changed.
    pub fn is_empty(&self) -> bool {
        self.axes.is_empty() && self.listed.iter().all(|l| l.is_empty())
    }

    /// Parameter columns: the listed studies' keys in order of appearance, then the axes'.
    pub fn columns(&self) -> Vec<String> {
        let mut cols: Vec<String> = vec![];
        for l in &self.listed {
            for (k, _) in l {
                if !cols.contains(k) {
                    cols.push(k.clone());
                }
            }
        }
        cols.extend(self.axes.iter().map(|a| a.key.clone()));
        cols
    }

    /// How many of [`Definition::columns`] (the first) are set by the listed studies.
    pub fn listed_columns(&self) -> usize {
        self.columns().len() - self.axes.len()
    }

    /// The studies: each listed study (or the study itself) crossed with the axes' product, the
    /// last axis varying fastest.
    pub fn points(&self) -> Vec<Point> {
        let cols = self.columns();
        let base: Vec<Vec<(String, String)>> = if self.listed.is_empty() {
            vec![vec![]]
        } else {
            self.listed.clone()
        };
        let mut combos: Vec<Vec<(String, String)>> = vec![vec![]];
        for a in &self.axes {
            combos = combos
                .into_iter()
                .flat_map(|c| {
                    a.values.iter().map(move |v| {
                        let mut c = c.clone();
                        c.push((a.key.clone(), v.clone()));
                        c
                    })
                })
                .collect();
        }
        let mut out = vec![];
        for b in &base {
            for c in &combos {
                let all: Vec<(String, String)> = b.iter().chain(c).cloned().collect();
                let params = cols
                    .iter()
                    .filter_map(|k| all.iter().find(|(kk, _)| kk == k).cloned())
                    .collect();
                out.push(Point {
                    index: out.len(),
                    params,
                });
            }
        }
        out
    }
}

/// One study of a sweep, loaded: the point, the study and its graph.
pub struct Member {
    /// Which study.
    pub point: Point,
    /// Its configuration.
    pub study: LoadedStudy,
    /// Its graph.
    pub graph: Graph,
}

/// A sweep as `rnpipe sweep` defines it: its definition, its studies loaded, the axes and the
/// overrides that apply to every study.
pub struct Sweep {
    /// The listed studies and the axes.
    pub def: Definition,
    /// Every study, loaded.
    pub members: Vec<Member>,
    /// The axes of the `--set KEY=V1,V2,...` overrides.
    pub axes: Vec<Axis>,
    /// The overrides that are not axes: they apply to every study.
    pub fixed: Vec<String>,
    /// Whether the axes or studies came from the caller (else from `[sweep]`).
    pub from_args: bool,
}

/// Define and load a sweep: from the axes among `sets` and the `studies` lists
/// (`KEY=VALUE;KEY=VALUE` each) if there are any, else from `[sweep]` of the configuration. A
/// sweep without studies is an error.
pub fn define(
    config: Option<&Path>,
    profile: Option<&str>,
    sets: &[String],
    studies: &[String],
) -> Result<Sweep, ConfigErrors> {
    let (axes, fixed) = self::axes(sets)?;
    let from_args = !axes.is_empty() || !studies.is_empty();
    let def = if from_args {
        Definition::from_args(axes.clone(), studies)?
    } else {
        let base = super::load(config, profile, &fixed)?;
        Definition::from_config(&base.config.sweep)?
    };
    if def.is_empty() {
        return Err(error(
            "sweep",
            "",
            "the sweep has no studies: give axes or studies in [sweep] of the configuration, --set KEY=V1,V2,... axes or --study 'KEY=VALUE;...' lists",
        ));
    }
    let members = load_members(config, profile, &fixed, &def.points())?;
    Ok(Sweep {
        def,
        members,
        axes,
        fixed,
        from_args,
    })
}

/// Load every study of a sweep (`fixed`: overrides for all of them). A study whose overrides
/// are invalid is reported with its number and overrides.
pub fn load_members(
    config: Option<&Path>,
    profile: Option<&str>,
    fixed: &[String],
    points: &[Point],
) -> Result<Vec<Member>, ConfigErrors> {
    points
        .iter()
        .map(|p| {
            let mut sets = fixed.to_vec();
            sets.extend(p.sets());
            let study = super::load(config, profile, &sets).map_err(|mut e| {
                for x in &mut e.0 {
                    x.message = format!("{} (sweep study {}: {})", x.message, p.index, p.label());
                }
                e
            })?;
            let graph = super::graph(&study)
                .map_err(|e| error("sweep", &p.label(), &format!("graph: {e}")))?;
            Ok(Member {
                point: p.clone(),
                study,
                graph,
            })
        })
        .collect()
}

/// What building a sweep's studies one after the other did: every study's report, and how
/// often each key was computed (once, if the store shares nodes as it should).
#[derive(Debug, Default)]
pub struct Tally {
    /// `{"study", "sets", "build"}` per study, in order.
    pub reports: Vec<serde_json::Value>,
    /// Times each key was built.
    pub built: std::collections::BTreeMap<String, usize>,
    /// Every key of every study.
    pub distinct: std::collections::BTreeSet<String>,
}

impl Tally {
    /// Add one study's build.
    pub fn add(&mut self, m: &Member, rep: &BuildReport) {
        for n in &rep.nodes {
            self.distinct.insert(n.key.clone());
            if n.action == Action::Built {
                *self.built.entry(n.key.clone()).or_default() += 1;
            }
        }
        self.reports.push(
            serde_json::json!({"study": m.point.index, "sets": m.point.sets(), "build": rep}),
        );
    }
    /// Keys built more than once.
    pub fn twice(&self) -> usize {
        self.built.values().filter(|c| **c > 1).count()
    }
}

/// A node to compute on a cluster: the study that has it and its id there.
#[derive(Clone, Debug, PartialEq)]
pub struct Task {
    /// Index of the study (in the sweep) whose graph the task builds.
    pub study: usize,
    /// Node id.
    pub node: String,
    /// Its key.
    pub key: String,
}

/// The distinct nodes of all studies (by key), in layers: a node's layer is one more than the
/// deepest of its inputs', so that every node of a layer can run at once once the layers before
/// it are done. A key shared by several studies is one task, taken from the first study that
/// has it. [`pending`] keeps those a build still needs.
pub fn layers(members: &[Member]) -> Vec<Vec<Task>> {
    let mut depth: HashMap<String, usize> = HashMap::new();
    let mut first: Vec<Task> = vec![];
    for (m, member) in members.iter().enumerate() {
        let g = &member.graph;
        // Graph nodes are stored in dependency order (inputs first).
        for n in g.nodes() {
            let key = g.key(&n.id).expect("node of the graph").to_string();
            if depth.contains_key(&key) {
                continue;
            }
            let d = g
                .input_keys(&n.id)
                .expect("node of the graph")
                .values()
                .map(|k| depth[k] + 1)
                .max()
                .unwrap_or(0);
            depth.insert(key.clone(), d);
            first.push(Task {
                study: m,
                node: n.id.clone(),
                key,
            });
        }
    }
    let n = depth.values().max().map_or(0, |d| d + 1);
    let mut out: Vec<Vec<Task>> = vec![vec![]; n];
    for t in first {
        out[depth[&t.key]].push(t);
    }
    out
}

/// The tasks of `layers` for which `keep(key)` holds (e.g. those not yet in the store), each in
/// the layer it had; layers left empty are dropped.
pub fn pending(layers: &[Vec<Task>], keep: impl Fn(&str) -> bool) -> Vec<Vec<Task>> {
    layers
        .iter()
        .map(|l| {
            l.iter()
                .filter(|t| keep(&t.key))
                .cloned()
                .collect::<Vec<_>>()
        })
        .filter(|l| !l.is_empty())
        .collect()
}

/// A cell of the results table.
#[derive(Clone, Debug, PartialEq)]
pub enum Cell {
    /// A parameter's TOML value (empty: the study's own).
    Param(String),
    /// A number.
    Number(f64),
}

/// `sweep.results`: a row per study, its parameters and its overall levels.
#[derive(Clone, Debug, PartialEq)]
pub struct Results {
    /// Column names: `study`, the parameter keys, then `{source}_dba_{receiver}_{speed}` for
    /// sources total, wheel, rail and slab.
    pub columns: Vec<String>,
    /// Rows.
    pub rows: Vec<Vec<Cell>>,
    /// Number of parameter columns (after `study`).
    pub params: usize,
    /// How many of them (the first) come from the listed studies.
    pub listed: usize,
}

/// The overall levels of every study (pass-by set of each study's `noise.passby`), read from the
/// store without building; a study whose noise nodes are missing is an error naming them.
pub fn results(def: &Definition, members: &[Member], store: &Store) -> Result<Results, String> {
    let param_cols = def.columns();
    // Levels per study: (speed label, receiver name) -> [total, wheel, rail, slab].
    let mut per: Vec<Vec<(String, String, [f64; 4])>> = vec![];
    let mut missing = vec![];
    for m in members {
        let set = super::noise::export::passby_set(&m.study, &Default::default())
            .map_err(|e| e.to_string())?;
        let (mut lv, mut gone) = (vec![], vec![]);
        for v in &m.study.config.study.speeds_kmh {
            let id = super::ids::PerSpeed::Noise.at(*v);
            let key = m.graph.key(&id).map_err(|e| e.to_string())?;
            match store.read(key) {
                Ok(a) => {
                    let l: Vec<ReceiverLevels> =
                        levels(&a.payload, set).map_err(|e| format!("{id}: {e}"))?;
                    for r in l {
                        lv.push((speed_label(*v), r.receiver.name.clone(), r.overall_dba));
                    }
                }
                Err(_) => gone.push(id),
            }
        }
        if !gone.is_empty() {
            missing.push(format!("study {} ({})", m.point.index, gone.join(", ")));
        }
        per.push(lv);
    }
    if !missing.is_empty() {
        return Err(format!(
            "not built: {} (build them with `rnpipe sweep` or the Slurm jobs of `--emit slurm`)",
            missing.join("; ")
        ));
    }
    // Level columns: the union over studies, in order of appearance.
    let mut level_cols: Vec<(String, String)> = vec![];
    for lv in &per {
        for (s, r, _) in lv {
            if !level_cols.iter().any(|(a, b)| a == s && b == r) {
                level_cols.push((s.clone(), r.clone()));
            }
        }
    }
    let mut columns = vec!["study".to_string()];
    columns.extend(param_cols.iter().cloned());
    for (s, r) in &level_cols {
        for src in LEVEL_SOURCES {
            columns.push(format!("{src}_dba_{r}_{s}"));
        }
    }
    let rows = members
        .iter()
        .zip(&per)
        .map(|(m, lv)| {
            let mut row = vec![Cell::Number(m.point.index as f64)];
            for k in &param_cols {
                let v = m.point.params.iter().find(|(kk, _)| kk == k);
                row.push(Cell::Param(v.map(|p| p.1.clone()).unwrap_or_default()));
            }
            for (s, r) in &level_cols {
                match lv.iter().find(|(a, b, _)| a == s && b == r) {
                    Some((_, _, o)) => row.extend(o.iter().map(|x| Cell::Number(*x))),
                    None => row.extend((0..4).map(|_| Cell::Number(f64::NAN))),
                }
            }
            row
        })
        .collect();
    Ok(Results {
        columns,
        rows,
        params: param_cols.len(),
        listed: def.listed_columns(),
    })
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

impl Results {
    /// CSV with a header line; levels to 0.001 dB, a study without a column's speed or
    /// receiver left empty.
    pub fn to_csv(&self) -> String {
        let mut text = self.columns.join(",") + "\n";
        for r in &self.rows {
            let cells: Vec<String> = r
                .iter()
                .enumerate()
                .map(|(i, c)| match c {
                    Cell::Param(s) => csv_field(s),
                    Cell::Number(x) if !x.is_finite() => String::new(),
                    Cell::Number(x) if i == 0 => format!("{x}"),
                    Cell::Number(x) => format!("{x:.3}"),
                })
                .collect();
            text += &(cells.join(",") + "\n");
        }
        text
    }

    /// JSON `{"columns": [...], "rows": [[...]]}`: parameters as JSON values where TOML and JSON
    /// agree (numbers, strings, booleans, arrays of them), levels as numbers, missing as null.
    pub fn to_json(&self) -> serde_json::Value {
        let rows: Vec<serde_json::Value> = self
            .rows
            .iter()
            .map(|r| {
                r.iter()
                    .map(|c| match c {
                        Cell::Param(s) if s.is_empty() => serde_json::Value::Null,
                        Cell::Param(s) => format!("x = {s}")
                            .parse::<toml::Table>()
                            .ok()
                            .and_then(|t| serde_json::to_value(&t["x"]).ok())
                            .unwrap_or_else(|| serde_json::Value::String(s.clone())),
                        Cell::Number(x) if x.is_finite() => serde_json::json!(x),
                        Cell::Number(_) => serde_json::Value::Null,
                    })
                    .collect()
            })
            .collect();
        serde_json::json!({"columns": self.columns, "rows": rows})
    }

    /// The value of column `name` in row `row`, if a finite number.
    fn number(&self, row: usize, col: usize) -> Option<f64> {
        match &self.rows[row][col] {
            Cell::Number(x) if x.is_finite() => Some(*x),
            Cell::Param(s) => s.parse::<f64>().ok().filter(|x| x.is_finite()),
            _ => None,
        }
    }

    /// Curves for the figure: per receiver, the total overall level against the swept number
    /// with the most distinct values (ties: the widest relative range; none: the study number),
    /// one curve per speed and combination of the other parameters, except that the parameters
    /// of a listed study move together with x when x is one of them. Also the x label and
    /// whether the x axis is logarithmic (positive values spanning more than a factor of 5).
    #[allow(clippy::type_complexity)]
    pub fn curves(
        &self,
    ) -> (
        (String, bool),
        Vec<(String, Vec<(String, Vec<(f64, f64)>)>)>,
    ) {
        let n = self.rows.len();
        let distinct = |c: usize| {
            (0..n)
                .filter_map(|r| self.number(r, c).map(f64::to_bits))
                .collect::<std::collections::BTreeSet<_>>()
                .len()
        };
        // The swept number with the most distinct values, then the widest relative range.
        let spread = |c: usize| {
            let v: Vec<f64> = (0..n).filter_map(|r| self.number(r, c)).collect();
            let (lo, hi) = v.iter().fold((f64::MAX, f64::MIN), |(a, b), x| {
                (a.min(x.abs()), b.max(x.abs()))
            });
            if lo > 0.0 {
                hi / lo
            } else {
                hi - lo
            }
        };
        let x_col = (1..=self.params)
            .filter(|&c| (0..n).all(|r| self.number(r, c).is_some()) && distinct(c) > 1)
            .max_by(|&a, &b| {
                (distinct(a), spread(a))
                    .partial_cmp(&(distinct(b), spread(b)))
                    .unwrap_or(std::cmp::Ordering::Equal)
                    .then(b.cmp(&a))
            });
        // A listed study's parameters vary together: with x one of them, the others do not make
        // curves of their own.
        let listed = |c: usize| c <= self.listed;
        let splits = |pc: usize| match x_col {
            Some(x) => pc != x && !(listed(x) && listed(pc)),
            None => false,
        };
        let xs: Vec<f64> = (0..n)
            .map(|r| match x_col {
                Some(c) => self.number(r, c).unwrap_or(f64::NAN),
                None => r as f64,
            })
            .collect();
        let (lo, hi) = xs
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(*x), b.max(*x)));
        let log_x = x_col.is_some() && lo > 0.0 && hi / lo > 5.0;
        let xlabel = x_col.map_or("study".to_string(), |c| self.columns[c].clone());
        type Panel = (String, Vec<(String, Vec<(f64, f64)>)>);
        let mut panels: Vec<Panel> = vec![];
        for (c, name) in self.columns.iter().enumerate() {
            let Some(rest) = name.strip_prefix("total_dba_") else {
                continue;
            };
            let (receiver, speed) = rest.rsplit_once('_').unwrap_or((rest, ""));
            let title = format!("L_Aeq {receiver} (dB(A))");
            let pi = match panels.iter().position(|p| p.0 == title) {
                Some(i) => i,
                None => {
                    panels.push((title, vec![]));
                    panels.len() - 1
                }
            };
            for (r, x) in xs.iter().enumerate() {
                let Some(y) = self.number(r, c) else { continue };
                let mut label = vec![speed.to_string()];
                if x_col.is_some() {
                    label.extend((1..=self.params).filter(|&pc| splits(pc)).filter_map(|pc| {
                        match &self.rows[r][pc] {
                            Cell::Param(s) if !s.is_empty() => {
                                let short = self.columns[pc].rsplit('.').next().unwrap_or("");
                                Some(format!("{short}={s}"))
                            }
                            _ => None,
                        }
                    }));
                }
                let label = label.join(" ");
                let curves = &mut panels[pi].1;
                match curves.iter_mut().find(|cv| cv.0 == label) {
                    Some(cv) => cv.1.push((*x, y)),
                    None => curves.push((label, vec![(*x, y)])),
                }
            }
        }
        for p in &mut panels {
            for cv in &mut p.1 {
                cv.1.sort_by(|a, b| a.0.total_cmp(&b.0));
            }
        }
        ((xlabel, log_x), panels)
    }
}

/// Write `sweep_results.csv` and `sweep_results.json` into `out`, and the figure
/// `sweep_results.svg`/`.png` (skipped with a message when no font is installed).
pub fn write_results(r: &Results, out: &Path) -> Result<Vec<PathBuf>, String> {
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let csv = out.join("sweep_results.csv");
    crate::store::write_atomic(&csv, r.to_csv().as_bytes())
        .map_err(|e| format!("{}: {e}", csv.display()))?;
    let json = out.join("sweep_results.json");
    let text = serde_json::to_string_pretty(&r.to_json()).map_err(|e| e.to_string())?;
    crate::store::write_atomic(&json, text.as_bytes())
        .map_err(|e| format!("{}: {e}", json.display()))?;
    let mut files = vec![csv, json];
    let ((xlabel, log_x), panels) = r.curves();
    if !panels.is_empty() {
        match super::plots::sweep_figure(out, (&xlabel, log_x), &panels) {
            Ok(f) => files.extend(f),
            Err(e) => eprintln!("warning: sweep figure not written: {e}"),
        }
    }
    Ok(files)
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
        let d = Definition::from_args(ax, &[]).unwrap();
        let st = d.points();
        assert_eq!(st.len(), 12);
        assert_eq!(
            st[5].sets(),
            vec![
                "track.pad_stiffness_n_per_m=8e7",
                "study.speeds_kmh=[250.0]",
                "noise.passby=\"group\""
            ]
        );
        assert!(axes(&["a.b=1,,2".to_string()]).is_err());
    }

    #[test]
    fn listed_studies_cross_the_axes() {
        let (ax, _) = axes(&["roughness.seed=1,2".to_string()]).unwrap();
        let d = Definition::from_args(
            ax,
            &[
                "track.pad_stiffness_n_per_m=2e7;track.pad_loss_factor=0.25".into(),
                "track.pad_stiffness_n_per_m=1e8".into(),
            ],
        )
        .unwrap();
        assert_eq!(
            d.columns(),
            vec![
                "track.pad_stiffness_n_per_m",
                "track.pad_loss_factor",
                "roughness.seed"
            ]
        );
        let p = d.points();
        assert_eq!(p.len(), 4);
        assert_eq!(
            p[1].label(),
            "track.pad_stiffness_n_per_m=2e7 track.pad_loss_factor=0.25 roughness.seed=2"
        );
        assert_eq!(
            p[2].label(),
            "track.pad_stiffness_n_per_m=1e8 roughness.seed=1"
        );
        // A key both listed and swept is refused, as is a listed study that is not KEY=VALUE.
        let (ax, _) = axes(&["roughness.seed=1,2".to_string()]).unwrap();
        assert!(Definition::from_args(ax, &["roughness.seed=3".into()]).is_err());
        assert!(Definition::from_args(vec![], &["roughness.seed".into()]).is_err());
        assert!(Definition::from_args(vec![], &["roughness.seed=1,2".into()]).is_err());
    }

    #[test]
    fn the_embedded_sweep_is_three_pads_by_two_seeds() {
        let s = super::super::load(None, None, &[]).unwrap();
        let d = Definition::from_config(&s.config.sweep).unwrap();
        let p = d.points();
        assert_eq!(p.len(), 6);
        assert_eq!(
            p[5].label(),
            "track.pad_stiffness_n_per_m=108800000.0 track.pad_loss_factor=0.15 roughness.seed=2"
        );
    }

    #[test]
    fn layers_put_every_input_in_an_earlier_layer_and_shared_nodes_once() {
        let (ax, fixed) = axes(&[
            "study.speeds_kmh=[250.0, 350.0]".to_string(),
            "track.pad_stiffness_n_per_m=5e7,8e7".into(),
            "roughness.seed=1,2".into(),
        ])
        .unwrap();
        let d = Definition::from_args(ax, &[]).unwrap();
        let members = load_members(None, Some("smoke"), &fixed, &d.points()).unwrap();
        let all = layers(&members);
        let mut layer_of: HashMap<String, usize> = HashMap::new();
        for (i, l) in all.iter().enumerate() {
            for t in l {
                assert!(
                    layer_of.insert(t.key.clone(), i).is_none(),
                    "{} twice",
                    t.node
                );
            }
        }
        let mut distinct = std::collections::HashSet::new();
        for m in &members {
            for n in m.graph.nodes() {
                let key = m.graph.key(&n.id).unwrap();
                distinct.insert(key.to_string());
                let l = layer_of[key];
                for k in m.graph.input_keys(&n.id).unwrap().values() {
                    assert!(
                        layer_of[k] < l,
                        "{}: an input is not in an earlier layer",
                        n.id
                    );
                }
            }
        }
        assert_eq!(layer_of.len(), distinct.len());
        // The pad changes the track's receptances, not the rail's boundary solutions: those are
        // one task for the four studies; the seed changes only the forces and what follows.
        let count = |id: &str| all.iter().flatten().filter(|t| t.node == id).count();
        assert_eq!(count("track.rail_boundary"), 1);
        assert_eq!(count("track.receptance@350kmh"), 2);
        assert_eq!(count("forces@350kmh"), 4);
        // Filtering keeps the layering: a filtered task is in the layer it had.
        let some = pending(&all, |k| layer_of[k] != 0);
        assert_eq!(some.len(), all.len() - 1);
        assert_eq!(some[0], all[1]);
    }

    #[test]
    fn the_figure_puts_the_widest_listed_number_on_x_and_the_axes_in_curves() {
        // The embedded sweep's shape: three listed pads (loss factor, stiffness) x two seeds.
        let mut rows = vec![];
        for (i, (eta, k)) in [("0.25", "2.72e7"), ("0.2", "5.44e7"), ("0.15", "1.088e8")]
            .iter()
            .enumerate()
        {
            for seed in ["1", "2"] {
                rows.push(vec![
                    Cell::Number(rows.len() as f64),
                    Cell::Param(eta.to_string()),
                    Cell::Param(k.to_string()),
                    Cell::Param(seed.to_string()),
                    Cell::Number(90.0 + i as f64),
                ]);
            }
        }
        let r = Results {
            columns: [
                "study",
                "track.pad_loss_factor",
                "track.pad_stiffness_n_per_m",
                "roughness.seed",
                "total_dba_7.5m_350kmh",
            ]
            .map(String::from)
            .to_vec(),
            rows,
            params: 3,
            listed: 2,
        };
        let ((xlabel, log_x), panels) = r.curves();
        assert_eq!(xlabel, "track.pad_stiffness_n_per_m");
        assert!(!log_x);
        assert_eq!(panels.len(), 1);
        let labels: Vec<&str> = panels[0].1.iter().map(|c| c.0.as_str()).collect();
        assert_eq!(labels, vec!["350kmh seed=1", "350kmh seed=2"]);
        assert_eq!(
            panels[0].1[0].1,
            vec![(2.72e7, 90.0), (5.44e7, 91.0), (1.088e8, 92.0)]
        );
    }

    #[test]
    fn results_table_formats() {
        let r = Results {
            columns: vec![
                "study".into(),
                "study.speeds_kmh".into(),
                "total_dba_a_350kmh".into(),
            ],
            rows: vec![
                vec![
                    Cell::Number(0.0),
                    Cell::Param("[250.0, 350.0]".into()),
                    Cell::Number(80.12345),
                ],
                vec![
                    Cell::Number(1.0),
                    Cell::Param(String::new()),
                    Cell::Number(f64::NAN),
                ],
            ],
            params: 1,
            listed: 0,
        };
        assert_eq!(
            r.to_csv(),
            "study,study.speeds_kmh,total_dba_a_350kmh\n0,\"[250.0, 350.0]\",80.123\n1,,\n"
        );
        let j = r.to_json();
        assert_eq!(j["rows"][0][1], serde_json::json!([250.0, 350.0]));
        assert_eq!(j["rows"][1][2], serde_json::Value::Null);
    }
}
