//! Convex edges seen in 3D: where the ball wraps an edge its contact point stays on the edge
//! while the normal turns about it. On an edge oblique to the sweep the contact slides along
//! the edge, and in the sweep's plane the wrap looks like a rounded crest (a ridge at 30° to the
//! sweep is an ellipse of semi-axes 2r and r there): the 2D mapper sees a curved face, not a
//! corner. In 3D the signature stays: while the normal turns by φ the contact point moves
//! (almost) only along the turn's axis a, |Δp − a(a·Δp)| ≤ signature·r·φ.
//!
//! The test is made over steps of [`STEP_TURN_DEG`], not from sample to sample: the samples are
//! kept every 0.1 mm, over which an oblique edge turns the normal by a few tenths of a degree,
//! no more than the force noise turns it; the axis of such a step is noise, and so is the
//! test. A run of steps that wrap, turning at least `min_turn` from its first normal to its
//! last, is a wrap.

use super::sweep::Contact3d;
use super::turns::Turns;
use crate::math::Vector3;

/// A step of the wrap test ends at the first sample whose normal is this far from the step's
/// first \[deg\] (realistic force noise turns a normal by about 0.2°) …
pub const STEP_TURN_DEG: f64 = 3.0;
/// … among this many samples after it (20 mm of path at the mapper's 0.1 mm spacing).
pub const STEP_WINDOW: usize = 200;

/// A run of contact samples wrapping a convex edge.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wrap {
    /// Index of its first sample.
    pub first: usize,
    /// Index of its last sample.
    pub last: usize,
    /// The sample whose normal is nearest the bisector of the first and last normals: where
    /// the ball is over the edge.
    pub middle: usize,
    /// The turn from the first normal to the last \[rad\].
    pub turn: f64,
}

/// The angle between two unit normals \[rad\].
fn angle(a: &Vector3, b: &Vector3) -> f64 {
    a.cross(b).norm().atan2(a.dot(b))
}

/// Whether the ball wraps an edge from `a` to `b`: its contact point moves across the axis the
/// normal turns about by at most `signature`·r·φ.
fn wraps(a: &Contact3d, b: &Contact3d, r: f64, signature: f64) -> bool {
    let axis = a.normal.cross(&b.normal);
    let turn = angle(&a.normal, &b.normal);
    let Some(axis) = axis.try_normalize(1e-12) else { return false };
    let d = b.point - a.point;
    (d - axis * axis.dot(&d)).norm() <= signature * r * turn
}

/// The end of the step from sample `k`, when it wraps: the first later sample (within
/// [`STEP_WINDOW`]) whose normal is [`STEP_TURN_DEG`] from k's.
fn step(turns: &Turns, contacts: &[Contact3d], k: usize, r: f64, signature: f64) -> Option<usize> {
    let end = turns.first_after(k, STEP_WINDOW, STEP_TURN_DEG.to_radians().cos())?;
    wraps(&contacts[k], &contacts[end], r, signature).then_some(end)
}

/// The wraps of a sweep's contacts (in time order) for a tool of radius `r`.
pub fn wraps_of(contacts: &[Contact3d], r: f64, signature: f64, min_turn: f64) -> Vec<Wrap> {
    let turns = Turns::new(contacts);
    let mut out = Vec::new();
    let mut k = 0;
    while k < contacts.len() {
        let Some(mut last) = step(&turns, contacts, k, r, signature) else {
            k += 1;
            continue;
        };
        let first = k;
        while let Some(next) = step(&turns, contacts, last, r, signature) {
            last = next;
        }
        k = last;
        let w = wrap_over(contacts, first, last);
        if w.turn >= min_turn {
            out.push(w);
        }
    }
    out
}

/// The wrap of samples `first..=last` (`first` ≤ `last` < `contacts.len()`): its turn, and its
/// middle, the sample whose normal is nearest the bisector of the first and last normals.
pub fn wrap_over(contacts: &[Contact3d], first: usize, last: usize) -> Wrap {
    let (na, nb) = (contacts[first].normal, contacts[last].normal);
    let bisector = (na + nb).try_normalize(1e-12).unwrap_or(na);
    let middle = (first..=last)
        .max_by(|&i, &j| contacts[i].normal.dot(&bisector).total_cmp(&contacts[j].normal.dot(&bisector)))
        .unwrap_or(first);
    Wrap { first, last, middle, turn: angle(&na, &nb) }
}
