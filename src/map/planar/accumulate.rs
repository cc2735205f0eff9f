//! What the segmenter labels and accumulates: contact samples ([`Contact`]) and what each is
//! ([`Label`]); faces (their contact points, forces and normals, thinned to a
//! bounded size), corner events (their votes and contact points), and the kept samples of the
//! map's `samples`.

use crate::math::{Point, Vector};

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

/// Most points a face keeps: past it, every other point goes and the spacing doubles.
pub const MAX_FACE_POINTS: usize = 4096;
/// Most contact points an event keeps (a roller at rest in a corner for half a minute at 250 Hz;
/// the corner's position is their median, which a longer stay would not move).
pub const MAX_EVENT_POINTS: usize = 8192;

/// Keeps the elements at even positions.
pub(super) fn every_other<T>(v: &mut Vec<T>) {
    let mut k = 0usize;
    v.retain(|_| {
        k += 1;
        k % 2 == 1
    });
}

#[derive(Clone, Debug, Default)]
pub(super) struct FaceAcc {
    pub(super) points: Vec<Point>,
    pub(super) forces: Vec<f64>,
    pub(super) normals: Vec<f64>,
    /// How many times the points were thinned (their spacing is `2^thinned` times the base).
    pub(super) thinned: u32,
    pub(super) first: Option<Contact>,
    pub(super) last: Option<Contact>,
    pub(super) samples: usize,
    pub(super) normal_sum: Vector,
}

impl FaceAcc {
    pub(super) fn add(&mut self, c: &Contact, spacing: f64) {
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

    pub(super) fn merge(&mut self, o: FaceAcc) {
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
    pub(super) fn length(&self) -> f64 {
        self.points.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
    }
}

#[derive(Clone, Debug)]
pub(super) struct EventAcc {
    pub(super) convex_votes: usize,
    pub(super) concave_votes: usize,
    pub(super) points: Vec<Point>,
    pub(super) first: Contact,
    pub(super) last: Contact,
}

impl EventAcc {
    pub(super) fn new(c: &Contact, label: Label) -> Self {
        let mut e = EventAcc { convex_votes: 0, concave_votes: 0, points: Vec::new(), first: *c, last: *c };
        e.add(c, label);
        e
    }

    pub(super) fn add(&mut self, c: &Contact, label: Label) {
        match label {
            Label::Convex => self.convex_votes += 1,
            Label::Concave => self.concave_votes += 1,
            Label::Face => {}
        }
        if self.points.len() < MAX_EVENT_POINTS {
            self.points.push(c.point);
        }
        self.last = *c;
    }

    pub(super) fn merge(&mut self, o: EventAcc) {
        self.convex_votes += o.convex_votes;
        self.concave_votes += o.concave_votes;
        let room = MAX_EVENT_POINTS.saturating_sub(self.points.len());
        self.points.extend(o.points.into_iter().take(room));
        self.last = o.last;
    }
}

#[derive(Clone, Debug)]
pub(super) enum Segment {
    Face(FaceAcc),
    Event(EventAcc),
}

impl Segment {
    /// Gives back the room its vectors hold beyond their contents.
    pub(super) fn shrink_to_fit(&mut self) {
        match self {
            Segment::Face(f) => {
                f.points.shrink_to_fit();
                f.forces.shrink_to_fit();
                f.normals.shrink_to_fit();
            }
            Segment::Event(e) => e.points.shrink_to_fit(),
        }
    }
}

/// A kept sample for the map's `samples` and the phantom bookkeeping.
#[derive(Clone, Copy, Debug)]
pub(super) struct Kept {
    pub(super) c: Contact,
    pub(super) mapped: bool,
}

/// Makes the segment list alternate face, event, face, ..., starting and ending with a face.
pub(super) fn normalise(segments: Vec<Segment>) -> Vec<Segment> {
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
