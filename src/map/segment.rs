//! Segmentation of the contact stream into faces and corners, and the map built from them.
//!
//! Each contact sample is labelled from how the normal turned over the last `scale` metres of
//! motion (a window that ends once the roller axis has travelled `scale`, or the normal has
//! turned by `scale / r`):
//! - **face**: the axis travelled, the normal barely turned;
//! - **convex**: the normal turned while the contact point stayed put — the roller wraps an edge
//!   (its axis swings on a circle of radius r around the edge);
//! - **concave**: the normal turned while the axis stayed put — the force moves from one face to
//!   the next and the roller cannot reach into the corner; its contact points `a − r·n` are then
//!   phantoms in free space, and are not mapped.
//!
//! Runs of turning samples are events, the runs between them faces. When the stream ends, faces
//! shorter than `min_face` merge the events around them, events whose turn (taken from the fitted
//! directions of the faces on both sides, not from the raw normal, which under-reads convex turns)
//! is under `min_turn` dissolve into one face, and what is left becomes the corners. A concave
//! corner sits where its two faces meet when extrapolated (the roller never touches it); a convex
//! one at the median of the contact points that stayed put while the roller wrapped it.
//!
//! Faces are robust total-least-squares lines when their settled points (force and normal near
//! the face's median: a soft surface dents more while the force overshoots after a corner) are
//! straight to within `line_tolerance`; otherwise simplified polylines whose ends are modelled by
//! a fitted circle (its tangent gives the direction at a corner and it extrapolates the face into
//! a concave corner). A curved face makes no corner: along a convex curve of radius R the contact
//! point moves R·Δφ while the normal turns Δφ, so it never looks like an edge the roller wraps
//! unless R is well under the roller's radius.
//!
//! Cost per sample is bounded (a window of at most `MAX_WINDOW` samples). Memory does not grow
//! with the number of samples: a face keeps a point every `point_spacing` of contact travel, at
//! most [`MAX_FACE_POINTS`] (then every other goes and the spacing doubles); the map's samples
//! are at most [`MAX_KEPT`] the same way; what grows is a few kilobytes per corner.

use super::fit::{simplify, Line, LineFit};
use super::model::{round_deg, round_len, round_pt, ContourMap, Discontinuity, Face, FaceShape, MapSample};
use super::MapParams;
use crate::math::{angle, tangent_of_normal, Point, Vector};
use crate::scene::CornerKind;
use std::collections::VecDeque;
#[cfg(test)]
use std::f64::consts::FRAC_PI_2;

/// Longest classification window \[samples\].
pub const MAX_WINDOW: usize = 512;
/// Most points a face keeps: past it, every other point goes and the spacing doubles.
pub const MAX_FACE_POINTS: usize = 4096;
/// Most samples kept for the map's `samples`: past it, every other goes and the spacing doubles.
pub const MAX_KEPT: usize = 20_000;
/// Most samples waiting to be told face or event (a roller at rest inside an event).
const MAX_PENDING: usize = 4096;

/// Keeps the elements at even positions.
fn every_other<T>(v: &mut Vec<T>) {
    let mut k = 0usize;
    v.retain(|_| {
        k += 1;
        k % 2 == 1
    });
}

/// A contact sample: where the roller axis was, the force-derived normal, the contact point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// Time \[s\].
    pub t: f64,
    /// Roller axis \[m\].
    pub axis: Point,
    /// Contact point a − r·n \[m\].
    pub point: Point,
    /// Unit normal (force direction).
    pub normal: Vector,
    /// Normal angle, unwrapped along the stream \[rad\].
    pub phi: f64,
    /// Force magnitude \[N\].
    pub force: f64,
    /// Axis path length since the first contact \[m\].
    pub s_axis: f64,
}

/// What the window says a sample is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Label {
    /// On a face (straight or curved).
    Face,
    /// Wrapping an edge.
    Convex,
    /// Wedged in a corner.
    Concave,
}

#[derive(Clone, Debug, Default)]
struct FaceAcc {
    points: Vec<Point>,
    forces: Vec<f64>,
    normals: Vec<f64>,
    /// How many times the points were thinned (their spacing is `2^thinned` times the base).
    thinned: u32,
    first: Option<Contact>,
    last: Option<Contact>,
    samples: usize,
    normal_sum: Vector,
}

