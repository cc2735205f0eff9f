//! The ground-truth surface of a scene as a left-to-right run follows it, and its corners.
//!
//! The profile is the boundary of the union of the scene's solids, walked with the solid on the
//! right (the way a roller travels over the top of things from left to right), from the start
//! point on the table to the goal. It handles objects on the table, cliffs, overhangs and
//! polygons that touch or overlap: each solid edge is split where other solids meet it, pieces
//! whose outer side lies inside another solid are dropped, and the rest are chained.

use super::Scene;
use crate::geometry::distance_to_segment;
use crate::geometry::SegmentGrid;
use crate::map::CornerKind;
use crate::math::{Point, Vector};
use parry2d_f64::utils::segments_intersection2d;
use serde::{Deserialize, Serialize};

/// A corner of a surface.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Corner {
    /// Where it is (x, z) \[m\].
    pub position: Point,
    /// Convex or concave.
    pub kind: CornerKind,
    /// Signed change of the direction of travel \[rad\]: > 0 counter-clockwise (concave for a
    /// left-to-right run), < 0 clockwise (convex).
    pub turn: f64,
}

impl Corner {
    /// The angle of the wedge of solid at the corner, 180° + signed turn \[rad\]: 90° at a box's
    /// top edge, 60° at an equilateral triangle's apex, 270° where a box meets the table.
    pub fn interior(&self) -> f64 {
        std::f64::consts::PI + self.turn
    }
}

/// A surface as a polyline walked with the solid on the right.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Profile {
    /// Vertices (x, z) \[m\]; consecutive collinear vertices are merged.
    pub points: Vec<Point>,
}

const EPS: f64 = 1e-9;

impl Profile {
    /// The traversed surface of `scene` from its start to its goal (hand-held objects at rest).
    pub fn of_scene(scene: &Scene) -> Profile {
        let solids: Vec<Vec<Point>> = scene.solids().into_iter().map(|s| s.polygon).collect();
        let pieces = boundary_pieces(&solids);
        let start = Point::new(scene.start_x, 0.0);
        Profile { points: merge_collinear(walk(&pieces, start, scene.goal_x)) }
    }

    /// Corners whose turn magnitude is at least `min_turn` \[rad\], in order.
    pub fn corners(&self, min_turn: f64) -> Vec<Corner> {
        let p = &self.points;
        let mut out = Vec::new();
        for i in 1..p.len().saturating_sub(1) {
            let d0 = p[i] - p[i - 1];
            let d1 = p[i + 1] - p[i];
            let turn = d0.perp(&d1).atan2(d0.dot(&d1));
            if turn.abs() >= min_turn {
                let kind = if turn > 0.0 { CornerKind::Concave } else { CornerKind::Convex };
                out.push(Corner { position: p[i], kind, turn });
            }
        }
        out
    }

    /// Length of the polyline \[m\].
    pub fn length(&self) -> f64 {
        self.points.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
    }
}

/// A directed piece of the union's boundary, oriented with the solid on its right.
#[derive(Clone, Copy, Debug)]
struct Piece {
    a: Point,
    b: Point,
}

