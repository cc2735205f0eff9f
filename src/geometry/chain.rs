//! A bounding-box tree over a chain of segments (a polygon's outline, in order): consecutive
//! segments are neighbours in space, so boxes over runs of them, merged pairwise up to one root,
//! make a tree without any sorting. It answers the simulator's two per-step questions in
//! O(log n + k): which segments come within a distance of a point (the roller), and whether the
//! point is inside the polygon.
//!
//! Both answers are those of a scan over every segment, bit for bit: the tree only prunes runs
//! that cannot matter, and visits the rest in index order.

use crate::math::Point;

/// Segments per leaf.
const LEAF: usize = 8;

/// An axis-aligned box.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Box2 {
    lo: Point,
    hi: Point,
}

impl Box2 {
    const EMPTY: Box2 = Box2 {
        lo: Point::new(f64::INFINITY, f64::INFINITY),
        hi: Point::new(f64::NEG_INFINITY, f64::NEG_INFINITY),
    };

    fn union(&self, o: &Box2) -> Box2 {
        Box2 { lo: self.lo.inf(&o.lo), hi: self.hi.sup(&o.hi) }
    }

    /// The squared distance from `p` to the box (0 inside).
    fn distance_squared(&self, p: &Point) -> f64 {
        let dx = (self.lo.x - p.x).max(0.0).max(p.x - self.hi.x);
        let dy = (self.lo.y - p.y).max(0.0).max(p.y - self.hi.y);
        dx * dx + dy * dy
    }
}

/// The tree over the segments (a, b) of a chain.
#[derive(Clone, Debug)]
pub struct ChainTree {
    segments: Vec<(Point, Point)>,
    /// levels\[0\]: one box per leaf; levels\[k\]\[i\] covers levels\[k − 1\]\[2i\] and \[2i + 1\].
    levels: Vec<Vec<Box2>>,
}

impl ChainTree {
    /// The tree over `segments`, in their order.
    pub fn new(segments: Vec<(Point, Point)>) -> Self {
        let leaves: Vec<Box2> = segments
            .chunks(LEAF)
            .map(|c| c.iter().fold(Box2::EMPTY, |b, (p, q)| b.union(&Box2 { lo: p.inf(q), hi: p.sup(q) })))
            .collect();
        let mut levels = vec![leaves];
        while levels.last().is_some_and(|l| l.len() > 1) {
            let below = levels.last().expect("non-empty");
            let up = below.chunks(2).map(|c| c.iter().fold(Box2::EMPTY, |b, x| b.union(x))).collect();
            levels.push(up);
        }
        ChainTree { segments, levels }
    }

    /// The segments, in order.
    pub fn segments(&self) -> &[(Point, Point)] {
        &self.segments
    }

    /// Calls `f`, in increasing index order, for every segment whose run's box comes closer to
    /// `c` than `r` (a superset of the segments within `r`; the caller measures each).
    pub fn for_each_within(&self, c: &Point, r: f64, mut f: impl FnMut(usize)) {
        self.visit(|b| b.distance_squared(c) < r * r, &mut f);
    }

    /// Whether `p` is inside the closed polygon this chain outlines (even–odd rule), exactly as
    /// [`parry2d_f64::utils::point_in_poly2d`] decides it.
    pub fn contains(&self, p: &Point) -> bool {
        let mut winding = 0i32;
        let segments = &self.segments;
        self.visit(|b| b.lo.y <= p.y && b.hi.y >= p.y && b.hi.x >= p.x, &mut |k| {
            let (a, b) = segments[k];
            winding += super::polyline::crossing(p, a, b);
        });
        winding % 2 == 1
    }

    /// Depth-first, left to right: the segments of every leaf whose boxes up the tree all pass
    /// `keep`. Recursive, so that a query allocates nothing (the simulator asks twice per solid
    /// per physics step); the depth is the tree's height, log2 of the leaves.
    fn visit(&self, keep: impl Fn(&Box2) -> bool, f: &mut impl FnMut(usize)) {
        let Some(top) = self.levels.len().checked_sub(1) else { return };
        for i in 0..self.levels[top].len() {
            self.visit_node(top, i, &keep, f);
        }
    }

    fn visit_node(&self, level: usize, i: usize, keep: &impl Fn(&Box2) -> bool, f: &mut impl FnMut(usize)) {
        if !keep(&self.levels[level][i]) {
            return;
        }
        if level == 0 {
            let end = ((i + 1) * LEAF).min(self.segments.len());
            (i * LEAF..end).for_each(&mut *f);
        } else {
            let below = self.levels[level - 1].len();
            for child in [2 * i, 2 * i + 1] {
                if child < below {
                    self.visit_node(level - 1, child, keep, f);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::distance_to_segment;
    use crate::math::pt;
    use proptest::prelude::*;

    fn edges(p: &[Point]) -> Vec<(Point, Point)> {
        (0..p.len()).map(|k| (p[k], p[(k + 1) % p.len()])).collect()
    }

    proptest! {
        /// Every segment within r is visited, in increasing order, each once.
        #[test]
        fn visits_every_segment_within_reach(radii in proptest::collection::vec(0.2f64..1.0, 3..300),
                                             q in (-1.2f64..1.2, -1.2f64..1.2), r in 0.01f64..0.8) {
            let n = radii.len();
            let poly: Vec<Point> = radii.iter().enumerate()
                .map(|(k, rr)| crate::math::unit(k as f64 * std::f64::consts::TAU / n as f64) * *rr)
                .map(Point::from)
                .collect();
            let t = ChainTree::new(edges(&poly));
            let c = pt(q.0, q.1);
            let mut got = Vec::new();
            t.for_each_within(&c, r, |k| got.push(k));
            prop_assert!(got.windows(2).all(|w| w[0] < w[1]), "not in increasing order");
            for (k, (a, b)) in t.segments().iter().enumerate() {
                if distance_to_segment(a, b, &c) < r {
                    prop_assert!(got.contains(&k), "segment {} within reach not visited", k);
                }
            }
            prop_assert_eq!(t.contains(&c), parry2d_f64::utils::point_in_poly2d(&c, &poly));
        }
    }

    #[test]
    fn a_fine_circle_prunes_far_runs() {
        let n = 20_000;
        let c: Vec<Point> = (0..n)
            .map(|k| pt(0.16, 0.0) + crate::math::unit(k as f64 * std::f64::consts::TAU / n as f64) * 0.06)
            .collect();
        let t = ChainTree::new(edges(&c));
        let mut visited = 0;
        t.for_each_within(&pt(0.16, 0.0795), 0.02, |_| visited += 1);
        // The roller touches about 0.5 mm of arc; the runs visited are a few hundred segments at
        // most, not the 20 000.
        assert!(visited < 2000, "{visited} visited");
        assert!(t.contains(&pt(0.16, 0.0)) && !t.contains(&pt(0.16, 0.07)));
    }
}
