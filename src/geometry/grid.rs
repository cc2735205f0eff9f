//! A uniform grid over the segments of a polyline or a polygon: the broad phase that keeps the
//! queries on shapes of many vertices (a scanner's mesh, a fine dome, a long track) near
//! O(1) per query instead of O(n).
//!
//! Each segment is listed in every cell its bounding box overlaps. The cell size is chosen from
//! the segments' total extent and count (about two segments per cell along a curve), bounded so
//! that the grid never has more than a few cells per segment. Queries return candidates; the
//! caller (or the exact methods here) computes with the same arithmetic as a scan of every
//! segment would, so the answers are bit-identical to brute force.

use super::polyline::distance_to_segment;
use crate::math::Point;

/// Cells per segment the grid may have at most.
const MAX_CELLS_PER_SEGMENT: usize = 4;

/// A grid over segments (a, b).
#[derive(Clone, Debug)]
pub struct SegmentGrid {
    segments: Vec<(Point, Point)>,
    origin: Point,
    cell: f64,
    nx: usize,
    ny: usize,
    /// Segment ids per cell, cells row by row: `starts[c]..starts[c + 1]` in `ids`.
    starts: Vec<u32>,
    ids: Vec<u32>,
}

impl SegmentGrid {
    /// A grid over `segments`.
    pub fn new(segments: Vec<(Point, Point)>) -> Self {
        let n = segments.len().max(1);
        let (mut lo, mut hi) =
            (Point::new(f64::INFINITY, f64::INFINITY), Point::new(f64::NEG_INFINITY, f64::NEG_INFINITY));
        let mut total = 0.0;
        for (a, b) in &segments {
            lo = lo.inf(a).inf(b);
            hi = hi.sup(a).sup(b);
            total += (b - a).norm();
        }
        if !(lo.x.is_finite() && hi.x.is_finite()) {
            lo = Point::origin();
            hi = Point::origin();
        }
        let (w, h) = ((hi.x - lo.x).max(1e-9), (hi.y - lo.y).max(1e-9));
        // About two segments' length per cell, but no more cells than the bound allows.
        let mut cell = (2.0 * total / n as f64).max(1e-9);
        let max_cells = (MAX_CELLS_PER_SEGMENT * n) as f64;
        if (w / cell).ceil() * (h / cell).ceil() > max_cells {
            cell = (w * h / max_cells).sqrt().max(w / max_cells).max(h / max_cells);
        }
        let nx = ((w / cell).ceil() as usize).max(1);
        let ny = ((h / cell).ceil() as usize).max(1);
        let mut g = SegmentGrid { segments, origin: lo, cell, nx, ny, starts: Vec::new(), ids: Vec::new() };
        let mut counts = vec![0u32; nx * ny + 1];
        for k in 0..g.segments.len() {
            let (x0, y0, x1, y1) = g.span(k);
            for cy in y0..=y1 {
                for cx in x0..=x1 {
                    counts[cy * nx + cx + 1] += 1;
                }
            }
        }
        for c in 1..counts.len() {
            counts[c] += counts[c - 1];
        }
        let mut fill = counts.clone();
        let mut ids = vec![0u32; counts[nx * ny] as usize];
        for k in 0..g.segments.len() {
            let (x0, y0, x1, y1) = g.span(k);
            for cy in y0..=y1 {
                for cx in x0..=x1 {
                    let c = cy * nx + cx;
                    ids[fill[c] as usize] = k as u32;
                    fill[c] += 1;
                }
            }
        }
        g.starts = counts;
        g.ids = ids;
        g
    }

    /// The segments, in the order given.
    pub fn segments(&self) -> &[(Point, Point)] {
        &self.segments
    }

    fn cell_of(&self, p: Point) -> (isize, isize) {
        (
            ((p.x - self.origin.x) / self.cell).floor() as isize,
            ((p.y - self.origin.y) / self.cell).floor() as isize,
        )
    }

    fn clamp(&self, c: (isize, isize)) -> (usize, usize) {
        (c.0.clamp(0, self.nx as isize - 1) as usize, c.1.clamp(0, self.ny as isize - 1) as usize)
    }

