//! Scene files (`haptimap.scene3d`, version 1, JSON) and the rules every 3D scene obeys.
//!
//! The format (docs/formats.md, "Scene3d files"):
//! ```json
//! { "format": "haptimap.scene3d", "version": 1, "name": "tent", "description": "...",
//!   "table": { "x_min": -0.10, "x_max": 0.55, "y_min": -0.20, "y_max": 0.20, "material": "wood" },
//!   "objects": [ { "name": "a", "shape": { "type": "box", "center": [0.22, 0, 0.055],
//!                  "size": [0.24, 0.20, 0.11], "yaw_deg": 0 }, "material": "wood" } ],
//!   "scan": { "x_start": 0.0, "x_goal": 0.45, "y_from": -0.08, "y_to": 0.08, "spacing": 0.01 } }
//! ```
//! Shapes: `box` (`center`, `size`, `yaw_deg` = 0), `prism` (`profile` of [x, z], `y_min`,
//! `y_max`), `convex` (`points`), `cylinder` (`center`, `radius`, `height`, `axis` x|y|z),
//! `sphere` (`center`, `radius`), `mesh` (`file` .stl/.obj relative to the scene file,
//! `offset` = [0, 0, 0]). Materials as in 2D: a name (`wood`, ...) or
//! `{stiffness, damping, friction}`; the default is wood.
//!
//! The JSON is read field by field with the 2D scene files' reader core
//! ([`crate::input::fields`]), so that every error names its full path
//! (`objects[2].shape.radius`, `objects[0].colour: unknown field`); the rules are the same
//! (unknown fields refused, a key given twice refused, `NaN`/`Infinity`/1e999 named where they
//! are).

use super::geometry::shape_bounds;
use super::scan::{ScanSpec, DEFAULT_SPACING};
use super::{Axis, Object3d, Scene3d, Shape3d, Table3d, TriMesh3};
use crate::error::{Error, Result};
use crate::geometry::polygon::{check_simple, NotSimple};
use crate::input::fields::{document, finite, num, positive, sanitize, str_of, BadFn, Fields};
use crate::math::{Point, Point3, Vector3};
use crate::scene::file::coordinate;
use crate::scene::material::{check_material, parse_material};
use crate::scene::Material;
use serde_json::Value;
use std::path::Path;

/// The format name a scene file must carry.
pub const FORMAT: &str = "haptimap.scene3d";
/// The format version read.
pub const VERSION: u64 = 1;
/// The smallest size of anything \[m\] (a micrometre): smaller is a degenerate shape.
pub const MIN_SIZE: f64 = 1e-6;
/// How far below the table top or past its edges an object may reach \[m\] (round-off).
pub const TOLERANCE: f64 = 1e-9;
/// The most vertices of a prism's profile.
pub const MAX_PROFILE: usize = 2_000;
/// The most points of a convex shape.
pub const MAX_POINTS: usize = 50_000;
const MAX_JSON_VALUES: usize = 400_000;
const MAX_JSON_DEPTH: usize = 16;

/// Loads and validates a scene file; its meshes are read relative to its folder.
///
/// # Errors
/// [`Error::Io`] when it cannot be read, [`Error::SceneInvalid`] naming the field and the
/// reason when it does not parse or breaks a rule.
pub fn load(path: &Path) -> Result<Scene3d> {
    use crate::input::kind::{expect, FileKind};
    expect(path, &[FileKind::Scene3d], "a 3D scene file")?;
    let text = crate::input::read_text(path, crate::input::MAX_JSON_FILE)?;
    let base = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    parse(&text, &path.display().to_string(), base)
}

