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

/// Scale of the wrench arrows: newtons per metre of arrow (1 cm per newton).
pub const WRENCH_SCALE_N_PER_M: f64 = 100.0;

/// The rotation that turns +x into the direction of `d` (a unit vector), as a quaternion
/// (x, y, z, w): half-way between +x and `d`, about x × d; about z when `d` is −x.
pub fn quat_from_x(d: [f64; 3]) -> [f64; 4] {
    let (x, y, z, w) = (0.0, -d[2], d[1], 1.0 + d[0]);
    let n = (x * x + y * y + z * z + w * w).sqrt();
    if n < 1e-9 {
        return [0.0, 0.0, 1.0, 0.0];
    }
    [x / n, y / n, z / n, w / n]
}

/// An arrow of the force `f` \[N\] with its tail at `at` \[m\], [`WRENCH_SCALE_N_PER_M`] long,
/// and its label at its tip: `what`, the force's size, the scale. None for a force under 0.1 N.
pub fn force_arrow(at: [f64; 3], f: [f64; 3], what: &str, c: Value) -> Option<(Value, Value)> {
    let size = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
    if size < 0.1 {
        return None;
    }
    let d = [f[0] / size, f[1] / size, f[2] / size];
    let q = quat_from_x(d);
    let length = size / WRENCH_SCALE_N_PER_M;
    let arrow = json!({
        "pose": { "position": v3(at[0], at[1], at[2]), "orientation": { "x": q[0], "y": q[1], "z": q[2], "w": q[3] } },
        "shaft_length": length * 0.8,
        "shaft_diameter": 0.002,
        "head_length": length * 0.2,
        "head_diameter": 0.005,
        "color": c.clone()
    });
    let tip = [at[0] + d[0] * length, at[1] + d[1] * length, at[2] + d[2] * length];
    let label = json!({
        "pose": { "position": v3(tip[0], tip[1], tip[2]), "orientation": IDENTITY() },
        "billboard": true,
        "font_size": 12.0,
        "scale_invariant": true,
        "color": c,
        "text": format!("{what} {size:.1} N ({WRENCH_SCALE_N_PER_M:.0} N/m)")
    });
    Some((arrow, label))
}

/// The identity pose, as JSON.
pub fn identity_pose() -> Value {
    json!({ "position": v3(0.0, 0.0, 0.0), "orientation": IDENTITY() })
}

/// A SceneUpdate that adds (or replaces) `entities`.
pub fn scene_update(entities: Vec<msg::Entity>) -> msg::SceneUpdate {
    msg::SceneUpdate { deletions: msg::NONE, entities }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rotates `v` by the unit quaternion `q` (x, y, z, w).
    fn rotate(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
        let (qv, w) = (nalgebra::Vector3::new(q[0], q[1], q[2]), q[3]);
        let v = nalgebra::Vector3::from(v);
        let t = 2.0 * qv.cross(&v);
        let r = v + w * t + qv.cross(&t);
        [r.x, r.y, r.z]
    }

    #[test]
    fn an_arrow_points_along_its_force_in_every_direction_and_is_as_long_as_its_scale_says() {
        for f in [[10.0, 0.0, 0.0], [-10.0, 0.0, 0.0], [0.0, 0.0, 10.0], [3.0, -4.0, 12.0], [-1e-3, 5.0, 0.0]]
        {
            let (arrow, label) =
                force_arrow([1.0, 2.0, 3.0], f, "contact force", color(1.0, 0.0, 0.0, 1.0)).unwrap();
            let o = &arrow["pose"]["orientation"];
            let q = [
                o["x"].as_f64().unwrap(),
                o["y"].as_f64().unwrap(),
                o["z"].as_f64().unwrap(),
                o["w"].as_f64().unwrap(),
            ];
            let size = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
            let along = rotate(q, [1.0, 0.0, 0.0]);
            for i in 0..3 {
                assert!((along[i] - f[i] / size).abs() < 1e-12, "{f:?}: +x turned to {along:?}");
            }
            let length = arrow["shaft_length"].as_f64().unwrap() + arrow["head_length"].as_f64().unwrap();
            assert!((length * WRENCH_SCALE_N_PER_M - size).abs() < 1e-9, "{f:?}: {length} m");
            let tip = &label["pose"]["position"];
            assert!((tip["z"].as_f64().unwrap() - (3.0 + f[2] / WRENCH_SCALE_N_PER_M)).abs() < 1e-12);
            assert_eq!(label["text"], format!("contact force {size:.1} N (100 N/m)"));
        }
        assert!(force_arrow([0.0; 3], [0.05, 0.0, 0.0], "x", color(0.0, 0.0, 0.0, 1.0)).is_none());
    }
}
