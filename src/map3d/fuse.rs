//! Fusing the sweeps into the 3D map. A pure function of the sweep results: they are put in
//! order of their y first, so the map does not depend on the order the sweeps finished.
//!
//! 0. Each sweep's wraps and wedged samples are found on its contacts as measured; then the
//!    dent of each body the ball wraps an edge of is taken out of the contact points
//!    ([`super::dent`]: a wrap's centre circles its edge at r − |F|/k, which gives the body's
//!    compliance 1/k; cardboard dents 3.3 mm at 10 N). Everything after uses the undented
//!    points.
//! 1. Each sweep's 2D vertices become 3D contact points: a 2D point is lifted by the contact
//!    sample whose 2D contact point is nearest to it, moved by that sample's offset from its 2D
//!    to its 3D contact point (a ball on a face sloped in y touches beside the sweep plane, and
//!    its 2D point, made with the in-plane force direction, is off the face by r·(1 − |n_xz|)).
//! 2. The corners, in time order:
//!    - the 2D map's discontinuities; a convex one takes the span of the 3D wraps that are it
//!      (each wrap goes to the nearest corner in time) and is put where that edge crosses the
//!      sweep plane (`crossing`: along the wrap's axis from its middle contact, which lies on
//!      the edge but, on an oblique edge, beside the plane);
//!    - the convex edges the 3D contacts show and the 2D map has not ([`super::wrap`]: an edge
//!      oblique to the sweep is a rounded crest in its plane);
//!    - the concave ones it has not: runs of a wedged ball turning from one surface to another
//!      (`wedges_of`), put where their faces' planes meet.
//!
//!    A wrap about an axis along the sweep planes (`wrap_axis`: a block's vertical corner) is
//!    no corner, and neither is a 2D corner that is such a wrap.
//! 3. Each corner's two faces (`side`): the samples between it (its wrap's span, when it has
//!    one) and the neighbouring corners in time, not wedged, farther than `side_gap` from it
//!    and from the face's corner at its other end, whose 2D point lies on the face's 2D
//!    polyline when any does (a wall met at a slant has its 2D points off it), over
//!    `side_reach` from the nearest. A convex corner's face whose normal is more than
//!    `SIDE_MATCH_DEG` from its wrap's end normal is not its face (`wrap_faces`: a wall lower than
//!    the ball's radius, whose top edge the ball touches straight from the table). A concave
//!    corner (the ball never touches it) is put where the two faces' planes meet, nearest its
//!    lifted 2D position, unless a face curves into it (`MAX_BEND_DEG`, from the 2D polyline or
//!    the 3D normals): then it is left out. Two concave corners in a row with no face between
//!    them are one foot the 2D mapper split (`merge_split_feet`).
//! 4. Corners of neighbouring sweeps (y at most 1.5 spacings apart) of the same kind, within
//!    `link_distance` spacings in x–z — or up to `OBLIQUE_REACH` (6) spacings along a known
//!    direction — and turning less than `link_turn_deg` from the edge so far (or, for the first
//!    link, from the crease direction its faces or its wrap give), and from the new corner's own
//!    crease direction, are linked, nearest pairs first; chains of two sweeps or more are
//!    edges. Their dihedral is 180° minus the angle between the mean 3D normals of the faces
//!    before and after the corners over the linked sweeps, without those more than
//!    `SIDE_MATCH_DEG` off the mean (`consensus`); their confidence the corners' mean times
//!    min(1, (sweeps − 1)/2).
//! 5. The height map ([`super::grid`]; each sweep's row then filled from its own contacts on
//!    flat faces sloped across the sweeps, which lie beside the sweep plane: `fill_row`), its
//!    contours, and the cloud (each sweep's samples thinned to one per `cloud_spacing` of
//!    contact-point travel), from the samples on the surface: not those of a ball wedged
//!    between two surfaces (`wedged`: its centre stands, or moves only along the axis its force
//!    turns about, or it is on the table with its force leaning; its point c − r·n lies in the
//!    gap).

use super::dent::{fit, residual_limit, undent, WrapFit};
use super::grid::{contours, height_map};
use super::model::{Discontinuity3d, Edge3d, Map3d, SweepMap, Tool3dInfo, FORMAT, VERSION};
use super::sweep::{Contact3d, SweepResult};
use super::wrap::{wrap_over, wraps_of, Wrap};
use super::Map3dParams;
use crate::geometry::distance_to_polyline;
use crate::map::model::{round_deg, round_len};
use crate::map::{CornerKind, Source};
use crate::math::{Point, Point3, Vector3};
use crate::robot::Tool;
use std::collections::HashMap;

/// Corners of neighbouring sweeps are linked along a known direction up to this many spacings
/// apart (an edge down to about 10° from the sweeps).
const OBLIQUE_REACH: f64 = 6.0;
/// A concave corner one of whose faces' 2D polylines turns more than this over its first
/// [`BEND_REACH`] \[deg\] is not put in the map: the face curves into the junction (a dome's
/// foot: ~19°; the cusp under a lying cylinder: ~28°), the ball cannot enter it, and the face
/// has no straight run to extend there. Its planes meet 2–4 mm out and 10–20° off
/// (DESIGN-3D.md: dome3d has no crease). A flat face's polyline is straight.
const MAX_BEND_DEG: f64 = 8.0;
/// See [`MAX_BEND_DEG`] \[m\].
const BEND_REACH: f64 = 0.02;
/// Two face normals closer than this do not make a crease direction (nor a line where the
/// planes meet) \[deg\].
const MIN_CREASE_ANGLE_DEG: f64 = 5.0;
/// The cell of the index that lifts 2D points \[m\].
const LIFT_CELL: f64 = 0.002;

/// The faces on both sides of a corner: sums of their samples' normals and points.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Side {
    /// Sum of the unit normals.
    pub normal_sum: Vector3,
    /// Sum of the contact points (as vectors) \[m\].
    pub point_sum: Vector3,
    /// How many samples.
    pub count: usize,
}

impl Side {
    fn add(&mut self, c: &Contact3d) {
        self.normal_sum += c.normal;
        self.point_sum += c.point.coords;
        self.count += 1;
    }

    fn merge(&mut self, o: &Side) {
        self.normal_sum += o.normal_sum;
        self.point_sum += o.point_sum;
        self.count += o.count;
    }

    /// The mean normal, unit, when there are samples.
    pub fn normal(&self) -> Option<Vector3> {
        (self.count > 0 && self.normal_sum.norm() > 0.0).then(|| self.normal_sum.normalize())
    }