/// Parses and validates a scene from JSON text. `source_name` names it in errors, and its file
/// stem is the scene's name when the file gives none; meshes are read relative to `base_dir`.
///
/// # Errors
/// [`Error::SceneInvalid`] naming the field and the reason.
pub fn parse(text: &str, source_name: &str, base_dir: &Path) -> Result<Scene3d> {
    let bad = |field: &str, reason: String| Error::SceneInvalid {
        source_name: source_name.to_string(),
        field: field.to_string(),
        reason,
    };
    let root = document(text, MAX_JSON_VALUES, MAX_JSON_DEPTH, &bad)?;
    let mut top = Fields::new(&root, "", &bad)?;
    match top.take("format") {
        Some(Value::String(f)) if f == FORMAT => {}
        Some(v) => return Err(bad("format", format!("must be \"{FORMAT}\", got {v}"))),
        None => return Err(bad("format", format!("missing (must be \"{FORMAT}\")"))),
    }
    match top.take("version") {
        Some(v) if v.as_u64() == Some(VERSION) => {}
        Some(v) => {
            return Err(bad("version", format!("version {v} is not supported (this is version {VERSION})")))
        }
        None => return Err(bad("version", format!("missing (must be {VERSION})"))),
    }
    let stem = Path::new(source_name).file_stem().and_then(|s| s.to_str()).unwrap_or("scene");
    let name = match top.take("name") {
        Some(v) => str_of(v, "name", &bad)?,
        None => sanitize(stem),
    };
    let description = match top.take("description") {
        Some(v) => str_of(v, "description", &bad)?,
        None => String::new(),
    };
    let table = parse_table(top.take("table").ok_or_else(|| bad("table", "missing".into()))?, &bad)?;
    let objects_v =
        top.take("objects").ok_or_else(|| bad("objects", "missing (a list of objects)".into()))?;
    let list = objects_v.as_array().ok_or_else(|| bad("objects", "must be a list".into()))?;
    let mut objects = Vec::with_capacity(list.len());
    for (i, o) in list.iter().enumerate() {
        objects.push(parse_object(o, &format!("objects[{i}]"), base_dir, &bad)?);
    }
    let scan = match top.take("scan") {
        Some(Value::Null) | None => None,
        Some(v) => Some(parse_scan(v, &bad)?),
    };
    top.finish()?;
    let scene = Scene3d { name, description, table, objects, scan };
    validate(&scene, source_name)?;
    Ok(scene)
}

/// Checks the rules every 3D scene obeys (built-in ones too): a file-safe name; a table of
/// finite, ordered bounds; sound materials; shapes of finite numbers and non-zero size (a
/// simple counter-clockwise profile, hull points spanning a volume, a non-empty mesh); every
/// object on the table (none reaching below z = 0 but a sphere, which the table cuts; none past
/// its edges); a scan block on the table, or objects to place the default one.
///
/// # Errors
/// [`Error::SceneInvalid`] naming the field (`objects[2].shape.radius`) and the reason.
pub fn validate(scene: &Scene3d, source_name: &str) -> Result<()> {
    let bad = |field: String, reason: String| Error::SceneInvalid {
        source_name: source_name.to_string(),
        field,
        reason,
    };
    if scene.name.is_empty() || scene.name != sanitize(&scene.name) {
        return Err(bad("name".into(), "use letters, digits, '-', '_' or '.' only".into()));
    }
    let t = &scene.table;
    for (f, v) in [("x_min", t.x_min), ("x_max", t.x_max), ("y_min", t.y_min), ("y_max", t.y_max)] {
        coordinate(v).map_err(|r| bad(format!("table.{f}"), r))?;
    }
    if t.x_max - t.x_min < MIN_SIZE {
        return Err(bad("table.x_max".into(), format!("must be greater than x_min ({})", t.x_min)));
    }
    if t.y_max - t.y_min < MIN_SIZE {
        return Err(bad("table.y_max".into(), format!("must be greater than y_min ({})", t.y_min)));
    }
    check_material(&t.material).map_err(|(f, r)| bad(format!("table.material.{f}"), r))?;
    for (i, o) in scene.objects.iter().enumerate() {
        let at = format!("objects[{i}]");
        check_material(&o.material).map_err(|(f, r)| bad(format!("{at}.material.{f}"), r))?;
        check_shape(&o.shape).map_err(|(f, r)| bad(format!("{at}.shape.{f}"), r))?;
        check_placement(&o.shape, t)
            .map_err(|r| bad(format!("{at}.shape.{}", position_field(&o.shape)), r))?;
    }
    match &scene.scan {
        Some(s) => s.validate(t).map_err(|(f, r)| bad(format!("scan.{f}"), r))?,
        None if scene.objects.is_empty() => {
            return Err(bad("scan".into(), "missing (required when there are no objects)".into()))
        }
        None => {}
    }
    Ok(())
}

/// The field that places a shape (named when it is below or off the table).
fn position_field(shape: &Shape3d) -> &'static str {
    match shape {
        Shape3d::Box { .. } | Shape3d::Cylinder { .. } | Shape3d::Sphere { .. } => "center",
        Shape3d::Prism { .. } => "profile",
        Shape3d::Convex { .. } => "points",
        Shape3d::Mesh { .. } => "offset",
    }
}

type Bad = Result<(), (String, String)>;

fn at(field: &str, r: String) -> (String, String) {
    (field.to_string(), r)
}