    /// The cells segment `k` overlaps: x0, y0, x1, y1 (inclusive).
    fn span(&self, k: usize) -> (usize, usize, usize, usize) {
        let (a, b) = self.segments[k];
        let (x0, y0) = self.clamp(self.cell_of(a.inf(&b)));
        let (x1, y1) = self.clamp(self.cell_of(a.sup(&b)));
        (x0, y0, x1, y1)
    }

    fn cell_ids(&self, cx: usize, cy: usize) -> &[u32] {
        let c = cy * self.nx + cx;
        &self.ids[self.starts[c] as usize..self.starts[c + 1] as usize]
    }

    /// Calls `f` once for every segment whose cells overlap the box `lo`–`hi`, in increasing
    /// index order, with `seen` as scratch (resized as needed; pass the same one each time).
    pub fn for_each_near(&self, lo: Point, hi: Point, seen: &mut Vec<u32>, mut f: impl FnMut(usize)) {
        let (a, b) = (self.cell_of(lo), self.cell_of(hi));
        if b.0 < 0 || b.1 < 0 || a.0 >= self.nx as isize || a.1 >= self.ny as isize {
            return;
        }
        let (x0, y0) = self.clamp(a);
        let (x1, y1) = self.clamp(b);
        seen.clear();
        for cy in y0..=y1 {
            for cx in x0..=x1 {
                seen.extend_from_slice(self.cell_ids(cx, cy));
            }
        }
        seen.sort_unstable();
        seen.dedup();
        for &k in seen.iter() {
            f(k as usize);
        }
    }

    /// Distance from `q` to the nearest segment \[m\] (infinite when there are none): the same
    /// value a scan of every segment with [`distance_to_segment`] gives.
    pub fn distance(&self, q: &Point) -> f64 {
        if self.segments.is_empty() {
            return f64::INFINITY;
        }
        let (cx, cy) = self.cell_of(*q);
        let (nx, ny) = (self.nx as isize, self.ny as isize);
        // Rings closer than the grid's box hold nothing: start at the box.
        let out = |c: isize, n: isize| {
            if c < 0 {
                -c
            } else if c >= n {
                c - n + 1
            } else {
                0
            }
        };
        let first = out(cx, nx).max(out(cy, ny));
        let last = first + nx.max(ny);
        let mut best = f64::INFINITY;
        for ring in first..=last {
            // Every segment not yet seen lies outside the rings scanned, at least (ring − 1)
            // cells from q. (A segment seen twice changes no minimum.)
            if ring > 0 && (ring - 1) as f64 * self.cell > best {
                break;
            }
            self.ring(cx, cy, ring, |x, y| {
                for &k in self.cell_ids(x, y) {
                    let (a, b) = self.segments[k as usize];
                    best = best.min(distance_to_segment(&a, &b, q));
                }
            });
        }
        best
    }

    /// Calls `f` for each cell of the grid at Chebyshev distance `r` from (cx, cy).
    fn ring(&self, cx: isize, cy: isize, r: isize, mut f: impl FnMut(usize, usize)) {
        let (nx, ny) = (self.nx as isize, self.ny as isize);
        let xs = (cx - r).max(0)..=(cx + r).min(nx - 1);
        for y in [cy - r, cy + r] {
            if (0..ny).contains(&y) && (r > 0 || y == cy - r) {
                for x in xs.clone() {
                    f(x as usize, y as usize);
                }
            }
            if r == 0 {
                return;
            }
        }
        let ys = (cy - r + 1).max(0)..=(cy + r - 1).min(ny - 1);
        for x in [cx - r, cx + r] {
            if (0..nx).contains(&x) {
                for y in ys.clone() {
                    f(x as usize, y as usize);
                }
            }
        }
    }