    fn centroid(&self) -> Option<Point3> {
        (self.count > 0).then(|| Point3::from(self.point_sum / self.count as f64))
    }
}

/// A corner of a sweep, in 3D, with its faces.
#[derive(Clone, Copy, Debug)]
struct Corner3 {
    position: Point3,
    kind: CornerKind,
    turn_deg: f64,
    confidence: f64,
    before: Side,
    after: Side,
    /// The axis its 3D wrap turned about (the edge's direction, unit), for a convex corner with
    /// one.
    axis: Option<Vector3>,
}

impl Corner3 {
    /// The crease direction its faces give (n_before × n_after, unit), when they differ enough;
    /// else its wrap's axis. Neither when it crosses the sweep planes at an angle whose sine is
    /// under 1/[`OBLIQUE_REACH`]: such a crease (a block's vertical corner, say) is never crossed
    /// by a sweep, and neighbouring sweeps' corners on it are not one edge.
    fn crease_direction(&self) -> Option<Vector3> {
        let faces = || {
            let (a, b) = (self.before.normal()?, self.after.normal()?);
            let u = a.cross(&b);
            (u.norm() > MIN_CREASE_ANGLE_DEG.to_radians().sin()).then(|| u.normalize())
        };
        faces().or(self.axis).filter(|u| u.y.abs() >= 1.0 / OBLIQUE_REACH)
    }
}

/// The axis wrap `w` turns about (unit), when its normals differ enough and it crosses the
/// sweep planes at an angle whose sine is at least 1/[`OBLIQUE_REACH`] (an edge nearer the
/// planes, a block's vertical corner say, is never crossed by a sweep, and its neighbouring
/// sweeps' wraps are not one edge).
fn wrap_axis(c: &[Contact3d], w: &Wrap) -> Option<Vector3> {
    let u = c[w.first].normal.cross(&c[w.last].normal);
    (u.norm() > MIN_CREASE_ANGLE_DEG.to_radians().sin())
        .then(|| u.normalize())
        .filter(|a| a.y.abs() >= 1.0 / OBLIQUE_REACH)
}

/// Finds the contact sample whose 2D point is nearest a 2D point.
struct Lifter<'a> {
    contacts: &'a [Contact3d],
    cells: HashMap<(i64, i64), Vec<u32>>,
}

impl<'a> Lifter<'a> {
    fn new(contacts: &'a [Contact3d]) -> Self {
        let mut cells: HashMap<(i64, i64), Vec<u32>> = HashMap::new();
        for (k, c) in contacts.iter().enumerate() {
            cells.entry(cell(c.planar)).or_default().push(k as u32);
        }
        Lifter { contacts, cells }
    }

    /// The nearest sample to `q` (ties to the earlier), searching rings of cells outward.
    fn nearest(&self, q: Point) -> Option<&'a Contact3d> {
        if self.contacts.is_empty() {
            return None;
        }
        let (ci, cj) = cell(q);
        let mut best: Option<(f64, u32)> = None;
        for ring in 0i64..64 {
            for di in -ring..=ring {
                for dj in -ring..=ring {
                    if di.abs() != ring && dj.abs() != ring {
                        continue;
                    }
                    for &k in self.cells.get(&(ci + di, cj + dj)).into_iter().flatten() {
                        let d = (self.contacts[k as usize].planar - q).norm_squared();
                        if best.is_none_or(|(bd, bk)| d < bd || (d == bd && k < bk)) {
                            best = Some((d, k));
                        }
                    }
                }
            }
            // Everything in the rings so far is within ring·cell; nothing outside is nearer
            // than that.
            if let Some((d, _)) = best {
                if d.sqrt() <= ring as f64 * LIFT_CELL {
                    break;
                }
            }
        }
        let best = best.or_else(|| {
            // Farther than the rings reach: all of them.
            self.contacts
                .iter()
                .enumerate()
                .map(|(k, c)| ((c.planar - q).norm_squared(), k as u32))
                .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)))
        });
        best.map(|(_, k)| &self.contacts[k as usize])
    }

    /// The 3D contact point of the 2D point `q` of a sweep at `y`.
    fn lift(&self, q: Point, y: f64) -> Point3 {
        match self.nearest(q) {
            Some(c) => Point3::new(q.x + c.point.x - c.planar.x, c.point.y, q.y + c.point.z - c.planar.y),
            None => Point3::new(q.x, y, q.y),
        }
    }
}

fn cell(p: Point) -> (i64, i64) {
    ((p.x / LIFT_CELL).floor() as i64, (p.y / LIFT_CELL).floor() as i64)
}

/// The samples of a face beside a corner: those with times in (`lo`, `hi`), at least
/// `side_gap` from `at` and from the face's other corner `far` (the wrap of the edge there
/// would tilt the face: a 30 mm step's wall came out 11° off), with their 2D point within
/// `side_tolerance` of `face` (when given), over `side_reach` from the nearest of them.
fn side(
    contacts: &[Contact3d],
    (lo, hi): (f64, f64),
    at: &Point3,
    far: Option<&Point3>,
    face: Option<&[Point]>,
    wedged: &[bool],
    p: &Map3dParams,
) -> Side {
    let mut out = Side::default();
    let from = contacts.partition_point(|c| c.t <= lo);
    let to = contacts.partition_point(|c| c.t < hi).max(from);
    let on: Vec<(&Contact3d, f64)> = contacts[from..to]
        .iter()
        .zip(&wedged[from..to])
        .filter(|(_, w)| !**w)
        .map(|(c, _)| (c, (c.point - at).norm()))
        .filter(|(c, dist)| {
            *dist >= p.side_gap
                && far.is_none_or(|f| (c.point - f).norm() >= p.side_gap)
                && face.is_none_or(|f| distance_to_polyline(f, &c.planar) <= p.side_tolerance)
        })
        .collect();
    if on.is_empty() && face.is_some() {
        // None on the face's 2D polyline: a wall met at a slant, whose 2D points lie off the
        // polyline the 2D mapper drew from corner to corner. The samples not wedged are its.
        return side(contacts, (lo, hi), at, far, None, wedged, p);
    }
    let nearest = on.iter().map(|x| x.1).fold(f64::INFINITY, f64::min);
    for (c, dist) in on {
        if dist <= nearest + p.side_reach {
            out.add(c);
        }
    }
    out
}

