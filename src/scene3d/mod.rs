//! 3D scenes (`haptimap.scene3d`): a table and objects for `haptimap scan`.
//!
//! A [`Scene3d`] is pure data: the table rectangle and its objects ([`Shape3d`]: boxes,
//! prisms, convex hulls, cylinders, spheres, closed meshes), each with a material, and an
//! optional scan block. Start with [`resolve3d`] (a built-in name or a file) or
//! [`Scene3d::load`]. The simulator asks it for [`Scene3d::solids`] (parry3d shapes placed in
//! the world, with their drawing meshes); the scan runner for [`Scene3d::scan_plan`]; the
//! evaluation for its true surface through [`crate::map3d::SurfaceTruth`] (in [`truth`]).
//!
//! World frame: x forward, y left, z up; the table top is the plane z = 0 over
//! `[x_min, x_max] × [y_min, y_max]`. Lengths in metres, angles in the files in degrees.

pub mod builtin3d;
pub mod file;
mod geometry;
pub mod mesh;
pub mod scan;
pub mod solid;
pub mod truth;

pub use mesh::TriMesh3;
pub use scan::{ScanPlan, ScanSpec};
pub use solid::Solid3d;

use crate::error::Result;
use crate::math::{Point3, Vector3};
use crate::scene::Material;
use std::path::{Path, PathBuf};

/// Thickness of the table's slab as a contact shape \[m\] (its top is z = 0).
pub const TABLE_THICKNESS: f64 = 0.05;

/// The table: the plane z = 0 over a rectangle.
#[derive(Clone, Debug, PartialEq)]
pub struct Table3d {
    /// Back end of the table along x \[m\].
    pub x_min: f64,
    /// Front end of the table along x \[m\].
    pub x_max: f64,
    /// Right edge of the table along y \[m\].
    pub y_min: f64,
    /// Left edge of the table along y \[m\].
    pub y_max: f64,
    /// Its surface (default: wood).
    pub material: Material,
}

/// The axis a cylinder's length runs along.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    /// World x (a cylinder lying along the sweeps).
    X,
    /// World y (a cylinder lying across the sweeps).
    Y,
    /// World z (a cylinder standing up).
    Z,
}

impl Axis {
    /// The unit vector along the axis.
    pub fn unit(self) -> Vector3 {
        match self {
            Axis::X => Vector3::x(),
            Axis::Y => Vector3::y(),
            Axis::Z => Vector3::z(),
        }
    }

    /// `x`, `y` or `z`.
    pub fn as_str(self) -> &'static str {
        match self {
            Axis::X => "x",
            Axis::Y => "y",
            Axis::Z => "z",
        }
    }
}

/// The shape of an object, in world coordinates \[m\].
#[derive(Clone, Debug, PartialEq)]
pub enum Shape3d {
    /// A box: its centre, full size along its own x, y, z, turned by `yaw_deg` about +z
    /// (counter-clockwise seen from above).
    Box {
        /// Centre \[m\].
        center: Point3,
        /// Full size along the box's own axes \[m\].
        size: Vector3,
        /// Turn about +z \[deg\] (default 0).
        yaw_deg: f64,
    },
    /// An x–z profile (a simple polygon, stored counter-clockwise with x right and z up)
    /// extruded over `[y_min, y_max]`: the 2D objects in 3D.
    Prism {
        /// Vertices (x, z) \[m\].
        profile: Vec<[f64; 2]>,
        /// Start of the extrusion along y \[m\].
        y_min: f64,
        /// End of the extrusion along y \[m\].
        y_max: f64,
    },
    /// The convex hull of the points.
    Convex {
        /// At least 4 points, not all in one plane \[m\].
        points: Vec<Point3>,
    },
    /// A circular cylinder.
    Cylinder {
        /// Its centre (halfway along its length) \[m\].
        center: Point3,
        /// Radius \[m\].
        radius: f64,
        /// Length along `axis` \[m\].
        height: f64,
        /// The axis its length runs along.
        axis: Axis,
    },
    /// A ball; the table cuts it where it reaches below z = 0 (a dome).
    Sphere {
        /// Centre \[m\] (may be below the table top).
        center: Point3,
        /// Radius \[m\].
        radius: f64,
    },
    /// A closed triangle mesh loaded from a file, moved by `offset`.
    Mesh {
        /// The file it was read from (resolved against the scene file's folder).
        file: PathBuf,
        /// Added to every vertex \[m\] (default 0).
        offset: Vector3,
        /// The validated, outward mesh in the file's coordinates (before `offset`).
        mesh: TriMesh3,
    },
}

