//! Layered TOML configuration with source locations.
//!
//! A configuration is a TOML document (a file, or the embedded default), optionally overlaid by a
//! named profile (`[profile.NAME]`, a table mirroring the top level) and by command-line overrides
//! (`--set a.b.c=value`, the value parsed as TOML, or taken as a string when it is not valid TOML).
//! Every leaf remembers where it came from, so errors name `file:line:column` (or the `--set`
//! that introduced the value), the field, the value and what is allowed.
//!
//! Generic: the schema is whatever `T: Deserialize` the caller asks for.

use serde::de::DeserializeOwned;
use std::collections::HashMap;
use std::fmt;

/// Where a value came from.
#[derive(Clone, Debug, PartialEq)]
pub enum Origin {
    /// `file:line:column` of the value.
    File {
        /// File name as given.
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
    },
    /// A `--set` override.
    Override(String),
}

impl fmt::Display for Origin {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Origin::File { file, line, column } => write!(f, "{file}:{line}:{column}"),
            Origin::Override(s) => write!(f, "--set {}", clip(s)),
        }
    }
}

/// Longest value (characters) a message quotes whole.
const QUOTED_MAX: usize = 200;

/// `s`, or its first characters and its length when it is longer than [`QUOTED_MAX`]: a message
/// about a list of a hundred thousand speeds quotes its start, not the list.
fn clip(s: &str) -> std::borrow::Cow<'_, str> {
    clip_to(s, QUOTED_MAX)
}

/// Longest message (characters) said whole: one that quotes a long list is cut.
const MESSAGE_MAX: usize = 1000;

/// [`clip`] at `max` characters.
fn clip_to(s: &str, max: usize) -> std::borrow::Cow<'_, str> {
    let n = s.chars().count();
    if n <= max {
        return s.into();
    }
    let head: String = s.chars().take(max - 40).collect();
    format!("{head}… ({n} characters)").into()
}

/// Most errors (and warnings) a validation keeps; the rest are counted.
const REPORTED_MAX: usize = 50;

/// A physical parameter for [`Validator::plausible`]: field, value, lowest and highest
/// plausible value, what is typical.
pub type PhysicalRange = (&'static str, f64, f64, f64, &'static str);

/// How far beyond its plausible range a physical parameter is still taken, with a warning
/// ([`Validator::plausible`]): three decades, so that a value in the wrong one of the usual unit
/// prefixes (mm for m, kN for N, MPa for GPa) is warned about, not refused.
pub const PLAUSIBLE_DECADES: i32 = 3;

/// The name the embedded default configuration goes by in messages.
pub const EMBEDDED: &str = "<embedded pipeline.toml>";

/// A configuration error (exit code 2 at the CLI).
#[derive(Clone, Debug, PartialEq)]
pub struct ConfigError {
    /// Where the offending value is.
    pub origin: Option<Origin>,
    /// Dotted field path.
    pub field: String,
    /// The value as written (may be empty for missing or unknown keys).
    pub value: String,
    /// What is allowed / what went wrong.
    pub message: String,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(o) = &self.origin {
            write!(f, "{o}: ")?;
        }
        let message = clip_to(&self.message, MESSAGE_MAX);
        match (self.field.is_empty(), self.value.is_empty()) {
            (true, _) => write!(f, "{message}"),
            (false, true) => write!(f, "`{}`: {message}", self.field),
            (false, false) => write!(f, "`{}` = {}: {message}", self.field, clip(&self.value)),
        }
    }
}

impl std::error::Error for ConfigError {}

/// Several configuration errors, reported together.
#[derive(Clone, Debug)]
pub struct ConfigErrors(pub Vec<ConfigError>);

impl fmt::Display for ConfigErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, e) in self.0.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "error: {e}")?;
        }
        Ok(())
    }
}

impl std::error::Error for ConfigErrors {}

/// A merged configuration and the origin of each leaf.
#[derive(Clone, Debug)]
pub struct Layered {
    /// The merged table (without `profile`).
    pub table: toml::Table,
    origins: HashMap<String, Origin>,
    file: String,
}

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    Positions::new(text).at(offset)
}

