//! The built-in 3D scenes: the paper's three objects made solids (`stool3d`, `triangle3d`,
//! `box3d`), placed as their 2D counterparts (left end at x = 0.10 m, centred on y = 0, 0.20 m
//! deep), and two made for 3D: `pyramid` (creases oblique to every sweep) and `dome3d` (a
//! curved surface).

use super::{Object3d, Scene3d, Shape3d, Table3d};
use crate::math::{Point3, Vector3};
use crate::scene::builtin::OBJECT_X;
use crate::scene::Material;

/// Names of the built-in 3D scenes.
pub const NAMES: [&str; 5] = ["stool3d", "triangle3d", "box3d", "pyramid", "dome3d"];

/// Depth (along y) of the prisms and boxes made of the paper's objects \[m\].
pub const DEPTH: f64 = 0.20;

/// The built-in 3D scene `name`, if it is one.
pub fn by_name(name: &str) -> Option<Scene3d> {
    match name {
        "stool3d" => Some(stool3d()),
        "triangle3d" => Some(triangle3d()),
        "box3d" => Some(box3d()),
        "pyramid" => Some(pyramid()),
        "dome3d" => Some(dome3d()),
        _ => None,
    }
}

/// All built-in 3D scenes, in [`NAMES`] order.
pub fn all() -> Vec<Scene3d> {
    vec![stool3d(), triangle3d(), box3d(), pyramid(), dome3d()]
}

/// The table of the built-ins: x from −0.30 to 1.00 m (as in 2D), y from −0.30 to 0.30 m.
fn table() -> Table3d {
    Table3d { x_min: -0.30, x_max: 1.00, y_min: -0.30, y_max: 0.30, material: Material::WOOD }
}

fn scene(name: &str, description: &str, shape: Shape3d, material: Material) -> Scene3d {
    Scene3d {
        name: name.into(),
        description: description.into(),
        table: table(),
        objects: vec![Object3d { name: name.into(), shape, material }],
        scan: None,
    }
}

/// The wooden stool as a box 0.24 × 0.20 × 0.11 m, x from 0.10 to 0.34 m.
pub fn stool3d() -> Scene3d {
    scene(
        "stool3d",
        "wooden stool as a box, 0.24 m long x 0.20 m deep x 0.11 m high, hard wood (90° edges)",
        Shape3d::Box {
            center: Point3::new(OBJECT_X + 0.12, 0.0, 0.055),
            size: Vector3::new(0.24, DEPTH, 0.11),
            yaw_deg: 0.0,
        },
        Material::WOOD,
    )
}

/// The triangular box: the 2D `triangle` profile (equilateral, side 0.10 m) as a prism 0.20 m
/// deep, box board.
pub fn triangle3d() -> Scene3d {
    let h = 0.10 * 3f64.sqrt() / 2.0;
    scene(
        "triangle3d",
        "triangular box as a prism, equilateral side 0.10 m, 0.20 m deep, rigid box board (dihedral: ridge 60°, feet 120°)",
        Shape3d::Prism {
            profile: vec![[OBJECT_X, 0.0], [OBJECT_X + 0.10, 0.0], [OBJECT_X + 0.05, h]],
            y_min: -0.5 * DEPTH,
            y_max: 0.5 * DEPTH,
        },
        Material::BOXBOARD,
    )
}

/// The rectangular cardboard box: 0.18 × 0.20 × 0.32 m, x from 0.10 to 0.28 m.
pub fn box3d() -> Scene3d {
    scene(
        "box3d",
        "rectangular cardboard box, 0.18 m long x 0.20 m deep x 0.32 m high, soft (90° edges)",
        Shape3d::Box {
            center: Point3::new(OBJECT_X + 0.09, 0.0, 0.16),
            size: Vector3::new(0.18, DEPTH, 0.32),
            yaw_deg: 0.0,
        },
        Material::CARDBOARD,
    )
}

/// Half the pyramid's base side \[m\].
const PYRAMID_HALF_BASE: f64 = 0.08;
/// The pyramid's height \[m\].
const PYRAMID_HEIGHT: f64 = 0.08;

/// A square pyramid, base 0.16 m, height 0.08 m (faces at 45°), yawed 45° so that its base
/// corners point along ±x and ±y: every crease oblique to the sweeps. Its back corner at
/// x = 0.10 m.
pub fn pyramid() -> Scene3d {
    let diag = PYRAMID_HALF_BASE * 2f64.sqrt();
    let cx = OBJECT_X + diag;
    let points = vec![
        Point3::new(cx - diag, 0.0, 0.0),
        Point3::new(cx, -diag, 0.0),
        Point3::new(cx + diag, 0.0, 0.0),
        Point3::new(cx, diag, 0.0),
        Point3::new(cx, 0.0, PYRAMID_HEIGHT),
    ];
    scene(
        "pyramid",
        "square pyramid, base 0.16 m, height 0.08 m, yawed 45°, wood (ridges 120°, feet 135°, oblique to every sweep)",
        Shape3d::Convex { points },
        Material::WOOD,
    )
}

/// A wooden hemisphere: a sphere of radius 0.06 m centred on the table top (x = 0.16 m), which
/// cuts it at its equator.
pub fn dome3d() -> Scene3d {
    scene(
        "dome3d",
        "wooden dome, a sphere r 0.06 m cut by the table at its equator (smooth: no crease but its 90° foot)",
        Shape3d::Sphere { center: Point3::new(OBJECT_X + 0.06, 0.0, 0.0), radius: 0.06 },
        Material::WOOD,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtins_are_valid_and_named() {
        let all = all();
        assert_eq!(all.len(), NAMES.len());
        for (s, n) in all.iter().zip(NAMES) {
            assert_eq!(s.name, n);
            super::super::file::validate(s, "built-in").unwrap();
            assert_eq!(by_name(n).as_ref(), Some(s));
        }
        assert!(by_name("stool").is_none());
    }

    #[test]
    fn the_paper_objects_sit_where_the_2d_ones_do() {
        let b = |s: Scene3d| s.objects_bounds().unwrap();
        let (lo, hi) = b(stool3d());
        assert!((lo.x - 0.10).abs() < 1e-12 && (hi.x - 0.34).abs() < 1e-12 && (hi.z - 0.11).abs() < 1e-12);
        let (lo, hi) = b(box3d());
        assert!((lo.x - 0.10).abs() < 1e-12 && (hi.x - 0.28).abs() < 1e-12 && (hi.z - 0.32).abs() < 1e-12);
        let (lo, hi) = b(triangle3d());
        assert!((lo.x - 0.10).abs() < 1e-12 && (hi.x - 0.20).abs() < 1e-12 && (hi.y - 0.10).abs() < 1e-12);
        let (lo, _) = b(pyramid());
        assert!((lo.x - 0.10).abs() < 1e-12 && lo.z.abs() < 1e-12);
    }
}
