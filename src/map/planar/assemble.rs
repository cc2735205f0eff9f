//! The map from the segmenter's faces and events, once the stream has ended:
//! 1. faces too short to carry a direction merge the events on both sides;
//! 2. events whose turn (from the fitted directions of the faces on both sides) is under
//!    `min_turn` dissolve into one face with their neighbours;
//! 3. a turn and its opposite turn close together that cancel, each small, are a jog of the
//!    surface narrower than the roller resolves (a hand-held object pushed aside on its hold
//!    against a fixed neighbour), not two corners: they dissolve too;
//! 4. the side of the travel the surface is on is decided;
//! 5. what is left becomes the corners ([`super::corner`]), the curved ends at a concave one met
//!    by their straight runs; the samples felt while wedged in a concave corner are marked as
//!    phantoms;
//! 6. the polyline is assembled face by face, and the map's faces, corners and samples written.

use super::accumulate::{EventAcc, FaceAcc, Kept, Segment};
use super::corner::{corner, signed_turn, Corner};
use super::face::{geometry, Geom, Model};
use super::MapParams;
use crate::geometry::{distance_to_polyline, simplify};
use crate::map::model::{
    round_deg, round_len, round_pt, ContourMap, CornerKind, Discontinuity, Face, FaceShape, MapSample,
};
use crate::math::{angle, tangent_of_normal, Point, Vector};

/// Spacing of the points drawn along an extrapolated arc into a corner \[m\].
const ARC_STEP: f64 = 0.002;
/// Consecutive polyline vertices closer than this are one \[m\].
const SAME_VERTEX: f64 = 1e-7;

/// Builds the map from the alternating segments (face, event, face, …, face).
pub(super) fn build(p: &MapParams, r: f64, segs: Vec<Segment>, kept: &mut [Kept], map: &mut ContourMap) {
    let mut faces: Vec<FaceAcc> = Vec::new();
    let mut events: Vec<EventAcc> = Vec::new();
    for s in segs {
        match s {
            Segment::Face(f) => faces.push(f),
            Segment::Event(e) => events.push(e),
        }
    }
    // faces[k] and faces[k + 1] are on both sides of events[k].
    debug_assert_eq!(faces.len(), events.len() + 1);
    merge_short_faces(&mut faces, &mut events, p);
    let mut geoms = dissolve_shallow_events(&mut faces, &mut events, p);
    dissolve_jogs(&mut faces, &mut events, &mut geoms, p, r);
    let sigma = travel_side(&faces);
    straighten_concave_ends(&mut geoms, sigma);
    let corners: Vec<Corner> =
        events.iter().enumerate().map(|(k, e)| corner(e, &geoms[k], &geoms[k + 1], sigma, p)).collect();
    mark_phantoms(&events, &corners, kept);
    let (polyline, out_faces) = assemble(&faces, &geoms, &corners, p);
    write_map(map, &corners, polyline, out_faces, kept, p);
}

/// Step 1: faces too short to carry a direction merge the events on both sides; at the ends of
/// the run such a face and its event are dropped (no corner can be measured there).
fn merge_short_faces(faces: &mut Vec<FaceAcc>, events: &mut Vec<EventAcc>, p: &MapParams) {
    let short = |f: &FaceAcc| f.length() < p.min_face || f.points.len() < 2;
    while let Some(k) = (1..faces.len().saturating_sub(1)).find(|&k| short(&faces[k])) {
        faces.remove(k);
        let e = events.remove(k);
        events[k - 1].merge(e);
    }
    while faces.len() > 1 && short(&faces[faces.len() - 1]) {
        let last = faces.pop().expect("non-empty");
        events.pop();
        faces.last_mut().expect("non-empty").merge(last);
    }
    while faces.len() > 1 && short(&faces[0]) {
        let mut first = faces.remove(0);
        events.remove(0);
        first.merge(faces.remove(0));
        faces.insert(0, first);
    }
}

/// The turn from the end of face `a` to the start of face `b`, the next \[rad\].
fn turn_between(a: &Geom, b: &Geom) -> Option<f64> {
    match (&a.end, &b.start) {
        (Some(a), Some(b)) => Some(signed_turn(a.dir, b.dir)),
        _ => None,
    }
}

/// Step 2: events that do not turn enough dissolve into one face with their neighbours. Returns
/// the geometry of the faces left.
fn dissolve_shallow_events(faces: &mut Vec<FaceAcc>, events: &mut Vec<EventAcc>, p: &MapParams) -> Vec<Geom> {
    let mut geoms: Vec<Geom> = faces.iter().map(|f| geometry(f, p)).collect();
    while let Some(k) = (0..events.len())
        .find(|&k| turn_between(&geoms[k], &geoms[k + 1]).is_none_or(|t| t.abs() < p.min_turn))
    {
        let b = faces.remove(k + 1);
        events.remove(k);
        faces[k].merge(b);
        geoms.remove(k + 1);
        geoms[k] = geometry(&faces[k], p);
    }
    geoms
}