/// 1-based (line, column) of byte offsets in a text, for offsets asked mostly in increasing
/// order (a document's values): each is counted on from the last, so that the spans of a
/// list of a hundred thousand values on one line take one pass, not one pass each.
struct Positions<'t> {
    text: &'t str,
    offset: usize,
    line: usize,
    column: usize,
}

impl<'t> Positions<'t> {
    fn new(text: &'t str) -> Self {
        Positions {
            text,
            offset: 0,
            line: 1,
            column: 1,
        }
    }

    fn at(&mut self, offset: usize) -> (usize, usize) {
        let mut offset = offset.min(self.text.len());
        while !self.text.is_char_boundary(offset) {
            offset -= 1;
        }
        if offset < self.offset {
            *self = Positions::new(self.text);
        }
        for ch in self.text[self.offset..offset].chars() {
            if ch == '\n' {
                self.line += 1;
                self.column = 1;
            } else {
                self.column += 1;
            }
        }
        self.offset = offset;
        (self.line, self.column)
    }
}

fn collect_spans(
    v: &toml::de::DeValue<'_>,
    span: std::ops::Range<usize>,
    path: &str,
    pos: &mut Positions<'_>,
    file: &str,
    out: &mut HashMap<String, Origin>,
) {
    let (line, column) = pos.at(span.start);
    out.insert(
        path.to_string(),
        Origin::File {
            file: file.into(),
            line,
            column,
        },
    );
    if let Some(t) = v.as_table() {
        for (k, val) in t.iter() {
            let p = if path.is_empty() {
                k.get_ref().to_string()
            } else {
                format!("{path}.{}", k.get_ref())
            };
            collect_spans(val.get_ref(), val.span(), &p, pos, file, out);
        }
    } else if let Some(a) = v.as_array() {
        for (i, val) in a.iter().enumerate() {
            collect_spans(
                val.get_ref(),
                val.span(),
                &format!("{path}[{i}]"),
                pos,
                file,
                out,
            );
        }
    }
}