/// How far the 2D polyline of a face turns over its first [`BEND_REACH`] from the corner at its
/// start (`from_start`) or its end \[deg\]: the sum of the turns at its vertices there (0 on a
/// straight face; 20 mm / R on an arc of radius R).
fn turn_near(face: &[Point], from_start: bool) -> f64 {
    let pts: Vec<Point> = if from_start { face.to_vec() } else { face.iter().rev().copied().collect() };
    let (mut run, mut turn) = (0.0, 0.0);
    for w in pts.windows(3) {
        run += (w[1] - w[0]).norm();
        if run > BEND_REACH {
            break;
        }
        let (u, v) = (w[1] - w[0], w[2] - w[1]);
        if u.norm() > 0.0 && v.norm() > 0.0 {
            turn += u.perp(&v).atan2(u.dot(&v)).abs();
        }
    }
    turn.to_degrees()
}

/// The 2D polyline of the face of `m` that ends (`end`) or starts at vertex `v`.
fn face_at(m: &crate::map::ContourMap, v: usize, end: bool) -> Option<Vec<Point>> {
    let f = m.faces.iter().find(|f| if end { f.to == v } else { f.from == v })?;
    let to = f.to.min(m.polyline.len().checked_sub(1)?);
    Some(m.polyline[f.from.min(to)..=to].iter().map(|q| Point::new(q[0], q[1])).collect())
}

/// The point nearest `q` on the line where the planes of the faces `a` and `b` meet, when they
/// are not near parallel.
fn planes_meet(a: &Side, b: &Side, q: &Point3) -> Option<Point3> {
    let (na, nb) = (a.normal()?, b.normal()?);
    let (pa, pb) = (a.centroid()?, b.centroid()?);
    let u = na.cross(&nb);
    if u.norm() < MIN_CREASE_ANGLE_DEG.to_radians().sin() {
        return None;
    }
    let (ha, hb) = (na.dot(&pa.coords), nb.dot(&pb.coords));
    let x0 = (nb.cross(&u) * ha + u.cross(&na) * hb) / u.norm_squared();
    let t = (q.coords - x0).dot(&u) / u.norm_squared();
    Some(Point3::from(x0 + u * t))
}

/// A corner of a sweep before its faces are fitted: from the 2D map (its discontinuity, with
/// the span of the 3D wraps that are it, for a convex one), from a 3D wrap, or from a run of
/// wedged samples (a concave corner the 2D map has not).
enum Found {
    Planar(usize, Option<Wrap>),
    Wrap(Wrap),
    Wedge(Wedge),
}

/// A run of samples of a ball wedged between two surfaces, turning from one to the other.
#[derive(Clone, Copy, Debug)]
pub(super) struct Wedge {
    /// Index of its first sample.
    pub first: usize,
    /// Index of its last sample.
    pub last: usize,
    /// The turn from the sample before it to the one after it \[rad\].
    pub turn: f64,
}

/// Runs of wedged samples (gaps of up to [`WEDGE_GAP`] samples bridged) whose normal turns at
/// least `min_turn` from the sample before the run to the one after it.
pub(super) fn wedges_of(contacts: &[Contact3d], wedged: &[bool], min_turn: f64) -> Vec<Wedge> {
    let mut out: Vec<Wedge> = Vec::new();
    let mut k = 0;
    while k < contacts.len() {
        if !wedged[k] {
            k += 1;
            continue;
        }
        let first = k;
        let mut last = k;
        while k < contacts.len() && k <= last + WEDGE_GAP {
            if wedged[k] {
                last = k;
            }
            k += 1;
        }
        let (a, b) = (first.saturating_sub(1), (last + 1).min(contacts.len() - 1));
        let turn = angle_deg(&contacts[a].normal, &contacts[b].normal).to_radians();
        if turn >= min_turn {
            out.push(Wedge { first, last, turn });
        }
        k = last + 1;
    }
    out
}

/// Wedged runs this many samples apart are one (force noise breaks a wedge's run).
const WEDGE_GAP: usize = 5;
/// A convex corner's face whose mean normal is more than this from the normal its wrap starts
/// (or ends) with is not the face the ball wrapped from (or to) \[deg\]: the ball met the edge
/// from another surface (a wall lower than the ball's radius, whose top edge it touches straight
/// from the table), and the face's samples are left out of the edge's dihedral. An edge's
/// corners' faces this far from their mean are left out of it too ([`consensus`]).
const SIDE_MATCH_DEG: f64 = 10.0;

/// Where the edge a wrap `w` is on crosses the sweep plane at `y`: along the turn's `axis`
/// ([`wrap_axis`], the edge's direction) from the wrap's middle contact, which lies on the
/// edge but, on an oblique edge, beside the plane (the contact slides along the edge while the
/// ball wraps it) — but no farther than the wrap's contacts reach along the axis: the edge is
/// known to be there, and may end before the plane. (It fell back to the middle whenever the
/// plane lay beyond the wrap's whole extent: an edge at 20° to the sweeps, crossed by three of
/// them, came out between points 10 mm beside their planes, covering 30% of the crease.)
fn crossing(c: &[Contact3d], w: &Wrap, axis: &Vector3, y: f64) -> Point3 {
    let mid = c[w.middle].point;
    let along = |k: usize| axis.dot(&(c[k].point - mid));
    let (a, b) = (along(w.first), along(w.last));
    mid + axis * ((y - mid.y) / axis.y).clamp(a.min(b), a.max(b))
}

/// The faces `before` and `after` of a convex corner with wrap `w`, each kept only when its
/// normal is within [`SIDE_MATCH_DEG`] of the normal the wrap starts (ends) with, else no
/// samples: it is not the face the ball wrapped from (to).
fn wrap_faces(c: &[Contact3d], w: &Wrap, before: Side, after: Side) -> (Side, Side) {
    let matching = |side: Side, end: &Vector3| match side.normal() {
        Some(n) if angle_deg(&n, end) > SIDE_MATCH_DEG => Side::default(),
        _ => side,
    };
    (matching(before, &c[w.first].normal), matching(after, &c[w.last].normal))
}

/// How far the 3D normals of the face samples of `range` turn over [`BEND_REACH`] from the
/// corner at `at` \[deg\]: between the nearest one and the farthest within the reach (0 on a
/// flat face, with force noise; 20 mm / R on a face curved with radius R).
fn bend_3d(contacts: &[Contact3d], range: std::ops::Range<usize>, wedged: &[bool], at: &Point3) -> f64 {
    let near: Vec<(f64, &Contact3d)> = contacts[range.clone()]
        .iter()
        .zip(&wedged[range])
        .filter(|(_, w)| !**w)
        .map(|(c, _)| ((c.point - at).norm(), c))
        .filter(|(d, _)| *d <= BEND_REACH)
        .collect();
    let nearest = near.iter().min_by(|a, b| a.0.total_cmp(&b.0));
    let farthest = near.iter().max_by(|a, b| a.0.total_cmp(&b.0));
    match (nearest, farthest) {
        (Some(a), Some(b)) => angle_deg(&a.1.normal, &b.1.normal),
        _ => 0.0,
    }
}

