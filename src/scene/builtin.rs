//! The paper's three objects (§V), placed as docs/cli.md ("scenes") describes them: left-bottom corner at x = 0.10 m on
//! the table z = 0, the run starting with the roller axis at x = 0 on the table and ending on the
//! table 0.10 m right of the object.

use super::{rect, Material, Object, Scene, Table};
use crate::math::Point;

/// Left-bottom corner of every built-in object \[m\].
pub const OBJECT_X: f64 = 0.10;
/// Distance from the object's right end to the goal \[m\].
pub const GOAL_MARGIN: f64 = 0.10;

/// Names of the built-in scenes, in the paper's order.
pub const NAMES: [&str; 3] = ["stool", "triangle", "box"];

/// The built-in scene `name`, if it is one.
pub fn by_name(name: &str) -> Option<Scene> {
    match name {
        "stool" => Some(stool()),
        "triangle" => Some(triangle()),
        "box" => Some(box_()),
        _ => None,
    }
}

/// All built-in scenes, in the paper's order.
pub fn all() -> Vec<Scene> {
    vec![stool(), triangle(), box_()]
}

fn table() -> Table {
    Table { x_min: -0.30, x_max: 1.00, material: Material::WOOD, cliff_depth: None }
}

fn scene(name: &str, description: &str, object: Object) -> Scene {
    let right = object.polygon.iter().map(|p| p.x).fold(f64::MIN, f64::max);
    Scene {
        name: name.into(),
        description: description.into(),
        table: table(),
        objects: vec![object],
        start_x: 0.0,
        goal_x: right + GOAL_MARGIN,
    }
}

/// The wooden stool: a rectangle 0.24 m long x 0.11 m high, hard (90° corners).
pub fn stool() -> Scene {
    scene(
        "stool",
        "wooden stool, 0.24 m long x 0.11 m high, hard wood (90° corners)",
        Object {
            name: "stool".into(),
            polygon: rect(OBJECT_X, 0.0, OBJECT_X + 0.24, 0.11),
            material: Material::WOOD,
            hand_held: None,
        },
    )
}

/// The triangular box: an equilateral triangle of side 0.10 m on one side (apex turn 120°).
pub fn triangle() -> Scene {
    let h = 0.10 * 3f64.sqrt() / 2.0;
    scene(
        "triangle",
        "triangular box, equilateral, side 0.10 m, rigid box board (apex 120° turn, base 60°)",
        Object {
            name: "triangle".into(),
            polygon: vec![
                Point::new(OBJECT_X, 0.0),
                Point::new(OBJECT_X + 0.10, 0.0),
                Point::new(OBJECT_X + 0.05, h),
            ],
            material: Material::BOXBOARD,
            hand_held: None,
        },
    )
}

/// The rectangular box: 0.18 m long x 0.32 m high, soft cardboard (the softest object).
pub fn box_() -> Scene {
    scene(
        "box",
        "rectangular cardboard box, 0.18 m long x 0.32 m high, soft (90° corners)",
        Object {
            name: "box".into(),
            polygon: rect(OBJECT_X, 0.0, OBJECT_X + 0.18, 0.32),
            material: Material::CARDBOARD,
            hand_held: None,
        },
    )
}
