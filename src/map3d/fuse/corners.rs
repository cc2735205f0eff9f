//! A sweep's corners in 3D ([`Corner3`]), each candidate placed with its faces ([`Placing`],
//! step 3 of the fusion): a discontinuity of the 2D map, a wrap it has not, a wedge it has not;
//! and the feet the 2D mapper split in two merged back into one ([`merge_split_feet`]).

use super::crease::{crossing, wrap_axis, MIN_CREASE_ANGLE_DEG, OBLIQUE_REACH};
use super::faces::{bend_3d, face_at, planes_meet, side, turn_near, wrap_faces, Side, MAX_BEND_DEG};
use super::found::{Candidate, Found};
use super::wedge::Wedge;
use crate::map::model::round_deg;
use crate::map::{ContourMap, CornerKind};
use crate::map3d::sweep::Contact3d;
use crate::map3d::wrap::Wrap;
use crate::map3d::Map3dParams;
use crate::math::{Point3, Vector3};

/// A corner of a sweep, in 3D, with its faces.
#[derive(Clone, Copy, Debug)]
pub(super) struct Corner3 {
    /// Where it is \[m\].
    pub(super) position: Point3,
    /// Convex or concave.
    pub(super) kind: CornerKind,
    /// How far the sweep turns there \[deg\].
    pub(super) turn_deg: f64,
    /// In \[0, 1\].
    pub(super) confidence: f64,
    /// The face before it in time.
    pub(super) before: Side,
    /// The face after it in time.
    pub(super) after: Side,
    /// The axis its 3D wrap turned about (the edge's direction, unit), for a convex corner with
    /// one.
    pub(super) axis: Option<Vector3>,
}

impl Corner3 {
    /// The crease direction its faces give (n_before × n_after, unit), when they differ enough;
    /// else its wrap's axis. Neither when it crosses the sweep planes at an angle whose sine is
    /// under 1/[`OBLIQUE_REACH`]: such a crease (a block's vertical corner, say) is never crossed
    /// by a sweep, and neighbouring sweeps' corners on it are not one edge.
    pub(super) fn crease_direction(&self) -> Option<Vector3> {
        let faces = || {
            let (a, b) = (self.before.normal()?, self.after.normal()?);
            let u = a.cross(&b);
            (u.norm() > MIN_CREASE_ANGLE_DEG.to_radians().sin()).then(|| u.normalize())
        };
        faces().or(self.axis).filter(|u| u.y.abs() >= 1.0 / OBLIQUE_REACH)
    }
}

/// A candidate's place among its neighbours in time: its own span (`t0`, `t1`), the end of the
/// one before it (`lo`) and the start of the one after it (`hi`), and where those two are
/// (`prev`, `next`; each face's samples keep away from the corner at its other end).
struct Around<'a> {
    lo: f64,
    t0: f64,
    t1: f64,
    hi: f64,
    prev: Option<&'a Point3>,
    next: Option<&'a Point3>,
}

impl Around<'_> {
    /// The times of the samples its face before it may have.
    fn before(&self) -> (f64, f64) {
        (self.lo, self.t0)
    }

    /// The times of the samples its face after it may have.
    fn after(&self) -> (f64, f64) {
        (self.t1, self.hi)
    }
}

/// A sweep whose corners are being placed: its 2D map, its contacts (undented), which of them
/// are wedged, its 2D map's corners lifted into 3D, its y, and the mapper's settings.
pub(super) struct Placing<'a> {
    /// The sweep's 2D map.
    pub(super) m: &'a ContourMap,
    /// Its contacts, undented.
    pub(super) c: &'a [Contact3d],
    /// Which of them are of a wedged ball.
    pub(super) wedged: &'a [bool],
    /// The 2D map's discontinuities lifted into 3D.
    pub(super) lifted: &'a [Point3],
    /// The sweep's plane \[m\].
    pub(super) y: f64,
    /// The mapper's settings.
    pub(super) p: &'a Map3dParams,
}

