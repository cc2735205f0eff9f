//! Scoring a 3D map against the scene's true surface (docs/design-3d.md, "Evaluation"): the metrics
//! JSON's `map3d` block.
//!
//! - `cloud_error_mm`, `heightmap_error_mm`: the distance to the true surface of every cloud
//!   point and of every height-map node with a value, (x_i, y_j, z_ij) — the distance, not the
//!   vertical difference, so that a node a fraction of dx beside a wall is off by that
//!   fraction, not by the wall's height.
//! - `coverage`: on the height map's own grid (its x extent, its rows at the sweeps), the nodes
//!   a ball of the tool's radius lowered from above can touch ([`touchable_at`], in 3D: a ball
//!   resting on the node's surface point along the surface normal there lies clear of every
//!   solid). The share of those nodes that have a value. (Nodes in a concave corner narrower
//!   than the ball, under an overhang, or off the table are not touchable.)
//! - `creases`: a true crease is counted (`true`) when a sweep crosses it (its plane meets the
//!   crease, which is not parallel to it, within the sweep's x extent) — by two sweeps or more,
//!   or by one when the crease spans less than a spacing in y (a chord of a curved crease): a
//!   crease that reaches beyond the scanned band and is crossed once, at its end, cannot be an
//!   edge, which needs two sweeps (docs/design-3d.md, "The 3D map"). Its crossed part is the crease
//!   between the first and the last sweep that cross it (a point for one sweep). It is
//!   matched when one map edge of its kind lies within 2 mm (3D) of ≥ 70% of the crossed part
//!   (sampled every 0.5 mm). A map edge is false when fewer than 70% of its points lie within
//!   2 mm of the true creases of its kind (of any of them: a curved crease is listed as chords,
//!   and an edge along it passes several).
//! - `dihedral_err_max_deg`: the largest error of a matched crease's dihedral (that of its
//!   nearest-matching edge); `null` when none matched.

use super::model::Map3d;
use super::truth::{SurfaceTruth, TrueCrease};
use crate::math::{Point3, Vector3};
use serde::Serialize;

/// An edge within this of a true crease is on it \[m\].
pub const MATCH_DISTANCE: f64 = 0.002;
/// The share of a crease's crossed part an edge must lie along to match it.
pub const MATCH_SHARE: f64 = 0.7;
/// Spacing of the samples along a crease's crossed part \[m\].
const CREASE_STEP: f64 = 0.0005;

/// Mean, 95th percentile and maximum of a set of errors \[mm\] (all 0 for an empty set).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct ErrorStats {
    /// Mean \[mm\].
    pub mean: f64,
    /// 95th percentile \[mm\].
    pub p95: f64,
    /// Maximum \[mm\].
    pub max: f64,
}

impl ErrorStats {
    /// The statistics of `errors` given in metres.
    pub fn of_m(errors: &mut [f64]) -> Self {
        if errors.is_empty() {
            return ErrorStats::default();
        }
        errors.sort_by(f64::total_cmp);
        let n = errors.len();
        let k = ((0.95 * n as f64).ceil() as usize).clamp(1, n) - 1;
        ErrorStats {
            mean: errors.iter().sum::<f64>() / n as f64 * 1e3,
            p95: errors[k] * 1e3,
            max: errors[n - 1] * 1e3,
        }
    }
}

/// True creases crossed, matched, and false map edges.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct CreaseCounts {
    /// True creases a sweep crosses.
    #[serde(rename = "true")]
    pub truth: usize,
    /// Of those, matched by a map edge of the same kind.
    pub matched: usize,
    /// Map edges along no true crease of their kind.
    #[serde(rename = "false")]
    pub false_edges: usize,
}

/// The metrics JSON's `map3d` block.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Map3dMetrics {
    /// Distance of the cloud points to the true surface \[mm\].
    pub cloud_error_mm: ErrorStats,
    /// Distance of the height-map nodes to the true surface \[mm\].
    pub heightmap_error_mm: ErrorStats,
    /// Share of the touchable height-map nodes that have a value, 0 … 1.
    pub coverage: f64,
    /// Creases found and missed.
    pub creases: CreaseCounts,
    /// Largest dihedral error of a matched crease \[deg\]; `None` (null) when none matched.
    pub dihedral_err_max_deg: Option<f64>,
}

