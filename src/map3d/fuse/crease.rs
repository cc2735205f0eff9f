//! The crease an edge is: the angle between two normals, when two of them make a crease
//! direction steep enough to the sweep planes to be linked, the axis a wrap turns about (the
//! edge's direction), and where that edge crosses a sweep's plane.

use crate::map3d::sweep::Contact3d;
use crate::map3d::wrap::Wrap;
use crate::math::{Point3, Vector3};

/// Corners of neighbouring sweeps are linked along a known direction up to this many spacings
/// apart (an edge down to about 10° from the sweeps).
pub(super) const OBLIQUE_REACH: f64 = 6.0;
/// Two face normals closer than this do not make a crease direction (nor a line where the
/// planes meet) \[deg\].
pub(super) const MIN_CREASE_ANGLE_DEG: f64 = 5.0;

/// The angle between two vectors \[deg\].
pub(super) fn angle_deg(a: &Vector3, b: &Vector3) -> f64 {
    a.cross(b).norm().atan2(a.dot(b)).to_degrees()
}

/// The axis wrap `w` turns about (unit), when its normals differ enough and it crosses the
/// sweep planes at an angle whose sine is at least 1/[`OBLIQUE_REACH`] (an edge nearer the
/// planes, a block's vertical corner say, is never crossed by a sweep, and its neighbouring
/// sweeps' wraps are not one edge).
pub(super) fn wrap_axis(c: &[Contact3d], w: &Wrap) -> Option<Vector3> {
    let u = c[w.first].normal.cross(&c[w.last].normal);
    (u.norm() > MIN_CREASE_ANGLE_DEG.to_radians().sin())
        .then(|| u.normalize())
        .filter(|a| a.y.abs() >= 1.0 / OBLIQUE_REACH)
}

/// Where the edge a wrap `w` is on crosses the sweep plane at `y`: along the turn's `axis`
/// ([`wrap_axis`], the edge's direction) from the wrap's middle contact, which lies on the
/// edge but, on an oblique edge, beside the plane (the contact slides along the edge while the
/// ball wraps it) — but no farther than the wrap's contacts reach along the axis: the edge is
/// known to be there, and may end before the plane. (It fell back to the middle whenever the
/// plane lay beyond the wrap's whole extent: an edge at 20° to the sweeps, crossed by three of
/// them, came out between points 10 mm beside their planes, covering 30% of the crease.)
pub(super) fn crossing(c: &[Contact3d], w: &Wrap, axis: &Vector3, y: f64) -> Point3 {
    let mid = c[w.middle].point;
    let along = |k: usize| axis.dot(&(c[k].point - mid));
    let (a, b) = (along(w.first), along(w.last));
    mid + axis * ((y - mid.y) / axis.y).clamp(a.min(b), a.max(b))
}

#[cfg(test)]
mod crossing_plane {
    use super::*;
    use crate::map3d::wrap::wrap_over;
    use crate::math::Point;

    /// A ball wrapping an edge at 20° to the sweep (direction a = (cos 20°, sin 20°, 0), through
    /// e0), its contact sliding 10 mm along it while the normal turns 90° about it. Where the
    /// sweep plane is within the contacts' reach along a, the corner is where the edge crosses
    /// it, exactly; beyond, the felt end of the edge (no farther than it was touched).
    #[test]
    fn a_wrap_corner_is_where_its_edge_crosses_the_plane_as_far_as_it_was_felt() {
        let a = Vector3::new(20f64.to_radians().cos(), 20f64.to_radians().sin(), 0.0);
        let e0 = Point3::new(0.1, 0.04, 0.08);
        let side = a.cross(&Vector3::z());
        let c: Vec<Contact3d> = (0..=90)
            .map(|k| {
                let phi = (k as f64).to_radians();
                Contact3d {
                    t: k as f64,
                    point: e0 + a * (0.01 * k as f64 / 90.0),
                    normal: Vector3::z() * phi.cos() + side * phi.sin(),
                    force: 10.0,
                    planar: Point::new(0.0, 0.0),
                }
            })
            .collect();
        let w = wrap_over(&c, 0, c.len() - 1);
        let axis = wrap_axis(&c, &w).unwrap();
        assert!((axis.cross(&a)).norm() < 1e-12);
        // The plane 2 mm along the edge from its start, within the wrap's reach.
        let y = e0.y + a.y * 0.002;
        let at = crossing(&c, &w, &axis, y);
        assert!((at - (e0 + a * 0.002)).norm() < 1e-12, "{at:?}");
        // 30 mm along: beyond the 10 mm felt; the felt end, 10 mm along.
        let at = crossing(&c, &w, &axis, e0.y + a.y * 0.03);
        assert!((at - (e0 + a * 0.01)).norm() < 1e-12, "{at:?}");
        let at = crossing(&c, &w, &axis, e0.y - a.y * 0.03);
        assert!((at - e0).norm() < 1e-12, "{at:?}");
    }
}
