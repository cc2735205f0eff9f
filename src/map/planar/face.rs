//! The geometry of a face once the stream has ended: a robust total-least-squares line when its
//! settled points are straight, else a curve whose ends are modelled by a fitted circle (or, when
//! none fits, a short line) — the model that gives the face's direction at a corner and
//! extrapolates it into a concave one.
//!
//! Faces are robust lines when their settled points (force and normal near the face's median: a
//! soft surface dents more while the force overshoots after a corner) are straight to within
//! `line_tolerance`; otherwise simplified polylines whose ends are modelled by a fitted circle.

use super::accumulate::FaceAcc;
use super::MapParams;
use crate::geometry::{Circle, Line, LineFit};
use crate::math::{angle, tangent_of_normal, Point, Vector};

/// How many times [`robust_line`] refits without its outliers.
const ROBUST_REFITS: usize = 2;
/// Points farther than this many RMS residuals from a line are its outliers.
const ROBUST_CUT: f64 = 2.5;
/// The outlier cut never goes below this \[m\] (the noise of a real contact).
const ROBUST_FLOOR: f64 = 1e-4;
/// A straight face keeps at least this share of its points as inliers.
const MIN_INLIERS: f64 = 0.8;
/// No point of the middle 80% of a straight face lies farther than this many times the line
/// tolerance (or [`ROBUST_CUT`] RMS) from it: a curve loses points all along, a transient only
/// at an end.
const INNER_OUTLIER: f64 = 3.0;
/// Shorter travel or spread than this \[m\] has no direction of its own.
const MIN_TRAVEL: f64 = 1e-4;
/// Settled points: force within this share of the face's median force.
const SETTLED_FORCE: f64 = 0.15;
/// Settled points: normal within this of the face's median normal \[deg\].
const SETTLED_NORMAL_DEG: f64 = 1.5;
/// Faces with fewer points keep them all as settled.
const SETTLED_MIN_POINTS: usize = 8;
/// A circle models a face's end only if its sagitta over the fitted arc is this many times its
/// RMS residual (at least [`SAGITTA_FLOOR`]): otherwise it is a line in disguise.
const SAGITTA_RATIO: f64 = 3.0;
/// See [`SAGITTA_RATIO`] \[m\].
const SAGITTA_FLOOR: f64 = 2e-5;
/// Circles larger than this radius are lines for the roller \[m\].
const MAX_RADIUS: f64 = 2.0;
/// A curved face's end is straight as far as a line fits its points within this RMS \[m\] (or
/// [`STRAIGHT_RUN_GROWTH`] times the RMS of the line through its first `end_reach`, when that is
/// larger).
const STRAIGHT_RUN_RMS: f64 = 5e-6;
/// See [`STRAIGHT_RUN_RMS`]. On an arc a line's RMS grows with the square of its length, so the
/// run stops at √1.5 = 1.22 end reaches (6.1 mm), short of [`STRAIGHT_RUN_REACHES`]: a curve stays a
/// curve whatever its radius, until the RMS floor.
const STRAIGHT_RUN_GROWTH: f64 = 1.5;
/// A straight run this many times `end_reach` long (7.5 mm) models the end as a line, whatever a circle
/// over `curve_reach` says: a wall below a curve (a pedestal under an arch) is met by a line.
const STRAIGHT_RUN_REACHES: f64 = 1.5;