/// Scores `map` against `truth`, for sweeps `spacing` apart (m) felt by a ball of
/// `tool_radius` (m).
pub fn evaluate(map: &Map3d, truth: &dyn SurfaceTruth, spacing: f64, tool_radius: f64) -> Map3dMetrics {
    let mut cloud: Vec<f64> =
        map.cloud.iter().map(|c| truth.distance(&Point3::new(c[0], c[1], c[2]))).collect();
    let h = &map.heightmap;
    let mut nodes = Vec::new();
    for (j, row) in h.z.iter().enumerate() {
        for (i, z) in row.iter().enumerate() {
            if let Some(z) = z {
                nodes.push(truth.distance(&Point3::new(h.x0 + i as f64 * h.dx, h.y0 + j as f64 * h.dy, *z)));
            }
        }
    }
    let (creases, dihedral_err_max_deg) = score_creases(map, &truth.creases(), spacing);
    Map3dMetrics {
        cloud_error_mm: ErrorStats::of_m(&mut cloud),
        heightmap_error_mm: ErrorStats::of_m(&mut nodes),
        coverage: coverage(map, truth, tool_radius),
        creases,
        dihedral_err_max_deg,
    }
}

/// The coverage (see the module doc).
pub fn coverage(map: &Map3d, truth: &dyn SurfaceTruth, r: f64) -> f64 {
    let h = &map.heightmap;
    let (mut touchable, mut felt) = (0usize, 0usize);
    for j in 0..h.ny {
        let y = h.y0 + j as f64 * h.dy;
        for i in 0..h.nx {
            if touchable_at(truth, h.x0 + i as f64 * h.dx, y, r) {
                touchable += 1;
                if h.z[j].get(i).copied().flatten().is_some() {
                    felt += 1;
                }
            }
        }
    }
    if touchable == 0 {
        0.0
    } else {
        felt as f64 / touchable as f64
    }
}

/// Step of the height differences that give the surface's normal \[m\].
const SLOPE_STEP: f64 = 1e-4;
/// A ball this close to its radius from the surface touches it \[m\].
const TOUCH_TOLERANCE: f64 = 5e-5;

/// Whether a ball of radius `r` lowered from above can touch the surface at (x, y): the ball
/// resting on the point along one of the surface normals there (the central or a one-sided
/// difference of the heights: at a crease, either face's) lies clear of every solid. Not in
/// a concave corner narrower than the ball — in 3D: beside the pyramid's oblique feet the
/// ball is held off 8 mm square to the foot, more along x than a row's profile shows — nor
/// under an overhang, nor off the table.
pub fn touchable_at(truth: &dyn SurfaceTruth, x: f64, y: f64, r: f64) -> bool {
    let Some(z) = truth.height(x, y) else { return false };
    let p = Point3::new(x, y, z);
    let hx = [truth.height(x - SLOPE_STEP, y), truth.height(x + SLOPE_STEP, y)];
    let hy = [truth.height(x, y - SLOPE_STEP), truth.height(x, y + SLOPE_STEP)];
    let slope = |h: [Option<f64>; 2], k: usize| -> f64 {
        match (k, h[0], h[1]) {
            (0, Some(a), Some(b)) => (b - a) / (2.0 * SLOPE_STEP),
            (1, Some(a), _) => (z - a) / SLOPE_STEP,
            (2, _, Some(b)) => (b - z) / SLOPE_STEP,
            _ => 0.0,
        }
    };
    (0..3).any(|kx| {
        (0..3).any(|ky| {
            let n = Vector3::new(-slope(hx, kx), -slope(hy, ky), 1.0).normalize();
            truth.distance(&(p + n * r)) >= r - TOUCH_TOLERANCE
        })
    })
}

/// Distance from `p` to the segment a–b \[m\].
fn to_segment(p: &Point3, a: &Point3, b: &Point3) -> f64 {
    let ab = b - a;
    let t =
        if ab.norm_squared() > 0.0 { ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0) } else { 0.0 };
    (p - (a + ab * t)).norm()
}

/// Distance from `p` to an edge's polyline, its points `pts` \[m\].
fn to_edge(p: &Point3, pts: &[Point3]) -> f64 {
    match pts.len() {
        0 => f64::INFINITY,
        1 => (p - pts[0]).norm(),
        _ => pts.windows(2).map(|w| to_segment(p, &w[0], &w[1])).fold(f64::INFINITY, f64::min),
    }
}