impl FaceAcc {
    fn add(&mut self, c: &Contact, spacing: f64) {
        let spacing = spacing * f64::from(1u32 << self.thinned.min(30));
        if self.points.last().is_none_or(|p| (p - c.point).norm() >= spacing) {
            self.points.push(c.point);
            self.forces.push(c.force);
            self.normals.push(c.phi);
            if self.points.len() >= MAX_FACE_POINTS {
                self.thin();
            }
        }
        self.first.get_or_insert(*c);
        self.last = Some(*c);
        self.samples += 1;
        self.normal_sum += c.normal;
    }

    /// Keeps every other point: a long face's memory stays bounded.
    fn thin(&mut self) {
        every_other(&mut self.points);
        every_other(&mut self.forces);
        every_other(&mut self.normals);
        self.thinned += 1;
    }

    fn merge(&mut self, o: FaceAcc) {
        self.thinned = self.thinned.max(o.thinned);
        self.points.extend(o.points);
        self.forces.extend(o.forces);
        self.normals.extend(o.normals);
        while self.points.len() >= MAX_FACE_POINTS {
            self.thin();
        }
        if self.first.is_none() {
            self.first = o.first;
        }
        if o.last.is_some() {
            self.last = o.last;
        }
        self.samples += o.samples;
        self.normal_sum += o.normal_sum;
    }

    /// Path length of the face's points \[m\].
    fn length(&self) -> f64 {
        self.points.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
    }
}

#[derive(Clone, Debug)]
struct EventAcc {
    convex_votes: usize,
    concave_votes: usize,
    points: Vec<Point>,
    first: Contact,
    last: Contact,
}

impl EventAcc {
    fn new(c: &Contact, label: Label) -> Self {
        let mut e = EventAcc { convex_votes: 0, concave_votes: 0, points: Vec::new(), first: *c, last: *c };
        e.add(c, label);
        e
    }

    fn add(&mut self, c: &Contact, label: Label) {
        match label {
            Label::Convex => self.convex_votes += 1,
            Label::Concave => self.concave_votes += 1,
            Label::Face => {}
        }
        if self.points.len() < 8192 {
            self.points.push(c.point);
        }
        self.last = *c;
    }

    fn merge(&mut self, o: EventAcc) {
        self.convex_votes += o.convex_votes;
        self.concave_votes += o.concave_votes;
        let room = 8192usize.saturating_sub(self.points.len());
        self.points.extend(o.points.into_iter().take(room));
        self.last = o.last;
    }
}

#[derive(Clone, Debug)]
enum Segment {
    Face(FaceAcc),
    Event(EventAcc),
}

/// A kept sample for the map's `samples` and the phantom bookkeeping.
#[derive(Clone, Copy, Debug)]
struct Kept {
    c: Contact,
    mapped: bool,
}

/// The incremental segmenter.
#[derive(Clone, Debug)]
pub struct Segmenter {
    p: MapParams,
    r: f64,
    history: VecDeque<(Contact, usize)>,
    index: usize,
    /// Samples whose fate (face or event) is not decided yet: (contact, index, label).
    pending: VecDeque<(Contact, usize)>,
    segments: Vec<Segment>,
    current: Option<Segment>,
    kept: Vec<Kept>,
    last_kept: Option<Contact>,
    /// How many times the kept samples were thinned.
    kept_thinned: u32,
}

impl Segmenter {
    /// A segmenter for a roller of radius `r` \[m\].
    pub fn new(p: MapParams, r: f64) -> Self {
        Segmenter {
            p,
            r,
            history: VecDeque::with_capacity(MAX_WINDOW + 1),
            index: 0,
            pending: VecDeque::new(),
            segments: Vec::new(),
            current: None,
            kept: Vec::new(),
            last_kept: None,
            kept_thinned: 0,
        }
    }

    /// Breaks the stream (contact was lost for long, or the log jumped): what comes next is not
    /// compared with what came before.
    pub fn break_stream(&mut self) {
        self.history.clear();
    }

