//! Foxglove's well-known message types, as JSON: the schemas Foxglove publishes (vendored in
//! `tests/data/foxglove-schemas/`, see its README) and the messages and scene primitives the
//! recorder builds from them. Every position is in frame `map` (world units, z = 0) unless a
//! primitive's own pose says otherwise; headings become rotations about +z.

use base64::Engine as _;
use mdl_agents::recording::sec_nsec;
use mdl_core::{math, GridSpec};
use serde_json::{json, Value};

/// The published `foxglove.FrameTransform`.
pub(super) const FRAME_TRANSFORM: &str =
    include_str!("../../tests/data/foxglove-schemas/FrameTransform.json");
/// The published `foxglove.PoseInFrame`.
pub(super) const POSE_IN_FRAME: &str =
    include_str!("../../tests/data/foxglove-schemas/PoseInFrame.json");
/// The published `foxglove.SceneUpdate`.
pub(super) const SCENE_UPDATE: &str =
    include_str!("../../tests/data/foxglove-schemas/SceneUpdate.json");
/// The published `foxglove.Grid`.
pub(super) const GRID: &str = include_str!("../../tests/data/foxglove-schemas/Grid.json");

/// The fixed frame everything is drawn in.
pub(super) const MAP_FRAME: &str = "map";

/// A published schema as a channel declares it: the file's JSON with every schema's
/// `description` removed (half of SceneUpdate's 50 KB; no reader uses them).
pub(super) fn schema(published: &str) -> Value {
    let mut v: Value = serde_json::from_str(published).expect("the vendored schemas are JSON");
    strip_descriptions(&mut v);
    v
}

/// Removes `description` from a schema and from the schemas inside it (properties, items,
/// alternatives), leaving a property that happened to be named `description` alone.
fn strip_descriptions(schema: &mut Value) {
    let Some(o) = schema.as_object_mut() else {
        return;
    };
    o.remove("description");
    if let Some(Value::Object(properties)) = o.get_mut("properties") {
        properties.values_mut().for_each(strip_descriptions);
    }
    if let Some(items) = o.get_mut("items") {
        strip_descriptions(items);
    }
    if let Some(Value::Array(alternatives)) = o.get_mut("oneOf") {
        alternatives.iter_mut().for_each(strip_descriptions);
    }
}

/// A log time (nanoseconds from the Unix epoch) as Foxglove's `time`.
pub(super) fn time(log_time: u64) -> Value {
    let (sec, nsec) = sec_nsec(log_time);
    json!({"sec": sec, "nsec": nsec})
}

/// The rotation by `heading` radians about +z.
fn yaw(heading: f64) -> Value {
    let (s, c) = math::sin_cos(heading / 2.0);
    json!({"x": 0.0, "y": 0.0, "z": s, "w": c})
}

/// A `foxglove.Pose` at (x, y, z) facing `heading`.
pub(super) fn pose(x: f64, y: f64, z: f64, heading: f64) -> Value {
    json!({"position": {"x": x, "y": y, "z": z}, "orientation": yaw(heading)})
}

/// A `foxglove.Color`, each component in [0, 1].
pub(super) fn color([r, g, b, a]: [f64; 4]) -> Value {
    json!({"r": r, "g": g, "b": b, "a": a})
}

/// A `foxglove.Point3` on the ground.
pub(super) fn point(x: f64, y: f64) -> Value {
    json!({"x": x, "y": y, "z": 0.0})
}

/// A `foxglove.FrameTransform` placing `child` at (x, y) facing `heading` in `map`.
pub(super) fn frame_transform(log_time: u64, child: &str, x: f64, y: f64, heading: f64) -> Value {
    json!({
        "timestamp": time(log_time),
        "parent_frame_id": MAP_FRAME,
        "child_frame_id": child,
        "translation": {"x": x, "y": y, "z": 0.0},
        "rotation": yaw(heading),
    })
}

/// A `foxglove.PoseInFrame` at (x, y) facing `heading` in `map`.
pub(super) fn pose_in_frame(log_time: u64, x: f64, y: f64, heading: f64) -> Value {
    json!({
        "timestamp": time(log_time),
        "frame_id": MAP_FRAME,
        "pose": pose(x, y, 0.0, heading),
    })
}

