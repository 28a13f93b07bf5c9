//! Parameter paths: any value of a vehicle file, or of a run request,
//! addressed by its keys, and set to a new value ([`Edit`], `--set
//! PATH=VALUE`, a study's `[[parameter]]`).
//!
//! Syntax: keys separated by `.`; a key with spaces or dots in double
//! quotes (`connection."seat suspension".element.stiffness_n_per_m`); in
//! an array of named tables (`body`, `connection`, `load`, `response`, ...)
//! an element is addressed by its `name`; `*` stands for every key (or
//! every element) at one level
//! (`mounts.variants.hpi.elements.*.orifice_damping_n_s2_per_m2`), and
//! inside a key for any run of characters
//! (`mounts.variants.hpi.elements."cab mount * (front *)".surge_damping`).
//!
//! A path that starts with `run.` addresses the run request
//! ([`crate::scenario::Scenario`]: `run.speed_m_per_s`, `run.terrain.scale`,
//! `run.solver.rtol`); any other path addresses the vehicle file
//! (`terrain.default.scale`, `loads` ... as `ridelab preset export` writes
//! it). An edited vehicle is validated like a file read from disk, and an
//! edited request like one read from a file.
//!
//! A path that matches nothing is an error naming the nearest existing keys
//! at the level where it failed.

use serde_json::Value;
use std::fmt;

/// One key of a path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Segment {
    /// A table key, or the `name` of an element of an array of named tables.
    Key(String),
    /// Every key (or element) at this level.
    Any,
    /// Every key (or element name) matching a pattern with `*` for any run
    /// of characters (`"cab mount * (front *)"`).
    Glob(String),
}

/// True when `name` matches `pattern` (`*`: any run of characters, none included).
pub fn glob_match(pattern: &str, name: &str) -> bool {
    let parts: Vec<&str> = pattern.split('*').collect();
    let (first, last) = (parts[0], parts[parts.len() - 1]);
    if parts.len() == 1 {
        return pattern == name;
    }
    if !name.starts_with(first) || name.len() < first.len() + last.len() || !name.ends_with(last) {
        return false;
    }
    let mut rest = &name[first.len()..name.len() - last.len()];
    for mid in &parts[1..parts.len() - 1] {
        match rest.find(mid) {
            Some(i) => rest = &rest[i + mid.len()..],
            None => return false,
        }
    }
    true
}

/// A parsed parameter path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParamPath {
    /// The keys, outermost first.
    pub segments: Vec<Segment>,
}

/// Errors of paths and edits.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PathError {
    /// The path does not parse.
    #[error("parameter path `{path}`: {reason}")]
    Syntax {
        /// The text given.
        path: String,
        /// What is wrong.
        reason: String,
    },
    /// The path matches nothing.
    #[error("parameter path `{path}`: no key `{key}` at `{at}`{}", hint(.nearest))]
    NoMatch {
        /// The path.
        path: String,
        /// Where it failed (the keys matched so far).
        at: String,
        /// The key that is not there.
        key: String,
        /// The nearest existing keys there.
        nearest: Vec<String>,
    },
    /// The path ends at a table or array, not at a value.
    #[error("parameter path `{path}`: `{at}` is a table or a list, not a value; name one of its keys: {}", .keys.join(", "))]
    NotALeaf {
        /// The path.
        path: String,
        /// Where it ends.
        at: String,
        /// Its keys.
        keys: Vec<String>,
    },
    /// The new value is, or holds, a float that is not finite (`nan`,
    /// `inf`): JSON, the form edits are applied in, has no such number.
    #[error("parameter path `{path}`: `{value}` is not a finite number (NaN and infinities are refused)")]
    NotFinite {
        /// The path.
        path: String,
        /// The value as given.
        value: String,
    },
    /// The new value's type differs from the old one's.
    #[error("parameter path `{path}`: `{at}` holds {expected}, got {got}")]
    Type {
        /// The path.
        path: String,
        /// The key set.
        at: String,
        /// What it holds.
        expected: &'static str,
        /// What was given.
        got: &'static str,
    },
}