    /// Labels one contact sample from the window behind it.
    fn label(&self, c: &Contact) -> (Label, usize) {
        let scale = self.p.scale;
        let mut j = self.index;
        for (h, k) in self.history.iter().rev() {
            j = *k;
            if c.s_axis - h.s_axis >= scale || self.r * (c.phi - h.phi).abs() >= scale {
                break;
            }
        }
        let Some((h, _)) = self.history.iter().find(|(_, k)| *k == j) else { return (Label::Face, j) };
        let turn = self.r * (c.phi - h.phi).abs();
        let da = (c.axis - h.axis).norm();
        let dp = (c.point - h.point).norm();
        if turn < 0.5 * scale || turn < self.p.turn_share * (da + turn) {
            return (Label::Face, j);
        }
        let k = self.p.signature;
        let label = match (dp < k * turn, da < k * turn) {
            (true, false) => Label::Convex,
            (false, true) => Label::Concave,
            (true, true) => {
                if dp < da {
                    Label::Convex
                } else {
                    Label::Concave
                }
            }
            (false, false) => Label::Face,
        };
        (label, j)
    }

    /// Takes one contact sample.
    pub fn push(&mut self, c: Contact) {
        let i = self.index;
        let (label, j) = self.label(&c);
        self.history.push_back((c, i));
        if self.history.len() > MAX_WINDOW {
            self.history.pop_front();
        }
        self.index += 1;
        self.keep(&c);
        match (&mut self.current, label) {
            (None, Label::Face) | (Some(Segment::Face(_)), Label::Face) => {
                if self.current.is_none() {
                    self.current = Some(Segment::Face(FaceAcc::default()));
                }
                self.pending.push_back((c, i));
                // Samples older than the window can no longer be claimed by an event.
                while self.pending.front().is_some_and(|(_, k)| *k + 1 < j) {
                    let (q, _) = self.pending.pop_front().expect("non-empty");
                    self.commit_face(&q);
                }
            }
            (None, turning) | (Some(Segment::Face(_)), turning) => {
                // An event starts: it claims the pending samples inside its window.
                while self.pending.front().is_some_and(|(_, k)| *k < j) {
                    let (q, _) = self.pending.pop_front().expect("non-empty");
                    self.commit_face(&q);
                }
                let mut claimed = self.pending.drain(..).map(|(q, _)| q);
                let mut e = match claimed.next() {
                    Some(q) => EventAcc::new(&q, Label::Face),
                    None => EventAcc::new(&c, Label::Face),
                };
                for q in claimed {
                    e.add(&q, Label::Face);
                }
                e.add(&c, turning);
                if let Some(f) = self.current.take() {
                    self.segments.push(f);
                }
                self.current = Some(Segment::Event(e));
            }
            (Some(Segment::Event(e)), Label::Face) => {
                self.pending.push_back((c, i));
                if self.pending.len() > MAX_PENDING {
                    if let Some((q, _)) = self.pending.pop_front() {
                        e.add(&q, Label::Face);
                    }
                }
                let travelled = c.s_axis - self.pending.front().map(|(q, _)| q.s_axis).unwrap_or(c.s_axis);
                if travelled >= self.p.min_face {
                    // The event is over; the pending samples start the next face.
                    let _ = e;
                    let done = self.current.take().expect("an event");
                    self.segments.push(done);
                    self.current = Some(Segment::Face(FaceAcc::default()));
                    while self.pending.front().is_some_and(|(_, k)| *k + 1 < j) {
                        let (q, _) = self.pending.pop_front().expect("non-empty");
                        self.commit_face(&q);
                    }
                }
            }
            (Some(Segment::Event(e)), turning) => {
                // A flicker of face labels inside an event belongs to the event.
                for (q, _) in self.pending.drain(..) {
                    e.add(&q, Label::Face);
                }
                e.add(&c, turning);
            }
        }
    }

    fn commit_face(&mut self, c: &Contact) {
        let spacing = self.p.point_spacing;
        if let Some(Segment::Face(f)) = &mut self.current {
            f.add(c, spacing);
        }
    }

    fn keep(&mut self, c: &Contact) {
        let spacing = self.p.sample_spacing * f64::from(1u32 << self.kept_thinned.min(30));
        let turn = 3f64.to_radians() * f64::from(1u32 << self.kept_thinned.min(30));
        let far = self
            .last_kept
            .is_none_or(|k| (k.axis - c.axis).norm() >= spacing || (k.phi - c.phi).abs() >= turn);
        if far {
            self.kept.push(Kept { c: *c, mapped: true });
            self.last_kept = Some(*c);
            if self.kept.len() >= MAX_KEPT {
                every_other(&mut self.kept);
                self.kept_thinned += 1;
            }
        }
    }