/// What is found on a sweep's contacts as measured (c − r·n), before the dent is taken out:
/// its wraps, its wedged samples (a wedged ball's centre stands still; its normal mixes two
/// faces, so it is on neither), and the compliance fits of the wraps of an edge the sweeps
/// cross with the ball on that edge alone.
struct SweepWraps {
    wraps: Vec<Wrap>,
    wedged: Vec<bool>,
    fits: Vec<WrapFit>,
}

impl SweepWraps {
    fn new(s: &SweepResult, r: f64, p: &Map3dParams) -> Self {
        let c = &s.contacts;
        let wraps = wraps_of(c, r, p.map.signature, p.map.min_turn);
        let fits = wraps
            .iter()
            .filter(|w| {
                wrap_axis(c, w).is_some() && !c[w.first..=w.last].iter().any(|k| on_table_and_more(k, r))
            })
            .filter_map(|w| fit(c, w))
            .collect();
        SweepWraps { wedged: wedged(c, r), wraps, fits }
    }
}

/// One sweep in 3D: its polyline lifted, its corners with their faces (in time order), which
/// contacts are on the surface (not wedged between two surfaces, or wrapping an edge), and its
/// contacts with the dent of soft bodies taken out ([`super::dent`]).
fn lift_sweep(s: &SweepResult, found: &SweepWraps, limit: f64, tool: &Tool, p: &Map3dParams) -> Lifted {
    let m = &s.map;
    let r = tool.radius;
    let raw = &s.contacts;
    let (wraps, wedged) = (&found.wraps, &found.wedged[..]);
    let undented = {
        let concave: Vec<f64> =
            m.discontinuities.iter().filter(|d| d.kind == CornerKind::Concave).map(|d| d.t).collect();
        undent(raw, &found.fits, limit, wedged, &concave, r)
    };
    let c = &undented[..];
    let lifter = Lifter::new(c);
    let mut polyline: Vec<Point3> =
        m.polyline.iter().map(|q| lifter.lift(Point::new(q[0], q[1]), s.y)).collect();
    let lifted: Vec<Point3> = m
        .discontinuities
        .iter()
        .map(|d| lifter.lift(Point::new(d.position[0], d.position[1]), s.y))
        .collect();
    // A wrap the 2D map has as a convex corner is that corner.
    let is = |w: &Wrap, j: usize| {
        let (d, at) = (&m.discontinuities[j], &lifted[j]);
        let (t0, t1) = (c[w.first].t, c[w.last].t);
        d.kind == CornerKind::Convex
            && ((t0 - p.map.max_gap..=t1 + p.map.max_gap).contains(&d.t)
                || (c[w.middle].point - at).norm() < SAME_CORNER)
    };
    // The corner a wrap is, when it is one: of those it could be, the nearest in time.
    let owner = |w: &Wrap| {
        let t = c[w.middle].t;
        (0..lifted.len()).filter(|&j| is(w, j)).min_by(|&a, &b| {
            (m.discontinuities[a].t - t).abs().total_cmp(&(m.discontinuities[b].t - t).abs())
        })
    };
    let owners: Vec<Option<usize>> = wraps.iter().map(owner).collect();
    // The span of the wraps that are corner j.
    let span = |j: usize| {
        let (first, last) = wraps.iter().zip(&owners).filter(|(_, o)| **o == Some(j)).fold(
            None,
            |acc: Option<(usize, usize)>, (w, _)| {
                Some(acc.map_or((w.first, w.last), |(a, b)| (a.min(w.first), b.max(w.last))))
            },
        )?;
        Some(wrap_over(c, first, last))
    };
    // (start time, end time, what).
    let mut found: Vec<(f64, f64, Found)> = m
        .discontinuities
        .iter()
        .enumerate()
        .map(|(j, d)| {
            // Its faces lie outside its wrap (whose contacts slide along an oblique edge,
            // beyond side_gap of the corner, while their normals turn).
            let w = span(j);
            let (t0, t1) = w.map_or((d.t, d.t), |w| (d.t.min(c[w.first].t), d.t.max(c[w.last].t)));
            (t0, t1, Found::Planar(j, w))
        })
        .collect();
    for (w, _) in wraps.iter().zip(&owners).filter(|(_, o)| o.is_none()) {
        found.push((c[w.first].t, c[w.last].t, Found::Wrap(*w)));
    }
    // A wedge the 2D map has as a concave corner is that corner.
    let in_planar = |w: &Wedge| {
        let (t0, t1) = (c[w.first].t - p.map.max_gap, c[w.last].t + p.map.max_gap);
        m.discontinuities.iter().any(|d| d.kind == CornerKind::Concave && (t0..=t1).contains(&d.t))
    };
    for w in wedges_of(c, wedged, p.map.min_turn).into_iter().filter(|w| !in_planar(w)) {
        found.push((c[w.first].t, c[w.last].t, Found::Wedge(w)));
    }
    found.sort_by(|a, b| a.0.total_cmp(&b.0));
    // Where each corner is before its faces are fitted.
    let anchor = |f: &Found| match f {
        Found::Planar(j, _) => lifted[*j],
        Found::Wrap(w) => c[w.middle].point,
        Found::Wedge(w) => c[(w.first + w.last) / 2].point,
    };
    let anchors: Vec<Point3> = found.iter().map(|f| anchor(&f.2)).collect();
    let mut corners = Vec::with_capacity(found.len());
    for (k, (t0, t1, what)) in found.iter().enumerate() {
        let lo = k.checked_sub(1).map_or(f64::NEG_INFINITY, |j| found[j].1);
        let hi = found.get(k + 1).map_or(f64::INFINITY, |f| f.0);
        let (prev, next) = (k.checked_sub(1).map(|j| &anchors[j]), anchors.get(k + 1));
        let corner = match what {
            Found::Planar(j, wrap) => {
                let axis = match wrap {
                    Some(w) => match wrap_axis(c, w) {
                        Some(a) => Some(a),
                        None => continue, // its wrap turns about an axis along the sweep planes
                    },
                    None => None,
                };
                let d = &m.discontinuities[*j];
                let mut at = lifted[*j];
                let before = side(c, (lo, *t0), &at, prev, face_at(m, d.vertex, true).as_deref(), wedged, p);
                let after = side(c, (*t1, hi), &at, next, face_at(m, d.vertex, false).as_deref(), wedged, p);
                let (before, after) = match (wrap, &axis) {
                    (Some(w), Some(a)) => {
                        // The ball's contact point stays on the edge while it wraps it: the
                        // wrap's middle is on the crease (the 2D corner, lifted, is not where an
                        // oblique edge is: its faces' 2D lines are offset by r(1/|n_xz| − 1)).
                        at = crossing(c, w, a, s.y);
                        wrap_faces(c, w, before, after)
                    }
                    _ => (before, after),
                };
                if d.kind == CornerKind::Concave {
                    let bend = |end: bool| face_at(m, d.vertex, end).map_or(0.0, |f| turn_near(&f, !end));
                    if bend(true).max(bend(false)) > MAX_BEND_DEG {
                        continue; // a face curving into the junction: nowhere to put it
                    }
                    if let Some(q) = planes_meet(&before, &after, &at) {
                        at = q;
                    }
                }
                if let Some(v) = polyline.get_mut(d.vertex) {
                    *v = at;
                }
                Corner3 {
                    position: at,
                    kind: d.kind,
                    turn_deg: d.turn_deg,
                    confidence: d.confidence,
                    before,
                    after,
                    axis,
                }
            }
            Found::Wrap(w) => {
                let Some(axis) = wrap_axis(c, w) else {
                    continue; // an edge along the sweep planes (a block's vertical corner)
                };
                let before = side(c, (lo, *t0), &c[w.first].point, prev, None, wedged, p);
                let after = side(c, (*t1, hi), &c[w.last].point, next, None, wedged, p);
                let (before, after) = wrap_faces(c, w, before, after);
                Corner3 {
                    position: crossing(c, w, &axis, s.y),
                    kind: CornerKind::Convex,
                    turn_deg: round_deg(w.turn.to_degrees()),
                    confidence: round_deg((w.turn / (2.0 * p.map.min_turn)).min(1.0)),
                    before,
                    after,
                    axis: Some(axis),
                }
            }
            Found::Wedge(w) => {
                let at = anchors[k];
                let (from, to) = (c.partition_point(|x| x.t <= lo), c.partition_point(|x| x.t < hi));
                let bend = bend_3d(c, from.min(w.first)..w.first, wedged, &at).max(bend_3d(
                    c,
                    w.last + 1..to.max(w.last + 1),
                    wedged,
                    &at,
                ));
                if bend > MAX_BEND_DEG {
                    continue; // a face curving into the junction
                }
                let before = side(c, (lo, *t0), &at, prev, None, wedged, p);
                let after = side(c, (*t1, hi), &at, next, None, wedged, p);
                let Some(q) = planes_meet(&before, &after, &at) else { continue };
                Corner3 {
                    position: q,
                    kind: CornerKind::Concave,
                    turn_deg: round_deg(w.turn.to_degrees()),
                    confidence: round_deg((w.turn / (2.0 * p.map.min_turn)).min(1.0)),
                    before,
                    after,
                    axis: None,
                }
            }
        };
        corners.push(corner);
    }
    let corners = merge_split_feet(corners);
    let mut on: Vec<bool> = wedged.iter().map(|w| !w).collect();
    for w in wraps {
        on[w.first..=w.last].iter_mut().for_each(|x| *x = true);
    }
    // A wrap about a block's vertical corner from the table is a mixture of two contacts.
    for (x, k) in on.iter_mut().zip(raw) {
        *x &= !on_table_and_more(k, r);
    }
    (polyline, corners, on, undented)
}

