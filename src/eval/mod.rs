//! How good a map is, against a ground truth the mapper never saw.
//!
//! The truth is a surface polyline walked the way the run went (a scene's
//! [`crate::scene::Profile`], or a truth file's traversed profile) and its corners. Only the
//! explored span counts: the part of the true surface between the points nearest the map's first
//! and last vertices. Concave corners count as found when the map reconstructs them, though the
//! roller cannot touch them. Distances are sampled every 0.5 mm along both polylines.
//!
//! A hand-held object's truth is its rest pose, where the scene puts it, held still and
//! untouched: its shape and place. Pressed with the force F, each face it showed the roller was
//! F/k_hold (and the dent F/k_surface) inside that pose, and the figures include that offset, as
//! they include a soft surface's dent (README, "Hand-held objects").

use crate::error::{Error, Result};
use crate::geometry::{arc_param, clip, distance_to_polyline, resample, SegmentGrid};
use crate::map::{ContourMap, CornerKind};
use crate::math::Point;
use crate::scene::{Corner, Scene};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A ground truth: the true surface walked like the run, and its corners.
#[derive(Clone, Debug, PartialEq)]
pub struct Truth {
    /// The surface (x, z) \[m\].
    pub points: Vec<Point>,
    /// Its corners, in order.
    pub corners: Vec<Corner>,
}

impl Truth {
    /// The truth of a scene: its profile from the start to the goal, and its corners.
    pub fn of_scene(scene: &Scene) -> Self {
        Truth { points: scene.profile().points, corners: scene.corners() }
    }

    /// Reads a truth file — `traversed_profile_xz` (\[\[x, z\], ...\] \[m\]) and `corners` (each
    /// with `x`, `z`, `type` convex|concave and `signed_turn_deg`), as an independent simulator
    /// writes them — or, when the file has no `traversed_profile_xz`, a scene file.
    ///
    /// # Errors
    /// [`Error::Io`] when it cannot be read; [`Error::BadFile`] naming what is wrong; a scene
    /// file's own errors.
    pub fn load(path: &Path) -> Result<Self> {
        use crate::input::kind::{expect, FileKind};
        expect(path, &[FileKind::Truth, FileKind::Scene2d], "a truth file or a 2D scene")?;
        let bad = |reason: String| Error::BadFile { path: path.to_path_buf(), reason };
        let text = crate::input::read_text(path, crate::input::MAX_JSON_FILE)?;
        let text = crate::input::strip_bom(&text);
        let v: serde_json::Value = serde_json::from_str(text).map_err(|e| bad(format!("not JSON: {e}")))?;
        if let Some((object, key)) = crate::input::duplicate_key(text) {
            return Err(bad(format!("{object}: `{key}` is given twice")));
        }
        let Some(profile) = v.get("traversed_profile_xz") else {
            return Ok(Truth::of_scene(&crate::scene::file::load(path)?));
        };
        let pt = |q: &serde_json::Value| -> Option<Point> {
            Some(Point::new(q.get(0)?.as_f64()?, q.get(1)?.as_f64()?))
        };
        let points: Option<Vec<Point>> = profile.as_array().and_then(|a| a.iter().map(pt).collect());
        let points = points.ok_or_else(|| bad("traversed_profile_xz must be [[x, z], ...]".into()))?;
        // A profile is a line along the surface: at least two points, not all in one place (an
        // empty one would score every map 0).
        let length: f64 = points.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
        if points.len() < 2 || length.is_nan() || length <= 0.0 {
            return Err(bad(format!(
                "traversed_profile_xz has {} point{} spanning {length} m: a profile needs at least two distinct points",
                points.len(),
                if points.len() == 1 { "" } else { "s" }
            )));
        }
        if points.len() > MAX_TRUTH_POINTS {
            return Err(bad(format!(
                "traversed_profile_xz has {} points: at most {MAX_TRUTH_POINTS}",
                points.len()
            )));
        }
        if let Some(k) = points
            .iter()
            .position(|p| !(p.x.abs() <= MAX_TRUTH_COORDINATE && p.y.abs() <= MAX_TRUTH_COORDINATE))
        {
            return Err(bad(format!(
                "traversed_profile_xz[{k}] lies farther than {MAX_TRUTH_COORDINATE} m from the origin"
            )));
        }
        let mut corners = Vec::new();
        for c in v.get("corners").and_then(|c| c.as_array()).into_iter().flatten() {
            let (Some(x), Some(z), Some(kind), Some(turn)) = (
                c.get("x").and_then(|x| x.as_f64()),
                c.get("z").and_then(|x| x.as_f64()),
                c.get("type").and_then(|x| x.as_str()),
                c.get("signed_turn_deg").and_then(|x| x.as_f64()),
            ) else {
                return Err(bad("each corner needs x, z, type and signed_turn_deg".into()));
            };
            if !(x.abs() <= MAX_TRUTH_COORDINATE && z.abs() <= MAX_TRUTH_COORDINATE && turn.is_finite()) {
                return Err(bad(format!("a corner at ({x}, {z}) turning {turn}° is out of range")));
            }
            let kind = match kind {
                "convex" => CornerKind::Convex,
                "concave" => CornerKind::Concave,
                other => return Err(bad(format!("corner type `{other}` (convex or concave)"))),
            };
            corners.push(Corner { position: Point::new(x, z), kind, turn: turn.to_radians() });
        }
        Ok(Truth { points, corners })
    }
}