    /// Changes each time the kept samples are thinned (their indices then change).
    pub fn kept_generation(&self) -> u32 {
        self.kept_thinned
    }

    /// Finishes the stream and builds the map's geometry into `map`.
    pub fn finish(mut self, map: &mut ContourMap) {
        // Close what is open.
        match self.current.take() {
            Some(Segment::Face(mut f)) => {
                let spacing = self.p.point_spacing;
                for (q, _) in self.pending.drain(..) {
                    f.add(&q, spacing);
                }
                self.segments.push(Segment::Face(f));
            }
            Some(Segment::Event(e)) => {
                self.segments.push(Segment::Event(e));
                let mut f = FaceAcc::default();
                for (q, _) in self.pending.drain(..) {
                    f.add(&q, self.p.point_spacing);
                }
                self.segments.push(Segment::Face(f));
            }
            None => {}
        }
        build(&self.p, normalise(self.segments), &mut self.kept, map)
    }

    /// How many samples are kept for the map's `samples` so far (one per `sample_spacing`).
    pub fn kept_len(&self) -> usize {
        self.kept.len()
    }

    /// The contact points of the kept samples from index `from` on (phantoms included: which
    /// samples are phantoms is only decided when the stream ends).
    pub fn kept_points(&self, from: usize) -> impl Iterator<Item = Point> + '_ {
        self.kept.iter().skip(from).map(|k| k.c.point)
    }

    /// Corner events closed so far (candidates: short or shallow ones dissolve at the end).
    pub fn events_closed(&self) -> usize {
        self.segments.iter().filter(|s| matches!(s, Segment::Event(_))).count()
    }
}

/// Makes the segment list alternate face, event, face, ..., starting and ending with a face.
fn normalise(segments: Vec<Segment>) -> Vec<Segment> {
    let mut out: Vec<Segment> = Vec::with_capacity(segments.len() + 2);
    for s in segments {
        match (out.last_mut(), s) {
            (Some(Segment::Face(a)), Segment::Face(b)) => a.merge(b),
            (Some(Segment::Event(a)), Segment::Event(b)) => a.merge(b),
            (None, Segment::Event(e)) => {
                out.push(Segment::Face(FaceAcc::default()));
                out.push(Segment::Event(e));
            }
            (_, s) => out.push(s),
        }
    }
    if matches!(out.last(), Some(Segment::Event(_))) {
        out.push(Segment::Face(FaceAcc::default()));
    }
    out
}

/// A robust line through `points`: fitted, then refitted twice without the points farther than
/// 2.5 RMS (at least 0.1 mm) from it. Returns the line and the share of points kept.
fn robust_line(points: &[Point]) -> Option<(Line, f64)> {
    let mut fit = LineFit::default();
    points.iter().for_each(|q| fit.add(*q));
    let mut line = fit.line()?;
    let mut kept = points.len();
    for _ in 0..2 {
        let thr = (2.5 * line.rms).max(1e-4);
        let mut f = LineFit::default();
        let mut n = 0;
        for q in points.iter().filter(|q| line.offset(q).abs() <= thr) {
            f.add(*q);
            n += 1;
        }
        match f.line() {
            Some(l) => {
                line = l;
                kept = n;
            }
            None => break,
        }
    }
    Some((line, kept as f64 / points.len() as f64))
}

/// How a face is modelled near one of its ends.
#[derive(Clone, Copy, Debug)]
enum Model {
    Line(Line),
    Circle(Circle),
}

/// The end of a face: where it was last (or first) felt, its model there, and the direction of
/// travel at that point.
#[derive(Clone, Copy, Debug)]
struct End {
    at: Point,
    model: Model,
    dir: Vector,
}

impl End {
    /// The direction of travel of the model at `q` (oriented like `self.dir`).
    fn dir_at(&self, q: &Point) -> Vector {
        match self.model {
            Model::Line(l) => l.dir,
            Model::Circle(c) => c.tangent(q).oriented_like(self.dir),
        }
    }
}

