//! The ball's contacts: with a convex shape (the centre projected onto it), and with a triangle
//! mesh ([`ball_mesh`]: one per local minimum of the distance, its normal force-shaded where
//! the mesh is smooth).

use super::force::Contact3;
use super::mesh::{Candidate, MeshLeaf};
use super::scratch::{near_triangles, Scratch};
use crate::math::{Point3, Vector3};
use crate::scene::material::MERGE_ANGLE_DEG;
use parry3d_f64::math::Isometry;
use parry3d_f64::query::PointQueryWithLocation;
use parry3d_f64::shape::{Shape, TrianglePointLocation};

/// The contact of a ball (centre `centre`, radius `r`, world) with a convex shape at `pose`.
pub(super) fn ball_convex(
    index: usize,
    pose: &Isometry<f64>,
    shape: &dyn Shape,
    centre: &Point3,
    r: f64,
) -> Option<Contact3> {
    let c = pose.inverse_transform_point(centre);
    let proj = shape.project_local_point(&c, false);
    let d = c - proj.point;
    let dist = d.norm();
    let (normal, depth) = if proj.is_inside {
        let n = if dist > 1e-12 { -d / dist } else { local_normal(shape, &proj.point)? };
        (n, r + dist)
    } else {
        if dist >= r {
            return None;
        }
        let n = if dist > 1e-12 { d / dist } else { local_normal(shape, &proj.point)? };
        (n, r - dist)
    };
    let normal = pose.rotation * normal;
    Some(Contact3 { solid: index, point: pose * proj.point, normal, depth, at: centre - normal * r })
}

/// The outward normal of `shape` at its boundary point `p` (local).
fn local_normal(shape: &dyn Shape, p: &Point3) -> Option<Vector3> {
    let (_, feature) = shape.project_local_point_and_get_feature(p);
    shape.feature_normal_at_point(feature, p).map(|n| n.into_inner())
}

/// The contacts of a ball (world centre `centre`, radius `r`) with a mesh at `pose`, one per
/// local minimum of the distance, into `scratch.found`.
pub(super) fn ball_mesh(
    (index, leaf): (usize, usize),
    pose: &Isometry<f64>,
    m: &MeshLeaf,
    centre: &Point3,
    r: f64,
    scratch: &mut Scratch,
) {
    let c = pose.inverse_transform_point(centre);
    let Scratch { candidates, found, shaded, near_cache } = scratch;
    let near = near_triangles(near_cache, (index, leaf), &m.mesh, &c, &Vector3::repeat(r));
    candidates.clear();
    for &t in near.iter() {
        if let Some(a) = candidate(m, t, &c, r) {
            candidates.push(a);
        }
    }
    let idx = m.mesh.indices();
    let first = found.len();
    shaded.clear();
    for a in candidates.iter() {
        // An edge or vertex point is a contact only where no triangle around it comes closer.
        if !a.is_face()
            && candidates.iter().any(|b| b.tri != a.tri && b.depth > a.depth + 1e-12 && a.shares(b, idx))
        {
            continue;
        }
        let (n_local, inside) = if is_smooth(m, a, candidates) {
            m.shaded_normal(a.tri, &c, a.normal)
        } else {
            (a.normal, false)
        };
        let normal = pose.rotation * n_local;
        found.push(Contact3 {
            solid: index,
            point: pose * a.point,
            normal,
            depth: a.depth,
            at: centre - normal * r,
        });
        shaded.push((a.point, inside));
    }
    drop_stuck_borders(found, first, shaded);
    if found.len() == first {
        found.extend(pushed_out(index, pose, m, &c, centre, r));
    }
}

