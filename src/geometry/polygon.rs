//! Simple polygons: whether a polygon crosses itself, in O(n) for vertices spread along its
//! outline (a grid over its edges, [`super::SegmentGrid`]), with exact orientation tests — no
//! tolerance that would call a fine circle's neighbouring edges crossing.

use super::grid::SegmentGrid;
pub use super::polyline::crossing;
use crate::math::Point;

/// How a polygon fails to be simple.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NotSimple {
    /// Edges `i` and `j` cross or touch.
    Cross(usize, usize),
    /// Neighbouring edges `i` and `j` fold back onto each other.
    Overlap(usize, usize),
}

/// The sign of the turn a → b → c: positive counter-clockwise, zero collinear.
fn orient(a: &Point, b: &Point, c: &Point) -> f64 {
    (b - a).perp(&(c - a))
}

/// Whether `p`, collinear with segment a–b, lies on it.
fn on_segment(a: &Point, b: &Point, p: &Point) -> bool {
    p.x >= a.x.min(b.x) && p.x <= a.x.max(b.x) && p.y >= a.y.min(b.y) && p.y <= a.y.max(b.y)
}

/// Whether segments a–b and c–d share a point.
pub fn segments_meet(a: &Point, b: &Point, c: &Point, d: &Point) -> bool {
    let (d1, d2) = (orient(c, d, a), orient(c, d, b));
    let (d3, d4) = (orient(a, b, c), orient(a, b, d));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    (d1 == 0.0 && on_segment(c, d, a))
        || (d2 == 0.0 && on_segment(c, d, b))
        || (d3 == 0.0 && on_segment(a, b, c))
        || (d4 == 0.0 && on_segment(a, b, d))
}

/// Checks that the closed polygon `p` (no repeated consecutive vertex) does not cross itself;
/// the first pair of edges found is reported (edge k runs from vertex k to vertex k + 1).
pub fn check_simple(p: &[Point]) -> Result<(), NotSimple> {
    let n = p.len();
    let edges: Vec<(Point, Point)> = (0..n).map(|k| (p[k], p[(k + 1) % n])).collect();
    let grid = SegmentGrid::new(edges.clone());
    let mut seen = Vec::new();
    let mut found = None;
    for (i, (a, b)) in edges.iter().enumerate() {
        grid.for_each_near(a.inf(b), a.sup(b), &mut seen, |j| {
            if j <= i || found.is_some() {
                return;
            }
            let (c, d) = edges[j];
            let adjacent = j == i + 1 || (i == 0 && j == n - 1);
            if adjacent {
                // Neighbours share a vertex; they only cross if they fold back onto each other.
                let (shared, u, w) = if j == i + 1 { (*b, *a, d) } else { (*a, *b, c) };
                let (e1, e2) = (u - shared, w - shared);
                if e1.perp(&e2) == 0.0 && e1.dot(&e2) > 0.0 {
                    found = Some(NotSimple::Overlap(i, j));
                }
            } else if segments_meet(a, b, &c, &d) {
                found = Some(NotSimple::Cross(i, j));
            }
        });
        if let Some(f) = found {
            return Err(f);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::pt;

    #[test]
    fn a_bow_tie_crosses_and_a_square_does_not() {
        let bow = [pt(0.1, 0.0), pt(0.2, 0.1), pt(0.2, 0.0), pt(0.1, 0.1)];
        assert_eq!(check_simple(&bow), Err(NotSimple::Cross(0, 2)));
        let sq = [pt(0.0, 0.0), pt(1.0, 0.0), pt(1.0, 1.0), pt(0.0, 1.0)];
        assert_eq!(check_simple(&sq), Ok(()));
        // A spike folding back along its own edge.
        let spike = [pt(0.0, 0.0), pt(1.0, 0.0), pt(0.5, 0.0), pt(0.5, 1.0)];
        assert!(check_simple(&spike).is_err());
        // A vertex touching another edge.
        let touch = [pt(0.0, 0.0), pt(2.0, 0.0), pt(2.0, 1.0), pt(1.0, 0.0), pt(0.0, 1.0)];
        assert!(check_simple(&touch).is_err());
    }

    #[test]
    fn a_fine_circle_is_simple() {
        for n in [3usize, 500, 20_000, 200_000] {
            let c: Vec<Point> = (0..n)
                .map(|k| pt(0.2, 0.0) + crate::math::unit(k as f64 * std::f64::consts::TAU / n as f64) * 0.06)
                .collect();
            assert_eq!(check_simple(&c), Ok(()), "{n}-gon");
        }
    }
}
