//! Scene files (JSON) and the rules every scene obeys.
//!
//! The format, documented for users in the README:
//! ```json
//! {
//!   "name": "steps",
//!   "description": "two wooden steps",
//!   "table": { "x_min": -0.3, "x_max": 0.8, "material": "wood", "cliff_depth": 0.1 },
//!   "objects": [
//!     { "name": "low", "polygon": [[0.1, 0], [0.3, 0], [0.3, 0.05], [0.1, 0.05]],
//!       "material": { "stiffness": 1e5, "damping": 300, "friction": 0.01 },
//!       "hand_held": { "stiffness": 2000, "damping": 40, "mass": 1.0 } }
//!   ],
//!   "start_x": 0.0,
//!   "goal_x": 0.5
//! }
//! ```
//! Every field but `objects` is optional. Errors name the field (`objects[0].polygon[2]`) and the
//! rule it breaks; unknown fields are errors, so that a typo is not silently ignored.

use super::material::check_material;
use super::material::parse_material;
use super::{signed_area2, HandHold, Material, Object, Scene, Table};
use crate::error::{Error, Result};
use crate::geometry::polygon::{check_simple, NotSimple};
use crate::input::fields::{
    at_most, document, finite, non_negative, num, positive, sanitize, str_of, BadFn, Fields,
};
use crate::math::Point;
use serde_json::Value;
use std::path::Path;

pub use super::material::{MAX_DAMPING, MAX_STIFFNESS};
/// How far from the origin a scene may reach \[m\]: a table top, not a continent (and no
/// product of coordinates can overflow).
pub const MAX_COORDINATE: f64 = 100.0;
/// The most vertices a scene's objects may have together (a fine mesh of a scanned part has a
/// few thousand in a section).
pub const MAX_VERTICES: usize = 50_000;
/// The most JSON values a scene file may hold (its vertices three each, and the rest), and how
/// deep they may nest: a tree of values costs tens of bytes each, so this bounds the memory of
/// reading one.
const MAX_JSON_VALUES: usize = 200_000;
const MAX_JSON_DEPTH: usize = 16;
/// A hand-held object's hold: stiffness and damping at most \[N/m, N·s/m\], mass within \[kg\].
const MAX_HOLD_STIFFNESS: f64 = 1.0e7;
const MAX_HOLD_DAMPING: f64 = 1.0e5;
const HOLD_MASS: (f64, f64) = (1e-3, 1e3);

/// Loads and validates a scene file.
///
/// # Errors
/// [`Error::Io`] when the file cannot be read, [`Error::SceneInvalid`] naming the field and the
/// reason when it does not parse or breaks a rule.
pub fn load(path: &Path) -> Result<Scene> {
    use crate::input::kind::{expect, FileKind};
    expect(path, &[FileKind::Scene2d], "a 2D scene file")?;
    let text = crate::input::read_text(path, crate::input::MAX_JSON_FILE)?;
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("scene");
    parse(&text, &path.display().to_string(), stem)
}

/// Parses and validates a scene from JSON text; `source_name` names it in errors, `default_name`
/// is its name when the file gives none.
///
/// # Errors
/// [`Error::SceneInvalid`] naming the field and the reason.
pub fn parse(text: &str, source_name: &str, default_name: &str) -> Result<Scene> {
    let bad = |field: &str, reason: String| Error::SceneInvalid {
        source_name: source_name.to_string(),
        field: field.to_string(),
        reason,
    };
    let root = document(text, MAX_JSON_VALUES, MAX_JSON_DEPTH, &bad)?;
    let mut top = Fields::new(&root, "", &bad)?;
    let name = match top.take("name") {
        Some(v) => str_of(v, "name", &bad)?,
        None => sanitize(default_name),
    };
    let description = match top.take("description") {
        Some(v) => str_of(v, "description", &bad)?,
        None => String::new(),
    };
    let objects_v =
        top.take("objects").ok_or_else(|| bad("objects", "missing (a list of objects)".into()))?;
    let list = objects_v.as_array().ok_or_else(|| bad("objects", "must be a list".into()))?;
    let mut objects = Vec::with_capacity(list.len());
    for (i, o) in list.iter().enumerate() {
        objects.push(parse_object(o, &format!("objects[{i}]"), &bad)?);
    }
    let xs = || objects.iter().flat_map(|o: &Object| o.polygon.iter().map(|p| p.x));
    let lo = xs().fold(f64::INFINITY, f64::min);
    let hi = xs().fold(f64::NEG_INFINITY, f64::max);
    let start_x = match top.take("start_x") {
        Some(v) => num(v, "start_x", &bad)?,
        None if objects.is_empty() => {
            return Err(bad("start_x", "missing (required when there are no objects)".into()))
        }
        None => lo - 0.10,
    };
    let goal_x = match top.take("goal_x") {
        Some(v) => num(v, "goal_x", &bad)?,
        None if objects.is_empty() => {
            return Err(bad("goal_x", "missing (required when there are no objects)".into()))
        }
        None => hi + 0.10,
    };
    let table = match top.take("table") {
        Some(v) => parse_table(v, &bad)?,
        None => Table {
            x_min: start_x.min(goal_x).min(lo) - 0.30,
            x_max: start_x.max(goal_x).max(hi) + 0.60,
            material: Material::WOOD,
            cliff_depth: None,
        },
    };
    top.finish()?;
    let scene = Scene { name, description, table, objects, start_x, goal_x };
    validate(&scene, source_name)?;
    Ok(scene)
}

