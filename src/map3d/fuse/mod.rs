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
//!
//! The files, by step: `lift` runs steps 0–3 for one sweep, with `lifter` (1), `found` (2) and
//! `corners` (3) over `faces` (a corner's faces), `wedge` (the wedged ball) and `crease` (the
//! geometry of an edge); `edges` is step 4, `surface` the samples of step 5; [`fuse()`] runs them.

mod corners;
mod crease;
mod edges;
mod faces;
mod found;
mod lift;
mod lifter;
mod surface;
mod wedge;

pub use faces::Side;
#[cfg(test)]
pub(super) use wedge::{wedged, wedges_of};

use super::dent::residual_limit;
use super::grid::{contours, height_map};
use super::model::{Discontinuity3d, Map3d, SweepMap, Tool3dInfo, FORMAT, VERSION};
use super::sweep::{Contact3d, SweepResult};
use super::Map3dParams;
use crate::map::model::round_len;
use crate::map::Source;
use crate::math::{Point3, Vector3};
use crate::robot::Tool;
use corners::Corner3;
use edges::{edge, link, round_p3};
use lift::{lift_sweep, Lifted, SweepWraps};
use surface::{fill_row, steady, thin};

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