/// Two concave corners in a row with no face between them (the first's after-face and the
/// second's before-face empty: all the samples between are of the wedged ball) are one foot
/// the 2D mapper split in two, each turn part of it (a wall met at 30°: 19° and 71°). They
/// become one corner where the faces before the first and after the second meet, or none when
/// those do not meet.
fn merge_split_feet(corners: Vec<Corner3>) -> Vec<Corner3> {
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

/// The normals a wedge is judged over lie this far each side of a sample's \[deg\] …
const WEDGE_HALF_TURN_DEG: f64 = 2.5;
/// … looked for among this many samples each side.
const WEDGE_WINDOW: usize = 200;
/// A ball is wedged when, while its force turns by φ, its centre moves across the turn's axis
/// by less than this times r·φ (on a face it moves (R + r)·φ across, R the face's radius of
/// curvature; over a convex edge r·φ).
const WEDGE_SLIP: f64 = 0.25;

/// Which contacts are of a ball wedged between two surfaces (in a concave corner, the cusp
/// under a lying cylinder, or the foot of a wall it slides along): its force turns from one
/// surface's normal towards the other's about their crease, and its centre can only move along
/// that crease, the turn's axis. Its point p = c − r·n then lies in the gap, off both surfaces
/// by up to r·(1 − cos(θ/2)). For contact k the turn is taken between the nearest samples
/// before and after it whose normals are [`WEDGE_HALF_TURN_DEG`] from its own. And a ball on
/// the table (DESIGN-3D.md: the plane z = 0; its centre at most [`ON_TABLE`] above r) whose
/// force leans more than [`TABLE_TILT_DEG`] from the vertical touches something else too (a
/// block's vertical corner it passes beside: neither test above sees it, the centre moves on
/// while the force turns about a vertical axis).
pub(super) fn wedged(contacts: &[Contact3d], r: f64) -> Vec<bool> {
    let centre = |c: &Contact3d| c.point + c.normal * r;
    let min_cos = WEDGE_HALF_TURN_DEG.to_radians().cos();
    let n = contacts.len();
    let still = held_still(contacts, r);
    let turns = super::turns::Turns::new(contacts);
    (0..n)
        .map(|k| {
            if still[k] || on_table_and_more(&contacts[k], r) {
                return true;
            }
            let lo = turns.last_before(k, WEDGE_WINDOW, min_cos);
            let hi = turns.first_after(k, WEDGE_WINDOW, min_cos);
            let (Some(lo), Some(hi)) = (lo, hi) else { return false };
            let (a, b) = (&contacts[lo], &contacts[hi]);
            let axis = a.normal.cross(&b.normal);
            let phi = axis.norm().atan2(a.normal.dot(&b.normal));
            let Some(axis) = axis.try_normalize(1e-12) else { return false };
            let d = centre(b) - centre(a);
            (d - axis * axis.dot(&d)).norm() <= WEDGE_SLIP * r * phi
        })
        .collect()
}

/// Whether the ball of contact `c` is on the table and touching something else as well (see
/// [`wedged`]).
fn on_table_and_more(c: &Contact3d, r: f64) -> bool {
    (c.point + c.normal * r).z <= r + ON_TABLE && c.normal.z < TABLE_TILT_DEG.to_radians().cos()
}

/// A ball whose centre is at most this above the tool's radius is on the table \[m\] (10 N
/// dents wood by 0.1 mm; a softer table by more, which is still on it).
const ON_TABLE: f64 = 0.0003;
/// … and its force, alone, is vertical within force noise (well under a degree): leaning more
/// than this it touches something else as well \[deg\].
const TABLE_TILT_DEG: f64 = 2.0;

/// A ball whose centre stays within this \[m\] …
const WEDGE_STILL: f64 = 0.0005;
/// … while its force turns by at least this is wedged \[deg\] (force noise turns it by well
/// under a degree; a wedge by the corner's whole turn).
const WEDGE_TURN_DEG: f64 = 5.0;

/// The contacts of a ball held still in a corner (part of [`wedged`]): over the contacts next
/// to it in time whose centres lie within [`WEDGE_STILL`] of its own, the normal turns by
/// [`WEDGE_TURN_DEG`] or more.
fn held_still(contacts: &[Contact3d], r: f64) -> Vec<bool> {
    let centre = |c: &Contact3d| c.point + c.normal * r;
    let min_cos = WEDGE_TURN_DEG.to_radians().cos();
    (0..contacts.len())
        .map(|k| {
            let c = centre(&contacts[k]);
            let still = |j: &usize| (centre(&contacts[*j]) - c).norm() <= WEDGE_STILL;
            let lo = (0..k).rev().take_while(still).last().unwrap_or(k);
            let hi = (k + 1..contacts.len()).take_while(still).last().unwrap_or(k);
            contacts[lo].normal.dot(&contacts[hi].normal) <= min_cos
        })
        .collect()
}

/// The angle between two vectors \[deg\].
fn angle_deg(a: &Vector3, b: &Vector3) -> f64 {
    a.cross(b).norm().atan2(a.dot(b)).to_degrees()
}

/// A sweep lifted: its 3D polyline, its corners, which of its contacts are on the surface, its
/// contacts undented.
type Lifted = (Vec<Point3>, Vec<Corner3>, Vec<bool>, Vec<Contact3d>);

/// A chain of linked corners: (sweep index in y order, corner index).
type Chain = Vec<(usize, usize)>;

/// Links the corners of neighbouring sweeps into chains (see the module doc, step 4).
fn link(ys: &[f64], corners: &[Vec<Corner3>], p: &Map3dParams) -> Vec<Chain> {
    let mut done: Vec<Chain> = Vec::new();
    let mut open: Vec<Chain> = Vec::new();
    let max_turn = p.link_turn_deg;
    for j in 0..corners.len() {
        let mut next_open: Vec<Chain> = Vec::new();
        let mut taken = vec![false; corners[j].len()];
        let neighbour = j > 0 && (ys[j] - ys[j - 1]).abs() <= 1.5 * p.spacing;
        if neighbour {
            let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
            for (ci, chain) in open.iter().enumerate() {
                let &(sj, sk) = chain.last().expect("chains are not empty");
                let a = &corners[sj][sk];
                for (bk, b) in corners[j].iter().enumerate() {
                    let step = b.position - a.position;
                    let xz = step.x.hypot(step.z);
                    if b.kind != a.kind || step.norm() == 0.0 || step.norm() > OBLIQUE_REACH * p.spacing {
                        continue;
                    }
                    // The direction the edge has so far, or the one its first corner's faces give.
                    let along = if chain.len() >= 2 {
                        let (pj, pk) = chain[chain.len() - 2];
                        Some(a.position - corners[pj][pk].position)
                    } else {
                        a.crease_direction()
                    };
                    let consistent = along.is_none_or(|u| {
                        let t = angle_deg(&step, &u);
                        // A chain's direction has a sense; a crease direction from faces has none.
                        (if chain.len() >= 2 { t } else { t.min(180.0 - t) }) <= max_turn
                    }) && b.crease_direction().is_none_or(|u| {
                        // Nor across the crease the new corner's own faces give.
                        let t = angle_deg(&step, &u);
                        t.min(180.0 - t) <= max_turn
                    });
                    // Beyond link_distance in x–z only along a known direction (an edge at a
                    // small angle to the sweeps: 27 mm per 10 mm spacing at 20°).
                    if consistent && (xz <= p.link_distance * p.spacing || along.is_some()) {
                        pairs.push((step.norm(), ci, bk));
                    }
                }
            }
            pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
            let mut used = vec![false; open.len()];
            for (_, ci, bk) in pairs {
                if used[ci] || taken[bk] {
                    continue;
                }
                used[ci] = true;
                taken[bk] = true;
                let mut chain = std::mem::take(&mut open[ci]);
                chain.push((j, bk));
                next_open.push(chain);
            }
        }
        done.extend(open.into_iter().filter(|c| !c.is_empty()));
        for (bk, t) in taken.iter().enumerate() {
            if !t {
                next_open.push(vec![(j, bk)]);
            }
        }
        next_open.sort();
        open = next_open;
    }
    done.extend(open);
    done.retain(|c| c.len() >= 2);
    done.sort();
    done
}

/// The faces of one side of an edge's corners, merged: all of them, then again without those
/// whose normal is more than [`SIDE_MATCH_DEG`] from the mean (a corner where the ball met
/// another surface: at the foot of the yawed house's gable edge it wrapped the house's
/// vertical corner, and one sweep in six put the gable edge 2.3° off).
fn consensus<'a>(sides: impl Iterator<Item = &'a Side> + Clone) -> Side {
    let mut all = Side::default();
    for s in sides.clone() {
        all.merge(s);
    }
    let Some(mean) = all.normal() else { return all };
    let mut kept = Side::default();
    for s in sides.filter(|s| s.normal().is_some_and(|n| angle_deg(&n, &mean) <= SIDE_MATCH_DEG)) {
        kept.merge(s);
    }
    if kept.count > 0 {
        kept
    } else {
        all
    }
}