/// A robust line through `points`: fitted, then refitted [`ROBUST_REFITS`] times without the
/// points farther than [`ROBUST_CUT`] RMS (at least [`ROBUST_FLOOR`]) from it. Returns the line and
/// the share of points kept.
pub(super) fn robust_line(points: &[Point]) -> Option<(Line, f64)> {
    let mut fit = LineFit::default();
    points.iter().for_each(|q| fit.add(*q));
    let mut line = fit.line()?;
    let mut kept = points.len();
    for _ in 0..ROBUST_REFITS {
        let thr = (ROBUST_CUT * line.rms).max(ROBUST_FLOOR);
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
pub(super) enum Model {
    Line(Line),
    Circle(Circle),
}

/// The end of a face: where it was last (or first) felt, its model there, and the direction of
/// travel at that point; for a curved face, the line of its straight run when it has one.
#[derive(Clone, Copy, Debug)]
pub(super) struct End {
    pub(super) at: Point,
    pub(super) model: Model,
    pub(super) dir: Vector,
    /// The line through the curved face's straight run from this end, when the run is at least
    /// [`STRAIGHT_RUN_REACHES`] end reaches long (oriented like the travel).
    pub(super) run: Option<Line>,
}

impl End {
    /// An end modelled by line `l` (oriented like the travel) at `at`.
    fn line(at: Point, l: Line) -> Self {
        End { at, model: Model::Line(l), dir: l.dir, run: None }
    }

    /// This end with its straight run as the model, when it has one. A concave corner is met by
    /// the run's line: a wall below a curve (a pedestal under an arch) is straight up to the
    /// corner, which a circle over `curve_reach` would lean.
    pub(super) fn straightened(self) -> Self {
        match self.run {
            Some(l) => End::line(self.at, l),
            None => self,
        }
    }

    /// The direction of travel of the model at `q` (oriented like `self.dir`).
    pub(super) fn dir_at(&self, q: &Point) -> Vector {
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
pub(super) struct Geom {
    pub(super) straight: bool,
    pub(super) start: Option<End>,
    pub(super) end: Option<End>,
}

/// The points of a face felt while the contact was settled: force within [`SETTLED_FORCE`] of the
/// face's median and normal within [`SETTLED_NORMAL_DEG`] of its median. On a soft surface the
/// dent follows the force, and both overshoot after a corner. A face with fewer than
/// [`SETTLED_MIN_POINTS`] points, or one whose settled points would be fewer than half of them (or
/// than 4), keeps all its points.
pub(super) fn settled(f: &FaceAcc) -> Vec<Point> {
    if f.forces.len() < SETTLED_MIN_POINTS {
        return f.points.clone();
    }
    let (fm, nm) = (median_of(&f.forces), median_of(&f.normals));
    let tol = SETTLED_NORMAL_DEG.to_radians();
    let pts: Vec<Point> = (0..f.points.len())
        .filter(|&k| (f.forces[k] - fm).abs() <= SETTLED_FORCE * fm && (f.normals[k] - nm).abs() <= tol)
        .map(|k| f.points[k])
        .collect();
    if pts.len() * 2 >= f.points.len() && pts.len() >= 4 {
        pts
    } else {
        f.points.clone()
    }
}

pub(super) fn geometry(f: &FaceAcc, p: &MapParams) -> Geom {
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
            let dir = if dir.dot(&travel) < 0.0 && travel.norm() > MIN_TRAVEL { -dir } else { dir };
            let l = Line { point: median(pts), dir, rms: 0.0, spread: 0.0 };
            let (start, end) = (End::line(l.project(&pts[0]), l), End::line(l.project(&pts[n - 1]), l));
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
        let inner_ok = inner
            .iter()
            .all(|q| l.offset(q).abs() < INNER_OUTLIER * p.line_tolerance.max(ROBUST_CUT * l.rms));
        let fits = l.rms < p.line_tolerance && kept >= MIN_INLIERS && inner_ok;
        // Felt with one normal, and the points' line perpendicular to it: the scatter is the
        // surface shifting across itself. (Points that drift along the normal while the force
        // grows — a soft face dented deeper and deeper — make a line that disagrees with the
        // normal: that face stays a curve.)
        let band = SETTLED_NORMAL_DEG.to_radians();
        let shifted = unturned(f).is_some_and(|phi| (phi - angle(l.dir)).cos().abs() <= band.sin());
        if (fits || shifted) && l.spread > MIN_TRAVEL {
            let (start, end) = (End::line(l.project(&pts[0]), l), End::line(l.project(&pts[n - 1]), l));
            return Geom { straight: true, start: Some(start), end: Some(end) };
        }
    }
    Geom { straight: false, start: curve_end(pts, true, p), end: curve_end(pts, false, p) }
}

/// Whether the middle of the face (its points from 10% to 90%) was felt with one normal, within
/// [`SETTLED_NORMAL_DEG`] of the face's median: then the face is straight, however its points
/// scatter across it. A curve that leaves a line turns its normal; a surface that shifts while the roller
/// rolls along it does not — a hand-held object swinging on its hold after the roller hit it
/// moves the contact points millimetres across the face with the normal unturned (and so does a
/// dent following the force on a soft face). A gentle curve within the band, a sagitta up to
/// about L·tan(1.5°)/4 over a face of length L (0.65 mm over 10 cm), is drawn as its line.
/// Returns that median normal's angle \[rad\].
fn unturned(f: &FaceAcc) -> Option<f64> {
    let n = f.normals.len();
    if n < SETTLED_MIN_POINTS {
        return None;
    }
    let median = median_of(&f.normals);
    let tol = SETTLED_NORMAL_DEG.to_radians();
    f.normals[n / 10..n - n / 10].iter().all(|phi| (phi - median).abs() <= tol).then_some(median)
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
    let run = straight_run(pts, at_start, p.end_reach)
        .filter(|&(_, len)| len >= STRAIGHT_RUN_REACHES * p.end_reach)
        .map(|(l, _)| l.oriented(travel));
    if let Some(c) = Circle::fit(&near) {
        let arc = (near[near.len() - 1] - at).norm();
        // A circle only if it fits, is not a line in disguise, and could be felt by the roller.
        let sagitta = arc * arc / (8.0 * c.radius);
        if c.rms < p.line_tolerance
            && sagitta > SAGITTA_RATIO * c.rms.max(SAGITTA_FLOOR)
            && c.radius < MAX_RADIUS
        {
            return Some(End { at, model: Model::Circle(c), dir: c.tangent(&at).oriented_like(travel), run });
        }
    }
    let mut fit = LineFit::default();
    take(p.end_reach).iter().for_each(|q| fit.add(*q));
    let l = fit.line()?.oriented(travel);
    Some(End { run, ..End::line(at, l) })
}

/// The longest run of `pts` from one end (the start when `at_start`) that a line fits: it starts
/// with the points within `reach` of the end and grows point by point while the line's RMS stays
/// within [`STRAIGHT_RUN_RMS`] (or [`STRAIGHT_RUN_GROWTH`] times the first line's RMS). Returns the line and the run's
/// length along the path \[m\].
fn straight_run(pts: &[Point], at_start: bool, reach: f64) -> Option<(Line, f64)> {
    let n = pts.len();
    let at = |k: usize| pts[if at_start { k } else { n - 1 - k }];
    let mut fit = LineFit::default();
    let (mut len, mut k) = (0.0, 0);
    while k < n && (k == 0 || len <= reach) {
        if k > 0 {
            len += (at(k) - at(k - 1)).norm();
        }
        fit.add(at(k));
        k += 1;
    }
    let first = fit.line()?;
    let tol = STRAIGHT_RUN_RMS.max(STRAIGHT_RUN_GROWTH * first.rms);
    let mut line = first;
    while k < n {
        let mut next = fit;
        next.add(at(k));
        match next.line() {
            Some(l) if l.rms <= tol => {
                len += (at(k) - at(k - 1)).norm();
                fit = next;
                line = l;
                k += 1;
            }
            _ => break,
        }
    }
    Some((line, len))
}

/// The median of `v` (its upper middle for an even count); `v` must not be empty.
fn median_of(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    s[s.len() / 2]
}

/// The coordinate-wise median of `points` (the origin when there are none).
pub(super) fn median(points: &[Point]) -> Point {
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
    use super::super::accumulate::Contact;
    use super::*;
    use crate::math::pt;
    use std::f64::consts::FRAC_PI_2;

    /// A curved face's points: `wall` metres straight up from (0, 0), then an arc of radius
    /// `radius` bending right, spaced 0.25 mm.
    fn wall_then_arc(wall: f64, radius: f64) -> Vec<Point> {
        let mut pts: Vec<Point> =
            (0..=(wall / 2.5e-4).round() as usize).map(|k| pt(0.0, k as f64 * 2.5e-4)).collect();
        let centre = pt(radius, wall);
        for k in 1..=200 {
            let a = std::f64::consts::PI - k as f64 * 2.5e-4 / radius;
            pts.push(centre + Vector::new(a.cos(), a.sin()) * radius);
        }
        pts
    }

    #[test]
    fn a_straight_wall_under_an_arc_ends_in_a_vertical_line() {
        // 10 mm of wall, then an arc of radius 60 mm: a circle over the first 15 mm would lean
        // the wall by about 9°; the straight run keeps it within 0.5° (the run takes in the
        // first millimetre or so of the arc, until its RMS reaches 5 µm).
        let p = MapParams::default();
        let pts = wall_then_arc(0.010, 0.06);
        let end = curve_end(&pts, true, &p).expect("an end").straightened();
        assert!(matches!(end.model, Model::Line(_)), "{:?}", end.model);
        let lean = end.dir.x.atan2(end.dir.y).to_degrees();
        assert!(end.dir.y > 0.0 && lean.abs() < 0.5, "the wall leans {lean}°");
        // A wall of 4 mm is shorter than 1.5 end reaches: the arc's circle models the end.
        let pts = wall_then_arc(0.004, 0.06);
        let (_, len) = straight_run(&pts, true, p.end_reach).expect("a run");
        assert!(len < STRAIGHT_RUN_REACHES * p.end_reach, "run {len}");
    }

    #[test]
    fn a_pure_arc_keeps_its_circle() {
        let p = MapParams::default();
        let pts: Vec<Point> = wall_then_arc(0.0, 0.06);
        let end = curve_end(&pts, true, &p).expect("an end");
        match end.model {
            Model::Circle(c) => assert!((c.radius - 0.06).abs() < 1e-6, "radius {}", c.radius),
            m => panic!("a line for an arc: {m:?}"),
        }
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

    /// A wall x = 0 felt for 4 cm whose points swing ±1.5 mm across it over its first 1.5 cm (a
    /// hand-held object ringing on its hold after the roller hit it): with the normal unturned
    /// it is one straight line at the wall; with the normal turning as the points do (a wavy
    /// surface) it is a curve.
    #[test]
    fn points_that_shift_with_the_normal_unturned_are_a_straight_face() {
        let face = |normal_turns: bool| {
            let mut f = FaceAcc::default();
            for k in 0..400 {
                let z = k as f64 * 1e-4;
                let swing =
                    if z < 0.015 { 0.0015 * (z * 2.0 * std::f64::consts::PI / 0.005).sin() } else { 0.0 };
                // The slope of the swing turns a wavy surface's normal by atan(dx/dz).
                let slope = if z < 0.015 {
                    0.0015 * 2.0 * std::f64::consts::PI / 0.005
                        * (z * 2.0 * std::f64::consts::PI / 0.005).cos()
                } else {
                    0.0
                };
                let phi = if normal_turns { slope.atan() } else { 0.0 };
                let c = Contact {
                    t: k as f64,
                    axis: pt(0.02 + swing, z),
                    point: pt(swing, z),
                    normal: Vector::new(phi.cos(), phi.sin()),
                    phi,
                    force: 10.0,
                    s_axis: z,
                };
                f.add(&c, 1e-4);
            }
            geometry(&f, &MapParams::default())
        };
        let g = face(false);
        assert!(g.straight);
        let Some(End { model: Model::Line(l), .. }) = g.start else { panic!("a line") };
        // The fit leans toward the swing's side a little (0.3° here): within 0.1 mm and 0.6°.
        assert!(l.point.x.abs() < 1e-4 && l.dir.x.abs() < 0.01, "{l:?}");
        assert!(!face(true).straight);
    }
}
