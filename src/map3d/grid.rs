//! The height map and its iso-height contours.
//!
//! The height map's node (i, j) sits at (x0 + i·dx, y0 + j·dy); it takes its height from the
//! contact point nearest to it in x–y among those of its cell (within half a spacing each way).
//! Points on faces seen from above (n_z ≥ [`STEEP_NZ`]) come first: a wall's points count only
//! where no such point is, so that a cell at a box's top edge holds the top. Among those, the
//! points on a flat face come first: a point where the ball wraps an edge has a normal between
//! the two faces', and its tangent plane, carried to a node beside the edge, is neither face's
//! (the yawed house's roof nodes by the ridge came out 0.5–0.8 mm high: height map p95 0.30 mm,
//! 0.10 mm with this). A point seen from above gives the height of its tangent plane at the
//! node; a steep one its own z.
//!
//! Contours are marching squares at the levels (k + ½)·step: a node is above a level when its
//! height is ≥ it; a crossing lies on a cell edge, linearly interpolated between the edge's two
//! nodes (computed from the edge, so the two cells sharing it give the same point); a saddle is
//! decided by the mean of the cell's corners; cells with a null corner are skipped. Each segment
//! runs with the higher side on its left, so segments join end to start into lines; open lines
//! start where no segment ends, closed ones at their smallest edge and end where they start.

use super::model::{ContourLevel, HeightMap};
use crate::map::model::round_len;
use crate::math::{Point3, Vector3};
use std::collections::BTreeMap;

/// A contact normal with a z component below this is a wall's: its point gives a height only
/// where no point seen from above does.
pub const STEEP_NZ: f64 = 0.5;
/// The most nodes a height map row has (a 2 km row at 2 mm: a bound against absurd extents).
pub const MAX_NODES: usize = 1 << 20;

/// The best point of a cell so far: (steep, not flat, distance² in x–y, −z) orders them,
/// smallest best.
#[derive(Clone, Copy)]
struct Best {
    key: (bool, bool, f64, f64),
    z: f64,
}

/// The height map of `points` (with their unit normals, and whether each is on a flat face) on
/// the rows at `y0 + j·dy`, j < `ny`, nodes every `dx` over the points' x extent. Heights are
/// rounded to 1 µm.
pub fn height_map(points: &[(Point3, Vector3, bool)], y0: f64, dy: f64, ny: usize, dx: f64) -> HeightMap {
    let in_rows: Vec<&(Point3, Vector3, bool)> = points
        .iter()
        .filter(|(p, _, _)| {
            let j = ((p.y - y0) / dy).round();
            j >= 0.0 && (j as usize) < ny
        })
        .collect();
    let lo = in_rows.iter().map(|(p, _, _)| (p.x / dx).round()).fold(f64::INFINITY, f64::min);
    let hi = in_rows.iter().map(|(p, _, _)| (p.x / dx).round()).fold(f64::NEG_INFINITY, f64::max);
    if in_rows.is_empty() || ny == 0 {
        return HeightMap { x0: 0.0, y0: round_len(y0), dx, dy, nx: 0, ny, z: vec![Vec::new(); ny] };
    }
    let nx = ((hi - lo) as usize + 1).min(MAX_NODES);
    let x0 = lo * dx;
    let mut best: Vec<Option<Best>> = vec![None; nx * ny];
    for (p, n, flat) in in_rows {
        let i = ((p.x - x0) / dx).round();
        let j = ((p.y - y0) / dy).round() as usize;
        if !(i >= 0.0 && (i as usize) < nx) {
            continue;
        }
        let i = i as usize;
        let (x, y) = (x0 + i as f64 * dx, y0 + j as f64 * dy);
        let steep = n.z < STEEP_NZ;
        let z = if steep { p.z } else { p.z - (n.x * (x - p.x) + n.y * (y - p.y)) / n.z };
        let cand = Best { key: (steep, !flat, (p.x - x).powi(2) + (p.y - y).powi(2), -z), z };
        let slot = &mut best[j * nx + i];
        if slot.is_none_or(|b| cand.key.partial_cmp(&b.key) == Some(std::cmp::Ordering::Less)) {
            *slot = Some(cand);
        }
    }
    let z = (0..ny).map(|j| (0..nx).map(|i| best[j * nx + i].map(|b| round_len(b.z))).collect()).collect();
    // (+ 0.0: no −0 in the file.)
    HeightMap { x0: round_len(x0) + 0.0, y0: round_len(y0) + 0.0, dx, dy, nx, ny, z }
}

/// A cell edge: (row, column, vertical?) — the horizontal edge from node (i, j) to (i + 1, j),
/// or the vertical one from (i, j) to (i, j + 1). Ordered by row, then column.
type EdgeId = (usize, usize, bool);

