//! The faces beside a corner ([`Side`]): which samples are on them ([`side`]), where their
//! planes meet ([`planes_meet`]), which of a convex corner's faces are those its wrap turned
//! between ([`wrap_faces`]), their consensus over an edge's corners ([`consensus`]), and whether
//! a face curves into its corner ([`turn_near`] on its 2D polyline, [`bend_3d`] on its normals).

use super::crease::{angle_deg, MIN_CREASE_ANGLE_DEG};
use crate::geometry::distance_to_polyline;
use crate::map3d::sweep::Contact3d;
use crate::map3d::wrap::Wrap;
use crate::map3d::Map3dParams;
use crate::math::{Point, Point3, Vector3};

/// A concave corner one of whose faces' 2D polylines turns more than this over its first
/// [`BEND_REACH`] \[deg\] is not put in the map: the face curves into the junction (a dome's
/// foot: ~19°; the cusp under a lying cylinder: ~28°), the ball cannot enter it, and the face
/// has no straight run to extend there. Its planes meet 2–4 mm out and 10–20° off
/// (docs/scan-3d.md: dome3d has no crease). A flat face's polyline is straight.
pub(super) const MAX_BEND_DEG: f64 = 8.0;
/// See [`MAX_BEND_DEG`] \[m\].
const BEND_REACH: f64 = 0.02;
/// A convex corner's face whose mean normal is more than this from the normal its wrap starts
/// (or ends) with is not the face the ball wrapped from (or to) \[deg\]: the ball met the edge
/// from another surface (a wall lower than the ball's radius, whose top edge it touches straight
/// from the table), and the face's samples are left out of the edge's dihedral. An edge's
/// corners' faces this far from their mean are left out of it too ([`consensus`]).
const SIDE_MATCH_DEG: f64 = 10.0;

/// The faces on both sides of a corner: sums of their samples' normals and points.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Side {
    /// Sum of the unit normals.
    pub normal_sum: Vector3,
    /// Sum of the contact points (as vectors) \[m\].
    pub point_sum: Vector3,
    /// How many samples.
    pub count: usize,
}

impl Side {
    fn add(&mut self, c: &Contact3d) {
        self.normal_sum += c.normal;
        self.point_sum += c.point.coords;
        self.count += 1;
    }

    fn merge(&mut self, o: &Side) {
        self.normal_sum += o.normal_sum;
        self.point_sum += o.point_sum;
        self.count += o.count;
    }

    /// The mean normal, unit, when there are samples.
    pub fn normal(&self) -> Option<Vector3> {
        (self.count > 0 && self.normal_sum.norm() > 0.0).then(|| self.normal_sum.normalize())
    }

    fn centroid(&self) -> Option<Point3> {
        (self.count > 0).then(|| Point3::from(self.point_sum / self.count as f64))
    }
}

/// The samples of a face beside a corner: those with times in (`lo`, `hi`), at least
/// `side_gap` from `at` and from the face's other corner `far` (the wrap of the edge there
/// would tilt the face: a 30 mm step's wall came out 11° off), with their 2D point within
/// `side_tolerance` of `face` (when given), over `side_reach` from the nearest of them.
pub(super) fn side(
    contacts: &[Contact3d],
    (lo, hi): (f64, f64),
    at: &Point3,
    far: Option<&Point3>,
    face: Option<&[Point]>,
    wedged: &[bool],
    p: &Map3dParams,
) -> Side {
    let mut out = Side::default();
    let from = contacts.partition_point(|c| c.t <= lo);
    let to = contacts.partition_point(|c| c.t < hi).max(from);
    let on: Vec<(&Contact3d, f64)> = contacts[from..to]
        .iter()
        .zip(&wedged[from..to])
        .filter(|(_, w)| !**w)
        .map(|(c, _)| (c, (c.point - at).norm()))
        .filter(|(c, dist)| {
            *dist >= p.side_gap
                && far.is_none_or(|f| (c.point - f).norm() >= p.side_gap)
                && face.is_none_or(|f| distance_to_polyline(f, &c.planar) <= p.side_tolerance)
        })
        .collect();
    if on.is_empty() && face.is_some() {
        // None on the face's 2D polyline: a wall met at a slant, whose 2D points lie off the
        // polyline the 2D mapper drew from corner to corner. The samples not wedged are its.
        return side(contacts, (lo, hi), at, far, None, wedged, p);
    }
    let nearest = on.iter().map(|x| x.1).fold(f64::INFINITY, f64::min);
    for (c, dist) in on {
        if dist <= nearest + p.side_reach {
            out.add(c);
        }
    }
    out
}

/// The point nearest `q` on the line where the planes of the faces `a` and `b` meet, when they
/// are not near parallel.
pub(super) fn planes_meet(a: &Side, b: &Side, q: &Point3) -> Option<Point3> {
    let (na, nb) = (a.normal()?, b.normal()?);
    let (pa, pb) = (a.centroid()?, b.centroid()?);
    let u = na.cross(&nb);
    if u.norm() < MIN_CREASE_ANGLE_DEG.to_radians().sin() {
        return None;
    }
    let (ha, hb) = (na.dot(&pa.coords), nb.dot(&pb.coords));
    let x0 = (nb.cross(&u) * ha + u.cross(&na) * hb) / u.norm_squared();
    let t = (q.coords - x0).dot(&u) / u.norm_squared();
    Some(Point3::from(x0 + u * t))
}