/// A jog's turns are each smaller than this \[rad\] (45°): a roller of radius r rolling over a
/// rigid step of width w turns by acos(1 − w/r), so this is a step narrower than 0.29 r.
pub(super) const JOG_MAX_TURN: f64 = std::f64::consts::FRAC_PI_4;

/// Step 3: two neighbouring events of opposite turns, each under [`JOG_MAX_TURN`], whose faces
/// before and after are parallel within `min_turn` and offset by at most half the roller's
/// radius, with no more than the roller's diameter `2 r` of face between them, are a jog of the
/// surface, not two corners: the three faces become one (a curve through the jog). (A ramp or a
/// low trapezoid's side offsets its faces by its height, 1.5 cm and more for a face of 3 cm
/// turning 30°: its corners stay.) This is what a hand-held object felt against a fixed neighbour
/// gives: pressed aside by F/k on its hold (5 mm for 10 N on 2000 N/m), its face ends a few
/// millimetres off its neighbour's, and the roller rolls over the step. A rigid step under
/// 0.29 r (6 mm for r = 2 cm) reads the same way: the roller cannot tell its corners.
fn dissolve_jogs(
    faces: &mut Vec<FaceAcc>,
    events: &mut Vec<EventAcc>,
    geoms: &mut Vec<Geom>,
    p: &MapParams,
    r: f64,
) {
    let is_jog = |geoms: &[Geom], faces: &[FaceAcc], k: usize| {
        let (Some(t0), Some(t1)) =
            (turn_between(&geoms[k], &geoms[k + 1]), turn_between(&geoms[k + 1], &geoms[k + 2]))
        else {
            return false;
        };
        let (net, step) = match (&geoms[k].end, &geoms[k + 2].start) {
            (Some(a), Some(b)) => (signed_turn(a.dir, b.dir), (b.at - a.at).perp(&a.dir).abs()),
            _ => return false,
        };
        t0 * t1 < 0.0
            && t0.abs().max(t1.abs()) < JOG_MAX_TURN
            && net.abs() < p.min_turn
            && step <= 0.5 * r
            && faces[k + 1].length() <= 2.0 * r
    };
    while let Some(k) = (0..events.len().saturating_sub(1)).find(|&k| is_jog(geoms, faces, k)) {
        let (b, c) = (faces.remove(k + 1), faces.remove(k + 1));
        events.drain(k..k + 2);
        faces[k].merge(b);
        faces[k].merge(c);
        geoms.drain(k + 1..k + 3);
        geoms[k] = geometry(&faces[k], p);
    }
}

/// Step 4: which side of the travel the surface is on: the right for a left-to-right run over
/// the top of things (1), the left for a mirrored one (−1).
fn travel_side(faces: &[FaceAcc]) -> f64 {
    let side: f64 = faces
        .iter()
        .filter_map(|f| {
            Some((f.last?.axis - f.first?.axis).dot(&tangent_of_normal(f.normal_sum.try_normalize(0.0)?)))
        })
        .sum();
    if side >= 0.0 {
        1.0
    } else {
        -1.0
    }
}

/// Step 5, its first half: the curved ends on both sides of a concave corner are met by their
/// straight runs, when they have them (see [`super::face::End::straightened`]). The kind is
/// [`corner`]'s rule: concave unless the turn is against the side of the travel.
fn straighten_concave_ends(geoms: &mut [Geom], sigma: f64) {
    for k in 0..geoms.len().saturating_sub(1) {
        let (Some(a), Some(b)) = (geoms[k].end, geoms[k + 1].start) else { continue };
        if sigma * signed_turn(a.dir, b.dir) >= 0.0 {
            geoms[k].end = Some(a.straightened());
            geoms[k + 1].start = Some(b.straightened());
        }
    }
}

/// Step 5, its second half: samples taken while wedged in a concave corner are phantoms.
fn mark_phantoms(events: &[EventAcc], corners: &[Corner], kept: &mut [Kept]) {
    for (e, c) in events.iter().zip(corners) {
        if c.kind == CornerKind::Concave {
            for q in kept.iter_mut().filter(|q| q.c.t >= e.first.t && q.c.t <= e.last.t) {
                q.mapped = false;
            }
        }
    }
}

