//! One sweep in 3D: what is found on its contacts as measured ([`SweepWraps`], step 0 of the
//! fusion), then ([`lift_sweep`]) its contacts undented, its polyline lifted (step 1), its
//! corners found and placed with their faces (steps 2 and 3), and which of its contacts are on
//! the surface.

use super::corners::{merge_split_feet, Corner3, Placing};
use super::crease::wrap_axis;
use super::found::{anchors, candidates, Found};
use super::lifter::Lifter;
use super::wedge::{on_table_and_more, wedged};
use crate::map::CornerKind;
use crate::map3d::dent::{fit, undent, WrapFit};
use crate::map3d::sweep::{Contact3d, SweepResult};
use crate::map3d::wrap::{wraps_of, Wrap};
use crate::map3d::Map3dParams;
use crate::math::{Point, Point3};
use crate::robot::Tool;

/// A sweep lifted: its 3D polyline, its corners, which of its contacts are on the surface, its
/// contacts undented.
pub(super) type Lifted = (Vec<Point3>, Vec<Corner3>, Vec<bool>, Vec<Contact3d>);

/// What is found on a sweep's contacts as measured (c − r·n), before the dent is taken out:
/// its wraps, its wedged samples (a wedged ball's centre stands still; its normal mixes two
/// faces, so it is on neither), and the compliance fits of the wraps of an edge the sweeps
/// cross with the ball on that edge alone.
pub(super) struct SweepWraps {
    wraps: Vec<Wrap>,
    wedged: Vec<bool>,
    /// The compliance fits of its wraps (for the scan's residual limit).
    pub(super) fits: Vec<WrapFit>,
}

impl SweepWraps {
    /// What is found on sweep `s`, felt with a ball of radius `r`.
    pub(super) fn new(s: &SweepResult, r: f64, p: &Map3dParams) -> Self {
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
/// contacts with the dent of soft bodies taken out ([`crate::map3d::dent`]).
pub(super) fn lift_sweep(
    s: &SweepResult,
    found: &SweepWraps,
    limit: f64,
    tool: &Tool,
    p: &Map3dParams,
) -> Lifted {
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
    let found = candidates(m, c, wraps, wedged, &lifted, p);
    let anchors = anchors(&found, &lifted, c);
    let placing = Placing { m, c, wedged, lifted: &lifted, y: s.y, p };
    let mut corners = Vec::with_capacity(found.len());
    for (k, (_, _, what)) in found.iter().enumerate() {
        let Some(corner) = placing.corner(&found, &anchors, k) else { continue };
        // A corner of the 2D map moves its vertex of the polyline to where it is.
        if let Found::Planar(j, _) = *what {
            if let Some(v) = polyline.get_mut(m.discontinuities[j].vertex) {
                *v = corner.position;
            }
        }
        corners.push(corner);
    }
    let corners = merge_split_feet(corners);
    (polyline, corners, on_surface(wedged, wraps, raw, r), undented)
}

/// Which contacts are on the surface: those not `wedged` and those wrapping an edge (its
/// `wraps`), but none of a ball of radius `r` on the table touching something else as well (of
/// the contacts as measured, `raw`).
fn on_surface(wedged: &[bool], wraps: &[Wrap], raw: &[Contact3d], r: f64) -> Vec<bool> {
    let mut on: Vec<bool> = wedged.iter().map(|w| !w).collect();
    for w in wraps {
        on[w.first..=w.last].iter_mut().for_each(|x| *x = true);
    }
    // A wrap about a block's vertical corner from the table is a mixture of two contacts.
    for (x, k) in on.iter_mut().zip(raw) {
        *x &= !on_table_and_more(k, r);
    }
    on
}