/// Splits every solid edge where other solids meet it and keeps the pieces on the union's boundary.
///
/// A grid over each solid's edges ([`SegmentGrid`]) finds the edges of other solids near an edge
/// and answers whether a point is inside a solid, so that solids of many vertices cost O(n), not
/// O(n²); the cuts and the inside test are computed as a scan of every edge would.
fn boundary_pieces(solids: &[Vec<Point>]) -> Vec<Piece> {
    let edges_of = |poly: &Vec<Point>| -> Vec<(Point, Point)> {
        (0..poly.len()).map(|l| (poly[l], poly[(l + 1) % poly.len()])).collect()
    };
    let grids: Vec<SegmentGrid> = solids.iter().map(|p| SegmentGrid::new(edges_of(p))).collect();
    let boxes: Vec<(Point, Point)> = solids
        .iter()
        .map(|p| {
            let lo = p.iter().fold(Point::new(f64::INFINITY, f64::INFINITY), |m, q| m.inf(q));
            let hi = p.iter().fold(Point::new(f64::NEG_INFINITY, f64::NEG_INFINITY), |m, q| m.sup(q));
            (lo, hi)
        })
        .collect();
    let inside = |j: usize, q: &Point| {
        let (lo, hi) = boxes[j];
        q.x >= lo.x && q.x <= hi.x && q.y >= lo.y && q.y <= hi.y && grids[j].contains(q)
    };
    let mut seen = Vec::new();
    let mut near = Vec::new();
    let mut pieces = Vec::new();
    for (i, poly) in solids.iter().enumerate() {
        let n = poly.len();
        for k in 0..n {
            let (a, b) = (poly[k], poly[(k + 1) % n]);
            let ab = b - a;
            let len = ab.norm();
            if len < EPS {
                continue;
            }
            let dir = ab / len;
            let mut cuts = vec![0.0, 1.0];
            let (lo, hi) = (a.inf(&b) - Vector::repeat(EPS), a.sup(&b) + Vector::repeat(EPS));
            for (j, grid) in grids.iter().enumerate() {
                if j == i {
                    continue;
                }
                near.clear();
                grid.for_each_near(lo, hi, &mut seen, |l| near.push(l));
                for &l in &near {
                    let (c, d) = grid.segments()[l];
                    // Vertices of the other solid lying on this edge (covers collinear overlaps).
                    for v in [c, d] {
                        let u = (v - a).dot(&ab) / (len * len);
                        if u > 0.0 && u < 1.0 && (v - a).perp(&dir).abs() < EPS {
                            cuts.push(u);
                        }
                    }
                    if segments_intersection2d(&a, &b, &c, &d, EPS).is_some() {
                        let denom = ab.perp(&(d - c));
                        if denom.abs() > EPS * EPS {
                            let u = (c - a).perp(&(d - c)) / denom;
                            if u > 0.0 && u < 1.0 {
                                cuts.push(u);
                            }
                        }
                    }
                }
            }
            cuts.sort_by(f64::total_cmp);
            cuts.dedup_by(|x, y| (*x - *y).abs() * len < EPS);
            let outward = Vector::new(dir.y, -dir.x);
            for w in cuts.windows(2) {
                let (p, q) = (a + ab * w[0], a + ab * w[1]);
                if (q - p).norm() < EPS {
                    continue;
                }
                let probe = Point::from((p.coords + q.coords) * 0.5) + outward * 1e-7;
                let covered = (0..solids.len()).any(|j| j != i && inside(j, &probe));
                if !covered {
                    // Counter-clockwise edges have the solid on the left; reverse them.
                    pieces.push(Piece { a: q, b: p });
                }
            }
        }
    }
    pieces
}

/// Chains pieces from the one through `start` until the walk passes `goal_x`.
fn walk(pieces: &[Piece], start: Point, goal_x: f64) -> Vec<Point> {
    let Some(first) =
        pieces.iter().position(|p| distance_to_segment(&p.a, &p.b, &start) < 1e-7 && p.b.x > p.a.x)
    else {
        return vec![];
    };
    let mut out = vec![start];
    let mut used = vec![false; pieces.len()];
    // The pieces by the x of their start, to find the ones starting where a piece ends.
    let mut by_x: Vec<(f64, usize)> = pieces.iter().enumerate().map(|(k, q)| (q.a.x, k)).collect();
    by_x.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut candidates = Vec::new();
    let mut cur = first;
    for _ in 0..pieces.len() {
        used[cur] = true;
        let p = pieces[cur];
        if p.b.x >= goal_x && p.a.x < goal_x && p.b.x != p.a.x {
            let u = (goal_x - p.a.x) / (p.b.x - p.a.x);
            out.push(p.a + (p.b - p.a) * u);
            return out;
        }
        out.push(p.b);
        // The next piece starts where this one ends; at a pinch point keep the solid under the
        // right hand: take the rightmost turn.
        let din = (p.b - p.a).normalize();
        let from = by_x.partition_point(|(x, _)| *x < p.b.x - 1e-7);
        candidates.clear();
        candidates.extend(by_x[from..].iter().take_while(|(x, _)| *x <= p.b.x + 1e-7).map(|(_, k)| *k));
        candidates.sort_unstable();
        let next = candidates
            .iter()
            .map(|&k| (k, &pieces[k]))
            .filter(|(k, q)| !used[*k] && (q.a - p.b).norm() < 1e-7)
            .min_by(|(_, q1), (_, q2)| {
                let t1 = turn(din, q1.b - q1.a);
                let t2 = turn(din, q2.b - q2.a);
                t1.total_cmp(&t2)
            });
        match next {
            Some((k, _)) => cur = k,
            None => break,
        }
    }
    out
}

fn turn(din: Vector, dout: Vector) -> f64 {
    din.perp(&dout).atan2(din.dot(&dout))
}