    /// Whether `p` is inside the closed polygon whose edges these segments are (even–odd rule,
    /// the ray toward +x), as [`parry2d_f64::utils::point_in_poly2d`] decides it.
    pub fn contains(&self, p: &Point) -> bool {
        let (cx, cy) = self.cell_of(*p);
        if cy < 0 || cy >= self.ny as isize || cx >= self.nx as isize {
            return false;
        }
        let cy = cy as usize;
        let mut seen = Vec::new();
        for x in cx.max(0) as usize..self.nx {
            seen.extend_from_slice(self.cell_ids(x, cy));
        }
        seen.sort_unstable();
        seen.dedup();
        // parry's crossing rule, edge for edge, so that the answer is the same to the last bit.
        let mut winding = 0i32;
        for k in seen {
            let (a, b) = self.segments[k as usize];
            winding += super::polyline::crossing(p, a, b);
        }
        winding % 2 == 1
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::distance_to_polyline;
    use crate::math::pt;
    use proptest::prelude::*;

    fn circle(n: usize, r: f64) -> Vec<Point> {
        (0..n)
            .map(|k| pt(0.2, 0.1) + crate::math::unit(k as f64 * std::f64::consts::TAU / n as f64) * r)
            .collect()
    }

    fn edges(p: &[Point]) -> Vec<(Point, Point)> {
        (0..p.len()).map(|k| (p[k], p[(k + 1) % p.len()])).collect()
    }

    #[test]
    fn rings_cover_each_cell_once() {
        let g = SegmentGrid::new(vec![(pt(0.0, 0.0), pt(1.0, 1.0)); 20]);
        let (nx, ny) = (g.nx as isize, g.ny as isize);
        for (cx, cy) in [(0, 0), (nx / 2, ny / 2), (-3, 2), (nx + 4, ny + 9)] {
            let mut all = Vec::new();
            for r in 0..(nx + ny + 20) {
                g.ring(cx, cy, r, |x, y| all.push((x, y)));
            }
            let n = all.len();
            all.sort();
            all.dedup();
            assert_eq!(all.len(), n, "a cell twice from ({cx}, {cy})");
            assert_eq!(n, g.nx * g.ny, "every cell from ({cx}, {cy})");
        }
    }

    #[test]
    fn inside_a_fine_circle_as_parry_says() {
        let c = circle(20_000, 0.05);
        let g = SegmentGrid::new(edges(&c));
        for q in [pt(0.2, 0.1), pt(0.249, 0.1), pt(0.251, 0.1), pt(0.2, 0.1499), pt(0.0, 0.0), pt(0.3, 0.3)] {
            assert_eq!(g.contains(&q), parry2d_f64::utils::point_in_poly2d(&q, &c), "{q:?}");
        }
    }

    proptest! {
        /// The grid's nearest distance is the brute-force one, bit for bit.
        #[test]
        fn distance_equals_brute_force(pts in proptest::collection::vec((-1.0f64..1.0, -1.0f64..1.0), 2..60),
                                       qs in proptest::collection::vec((-3.0f64..3.0, -3.0f64..3.0), 1..20)) {
            let line: Vec<Point> = pts.iter().map(|&(x, y)| pt(x, y)).collect();
            let segs: Vec<(Point, Point)> = line.windows(2).map(|w| (w[0], w[1])).collect();
            let g = SegmentGrid::new(segs);
            for &(x, y) in &qs {
                let q = pt(x, y);
                prop_assert_eq!(g.distance(&q), distance_to_polyline(&line, &q));
            }
        }

        /// Inside or outside as parry's point_in_poly2d says, for random star polygons.
        #[test]
        fn contains_equals_parry(radii in proptest::collection::vec(0.2f64..1.0, 3..40),
                                 qs in proptest::collection::vec((-1.2f64..1.2, -1.2f64..1.2), 1..30)) {
            let n = radii.len();
            let poly: Vec<Point> = radii.iter().enumerate()
                .map(|(k, r)| pt(0.0, 0.0) + crate::math::unit(k as f64 * std::f64::consts::TAU / n as f64) * *r)
                .collect();
            let g = SegmentGrid::new(edges(&poly));
            for &(x, y) in &qs {
                let q = pt(x, y);
                prop_assert_eq!(g.contains(&q), parry2d_f64::utils::point_in_poly2d(&q, &poly), "{:?}", q);
            }
        }
    }
}
