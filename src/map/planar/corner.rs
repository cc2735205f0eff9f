//! Corners from events: the kind from the sign of the turn between the fitted directions of the
//! faces on both sides, the turn from those directions (not from the raw normal, which
//! under-reads convex turns because the force is filtered and the roller leaves the edge early),
//! the position — for a concave corner where its two faces meet when extrapolated (the roller
//! never touches it), for a convex one at the median of the contact points that stayed put while
//! the roller wrapped it — and a confidence.

use super::accumulate::EventAcc;
use super::face::{median, End, Geom, Model};
use super::MapParams;
use crate::geometry::Line;
use crate::map::model::CornerKind;
use crate::math::{Point, Vector};

/// Two face ends closer to parallel than this do not meet \[deg\].
const MIN_MEET_ANGLE_DEG: f64 = 5.0;
/// Face ends that meet farther than this from the event's guess do not make its corner \[m\].
const MAX_MEET_DISTANCE: f64 = 0.05;

/// A corner decided from an event and its two faces.
#[derive(Clone, Copy, Debug)]
pub(super) struct Corner {
    pub(super) position: Point,
    pub(super) kind: CornerKind,
    /// Signed turn in the frame of a left-to-right run (> 0 concave).
    pub(super) turn: f64,
    pub(super) confidence: f64,
    pub(super) t: f64,
}

/// The signed angle from direction `a` to direction `b` \[rad\], counter-clockwise positive.
pub(super) fn signed_turn(a: Vector, b: Vector) -> f64 {
    a.perp(&b).atan2(a.dot(&b))
}

/// Where the ends `a` (of the face before) and `b` (of the face after) meet, extrapolating
/// lines and circles; `None` when they do not meet near the corner.
fn meet(a: &End, b: &End, near: Point) -> Option<Point> {
    let pick =
        |pts: Vec<Point>| pts.into_iter().min_by(|p, q| (p - near).norm().total_cmp(&(q - near).norm()));
    let min_angle = MIN_MEET_ANGLE_DEG.to_radians();
    match (a.model, b.model) {
        (Model::Line(la), Model::Line(lb)) => la.intersect(&lb, min_angle),
        (Model::Line(l), Model::Circle(c)) | (Model::Circle(c), Model::Line(l)) => pick(c.cross_line(&l)),
        (Model::Circle(_), Model::Circle(_)) => {
            let la = Line { point: a.at, dir: a.dir, rms: 0.0, spread: 0.0 };
            let lb = Line { point: b.at, dir: b.dir, rms: 0.0, spread: 0.0 };
            la.intersect(&lb, min_angle)
        }
    }
    .filter(|q| (q - near).norm() < MAX_MEET_DISTANCE)
}

/// The corner of event `e` between the faces `before` and `after`, for a run with the surface on
/// the side `sigma` (1: to the right of the travel, −1: to the left).
pub(super) fn corner(e: &EventAcc, before: &Geom, after: &Geom, sigma: f64, p: &MapParams) -> Corner {
    let (a, b) = (before.end.expect("kept events have ends"), after.start.expect("and starts"));
    let mut turn = signed_turn(a.dir, b.dir);
    let kind = if sigma * turn < 0.0 { CornerKind::Convex } else { CornerKind::Concave };
    let position = match kind {
        CornerKind::Concave => {
            let guess = Point::from((a.at.coords + b.at.coords) * 0.5);
            match meet(&a, &b, guess) {
                Some(q) => {
                    turn = signed_turn(a.dir_at(&q), b.dir_at(&q));
                    q
                }
                None => median(&e.points),
            }
        }
        CornerKind::Convex => median(&e.points),
    };
    let votes = (e.convex_votes + e.concave_votes).max(1);
    let agree = if kind == CornerKind::Convex { e.convex_votes } else { e.concave_votes };
    let strength = (turn.abs() / (2.0 * p.min_turn)).min(1.0);
    Corner {
        position,
        kind,
        turn: sigma * turn,
        confidence: strength * agree as f64 / votes as f64,
        t: 0.5 * (e.first.t + e.last.t),
    }
}
