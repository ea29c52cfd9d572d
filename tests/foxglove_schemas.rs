//! The Foxglove channels of a recording against Foxglove's published schemas (vendored unchanged
//! in `tests/data/foxglove-schemas/`, see its README): each `foxglove.*` channel declares its
//! published schema (descriptions left out, nothing else changed), and every message of a recorded
//! mission is valid against the published file.
//!
//! The validator here implements exactly the JSON Schema keywords those files use and refuses a
//! schema with any other, so a schema update that brings a new keyword fails the test instead of
//! being half checked.

mod common;

use common::record;

use std::collections::BTreeMap;
use std::path::Path;

use serde_json::Value;

/// The published schema of `name` (`foxglove.Grid` → `Grid.json`).
fn published(name: &str) -> Value {
    let file = name.strip_prefix("foxglove.").expect("a foxglove schema");
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/foxglove-schemas")
        .join(format!("{file}.json"));
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e} (not vendored?)", path.display()));
    serde_json::from_str(&text).expect("a vendored schema is JSON")
}

/// `schema` without the annotation `description`, in every subschema.
fn without_descriptions(schema: &Value) -> Value {
    let Some(o) = schema.as_object() else {
        return schema.clone();
    };
    let mut out = serde_json::Map::new();
    for (k, v) in o {
        let v = match (k.as_str(), v) {
            ("description", _) => continue,
            ("properties", Value::Object(p)) => Value::Object(
                p.iter()
                    .map(|(name, s)| (name.clone(), without_descriptions(s)))
                    .collect(),
            ),
            ("items", s) => without_descriptions(s),
            ("oneOf", Value::Array(a)) => {
                Value::Array(a.iter().map(without_descriptions).collect())
            }
            _ => v.clone(),
        };
        out.insert(k.clone(), v);
    }
    Value::Object(out)
}

/// Every way `v` breaks `schema`, each as "path: what"; empty when it is valid.
fn violations(schema: &Value, v: &Value, path: &str, out: &mut Vec<String>) {
    let s = schema.as_object().expect("a schema is an object");
    for key in s.keys() {
        let known = [
            "$comment",
            "$schema",
            "title",
            "description",
            "type",
            "properties",
            "required",
            "items",
            "oneOf",
            "const",
            "minimum",
            "maximum",
            "contentEncoding",
        ];
        assert!(
            known.contains(&key.as_str()),
            "keyword `{key}` not implemented"
        );
    }
    if let Some(t) = s.get("type") {
        let t = t.as_str().expect("one type");
        let ok = match t {
            "object" => v.is_object(),
            "array" => v.is_array(),
            "string" => v.is_string(),
            "boolean" => v.is_boolean(),
            "number" => v.is_number(),
            // JSON Schema: a number with no fractional part (1.0 too).
            "integer" => v.is_i64() || v.is_u64() || v.as_f64().is_some_and(|x| x.fract() == 0.0),
            other => panic!("type `{other}` not implemented"),
        };
        if !ok {
            out.push(format!("{path}: {v} is not of type {t}"));
            return;
        }
    }
    if let Some(c) = s.get("const") {
        if v.as_f64() != c.as_f64() || v.is_number() != c.is_number() {
            out.push(format!("{path}: {v} is not {c}"));
        }
    }
    if let (Some(min), Some(x)) = (s.get("minimum").and_then(Value::as_f64), v.as_f64()) {
        if x < min {
            out.push(format!("{path}: {x} is below {min}"));
        }
    }
    if let (Some(max), Some(x)) = (s.get("maximum").and_then(Value::as_f64), v.as_f64()) {
        if x > max {
            out.push(format!("{path}: {x} is above {max}"));
        }
    }
    if s.get("contentEncoding").and_then(Value::as_str) == Some("base64") {
        let text = v.as_str().unwrap_or_default();
        let alphabet = |c: char| c.is_ascii_alphanumeric() || "+/=".contains(c);
        if !text.len().is_multiple_of(4) || !text.chars().all(alphabet) {
            out.push(format!("{path}: not base64"));
        }
    }
    if let (Some(required), Some(o)) = (s.get("required").and_then(Value::as_array), v.as_object())
    {
        for r in required {
            let r = r.as_str().expect("a required name");
            if !o.contains_key(r) {
                out.push(format!("{path}: `{r}` is missing"));
            }
        }
    }
    if let (Some(Value::Object(props)), Some(o)) = (s.get("properties"), v.as_object()) {
        for (name, sub) in props {
            if let Some(x) = o.get(name) {
                violations(sub, x, &format!("{path}.{name}"), out);
            }
        }
    }
    if let (Some(items), Some(a)) = (s.get("items"), v.as_array()) {
        for (k, x) in a.iter().enumerate() {
            violations(items, x, &format!("{path}[{k}]"), out);
        }
    }
    if let Some(Value::Array(alternatives)) = s.get("oneOf") {
        let matching = (alternatives.iter())
            .filter(|alt| {
                let mut errs = Vec::new();
                violations(alt, v, path, &mut errs);
                errs.is_empty()
            })
            .count();
        if matching != 1 {
            out.push(format!("{path}: {v} matches {matching} of oneOf, not one"));
        }
    }
}