impl PathError {
    /// The error of a path that was applied below `prefix` (`run`), with
    /// the full path and place.
    pub fn under(self, prefix: &str) -> Self {
        let full = |p: String| format!("{prefix}.{p}");
        let place =
            |at: String| if at == "(top level)" { prefix.to_string() } else { format!("{prefix}.{at}") };
        match self {
            Self::Syntax { path, reason } => Self::Syntax { path: full(path), reason },
            Self::NoMatch { path, at, key, nearest } => {
                Self::NoMatch { path: full(path), at: place(at), key, nearest }
            }
            Self::NotALeaf { path, at, keys } => Self::NotALeaf { path: full(path), at: place(at), keys },
            Self::Type { path, at, expected, got } => {
                Self::Type { path: full(path), at: place(at), expected, got }
            }
            Self::NotFinite { path, value } => Self::NotFinite { path: full(path), value },
        }
    }
}

fn hint(nearest: &[String]) -> String {
    if nearest.is_empty() {
        " (it holds no keys)".into()
    } else {
        format!("; nearest: {}", nearest.join(", "))
    }
}

impl std::str::FromStr for ParamPath {
    type Err = PathError;

    fn from_str(s: &str) -> Result<Self, PathError> {
        let bad = |reason: &str| PathError::Syntax { path: s.to_string(), reason: reason.to_string() };
        let mut segments = Vec::new();
        let mut chars = s.trim().chars().peekable();
        loop {
            let seg = if chars.peek() == Some(&'"') {
                chars.next();
                let mut key = String::new();
                loop {
                    match chars.next() {
                        Some('"') => break,
                        Some(c) => key.push(c),
                        None => return Err(bad("a quoted key is not closed")),
                    }
                }
                if key.contains('*') {
                    Segment::Glob(key)
                } else {
                    Segment::Key(key)
                }
            } else {
                let mut key = String::new();
                while let Some(&c) = chars.peek() {
                    if c == '.' {
                        break;
                    }
                    key.push(c);
                    chars.next();
                }
                match key.trim() {
                    "" => return Err(bad("an empty key (two dots, or a dot at an end)")),
                    "*" => Segment::Any,
                    k if k.contains(['"', ' ']) => {
                        return Err(bad("a key with spaces or quotes must be quoted whole: \"...\""))
                    }
                    k if k.contains('*') => Segment::Glob(k.to_string()),
                    k => Segment::Key(k.to_string()),
                }
            };
            segments.push(seg);
            match chars.next() {
                None => break,
                Some('.') => continue,
                Some(_) => return Err(bad("a quoted key must be followed by `.` or the end")),
            }
        }
        Ok(Self { segments })
    }
}

impl fmt::Display for ParamPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, s) in self.segments.iter().enumerate() {
            if i > 0 {
                f.write_str(".")?;
            }
            match s {
                Segment::Any => f.write_str("*")?,
                Segment::Glob(g) if g.contains(['.', ' ', '"', '=']) => write!(f, "\"{g}\"")?,
                Segment::Glob(g) => f.write_str(g)?,
                Segment::Key(k) if k.contains(['.', ' ', '"', '=']) || k.is_empty() => write!(f, "\"{k}\"")?,
                Segment::Key(k) => f.write_str(k)?,
            }
        }
        Ok(())
    }
}

impl ParamPath {
    /// True when the path addresses the run request (`run.`...).
    pub fn is_run(&self) -> bool {
        matches!(self.segments.first(), Some(Segment::Key(k)) if k == "run")
    }

    /// The path without its first key (`run.`).
    pub fn tail(&self) -> ParamPath {
        ParamPath { segments: self.segments[1..].to_vec() }
    }
}