trait Orient {
    fn oriented_like(self, d: Vector) -> Vector;
}
impl Orient for Vector {
    fn oriented_like(self, d: Vector) -> Vector {
        if self.dot(&d) < 0.0 {
            -self
        } else {
            self
        }
    }
}

/// A face's geometry once the stream has ended.
#[derive(Clone, Debug)]
struct Geom {
    straight: bool,
    start: Option<End>,
    end: Option<End>,
}

/// The points of a face felt while the contact was settled: force within 15% of the face's
/// median and normal within 1.5° of its median. On a soft surface the dent follows the force,
/// and both overshoot after a corner.
fn settled(f: &FaceAcc) -> Vec<Point> {
    if f.forces.len() < 8 {
        return f.points.clone();
    }
    let med = |v: &[f64]| {
        let mut s = v.to_vec();
        s.sort_by(f64::total_cmp);
        s[s.len() / 2]
    };
    let (fm, nm) = (med(&f.forces), med(&f.normals));
    let tol = 1.5f64.to_radians();
    let pts: Vec<Point> = (0..f.points.len())
        .filter(|&k| (f.forces[k] - fm).abs() <= 0.15 * fm && (f.normals[k] - nm).abs() <= tol)
        .map(|k| f.points[k])
        .collect();
    if pts.len() * 2 >= f.points.len() && pts.len() >= 4 {
        pts
    } else {
        f.points.clone()
    }
}

fn geometry(f: &FaceAcc, p: &MapParams) -> Geom {
    let pts = &f.points;
    let n = pts.len();
    if n < 2 {
        return Geom { straight: false, start: None, end: None };
    }
    let travel = pts[n - 1] - pts[0];
    if f.length() < p.short_face {
        // Too short for its points to give a direction (on a soft surface they wander by the
        // dent's changes): take the direction from the force, the tangent of the mean normal.
        if let Some(nm) = f.normal_sum.try_normalize(0.0) {
            let dir = tangent_of_normal(nm);
            let dir = if dir.dot(&travel) < 0.0 && travel.norm() > 1e-4 { -dir } else { dir };
            let l = Line { point: median(pts), dir, rms: 0.0, spread: 0.0 };
            let start = End { at: l.project(&pts[0]), model: Model::Line(l), dir };
            let end = End { at: l.project(&pts[n - 1]), model: Model::Line(l), dir };
            return Geom { straight: true, start: Some(start), end: Some(end) };
        }
    }
    let good = settled(f);
    if let Some((l, kept)) = robust_line(&good) {
        let l = l.oriented(travel);
        // Straight: the inliers fit within the tolerance, most points are inliers, and the
        // middle of the face has no outlier (a curve loses points all along; a transient only
        // at an end).
        let inner = &pts[n / 10..n - n / 10];
        let inner_ok = inner.iter().all(|q| l.offset(q).abs() < 3.0 * p.line_tolerance.max(2.5 * l.rms));
        if l.rms < p.line_tolerance && kept >= 0.8 && inner_ok && l.spread > 1e-4 {
            let start = End { at: l.project(&pts[0]), model: Model::Line(l), dir: l.dir };
            let end = End { at: l.project(&pts[n - 1]), model: Model::Line(l), dir: l.dir };
            return Geom { straight: true, start: Some(start), end: Some(end) };
        }
    }
    Geom { straight: false, start: curve_end(pts, true, p), end: curve_end(pts, false, p) }
}

