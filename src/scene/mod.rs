//! Scenes: a table, the objects standing on it, their materials, and where a run starts and ends.
//!
//! A [`Scene`] is pure data. The simulator turns it into contact shapes (`sim::contact`); `eval`
//! asks it for the ground truth ([`Scene::profile`], [`Scene::corners`]). The controllers and the
//! mapper never see it. Built-in scenes are the paper's three objects ([`builtin`]); custom ones
//! load from JSON files ([`mod@file`]), validated once on load.
//!
//! Geometry is in the world x–z plane (see [`crate::math`]); polygons are stored counter-clockwise.

pub mod builtin;
pub mod file;
pub mod material;
mod profile;

pub use material::Material;
pub use profile::{Corner, Profile};

use crate::math::Point;
use serde::{Deserialize, Serialize};

/// A spring-damper that holds an object to the world, as the paper's objects were held by hand.
/// The object touches only the roller (not the table, not other objects); its ground truth is
/// its rest pose, the polygon as given (see [`crate::eval`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct HandHold {
    /// Stiffness of the hold \[N/m\].
    pub stiffness: f64,
    /// Damping of the hold \[N·s/m\].
    pub damping: f64,
    /// Mass of the held object \[kg\].
    pub mass: f64,
}

/// One rigid (or hand-held) polygonal object.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Object {
    /// A name for messages and pictures.
    pub name: String,
    /// Vertices (x, z) \[m\], counter-clockwise, simple, at least 3.
    pub polygon: Vec<Point>,
    /// Its surface.
    pub material: Material,
    /// When set, the object is not fixed: it sits on this spring-damper (and not on the table).
    pub hand_held: Option<HandHold>,
}

/// The table: the line z = 0 over `[x_min, x_max]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Table {
    /// Left end of the table \[m\].
    pub x_min: f64,
    /// Right end of the table \[m\].
    pub x_max: f64,
    /// Its surface.
    pub material: Material,
    /// Depth of the drop at the table's ends down to a floor \[m\]; `None`: no floor.
    pub cliff_depth: Option<f64>,
}

/// Thickness of the table (and of the floor) as contact shapes \[m\].
pub const TABLE_THICKNESS: f64 = 0.05;

/// A scene: table, objects, start and goal of the run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Scene {
    /// Short name, used for output file names.
    pub name: String,
    /// One line for people.
    pub description: String,
    /// The table.
    pub table: Table,
    /// The objects on it.
    pub objects: Vec<Object>,
    /// Roller axis x at the start, resting on the table \[m\].
    pub start_x: f64,
    /// The run is complete when the roller axis passes this x in contact \[m\].
    pub goal_x: f64,
}

/// A solid of the scene as the simulator and the ground truth see it: a polygon and a surface.
#[derive(Clone, Debug, PartialEq)]
pub struct Solid {
    /// Counter-clockwise vertices (x, z) \[m\].
    pub polygon: Vec<Point>,
    /// Its surface.
    pub material: Material,
    /// The spring it hangs on, if hand-held.
    pub hand_held: Option<HandHold>,
}

impl Scene {
    /// Every solid of the scene: the table, the floor below a cliff, then the objects in order.
    pub fn solids(&self) -> Vec<Solid> {
        let t = &self.table;
        let mut out = Vec::with_capacity(self.objects.len() + 2);
        let bottom = -t.cliff_depth.unwrap_or(TABLE_THICKNESS);
        out.push(Solid {
            polygon: rect(t.x_min, bottom, t.x_max, 0.0),
            material: t.material,
            hand_held: None,
        });
        if let Some(depth) = t.cliff_depth {
            let width = t.x_max - t.x_min;
            out.push(Solid {
                polygon: rect(t.x_min - width, -depth - TABLE_THICKNESS, t.x_max + width, -depth),
                material: t.material,
                hand_held: None,
            });
        }
        for o in &self.objects {
            out.push(Solid { polygon: o.polygon.clone(), material: o.material, hand_held: o.hand_held });
        }
        out
    }

    /// The roller axis at the start for a roller of radius `r` \[m\]: resting on the table.
    pub fn start_axis(&self, r: f64) -> Point {
        Point::new(self.start_x, r)
    }

    /// The ground-truth surface a left-to-right run follows, from the start to past the goal.
    pub fn profile(&self) -> Profile {
        Profile::of_scene(self)
    }

    /// The true corners along [`Scene::profile`], in traversal order.
    pub fn corners(&self) -> Vec<Corner> {
        self.profile().corners(MIN_CORNER_TURN)
    }
}

/// The scene `name` stands for: a built-in scene, or else a scene file at that path.
///
/// # Errors
/// [`crate::Error::UnknownScene`] when it is neither; a scene file's own errors.
pub fn resolve(name: &str) -> crate::Result<Scene> {
    if let Some(s) = builtin::by_name(name) {
        return Ok(s);
    }
    let path = std::path::Path::new(name);
    if path.exists() {
        return file::load(path);
    }
    let hint = crate::input::fields::did_you_mean(name, &builtin::NAMES)
        .map(|s| format!("; did you mean `{s}`?"))
        .unwrap_or_default();
    Err(crate::Error::UnknownScene { name: name.into(), known: builtin::NAMES.join(", "), hint })
}

/// Turns of the true surface smaller than this are not corners \[rad\] (15°, the mapper's default
/// `min_turn`): a curve drawn in fine facets turns a few degrees at each vertex, and those are a
/// smooth surface to a roller, not corners to find.
pub const MIN_CORNER_TURN: f64 = 15.0 * std::f64::consts::PI / 180.0;

/// An axis-aligned rectangle as a counter-clockwise polygon.
pub fn rect(x0: f64, z0: f64, x1: f64, z1: f64) -> Vec<Point> {
    vec![Point::new(x0, z0), Point::new(x1, z0), Point::new(x1, z1), Point::new(x0, z1)]
}

/// Twice the signed area of a polygon (> 0 for counter-clockwise).
pub fn signed_area2(poly: &[Point]) -> f64 {
    let n = poly.len();
    (0..n)
        .map(|i| {
            let a = poly[i];
            let b = poly[(i + 1) % n];
            a.x * b.y - b.x * a.y
        })
        .sum()
}