/// An edge from a chain.
fn edge(chain: &Chain, corners: &[Vec<Corner3>]) -> Edge3d {
    let cs: Vec<&Corner3> = chain.iter().map(|&(j, k)| &corners[j][k]).collect();
    let before = consensus(cs.iter().map(|c| &c.before));
    let after = consensus(cs.iter().map(|c| &c.after));
    let dihedral = match (before.normal(), after.normal()) {
        (Some(a), Some(b)) => 180.0 - angle_deg(&a, &b),
        // No face samples: the in-sweep turn is all there is.
        _ => 180.0 - cs.iter().map(|c| c.turn_deg).sum::<f64>() / cs.len() as f64,
    };
    let (first, last) = (cs[0].position, cs[cs.len() - 1].position);
    let d = last - first;
    let direction = if d.norm() > 0.0 { d.normalize() } else { Vector3::zeros() };
    let conf = cs.iter().map(|c| c.confidence).sum::<f64>() / cs.len() as f64;
    let span = ((cs.len() - 1) as f64 / 2.0).min(1.0);
    Edge3d {
        kind: cs[0].kind,
        points: cs.iter().map(|c| round_p3(&c.position)).collect(),
        dihedral_deg: round_deg(dihedral.clamp(0.0, 180.0)),
        direction: round_p3(&Point3::from(direction)),
        sweeps: chain.iter().map(|x| x.0).collect(),
        confidence: round_deg((conf * span).clamp(0.0, 1.0)),
    }
}