/// The model of a curved face near one end: a circle fitted to the points within
/// `curve_reach` of it when it fits, else a line fitted to those within `end_reach`.
fn curve_end(pts: &[Point], at_start: bool, p: &MapParams) -> Option<End> {
    let n = pts.len();
    let take = |reach: f64| {
        let mut out = Vec::new();
        let mut len = 0.0;
        let mut prev = pts[if at_start { 0 } else { n - 1 }];
        for k in 0..n {
            let q = pts[if at_start { k } else { n - 1 - k }];
            len += (q - prev).norm();
            prev = q;
            out.push(q);
            if len > reach {
                break;
            }
        }
        out
    };
    let near = take(p.curve_reach);
    let at = near[0];
    let travel = if at_start { near[near.len() - 1] - at } else { at - near[near.len() - 1] };
    if let Some(c) = Circle::fit(&near) {
        let arc = (near[near.len() - 1] - at).norm();
        // A circle only if it fits, is not a line in disguise, and could be felt by the roller.
        let sagitta = arc * arc / (8.0 * c.radius);
        if c.rms < p.line_tolerance && sagitta > 3.0 * c.rms.max(2e-5) && c.radius < 2.0 {
            return Some(End { at, model: Model::Circle(c), dir: c.tangent(&at).oriented_like(travel) });
        }
    }
    let mut fit = LineFit::default();
    take(p.end_reach).iter().for_each(|q| fit.add(*q));
    let l = fit.line()?.oriented(travel);
    Some(End { at, model: Model::Line(l), dir: l.dir })
}

/// A circle in the plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Circle {
    /// Centre \[m\].
    pub centre: Point,
    /// Radius \[m\].
    pub radius: f64,
    /// RMS geometric residual of the fit \[m\].
    pub rms: f64,
}

impl Circle {
    /// The geometric least-squares circle through `pts` (algebraic fit, then Gauss–Newton).
    pub fn fit(pts: &[Point]) -> Option<Circle> {
        use crate::math::na::{Matrix3, Vector3};
        if pts.len() < 5 {
            return None;
        }
        let m = pts.len() as f64;
        let (mx, mz) = (pts.iter().map(|q| q.x).sum::<f64>() / m, pts.iter().map(|q| q.y).sum::<f64>() / m);
        let mut a = Matrix3::zeros();
        let mut b = Vector3::zeros();
        for q in pts {
            let (x, z) = (q.x - mx, q.y - mz);
            let row = Vector3::new(x, z, 1.0);
            a += row * row.transpose();
            b -= row * (x * x + z * z);
        }
        let sol = a.lu().solve(&b)?;
        let (mut cx, mut cz) = (-sol[0] / 2.0, -sol[1] / 2.0);
        let mut r = (cx * cx + cz * cz - sol[2]).max(0.0).sqrt();
        if !(r.is_finite() && r > 0.0) {
            return None;
        }
        for _ in 0..8 {
            let mut jtj = Matrix3::zeros();
            let mut jtr = Vector3::zeros();
            for q in pts {
                let (dx, dz) = (q.x - mx - cx, q.y - mz - cz);
                let d = (dx * dx + dz * dz).sqrt().max(1e-12);
                let res = d - r;
                let j = Vector3::new(-dx / d, -dz / d, -1.0);
                jtj += j * j.transpose();
                jtr += j * res;
            }
            let step = jtj.lu().solve(&(-jtr))?;
            cx += step[0];
            cz += step[1];
            r += step[2];
            if step.norm() < 1e-12 {
                break;
            }
        }
        let rms = (pts
            .iter()
            .map(|q| {
                let d = ((q.x - mx - cx).powi(2) + (q.y - mz - cz).powi(2)).sqrt() - r;
                d * d
            })
            .sum::<f64>()
            / m)
            .sqrt();
        (r.is_finite() && r > 0.0).then_some(Circle { centre: Point::new(mx + cx, mz + cz), radius: r, rms })
    }

    /// The unit tangent at `q` (sign arbitrary).
    pub fn tangent(&self, q: &Point) -> Vector {
        let d = (q - self.centre).normalize();
        Vector::new(-d.y, d.x)
    }

    /// The points where `line` crosses the circle.
    pub fn cross_line(&self, line: &Line) -> Vec<Point> {
        let w = line.point - self.centre;
        let bq = line.dir.dot(&w);
        let disc = bq * bq - (w.norm_squared() - self.radius * self.radius);
        if disc < 0.0 {
            return vec![];
        }
        let s = disc.sqrt();
        vec![line.point + line.dir * (-bq - s), line.point + line.dir * (-bq + s)]
    }

    /// Points along the shorter arc from `a` to `b` (both on or near the circle), every `step`,
    /// `a` and `b` excluded.
    pub fn arc_between(&self, a: &Point, b: &Point, step: f64) -> Vec<Point> {
        let (ta, tb) = (angle(a - self.centre), angle(b - self.centre));
        let sweep = crate::math::wrap_angle(tb - ta);
        let n = ((sweep.abs() * self.radius) / step).floor() as usize;
        (1..n)
            .map(|k| self.centre + crate::math::unit(ta + sweep * k as f64 / n as f64) * self.radius)
            .collect()
    }
}

