//! The roller's contact with a convex shape or a triangle: parry's GJK/EPA contact of the
//! cylinder, its force put at the middle of a line contact.

use super::force::Contact3;
use crate::math::Point3;
use crate::robot::ROLLER_WIDTH;
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::math::Isometry;
use parry3d_f64::shape::{Cylinder, Shape};

/// The contact of the roller (axis centre `centre`, radius `r`, world) with a convex shape at
/// `pose`; `extent` bounds the solid (for where a line contact's force acts).
pub(super) fn roller_convex(
    index: usize,
    pose: &Isometry<f64>,
    shape: &dyn Shape,
    centre: &Point3,
    r: f64,
    extent: &Aabb,
) -> Option<Contact3> {
    let cylinder = Cylinder::new(ROLLER_WIDTH / 2.0, r); // parry's axis is local y: the world's
    let tool_pose = Isometry::translation(centre.x, centre.y, centre.z);
    let c = parry3d_f64::query::contact(pose, shape, &tool_pose, &cylinder, 0.0).ok()??;
    if c.dist >= 0.0 {
        return None;
    }
    let normal = c.normal1.into_inner();
    let mut at = c.point2;
    if normal.y.abs() < 1e-6 {
        // A line contact along the roller's generator: the force acts at the middle of the part
        // of the roller's width the solid spans.
        let (lo, hi) = (centre.y - ROLLER_WIDTH / 2.0, centre.y + ROLLER_WIDTH / 2.0);
        let (lo, hi) = (lo.max(extent.mins.y), hi.min(extent.maxs.y));
        if lo <= hi {
            at.y = (lo + hi) / 2.0;
        }
    }
    Some(Contact3 { solid: index, point: c.point1, normal, depth: -c.dist, at })
}