/// The contact candidate of a ball centred at `c` (local), radius `r`, with triangle `t` of `m`:
/// its closest point and the feature (face, edge, vertex) it lies on. None when out of reach, or
/// behind the face (inside the solid).
fn candidate(m: &MeshLeaf, t: u32, c: &Point3, r: f64) -> Option<Candidate> {
    // The ball meets the facet's plane in a disc of radius ρ = √(r² − d²) around the
    // centre's foot; the facet lies within `radius` of its centroid in that plane. Neither
    // near enough to the other: out of reach (or behind the face: inside the solid).
    let (b, radius) = m.bounds[t as usize];
    let (to, nf) = (c - b, m.face_normals[t as usize]);
    let d = to.dot(&nf);
    let (rho2, apart2) = (r * r - d * d, to.norm_squared() - d * d);
    if d < 0.0 || rho2 <= 0.0 || apart2 >= rho2 + radius * (2.0 * rho2.sqrt() + radius) {
        return None;
    }
    let tri = m.mesh.triangle(t);
    let (proj, loc) = tri.project_local_point_and_get_location(c, false);
    let d = c - proj.point;
    let dist = d.norm();
    let nf = m.face_normals[t as usize];
    if dist >= r || d.dot(&nf) < 0.0 {
        return None; // out of reach, or behind the face (inside the solid)
    }
    let v = m.mesh.indices()[t as usize];
    let (feature, corners, len) = match loc {
        TrianglePointLocation::OnVertex(k) => ([v[k as usize]; 3], [k as usize; 3], 1),
        TrianglePointLocation::OnEdge(0, _) => ([v[0], v[1], 0], [0, 1, 1], 2),
        TrianglePointLocation::OnEdge(1, _) => ([v[1], v[2], 0], [1, 2, 2], 2),
        TrianglePointLocation::OnEdge(_, _) => ([v[0], v[2], 0], [0, 2, 2], 2),
        _ => (v, [0, 1, 2], 3),
    };
    let normal = if dist > 1e-12 { d / dist } else { nf };
    Some(Candidate { tri: t, feature, corners, len, point: proj.point, normal, depth: r - dist })
}

/// Whether candidate `a` (of `candidates`, with mesh `m`) is on the smooth surface, its normal
/// shaded: on a face; on an edge or vertex whose corner normals are smoothed, with a smooth
/// neighbour across each edge there, and no facet around it turning sharply away (a rim vertex
/// is shared by side facets, smoothed together, and the top's, 90° off).
fn is_smooth(m: &MeshLeaf, a: &Candidate, candidates: &[Candidate]) -> bool {
    let idx = m.mesh.indices();
    let sharp_around = || {
        let nf = m.face_normals[a.tri as usize];
        candidates.iter().any(|b| {
            b.tri != a.tri
                && a.shares(b, idx)
                && m.face_normals[b.tri as usize].dot(&nf) < MERGE_ANGLE_DEG.to_radians().cos()
        })
    };
    a.is_face()
        || (m.smooth_at(a.tri, &a.corners[..a.len])
            && m.smooth_edges(a.tri, &a.corners[..a.len])
            && !sharp_around())
}

/// Of the contacts `found[first..]` (with their `shaded` points): a shared edge or vertex is
/// found once per triangle around it; where the shading of one of them met its facet inside,
/// that one is the smooth surface's answer, and the others (stuck at their borders) go.
fn drop_stuck_borders(found: &mut Vec<Contact3>, first: usize, shaded: &[(Point3, bool)]) {
    let mut k = 0;
    found.retain(|_| {
        k += 1;
        if k <= first {
            return true;
        }
        let (p, inside) = shaded[k - first - 1];
        inside || !shaded.iter().any(|&(q, i)| i && q == p)
    });
}

/// The contact of a ball whose centre `c` (local; `centre` in the world) went inside the mesh
/// `m` (a far too deep penetration): out through the closest point. None when the mesh has no
/// inside (no pseudo-normals) or the centre is not in it.
fn pushed_out(
    index: usize,
    pose: &Isometry<f64>,
    m: &MeshLeaf,
    c: &Point3,
    centre: &Point3,
    r: f64,
) -> Option<Contact3> {
    if !(m.mesh.pseudo_normals().is_some() && m.mesh.local_aabb().contains_local_point(c)) {
        return None;
    }
    let (proj, _) = m.mesh.project_local_point_and_get_location(c, false);
    if !proj.is_inside {
        return None;
    }
    let d = proj.point - c;
    let dist = d.norm();
    let normal = pose.rotation * d.try_normalize(1e-12)?;
    Some(Contact3 {
        solid: index,
        point: pose * proj.point,
        normal,
        depth: r + dist,
        at: centre - normal * r,
    })
}