/// Checks the rules every scene obeys (built-in ones too): finite numbers, simple
/// counter-clockwise polygons with at least 3 vertices, positive materials, a start on the table
/// and a goal to its right.
///
/// # Errors
/// [`Error::SceneInvalid`] naming the field and the reason.
pub fn validate(scene: &Scene, source_name: &str) -> Result<()> {
    let bad = |field: String, reason: String| Error::SceneInvalid {
        source_name: source_name.to_string(),
        field,
        reason,
    };
    if scene.name.is_empty() || scene.name != sanitize(&scene.name) {
        return Err(bad("name".into(), "use letters, digits, '-', '_' or '.' only".into()));
    }
    let t = &scene.table;
    for (f, v) in [("table.x_min", t.x_min), ("table.x_max", t.x_max)] {
        coordinate(v).map_err(|r| bad(f.into(), r))?;
    }
    if t.x_min >= t.x_max {
        return Err(bad("table.x_max".into(), format!("must be greater than x_min ({})", t.x_min)));
    }
    if let Some(d) = t.cliff_depth {
        positive(d).and_then(|_| coordinate(d)).map_err(|r| bad("table.cliff_depth".into(), r))?;
    }
    let vertices: usize = scene.objects.iter().map(|o| o.polygon.len()).sum();
    if vertices > MAX_VERTICES {
        return Err(bad("objects".into(), format!("{vertices} vertices in all: at most {MAX_VERTICES}")));
    }
    check_material(&t.material).map_err(|(f, r)| bad(format!("table.material.{f}"), r))?;
    for (i, o) in scene.objects.iter().enumerate() {
        let at = format!("objects[{i}]");
        check_polygon(&o.polygon).map_err(|(f, r)| bad(format!("{at}.polygon{f}"), r))?;
        if signed_area2(&o.polygon) <= 0.0 {
            return Err(bad(format!("{at}.polygon"), "must be counter-clockwise".into()));
        }
        check_material(&o.material).map_err(|(f, r)| bad(format!("{at}.material.{f}"), r))?;
        if let Some(h) = &o.hand_held {
            let hb = |f: &str, r: String| bad(format!("{at}.hand_held.{f}"), r);
            positive(h.stiffness)
                .and_then(|_| at_most(h.stiffness, MAX_HOLD_STIFFNESS))
                .map_err(|r| hb("stiffness", r))?;
            non_negative(h.damping)
                .and_then(|_| at_most(h.damping, MAX_HOLD_DAMPING))
                .map_err(|r| hb("damping", r))?;
            positive(h.mass).map_err(|r| hb("mass", r))?;
            if !(HOLD_MASS.0..=HOLD_MASS.1).contains(&h.mass) {
                return Err(hb(
                    "mass",
                    format!("{} kg is outside [{}, {}] kg", h.mass, HOLD_MASS.0, HOLD_MASS.1),
                ));
            }
        }
    }
    coordinate(scene.start_x).map_err(|r| bad("start_x".into(), r))?;
    coordinate(scene.goal_x).map_err(|r| bad("goal_x".into(), r))?;
    if scene.start_x < t.x_min || scene.start_x > t.x_max {
        return Err(bad(
            "start_x".into(),
            format!("{} is not on the table [{}, {}]", scene.start_x, t.x_min, t.x_max),
        ));
    }
    if scene.goal_x <= scene.start_x {
        return Err(bad("goal_x".into(), format!("must be right of start_x ({})", scene.start_x)));
    }
    // The goal is reached in contact: on the table, or on the floor below a cliff.
    let reach = match t.cliff_depth {
        None => t.x_max,
        Some(_) => t.x_max + (t.x_max - t.x_min),
    };
    if scene.goal_x > reach {
        let on = if t.cliff_depth.is_some() { "the floor below the cliff" } else { "the table" };
        return Err(bad(
            "goal_x".into(),
            format!("{} is beyond the end of {on} (x = {reach}): the run could never reach it", scene.goal_x),
        ));
    }
    Ok(())
}