impl Placing<'_> {
    /// Candidate `k` of `found` (in time order, each first at its `anchors`) as a corner with its
    /// faces, when it is one.
    pub(super) fn corner(&self, found: &[Candidate], anchors: &[Point3], k: usize) -> Option<Corner3> {
        let (t0, t1, what) = &found[k];
        let around = Around {
            lo: k.checked_sub(1).map_or(f64::NEG_INFINITY, |j| found[j].1),
            t0: *t0,
            t1: *t1,
            hi: found.get(k + 1).map_or(f64::INFINITY, |f| f.0),
            prev: k.checked_sub(1).map(|j| &anchors[j]),
            next: anchors.get(k + 1),
        };
        match what {
            Found::Planar(j, wrap) => self.planar(*j, wrap.as_ref(), &around),
            Found::Wrap(w) => self.wrap(w, &around),
            Found::Wedge(w) => self.wedge(w, anchors[k], &around),
        }
    }

    /// The corner of the 2D map's discontinuity `j` (with the span `wrap` of the 3D wraps that
    /// are it): a convex one where its edge crosses the plane, a concave one where its faces'
    /// planes meet. None when its wrap turns about an axis along the sweep planes, or when a face
    /// curves into a concave one.
    fn planar(&self, j: usize, wrap: Option<&Wrap>, around: &Around) -> Option<Corner3> {
        let (m, c, wedged, p) = (self.m, self.c, self.wedged, self.p);
        let axis = match wrap {
            // None: its wrap turns about an axis along the sweep planes.
            Some(w) => Some(wrap_axis(c, w)?),
            None => None,
        };
        let d = &m.discontinuities[j];
        let mut at = self.lifted[j];
        let face = |end: bool| face_at(m, d.vertex, end);
        let before = side(c, around.before(), &at, around.prev, face(true).as_deref(), wedged, p);
        let after = side(c, around.after(), &at, around.next, face(false).as_deref(), wedged, p);
        let (before, after) = match (wrap, &axis) {
            (Some(w), Some(a)) => {
                // The ball's contact point stays on the edge while it wraps it: the
                // wrap's middle is on the crease (the 2D corner, lifted, is not where an
                // oblique edge is: its faces' 2D lines are offset by r(1/|n_xz| − 1)).
                at = crossing(c, w, a, self.y);
                wrap_faces(c, w, before, after)
            }
            _ => (before, after),
        };
        if d.kind == CornerKind::Concave {
            let bend = |end: bool| face_at(m, d.vertex, end).map_or(0.0, |f| turn_near(&f, !end));
            if bend(true).max(bend(false)) > MAX_BEND_DEG {
                return None; // a face curving into the junction: nowhere to put it
            }
            if let Some(q) = planes_meet(&before, &after, &at) {
                at = q;
            }
        }
        Some(Corner3 {
            position: at,
            kind: d.kind,
            turn_deg: d.turn_deg,
            confidence: d.confidence,
            before,
            after,
            axis,
        })
    }

    /// The convex corner of a wrap the 2D map has not: where its edge crosses the plane. None
    /// when it turns about an axis along the sweep planes.
    fn wrap(&self, w: &Wrap, around: &Around) -> Option<Corner3> {
        let (c, wedged, p) = (self.c, self.wedged, self.p);
        // None: an edge along the sweep planes (a block's vertical corner).
        let axis = wrap_axis(c, w)?;
        let before = side(c, around.before(), &c[w.first].point, around.prev, None, wedged, p);
        let after = side(c, around.after(), &c[w.last].point, around.next, None, wedged, p);
        let (before, after) = wrap_faces(c, w, before, after);
        Some(Corner3 {
            position: crossing(c, w, &axis, self.y),
            kind: CornerKind::Convex,
            turn_deg: round_deg(w.turn.to_degrees()),
            confidence: round_deg((w.turn / (2.0 * p.map.min_turn)).min(1.0)),
            before,
            after,
            axis: Some(axis),
        })
    }

    /// The concave corner of a wedge (first at `at`) the 2D map has not: where its faces' planes
    /// meet. None when a face curves into it, or when its faces' planes do not meet.
    fn wedge(&self, w: &Wedge, at: Point3, around: &Around) -> Option<Corner3> {
        let (c, wedged, p) = (self.c, self.wedged, self.p);
        let (lo, hi) = (around.lo, around.hi);
        let (from, to) = (c.partition_point(|x| x.t <= lo), c.partition_point(|x| x.t < hi));
        let bend = bend_3d(c, from.min(w.first)..w.first, wedged, &at).max(bend_3d(
            c,
            w.last + 1..to.max(w.last + 1),
            wedged,
            &at,
        ));
        if bend > MAX_BEND_DEG {
            return None; // a face curving into the junction
        }
        let before = side(c, around.before(), &at, around.prev, None, wedged, p);
        let after = side(c, around.after(), &at, around.next, None, wedged, p);
        let q = planes_meet(&before, &after, &at)?;
        Some(Corner3 {
            position: q,
            kind: CornerKind::Concave,
            turn_deg: round_deg(w.turn.to_degrees()),
            confidence: round_deg((w.turn / (2.0 * p.map.min_turn)).min(1.0)),
            before,
            after,
            axis: None,
        })
    }
}

