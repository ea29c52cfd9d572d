//! Scenario overrides (`--set key=value` on the command line, `Scenario.set(key, value)` in
//! Python): edit a scenario by a dotted path into its TOML form, then validate the result exactly
//! like a scenario file (so unknown keys get the nearest valid key suggested).
//!
//! The path walks tables by key and arrays by numeric index (`robots.0.start.x`); missing tables
//! are created, and an index one past the end appends. The value is parsed as a TOML value
//! (`0.2`, `4`, `true`, `[50, 8]`, `{ x = 1, y = 2 }`, `"text"`); when it does not parse it is
//! taken as a bare string (`tdt=stepped`). An integer given where the scenario holds a float
//! becomes that float.
//!
//! The TOML form is TOML's data model, whose integers are 64-bit signed ([`toml::Value`] holds
//! an `i64`), while a seed is any `u64`: a seed above `i64::MAX` is written as a string of its
//! decimal digits (`seed_toml`), so `--set seed=18446744073709551615` (not a TOML integer, so
//! taken as a string) and a scenario with that seed go through overrides like any other.

use thiserror::Error;
use toml::{Table, Value};

use crate::scenario::Scenario;

/// How a scenario's seed is written in TOML (`#[serde(with)]` on [`Scenario::seed`]): an integer
/// up to `i64::MAX`, the largest TOML integer, and above it a string of its decimal digits, so
/// every seed `0..=u64::MAX` survives a round trip through [`toml::Value`] (which the overrides
/// and the Python module edit) and any TOML reader. Reading accepts both forms for any seed, and
/// a bare integer above `i64::MAX` too (what this crate wrote before, and what toml reads into a
/// `u64`).
pub(crate) mod seed_toml {
    use serde::de::{self, Visitor};
    use serde::{Deserializer, Serializer};

    pub fn serialize<S: Serializer>(seed: &u64, s: S) -> Result<S::Ok, S::Error> {
        if i64::try_from(*seed).is_ok() {
            s.serialize_u64(*seed)
        } else {
            s.serialize_str(&seed.to_string())
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<u64, D::Error> {
        d.deserialize_any(Seed)
    }

    struct Seed;

    impl Visitor<'_> for Seed {
        type Value = u64;

        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            write!(
                f,
                "a seed: an integer from 0 to {} (above {}, the largest TOML integer, it may be \
                 written as a string of digits)",
                u64::MAX,
                i64::MAX
            )
        }

        fn visit_u64<E: de::Error>(self, v: u64) -> Result<u64, E> {
            Ok(v)
        }

        fn visit_i64<E: de::Error>(self, v: i64) -> Result<u64, E> {
            u64::try_from(v).map_err(|_| E::invalid_value(de::Unexpected::Signed(v), &self))
        }

        fn visit_str<E: de::Error>(self, v: &str) -> Result<u64, E> {
            // Digits only: `u64::from_str` would also take a sign.
            v.bytes()
                .all(|b| b.is_ascii_digit())
                .then(|| v.parse().ok())
                .flatten()
                .ok_or_else(|| E::invalid_value(de::Unexpected::Str(v), &self))
        }
    }
}

/// Why an override was refused. The message has the command line's form (`--set `arg`: why`);
/// other front ends (Python) build their own from the fields.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum OverrideError {
    /// The override does not parse, or the scenario it gives does not validate.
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
    /// The dotted key split at its dots: table keys, and array indices as decimal text.
    pub path: Vec<String>,
    /// The value to put there.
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
    // `Override`'s fields are public, so a path can be empty though `Override::new` never makes one.
    let Some((key, _)) = o.path.split_first() else {
        return Err(OverrideError::invalid(
            &o.arg,
            "the key path is empty; expected a dotted key such as errors.movement_error".into(),
        ));
    };
    let last = o.path.len() - 1;
    let mut value = o.value.clone();
    let mut slot: &mut Value = {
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
    // The loop returns at the last part; a slot left over would mean the path had none.
    Err(OverrideError::Internal(format!(
        "--set `{}`: the key path ended before its last part",
        o.arg
    )))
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
        set_on(&base(), args)
    }

    fn set_on(s: &Scenario, args: &[&str]) -> Result<Scenario, OverrideError> {
        let args: Vec<String> = args.iter().map(|s| s.to_string()).collect();
        apply(s, &parse_all(&args)?)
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

    #[test]
    fn every_seed_goes_through_overrides_and_round_trips() {
        for seed in [0, 7, i64::MAX as u64, i64::MAX as u64 + 1, u64::MAX] {
            let mut s = base();
            s.seed = seed;
            let text = s.to_toml_string();
            // Within TOML's integers, a bare integer; above them, a string of the digits.
            if i64::try_from(seed).is_ok() {
                assert!(text.contains(&format!("\nseed = {seed}\n")), "{text}");
            } else {
                assert!(text.contains(&format!("\nseed = \"{seed}\"\n")), "{text}");
            }
            assert_eq!(Scenario::from_toml_str(&text).unwrap(), s);
            text.parse::<Table>().unwrap();
            // A scenario of any seed takes overrides (it failed to re-read as TOML), and any
            // seed can be set (it was taken as a string and refused).
            assert_eq!(set_on(&s, &["seed=3"]).unwrap().seed, 3);
            assert_eq!(set(&[&format!("seed={seed}")]).unwrap().seed, seed);
            assert_eq!(set(&[&format!("seed=\"{seed}\"")]).unwrap().seed, seed);
        }
        // A file may write a seed above i64::MAX bare, as this crate once did (toml reads it
        // into a u64, though not into a toml::Value).
        let mut s = base();
        s.seed = u64::MAX;
        let bare = s.to_toml_string().replace(
            "seed = \"18446744073709551615\"",
            "seed = 18446744073709551615",
        );
        assert!(bare.contains("seed = 18446744073709551615\n"));
        assert_eq!(Scenario::from_toml_str(&bare).unwrap().seed, u64::MAX);
    }

    #[test]
    fn a_seed_out_of_range_or_not_a_number_is_refused_naming_the_range() {
        for bad in [
            "seed=-1",
            "seed=1.5",
            "seed=18446744073709551616",
            "seed=\"+5\"",
            "seed=\" 5\"",
            "seed=\"\"",
            "seed=fast",
        ] {
            let e = set(&[bad]).unwrap_err().to_string();
            assert!(
                e.contains(&format!("--set `{bad}`")) && e.contains("18446744073709551615"),
                "{bad}: {e}"
            );
        }
    }

    #[test]
    fn an_override_with_an_empty_path_is_refused() {
        // The fields are public, so this can be built without `Override::new`.
        let o = Override {
            arg: "=1".into(),
            path: Vec::new(),
            value: Value::Integer(1),
        };
        let e = apply(&base(), &[o]).unwrap_err().to_string();
        assert!(e.contains("--set `=1`") && e.contains("empty"), "{e}");
    }
}
