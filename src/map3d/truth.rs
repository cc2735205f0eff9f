//! What the evaluation needs to know of a scene's true surface (implemented by
//! [`crate::scene3d::Scene3d`]; tests implement it for shapes of their own).

use crate::map::CornerKind;
use crate::math::Point3;

/// A crease of the true surface: a straight segment where two faces meet.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrueCrease {
    /// Convex or concave, seen from outside (from the tool's side).
    pub kind: CornerKind,
    /// One end \[m\].
    pub a: Point3,
    /// The other end \[m\].
    pub b: Point3,
    /// 180° minus the angle between the two faces' outward normals \[deg\] (a box edge: 90°).
    pub dihedral_deg: f64,
}

/// The true surface of a scene: the union of its solids' boundaries (table top included).
pub trait SurfaceTruth {
    /// Distance from `p` to the true surface \[m\].
    fn distance(&self, p: &Point3) -> f64;
    /// Height of the surface seen from above at (x, y) \[m\]: 0 on the bare table, `None` off it.
    fn height(&self, x: f64, y: f64) -> Option<f64>;
    /// Every crease of the surface, the object–table junctions included.
    fn creases(&self) -> Vec<TrueCrease>;
}