/// Two concave corners in a row with no face between them (the first's after-face and the
/// second's before-face empty: all the samples between are of the wedged ball) are one foot
/// the 2D mapper split in two, each turn part of it (a wall met at 30°: 19° and 71°). They
/// become one corner where the faces before the first and after the second meet, or none when
/// those do not meet.
pub(super) fn merge_split_feet(corners: Vec<Corner3>) -> Vec<Corner3> {
    let mut out: Vec<Corner3> = Vec::with_capacity(corners.len());
    for c in corners {
        if let Some(last) = out.last_mut() {
            let split = last.kind == CornerKind::Concave
                && c.kind == CornerKind::Concave
                && last.after.count == 0
                && c.before.count == 0;
            if split {
                let merged = planes_meet(&last.before, &c.after, &last.position).map(|at| Corner3 {
                    position: at,
                    turn_deg: round_deg(last.turn_deg + c.turn_deg),
                    confidence: last.confidence.max(c.confidence),
                    after: c.after,
                    ..*last
                });
                match merged {
                    Some(m) => *last = m,
                    None => {
                        out.pop();
                    }
                }
                continue;
            }
        }
        out.push(c);
    }
    out
}

#[cfg(test)]
mod split_feet {
    use super::*;

    fn side(n: Vector3, p: Point3, count: usize) -> Side {
        Side { normal_sum: n * count as f64, point_sum: p.coords * count as f64, count }
    }

    fn concave(at: Point3, turn_deg: f64, before: Side, after: Side) -> Corner3 {
        Corner3 {
            position: at,
            kind: CornerKind::Concave,
            turn_deg,
            confidence: 1.0,
            before,
            after,
            axis: None,
        }
    }

    /// A foot split in two (19° and 71°, nothing between) is one corner on the line where the
    /// table (z = 0) meets the wall x = 0.1: at its 2D position's nearest point, z = 0, x = 0.1.
    #[test]
    fn a_foot_split_in_two_is_one_corner_where_its_faces_meet() {
        let table = side(Vector3::z(), Point3::new(0.05, 0.0, 0.0), 50);
        let wall = side(-Vector3::x(), Point3::new(0.1, 0.0, 0.04), 50);
        let none = Side::default();
        let a = concave(Point3::new(0.09, 0.0, 0.001), 19.0, table, none);
        let b = concave(Point3::new(0.1, 0.004, 0.013), 71.0, none, wall);
        let merged = merge_split_feet(vec![a, b]);
        assert_eq!(merged.len(), 1, "{merged:?}");
        let m = &merged[0];
        assert!((m.position - Point3::new(0.1, 0.0, 0.0)).norm() < 1e-9, "{m:?}");
        assert_eq!(m.turn_deg, 90.0);
        // Corners with faces between them stay two; so do a convex and a concave one.
        let c = concave(Point3::new(0.1, 0.0, 0.0), 90.0, table, wall);
        assert_eq!(merge_split_feet(vec![c, c]).len(), 2);
        let mut v = concave(Point3::new(0.1, 0.0, 0.0), 90.0, table, none);
        v.kind = CornerKind::Convex;
        assert_eq!(merge_split_feet(vec![v, b]).len(), 2);
    }
}
