//! Convex edges seen in 3D: where the ball wraps an edge its contact point stays on the edge
//! while the normal turns about it. On an edge oblique to the sweep the contact slides along
//! the edge, and in the sweep's plane the wrap looks like a rounded crest (a ridge at 30° to the
//! sweep is an ellipse of semi-axes 2r and r there): the 2D mapper sees a curved face, not a
//! corner. In 3D the signature stays: between consecutive samples the contact point moves
//! (almost) only along the normal's rotation axis, |Δp − a(a·Δp)| ≤ signature·r·Δφ. A run of
//! such steps turning at least `min_turn` from its first normal to its last is a wrap.

use super::sweep::Contact3d;
use crate::math::Vector3;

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

/// Whether the step from `a` to `b` wraps an edge.
fn wraps(a: &Contact3d, b: &Contact3d, r: f64, signature: f64) -> bool {
    let axis = a.normal.cross(&b.normal);
    let turn = axis.norm().atan2(a.normal.dot(&b.normal));
    if turn < 1e-4 {
        return false;
    }
    let axis = axis / axis.norm();
    let d = b.point - a.point;
    (d - axis * axis.dot(&d)).norm() <= signature * r * turn
}

/// The wraps of a sweep's contacts (in time order) for a tool of radius `r`.
pub fn wraps_of(contacts: &[Contact3d], r: f64, signature: f64, min_turn: f64) -> Vec<Wrap> {
    let mut out = Vec::new();
    let mut k = 0;
    while k + 1 < contacts.len() {
        if !wraps(&contacts[k], &contacts[k + 1], r, signature) {
            k += 1;
            continue;
        }
        let first = k;
        while k + 1 < contacts.len() && wraps(&contacts[k], &contacts[k + 1], r, signature) {
            k += 1;
        }
        let last = k;
        let (na, nb) = (contacts[first].normal, contacts[last].normal);
        let turn = na.cross(&nb).norm().atan2(na.dot(&nb));
        if turn >= min_turn {
            let bisector: Vector3 = (na + nb).normalize();
            let middle = (first..=last)
                .max_by(|&i, &j| {
                    contacts[i].normal.dot(&bisector).total_cmp(&contacts[j].normal.dot(&bisector))
                })
                .expect("a non-empty run");
            out.push(Wrap { first, last, middle, turn });
        }
    }
    out
}