fn parse_table(v: Value, bad: &BadFn) -> Result<Table> {
    let mut f = Fields::new(&v, "table", bad)?;
    let mut req = |k: &str| -> Result<f64> {
        let p = f.path(k);
        let v = f.take(k).ok_or_else(|| bad(&p, "missing".into()))?;
        num(v, &p, bad)
    };
    let x_min = req("x_min")?;
    let x_max = req("x_max")?;
    let material = match f.take("material") {
        Some(m) => parse_material(m, "table.material", bad)?,
        None => Material::WOOD,
    };
    let cliff_depth = match f.take("cliff_depth") {
        Some(Value::Null) | None => None,
        Some(d) => Some(num(d, "table.cliff_depth", bad)?),
    };
    f.finish()?;
    Ok(Table { x_min, x_max, material, cliff_depth })
}

fn parse_object(v: &Value, at: &str, bad: &BadFn) -> Result<Object> {
    let mut f = Fields::new(v, at, bad)?;
    let name = match f.take("name") {
        Some(n) => str_of(n, &f.path("name"), bad)?,
        None => at.to_string(),
    };
    let poly_path = f.path("polygon");
    let pv = f.take("polygon").ok_or_else(|| bad(&poly_path, "missing".into()))?;
    let arr = pv.as_array().ok_or_else(|| bad(&poly_path, "must be a list of [x, z]".into()))?;
    if arr.len() > MAX_VERTICES {
        return Err(bad(&poly_path, format!("{} vertices: at most {MAX_VERTICES}", arr.len())));
    }
    let mut polygon = Vec::with_capacity(arr.len());
    for (k, p) in arr.iter().enumerate() {
        let pp = format!("{poly_path}[{k}]");
        let xy = p.as_array().filter(|a| a.len() == 2).ok_or_else(|| bad(&pp, "must be [x, z]".into()))?;
        let x = num(xy[0].clone(), &pp, bad)?;
        let z = num(xy[1].clone(), &pp, bad)?;
        polygon.push(Point::new(x, z));
    }
    check_polygon(&polygon).map_err(|(fld, r)| bad(&format!("{poly_path}{fld}"), r))?;
    if signed_area2(&polygon) < 0.0 {
        polygon.reverse();
    }
    let material = match f.take("material") {
        Some(m) => parse_material(m, &f.path("material"), bad)?,
        None => Material::WOOD,
    };
    let hand_held = match f.take("hand_held") {
        Some(Value::Null) | None => None,
        Some(h) => {
            let hp = f.path("hand_held");
            let mut g = Fields::new(&h, &hp, bad)?;
            let mut req = |k: &str| -> Result<f64> {
                let p = g.path(k);
                let v = g.take(k).ok_or_else(|| bad(&p, "missing".into()))?;
                num(v, &p, bad)
            };
            let hold =
                HandHold { stiffness: req("stiffness")?, damping: req("damping")?, mass: req("mass")? };
            g.finish()?;
            Some(hold)
        }
    };
    f.finish()?;
    Ok(Object { name, polygon, material, hand_held })
}

/// Checks a polygon: at least 3 finite vertices, no repeated vertex, no zero area, simple.
/// The error's field is a suffix like `[3]` or ``.
fn check_polygon(p: &[Point]) -> Result<(), (String, String)> {
    if p.len() < 3 {
        return Err((String::new(), format!("has {} vertices, needs at least 3", p.len())));
    }
    for (k, v) in p.iter().enumerate() {
        if !(v.x.is_finite() && v.y.is_finite()) {
            return Err((format!("[{k}]"), "non-finite coordinate".into()));
        }
        coordinate(v.x).and_then(|_| coordinate(v.y)).map_err(|r| (format!("[{k}]"), r))?;
    }
    let n = p.len();
    for k in 0..n {
        if (p[(k + 1) % n] - p[k]).norm() < 1e-9 {
            return Err((format!("[{}]", (k + 1) % n), format!("repeats vertex {k}")));
        }
    }
    match check_simple(p) {
        Ok(()) => {}
        Err(NotSimple::Cross(i, j)) => {
            return Err((String::new(), format!("is self-intersecting: edges {i} and {j} cross")))
        }
        Err(NotSimple::Overlap(i, j)) => {
            return Err((String::new(), format!("is self-intersecting: edges {i} and {j} overlap")))
        }
    }
    if signed_area2(p).abs() < 1e-12 {
        return Err((String::new(), "has zero area".into()));
    }
    Ok(())
}