fn check_point(p: &Point3, field: &str) -> Bad {
    for k in 0..3 {
        coordinate(p[k]).map_err(|r| at(&format!("{field}[{k}]"), r))?;
    }
    Ok(())
}

fn check_size(x: f64, field: &str) -> Bad {
    positive(x).map_err(|r| at(field, r))?;
    if x < MIN_SIZE {
        return Err(at(field, format!("{x} m is a degenerate size (less than {MIN_SIZE} m)")));
    }
    coordinate(x).map_err(|r| at(field, r))
}

/// Checks a shape's own numbers and that it is not degenerate; the field is relative to
/// `shape` (`radius`, `profile[3]`).
fn check_shape(shape: &Shape3d) -> Bad {
    match shape {
        Shape3d::Box { center, size, yaw_deg } => {
            check_point(center, "center")?;
            for k in 0..3 {
                check_size(size[k], &format!("size[{k}]"))?;
            }
            finite(*yaw_deg).map_err(|r| at("yaw_deg", r))
        }
        Shape3d::Prism { profile, y_min, y_max } => {
            coordinate(*y_min).map_err(|r| at("y_min", r))?;
            coordinate(*y_max).map_err(|r| at("y_max", r))?;
            check_size(y_max - y_min, "y_max").map_err(|(f, r)| (f, format!("y_max - y_min: {r}")))?;
            let pts: Vec<Point> = profile.iter().map(|p| Point::new(p[0], p[1])).collect();
            check_profile(&pts).map_err(|(f, r)| (format!("profile{f}"), r))?;
            if crate::scene::signed_area2(&pts) <= 0.0 {
                return Err(at("profile", "must be counter-clockwise (x right, z up)".into()));
            }
            Ok(())
        }
        Shape3d::Convex { points } => check_hull(points),
        Shape3d::Cylinder { center, radius, height, .. } => {
            check_point(center, "center")?;
            check_size(*radius, "radius")?;
            check_size(*height, "height")
        }
        Shape3d::Sphere { center, radius } => {
            check_point(center, "center")?;
            check_size(*radius, "radius")?;
            if center.z + radius < MIN_SIZE {
                return Err(at(
                    "center",
                    format!("the sphere is entirely below the table top (top at z = {})", center.z + radius),
                ));
            }
            Ok(())
        }
        Shape3d::Mesh { offset, mesh, .. } => {
            for k in 0..3 {
                coordinate(offset[k]).map_err(|r| at(&format!("offset[{k}]"), r))?;
            }
            if mesh.triangles.is_empty() {
                return Err(at("file", "the mesh has no triangles".into()));
            }
            Ok(())
        }
    }
}

/// Checks that the part of a shape above the table stays on it: nothing below z = 0 (a sphere
/// excepted: the table cuts it) and nothing past the table's edges.
fn check_placement(shape: &Shape3d, t: &Table3d) -> Result<(), String> {
    let (lo, hi) = shape_bounds(shape);
    let z_min = match shape {
        Shape3d::Sphere { .. } => 0.0,
        _ => lo.z,
    };
    if z_min < -TOLERANCE {
        return Err(format!("reaches down to z = {z_min}, below the table top (z = 0)"));
    }
    let off = |v: f64, a: f64, b: f64| v < a - TOLERANCE || v > b + TOLERANCE;
    for (axis, v, a, b) in [
        ("x", lo.x, t.x_min, t.x_max),
        ("x", hi.x, t.x_min, t.x_max),
        ("y", lo.y, t.y_min, t.y_max),
        ("y", hi.y, t.y_min, t.y_max),
    ] {
        if off(v, a, b) {
            return Err(format!("reaches {axis} = {v}, off the table ({axis} from {a} to {b})"));
        }
    }
    Ok(())
}