/// The keys of a table, or the names (else indices) of an array's elements.
fn keys_of(v: &Value) -> Vec<String> {
    match v {
        Value::Object(m) => m.keys().cloned().collect(),
        Value::Array(a) => a
            .iter()
            .enumerate()
            .map(|(i, e)| e.get("name").and_then(Value::as_str).map_or_else(|| i.to_string(), str::to_string))
            .collect(),
        _ => Vec::new(),
    }
}

/// The children of `v` a segment selects, with their keys.
fn select<'v>(v: &'v mut Value, seg: &Segment) -> Vec<(String, &'v mut Value)> {
    match (v, seg) {
        (Value::Object(m), Segment::Any) => m.iter_mut().map(|(k, v)| (k.clone(), v)).collect(),
        (Value::Object(m), Segment::Key(k)) => m.get_mut(k).map(|v| vec![(k.clone(), v)]).unwrap_or_default(),
        (Value::Object(m), Segment::Glob(g)) => {
            m.iter_mut().filter(|(k, _)| glob_match(g, k)).map(|(k, v)| (k.clone(), v)).collect()
        }
        (Value::Array(a), seg) => a
            .iter_mut()
            .enumerate()
            .filter_map(|(i, e)| {
                let name =
                    e.get("name").and_then(Value::as_str).map_or_else(|| i.to_string(), str::to_string);
                let hit = match seg {
                    Segment::Any => true,
                    Segment::Key(k) => *k == name,
                    Segment::Glob(g) => glob_match(g, &name),
                };
                hit.then_some((name, e))
            })
            .collect(),
        _ => Vec::new(),
    }
}

fn type_name(v: &Value) -> &'static str {
    match v {
        Value::Null => "nothing",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "a list",
        Value::Object(_) => "a table",
    }
}

/// The three of `keys` nearest to `key` (Levenshtein distance), closest first.
fn nearest(key: &str, keys: &[String]) -> Vec<String> {
    let mut d: Vec<(usize, &String)> = keys.iter().map(|k| (strsim::levenshtein(key, k), k)).collect();
    d.sort();
    d.iter().take(3).map(|(_, k)| (*k).clone()).collect()
}

/// Sets every value `path` matches in `root` to `new`; returns how many.
/// A value keeps its type (a number stays a number; an absent optional key
/// cannot be set: it is not there to match).
pub fn set(root: &mut Value, path: &ParamPath, new: &Value) -> Result<usize, PathError> {
    let shown = path.to_string();
    let mut level: Vec<(String, &mut Value)> = vec![(String::new(), root)];
    for seg in &path.segments {
        let mut next = Vec::new();
        let mut keys_here = Vec::new();
        let mut at_here = String::new();
        for (at, v) in level {
            keys_here = keys_of(v);
            at_here = at.clone();
            for (k, child) in select(v, seg) {
                let p = if at.is_empty() { k } else { format!("{at}.{k}") };
                next.push((p, child));
            }
        }
        if next.is_empty() {
            let key = match seg {
                Segment::Key(k) | Segment::Glob(k) => k.clone(),
                Segment::Any => "*".into(),
            };
            return Err(PathError::NoMatch {
                path: shown,
                at: if at_here.is_empty() { "(top level)".into() } else { at_here },
                nearest: nearest(&key, &keys_here),
                key,
            });
        }
        level = next;
    }
    for (at, v) in &mut level {
        if matches!(v, Value::Object(_) | Value::Array(_)) {
            return Err(PathError::NotALeaf { path: shown, at: at.clone(), keys: keys_of(v) });
        }
        let same = std::mem::discriminant(*v) == std::mem::discriminant(new) || v.is_null();
        if !same {
            return Err(PathError::Type {
                path: shown,
                at: at.clone(),
                expected: type_name(v),
                got: type_name(new),
            });
        }
    }
    let n = level.len();
    for (_, v) in level {
        *v = new.clone();
    }
    Ok(n)
}

