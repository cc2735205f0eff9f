//! The Foxglove side of haptimap's logs: the frames, the JSON schemas of the channels (the
//! official Foxglove ones, `schemas/`, copied from foxglove-sdk, and haptimap's own), the
//! messages as structs ([`msg`]) and the small builders of scene entities, lines, colours and
//! log lines that the run's log and the scan's log both use.

use crate::math::Point;
use serde_json::{json, Value};

/// The sensor's frame id.
pub const SENSOR_FRAME: &str = "ft_sensor";
/// The world's frame id.
pub const WORLD_FRAME: &str = "world";

/// The JSON schemas of the log's channels: (schema name, schema text).
pub const SCHEMAS: [(&str, &str); 6] = [
    ("haptimap.WrenchStamped", include_str!("schemas/WrenchStamped.json")),
    ("foxglove.PoseInFrame", include_str!("schemas/PoseInFrame.json")),
    ("foxglove.FrameTransform", include_str!("schemas/FrameTransform.json")),
    ("haptimap.ControllerState", include_str!("schemas/ControllerState.json")),
    ("foxglove.SceneUpdate", include_str!("schemas/SceneUpdate.json")),
    ("foxglove.Log", include_str!("schemas/Log.json")),
];

/// `foxglove.PointCloud`'s schema: the official one (foxglove-sdk `schemas/jsonschema`)
/// without its two newest optional properties (`uuid`, and `lineage`, which refers to a file of
/// its own).
pub const POINT_CLOUD: &str = include_str!("schemas/PointCloud.json");

/// `foxglove.LogLevel`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Level {
    /// Information.
    Info = 2,
    /// A warning.
    Warning = 3,
    /// An error.
    Error = 4,
}

/// A `foxglove.Log` line at the run's time `t_ns`.
pub fn log_line(t_ns: u64, level: Level, message: &str) -> Value {
    json!({
        "timestamp": time(t_ns),
        "level": level as u8,
        "message": message,
        "name": "haptimap",
        "file": "",
        "line": 0
    })
}

/// The messages, serialised straight from these structs (no JSON tree per message): the
/// Foxglove schemas' field names, in the order the schemas give them.
#[allow(missing_docs)] // the fields are the Foxglove schemas' own (`schemas/`)
pub mod msg {
    use serde::Serialize;

    #[derive(Clone, Serialize)]
    pub struct Time {
        pub sec: u64,
        pub nsec: u64,
    }
    impl Time {
        /// A run time as a log time: from [`crate::log::mcap_json::LOG_EPOCH_NS`].
        pub fn of(ns: u64) -> Time {
            let ns = crate::log::mcap_json::LOG_EPOCH_NS + ns;
            Time { sec: ns / 1_000_000_000, nsec: ns % 1_000_000_000 }
        }
    }
    #[derive(Clone, Serialize)]
    pub struct V3 {
        pub x: f64,
        pub y: f64,
        pub z: f64,
    }
    #[derive(Clone, Serialize)]
    pub struct Quat {
        pub x: f64,
        pub y: f64,
        pub z: f64,
        pub w: f64,
    }
    #[derive(Serialize)]
    pub struct Wrench<'a> {
        pub timestamp: Time,
        pub frame_id: &'a str,
        pub force: V3,
        pub torque: V3,
    }
    #[derive(Clone, Serialize)]
    pub struct Pose {
        pub position: V3,
        pub orientation: Quat,
    }
    /// Nothing, as a JSON array: `[]`.
    pub const NONE: &[u8] = &[];

    /// A foxglove.LinePrimitive: its points are most of a scene update's bytes, so they are
    /// written from structs, with no JSON tree (the same bytes, field for field, as one).
    #[derive(Clone, Serialize)]
    pub struct Line {
        #[serde(rename = "type")]
        pub kind: u8,
        pub pose: Pose,
        pub thickness: f64,
        pub scale_invariant: bool,
        pub points: Vec<V3>,
        pub color: serde_json::Value,
        pub colors: &'static [u8],
        pub indices: &'static [u8],
    }
    /// A foxglove.SceneEntity.
    #[derive(Serialize)]
    pub struct Entity {
        pub timestamp: Time,
        pub frame_id: &'static str,
        pub id: String,
        pub lifetime: Time,
        pub frame_locked: bool,
        pub metadata: &'static [u8],
        pub arrows: Vec<serde_json::Value>,
        pub cubes: &'static [u8],
        pub spheres: Vec<serde_json::Value>,
        pub cylinders: &'static [u8],
        pub lines: Vec<Line>,
        pub triangles: Vec<serde_json::Value>,
        pub texts: Vec<serde_json::Value>,
        pub models: &'static [u8],
    }
    /// A foxglove.SceneUpdate.
    #[derive(Serialize)]
    pub struct SceneUpdate {
        pub deletions: &'static [u8],
        pub entities: Vec<Entity>,
    }
    #[derive(Serialize)]
    pub struct PoseInFrame<'a> {
        pub timestamp: Time,
        pub frame_id: &'a str,
        pub pose: Pose,
    }
    #[derive(Serialize)]
    pub struct FrameTransform<'a> {
        pub timestamp: Time,
        pub parent_frame_id: &'a str,
        pub child_frame_id: &'a str,
        pub translation: V3,
        pub rotation: Quat,
    }
    #[derive(Serialize)]
    pub struct ControllerState<'a> {
        pub timestamp: Time,
        pub method: &'a str,
        pub alpha: f64,
        pub beta: f64,
        pub psi: f64,
        pub mode: &'a str,
        pub setpoint: V3,
        pub command_force: V3,
        pub normal_force: f64,
        pub in_contact: bool,
    }
}