fn round_p3(p: &Point3) -> [f64; 3] {
    [round_len(p.x), round_len(p.y), round_len(p.z)]
}

/// The order of the sweeps: by y, then by their first contact's time and their sizes (two
/// sweeps alike in all of these are interchangeable).
fn order(sweeps: &[SweepResult]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..sweeps.len()).collect();
    let key = |s: &SweepResult| {
        (s.y, s.contacts.first().map_or(0.0, |c| c.t), s.contacts.len(), s.map.polyline.len())
    };
    idx.sort_by(|&a, &b| {
        let (ka, kb) = (key(&sweeps[a]), key(&sweeps[b]));
        ka.0.total_cmp(&kb.0).then(ka.1.total_cmp(&kb.1)).then(ka.2.cmp(&kb.2)).then(ka.3.cmp(&kb.3))
    });
    idx
}

/// A contact is on a flat face ([`steady`]: it fills a node from another row, and comes first
/// in its own cell) only when the normals this many samples before and after it (about 5 mm of
/// travel) are within [`FILL_STEADY_DEG`] of its own: on a face flat enough (radius of
/// curvature over 140 mm) that its tangent plane, carried the up to r to the node, stays within
/// r²/2R = 1.4 mm of it. (A wrap's tangent plane, or a dome's, would be off by millimetres.)
const FILL_STEADY: usize = 50;
/// See [`FILL_STEADY`] \[deg\].
const FILL_STEADY_DEG: f64 = 2.0;

/// Whether contact `k` of `contacts` is on a flat face: the normals [`FILL_STEADY`] samples
/// before and after it within [`FILL_STEADY_DEG`] of its own.
fn steady(contacts: &[Contact3d], k: usize) -> bool {
    let min_cos = FILL_STEADY_DEG.to_radians().cos();
    let n = contacts[k].normal;
    let (a, b) = (k.checked_sub(FILL_STEADY), contacts.get(k + FILL_STEADY));
    a.is_some_and(|a| contacts[a].normal.dot(&n) >= min_cos) && b.is_some_and(|b| b.normal.dot(&n) >= min_cos)
}

/// Fills the empty nodes of the height map's row at the sweep's `y` from the sweep's own
/// `contacts` seen from above (n_z ≥ [`super::grid::STEEP_NZ`]) that lie beyond half a row
/// spacing (and within r) of the row: the one nearest the node in x (within half a node
/// spacing), by its tangent plane. On a face sloped across the sweeps the
/// contact lies r·n_y beside the sweep plane, beyond half a row spacing when |n_y| > 0.25 (a
/// roof sloped 37° across the sweeps: 11.6 mm), and falls in the next row's cell; the end
/// rows had none (the yawed house: 10% of its touchable nodes empty). Nodes with a value keep
/// it.
fn fill_row(h: &mut super::model::HeightMap, y: f64, contacts: &[Contact3d], r: f64) {
    let j = ((y - h.y0) / h.dy).round();
    if !(j >= 0.0 && (j as usize) < h.ny) || h.nx == 0 {
        return;
    }
    let (row, yj) = (j as usize, h.y0 + j * h.dy);
    let mut best: Vec<Option<(f64, f64)>> = vec![None; h.nx];
    // Only the contacts that fell out of the row's cells (on a face sloped across the sweeps),
    // and on a flat face: their normal the same as those FILL_STEADY samples before and after.
    let out_of_row = |k: &usize| {
        let c = &contacts[*k];
        let off = (c.point.y - yj).abs();
        c.normal.z >= super::grid::STEEP_NZ && off > h.dy / 2.0 && off <= r && steady(contacts, *k)
    };
    for c in (0..contacts.len()).filter(out_of_row).map(|k| &contacts[k]) {
        let i = ((c.point.x - h.x0) / h.dx).round();
        if !(i >= 0.0 && (i as usize) < h.nx) || h.z[row][i as usize].is_some() {
            continue;
        }
        let (i, (p, n)) = (i as usize, (c.point, c.normal));
        let x = h.x0 + i as f64 * h.dx;
        let z = p.z - (n.x * (x - p.x) + n.y * (yj - p.y)) / n.z;
        let d = (p.x - x).abs();
        if best[i].is_none_or(|b| d < b.0) {
            best[i] = Some((d, z));
        }
    }
    for (slot, b) in h.z[row].iter_mut().zip(best) {
        if let (None, Some((_, z))) = (*slot, b) {
            *slot = Some(round_len(z));
        }
    }
}

/// Contact samples thinned to one per `spacing` of contact-point travel: \[x, y, z, nx, ny, nz\].
fn thin(contacts: &[Contact3d], spacing: f64, out: &mut Vec<[f64; 6]>) {
    let mut last: Option<Point3> = None;
    for c in contacts {
        if last.is_none_or(|l| (c.point - l).norm() >= spacing) {
            last = Some(c.point);
            let (p, n) = (c.point, c.normal);
            out.push([p.x, p.y, p.z, n.x, n.y, n.z].map(round_len));
        }
    }
}

/// A wrap this close to a convex corner of the 2D map is that corner \[m\] (at 3 mm, an unseen
/// scene of yawed blocks and ridges, `tests/scenes3d/tent.json`, matched 11 of its 17 crossed
/// creases with Method 1 instead of 15: one crease found twice, as a corner and as a wrap).
const SAME_CORNER: f64 = 0.016;