fn merge_collinear(points: Vec<Point>) -> Vec<Point> {
    let mut out: Vec<Point> = Vec::with_capacity(points.len());
    for p in points {
        if let Some(last) = out.last() {
            if (p - last).norm() < 1e-9 {
                continue;
            }
        }
        if out.len() >= 2 {
            let a = out[out.len() - 2];
            let b = out[out.len() - 1];
            let (d0, d1) = (b - a, p - b);
            if d0.perp(&d1).abs() < 1e-12 * d0.norm() * d1.norm() && d0.dot(&d1) > 0.0 {
                out.pop();
            }
        }
        out.push(p);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::builtin;

    fn deg(r: f64) -> f64 {
        r.to_degrees()
    }

    #[test]
    fn stool_profile_is_table_up_over_down_table() {
        let s = builtin::stool();
        let p = s.profile();
        let want = [(0.0, 0.0), (0.10, 0.0), (0.10, 0.11), (0.34, 0.11), (0.34, 0.0), (0.44, 0.0)];
        assert_eq!(p.points.len(), want.len(), "{:?}", p.points);
        for (q, w) in p.points.iter().zip(want) {
            assert!((q.x - w.0).abs() < 1e-12 && (q.y - w.1).abs() < 1e-12, "{q:?} vs {w:?}");
        }
        let c = s.corners();
        let kinds: Vec<_> = c.iter().map(|c| c.kind).collect();
        use CornerKind::*;
        assert_eq!(kinds, [Concave, Convex, Convex, Concave]);
        for c in &c {
            assert!((deg(c.turn.abs()) - 90.0).abs() < 1e-9);
        }
        assert!((deg(c[0].interior()) - 270.0).abs() < 1e-9);
        assert!((deg(c[1].interior()) - 90.0).abs() < 1e-9);
    }

    #[test]
    fn triangle_turns_are_60_120_60() {
        let c = builtin::triangle().corners();
        let turns: Vec<f64> = c.iter().map(|c| deg(c.turn)).collect();
        assert_eq!(turns.len(), 3);
        assert!((turns[0] - 60.0).abs() < 1e-9);
        assert!((turns[1] + 120.0).abs() < 1e-9);
        assert!((turns[2] - 60.0).abs() < 1e-9);
        // Apex at (0.15, 0.05·√3).
        assert!((c[1].position.x - 0.15).abs() < 1e-12);
        assert!((c[1].position.y - 0.05 * 3f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn cliff_profile_drops_to_the_floor() {
        let mut s = builtin::stool();
        s.objects.clear();
        s.table.x_max = 0.3;
        s.table.cliff_depth = Some(0.1);
        s.goal_x = 0.5;
        let p = s.profile();
        let want = [(0.0, 0.0), (0.3, 0.0), (0.3, -0.1), (0.5, -0.1)];
        assert_eq!(p.points.len(), 4, "{:?}", p.points);
        for (q, w) in p.points.iter().zip(want) {
            assert!((q.x - w.0).abs() < 1e-12 && (q.y - w.1).abs() < 1e-12, "{q:?} vs {w:?}");
        }
        let c = p.corners(0.01);
        assert_eq!(c.len(), 2);
        assert_eq!(c[0].kind, CornerKind::Convex);
        assert_eq!(c[1].kind, CornerKind::Concave);
    }

    #[test]
    fn overhang_is_walked_underneath() {
        // A mushroom: a stem 0.02 wide under a cap 0.10 wide, as one non-convex polygon.
        let mut s = builtin::stool();
        s.objects[0].polygon = vec![
            Point::new(0.14, 0.0),
            Point::new(0.16, 0.0),
            Point::new(0.16, 0.05),
            Point::new(0.20, 0.05),
            Point::new(0.20, 0.08),
            Point::new(0.10, 0.08),
            Point::new(0.10, 0.05),
            Point::new(0.14, 0.05),
        ];
        s.goal_x = 0.3;
        let p = s.profile();
        // Up the stem's left side under the cap, then around the cap.
        let xs: Vec<(f64, f64)> = p.points.iter().map(|q| (q.x, q.y)).collect();
        assert_eq!(
            xs,
            vec![
                (0.0, 0.0),
                (0.14, 0.0),
                (0.14, 0.05),
                (0.10, 0.05),
                (0.10, 0.08),
                (0.20, 0.08),
                (0.20, 0.05),
                (0.16, 0.05),
                (0.16, 0.0),
                (0.3, 0.0)
            ]
        );
    }
}