/// The contour lines of `h` at the levels (k + ½)·`step` up to its highest node, lowest level
/// first; levels without a line are left out. Points are rounded to 1 µm.
pub fn contours(h: &HeightMap, step: f64) -> Vec<ContourLevel> {
    let top = h.z.iter().flatten().flatten().copied().fold(f64::NEG_INFINITY, f64::max);
    let mut out = Vec::new();
    if !(top.is_finite() && step > 0.0) {
        return out;
    }
    let mut k = 0usize;
    loop {
        let level = (k as f64 + 0.5) * step;
        if level > top {
            break;
        }
        let lines = contour_lines(h, level);
        if !lines.is_empty() {
            let lines = lines
                .into_iter()
                .map(|l| l.into_iter().map(|p| [round_len(p[0]), round_len(p[1])]).collect())
                .collect();
            out.push(ContourLevel { z: round_len(level), lines });
        }
        k += 1;
    }
    out
}

/// The iso-lines of `h` at `level`, unrounded: each a list of \[x, y\] (closed ones end where
/// they start), higher ground on their left.
pub fn contour_lines(h: &HeightMap, level: f64) -> Vec<Vec<[f64; 2]>> {
    let at = |i: usize, j: usize| h.z.get(j).and_then(|r| r.get(i)).copied().flatten();
    // Segments from edge to edge, keyed by their start edge.
    let mut next: BTreeMap<EdgeId, EdgeId> = BTreeMap::new();
    for j in 0..h.ny.saturating_sub(1) {
        for i in 0..h.nx.saturating_sub(1) {
            let (Some(a), Some(b), Some(c), Some(d)) =
                (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1))
            else {
                continue;
            };
            for (s, e) in cell_segments([a, b, c, d], level) {
                next.insert(cell_edge(i, j, s), cell_edge(i, j, e));
            }
        }
    }
    let point = |e: EdgeId| crossing(h, e, level);
    let ends: std::collections::BTreeSet<EdgeId> = next.values().copied().collect();
    let mut lines = Vec::new();
    let starts: Vec<EdgeId> = next.keys().filter(|k| !ends.contains(k)).copied().collect();
    for s in starts {
        let mut line = vec![point(s)];
        let mut e = s;
        while let Some(n) = next.remove(&e) {
            line.push(point(n));
            e = n;
        }
        lines.push(line);
    }
    // What is left are closed loops.
    while let Some((&s, _)) = next.iter().next() {
        let mut line = vec![point(s)];
        let mut e = s;
        while let Some(n) = next.remove(&e) {
            line.push(point(n));
            e = n;
        }
        lines.push(line);
    }
    lines
}

/// The segments of a cell with corner heights `z` = \[(i, j), (i+1, j), (i+1, j+1), (i, j+1)\]
/// (counter-clockwise), as pairs of the cell's edges 0 bottom, 1 right, 2 top, 3 left, each
/// with the higher side on its left.
fn cell_segments(z: [f64; 4], level: f64) -> Vec<(usize, usize)> {
    let above = z.map(|v| v >= level);
    // Edge k runs from corner k to corner k + 1 (counter-clockwise): a contour starts where the
    // boundary leaves the high ground, ends where it enters it.
    let mut starts = Vec::new();
    let mut crossings = Vec::new();
    for k in 0..4 {
        if above[k] != above[(k + 1) % 4] {
            crossings.push(k);
            if above[k] {
                starts.push(k);
            }
        }
    }
    match crossings.len() {
        2 => {
            let s = starts[0];
            let e = *crossings.iter().find(|&&c| c != s).expect("two crossings");
            vec![(s, e)]
        }
        4 => {
            // A saddle: when the centre is high the high corners connect, and each segment
            // turns around a low corner (start → the next crossing counter-clockwise); otherwise
            // around a high one (start → the previous crossing).
            let centre_high = z.iter().sum::<f64>() / 4.0 >= level;
            starts.iter().map(|&s| (s, if centre_high { (s + 1) % 4 } else { (s + 3) % 4 })).collect()
        }
        _ => Vec::new(),
    }
}

/// The id of edge `k` (0 bottom, 1 right, 2 top, 3 left) of cell (i, j).
fn cell_edge(i: usize, j: usize, k: usize) -> EdgeId {
    match k {
        0 => (j, i, false),
        1 => (j, i + 1, true),
        2 => (j + 1, i, false),
        _ => (j, i, true),
    }
}