/// Parses a value as given on a command line or in a study file: a TOML
/// value (`12000`, `1.5e-3`, `true`, `"text"`, `[1, 2]`), else the text as
/// a string (`iso8608:C`).
/// A float that is not finite (`nan`, `inf`) becomes JSON `null`: [`Edit`]
/// refuses such a value, [`parse_toml`] tells.
pub fn parse_value(text: &str) -> Value {
    match parse_toml(text) {
        Some(v) => serde_json::to_value(v).unwrap_or(Value::String(text.to_string())),
        None => Value::String(text.trim().to_string()),
    }
}

/// `text` as a TOML value, if it is one.
fn parse_toml(text: &str) -> Option<toml::Value> {
    toml::from_str::<toml::Table>(&format!("v = {text}")).ok()?.remove("v")
}

/// True when `v` is or holds a float that is not finite.
fn holds_non_finite(v: &toml::Value) -> bool {
    match v {
        toml::Value::Float(f) => !f.is_finite(),
        toml::Value::Array(a) => a.iter().any(holds_non_finite),
        toml::Value::Table(t) => t.values().any(holds_non_finite),
        _ => false,
    }
}

/// One `PATH=VALUE` edit.
#[derive(Debug, Clone, PartialEq)]
pub struct Edit {
    /// Where.
    pub path: ParamPath,
    /// The new value.
    pub value: Value,
}

impl std::str::FromStr for Edit {
    type Err = PathError;