/// Checks a profile: at least 3 finite vertices, no repeated neighbour, simple, non-zero area.
/// The field is a suffix (`[3]` or ``).
fn check_profile(p: &[Point]) -> Bad {
    if p.len() < 3 {
        return Err((String::new(), format!("has {} vertices, needs at least 3", p.len())));
    }
    if p.len() > MAX_PROFILE {
        return Err((String::new(), format!("has {} vertices: at most {MAX_PROFILE}", p.len())));
    }
    for (k, v) in p.iter().enumerate() {
        coordinate(v.x).and_then(|_| coordinate(v.y)).map_err(|r| (format!("[{k}]"), r))?;
    }
    let n = p.len();
    for k in 0..n {
        if (p[(k + 1) % n] - p[k]).norm() < MIN_SIZE {
            return Err((format!("[{}]", (k + 1) % n), format!("repeats vertex {k}")));
        }
    }
    let p0 = p[0];
    let far = p.iter().copied().max_by(|a, b| (a - p0).norm().total_cmp(&(b - p0).norm())).unwrap_or(p0);
    let u = (far - p0).normalize();
    if p.iter().all(|q| (u.x * (q.y - p0.y) - u.y * (q.x - p0.x)).abs() < MIN_SIZE) {
        return Err((String::new(), "is degenerate: its vertices are collinear (zero area)".into()));
    }
    match check_simple(p) {
        Ok(()) => {}
        Err(NotSimple::Cross(i, j)) => {
            return Err((String::new(), format!("is not simple: edges {i} and {j} cross")));
        }
        Err(NotSimple::Overlap(i, j)) => {
            return Err((String::new(), format!("is not simple: edges {i} and {j} overlap")));
        }
    }
    let area = crate::scene::signed_area2(p).abs();
    if area <= MIN_SIZE * MIN_SIZE {
        return Err((String::new(), "is degenerate: zero area".into()));
    }
    Ok(())
}

/// Checks a convex shape's points: at least 4, finite, spanning a volume.
fn check_hull(points: &[Point3]) -> Bad {
    if points.len() < 4 {
        return Err(at("points", format!("has {} points, needs at least 4 not in one plane", points.len())));
    }
    if points.len() > MAX_POINTS {
        return Err(at("points", format!("has {} points: at most {MAX_POINTS}", points.len())));
    }
    for (k, p) in points.iter().enumerate() {
        check_point(p, &format!("points[{k}]"))?;
    }
    let p0 = points[0];
    let far = |f: &dyn Fn(&Point3) -> f64| {
        points.iter().copied().max_by(|a, b| f(a).total_cmp(&f(b))).unwrap_or(p0)
    };
    let p1 = far(&|p| (p - p0).norm());
    let u = p1 - p0;
    if u.norm() < MIN_SIZE {
        return Err(at("points", "is degenerate: all points are one point".into()));
    }
    let p2 = far(&|p| u.cross(&(p - p0)).norm());
    let n = u.cross(&(p2 - p0));
    if n.norm() < MIN_SIZE * u.norm() {
        return Err(at("points", "is degenerate: all points are on one line".into()));
    }
    let n = n.normalize();
    let p3 = far(&|p| n.dot(&(p - p0)).abs());
    if n.dot(&(p3 - p0)).abs() < MIN_SIZE {
        return Err(at(
            "points",
            "is degenerate: all points are in one plane (needs 4 not in one plane)".into(),
        ));
    }
    if parry3d_f64::shape::ConvexPolyhedron::from_convex_hull(points).is_none() {
        return Err(at("points", "their convex hull cannot be built (nearly flat?)".into()));
    }
    Ok(())
}

/// A 3D point field of a scene object ([`Fields`] is the 2D parser's): [x, y, z].
trait PointField {
    fn point(&mut self, key: &str) -> Result<Point3>;
}

impl PointField for Fields<'_> {
    fn point(&mut self, key: &str) -> Result<Point3> {
        let v = self.req(key)?;
        let c = numbers::<3>(&v, &self.path(key), self.bad)?;
        Ok(Point3::new(c[0], c[1], c[2]))
    }
}

/// `[a, b, ...]` of exactly N numbers; a bad one named by its index.
fn numbers<const N: usize>(v: &Value, at: &str, bad: &BadFn) -> Result<[f64; N]> {
    let arr = v
        .as_array()
        .filter(|a| a.len() == N)
        .ok_or_else(|| bad(at, format!("must be a list of {N} numbers")))?;
    let mut out = [0.0; N];
    for (k, x) in arr.iter().enumerate() {
        out[k] = num(x.clone(), &format!("{at}[{k}]"), bad)?;
    }
    Ok(out)
}

fn parse_table(v: Value, bad: &BadFn) -> Result<Table3d> {
    let mut f = Fields::new(&v, "table", bad)?;
    let (x_min, x_max, y_min, y_max) = (f.num("x_min")?, f.num("x_max")?, f.num("y_min")?, f.num("y_max")?);
    let material = match f.take("material") {
        Some(m) => parse_material(m, "table.material", bad)?,
        None => Material::WOOD,
    };
    f.finish()?;
    Ok(Table3d { x_min, x_max, y_min, y_max, material })
}

