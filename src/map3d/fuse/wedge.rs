//! The ball wedged between two surfaces: which samples are of it ([`wedged`]: its point lies in
//! the gap, on neither surface), and their runs that turn from one surface to the other
//! ([`Wedge`], [`wedges_of`]: a concave corner).

use super::crease::angle_deg;
use crate::map3d::sweep::Contact3d;

/// A run of samples of a ball wedged between two surfaces, turning from one to the other.
#[derive(Clone, Copy, Debug)]
pub(in crate::map3d) struct Wedge {
    /// Index of its first sample.
    pub first: usize,
    /// Index of its last sample.
    pub last: usize,
    /// The turn from the sample before it to the one after it \[rad\].
    pub turn: f64,
}

/// Runs of wedged samples (gaps of up to [`WEDGE_GAP`] samples bridged) whose normal turns at
/// least `min_turn` from the sample before the run to the one after it.
pub(in crate::map3d) fn wedges_of(contacts: &[Contact3d], wedged: &[bool], min_turn: f64) -> Vec<Wedge> {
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
/// the table (docs/design-3d.md: the plane z = 0; its centre at most [`ON_TABLE`] above r) whose
/// force leans more than [`TABLE_TILT_DEG`] from the vertical touches something else too (a
/// block's vertical corner it passes beside: neither test above sees it, the centre moves on
/// while the force turns about a vertical axis).
pub(in crate::map3d) fn wedged(contacts: &[Contact3d], r: f64) -> Vec<bool> {
    let centre = |c: &Contact3d| c.point + c.normal * r;
    let min_cos = WEDGE_HALF_TURN_DEG.to_radians().cos();
    let n = contacts.len();
    let still = held_still(contacts, r);
    let turns = crate::map3d::turns::Turns::new(contacts);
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
pub(super) fn on_table_and_more(c: &Contact3d, r: f64) -> bool {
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