/// Where `level` crosses edge `e`, interpolated from its first node to its second.
fn crossing(h: &HeightMap, e: EdgeId, level: f64) -> [f64; 2] {
    let (j, i, vertical) = e;
    let (i2, j2) = if vertical { (i, j + 1) } else { (i + 1, j) };
    let za = h.z[j][i].expect("an edge of a kept cell");
    let zb = h.z[j2][i2].expect("an edge of a kept cell");
    let s = if zb != za { (level - za) / (zb - za) } else { 0.5 };
    let (xa, ya) = (h.x0 + i as f64 * h.dx, h.y0 + j as f64 * h.dy);
    if vertical {
        [xa, ya + s * h.dy]
    } else {
        [xa + s * h.dx, ya]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn map(x0: f64, y0: f64, dx: f64, dy: f64, z: Vec<Vec<Option<f64>>>) -> HeightMap {
        HeightMap { x0, y0, dx, dy, nx: z.first().map_or(0, Vec::len), ny: z.len(), z }
    }

    /// Twice the signed area of a closed line (> 0 counter-clockwise).
    fn area2(l: &[[f64; 2]]) -> f64 {
        l.windows(2).map(|w| w[0][0] * w[1][1] - w[1][0] * w[0][1]).sum()
    }

    /// A cone of slope 1 and height 0.05 at (0.1, 0.1): the level 0.025 is the circle of radius
    /// 0.025 about its apex, one closed line, counter-clockwise (the high ground on its left).
    #[test]
    fn a_cone_contours_in_a_circle() {
        let dx = 0.002;
        let z = (0..101)
            .map(|j| {
                (0..101)
                    .map(|i| {
                        let rho = (i as f64 * dx - 0.1).hypot(j as f64 * dx - 0.1);
                        Some((0.05 - rho).max(0.0))
                    })
                    .collect()
            })
            .collect();
        let h = map(0.0, 0.0, dx, dx, z);
        let lines = contour_lines(&h, 0.025);
        assert_eq!(lines.len(), 1);
        let l = &lines[0];
        assert_eq!(l.first(), l.last(), "closed");
        assert!(l.len() > 50);
        for q in l {
            let rho = (q[0] - 0.1).hypot(q[1] - 0.1);
            assert!((rho - 0.025).abs() < 1e-4, "{q:?} at {rho}");
        }
        assert!(area2(l) > 0.0, "counter-clockwise");
        let levels = contours(&h, 0.01);
        let zs: Vec<f64> = levels.iter().map(|c| c.z).collect();
        assert_eq!(zs, vec![0.005, 0.015, 0.025, 0.035, 0.045]);
    }

    /// A box 0.11 high over the nodes x 0.10 … 0.34, y −0.05 … 0.05 of a 0.01 grid: the level
    /// 0.005 crosses each of the 2·25 + 2·11 edges out of the block 0.005/0.11 of the way from
    /// the outer node, one closed line of 72 points (and its closing one).
    #[test]
    fn a_box_contours_in_a_rectangle_known_by_hand() {
        let z = (0..21)
            .map(|j| {
                (0..46)
                    .map(|i| {
                        let inside = (10..=34).contains(&i) && (5..=15).contains(&j);
                        Some(if inside { 0.11 } else { 0.0 })
                    })
                    .collect()
            })
            .collect();
        let h = map(0.0, -0.1, 0.01, 0.01, z);
        let lines = contour_lines(&h, 0.005);
        assert_eq!(lines.len(), 1);
        let l = &lines[0];
        assert_eq!(l.len(), 73);
        assert_eq!(l.first(), l.last());
        let f = 0.01 * 0.005 / 0.11;
        for q in l {
            let on = [
                (q[0] - (0.09 + f)).abs() < 1e-12 && q[1].abs() <= 0.05 + 1e-12,
                (q[0] - (0.35 - f)).abs() < 1e-12 && q[1].abs() <= 0.05 + 1e-12,
                (q[1] - (-0.06 + f)).abs() < 1e-12 && (0.1 - 1e-12..=0.34 + 1e-12).contains(&q[0]),
                (q[1] - (0.06 - f)).abs() < 1e-12 && (0.1 - 1e-12..=0.34 + 1e-12).contains(&q[0]),
            ];
            assert_eq!(on.iter().filter(|&&b| b).count(), 1, "{q:?}");
        }
        assert!(area2(l) > 0.0);
        // With a hole of nulls in a corner of the block, the cells around it are skipped: the
        // line opens there.
        let mut h2 = h.clone();
        h2.z[5][10] = None;
        let lines = contour_lines(&h2, 0.005);
        assert_eq!(lines.len(), 1);
        assert_ne!(lines[0].first(), lines[0].last(), "open where the null is");
    }

    /// A ball wrapping a ridge (faces 30° up each side, meeting at z = 0.08 over x = 0.01)
    /// touches the ridge itself, with a normal between the faces'. A node 3 mm down the face
    /// (true height 0.08 − 0.003·tan 30°) nearest that point would take its tangent plane,
    /// level at the ridge's height; a flat-face point of the cell, farther, gives the face's.
    #[test]
    fn a_flat_face_point_is_taken_over_a_nearer_wrap_point() {
        let t = 30f64.to_radians();
        let face = Vector3::new(t.sin(), 0.0, t.cos());
        let ridge = Point3::new(0.01, 0.0, 0.08);
        let on_face = |d: f64| Point3::new(0.01 + d, 0.0, 0.08 - d * t.tan());
        // Nodes every 2 mm from x = 0.01: node 2 at x = 0.014, 4 mm down the face.
        let pts = vec![
            (ridge, Vector3::z(), false),
            (Point3::new(0.0139, 0.0, 0.08), Vector3::new(0.05, 0.0, 1.0).normalize(), false),
            (on_face(0.0047), face, true),
        ];
        let h = height_map(&pts, 0.0, 0.01, 1, 0.002);
        let z = h.z[0][2].unwrap();
        assert!((z - (0.08 - 0.004 * t.tan())).abs() < 2e-6, "{z}");
        // Without the flat one the wrap's level plane gives the ridge's height, 2.3 mm high.
        let h = height_map(&pts[..2], 0.0, 0.01, 1, 0.002);
        assert!((h.z[0][2].unwrap() - 0.08).abs() < 1e-4);
    }

    /// The height map takes the nearest point of each cell, a face's over a wall's, moved to
    /// the node along its tangent plane.
    #[test]
    fn the_height_map_takes_the_nearest_point_seen_from_above() {
        let up = Vector3::z();
        let slope = Vector3::new(-1.0, 0.0, 1.0).normalize();
        let wall = Vector3::new(-1.0, 0.0, 0.0);
        let pts = vec![
            (Point3::new(0.0004, 0.001, 0.02), up, true),
            (Point3::new(-0.0009, 0.0, 0.03), up, true),
            (Point3::new(0.0101, 0.0, 0.05), slope, true),
            (Point3::new(0.0099, 0.0, 0.09), wall, true),
            (Point3::new(0.02, 0.004, 0.07), wall, true),
            (Point3::new(0.02, 0.006, 0.08), up, true),
        ];
        let h = height_map(&pts, 0.0, 0.01, 1, 0.002);
        assert_eq!((h.x0, h.nx), (0.0, 11));
        let z = &h.z[0];
        assert_eq!(z[0], Some(0.03), "the nearer of two");
        // On the 45° face rising along x: 0.05 − (0.0101 − 0.01).
        assert_eq!(z[5], Some(0.0499));
        assert_eq!(z[10], Some(0.07), "a wall's point where nothing else is");
        assert_eq!(z[3], None);
    }

    proptest! {
        /// Every contour point lies on a cell edge between two nodes with values, where the
        /// linear interpolation of their heights is the level; closed lines end where they start.
        #[test]
        fn contour_points_lie_on_edges_at_the_level(
            cells in proptest::collection::vec(proptest::option::weighted(0.85, 0.0f64..0.05), 42),
            level in 0.001f64..0.049,
        ) {
            let z: Vec<Vec<Option<f64>>> = cells.chunks(7).map(|r| r.to_vec()).collect();
            let h = map(0.1, -0.02, 0.002, 0.01, z);
            for l in contour_lines(&h, level) {
                prop_assert!(l.len() >= 2);
                for q in &l {
                    let fi = (q[0] - h.x0) / h.dx;
                    let fj = (q[1] - h.y0) / h.dy;
                    let on_column = (fi - fi.round()).abs() < 1e-9;
                    let on_row = (fj - fj.round()).abs() < 1e-9;
                    let interp = |a: Option<f64>, b: Option<f64>, s: f64| match (a, b) {
                        (Some(a), Some(b)) => ((a + s * (b - a)) - level).abs() < 1e-9,
                        _ => false,
                    };
                    let at = |i: usize, j: usize| h.z.get(j).and_then(|r| r.get(i)).copied().flatten();
                    let mut ok = false;
                    if on_column {
                        let (i, j) = (fi.round() as usize, fj.floor() as usize);
                        ok |= interp(at(i, j), at(i, j + 1), fj - j as f64);
                    }
                    if on_row {
                        let (i, j) = (fi.floor() as usize, fj.round() as usize);
                        ok |= interp(at(i, j), at(i + 1, j), fi - i as f64);
                    }
                    prop_assert!(ok, "{:?} is not on an edge at {}", q, level);
                }
            }
        }
    }
}