/// The part of crease `c` the sweeps cross, sampled; empty when no sweep crosses it, or when
/// only one does and the crease spans `spacing` or more in y (see the module doc).
fn crossed_samples(map: &Map3d, c: &TrueCrease, spacing: f64) -> Vec<Point3> {
    let (a, b) = (c.a, c.b);
    let dy = b.y - a.y;
    if dy.abs() < 1e-9 {
        return Vec::new(); // parallel to the sweeps
    }
    let ts: Vec<f64> = map
        .sweeps
        .iter()
        .filter_map(|s| {
            let t = (s.y - a.y) / dy;
            if !(0.0..=1.0).contains(&t) {
                return None;
            }
            let x = a.x + t * (b.x - a.x);
            let lo = s.polyline.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min);
            let hi = s.polyline.iter().map(|p| p[0]).fold(f64::NEG_INFINITY, f64::max);
            (x >= lo && x <= hi).then_some(t)
        })
        .collect();
    let (Some(t0), Some(t1)) = (ts.iter().copied().reduce(f64::min), ts.iter().copied().reduce(f64::max))
    else {
        return Vec::new();
    };
    if ts.len() < 2 && dy.abs() >= spacing {
        return Vec::new(); // crossed once, at an end: no edge can be made of one sweep
    }
    let len = (b - a).norm() * (t1 - t0);
    let n = ((len / CREASE_STEP).ceil() as usize).max(1);
    (0..=n).map(|k| a + (b - a) * (t0 + (t1 - t0) * k as f64 / n as f64)).collect()
}

/// How one true crease fared: crossed by the sweeps or not, and the best edge of its kind.
#[derive(Clone, Debug, PartialEq)]
pub struct CreaseMatch {
    /// The crease.
    pub crease: TrueCrease,
    /// Whether a sweep crosses it (only those are counted).
    pub crossed: bool,
    /// The largest share of its crossed part an edge of its kind lies along (0 … 1), and that
    /// edge's index in the map's `edges`.
    pub best: Option<(f64, usize)>,
}

/// Each true crease with its best edge, and for each map edge whether it is false (see the
/// module doc): what [`evaluate`]'s crease counts are made of, for a look at what was missed.
pub fn crease_matches(map: &Map3d, creases: &[TrueCrease], spacing: f64) -> (Vec<CreaseMatch>, Vec<bool>) {
    // Each edge's points, made once (not once per crease sample).
    let points: Vec<Vec<Point3>> =
        map.edges.iter().map(|e| e.points.iter().map(|q| Point3::new(q[0], q[1], q[2])).collect()).collect();
    let share = |samples: &[Point3], k: usize| {
        samples.iter().filter(|p| to_edge(p, &points[k]) <= MATCH_DISTANCE).count() as f64
            / samples.len() as f64
    };
    let matches = creases
        .iter()
        .map(|c| {
            let samples = crossed_samples(map, c, spacing);
            let best = if samples.is_empty() {
                None
            } else {
                map.edges
                    .iter()
                    .enumerate()
                    .filter(|(_, e)| e.kind == c.kind)
                    .map(|(k, _)| (share(&samples, k), k))
                    .max_by(|a, b| a.0.total_cmp(&b.0))
            };
            CreaseMatch { crease: *c, crossed: !samples.is_empty(), best }
        })
        .collect();
    // An edge's point is on a crease of its kind when it lies within MATCH_DISTANCE of any:
    // an edge along a curved crease (chords) or across two joined ones is on them all.
    let false_edges = map
        .edges
        .iter()
        .map(|e| {
            let kind: Vec<&TrueCrease> = creases.iter().filter(|c| c.kind == e.kind).collect();
            let near = e
                .points
                .iter()
                .filter(|q| {
                    let q = Point3::new(q[0], q[1], q[2]);
                    kind.iter().any(|c| to_segment(&q, &c.a, &c.b) <= MATCH_DISTANCE)
                })
                .count();
            (near as f64) < MATCH_SHARE * e.points.len() as f64
        })
        .collect();
    (matches, false_edges)
}

/// Counts and the largest dihedral error (see the module doc).
fn score_creases(map: &Map3d, creases: &[TrueCrease], spacing: f64) -> (CreaseCounts, Option<f64>) {
    let (matches, false_edges) = crease_matches(map, creases, spacing);
    let mut counts = CreaseCounts::default();
    let mut worst: Option<f64> = None;
    for m in matches.iter().filter(|m| m.crossed) {
        counts.truth += 1;
        if let Some((_, k)) = m.best.filter(|b| b.0 >= MATCH_SHARE) {
            counts.matched += 1;
            let err = (map.edges[k].dihedral_deg - m.crease.dihedral_deg).abs();
            worst = Some(worst.map_or(err, |w: f64| w.max(err)));
        }
    }
    counts.false_edges = false_edges.iter().filter(|f| **f).count();
    (counts, worst)
}