fn merge(
    base: &mut toml::Table,
    over: &toml::Table,
    path: &str,
    origins: &mut HashMap<String, Origin>,
    over_origins: &HashMap<String, Origin>,
    over_prefix: &str,
) {
    for (k, v) in over {
        let p = if path.is_empty() {
            k.clone()
        } else {
            format!("{path}.{k}")
        };
        match (base.get_mut(k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => {
                merge(b, o, &p, origins, over_origins, over_prefix)
            }
            _ => {
                base.insert(k.clone(), v.clone());
                // Re-point origins of the replaced subtree.
                let src = format!("{over_prefix}{p}");
                origins.retain(|key, _| {
                    key != &p
                        && !key.starts_with(&format!("{p}."))
                        && !key.starts_with(&format!("{p}["))
                });
                for (key, o) in over_origins {
                    if key == &src
                        || key.starts_with(&format!("{src}."))
                        || key.starts_with(&format!("{src}["))
                    {
                        origins.insert(format!("{p}{}", &key[src.len()..]), o.clone());
                    }
                }
            }
        }
    }
}

/// A single configuration error.
fn one(origin: Option<Origin>, field: &str, value: &str, message: String) -> ConfigErrors {
    ConfigErrors(vec![ConfigError {
        origin,
        field: field.into(),
        value: value.into(),
        message,
    }])
}

/// A `--set` key segment: `name` or `name[index]`; none if it is neither (or the name is empty).
fn key_and_index(part: &str) -> Option<(&str, Option<usize>)> {
    let (name, index) = match part.split_once('[') {
        Some((name, rest)) => (name, Some(rest.strip_suffix(']')?.parse::<usize>().ok()?)),
        None => (part, None),
    };
    (!name.is_empty() && !name.contains(']')).then_some((name, index))
}

/// Put `value` at the dotted `path` of `table` (segments `name` or `name[index]`), creating the
/// tables on the way; the error says which segment cannot be reached.
fn place(table: &mut toml::Table, path: &str, value: toml::Value) -> Result<(), String> {
    let parts: Vec<&str> = path.split('.').collect();
    let mut cur = table;
    for (i, part) in parts.iter().enumerate() {
        let so_far = parts[..=i].join(".");
        let (name, index) = key_and_index(part).ok_or_else(|| {
            format!("`{so_far}`: a key segment is a name, or a name and an index `name[2]`")
        })?;
        let last = i + 1 == parts.len();
        let slot: &mut toml::Value = match index {
            None if last => {
                cur.insert(name.to_string(), value.clone());
                break;
            }
            None => cur
                .entry(name.to_string())
                .or_insert_with(|| toml::Value::Table(toml::Table::new())),
            Some(k) => {
                let Some(toml::Value::Array(list)) = cur.get_mut(name) else {
                    return Err(format!(
                        "`{name}` is not a list here, so `{so_far}` has no element to set"
                    ));
                };
                let len = list.len();
                let Some(element) = list.get_mut(k) else {
                    return Err(format!(
                        "`{so_far}`: the list has {len} element(s), indices 0 to {} (set the whole list to add one)",
                        len.saturating_sub(1)
                    ));
                };
                if last {
                    *element = value.clone();
                    break;
                }
                element
            }
        };
        let toml::Value::Table(t) = slot else {
            return Err(format!("`{so_far}` is not a table"));
        };
        cur = t;
    }
    Ok(())
}

/// Where each dotted path of a configuration came from.
type Origins = HashMap<String, Origin>;

impl Layered {
    /// Parse `text` (named `file` in messages), apply `profile` and `sets`.
    pub fn load(
        file: &str,
        text: &str,
        profile: Option<&str>,
        sets: &[String],
    ) -> Result<Self, ConfigErrors> {
        let (mut table, mut origins) = Self::parse(file, text)?;
        Self::apply_profile(&mut table, &mut origins, profile)?;
        for s in sets {
            Self::apply_set(&mut table, &mut origins, s)?;
        }
        Ok(Layered {
            table,
            origins,
            file: file.into(),
        })
    }

    /// The document's table and the file position of every key.
    fn parse(file: &str, text: &str) -> Result<(toml::Table, Origins), ConfigErrors> {
        let table: toml::Table = toml::from_str(text).map_err(|e| {
            let origin = e.span().map(|s| {
                let (line, column) = line_col(text, s.start);
                Origin::File {
                    file: file.into(),
                    line,
                    column,
                }
            });
            one(origin, "(document)", "", e.message().to_string())
        })?;
        let mut origins = HashMap::new();
        if let Ok(doc) = toml::de::DeTable::parse(text) {
            let span = doc.span();
            let v = toml::de::DeValue::Table(doc.into_inner());
            collect_spans(&v, span, "", &mut Positions::new(text), file, &mut origins);
        }
        Ok((table, origins))
    }

    /// Take `[profile.*]` out of `table` and merge the chosen one, if any, over it.
    fn apply_profile(
        table: &mut toml::Table,
        origins: &mut Origins,
        profile: Option<&str>,
    ) -> Result<(), ConfigErrors> {
        let profiles = match table.remove("profile") {
            None => toml::Table::new(),
            Some(toml::Value::Table(t)) => t,
            Some(other) => {
                return Err(one(
                    origins.get("profile").cloned(),
                    "profile",
                    &other.to_string(),
                    "must be a table of named profiles, e.g. [profile.smoke]".into(),
                ))
            }
        };
        let Some(name) = profile else {
            return Ok(());
        };
        let Some(p) = profiles.get(name) else {
            let names: Vec<&String> = profiles.keys().collect();
            return Err(one(
                None,
                "--profile",
                name,
                format!("no such profile; this configuration defines {names:?}"),
            ));
        };
        let toml::Value::Table(pt) = p else {
            return Err(one(
                origins.get(&format!("profile.{name}")).cloned(),
                &format!("profile.{name}"),
                "",
                "must be a table".into(),
            ));
        };
        let over_origins = origins.clone();
        merge(
            table,
            pt,
            "",
            origins,
            &over_origins,
            &format!("profile.{name}."),
        );
        Ok(())
    }

    /// The value of one `--set KEY=VALUE`: TOML, or a bare word as a string; a malformed list,
    /// table, string or number is an error.
    fn set_value(s: &str, path: &str, raw: &str) -> Result<toml::Value, ConfigErrors> {
        let attempt = toml::from_str::<toml::Table>(&format!("v = {raw}"));
        // A list, table or quoted string that TOML cannot read is an error, with TOML's
        // reason, not a string.
        if let Err(e) = &attempt {
            if raw.trim_start().starts_with(['[', '{', '"', '\'']) {
                let reason = e.message().trim_end_matches('\n').to_string();
                return Err(one(
                    Some(Origin::Override(s.to_string())),
                    path,
                    raw,
                    format!("is not a TOML value: {reason} (floats must be finite doubles, integers must fit in 64 bits)"),
                ));
            }
        }
        let parsed = attempt.ok().and_then(|mut t| t.remove("v"));
        // A bare word is taken as a string (`--set roughness.table=r.csv`), but a number
        // TOML cannot hold is an error, not the string "1e400".
        let numeric = raw
            .trim()
            .chars()
            .all(|c| c.is_ascii_digit() || "+-.eE_".contains(c))
            && raw.chars().any(|c| c.is_ascii_digit());
        if parsed.is_none() && numeric {
            return Err(one(
                Some(Origin::Override(s.to_string())),
                path,
                raw,
                "is a number out of range: TOML floats must be finite doubles and integers must fit in 64 bits".into(),
            ));
        }
        Ok(parsed.unwrap_or_else(|| toml::Value::String(raw.to_string())))
    }

    /// Apply one `--set KEY=VALUE` to `table`, the override becoming the key's origin.
    fn apply_set(
        table: &mut toml::Table,
        origins: &mut Origins,
        s: &str,
    ) -> Result<(), ConfigErrors> {
        let Some((path, raw)) = s.split_once('=') else {
            return Err(one(
                Some(Origin::Override(s.to_string())),
                s,
                "",
                "expected key.path=value".into(),
            ));
        };
        let path = path.trim();
        let value = Self::set_value(s, path, raw)?;
        place(table, path, value)
            .map_err(|msg| one(Some(Origin::Override(s.to_string())), path, raw, msg))?;
        origins.retain(|k, _| {
            k != path && !k.starts_with(&format!("{path}.")) && !k.starts_with(&format!("{path}["))
        });
        origins.insert(path.to_string(), Origin::Override(s.to_string()));
        Ok(())
    }

    /// Where the value at `path` came from (the nearest enclosing table if the leaf is absent;
    /// for a table that only a `--set` of one of its keys created, that `--set`).
    pub fn origin(&self, path: &str) -> Option<Origin> {
        if !self.origins.contains_key(path) {
            let child = self
                .origins
                .iter()
                .find(|(k, o)| {
                    matches!(o, Origin::Override(_))
                        && (k.starts_with(&format!("{path}."))
                            || k.starts_with(&format!("{path}[")))
                })
                .map(|(_, o)| o.clone());
            if child.is_some() {
                return child;
            }
        }
        let mut p = path.to_string();
        loop {
            if let Some(o) = self.origins.get(&p) {
                return Some(o.clone());
            }
            match p.rfind(['.', '[']) {
                Some(i) => p.truncate(i),
                None => {
                    return Some(Origin::File {
                        file: self.file.clone(),
                        line: 1,
                        column: 1,
                    })
                }
            }
        }
    }

    /// Deserialize into the typed schema `T` (use `#[serde(deny_unknown_fields)]` there).
    pub fn deserialize<T: DeserializeOwned>(&self) -> Result<T, ConfigErrors> {
        let v = toml::Value::Table(self.table.clone());
        serde_path_to_error::deserialize(v).map_err(|e| {
            let field = e.path().to_string();
            let inner = e.into_inner().to_string();
            // Unknown fields: point at the key itself.
            let (field, message) = match inner.split_once("unknown field `") {
                Some((_, rest)) => {
                    let name = rest.split('`').next().unwrap_or("");
                    let f = if field == "." || field.is_empty() {
                        name.to_string()
                    } else if field.ends_with(name) {
                        field.clone()
                    } else {
                        format!("{field}.{name}")
                    };
                    (f, inner.clone())
                }
                None => (field, inner),
            };
            let value = self.value_at(&field).unwrap_or_default();
            ConfigErrors(vec![ConfigError {
                origin: self.origin(&field),
                field,
                value,
                message: message.trim().to_string(),
            }])
        })
    }

    /// The TOML rendering of the value at a dotted path, if present.
    pub fn value_at(&self, path: &str) -> Option<String> {
        let mut cur = toml::Value::Table(self.table.clone());
        for part in path.split('.') {
            let (name, idx) = match part.split_once('[') {
                Some((n, rest)) => (n, rest.trim_end_matches(']').parse::<usize>().ok()),
                None => (part, None),
            };
            cur = cur.as_table()?.get(name)?.clone();
            if let Some(i) = idx {
                cur = cur.as_array()?.get(i)?.clone();
            }
        }
        Some(cur.to_string())
    }
}

/// A number as a reader takes it in: `5.44e7`, `0.9`, `343`.
fn compact(x: f64) -> String {
    if x != 0.0 && (x.abs() >= 1e5 || x.abs() < 1e-3) {
        format!("{x:e}")
    } else {
        x.to_string()
    }
}

/// Collects validation errors, and warnings for what is only unusual, with their origins.
pub struct Validator<'a> {
    layered: &'a Layered,
    /// The errors found: what is impossible or numerically meaningless.
    pub errors: Vec<ConfigError>,
    /// What is possible but unusual (a value outside its usual range): said, not refused.
    pub warnings: Vec<ConfigError>,
    /// Errors found beyond the first [`REPORTED_MAX`], counted only.
    unreported: usize,
}