fn parse_scan(v: Value, bad: &BadFn) -> Result<ScanSpec> {
    let mut f = Fields::new(&v, "scan", bad)?;
    let (x_start, x_goal, y_from, y_to) =
        (f.num("x_start")?, f.num("x_goal")?, f.num("y_from")?, f.num("y_to")?);
    let spacing = match f.take("spacing") {
        Some(s) => num(s, "scan.spacing", bad)?,
        None => DEFAULT_SPACING,
    };
    f.finish()?;
    Ok(ScanSpec { x_start, x_goal, y_from, y_to, spacing })
}

fn parse_object(v: &Value, at: &str, base_dir: &Path, bad: &BadFn) -> Result<Object3d> {
    let mut f = Fields::new(v, at, bad)?;
    let name = match f.take("name") {
        Some(n) => str_of(n, &f.path("name"), bad)?,
        None => at.to_string(),
    };
    let shape = parse_shape(f.req("shape")?, &f.path("shape"), base_dir, bad)?;
    let material = match f.take("material") {
        Some(m) => parse_material(m, &f.path("material"), bad)?,
        None => Material::WOOD,
    };
    f.finish()?;
    Ok(Object3d { name, shape, material })
}

fn parse_shape(v: Value, at: &str, base_dir: &Path, bad: &BadFn) -> Result<Shape3d> {
    let mut f = Fields::new(&v, at, bad)?;
    let ty_path = f.path("type");
    let ty = str_of(f.req("type")?, &ty_path, bad)?;
    // Numbers are checked here as they come (finite); the shape's rules in `validate`, with
    // the same field names.
    let shape = match ty.as_str() {
        "box" => Shape3d::Box {
            center: f.point("center")?,
            size: f.point("size")?.coords,
            yaw_deg: match f.take("yaw_deg") {
                Some(y) => num(y, &f.path("yaw_deg"), bad)?,
                None => 0.0,
            },
        },
        "prism" => {
            let pp = f.path("profile");
            let pv = f.req("profile")?;
            let arr = pv.as_array().ok_or_else(|| bad(&pp, "must be a list of [x, z]".into()))?;
            if arr.len() > MAX_PROFILE {
                return Err(bad(&pp, format!("has {} vertices: at most {MAX_PROFILE}", arr.len())));
            }
            let mut profile = Vec::with_capacity(arr.len());
            for (k, p) in arr.iter().enumerate() {
                profile.push(numbers::<2>(p, &format!("{pp}[{k}]"), bad)?);
            }
            let pts: Vec<Point> = profile.iter().map(|p| Point::new(p[0], p[1])).collect();
            check_profile(&pts).map_err(|(s, r)| bad(&format!("{pp}{s}"), r))?;
            Shape3d::Prism {
                profile: normalize_profile(profile),
                y_min: f.num("y_min")?,
                y_max: f.num("y_max")?,
            }
        }
        "convex" => {
            let pp = f.path("points");
            let pv = f.req("points")?;
            let arr = pv.as_array().ok_or_else(|| bad(&pp, "must be a list of [x, y, z]".into()))?;
            if arr.len() > MAX_POINTS {
                return Err(bad(&pp, format!("has {} points: at most {MAX_POINTS}", arr.len())));
            }
            let mut points = Vec::with_capacity(arr.len());
            for (k, p) in arr.iter().enumerate() {
                let c = numbers::<3>(p, &format!("{pp}[{k}]"), bad)?;
                points.push(Point3::new(c[0], c[1], c[2]));
            }
            Shape3d::Convex { points }
        }
        "cylinder" => {
            let center = f.point("center")?;
            let (radius, height) = (f.num("radius")?, f.num("height")?);
            let ap = f.path("axis");
            let axis = match str_of(f.req("axis")?, &ap, bad)?.as_str() {
                "x" => Axis::X,
                "y" => Axis::Y,
                "z" => Axis::Z,
                other => return Err(bad(&ap, format!("unknown axis `{other}` (x, y or z)"))),
            };
            Shape3d::Cylinder { center, radius, height, axis }
        }
        "sphere" => Shape3d::Sphere { center: f.point("center")?, radius: f.num("radius")? },
        "mesh" => {
            let fp = f.path("file");
            let name = str_of(f.req("file")?, &fp, bad)?;
            let offset = match f.take("offset") {
                Some(o) => Vector3::from(numbers::<3>(&o, &f.path("offset"), bad)?),
                None => Vector3::zeros(),
            };
            let file = base_dir.join(&name);
            let mesh = TriMesh3::load(&file).map_err(|r| bad(&fp, r))?;
            Shape3d::Mesh { file, offset, mesh }
        }
        other => {
            return Err(bad(
                &ty_path,
                format!("unknown shape `{other}` (box, prism, convex, cylinder, sphere or mesh)"),
            ))
        }
    };
    f.finish()?;
    Ok(shape)
}