/// The faces `before` and `after` of a convex corner with wrap `w`, each kept only when its
/// normal is within [`SIDE_MATCH_DEG`] of the normal the wrap starts (ends) with, else no
/// samples: it is not the face the ball wrapped from (to).
pub(super) fn wrap_faces(c: &[Contact3d], w: &Wrap, before: Side, after: Side) -> (Side, Side) {
    let matching = |side: Side, end: &Vector3| match side.normal() {
        Some(n) if angle_deg(&n, end) > SIDE_MATCH_DEG => Side::default(),
        _ => side,
    };
    (matching(before, &c[w.first].normal), matching(after, &c[w.last].normal))
}

/// The faces of one side of an edge's corners, merged: all of them, then again without those
/// whose normal is more than [`SIDE_MATCH_DEG`] from the mean (a corner where the ball met
/// another surface: at the foot of the yawed house's gable edge it wrapped the house's
/// vertical corner, and one sweep in six put the gable edge 2.3° off).
pub(super) fn consensus<'a>(sides: impl Iterator<Item = &'a Side> + Clone) -> Side {
    let mut all = Side::default();
    for s in sides.clone() {
        all.merge(s);
    }
    let Some(mean) = all.normal() else { return all };
    let mut kept = Side::default();
    for s in sides.filter(|s| s.normal().is_some_and(|n| angle_deg(&n, &mean) <= SIDE_MATCH_DEG)) {
        kept.merge(s);
    }
    if kept.count > 0 {
        kept
    } else {
        all
    }
}

/// How far the 2D polyline of a face turns over its first [`BEND_REACH`] from the corner at its
/// start (`from_start`) or its end \[deg\]: the sum of the turns at its vertices there (0 on a
/// straight face; 20 mm / R on an arc of radius R).
pub(super) fn turn_near(face: &[Point], from_start: bool) -> f64 {
    let pts: Vec<Point> = if from_start { face.to_vec() } else { face.iter().rev().copied().collect() };
    let (mut run, mut turn) = (0.0, 0.0);
    for w in pts.windows(3) {
        run += (w[1] - w[0]).norm();
        if run > BEND_REACH {
            break;
        }
        let (u, v) = (w[1] - w[0], w[2] - w[1]);
        if u.norm() > 0.0 && v.norm() > 0.0 {
            turn += u.perp(&v).atan2(u.dot(&v)).abs();
        }
    }
    turn.to_degrees()
}

/// The 2D polyline of the face of `m` that ends (`end`) or starts at vertex `v`.
pub(super) fn face_at(m: &crate::map::ContourMap, v: usize, end: bool) -> Option<Vec<Point>> {
    let f = m.faces.iter().find(|f| if end { f.to == v } else { f.from == v })?;
    let to = f.to.min(m.polyline.len().checked_sub(1)?);
    Some(m.polyline[f.from.min(to)..=to].iter().map(|q| Point::new(q[0], q[1])).collect())
}

/// How far the 3D normals of the face samples of `range` turn over [`BEND_REACH`] from the
/// corner at `at` \[deg\]: between the nearest one and the farthest within the reach (0 on a
/// flat face, with force noise; 20 mm / R on a face curved with radius R).
pub(super) fn bend_3d(
    contacts: &[Contact3d],
    range: std::ops::Range<usize>,
    wedged: &[bool],
    at: &Point3,
) -> f64 {
    let near: Vec<(f64, &Contact3d)> = contacts[range.clone()]
        .iter()
        .zip(&wedged[range])
        .filter(|(_, w)| !**w)
        .map(|(c, _)| ((c.point - at).norm(), c))
        .filter(|(d, _)| *d <= BEND_REACH)
        .collect();
    let nearest = near.iter().min_by(|a, b| a.0.total_cmp(&b.0));
    let farthest = near.iter().max_by(|a, b| a.0.total_cmp(&b.0));
    match (nearest, farthest) {
        (Some(a), Some(b)) => angle_deg(&a.1.normal, &b.1.normal),
        _ => 0.0,
    }
}

#[cfg(test)]
mod consensus_of_sides {
    use super::*;

    /// Five corners see a wall with normal −x, a sixth another surface 30° off: the edge's face
    /// is the five's, exactly. Two sides 40° apart, each 20° from their mean, leave none within
    /// 10°: both are kept.
    #[test]
    fn a_side_off_the_others_is_left_out_of_the_edge() {
        let side = |n: Vector3| Side { normal_sum: n * 10.0, point_sum: Vector3::zeros(), count: 10 };
        let wall = -Vector3::x();
        let off = Vector3::new(-(30f64.to_radians().cos()), 30f64.to_radians().sin(), 0.0);
        let mut sides = vec![side(wall); 5];
        sides.push(side(off));
        let n = consensus(sides.iter()).normal().expect("a normal");
        assert!(angle_deg(&n, &wall) < 1e-9, "{n:?}");
        // Two sides 40° apart: each is 20° from their mean, beyond 10°: both kept.
        let two =
            [side(wall), side(Vector3::new(-(40f64.to_radians().cos()), 40f64.to_radians().sin(), 0.0))];
        assert_eq!(consensus(two.iter()).count, 20);
    }
}
