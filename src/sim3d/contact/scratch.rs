//! The reusable buffers of the contact queries ([`Scratch`]), with the cache of the mesh
//! triangles near the tool ([`near_triangles`]: the BVH query costs more than the rest of a
//! step).

use super::force::Contact3;
use super::mesh::Candidate;
use crate::math::{Point3, Vector3};
use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry3d_f64::shape::TriMesh;

/// Reusable buffers of the contact queries, so that a step allocates nothing in steady state.
#[derive(Clone, Debug, Default)]
pub struct Scratch {
    /// A ball's contact candidates with one mesh.
    pub(super) candidates: Vec<Candidate>,
    /// The contacts found with one solid, before the patches are merged.
    pub(super) found: Vec<Contact3>,
    /// Per mesh contact found, its closest point and whether its shading met its facet inside.
    pub(super) shaded: Vec<(Point3, bool)>,
    /// Per mesh leaf met so far, keyed by (solid, leaf): the triangles near a centre, found with
    /// [`NEAR_MARGIN`] to spare, reused while the tool stays within that margin (the BVH query
    /// costs more than the rest of a step).
    pub(super) near_cache: Vec<NearCache>,
}

/// Triangles of one mesh leaf near a remembered tool centre.
#[derive(Clone, Debug)]
pub(super) struct NearCache {
    key: (usize, usize),
    centre: Point3,
    triangles: Vec<u32>,
}

/// How far the tool may move before the near triangles are searched again \[m\].
const NEAR_MARGIN: f64 = 0.005;

/// The triangles of `mesh` whose boxes meet the box of half extents `h` around `c` (local),
/// from the cache of `key` where the tool has not moved more than [`NEAR_MARGIN`] since.
pub(super) fn near_triangles<'a>(
    cache: &'a mut Vec<NearCache>,
    key: (usize, usize),
    mesh: &TriMesh,
    c: &Point3,
    h: &Vector3,
) -> &'a [u32] {
    let i = match cache.iter().position(|e| e.key == key) {
        Some(i) => i,
        None => {
            cache.push(NearCache {
                key,
                centre: Point3::new(f64::INFINITY, 0.0, 0.0),
                triangles: Vec::new(),
            });
            cache.len() - 1
        }
    };
    let e = &mut cache[i];
    if (c - e.centre).amax() >= NEAR_MARGIN {
        let reach = Aabb::new(c - h, c + h).loosened(NEAR_MARGIN);
        e.centre = *c;
        e.triangles.clear();
        e.triangles.extend(mesh.bvh().intersect_aabb(&reach));
    }
    &e.triangles
}