/// The `map` block of the metrics JSON.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MapMetrics {
    /// Mean distance from the map polyline to the true surface \[mm\].
    pub mean_error_mm: f64,
    /// Largest distance from the map polyline to the true surface \[mm\].
    pub max_error_mm: f64,
    /// Hausdorff distance between the map polyline and the explored span of the true surface \[mm\].
    pub hausdorff_mm: f64,
    /// True corners in the explored span.
    pub corners_true: usize,
    /// Corners in the map.
    pub corners_found: usize,
    /// True corners matched one-to-one by a map corner within `MATCH_RADIUS`.
    pub corners_matched: usize,
    /// Matched corners of the right kind.
    pub kind_correct: usize,
    /// Largest |turn error| over the matched corners \[deg\].
    pub angle_error_deg_max: f64,
    /// Largest position error over the matched corners \[mm\].
    pub position_error_mm_max: f64,
}

impl MapMetrics {
    /// Whether every figure is finite.
    pub fn is_finite(&self) -> bool {
        [
            self.mean_error_mm,
            self.max_error_mm,
            self.hausdorff_mm,
            self.angle_error_deg_max,
            self.position_error_mm_max,
        ]
        .iter()
        .all(|x| x.is_finite())
    }
}

/// A map corner is matched to a true corner within this distance \[m\].
pub const MATCH_RADIUS: f64 = 0.015;

/// Spacing of the distance samples \[m\].
const STEP: f64 = 0.0005;
/// Most distance samples along one polyline: beyond, the spacing grows.
const MAX_SAMPLES: usize = 2_000_000;
/// The most points a truth file may have.
const MAX_TRUTH_POINTS: usize = 1_000_000;
/// How far from the origin a truth's points may lie \[m\].
const MAX_TRUTH_COORDINATE: f64 = 1_000.0;