/// A valid profile made counter-clockwise (x right, z up) with collinear middle vertices
/// dropped (they change nothing but would leave seams in the caps).
fn normalize_profile(mut p: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    let pts: Vec<Point> = p.iter().map(|v| Point::new(v[0], v[1])).collect();
    if crate::scene::signed_area2(&pts) < 0.0 {
        p.reverse();
    }
    let mut k = 0;
    while p.len() > 3 && k < p.len() {
        let n = p.len();
        let (a, b, c) = (p[(k + n - 1) % n], p[k], p[(k + 1) % n]);
        let cross = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
        let scale = ((b[0] - a[0]).hypot(b[1] - a[1])) * ((c[0] - a[0]).hypot(c[1] - a[1]));
        if cross.abs() <= 1e-12 * scale {
            p.remove(k);
            k = k.saturating_sub(1);
        } else {
            k += 1;
        }
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    const TABLE: &str = r#""table": {"x_min": -0.1, "x_max": 0.55, "y_min": -0.2, "y_max": 0.2}"#;

    fn doc(objects: &str) -> String {
        format!(r#"{{"format": "haptimap.scene3d", "version": 1, {TABLE}, "objects": [{objects}]}}"#)
    }

    fn with_scan(scan: &str) -> String {
        format!(
            r#"{{"format": "haptimap.scene3d", "version": 1, {TABLE}, "objects": [{BOX}], "scan": {scan}}}"#
        )
    }

    fn ok(text: &str) -> Scene3d {
        parse(text, "t.json", Path::new(".")).unwrap_or_else(|e| panic!("{e}"))
    }

    fn err_of(text: &str) -> String {
        parse(text, "t.json", Path::new(".")).unwrap_err().to_string()
    }

    const BOX: &str = r#"{"shape": {"type": "box", "center": [0.2, 0, 0.05], "size": [0.1, 0.1, 0.1]}}"#;

    #[test]
    fn each_shape_parses() {
        let s = ok(&doc(&[
            r#"{"name": "a", "shape": {"type": "box", "center": [0.2, 0, 0.05], "size": [0.1, 0.2, 0.1], "yaw_deg": 30}, "material": "steel"}"#,
            r#"{"shape": {"type": "prism", "profile": [[0.1, 0], [0.15, 0.0866], [0.2, 0]], "y_min": -0.1, "y_max": 0.1}}"#,
            r#"{"shape": {"type": "convex", "points": [[0.1, -0.1, 0], [0.3, -0.1, 0], [0.2, 0.1, 0], [0.2, 0.0, 0.08]]}}"#,
            r#"{"shape": {"type": "cylinder", "center": [0.2, 0.0, 0.04], "radius": 0.04, "height": 0.2, "axis": "y"}}"#,
            r#"{"shape": {"type": "sphere", "center": [0.2, 0.0, -0.02], "radius": 0.06},
                "material": {"stiffness": 2e4, "damping": 50, "friction": 0.02}}"#,
        ]
        .join(",")));
        assert_eq!(s.name, "t");
        assert_eq!(s.objects.len(), 5);
        assert_eq!(s.objects[0].name, "a");
        assert_eq!(s.objects[0].material, Material::STEEL);
        assert_eq!(s.objects[1].name, "objects[1]");
        assert_eq!(s.objects[1].material, Material::WOOD, "the default material");
        assert_eq!(s.table.material, Material::WOOD);
        assert!(matches!(s.objects[0].shape, Shape3d::Box { yaw_deg, .. } if yaw_deg == 30.0));
        // The clockwise profile is turned counter-clockwise (x right, z up).
        let Shape3d::Prism { profile, .. } = &s.objects[1].shape else { panic!() };
        assert_eq!(profile[0], [0.2, 0.0]);
        assert!(matches!(s.objects[3].shape, Shape3d::Cylinder { axis: Axis::Y, .. }));
        assert_eq!(s.objects[4].material.stiffness, 2e4);
        assert!(s.scan.is_none());
    }

    #[test]
    fn collinear_profile_vertices_are_dropped() {
        let s = ok(&doc(
            r#"{"shape": {"type": "prism", "profile": [[0.1, 0], [0.15, 0], [0.2, 0], [0.2, 0.1], [0.1, 0.1]], "y_min": -0.1, "y_max": 0.1}}"#,
        ));
        let Shape3d::Prism { profile, .. } = &s.objects[0].shape else { panic!() };
        assert_eq!(profile.len(), 4);
    }

    #[test]
    fn a_scan_block_is_read() {
        let s = ok(&format!(
            r#"{{"format": "haptimap.scene3d", "version": 1, {TABLE}, "objects": [],
                "scan": {{"x_start": 0.0, "x_goal": 0.45, "y_from": -0.08, "y_to": 0.08}}}}"#
        ));
        assert_eq!(
            s.scan,
            Some(ScanSpec { x_start: 0.0, x_goal: 0.45, y_from: -0.08, y_to: 0.08, spacing: 0.01 })
        );
    }

    /// Checks that each case's error names its field and says its reason.
    fn each_names_its_field(cases: Vec<(String, &str, &str)>) {
        for (text, field, reason) in cases {
            let e = err_of(&text);
            assert!(
                e.starts_with(&format!("t.json: {field}: ")) && e.contains(reason),
                "{field} / {reason}: {e}\n{text}"
            );
        }
    }

    /// Every rule of the document, its table, a box and a material, broken once: the error
    /// names the field.
    #[test]
    fn every_validation_error_names_its_field() {
        each_names_its_field(vec![
            (doc(BOX).replace("haptimap.scene3d", "haptimap.scene"), "format", "must be"),
            (doc(BOX).replace("\"version\": 1", "\"version\": 2"), "version", "not supported"),
            (doc(BOX).replace("\"version\": 1,", ""), "version", "missing"),
            (doc(BOX).replace("\"objects\"", "\"colour\": 1, \"objects\""), "colour", "unknown field"),
            (doc(BOX).replace(TABLE, r#""table": {"x_min": 0, "x_max": 1}"#), "table.y_min", "missing"),
            (
                doc(BOX).replace(TABLE, r#""table": {"x_min": 0.6, "x_max": 0.5, "y_min": -1, "y_max": 1}"#),
                "table.x_max",
                "greater",
            ),
            (
                r#"{"format": "haptimap.scene3d", "version": 1, "objects": []}"#.to_string(),
                "table",
                "missing",
            ),
            (doc(""), "scan", "missing"),
            (
                doc(&BOX.replace("\"size\"", "\"radius\": 1, \"size\"")),
                "objects[0].shape.radius",
                "unknown field",
            ),
            (
                doc(&BOX.replace("{\"shape\"", "{\"colour\": 1, \"shape\"")),
                "objects[0].colour",
                "unknown field",
            ),
            (
                doc(&BOX.replace("[0.2, 0, 0.05]", "[0.2, NaN, 0.05]")),
                "objects[0].shape.center[1]",
                "non-finite number NaN",
            ),
            (doc(&BOX.replace("[0.2, 0, 0.05]", "[0.2, 0]")), "objects[0].shape.center", "list of 3"),
            (
                doc(&BOX.replace("[0.1, 0.1, 0.1]", "[0.1, 0, 0.1]")),
                "objects[0].shape.size[1]",
                "must be positive",
            ),
            (doc(&BOX.replace("0.05]", "0.04]")), "objects[0].shape.center", "below the table"),
            (
                doc(&BOX.replace("[0.2, 0, 0.05]", "[0.52, 0, 0.05]")),
                "objects[0].shape.center",
                "off the table",
            ),
            (doc(&BOX.replace("\"box\"", "\"cone\"")), "objects[0].shape.type", "unknown shape"),
            (
                doc(&BOX.replace("}}", "}, \"material\": \"jelly\"}")),
                "objects[0].material",
                "unknown material",
            ),
            (
                doc(&BOX
                    .replace("}}", r#"}, "material": {"stiffness": -5, "damping": 1, "friction": 0.01}}"#)),
                "objects[0].material.stiffness",
                "must be positive",
            ),
            (
                with_scan(r#"{"x_start": 0.3, "x_goal": 0.2, "y_from": 0, "y_to": 0}"#),
                "scan.x_goal",
                "greater than x_start",
            ),
            (
                with_scan(r#"{"x_start": 0, "x_goal": 0.4, "y_from": -0.5, "y_to": 0}"#),
                "scan.y_from",
                "not on the table",
            ),
            (
                with_scan(r#"{"x_start": 0, "x_goal": 0.4, "y_from": 0, "y_to": 0.1, "spacing": 0}"#),
                "scan.spacing",
                "positive",
            ),
            (
                with_scan(r#"{"x_start": 0, "x_goal": 0.4, "y_from": 0, "y_to": 0.1, "spacing": 1e-9}"#),
                "scan.spacing",
                "finer",
            ),
            (
                with_scan(r#"{"x_start": 0, "x_goal": 0.4, "y_from": 0, "y_to": 0.1, "step": 1}"#),
                "scan.step",
                "unknown field",
            ),
            (doc(BOX).replace("\"objects\"", "\"name\": \"a b\", \"objects\""), "name", "letters"),
            (doc(BOX).replace("\"version\": 1", "\"version\": 1, \"version\": 1"), "version", "twice"),
        ]);
    }

    /// Every rule of a sphere, a prism and a convex hull, broken once.
    #[test]
    fn every_shape_error_names_its_field() {
        let sph =
            |c: &str, r: &str| format!(r#"{{"shape": {{"type": "sphere", "center": {c}, "radius": {r}}}}}"#);
        each_names_its_field(vec![
            (doc(&sph("[0.2, 0, 0.0]", "1e999")), "objects[0].shape.radius", "non-finite"),
            (doc(&sph("[0.2, 0, -0.1]", "0.06")), "objects[0].shape.center", "entirely below"),
            (doc(&sph("[0.2, 0, 0.0]", "0")), "objects[0].shape.radius", "must be positive"),
            (doc(&sph("[0.5, 0, 0.0]", "0.06")), "objects[0].shape.center", "off the table"),
            (
                doc(
                    r#"{"shape": {"type": "prism", "profile": [[0.1, 0], [0.2, 0], [0.3, 0]], "y_min": -0.1, "y_max": 0.1}}"#,
                ),
                "objects[0].shape.profile",
                "collinear",
            ),
            (
                doc(
                    r#"{"shape": {"type": "prism", "profile": [[0.1, 0], [0.2, 0.1], [0.2, 0], [0.1, 0.1]], "y_min": -0.1, "y_max": 0.1}}"#,
                ),
                "objects[0].shape.profile",
                "not simple",
            ),
            (
                doc(
                    r#"{"shape": {"type": "prism", "profile": [[0.1, 0], [0.2, 0], [0.2, 0.1]], "y_min": 0.1, "y_max": 0.1}}"#,
                ),
                "objects[0].shape.y_max",
                "y_max - y_min",
            ),
            (
                doc(
                    r#"{"shape": {"type": "prism", "profile": [[0.1, -0.01], [0.2, 0], [0.2, 0.1]], "y_min": -0.1, "y_max": 0.1}}"#,
                ),
                "objects[0].shape.profile",
                "below the table",
            ),
            (
                doc(
                    r#"{"shape": {"type": "convex", "points": [[0.1, -0.1, 0], [0.3, -0.1, 0], [0.2, 0.0, 0.08]]}}"#,
                ),
                "objects[0].shape.points",
                "at least 4",
            ),
            (
                doc(
                    r#"{"shape": {"type": "convex", "points": [[0.1, -0.1, 0], [0.3, -0.1, 0], [0.2, 0.1, 0], [0.25, 0.0, 0]]}}"#,
                ),
                "objects[0].shape.points",
                "one plane",
            ),
            (
                doc(
                    r#"{"shape": {"type": "convex", "points": [[0.1, -0.1, 0], [0.3, -0.1, 0], [0.2, 0.1, 0], [0.2, 0.0, Infinity]]}}"#,
                ),
                "objects[0].shape.points[3][2]",
                "non-finite",
            ),
            (
                doc(
                    r#"{"shape": {"type": "cylinder", "center": [0.2, 0, 0.04], "radius": 0.04, "height": 0.1, "axis": "w"}}"#,
                ),
                "objects[0].shape.axis",
                "unknown axis",
            ),
            (
                doc(&format!(
                    r#"{BOX}, {{"shape": {{"type": "cylinder", "center": [0.2, 0, 0.04], "radius": 0.04, "height": -1, "axis": "x"}}}}"#
                )),
                "objects[1].shape.height",
                "must be positive",
            ),
            (
                doc(
                    r#"{"shape": {"type": "cylinder", "center": [0.2, 0, 0.03], "radius": 0.04, "height": 0.1, "axis": "x"}}"#,
                ),
                "objects[0].shape.center",
                "below the table",
            ),
            (
                doc(r#"{"shape": {"type": "mesh", "file": "no-such-file.stl"}}"#),
                "objects[0].shape.file",
                "no-such-file.stl",
            ),
            (
                doc(r#"{"shape": {"type": "mesh", "file": "part.ply"}}"#),
                "objects[0].shape.file",
                "not a mesh file",
            ),
        ]);
    }
}