/// A `foxglove.Grid` message of one map: b1 and b2 interleaved, row 0 at the bottom.
/// `log_time` is the grid's timestamp too.
pub(super) fn grid_message(
    spec: &GridSpec,
    occupancy: &[u8],
    known: Option<&[u8]>,
    log_time: u64,
) -> Value {
    let mut data = Vec::with_capacity(occupancy.len() * 2);
    for (i, &o) in occupancy.iter().enumerate() {
        data.push(o);
        data.push(known.map_or(1, |k| k[i]));
    }
    json!({
        "timestamp": time(log_time),
        "frame_id": MAP_FRAME,
        "pose": {
            "position": {"x": spec.origin_x, "y": spec.origin_y, "z": 0.0},
            "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0},
        },
        "column_count": spec.width,
        "cell_size": {"x": spec.resolution, "y": spec.resolution},
        "row_stride": spec.width as u64 * 2,
        "cell_stride": 2,
        "fields": [
            {"name": "occupancy", "offset": 0, "type": 1},
            {"name": "known", "offset": 1, "type": 1},
        ],
        "data": base64::engine::general_purpose::STANDARD.encode(&data),
    })
}

/// `foxglove.LineType`.
#[derive(Clone, Copy)]
pub(super) enum LineType {
    Strip = 0,
    List = 2,
}

/// One `foxglove.SceneEntity` being built: the primitives of each kind it draws. It is drawn in
/// `map`, not frame-locked, and lives until an entity of the same id on the same topic replaces it.
#[derive(Default)]
pub(super) struct Entity {
    pub(super) arrows: Vec<Value>,
    pub(super) cubes: Vec<Value>,
    pub(super) spheres: Vec<Value>,
    pub(super) cylinders: Vec<Value>,
    pub(super) lines: Vec<Value>,
    pub(super) texts: Vec<Value>,
}

impl Entity {
    /// A sphere or cube of edge `size` at (x, y).
    pub(super) fn marker(x: f64, y: f64, size: f64, rgba: [f64; 4]) -> Value {
        json!({
            "pose": pose(x, y, size / 2.0, 0.0),
            "size": {"x": size, "y": size, "z": size},
            "color": color(rgba),
        })
    }

    /// A flat disc of `radius` at `pose`, `height` tall.
    pub(super) fn disc(pose: Value, radius: f64, height: f64, rgba: [f64; 4]) -> Value {
        json!({
            "pose": pose,
            "size": {"x": 2.0 * radius, "y": 2.0 * radius, "z": height},
            "bottom_scale": 1.0,
            "top_scale": 1.0,
            "color": color(rgba),
        })
    }

    /// An arrow from `pose` along its heading, `length` long.
    pub(super) fn arrow(pose: Value, length: f64, rgba: [f64; 4]) -> Value {
        json!({
            "pose": pose,
            "shaft_length": 0.7 * length,
            "shaft_diameter": 0.1 * length,
            "head_length": 0.3 * length,
            "head_diameter": 0.25 * length,
            "color": color(rgba),
        })
    }

    /// A line of `points` relative to `pose`, `thickness` world units wide.
    pub(super) fn line(
        kind: LineType,
        pose: Value,
        thickness: f64,
        points: Vec<Value>,
        rgba: [f64; 4],
    ) -> Value {
        json!({
            "type": kind as u8,
            "pose": pose,
            "thickness": thickness,
            "scale_invariant": false,
            "points": points,
            "color": color(rgba),
            "colors": [],
            "indices": [],
        })
    }

    /// A label at (x, y), facing the camera, `size` pixels high.
    pub(super) fn text(x: f64, y: f64, text: String, size: f64, rgba: [f64; 4]) -> Value {
        json!({
            "pose": pose(x, y, 0.0, 0.0),
            "billboard": true,
            "font_size": size,
            "scale_invariant": true,
            "color": color(rgba),
            "text": text,
        })
    }

    /// The `foxglove.SceneEntity` `id` at `log_time`.
    pub(super) fn into_json(self, log_time: u64, id: &str) -> Value {
        json!({
            "timestamp": time(log_time),
            "frame_id": MAP_FRAME,
            "id": id,
            "lifetime": {"sec": 0, "nsec": 0},
            "frame_locked": false,
            "metadata": [],
            "arrows": self.arrows,
            "cubes": self.cubes,
            "spheres": self.spheres,
            "cylinders": self.cylinders,
            "lines": self.lines,
            "triangles": [],
            "texts": self.texts,
            "models": [],
        })
    }
}

/// A `foxglove.SceneUpdate` that adds or replaces `entities` and deletes nothing.
pub(super) fn scene_update(entities: Vec<Value>) -> Value {
    json!({"deletions": [], "entities": entities})
}