fn length(poly: &[Point]) -> f64 {
    poly.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

/// Compares `map` with the true surface `truth` (walked like the run) and its `corners`.
pub fn evaluate(map: &ContourMap, truth: &[Point], corners: &[Corner]) -> MapMetrics {
    let m = map.points();
    if m.len() < 2 || truth.len() < 2 {
        return MapMetrics {
            corners_true: corners.len(),
            corners_found: map.discontinuities.len(),
            ..Default::default()
        };
    }
    // The explored span of the truth: between the nearest points to the map's ends.
    let s0 = arc_param(truth, &m[0]);
    let s1 = arc_param(truth, &m[m.len() - 1]);
    let (s0, s1) = (s0.min(s1), s0.max(s1));
    let span = clip(truth, s0, s1);
    let in_span: Vec<&Corner> = corners
        .iter()
        .filter(|c| {
            let s = arc_param(truth, &c.position);
            s > s0 + 1e-6 && s < s1 - 1e-6
        })
        .collect();

    // Distances through grids over the polylines: the same minima as a scan of every segment,
    // in O(1) each; the sampling step grows on tracks so long that 0.5 mm would be millions.
    let step = |poly: &[Point]| STEP.max(length(poly) / MAX_SAMPLES as f64);
    let near = |poly: &[Point]| -> Box<dyn Fn(&Point) -> f64> {
        if poly.len() < 2 {
            let p = poly.to_vec();
            return Box::new(move |q| distance_to_polyline(&p, q));
        }
        let g = SegmentGrid::new(poly.windows(2).map(|w| (w[0], w[1])).collect());
        Box::new(move |q| g.distance(q))
    };
    let (to_span, to_map) = (near(&span), near(&m));
    let map_samples = resample(&m, step(&m));
    let d_map: Vec<f64> = map_samples.iter().map(to_span).collect();
    let d_truth = resample(&span, step(&span)).iter().map(to_map).fold(0.0, f64::max);
    let max_map = d_map.iter().copied().fold(0.0, f64::max);
    let mean = d_map.iter().sum::<f64>() / d_map.len().max(1) as f64;

    // One-to-one matching, nearest pairs first.
    let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
    for (i, c) in in_span.iter().enumerate() {
        for (j, d) in map.discontinuities.iter().enumerate() {
            let dist = (crate::math::pt(d.position[0], d.position[1]) - c.position).norm();
            if dist <= MATCH_RADIUS {
                pairs.push((dist, i, j));
            }
        }
    }
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (mut used_t, mut used_m) = (vec![false; in_span.len()], vec![false; map.discontinuities.len()]);
    let (mut matched, mut kind_ok, mut angle_err, mut pos_err) = (0, 0, 0.0f64, 0.0f64);
    for (dist, i, j) in pairs {
        if used_t[i] || used_m[j] {
            continue;
        }
        used_t[i] = true;
        used_m[j] = true;
        matched += 1;
        let (t, f) = (in_span[i], &map.discontinuities[j]);
        if t.kind == f.kind {
            kind_ok += 1;
        }
        angle_err = angle_err.max((f.turn_deg - t.turn.abs().to_degrees()).abs());
        pos_err = pos_err.max(dist);
    }
    MapMetrics {
        mean_error_mm: mean * 1e3,
        max_error_mm: max_map * 1e3,
        hausdorff_mm: max_map.max(d_truth) * 1e3,
        corners_true: in_span.len(),
        corners_found: map.discontinuities.len(),
        corners_matched: matched,
        kind_correct: kind_ok,
        angle_error_deg_max: angle_err,
        position_error_mm_max: pos_err * 1e3,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::{Discontinuity, Source, ToolInfo};
    use crate::math::pt;
    use crate::scene::builtin;

    fn map_of(points: &[Point], corners: Vec<Discontinuity>) -> ContourMap {
        let mut m = ContourMap::empty(
            ToolInfo { roller_radius: 0.02, axis_offset: [0.0, -0.1] },
            Source::new("simulation"),
        );
        m.polyline = points.iter().map(|p| [p.x, p.y]).collect();
        m.discontinuities = corners;
        m
    }

    #[test]
    fn the_truth_against_itself_is_perfect() {
        let s = builtin::stool();
        let prof = s.profile();
        let corners = s.corners();
        let found = corners
            .iter()
            .map(|c| Discontinuity {
                position: [c.position.x, c.position.y],
                kind: c.kind,
                turn_deg: c.turn.abs().to_degrees(),
                interior_deg: c.interior().to_degrees(),
                confidence: 1.0,
                t: 0.0,
                vertex: 0,
            })
            .collect();
        let m = evaluate(&map_of(&prof.points, found), &prof.points, &corners);
        assert!(m.hausdorff_mm < 1e-9, "{m:?}");
        assert_eq!((m.corners_true, m.corners_found, m.corners_matched, m.kind_correct), (4, 4, 4, 4));
        assert!(m.angle_error_deg_max < 1e-9);
    }

    #[test]
    fn a_map_1_mm_high_over_a_flat_table() {
        let truth = [pt(0.0, 0.0), pt(1.0, 0.0)];
        let m = evaluate(&map_of(&[pt(0.2, 0.001), pt(0.6, 0.001)], vec![]), &truth, &[]);
        assert!((m.mean_error_mm - 1.0).abs() < 1e-9);
        assert!((m.hausdorff_mm - 1.0).abs() < 1e-9, "only the explored span counts: {m:?}");
    }

    #[test]
    fn a_missed_corner_shows_in_the_hausdorff_distance() {
        // The truth turns up a wall at x = 0.5; the map cuts the corner with a chamfer.
        let truth = [pt(0.0, 0.0), pt(0.5, 0.0), pt(0.5, 0.2)];
        let map = [pt(0.0, 0.0), pt(0.49, 0.0), pt(0.5, 0.01), pt(0.5, 0.2)];
        let m = evaluate(&map_of(&map, vec![]), &truth, &[]);
        let chamfer = 0.01 / 2f64.sqrt() * 1e3;
        assert!((m.hausdorff_mm - chamfer).abs() < 0.3, "{} vs {chamfer}", m.hausdorff_mm);
    }
}