impl<'a> Validator<'a> {
    /// A validator over a loaded configuration.
    pub fn new(layered: &'a Layered) -> Self {
        Validator {
            layered,
            errors: vec![],
            warnings: vec![],
            unreported: 0,
        }
    }

    /// Record an error at `field` unless `ok`.
    pub fn check(&mut self, ok: bool, field: &str, value: impl fmt::Display, allowed: &str) {
        if !ok && self.errors.len() >= REPORTED_MAX {
            self.unreported += 1;
        } else if !ok {
            self.errors.push(ConfigError {
                origin: self.layered.origin(field),
                field: field.into(),
                value: value.to_string(),
                message: allowed.into(),
            });
        }
    }

    /// Whether the list at `field` holds at most `max` `items` (its length `n`); an error
    /// naming the count and `why` otherwise, so that the caller skips its per-item checks.
    pub fn count_at_most(
        &mut self,
        field: &str,
        n: usize,
        max: usize,
        items: &str,
        why: &str,
    ) -> bool {
        self.check(
            n <= max,
            field,
            format!("[{n} {items}]"),
            &format!("at most {max} {items} in one study ({why})"),
        );
        n <= max
    }

    /// Whether the value at `field` is the embedded default's (not written by the user in a
    /// file of theirs or a `--set`).
    pub fn is_embedded_default(&self, field: &str) -> bool {
        matches!(
            self.layered.origin(field),
            Some(Origin::File { file, .. }) if file == EMBEDDED
        )
    }