fn check(schema: &Value, v: &Value) -> Vec<String> {
    let mut out = Vec::new();
    violations(schema, v, "$", &mut out);
    out
}

#[test]
fn the_validator_refuses_what_the_published_schemas_forbid() {
    let grid = published("foxglove.Grid");
    let good: Value = serde_json::json!({
        "timestamp": {"sec": 1, "nsec": 2},
        "frame_id": "map",
        "pose": {"position": {"x": 0, "y": 0, "z": 0}, "orientation": {"x": 0, "y": 0, "z": 0, "w": 1}},
        "column_count": 1,
        "cell_size": {"x": 1, "y": 1},
        "row_stride": 2,
        "cell_stride": 2,
        "fields": [{"name": "occupancy", "offset": 0, "type": 1}],
        "data": "AAA=",
    });
    assert_eq!(check(&grid, &good), Vec::<String>::new());
    let broken = |pointer: &str, value: Option<Value>| {
        let mut v = good.clone();
        let (parent, key) = pointer.rsplit_once('/').unwrap();
        let o = v.pointer_mut(parent).unwrap().as_object_mut().unwrap();
        match value {
            Some(x) => o.insert(key.into(), x),
            None => o.remove(key),
        };
        check(&grid, &v)
    };
    for (pointer, value) in [
        ("/timestamp/nsec", Some(serde_json::json!(1_000_000_000))),
        ("/timestamp/sec", Some(serde_json::json!(-1))),
        ("/timestamp/sec", Some(serde_json::json!(1.5))),
        ("/frame_id", Some(serde_json::json!(3))),
        ("/pose/orientation/w", None),
        ("/fields/0/type", Some(serde_json::json!(9))),
        ("/data", Some(serde_json::json!("not base64!"))),
        ("/cell_size", None),
    ] {
        assert!(
            !broken(pointer, value.clone()).is_empty(),
            "{pointer} = {value:?} passed"
        );
    }
}

#[test]
fn every_foxglove_channel_declares_and_keeps_to_the_published_schema() {
    let bytes = record(&["exp2-2robots-full"]);
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    let mut schemas: BTreeMap<String, Value> = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).expect("MCAP") {
        let m = m.expect("a readable message");
        let schema = m.channel.schema.as_ref().expect("a schema");
        if !schema.name.starts_with("foxglove.") {
            continue;
        }
        assert_eq!(schema.encoding, "jsonschema");
        assert_eq!(m.channel.message_encoding, "json");
        let published = schemas
            .entry(schema.name.clone())
            .or_insert_with(|| published(&schema.name));
        let declared: Value = serde_json::from_slice(&schema.data).expect("JSON");
        assert_eq!(
            declared,
            without_descriptions(published),
            "{}: the declared schema is not the published one",
            m.channel.topic
        );
        let body: Value = serde_json::from_slice(&m.data).expect("a JSON message");
        let errors = check(published, &body);
        assert!(
            errors.is_empty(),
            "{} at {}: {errors:?}",
            m.channel.topic,
            m.log_time
        );
        *seen.entry(schema.name.clone()).or_default() += 1;
    }
    for name in [
        "foxglove.FrameTransform",
        "foxglove.PoseInFrame",
        "foxglove.SceneUpdate",
        "foxglove.Grid",
    ] {
        assert!(seen.get(name).is_some_and(|&n| n > 10), "{name}: {seen:?}");
    }
}

#[test]
fn the_foxglove_layout_shows_topics_a_recording_has() {
    let bytes = record(&["exp2-2robots-full"]);
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary");
    let schema_of: BTreeMap<String, String> = (summary.channels.values())
        .map(|c| {
            let schema = c.schema.as_ref().map_or("", |s| s.name.as_str());
            (c.topic.clone(), schema.to_string())
        })
        .collect();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/foxglove-layout.json");
    let layout: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let panels = layout["configById"].as_object().expect("panels");
    let three_d = panels["3D!mdlsim"]["topics"]
        .as_object()
        .expect("3D topics");
    assert_eq!(panels["3D!mdlsim"]["followTf"], "map");
    for topic in three_d.keys() {
        let schema = schema_of
            .get(topic)
            .unwrap_or_else(|| panic!("{topic}: not recorded"));
        assert!(schema.starts_with("foxglove."), "{topic}: {schema}");
    }
    for p in panels["Plot!mdlsimcov"]["paths"].as_array().unwrap() {
        let (topic, field) = p["value"].as_str().unwrap().split_once('.').unwrap();
        assert_eq!(
            schema_of.get(topic).map(String::as_str),
            Some("mdlsim.Coverage")
        );
        assert_eq!(field, "cov_corrected");
    }
    let raw = panels["RawMessages!mdlsimraw"]["topicPath"]
        .as_str()
        .unwrap();
    assert!(schema_of.contains_key(raw), "{raw}");
}
