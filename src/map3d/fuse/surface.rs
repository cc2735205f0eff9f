//! The samples on the surface, as the height map and the cloud take them: which are on a flat
//! face ([`steady`]), a height-map row filled from its own sweep's contacts ([`fill_row`]), and
//! the cloud's thinning ([`thin`]).

use crate::map::model::round_len;
use crate::map3d::grid::STEEP_NZ;
use crate::map3d::model::HeightMap;
use crate::map3d::sweep::Contact3d;
use crate::math::Point3;

/// A contact is on a flat face ([`steady`]: it fills a node from another row, and comes first
/// in its own cell) only when the normals this many samples before and after it (about 5 mm of
/// travel) are within [`FILL_STEADY_DEG`] of its own: on a face flat enough (radius of
/// curvature over 140 mm) that its tangent plane, carried the up to r to the node, stays within
/// r²/2R = 1.4 mm of it. (A wrap's tangent plane, or a dome's, would be off by millimetres.)
const FILL_STEADY: usize = 50;
/// See [`FILL_STEADY`] \[deg\].
const FILL_STEADY_DEG: f64 = 2.0;

/// Whether contact `k` of `contacts` is on a flat face: the normals [`FILL_STEADY`] samples
/// before and after it within [`FILL_STEADY_DEG`] of its own.
pub(super) fn steady(contacts: &[Contact3d], k: usize) -> bool {
    let min_cos = FILL_STEADY_DEG.to_radians().cos();
    let n = contacts[k].normal;
    let (a, b) = (k.checked_sub(FILL_STEADY), contacts.get(k + FILL_STEADY));
    a.is_some_and(|a| contacts[a].normal.dot(&n) >= min_cos) && b.is_some_and(|b| b.normal.dot(&n) >= min_cos)
}

/// Fills the empty nodes of the height map's row at the sweep's `y` from the sweep's own
/// `contacts` seen from above (n_z ≥ [`STEEP_NZ`]) that lie beyond half a row
/// spacing (and within r) of the row: the one nearest the node in x (within half a node
/// spacing), by its tangent plane. On a face sloped across the sweeps the
/// contact lies r·n_y beside the sweep plane, beyond half a row spacing when |n_y| > 0.25 (a
/// roof sloped 37° across the sweeps: 11.6 mm), and falls in the next row's cell; the end
/// rows had none (the yawed house: 10% of its touchable nodes empty). Nodes with a value keep
/// it.
pub(super) fn fill_row(h: &mut HeightMap, y: f64, contacts: &[Contact3d], r: f64) {
    let j = ((y - h.y0) / h.dy).round();
    if !(j >= 0.0 && (j as usize) < h.ny) || h.nx == 0 {
        return;
    }
    let (row, yj) = (j as usize, h.y0 + j * h.dy);
    let mut best: Vec<Option<(f64, f64)>> = vec![None; h.nx];
    // Only the contacts that fell out of the row's cells (on a face sloped across the sweeps),
    // and on a flat face: their normal the same as those FILL_STEADY samples before and after.
    let out_of_row = |k: &usize| {
        let c = &contacts[*k];
        let off = (c.point.y - yj).abs();
        c.normal.z >= STEEP_NZ && off > h.dy / 2.0 && off <= r && steady(contacts, *k)
    };
    for c in (0..contacts.len()).filter(out_of_row).map(|k| &contacts[k]) {
        let i = ((c.point.x - h.x0) / h.dx).round();
        if !(i >= 0.0 && (i as usize) < h.nx) || h.z[row][i as usize].is_some() {
            continue;
        }
        let (i, (p, n)) = (i as usize, (c.point, c.normal));
        let x = h.x0 + i as f64 * h.dx;
        let z = p.z - (n.x * (x - p.x) + n.y * (yj - p.y)) / n.z;
        let d = (p.x - x).abs();
        if best[i].is_none_or(|b| d < b.0) {
            best[i] = Some((d, z));
        }
    }
    for (slot, b) in h.z[row].iter_mut().zip(best) {
        if let (None, Some((_, z))) = (*slot, b) {
            *slot = Some(round_len(z));
        }
    }
}

/// Contact samples thinned to one per `spacing` of contact-point travel: \[x, y, z, nx, ny, nz\].
pub(super) fn thin(contacts: &[Contact3d], spacing: f64, out: &mut Vec<[f64; 6]>) {
    let mut last: Option<Point3> = None;
    for c in contacts {
        if last.is_none_or(|l| (c.point - l).norm() >= spacing) {
            last = Some(c.point);
            let (p, n) = (c.point, c.normal);
            out.push([p.x, p.y, p.z, n.x, n.y, n.z].map(round_len));
        }
    }
}
