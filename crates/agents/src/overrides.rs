//! Scenario overrides (`--set key=value` on the command line, `Scenario.set(key, value)` in
//! Python): edit a scenario by a dotted path into its TOML form, then validate the result exactly
//! like a scenario file (so unknown keys get the nearest valid key suggested).
//!
//! The path walks tables by key and arrays by numeric index (`robots.0.start.x`); missing tables
//! are created, and an index one past the end appends. The value is parsed as a TOML value
//! (`0.2`, `4`, `true`, `[50, 8]`, `{ x = 1, y = 2 }`, `"text"`); when it does not parse it is
//! taken as a bare string (`tdt=stepped`). An integer given where the scenario holds a float
//! becomes that float.

use thiserror::Error;
use toml::{Table, Value};

use crate::scenario::Scenario;

/// Why an override was refused. The message has the command line's form (`--set `arg`: why`);
/// other front ends (Python) build their own from the fields.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum OverrideError {
    #[error("--set {}: {why}", blame(arg, with))]
    Invalid {
        /// The override to blame, as given (`key=value`).
        arg: String,
        /// Every override applied together with it, when there were several.
        with: Vec<String>,
        /// What is wrong, naming the key (one line).
        why: String,
    },
    /// The scenario could not be turned into TOML and back (a bug, not bad input).
    #[error("{0}")]
    Internal(String),
}

impl OverrideError {
    fn invalid(arg: &str, why: String) -> OverrideError {
        OverrideError::Invalid {
            arg: arg.to_string(),
            with: Vec::new(),
            why,
        }
    }
}

/// "`arg`", or "`arg` (with `a`, `b`)" when it was applied together with others.
fn blame(arg: &str, with: &[String]) -> String {
    if with.is_empty() {
        format!("`{arg}`")
    } else {
        let all: Vec<String> = with.iter().map(|o| format!("`{o}`")).collect();
        format!("`{arg}` (with {})", all.join(", "))
    }
}

/// One parsed override.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// The argument as given, for error messages.
    pub arg: String,
    pub path: Vec<String>,
    pub value: Value,
}

impl Override {
    /// Parses `key=value`; the value is TOML, or the text itself as a string.
    pub fn parse(arg: &str) -> Result<Override, OverrideError> {
        let Some((key, raw)) = arg.split_once('=') else {
            return Err(OverrideError::invalid(
                arg,
                "expected key=value, e.g. errors.movement_error=0.2".into(),
            ));
        };
        Override::new(key, parse_value(raw.trim()), arg)
    }

    /// An override of the dotted `key` with an already typed `value`; `arg` is how the caller
    /// wrote it, for error messages.
    pub fn new(key: &str, value: Value, arg: &str) -> Result<Override, OverrideError> {
        let key = key.trim();
        let path: Vec<String> = key.split('.').map(|s| s.trim().to_string()).collect();
        if path.iter().any(String::is_empty) {
            return Err(OverrideError::invalid(
                arg,
                format!("`{key}` is not a dotted key path (empty part)"),
            ));
        }
        Ok(Override {
            arg: arg.to_string(),
            path,
            value,
        })
    }
}

/// A TOML value, or the text itself as a string when it is not one.
fn parse_value(raw: &str) -> Value {
    format!("v = {raw}")
        .parse::<Table>()
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| Value::String(raw.to_string()))
}

/// Parses every `--set` argument.
pub fn parse_all(args: &[String]) -> Result<Vec<Override>, OverrideError> {
    args.iter().map(|a| Override::parse(a)).collect()
}

/// Sets `o.path` in `root` to `o.value`, creating tables as needed.
fn set_path(root: &mut Table, o: &Override) -> Result<(), OverrideError> {
    let fail = |at: usize, why: String| -> OverrideError {
        OverrideError::invalid(&o.arg, format!("`{}` {why}", o.path[..=at].join(".")))
    };
    let last = o.path.len() - 1;
    let mut value = o.value.clone();
    let mut slot: &mut Value = {
        let key = &o.path[0];
        if last == 0 {
            coerce(root.get(key), &mut value);
            root.insert(key.clone(), value);
            return Ok(());
        }
        root.entry(key.clone())
            .or_insert_with(|| Value::Table(Table::new()))
    };
    for (i, part) in o.path.iter().enumerate().skip(1) {
        let is_last = i == last;
        slot = match slot {
            Value::Table(t) => {
                if is_last {
                    coerce(t.get(part), &mut value);
                    t.insert(part.clone(), value);
                    return Ok(());
                }
                t.entry(part.clone())
                    .or_insert_with(|| Value::Table(Table::new()))
            }
            Value::Array(a) => {
                let n = a.len();
                let idx: usize = part.parse().map_err(|_| {
                    fail(
                        i - 1,
                        format!("is an array; `{part}` is not an index (0 to {n})"),
                    )
                })?;
                if idx > n {
                    return Err(fail(
                        i - 1,
                        format!("has {n} entries, numbered from 0; index {idx} is past its end"),
                    ));
                }
                if idx == n {
                    a.push(Value::Table(Table::new()));
                }
                if is_last {
                    coerce(Some(&a[idx]), &mut value);
                    a[idx] = value;
                    return Ok(());
                }
                &mut a[idx]
            }
            other => {
                return Err(fail(
                    i - 1,
                    format!(
                        "holds a value of type {}, not a table or array",
                        other.type_str()
                    ),
                ))
            }
        };
    }
    unreachable!("the loop returns at the last part")
}

/// An integer given for a float becomes that float.
fn coerce(old: Option<&Value>, new: &mut Value) {
    if let (Some(Value::Float(_)), Value::Integer(i)) = (old, &*new) {
        *new = Value::Float(*i as f64);
    }
}