/// A run time as a log time, as JSON: from [`crate::log::mcap_json::LOG_EPOCH_NS`].
pub fn time(ns: u64) -> Value {
    serde_json::to_value(msg::Time::of(ns)).expect("a time serialises")
}

/// A 3-vector as JSON.
pub fn v3(x: f64, y: f64, z: f64) -> Value {
    json!({ "x": x, "y": y, "z": z })
}

/// A point of the motion plane in 3D: (x, 0, z).
pub fn p3(p: Point) -> Value {
    v3(p.x, 0.0, p.y)
}

/// The identity rotation, as JSON.
pub const IDENTITY: fn() -> Value = || json!({ "x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0 });

/// A colour (red, green, blue, alpha in [0, 1]), as JSON.
pub fn color(r: f64, g: f64, b: f64, a: f64) -> Value {
    json!({ "r": r, "g": g, "b": b, "a": a })
}

/// A SceneEntity in the world frame, for ever, with the given id and primitives.
pub fn entity(
    t_ns: u64,
    id: &str,
    lines: Vec<msg::Line>,
    spheres: Vec<Value>,
    arrows: Vec<Value>,
) -> msg::Entity {
    entity_with_texts(t_ns, id, lines, spheres, arrows, vec![])
}

/// [`entity`] with texts too.
pub fn entity_with_texts(
    t_ns: u64,
    id: &str,
    lines: Vec<msg::Line>,
    spheres: Vec<Value>,
    arrows: Vec<Value>,
    texts: Vec<Value>,
) -> msg::Entity {
    use msg::NONE;
    msg::Entity {
        timestamp: msg::Time::of(t_ns),
        frame_id: WORLD_FRAME,
        id: id.to_string(),
        lifetime: msg::Time { sec: 0, nsec: 0 },
        frame_locked: false,
        metadata: NONE,
        arrows,
        cubes: NONE,
        spheres,
        cylinders: NONE,
        lines,
        triangles: Vec::new(),
        texts,
        models: NONE,
    }
}

/// A LinePrimitive (`kind` 0: a strip, 1: a loop) through points of the motion plane (x, 0, z).
pub fn line(kind: u8, points: impl IntoIterator<Item = Point>, thickness: f64, c: Value) -> msg::Line {
    use msg::{Quat, V3};
    msg::Line {
        kind,
        pose: msg::Pose {
            position: V3 { x: 0.0, y: 0.0, z: 0.0 },
            orientation: Quat { x: 0.0, y: 0.0, z: 0.0, w: 1.0 },
        },
        thickness,
        scale_invariant: false,
        points: points.into_iter().map(|p| V3 { x: p.x, y: 0.0, z: p.y }).collect(),
        color: c,
        colors: msg::NONE,
        indices: msg::NONE,
    }
}

/// A LinePrimitive strip through points in space.
pub fn line3(points: &[[f64; 3]], thickness: f64, c: Value) -> msg::Line {
    use msg::{Quat, V3};
    msg::Line {
        kind: 0,
        pose: msg::Pose {
            position: V3 { x: 0.0, y: 0.0, z: 0.0 },
            orientation: Quat { x: 0.0, y: 0.0, z: 0.0, w: 1.0 },
        },
        thickness,
        scale_invariant: false,
        points: points.iter().map(|p| V3 { x: p[0], y: p[1], z: p[2] }).collect(),
        color: c,
        colors: msg::NONE,
        indices: msg::NONE,
    }
}

/// The identity pose, as JSON.
pub fn identity_pose() -> Value {
    json!({ "position": v3(0.0, 0.0, 0.0), "orientation": IDENTITY() })
}

/// A SceneUpdate that adds (or replaces) `entities`.
pub fn scene_update(entities: Vec<msg::Entity>) -> msg::SceneUpdate {
    msg::SceneUpdate { deletions: msg::NONE, entities }
}
