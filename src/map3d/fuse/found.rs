//! A sweep's corner candidates before their faces are fitted ([`Found`]), in time order: its 2D
//! map's discontinuities (a convex one with the span of the 3D wraps that are it), the wraps
//! that are none of them, and the wedges the 2D map has not (step 2 of the fusion).

use super::wedge::{wedges_of, Wedge};
use crate::map::{ContourMap, CornerKind};
use crate::map3d::sweep::Contact3d;
use crate::map3d::wrap::{wrap_over, Wrap};
use crate::map3d::Map3dParams;
use crate::math::Point3;

/// A wrap this close to a convex corner of the 2D map is that corner \[m\] (at 3 mm, an unseen
/// scene of yawed blocks and ridges, `tests/scenes3d/tent.json`, matched 11 of its 17 crossed
/// creases with Method 1 instead of 15: one crease found twice, as a corner and as a wrap).
const SAME_CORNER: f64 = 0.016;

/// A corner of a sweep before its faces are fitted: from the 2D map (its discontinuity, with
/// the span of the 3D wraps that are it, for a convex one), from a 3D wrap, or from a run of
/// wedged samples (a concave corner the 2D map has not).
pub(super) enum Found {
    /// Discontinuity `.0` of the 2D map, with the span of the 3D wraps that are it.
    Planar(usize, Option<Wrap>),
    /// A 3D wrap that is no corner of the 2D map.
    Wrap(Wrap),
    /// A run of wedged samples that is no concave corner of the 2D map.
    Wedge(Wedge),
}

/// A candidate with its start and end times: (start, end, what).
pub(super) type Candidate = (f64, f64, Found);

/// Which discontinuity of the 2D map `m` (its corners lifted to `lifted`) each of the `wraps` on
/// the contacts `c` is, when it is one: a convex corner within the wrap's time span (give or
/// take `max_gap`) or within [`SAME_CORNER`] of its middle; of those, the nearest in time.
fn owners(
    m: &ContourMap,
    c: &[Contact3d],
    wraps: &[Wrap],
    lifted: &[Point3],
    p: &Map3dParams,
) -> Vec<Option<usize>> {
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
    wraps.iter().map(owner).collect()
}

/// The corner candidates of a sweep (its 2D map `m`, its corners lifted to `lifted`, its
/// contacts `c` with their `wraps` and `wedged` samples), sorted by their start times.
pub(super) fn candidates(
    m: &ContourMap,
    c: &[Contact3d],
    wraps: &[Wrap],
    wedged: &[bool],
    lifted: &[Point3],
    p: &Map3dParams,
) -> Vec<Candidate> {
    let owners = owners(m, c, wraps, lifted, p);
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
    let mut found: Vec<Candidate> = m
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
    found
}

/// Where each candidate is before its faces are fitted: a 2D corner lifted (`lifted`), a wrap's
/// middle contact, a wedge's middle sample.
pub(super) fn anchors(found: &[Candidate], lifted: &[Point3], c: &[Contact3d]) -> Vec<Point3> {
    let anchor = |f: &Found| match f {
        Found::Planar(j, _) => lifted[*j],
        Found::Wrap(w) => c[w.middle].point,
        Found::Wedge(w) => c[(w.first + w.last) / 2].point,
    };
    found.iter().map(|f| anchor(&f.2)).collect()
}