/// The scenario with `overrides` applied in order, validated like a scenario file.
fn apply_unchecked(
    scenario: &Scenario,
    overrides: &[Override],
) -> Result<Result<Scenario, String>, OverrideError> {
    let mut table: Table = scenario.to_toml_string().parse().map_err(|e| {
        OverrideError::Internal(format!("cannot re-read the scenario as TOML: {e}"))
    })?;
    for o in overrides {
        set_path(&mut table, o)?;
    }
    let text = toml::to_string(&table)
        .map_err(|e| OverrideError::Internal(format!("cannot write TOML: {e}")))?;
    Ok(Scenario::from_toml_str(&text).map_err(|e| one_line(&e.to_string())))
}

/// The last non-empty line of a TOML error (the line numbers and quoted source of the generated
/// text mean nothing to the user; serde's message and our suggestion are on the last line).
fn one_line(message: &str) -> String {
    message
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| !l.is_empty())
        .unwrap_or(message)
        .to_string()
}

/// Applies `overrides` to `scenario` and validates the result. On failure the error names the
/// first `--set` argument after which the scenario no longer validates.
pub fn apply(scenario: &Scenario, overrides: &[Override]) -> Result<Scenario, OverrideError> {
    if overrides.is_empty() {
        return Ok(scenario.clone());
    }
    match apply_unchecked(scenario, overrides)? {
        Ok(s) => Ok(s),
        Err(why) => {
            let culprit = (1..=overrides.len())
                .find(|&k| matches!(apply_unchecked(scenario, &overrides[..k]), Ok(Err(_))))
                .map(|k| &overrides[k - 1])
                .unwrap_or(&overrides[overrides.len() - 1]);
            let with = if overrides.len() == 1 {
                Vec::new()
            } else {
                overrides.iter().map(|o| o.arg.clone()).collect()
            };
            Err(OverrideError::Invalid {
                arg: culprit.arg.clone(),
                with,
                why,
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mdl_sim::world::PaperShape;

    fn base() -> Scenario {
        Scenario::paper_experiment_two(2, 0.0, 0.15, "linear", 0)
    }

    fn set(args: &[&str]) -> Result<Scenario, OverrideError> {
        let args: Vec<String> = args.iter().map(|s| s.to_string()).collect();
        apply(&base(), &parse_all(&args)?)
    }

    #[test]
    fn values_parse_as_toml_or_fall_back_to_strings() {
        assert_eq!(parse_value("0.2"), Value::Float(0.2));
        assert_eq!(parse_value("4"), Value::Integer(4));
        assert_eq!(parse_value("true"), Value::Boolean(true));
        assert_eq!(parse_value("stepped"), Value::String("stepped".into()));
        assert_eq!(parse_value("\"a b\""), Value::String("a b".into()));
        assert_eq!(
            parse_value("[50,8]"),
            Value::Array(vec![Value::Integer(50), Value::Integer(8)])
        );
    }

    #[test]
    fn sets_top_level_nested_and_indexed_keys() {
        let s = set(&[
            "seed=4",
            "tdt=stepped",
            "errors.movement_error=0.2",
            "robots.0.start.x=30",
            "waypoints.origin=[50,9]",
        ])
        .unwrap();
        assert_eq!(s.seed, 4);
        assert_eq!(s.tdt, "stepped");
        assert_eq!(s.robots[0].start.x, 30.0);
        assert_eq!(s.waypoints.origin, Some([50.0, 9.0]));
        let toml = s.to_toml_string();
        assert!(toml.contains("movement_error = 0.2"), "{toml}");
    }

    #[test]
    fn creates_missing_tables() {
        let mut s = Scenario::paper_experiment_one(PaperShape::Rectangle, 0.0, 0.0, "linear", 0);
        s.robots[0].errors = None;
        let o = parse_all(&["robots.0.errors.movement_error=0.3".into()]).unwrap();
        let s = apply(&s, &o).unwrap();
        assert!(s.robots[0].errors.is_some());
    }

    #[test]
    fn unknown_keys_name_the_argument_and_suggest() {
        let e = set(&["errors.movment_error=0.2"]).unwrap_err().to_string();
        assert!(e.contains("--set `errors.movment_error=0.2`"), "{e}");
        assert!(e.contains("movement_error"), "{e}");
        assert!(!e.contains('\n'), "{e}");
    }

    #[test]
    fn bad_values_and_paths_name_the_argument() {
        let e = set(&["robots.0.start.x=500"]).unwrap_err().to_string();
        assert!(
            e.contains("robots.0.start.x=500") && e.contains("robots[0]"),
            "{e}"
        );
        let e = set(&["robots.7.start.x=5"]).unwrap_err().to_string();
        assert!(e.contains("robots") && e.contains("index 7"), "{e}");
        let e = set(&["seed.x=5"]).unwrap_err().to_string();
        assert!(e.contains("`seed` holds a value of type integer"), "{e}");
        let e = set(&["seed"]).unwrap_err().to_string();
        assert!(e.contains("key=value"), "{e}");
        let e = set(&["a..b=1"]).unwrap_err().to_string();
        assert!(e.contains("empty part"), "{e}");
        let e = set(&["seed=fast"]).unwrap_err().to_string();
        assert!(e.contains("seed=fast"), "{e}");
    }

    #[test]
    fn blames_the_first_breaking_argument() {
        let e = set(&["seed=3", "tdt=cubic", "errors.movement_error=0.2"])
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("--set `tdt=cubic` (with"), "{e}");
    }
}
