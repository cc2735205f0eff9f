//! The incremental segmenter: each contact sample labelled from how the normal turned, runs of
//! labels grown into faces and corner events.
//!
//! Each contact sample is labelled from how the normal turned over the last `scale` metres of
//! motion (a window that ends once the roller axis has travelled `scale`, or the normal has
//! turned by `scale / r`):
//! - **face**: the axis travelled, the normal barely turned;
//! - **convex**: the normal turned while the contact point stayed put — the roller wraps an edge
//!   (its axis swings on a circle of radius r around the edge);
//!   An object that moves with the push (hand-held) shifts its edge back as the normal turns:
//!   the contact point then moves against the axis, and that is convex too;
//! - **concave**: the normal turned while the axis stayed put — the force moves from one face to
//!   the next and the roller cannot reach into the corner; its contact points `a − r·n` are then
//!   phantoms in free space, and are not mapped.
//!
//! Runs of turning samples are events, the runs between them faces ([`super::accumulate`]);
//! [`Segmenter::finish`] hands them to [`super::assemble`], which makes the map.
//!
//! Cost per sample is bounded (a window of at most [`MAX_WINDOW`] samples). Memory does not grow
//! with the number of samples: a face keeps a point every `point_spacing` of contact travel, at
//! most [`super::accumulate::MAX_FACE_POINTS`] (then every other goes and the spacing doubles);
//! the map's samples are at most [`MAX_KEPT`] the same way; what grows is a few kilobytes per
//! corner.

use super::accumulate::{every_other, normalise, EventAcc, FaceAcc, Kept, Segment};
pub use super::accumulate::{Contact, Label};
use super::{assemble, MapParams};
use crate::map::model::ContourMap;
use crate::math::Point;
use std::collections::VecDeque;

/// Longest classification window \[samples\].
pub const MAX_WINDOW: usize = 512;
/// Most samples kept for the map's `samples`: past it, every other goes and the spacing doubles.
pub const MAX_KEPT: usize = 20_000;
/// Most samples waiting to be told face or event (a roller at rest inside an event).
const MAX_PENDING: usize = 4096;
/// A kept sample is due when the normal has turned this much since the last one \[deg\] (or the
/// axis has moved `sample_spacing`), so that corners keep their samples.
const KEEP_TURN: f64 = 3.0;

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
        // The window's oldest sample, found walking back (the indices are unique).
        let mut oldest = None;
        for (h, k) in self.history.iter().rev() {
            j = *k;
            oldest = Some(h);
            if c.s_axis - h.s_axis >= scale || self.r * (c.phi - h.phi).abs() >= scale {
                break;
            }
        }
        let Some(h) = oldest else { return (Label::Face, j) };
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
            // Neither stayed put, but the contact point moved against the axis: the surface
            // turned under the roller and shifted back as it turned. That is a convex corner of
            // an object that moves with the push — a hand-held one, its corner circling on the
            // radius d = F/k_hold round its rest place while the roller wraps it: the contact
            // point rest − d·n, the axis rest + (r − d)·n. Past d = 0.4 r neither signature
            // holds; on a face, a curve or a rigid corner the two move the same way or one
            // stays put.
            (false, false) if (c.point - h.point).dot(&(c.axis - h.axis)) < 0.0 => Label::Convex,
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
                    self.close(f);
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
                    self.close(done);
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

    /// A segment is complete: kept, without the room its vectors grew for (a long run's map
    /// holds hundreds of them).
    fn close(&mut self, mut s: Segment) {
        s.shrink_to_fit();
        self.segments.push(s);
    }

    fn commit_face(&mut self, c: &Contact) {
        let spacing = self.p.point_spacing;
        if let Some(Segment::Face(f)) = &mut self.current {
            f.add(c, spacing);
        }
    }

    fn keep(&mut self, c: &Contact) {
        let spacing = self.p.sample_spacing * f64::from(1u32 << self.kept_thinned.min(30));
        let turn = KEEP_TURN.to_radians() * f64::from(1u32 << self.kept_thinned.min(30));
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
        assemble::build(&self.p, self.r, normalise(self.segments), &mut self.kept, map)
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