/// A coordinate of a scene: finite, and at most [`MAX_COORDINATE`] from the origin.
///
/// # Errors
/// Why not.
pub fn coordinate(x: f64) -> Result<(), String> {
    finite(x)?;
    if x.abs() <= MAX_COORDINATE {
        Ok(())
    } else {
        Err(format!("{x} m is farther than {MAX_COORDINATE} m from the origin"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err_of(text: &str) -> String {
        parse(text, "t.json", "t").unwrap_err().to_string()
    }

    const OK: &str = r#"{"objects": [{"polygon": [[0.1,0],[0.2,0],[0.2,0.1],[0.1,0.1]]}]}"#;

    #[test]
    fn minimal_file_gets_defaults() {
        let s = parse(OK, "t.json", "my scene").unwrap();
        assert_eq!(s.name, "my_scene");
        assert!((s.start_x - 0.0).abs() < 1e-12);
        assert!((s.goal_x - 0.3).abs() < 1e-12);
        assert_eq!(s.objects[0].material, Material::WOOD);
        assert!(s.table.x_min < s.start_x && s.table.x_max > s.goal_x);
    }

    #[test]
    fn clockwise_polygons_are_turned_counter_clockwise() {
        let s =
            parse(r#"{"objects": [{"polygon": [[0.1,0],[0.1,0.1],[0.2,0.1],[0.2,0]]}]}"#, "t", "t").unwrap();
        assert!(signed_area2(&s.objects[0].polygon) > 0.0);
    }

    #[test]
    fn too_few_vertices() {
        let e = err_of(r#"{"objects": [{"polygon": [[0,0],[1,0]]}]}"#);
        assert_eq!(e, "t.json: objects[0].polygon: has 2 vertices, needs at least 3");
    }

    #[test]
    fn non_finite_numbers() {
        // JSON has no NaN literal; a number too large for f64 is the way to get infinity.
        let e = err_of(r#"{"objects": [{"polygon": [[0,0],[1,0],[1,1e999]]}]}"#);
        assert!(e.contains("objects[0].polygon[2]") && e.contains("non-finite"), "{e}");
        let e = err_of(r#"{"objects": [{"polygon": [[0,0],[1,0],[NaN,1]]}]}"#);
        assert_eq!(e, "t.json: objects[0].polygon[2]: non-finite number NaN");
        let e = err_of(r#"{"objects": [{"polygon": [[0,0],[1,-Infinity],[1,1]], "name": "NaN 1e999"}]}"#);
        assert_eq!(e, "t.json: objects[0].polygon[1]: non-finite number -Infinity");
        let e = err_of(r#"{"objects": [{"polygon": [[0,0],[1,0],["a",1]]}]}"#);
        assert!(e.contains("objects[0].polygon[2]") && e.contains("must be a number"), "{e}");
    }

    #[test]
    fn self_intersecting_polygon() {
        // A bow tie.
        let e = err_of(r#"{"objects": [{"polygon": [[0.1,0],[0.2,0.1],[0.2,0],[0.1,0.1]]}]}"#);
        assert!(e.contains("objects[0].polygon: is self-intersecting"), "{e}");
    }

    #[test]
    fn negative_stiffness() {
        let e = err_of(
            r#"{"objects": [{"polygon": [[0.1,0],[0.2,0],[0.2,0.1]],
                "material": {"stiffness": -5, "damping": 1, "friction": 0.01}}]}"#,
        );
        assert_eq!(e, "t.json: objects[0].material.stiffness: must be positive, got -5");
    }

    #[test]
    fn unknown_fields_are_named() {
        let e = err_of(r#"{"objects": [{"polygon": [[0.1,0],[0.2,0],[0.2,0.1]], "colour": "red"}]}"#);
        assert_eq!(e, "t.json: objects[0].colour: unknown field");
        let e = err_of(r#"{"objects": [], "start_x": 0, "goal_x": 1, "tabel": {}}"#);
        assert_eq!(e, "t.json: tabel: unknown field (did you mean `table`?)");
        let e = err_of(
            r#"{"objects": [], "start_x": 0, "goal_x": 1, "table": {"x_min": 0, "x_max": 2, "cliff": 1}}"#,
        );
        assert_eq!(e, "t.json: table.cliff: unknown field");
    }

    #[test]
    fn unknown_material_and_bad_hold() {
        let e = err_of(r#"{"objects": [{"polygon": [[0.1,0],[0.2,0],[0.2,0.1]], "material": "jelly"}]}"#);
        assert!(e.contains("objects[0].material: unknown material `jelly` (known: wood,"), "{e}");
        let e = err_of(
            r#"{"objects": [{"polygon": [[0.1,0],[0.2,0],[0.2,0.1]], "hand_held": {"stiffness": 100, "damping": 1, "mass": 0}}]}"#,
        );
        assert_eq!(e, "t.json: objects[0].hand_held.mass: must be positive, got 0");
    }

    #[test]
    fn start_must_be_on_the_table_and_goal_right_of_it() {
        let e = err_of(r#"{"objects": [], "start_x": 0, "goal_x": 1, "table": {"x_min": 0.5, "x_max": 2}}"#);
        assert!(e.contains("start_x: 0 is not on the table"), "{e}");
        let e = err_of(r#"{"objects": [], "start_x": 0, "goal_x": -1}"#);
        assert!(e.contains("goal_x: must be right of start_x"), "{e}");
    }

    #[test]
    fn not_json() {
        let e = err_of("{objects: ");
        assert!(e.starts_with("t.json: (file): not valid JSON"), "{e}");
    }

    #[test]
    fn stiffness_above_rating() {
        let e = err_of(
            r#"{"objects": [{"polygon": [[0.1,0],[0.2,0],[0.2,0.1]],
                "material": {"stiffness": 2e6, "damping": 1, "friction": 0.01}}]}"#,
        );
        assert!(e.contains("objects[0].material.stiffness") && e.contains("rated"), "{e}");
    }

    #[test]
    fn builtins_are_valid() {
        for s in super::super::builtin::all() {
            validate(&s, "built-in").unwrap();
        }
    }

    #[test]
    fn a_key_given_twice_is_refused_naming_it() {
        let e = err_of(r#"{"objects": [], "start_x": 0, "start_x": 0.2, "goal_x": 1}"#);
        assert!(e.contains("start_x") && e.contains("twice"), "{e}");
        let e = err_of(
            r#"{"objects": [{"polygon": [[0.1,0],[0.2,0],[0.2,0.1]], "material": "wood", "material": "steel"}]}"#,
        );
        assert!(e.contains("objects[0].material") && e.contains("twice"), "{e}");
    }

    #[test]
    fn a_byte_order_mark_is_skipped() {
        let s = parse(&format!("\u{feff}{OK}"), "t.json", "t").unwrap();
        assert_eq!(s.objects.len(), 1);
    }

    #[test]
    fn a_goal_beyond_the_table_is_refused_unless_a_floor_is_there() {
        let e = err_of(r#"{"objects": [], "start_x": 0, "goal_x": 2, "table": {"x_min": -0.3, "x_max": 1}}"#);
        assert!(e.contains("goal_x") && e.contains("beyond the end of the table"), "{e}");
        let ok = r#"{"objects": [], "start_x": 0, "goal_x": 1.2, "table": {"x_min": -0.3, "x_max": 1, "cliff_depth": 0.1}}"#;
        assert!(parse(ok, "t", "t").is_ok(), "the floor below a cliff reaches past the table");
    }

    #[test]
    fn coordinates_far_out_are_refused_not_called_self_intersecting() {
        let e = err_of(r#"{"objects": [{"polygon": [[0.1,0],[1e308,0],[0.2,0.1]]}]}"#);
        assert!(e.contains("objects[0].polygon[1]") && e.contains("farther than 100 m"), "{e}");
    }

    #[test]
    fn a_fine_circle_is_accepted_and_a_huge_polygon_refused_quickly() {
        let circle = |n: usize| -> String {
            let pts: Vec<String> = (0..n)
                .map(|k| {
                    let a = k as f64 * std::f64::consts::TAU / n as f64;
                    format!("[{}, {}]", 0.3 + 0.1 * a.cos(), 0.1 + 0.1 * a.sin())
                })
                .collect();
            format!(r#"{{"objects": [{{"polygon": [{}]}}]}}"#, pts.join(","))
        };
        assert!(parse(&circle(20_000), "t", "t").is_ok());
        let e = err_of(&circle(1_000_000));
        assert!(e.contains("more than 200000 values"), "{e}");
        let e = err_of(&circle(60_000));
        assert!(e.contains("objects[0].polygon") && e.contains("at most 50000"), "{e}");
    }

    #[test]
    fn a_file_that_never_ends_stops_at_the_limit() {
        let e = load(Path::new("/dev/zero")).unwrap_err().to_string();
        assert!(e.contains("16 MiB"), "{e}");
    }
}