    /// A string field that must be one of `allowed` (the value is shown quoted).
    pub fn one_of(&mut self, field: &str, value: &str, allowed: &[&str], message: &str) {
        self.check(
            allowed.contains(&value),
            field,
            format!("\"{value}\""),
            message,
        );
    }

    /// `v` must be finite and > 0.
    pub fn positive(&mut self, field: &str, v: f64) {
        self.check(
            v.is_finite() && v > 0.0,
            field,
            v,
            "must be a finite number > 0",
        );
    }

    /// `v` must be finite and ≥ 0.
    pub fn non_negative(&mut self, field: &str, v: f64) {
        self.check(
            v.is_finite() && v >= 0.0,
            field,
            v,
            "must be a finite number ≥ 0",
        );
    }

    /// `lo ≤ v ≤ hi`.
    pub fn within(&mut self, field: &str, v: f64, lo: f64, hi: f64) {
        self.check(
            v.is_finite() && v >= lo && v <= hi,
            field,
            v,
            &format!("must lie in [{lo}, {hi}]"),
        );
    }

    /// A physical parameter with a plausible range `[lo, hi]`, wide enough for any railway
    /// design (`typical` says what the value usually is). Outside it the value is only
    /// unusual, a warning (a test rig, a scale model, a wrong unit: the warning asks). What the
    /// model cannot take is an error: not finite, a sign (negative; zero too when `lo > 0`), or
    /// more than [`PLAUSIBLE_DECADES`] decades beyond the range, where a value is a slip of the
    /// keyboard and the arithmetic nears its limits.
    pub fn plausible(&mut self, field: &str, v: f64, lo: f64, hi: f64, typical: &str) {
        let margin = 10f64.powi(PLAUSIBLE_DECADES);
        let (floor, ceiling) = (if lo > 0.0 { lo / margin } else { lo }, hi * margin);
        let sign = if lo > 0.0 { v > 0.0 } else { v >= lo };
        let possible = v.is_finite() && sign && v >= floor && v <= ceiling;
        self.check(
            possible,
            field,
            v,
            &format!(
                "must lie in [{floor:e}, {ceiling:e}], within {PLAUSIBLE_DECADES} decades of the \
                 plausible [{lo:e}, {hi:e}] ({typical}; is the unit right?)"
            ),
        );
        if possible {
            self.warn_unless(
                (lo..=hi).contains(&v),
                field,
                compact(v),
                &format!(
                    "outside the plausible range [{}, {}] ({typical}; is the unit right?)",
                    compact(lo),
                    compact(hi)
                ),
            );
        }
    }