impl Shape3d {
    /// The shape's type as scene files name it (`box`, `prism`, ...).
    pub fn kind(&self) -> &'static str {
        match self {
            Shape3d::Box { .. } => "box",
            Shape3d::Prism { .. } => "prism",
            Shape3d::Convex { .. } => "convex",
            Shape3d::Cylinder { .. } => "cylinder",
            Shape3d::Sphere { .. } => "sphere",
            Shape3d::Mesh { .. } => "mesh",
        }
    }
}

/// One object on the table.
#[derive(Clone, Debug, PartialEq)]
pub struct Object3d {
    /// A name for messages, logs and pictures (default: `objects[i]`).
    pub name: String,
    /// Its shape, placed in the world.
    pub shape: Shape3d,
    /// Its surface (default: wood).
    pub material: Material,
}

/// A 3D scene: the table, the objects on it (their union is the solid), and optionally where
/// the scan runs.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene3d {
    /// Short name, used for output file names.
    pub name: String,
    /// One line for people.
    pub description: String,
    /// The table.
    pub table: Table3d,
    /// The objects, in file order.
    pub objects: Vec<Object3d>,
    /// The scan block of the file; `None`: the defaults of [`Scene3d::scan_plan`].
    pub scan: Option<ScanSpec>,
}

impl Scene3d {
    /// Loads and validates a `haptimap.scene3d` file (meshes relative to its folder).
    ///
    /// # Errors
    /// [`crate::Error::Io`] when it cannot be read; [`crate::Error::SceneInvalid`] naming the
    /// field (`objects[2].shape.radius`) and the rule it breaks.
    pub fn load(path: &Path) -> Result<Scene3d> {
        file::load(path)
    }

    /// Parses and validates a scene from JSON text; `name_for_errors` names it in errors (and
    /// gives its default name), mesh files are looked up relative to `base_dir`.
    ///
    /// # Errors
    /// [`crate::Error::SceneInvalid`] naming the field and the reason.
    pub fn from_json(text: &str, name_for_errors: &str, base_dir: &Path) -> Result<Scene3d> {
        file::parse(text, name_for_errors, base_dir)
    }

    /// Every solid of the scene: the table's slab first (top at z = 0, [`TABLE_THICKNESS`]
    /// thick, over the table rectangle), then the objects in order, named as they are.
    pub fn solids(&self) -> Vec<Solid3d> {
        let mut out = Vec::with_capacity(self.objects.len() + 1);
        out.push(geometry::table_solid(&self.table));
        out.extend(self.objects.iter().map(geometry::object_solid));
        out
    }

    /// The objects' bounding box \[m\] (lowest and highest corner); `None` without objects.
    pub fn objects_bounds(&self) -> Option<(Point3, Point3)> {
        self.objects
            .iter()
            .map(|o| geometry::shape_bounds(&o.shape))
            .reduce(|(a, b), (c, d)| (a.inf(&c), b.sup(&d)))
    }
}

/// The scene `name_or_path` stands for: a built-in 3D scene ([`builtin3d::NAMES`]), or else a
/// scene file at that path.
///
/// # Errors
/// [`crate::Error::UnknownScene`] when it is neither; the file's own errors.
pub fn resolve3d(name_or_path: &str) -> Result<Scene3d> {
    if let Some(s) = builtin3d::by_name(name_or_path) {
        return Ok(s);
    }
    let path = Path::new(name_or_path);
    if path.exists() {
        return Scene3d::load(path);
    }
    Err(crate::Error::UnknownScene { name: name_or_path.into(), known: builtin3d::NAMES.join(", ") })
}