/// Where the ends `a` (of the face before) and `b` (of the face after) meet, extrapolating
/// lines and circles; `None` when they do not meet near the corner.
fn meet(a: &End, b: &End, near: Point) -> Option<Point> {
    let pick =
        |pts: Vec<Point>| pts.into_iter().min_by(|p, q| (p - near).norm().total_cmp(&(q - near).norm()));
    match (a.model, b.model) {
        (Model::Line(la), Model::Line(lb)) => la.intersect(&lb, 5f64.to_radians()),
        (Model::Line(l), Model::Circle(c)) | (Model::Circle(c), Model::Line(l)) => pick(c.cross_line(&l)),
        (Model::Circle(_), Model::Circle(_)) => {
            let la = Line { point: a.at, dir: a.dir, rms: 0.0, spread: 0.0 };
            let lb = Line { point: b.at, dir: b.dir, rms: 0.0, spread: 0.0 };
            la.intersect(&lb, 5f64.to_radians())
        }
    }
    .filter(|q| (q - near).norm() < 0.05)
}

/// A corner decided from an event and its two faces.
#[derive(Clone, Copy, Debug)]
struct Corner {
    position: Point,
    kind: CornerKind,
    /// Signed turn in the frame of a left-to-right run (> 0 concave).
    turn: f64,
    confidence: f64,
    t: f64,
}

fn signed_turn(a: Vector, b: Vector) -> f64 {
    a.perp(&b).atan2(a.dot(&b))
}