    /// Parses `PATH=VALUE` (the first `=` outside quotes splits).
    fn from_str(s: &str) -> Result<Self, PathError> {
        let mut quoted = false;
        let split = s.char_indices().find(|&(_, c)| {
            if c == '"' {
                quoted = !quoted;
            }
            c == '=' && !quoted
        });
        let Some((i, _)) = split else {
            return Err(PathError::Syntax { path: s.into(), reason: "expected PATH=VALUE".into() });
        };
        let (path, text) = (&s[..i], &s[i + 1..]);
        let path: ParamPath = path.parse()?;
        if parse_toml(text).is_some_and(|v| holds_non_finite(&v)) {
            return Err(PathError::NotFinite { path: path.to_string(), value: text.trim().to_string() });
        }
        Ok(Self { path, value: parse_value(text) })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn doc() -> Value {
        json!({
            "connection": [
                {"name": "seat suspension", "element": {"kind": "kelvin_voigt", "stiffness_n_per_m": 1.0e4}},
                {"name": "tyre", "element": {"kind": "kelvin_voigt", "stiffness_n_per_m": 2.0e5}}
            ],
            "mounts": {"variants": {"hpi": {"elements": {
                "front": {"orifice_damping_n_s2_per_m2": 100.0},
                "rear": {"orifice_damping_n_s2_per_m2": 200.0}
            }}}},
            "run": {"speed_m_per_s": 0.83}
        })
    }

    /// `--set x=nan` said "holds a number, got nothing" (TOML's NaN
    /// became JSON null); a value that is or holds a non-finite float is
    /// refused as such, whatever the path.
    #[test]
    fn a_non_finite_value_is_refused_as_not_a_finite_number() {
        for v in ["nan", "+nan", "-nan", "inf", "-inf", "+inf", "[1.0, nan]", "{ a = inf }"] {
            let e = format!("run.speed_m_per_s={v}").parse::<Edit>().unwrap_err();
            assert_eq!(
                e.to_string(),
                format!("parameter path `run.speed_m_per_s`: `{v}` is not a finite number (NaN and infinities are refused)")
            );
        }
        // Text that merely contains the letters is a string as before.
        assert_eq!("a.b=nano".parse::<Edit>().unwrap().value, serde_json::json!("nano"));
        assert_eq!("a.b=1e308".parse::<Edit>().unwrap().value, serde_json::json!(1e308));
    }

    #[test]
    fn paths_parse_and_print_back() {
        for s in
            ["a.b.c", "connection.\"seat suspension\".element.stiffness_n_per_m", "mounts.*.x", "a.\"b.c\""]
        {
            let p: ParamPath = s.parse().unwrap();
            assert_eq!(p.to_string(), s);
        }
        assert!("a..b".parse::<ParamPath>().is_err());
        assert!("a.\"b".parse::<ParamPath>().is_err());
        assert!("a.b c".parse::<ParamPath>().is_err());
    }

    #[test]
    fn named_elements_quoted_keys_and_stars_are_set() {
        let mut d = doc();
        let p = "connection.\"seat suspension\".element.stiffness_n_per_m".parse().unwrap();
        assert_eq!(set(&mut d, &p, &json!(1.2e4)).unwrap(), 1);
        assert_eq!(d["connection"][0]["element"]["stiffness_n_per_m"], json!(1.2e4));
        assert_eq!(d["connection"][1]["element"]["stiffness_n_per_m"], json!(2.0e5));
        let p = "mounts.variants.hpi.elements.*.orifice_damping_n_s2_per_m2".parse().unwrap();
        assert_eq!(set(&mut d, &p, &json!(50.0)).unwrap(), 2);
        assert_eq!(
            d["mounts"]["variants"]["hpi"]["elements"]["rear"]["orifice_damping_n_s2_per_m2"],
            json!(50.0)
        );
    }

    #[test]
    fn a_path_that_matches_nothing_names_the_nearest_keys() {
        let mut d = doc();
        let p = "connection.\"seat suspenson\".element.stiffness_n_per_m".parse().unwrap();
        let e = set(&mut d, &p, &json!(1.0)).unwrap_err();
        let PathError::NoMatch { nearest, at, .. } = &e else { panic!("{e}") };
        assert_eq!(at, "connection");
        assert_eq!(nearest[0], "seat suspension");
        let p = "connection.tyre.element.stifness_n_per_m".parse().unwrap();
        let e = set(&mut d, &p, &json!(1.0)).unwrap_err().to_string();
        assert!(
            e.contains("no key `stifness_n_per_m` at `connection.tyre.element`; nearest: stiffness_n_per_m"),
            "{e}"
        );
        // A table is not a value; a number stays a number.
        let e =
            set(&mut d, &"connection.tyre.element".parse().unwrap(), &json!(1.0)).unwrap_err().to_string();
        assert!(e.contains("is a table or a list, not a value"), "{e}");
        let e = set(&mut d, &"run.speed_m_per_s".parse().unwrap(), &json!("fast")).unwrap_err().to_string();
        assert!(e.contains("holds a number, got a string"), "{e}");
    }

    #[test]
    fn patterns_inside_keys_match_names() {
        assert!(glob_match("cab mount * (front *)", "cab mount 1 (front left)"));
        assert!(!glob_match("cab mount * (front *)", "cab mount 3 (rear left)"));
        assert!(glob_match("*", ""));
        assert!(glob_match("a*b*c", "abc") && glob_match("a*b*c", "aXbYc") && !glob_match("a*b*c", "acb"));
        let mut d = json!({"m": {"cab mount 1 (front left)": {"c": 1.0}, "cab mount 2 (front right)": {"c": 1.0}, "cab mount 3 (rear left)": {"c": 1.0}}});
        let p: ParamPath = "m.\"cab mount * (front *)\".c".parse().unwrap();
        assert_eq!(p.to_string(), "m.\"cab mount * (front *)\".c");
        assert_eq!(set(&mut d, &p, &json!(2.0)).unwrap(), 2);
        assert_eq!(d["m"]["cab mount 3 (rear left)"]["c"], json!(1.0));
    }

    #[test]
    fn values_parse_as_toml_else_as_text() {
        assert_eq!(parse_value("12000"), json!(12000));
        assert_eq!(parse_value("1.5e-3"), json!(1.5e-3));
        assert_eq!(parse_value("true"), json!(true));
        assert_eq!(parse_value("\"x y\""), json!("x y"));
        assert_eq!(parse_value("iso8608:C"), json!("iso8608:C"));
        let e: Edit = "a.\"b=c\".d=3".parse().unwrap();
        assert_eq!(e.path.to_string(), "a.\"b=c\".d");
        assert_eq!(e.value, json!(3));
    }
}