/// The 3D map of the sweeps of a scan, felt with `tool`, from `samples` sensor samples. The
/// sweeps may come in any order: the map is the same (to the byte in JSON).
pub fn fuse(
    tool: &Tool,
    sweeps: &[SweepResult],
    params: &Map3dParams,
    samples: u64,
    source: Source,
) -> Map3d {
    let sorted: Vec<&SweepResult> = order(sweeps).into_iter().map(|k| &sweeps[k]).collect();
    let found: Vec<SweepWraps> = sorted.iter().map(|s| SweepWraps::new(s, tool.radius, params)).collect();
    let limit = residual_limit(found.iter().flat_map(|f| &f.fits)).unwrap_or(0.0);
    let lifted: Vec<Lifted> =
        sorted.iter().zip(&found).map(|(s, f)| lift_sweep(s, f, limit, tool, params)).collect();
    let corners: Vec<Vec<Corner3>> = lifted.iter().map(|x| x.1.clone()).collect();
    let ys: Vec<f64> = sorted.iter().map(|s| s.y).collect();
    let edges = link(&ys, &corners, params).iter().map(|c| edge(c, &corners)).collect();
    let sweep_maps = sorted
        .iter()
        .zip(&lifted)
        .map(|(s, (poly, cs, _, _))| SweepMap {
            y: round_len(s.y),
            polyline: poly.iter().map(round_p3).collect(),
            discontinuities: cs
                .iter()
                .map(|c| Discontinuity3d {
                    position: round_p3(&c.position),
                    kind: c.kind,
                    turn_deg: c.turn_deg,
                    confidence: c.confidence,
                })
                .collect(),
        })
        .collect();
    let on_surface =
        |l: &Lifted| l.3.iter().zip(&l.2).filter(|x| *x.1).map(|x| *x.0).collect::<Vec<Contact3d>>();
    let kept: Vec<Vec<Contact3d>> = lifted.iter().map(on_surface).collect();
    let points: Vec<(Point3, Vector3, bool)> = kept
        .iter()
        .flat_map(|k| (0..k.len()).map(move |i| (k[i].point, k[i].normal, steady(k, i))))
        .collect();
    let dy = params.spacing;
    let ny = match (ys.first(), ys.last()) {
        (Some(a), Some(b)) => ((b - a) / dy).round().max(0.0) as usize + 1,
        _ => 0,
    };
    let mut heightmap = height_map(&points, ys.first().copied().unwrap_or(0.0), dy, ny, params.dx);
    for (y, k) in ys.iter().zip(&kept) {
        fill_row(&mut heightmap, *y, k, tool.radius);
    }
    let contours = contours(&heightmap, params.contour_step);
    let mut cloud = Vec::new();
    for k in &kept {
        thin(k, params.cloud_spacing, &mut cloud);
    }
    let o = tool.axis_offset;
    Map3d {
        format: FORMAT.into(),
        version: VERSION,
        units: "m".into(),
        frame: "world".into(),
        tool: Tool3dInfo {
            shape: tool.shape.as_str().into(),
            radius: tool.radius,
            axis_offset: [o.x, o.y, o.z].map(round_len),
        },
        sweeps: sweep_maps,
        edges,
        heightmap,
        contours,
        cloud,
        samples,
        source,
    }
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

#[cfg(test)]
mod consensus_of_sides {
    use super::*;

    /// Five corners see a wall with normal −x, a sixth another surface 30° off: the edge's face
    /// is the five's, exactly. Two sides 40° apart, each 20° from their mean, leave none within
    /// 10°: both are kept.
    #[test]
    fn a_side_off_the_others_is_left_out_of_the_edge() {
        let side = |n: Vector3| Side { normal_sum: n * 10.0, point_sum: Vector3::zeros(), count: 10 };
        let wall = -Vector3::x();
        let off = Vector3::new(-(30f64.to_radians().cos()), 30f64.to_radians().sin(), 0.0);
        let mut sides = vec![side(wall); 5];
        sides.push(side(off));
        let n = consensus(sides.iter()).normal().expect("a normal");
        assert!(angle_deg(&n, &wall) < 1e-9, "{n:?}");
        // Two sides 40° apart: each is 20° from their mean, beyond 10°: both kept.
        let two =
            [side(wall), side(Vector3::new(-(40f64.to_radians().cos()), 40f64.to_radians().sin(), 0.0))];
        assert_eq!(consensus(two.iter()).count, 20);
    }
}

#[cfg(test)]
mod crossing_plane {
    use super::*;
    use crate::math::Point;

    /// A ball wrapping an edge at 20° to the sweep (direction a = (cos 20°, sin 20°, 0), through
    /// e0), its contact sliding 10 mm along it while the normal turns 90° about it. Where the
    /// sweep plane is within the contacts' reach along a, the corner is where the edge crosses
    /// it, exactly; beyond, the felt end of the edge (no farther than it was touched).
    #[test]
    fn a_wrap_corner_is_where_its_edge_crosses_the_plane_as_far_as_it_was_felt() {
        let a = Vector3::new(20f64.to_radians().cos(), 20f64.to_radians().sin(), 0.0);
        let e0 = Point3::new(0.1, 0.04, 0.08);
        let side = a.cross(&Vector3::z());
        let c: Vec<Contact3d> = (0..=90)
            .map(|k| {
                let phi = (k as f64).to_radians();
                Contact3d {
                    t: k as f64,
                    point: e0 + a * (0.01 * k as f64 / 90.0),
                    normal: Vector3::z() * phi.cos() + side * phi.sin(),
                    force: 10.0,
                    planar: Point::new(0.0, 0.0),
                }
            })
            .collect();
        let w = wrap_over(&c, 0, c.len() - 1);
        let axis = wrap_axis(&c, &w).unwrap();
        assert!((axis.cross(&a)).norm() < 1e-12);
        // The plane 2 mm along the edge from its start, within the wrap's reach.
        let y = e0.y + a.y * 0.002;
        let at = crossing(&c, &w, &axis, y);
        assert!((at - (e0 + a * 0.002)).norm() < 1e-12, "{at:?}");
        // 30 mm along: beyond the 10 mm felt; the felt end, 10 mm along.
        let at = crossing(&c, &w, &axis, e0.y + a.y * 0.03);
        assert!((at - (e0 + a * 0.01)).norm() < 1e-12, "{at:?}");
        let at = crossing(&c, &w, &axis, e0.y - a.y * 0.03);
        assert!((at - e0).norm() < 1e-12, "{at:?}");
    }
}
