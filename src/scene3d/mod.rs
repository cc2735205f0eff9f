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
    let name = name_or_path;
    let hint = if crate::scene::builtin::by_name(name).is_some() {
        let three = format!("{name}3d");
        let version = if builtin3d::by_name(&three).is_some() {
            format!("its 3D version is `{three}` (`haptimap scan --scene {three}`); ")
        } else {
            String::new()
        };
        format!("; `{name}` is a 2D scene: {version}explore it in 2D with `haptimap explore --scene {name}`")
    } else {
        crate::input::fields::did_you_mean(name, &builtin3d::NAMES)
            .map(|s| format!("; did you mean `{s}`?"))
            .unwrap_or_default()
    };
    Err(crate::Error::UnknownScene { name: name.into(), known: builtin3d::NAMES.join(", "), hint })
}

/// The 2D scene `name` stands for ([`crate::scene::resolve`]), with a name that is one of the
/// built-in 3D scenes said as such, and the command that takes it.
///
/// # Errors
/// As [`crate::scene::resolve`].
pub fn resolve_2d(name: &str) -> Result<crate::scene::Scene> {
    crate::scene::resolve(name).map_err(|e| match e {
        crate::Error::UnknownScene { name, known, .. } if builtin3d::by_name(&name).is_some() => {
            let hint = format!("; `{name}` is a 3D scene: scan it with `haptimap scan --scene {name}`");
            crate::Error::UnknownScene { name, known, hint }
        }
        e => e,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::CornerKind;
    use crate::map3d::SurfaceTruth;

    fn fixture(name: &str) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/scenes3d").join(name)
    }

    fn sorted(m: &TriMesh3) -> Vec<[f64; 3]> {
        let mut v: Vec<[f64; 3]> = m.vertices.iter().map(|p| [p.x, p.y, p.z]).collect();
        v.sort_by(|a, b| a.partial_cmp(b).unwrap());
        v
    }

    #[test]
    fn binary_and_ascii_stl_and_obj_of_one_cube_are_one_solid() {
        let meshes: Vec<TriMesh3> = ["cube-binary.stl", "cube-ascii.stl", "cube.obj", "cube-flipped.obj"]
            .iter()
            .map(|f| TriMesh3::load(&fixture(f)).unwrap_or_else(|e| panic!("{f}: {e}")))
            .collect();
        for m in &meshes {
            assert_eq!((m.vertices.len(), m.triangles.len()), (8, 12));
            // The binary file holds f32: 0.1 is 0.10000000149.
            assert!((m.signed_volume() - 1e-3).abs() < 1e-10, "{}", m.signed_volume());
            for (a, b) in sorted(m).iter().zip(sorted(&meshes[1])) {
                assert!((0..3).all(|k| (a[k] - b[k]).abs() < 1e-8), "{a:?} vs {b:?}");
            }
        }
        // As scene objects: the same creases (a box's 8 edges and 4 feet).
        for f in ["cube-binary.stl", "cube-ascii.stl", "cube.obj", "cube-flipped.obj"] {
            let text =
                std::fs::read_to_string(fixture("mesh-cube.json")).unwrap().replace("cube-binary.stl", f);
            let s = Scene3d::from_json(&text, "mesh-cube.json", &fixture("")).unwrap();
            let c = s.creases();
            assert_eq!(c.len(), 12, "{f}");
            assert_eq!(c.iter().filter(|c| c.kind == CornerKind::Concave).count(), 4);
            assert!(c.iter().all(|c| (c.dihedral_deg - 90.0).abs() < 1e-6));
            let t = s.truth();
            assert!((t.height(0.25, 0.0).unwrap() - 0.1).abs() < 1e-7);
            assert_eq!(t.height(0.35, 0.0), Some(0.0));
        }
    }

    #[test]
    fn broken_meshes_are_refused_with_the_reason() {
        for (f, reason) in [
            ("cube-open.obj", "is open"),
            ("two-cubes-crossing.obj", "self-intersecting"),
            ("truncated.stl", "654 bytes"),
        ] {
            let e = TriMesh3::load(&fixture(f)).unwrap_err();
            assert!(e.contains(reason) && e.contains(f), "{f}: {e}");
            let text =
                std::fs::read_to_string(fixture("mesh-cube.json")).unwrap().replace("cube-binary.stl", f);
            let e = Scene3d::from_json(&text, "mesh-cube.json", &fixture("")).unwrap_err().to_string();
            assert!(e.starts_with("mesh-cube.json: objects[0].shape.file: ") && e.contains(reason), "{e}");
        }
        // A binary STL whose floats are NaN.
        let mut b = vec![0u8; 84 + 50];
        b[80..84].copy_from_slice(&1u32.to_le_bytes());
        b[96..100].copy_from_slice(&f32::NAN.to_le_bytes());
        let soup = mesh::parse_stl(&b).unwrap();
        assert!(TriMesh3::from_soup(&soup).unwrap_err().contains("non-finite"));
    }

    /// A UV sphere of `n` × `n` quads (2n(n−1) triangles), outward.
    fn uv_sphere(n: usize, r: f64) -> Vec<[Point3; 3]> {
        let p = |i: usize, j: usize| {
            let (th, ph) = (
                std::f64::consts::PI * i as f64 / n as f64,
                std::f64::consts::TAU * (j % n) as f64 / n as f64,
            );
            Point3::new(r * th.sin() * ph.cos(), r * th.sin() * ph.sin(), 0.2 + r * th.cos())
        };
        let mut out = Vec::new();
        for i in 0..n {
            for j in 0..n {
                let (a, b, c, d) = (p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1));
                if i != 0 {
                    out.push([a, b, d]);
                }
                if i != n - 1 {
                    out.push([b, c, d]);
                }
            }
        }
        out
    }

    #[test]
    fn a_twenty_thousand_triangle_mesh_checks_in_well_under_a_second() {
        let soup = uv_sphere(101, 0.1);
        assert!(soup.len() >= 20_000, "{}", soup.len());
        let t0 = std::time::Instant::now();
        let m = TriMesh3::from_soup(&soup).unwrap();
        let took = t0.elapsed().as_secs_f64();
        eprintln!("{} triangles merged and validated in {:.3} s", m.triangles.len(), took);
        assert!(took < 0.5, "{took} s");
        let v = 4.0 / 3.0 * std::f64::consts::PI * 1e-3;
        assert!((m.signed_volume() - v).abs() < 0.01 * v);
    }

    #[test]
    fn every_shape_file_loads_and_makes_closed_solids() {
        let s = Scene3d::load(&fixture("tent.json")).unwrap();
        assert_eq!(s.objects.len(), 5);
        let solids = s.solids();
        assert_eq!(solids.len(), 6);
        assert_eq!(solids[0].name, "table");
        for sol in &solids {
            let m = TriMesh3 { vertices: sol.mesh.0.clone(), triangles: sol.mesh.1.clone() };
            m.validate().unwrap_or_else(|e| panic!("{}: {e}", sol.name));
            assert!(m.signed_volume() > 0.0, "{}", sol.name);
            // The drawing mesh and the parry shape are the same solid: every mesh vertex is on
            // the shape's surface (to the tessellation of the curved ones, exactly for others).
            for p in &m.vertices {
                let d = sol.shape.distance_to_point(&sol.pose, p, false);
                assert!(d < 1e-9, "{}: vertex {p} is {d} m off the shape", sol.name);
            }
        }
        // The table's slab: top at z = 0, 0.05 m thick.
        let aabb = solids[0].shape.compute_aabb(&solids[0].pose);
        assert!(aabb.maxs.z.abs() < 1e-15 && (aabb.mins.z + TABLE_THICKNESS).abs() < 1e-15);
        assert_eq!(s.scan_plan(0.02).ys.len(), 17);
        let t = s.truth();
        // The lying cylinder's top, the dome's top, the tent's ridge.
        assert!((t.height(0.4, 0.2).unwrap() - 0.08).abs() < 1e-9);
        assert!((t.height(0.4, -0.2).unwrap() - 0.06).abs() < 1e-9);
        assert!((t.height(0.55, 0.0).unwrap() - 0.0866).abs() < 1e-9);
    }

    #[test]
    fn default_scan_plans_of_the_builtins() {
        // stool3d: y from -0.1 + 2r to 0.1 - 2r, x 0.10 before and after.
        let p = builtin3d::stool3d().scan_plan(0.02);
        assert_eq!(p.ys.len(), 13);
        assert!((p.ys[0] + 0.06).abs() < 1e-12 && (p.ys[12] - 0.06).abs() < 1e-12);
        assert!(p.x_start.abs() < 1e-12 && (p.x_goal - 0.44).abs() < 1e-12);
        let p = builtin3d::dome3d().scan_plan_with_spacing(0.02, Some(0.02)).unwrap();
        assert_eq!(p.ys.len(), 3);
        assert!(p.ys.iter().zip([-0.02, 0.0, 0.02]).all(|(y, e)| (y - e).abs() < 1e-12), "{:?}", p.ys);
        assert!(builtin3d::dome3d().scan_plan_with_spacing(0.02, Some(0.0)).is_err());
    }

    #[test]
    fn resolve3d_finds_builtins_and_files() {
        assert_eq!(resolve3d("pyramid").unwrap().name, "pyramid");
        assert_eq!(resolve3d(fixture("tent.json").to_str().unwrap()).unwrap().name, "tent");
        let e = resolve3d("no-such-scene").unwrap_err().to_string();
        assert!(e.contains("stool3d, triangle3d, box3d, pyramid, dome3d"), "{e}");
    }
}