    /// A warning at `field` unless `ok`: the value is possible, only unusual. One warning per
    /// field: the first (the plausible range's comes before a narrower usual one).
    pub fn warn_unless(&mut self, ok: bool, field: &str, value: impl fmt::Display, message: &str) {
        if !ok
            && self.warnings.len() < REPORTED_MAX
            && !self.warnings.iter().any(|w| w.field == field)
        {
            self.warnings.push(ConfigError {
                origin: self.layered.origin(field),
                field: field.into(),
                value: value.to_string(),
                message: message.into(),
            });
        }
    }

    /// A finite `v` outside its usual range `[lo, hi]` is a warning naming the range and what is
    /// `typical`; what is impossible (NaN, a sign) is for the checks that refuse.
    pub fn usual(&mut self, field: &str, v: f64, lo: f64, hi: f64, typical: &str) {
        self.warn_unless(
            !v.is_finite() || (lo..=hi).contains(&v),
            field,
            compact(v),
            &format!(
                "outside the usual range [{}, {}] ({typical})",
                compact(lo),
                compact(hi)
            ),
        );
    }

    /// Finish: the errors if any, else the warnings.
    pub fn finish(mut self) -> Result<Vec<ConfigError>, ConfigErrors> {
        if self.errors.is_empty() {
            return Ok(self.warnings);
        }
        if self.unreported > 0 {
            self.errors.push(ConfigError {
                origin: None,
                field: String::new(),
                value: String::new(),
                message: format!(
                    "and {} more errors (the first {REPORTED_MAX} are shown)",
                    self.unreported
                ),
            });
        }
        Err(ConfigErrors(self.errors))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Deserialize, Debug)]
    #[serde(deny_unknown_fields)]
    struct S {
        a: A,
    }
    #[derive(Deserialize, Debug)]
    #[serde(deny_unknown_fields)]
    struct A {
        x_m: f64,
        #[serde(default)]
        name: String,
    }

    const DOC: &str = "[a]\nx_m = 1.5\n\n[profile.smoke.a]\nx_m = 0.5\n";

    #[test]
    fn profile_and_set_layering_with_origins() {
        let l = Layered::load("p.toml", DOC, None, &[]).unwrap();
        assert_eq!(l.origin("a.x_m").unwrap().to_string(), "p.toml:2:7");
        let s: S = l.deserialize().unwrap();
        assert_eq!(s.a.x_m, 1.5);
        let l = Layered::load("p.toml", DOC, Some("smoke"), &[]).unwrap();
        assert_eq!(l.deserialize::<S>().unwrap().a.x_m, 0.5);
        assert_eq!(l.origin("a.x_m").unwrap().to_string(), "p.toml:5:7");
        let l = Layered::load(
            "p.toml",
            DOC,
            Some("smoke"),
            &["a.x_m=2".into(), "a.name=hello world".into()],
        )
        .unwrap();
        let s: S = l.deserialize().unwrap();
        assert_eq!((s.a.x_m, s.a.name.as_str()), (2.0, "hello world"));
        assert_eq!(
            l.origin("a.x_m").unwrap(),
            Origin::Override("a.x_m=2".into())
        );
    }

    /// `--set` reaches into lists by index: an element's key, or the element itself; an index
    /// past the end or into a non-list is an error naming the path.
    #[test]
    fn set_paths_index_into_lists() {
        let doc = "speeds = [1.0, 2.0]\n[[r]]\nname = \"a\"\nd_m = 7.5\n[[r]]\nname = \"b\"\nd_m = 25.0\n";
        let sets = ["r[1].d_m=12.0".to_string(), "speeds[0]=3.0".to_string()];
        let l = Layered::load("p.toml", doc, None, &sets).unwrap();
        assert_eq!(l.value_at("r[1].d_m").unwrap(), "12.0");
        assert_eq!(l.value_at("r[0].d_m").unwrap(), "7.5");
        assert_eq!(l.value_at("speeds").unwrap(), "[3.0, 2.0]");
        assert_eq!(
            l.origin("r[1].d_m").unwrap(),
            Origin::Override(sets[0].clone())
        );
        for (set, needle) in [
            ("r[2].d_m=1.0", "indices 0 to 1"),
            ("speeds[0].x=1.0", "`speeds[0]` is not a table"),
            ("name[0]=1.0", "not a list"),
            ("r[x].d_m=1.0", "name and an index"),
            ("r[1.d_m=1.0", "name and an index"),
        ] {
            let e = Layered::load("p.toml", doc, None, &[set.to_string()])
                .unwrap_err()
                .to_string();
            assert!(e.contains(needle) && e.contains(set), "{set}: {e}");
        }
    }

    #[test]
    fn errors_name_location_field_and_value() {
        let l = Layered::load("p.toml", "[a]\nx_m = \"ten\"\n", None, &[]).unwrap();
        let e = l.deserialize::<S>().unwrap_err().to_string();
        assert!(
            e.contains("p.toml:2:7") && e.contains("a.x_m") && e.contains("\"ten\""),
            "{e}"
        );
        let l = Layered::load("p.toml", "[a]\nx_m = 1.0\ny = 2\n", None, &[]).unwrap();
        let e = l.deserialize::<S>().unwrap_err().to_string();
        assert!(
            e.contains("p.toml:3:5") && e.contains("a.y") && e.contains("unknown field"),
            "{e}"
        );
        let e = Layered::load("p.toml", DOC, Some("fast"), &[])
            .unwrap_err()
            .to_string();
        assert!(e.contains("fast") && e.contains("smoke"), "{e}");
        let e = Layered::load("p.toml", "[a\nx=1", None, &[])
            .unwrap_err()
            .to_string();
        assert!(e.contains("p.toml:1:"), "{e}");
    }

    /// Positions counted on from the last equal the count from the start, across multi-byte
    /// characters and for offsets asked out of order.
    #[test]
    fn positions_are_counted_on_from_the_last() {
        let text = "a = 1\nµ = [1, 2,\n  3]\n\n  é = \"ü\"\n";
        let naive = |o: usize| {
            let before = &text[..o];
            let line = before.matches('\n').count() + 1;
            let column = before.rsplit('\n').next().unwrap().chars().count() + 1;
            (line, column)
        };
        let mut p = Positions::new(text);
        let offsets: Vec<usize> = (0..=text.len())
            .filter(|o| text.is_char_boundary(*o))
            .collect();
        for &o in offsets.iter().chain(offsets.iter().rev().step_by(3)) {
            assert_eq!(p.at(o), naive(o), "offset {o}");
        }
    }

    /// A list of a hundred thousand values is quoted by its start and length, and a validation
    /// keeps its first errors and counts the rest: the message of a hostile input stays short.
    #[test]
    fn long_values_are_clipped_and_errors_counted() {
        let speeds = vec!["350.0"; 100_000].join(", ");
        let text = format!("[a]\nx_m = 1.0\nname = \"[{speeds}]\"\n");
        let l = Layered::load("p.toml", &text, None, &[]).unwrap();
        let mut v = Validator::new(&l);
        for i in 0..2000 {
            v.check(false, &format!("a.x_m[{i}]"), &speeds, "must differ");
        }
        let e = v.finish().unwrap_err();
        assert_eq!(e.0.len(), REPORTED_MAX + 1);
        let said = e.to_string();
        assert!(said.len() < 60 * 400, "{} bytes", said.len());
        assert!(said.contains("… (699998 characters)"), "{}", &said[..400]);
        assert!(said.ends_with("and 1950 more errors (the first 50 are shown)"));
    }
}