/// Builds the map from the alternating segments.
fn build(p: &MapParams, segs: Vec<Segment>, kept: &mut [Kept], map: &mut ContourMap) {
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

    // 1. Faces too short to carry a direction merge the events on both sides; at the ends of
    //    the run such a face and its event are dropped (no corner can be measured there).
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
    // 2. Events that do not turn enough dissolve into one face with their neighbours.
    let mut geoms: Vec<Geom> = faces.iter().map(|f| geometry(f, p)).collect();
    let turn_at = |geoms: &[Geom], k: usize| match (&geoms[k].end, &geoms[k + 1].start) {
        (Some(a), Some(b)) => Some(signed_turn(a.dir, b.dir)),
        _ => None,
    };
    while let Some(k) = (0..events.len()).find(|&k| turn_at(&geoms, k).is_none_or(|t| t.abs() < p.min_turn)) {
        let b = faces.remove(k + 1);
        events.remove(k);
        faces[k].merge(b);
        geoms.remove(k + 1);
        geoms[k] = geometry(&faces[k], p);
    }
    // 3. Which side of the travel the surface is on: the right for a left-to-right run over the
    //    top of things (sigma = 1), the left for a mirrored one.
    let side: f64 = faces
        .iter()
        .filter_map(|f| {
            Some((f.last?.axis - f.first?.axis).dot(&tangent_of_normal(f.normal_sum.try_normalize(0.0)?)))
        })
        .sum();
    let sigma = if side >= 0.0 { 1.0 } else { -1.0 };

    // 4. Corners: concave ones where the two faces meet (extrapolated: the roller never touched
    //    the corner), convex ones where the contact point stayed while the roller wrapped.
    let corners: Vec<Corner> = events
        .iter()
        .enumerate()
        .map(|(k, e)| {
            let (a, b) =
                (geoms[k].end.expect("kept events have ends"), geoms[k + 1].start.expect("and starts"));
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
        })
        .collect();
    // Samples taken while wedged in a concave corner are phantoms.
    for (e, c) in events.iter().zip(&corners) {
        if c.kind == CornerKind::Concave {
            for q in kept.iter_mut().filter(|q| q.c.t >= e.first.t && q.c.t <= e.last.t) {
                q.mapped = false;
            }
        }
    }

    // 5. The polyline: each face from its start (the previous corner, or its first point) through
    //    its curve points (curved faces only; extrapolated arcs to concave corners) to its end
    //    (the next corner, or its last point).
    let mut polyline: Vec<Point> = Vec::new();
    let mut out_faces = Vec::with_capacity(faces.len());
    for (k, (f, g)) in faces.iter().zip(&geoms).enumerate() {
        let (Some(start), Some(end)) = (g.start, g.end) else { continue };
        let prev = (k > 0).then(|| corners[k - 1].position);
        let next = corners.get(k).map(|c| c.position);
        let mut verts = vec![prev.unwrap_or(start.at)];
        if !g.straight {
            if let (Some(c), Model::Circle(circle)) = (prev, start.model) {
                verts.extend(circle.arc_between(&c, &start.at, 0.002));
            }
            verts.extend(simplify(&f.points, p.simplify_tolerance));
            if let (Some(c), Model::Circle(circle)) = (next, end.model) {
                verts.extend(circle.arc_between(&end.at, &c, 0.002));
            }
        }
        verts.push(next.unwrap_or(end.at));
        let from = if prev.is_some() { polyline.len().saturating_sub(1) } else { polyline.len() };
        for (m, q) in verts.into_iter().enumerate() {
            if m == 0 && prev.is_some() && !polyline.is_empty() {
                continue; // the corner is already the last vertex
            }
            if polyline.last().is_none_or(|l| (l - q).norm() > 1e-7) {
                polyline.push(q);
            }
        }
        let to = polyline.len() - 1;
        let piece = &polyline[from.min(to)..=to];
        let length: f64 = piece.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
        let rms =
            (f.points.iter().map(|q| crate::scene::distance_to_polyline(piece, q).powi(2)).sum::<f64>()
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
            vertex: out_faces.get(k).map(|f| f.to).unwrap_or(0),
        })
        .collect();
    map.polyline = polyline.iter().map(|q| round_pt(*q)).collect();
    map.faces = out_faces;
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

fn median(points: &[Point]) -> Point {
    if points.is_empty() {
        return Point::origin();
    }
    let mut xs: Vec<f64> = points.iter().map(|p| p.x).collect();
    let mut zs: Vec<f64> = points.iter().map(|p| p.y).collect();
    xs.sort_by(f64::total_cmp);
    zs.sort_by(f64::total_cmp);
    Point::new(xs[xs.len() / 2], zs[zs.len() / 2])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{pt, unit};

    #[test]
    fn circle_fit_recovers_an_arc() {
        // 20° of a circle of radius 5 cm centred at (0.2, 0), with ±20 µm of alternating noise.
        let pts: Vec<Point> = (0..40)
            .map(|k| {
                let a = 1.0 + 0.35 * k as f64 / 39.0;
                pt(0.2, 0.0) + unit(a) * (0.05 + if k % 2 == 0 { 2e-5 } else { -2e-5 })
            })
            .collect();
        let c = Circle::fit(&pts).unwrap();
        assert!((c.radius - 0.05).abs() < 2e-4, "{c:?}");
        assert!((c.centre - pt(0.2, 0.0)).norm() < 2e-4, "{c:?}");
        assert!(c.rms < 3e-5);
        // Crossing the table line z = 0 at x = 0.15 and 0.25.
        let table = Line { point: pt(0.0, 0.0), dir: Vector::new(1.0, 0.0), rms: 0.0, spread: 1.0 };
        let mut xs: Vec<f64> = c.cross_line(&table).iter().map(|q| q.x).collect();
        xs.sort_by(f64::total_cmp);
        assert!((xs[0] - 0.15).abs() < 5e-4 && (xs[1] - 0.25).abs() < 5e-4, "{xs:?}");
    }

    #[test]
    fn settled_points_leave_out_a_force_overshoot() {
        let mut f = FaceAcc::default();
        for k in 0..40 {
            let force = if k < 5 { 13.0 } else { 10.0 };
            let c = Contact {
                t: k as f64,
                axis: pt(k as f64 * 1e-3, 0.02),
                point: pt(k as f64 * 1e-3, if k < 5 { -1e-3 } else { 0.0 }),
                normal: Vector::new(0.0, 1.0),
                phi: FRAC_PI_2,
                force,
                s_axis: k as f64 * 1e-3,
            };
            f.add(&c, 1e-4);
        }
        let s = settled(&f);
        assert_eq!(s.len(), 35);
        assert!(s.iter().all(|q| q.y == 0.0));
    }
}