/// Step 6: the polyline, each face from its start (the previous corner, or its first point)
/// through its curve points (curved faces only; extrapolated arcs to concave corners) to its end
/// (the next corner, or its last point); and the map's faces along it.
fn assemble(faces: &[FaceAcc], geoms: &[Geom], corners: &[Corner], p: &MapParams) -> (Vec<Point>, Vec<Face>) {
    let mut polyline: Vec<Point> = Vec::new();
    let mut out_faces = Vec::with_capacity(faces.len());
    for (k, (f, g)) in faces.iter().zip(geoms).enumerate() {
        let (Some(start), Some(end)) = (g.start, g.end) else { continue };
        let prev = (k > 0).then(|| corners[k - 1].position);
        let next = corners.get(k).map(|c| c.position);
        let mut verts = vec![prev.unwrap_or(start.at)];
        if !g.straight {
            if let (Some(c), Model::Circle(circle)) = (prev, start.model) {
                verts.extend(circle.arc_between(&c, &start.at, ARC_STEP));
            }
            verts.extend(behind_convex_corners(
                simplify(&f.points, p.simplify_tolerance),
                k.checked_sub(1).map(|j| &corners[j]).map(|c| (c, start.dir)),
                corners.get(k).map(|c| (c, end.dir)),
            ));
            if let (Some(c), Model::Circle(circle)) = (next, end.model) {
                verts.extend(circle.arc_between(&end.at, &c, ARC_STEP));
            }
        }
        verts.push(next.unwrap_or(end.at));
        let from = if prev.is_some() { polyline.len().saturating_sub(1) } else { polyline.len() };
        for (m, q) in verts.into_iter().enumerate() {
            if m == 0 && prev.is_some() && !polyline.is_empty() {
                continue; // the corner is already the last vertex
            }
            if polyline.last().is_none_or(|l| (l - q).norm() > SAME_VERTEX) {
                polyline.push(q);
            }
        }
        let to = polyline.len() - 1;
        let piece = &polyline[from.min(to)..=to];
        let length: f64 = piece.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
        let rms = (f.points.iter().map(|q| distance_to_polyline(piece, q).powi(2)).sum::<f64>()
            / f.points.len() as f64)
            .sqrt();
        let dir = if piece.len() >= 2 { angle(piece[1] - piece[0]) } else { 0.0 };
        out_faces.push(Face {
            shape: if g.straight { FaceShape::Line } else { FaceShape::Curve },
            from: from.min(to),
            to,
            length: round_len(length),
            direction_deg: round_deg(dir.to_degrees()),
            rms_residual: round_len(rms),
            samples: f.samples,
        });
    }
    (polyline, out_faces)
}

/// A curve's points farther than this behind a convex corner are left out of the polyline \[m\]
/// (the noise floor of a contact point).
const BEHIND: f64 = 1e-4;

/// The points of a curved face without those behind a convex corner at either end: `before`
/// is the corner the face starts at and the face's direction there, `after` the corner it ends
/// at and its direction there. Where the surface shifted while the roller wrapped the edge (a
/// hand-held object turning its displacement F/k with the force, a dent following the force),
/// the contact path crosses itself: the face before ends past the face after's line, and the
/// face after starts above the face before's — a fish tail. The corner is the median of the
/// points that stayed put; the face's points felt before the shift lie behind it and would
/// cross the polyline.
fn behind_convex_corners(
    mut pts: Vec<Point>,
    before: Option<(&Corner, Vector)>,
    after: Option<(&Corner, Vector)>,
) -> Vec<Point> {
    if let Some((c, dir)) = after.filter(|(c, _)| c.kind == CornerKind::Convex) {
        while pts.last().is_some_and(|q| (q - c.position).dot(&dir) > BEHIND) {
            pts.pop();
        }
    }
    if let Some((c, dir)) = before.filter(|(c, _)| c.kind == CornerKind::Convex) {
        let n = pts.iter().take_while(|q| (*q - c.position).dot(&dir) < -BEHIND).count();
        pts.drain(..n);
    }
    pts
}

/// Writes the corners, the polyline, the faces and (when kept) the samples into `map`, rounded
/// as the map format fixes.
fn write_map(
    map: &mut ContourMap,
    corners: &[Corner],
    polyline: Vec<Point>,
    faces: Vec<Face>,
    kept: &[Kept],
    p: &MapParams,
) {
    map.discontinuities = corners
        .iter()
        .enumerate()
        .map(|(k, c)| Discontinuity {
            position: round_pt(c.position),
            kind: c.kind,
            turn_deg: round_deg(c.turn.abs().to_degrees()),
            interior_deg: round_deg(180.0 + c.turn.to_degrees()),
            confidence: (c.confidence * 1e4).round() / 1e4,
            t: (c.t * 1e6).round() / 1e6,
            vertex: faces.get(k).map(|f| f.to).unwrap_or(0),
        })
        .collect();
    map.polyline = polyline.iter().map(|q| round_pt(*q)).collect();
    map.faces = faces;
    if p.keep_samples {
        map.samples = Some(
            kept.iter()
                .map(|k| MapSample {
                    t: (k.c.t * 1e6).round() / 1e6,
                    axis: round_pt(k.c.axis),
                    point: round_pt(k.c.point),
                    normal: [(k.c.normal.x * 1e6).round() / 1e6, (k.c.normal.y * 1e6).round() / 1e6],
                    force: (k.c.force * 1e4).round() / 1e4,
                    mapped: k.mapped,
                })
                .collect(),
        );
    }
}
