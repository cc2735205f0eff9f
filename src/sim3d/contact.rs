//! Contacts of the 3D tool (a ball or a roller cylinder) against the scene's solids, and the
//! penalty forces they make.
//!
//! Geometry goes through parry3d-f64. Each solid is prepared once ([`ContactSolid`]): its world
//! [`Aabb`] (the broad phase: a solid whose box is farther than the tool's reach costs one box
//! test) and its leaves — a convex shape (box, ball, cylinder, convex hull, ...), or a triangle
//! mesh; a compound's parts are leaves of the one solid.
//!
//! - Ball vs a convex leaf: the ball centre projected onto the shape (`PointQuery`, exact and
//!   cheap: a box is a clamp); one contact, normal from the closest point to the centre, or out
//!   through the closest boundary point when the centre went inside.
//! - Ball vs a mesh: the triangles near the ball from the mesh's BVH (searched with a 5 mm margin
//!   and reused until the tool has moved that far), the closest point of each
//!   with its feature (face, edge, vertex). An edge or vertex point counts only where no triangle
//!   around that feature comes closer (its Voronoi region: the ball wrapping a convex ridge
//!   feels one contact, not one per triangle around it).
//! - Roller vs anything: parry's GJK/EPA `query::contact` of the cylinder with each convex leaf
//!   or each near triangle.
//!
//! One contact per patch of surface, as in 2D: of the contacts with one solid, one whose normal
//! is within [`MERGE_ANGLE_DEG`] of a deeper one's is dropped. Faces meeting at more than that (a
//! box's foot, a table–object junction) keep one each, and they sum. A fine mesh also feels
//! smooth in direction (force shading, Morgenbesser & Srinivasan 1996): where the triangles
//! around a vertex turn by less than [`MERGE_ANGLE_DEG`] their normals are averaged into a corner
//! normal (with Max's weights, exact on a sphere), and a ball's contact normal is the corner normals interpolated where the ball's line
//! of action meets the facet (a short fixed-point iteration). On a sharp edge the corner normals
//! are the face normals, so sharp stays sharp. Depth stays the facet's (the force magnitude
//! varies by the facets' sagitta, as in 2D).
//!
//! Force per contact (normal n out of the solid toward the tool, penetration δ ≥ 0, its rate δ̇):
//! F_n = max(0, k·δ + c·δ̇), never pulling; plus the rolling resistance opposite the tangential
//! velocity v_t, −μ·F_n·tanh(|v_t| / v_reg)·v_t/|v_t|, the 2D model's constants.

use crate::math::{Point3, Vector3};
use crate::scene::material::{rolling_slip, MERGE_ANGLE_DEG};
use crate::scene::Material;
use crate::scene3d::Solid3d;
use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry3d_f64::math::Isometry;
use parry3d_f64::query::PointQueryWithLocation;
use parry3d_f64::shape::{Cylinder, Shape, SharedShape, TriMesh, Triangle, TrianglePointLocation};
use std::collections::HashMap;

pub use crate::robot::ROLLER_WIDTH;

/// The tool's contact geometry, centred on the tool point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ToolGeometry {
    /// A ball of this radius \[m\].
    Ball(f64),
    /// A cylinder of this radius \[m\] and width [`ROLLER_WIDTH`], axis along world y.
    Roller(f64),
}

impl ToolGeometry {
    /// Half the extent of the tool's bounding box along x, y, z \[m\].
    fn half_extents(&self) -> Vector3 {
        match *self {
            ToolGeometry::Ball(r) => Vector3::repeat(r),
            ToolGeometry::Roller(r) => Vector3::new(r, ROLLER_WIDTH / 2.0, r),
        }
    }

    /// The radius \[m\].
    pub fn radius(&self) -> f64 {
        match *self {
            ToolGeometry::Ball(r) | ToolGeometry::Roller(r) => r,
        }
    }
}

/// One contact between the tool and a solid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact3 {
    /// Index of the solid (in the order given to the simulator).
    pub solid: usize,
    /// The closest point of the solid's surface \[m\], world.
    pub point: Point3,
    /// Unit normal out of the solid toward the tool, world.
    pub normal: Vector3,
    /// Penetration depth δ ≥ 0 \[m\].
    pub depth: f64,
    /// Where the force acts on the tool \[m\], world: the tool's surface point (for a ball,
    /// centre − r·n, so a frictionless contact's force passes through the centre).
    pub at: Point3,
}

/// A triangle mesh with the corner normals of its smooth parts.
#[derive(Clone)]
struct MeshLeaf {
    mesh: TriMesh,
    /// Per triangle, its outward unit normal.
    face_normals: Vec<Vector3>,
    /// Per triangle, per corner, the averaged normal of the faces around that corner that turn
    /// by less than the merge angle from this one (Max's weights).
    corner_normals: Vec<[Vector3; 3]>,
    /// Per triangle, across the edge opposite each corner, the neighbour on the same smooth
    /// patch (normals within the merge angle), if any.
    neighbours: Vec<[Option<u32>; 3]>,
    /// Per triangle, its centroid and the radius about it that holds its vertices \[m\]: a cheap
    /// cull before projecting.
    bounds: Vec<(Point3, f64)>,
}

/// One queryable piece of a solid.
#[derive(Clone)]
enum Leaf {
    Convex { pose: Isometry<f64>, shape: SharedShape },
    Mesh { pose: Isometry<f64>, mesh: Box<MeshLeaf> },
}

/// A solid ready for contact queries.
#[derive(Clone)]
pub struct ContactSolid {
    leaves: Vec<Leaf>,
    aabb: Aabb,
    /// Its surface.
    pub material: Material,
}

impl ContactSolid {
    /// Prepares `solid` for queries.
    pub fn new(solid: &Solid3d) -> Self {
        let mut leaves = Vec::new();
        push_leaves(&solid.pose, &solid.shape, &mut leaves);
        ContactSolid { leaves, aabb: solid.shape.compute_aabb(&solid.pose), material: solid.material }
    }

    /// Its bounding box in the world.
    pub fn aabb(&self) -> &Aabb {
        &self.aabb
    }
}

fn push_leaves(pose: &Isometry<f64>, shape: &SharedShape, out: &mut Vec<Leaf>) {
    if let Some(c) = shape.as_compound() {
        for (p, s) in c.shapes() {
            push_leaves(&(pose * p), s, out);
        }
    } else if let Some(m) = shape.as_trimesh() {
        out.push(Leaf::Mesh { pose: *pose, mesh: Box::new(MeshLeaf::new(m.clone())) });
    } else {
        out.push(Leaf::Convex { pose: *pose, shape: shape.clone() });
    }
}

impl MeshLeaf {
    fn new(mesh: TriMesh) -> Self {
        let v = mesh.vertices();
        let tri = mesh.indices();
        let face_normals: Vec<Vector3> = tri
            .iter()
            .map(|t| {
                let n = (v[t[1] as usize] - v[t[0] as usize]).cross(&(v[t[2] as usize] - v[t[0] as usize]));
                n.try_normalize(0.0).unwrap_or_else(Vector3::z)
            })
            .collect();
        // Faces around each position (meshes from STL repeat vertices: group by position).
        let key = |p: &Point3| [p.x, p.y, p.z].map(|x| (x * 1e9).round() as i64);
        // Each face's share of a corner normal: Max's weight (e1 × e2)/(|e1|²·|e2|²) of the two
        // edges from the corner, exact for vertices on a sphere (N. Max, "Weights for computing
        // vertex normals from facet normals", J. Graphics Tools 4(2), 1999).
        let mut around: HashMap<[i64; 3], Vec<(u32, Vector3)>> = HashMap::new();
        for (f, t) in tri.iter().enumerate() {
            for k in 0..3 {
                let (a, b, c) = (v[t[k] as usize], v[t[(k + 1) % 3] as usize], v[t[(k + 2) % 3] as usize]);
                let (e1, e2) = (b - a, c - a);
                let w = e1.cross(&e2) / (e1.norm_squared() * e2.norm_squared()).max(f64::MIN_POSITIVE);
                around.entry(key(&a)).or_default().push((f as u32, w));
            }
        }
        let cos = MERGE_ANGLE_DEG.to_radians().cos();
        let corner_normals = tri
            .iter()
            .enumerate()
            .map(|(f, t)| {
                let nf = face_normals[f];
                [0, 1, 2].map(|k| {
                    let mut sum = Vector3::zeros();
                    for &(g, w) in &around[&key(&v[t[k] as usize])] {
                        if face_normals[g as usize].dot(&nf) > cos {
                            sum += w;
                        }
                    }
                    sum.try_normalize(0.0).unwrap_or(nf)
                })
            })
            .collect();
        let mut by_edge: HashMap<([i64; 3], [i64; 3]), Vec<u32>> = HashMap::new();
        let edge_key = |t: &[u32; 3], k: usize| {
            let (a, b) = (key(&v[t[(k + 1) % 3] as usize]), key(&v[t[(k + 2) % 3] as usize]));
            if a < b {
                (a, b)
            } else {
                (b, a)
            }
        };
        for (f, t) in tri.iter().enumerate() {
            for k in 0..3 {
                by_edge.entry(edge_key(t, k)).or_default().push(f as u32);
            }
        }
        let neighbours = tri
            .iter()
            .enumerate()
            .map(|(f, t)| {
                [0, 1, 2].map(|k| {
                    let on = &by_edge[&edge_key(t, k)];
                    let nf = face_normals[f];
                    on.iter().copied().find(|&g| g as usize != f && face_normals[g as usize].dot(&nf) > cos)
                })
            })
            .collect();
        let bounds = tri
            .iter()
            .map(|t| {
                let p = t.map(|i| v[i as usize]);
                let centre = Point3::from((p[0].coords + p[1].coords + p[2].coords) / 3.0);
                (centre, p.iter().map(|q| (q - centre).norm()).fold(0.0, f64::max))
            })
            .collect();
        MeshLeaf { mesh, face_normals, corner_normals, neighbours, bounds }
    }

    /// The shaded normal for a ball centred at `c` (local frame) touching triangle `f`, starting
    /// from the geometric normal `n`: the corner normals interpolated where the line from `c`
    /// along −n meets the facets, iterated toward the fixed point (each pass divides the error
    /// by about R/r on a sphere of radius R). Where that line leaves the facet across a smooth
    /// edge, the walk goes on on the neighbour; across a sharp one it stays clamped to the
    /// border. Also whether the line met a facet inside it at the last pass.
    fn shaded_normal(&self, mut f: u32, c: &Point3, mut n: Vector3) -> (Vector3, bool) {
        let (mut passes, mut walks, mut inside) = (0, 0, false);
        while passes < SHADING_PASSES {
            let tri = self.mesh.triangle(f);
            let nf = self.face_normals[f as usize];
            let along = n.dot(&nf);
            if along < 0.5 {
                break;
            }
            let q = c - n * ((c - tri.a).dot(&nf) / along);
            let b = barycentric(&tri, &q);
            let (k, least) =
                (0..3).map(|k| (k, b[k])).fold((0, f64::INFINITY), |a, x| if x.1 < a.1 { x } else { a });
            inside = least >= -1e-9;
            if !inside && walks < SHADING_WALKS {
                if let Some(g) = self.neighbours[f as usize][k] {
                    (f, walks) = (g, walks + 1);
                    continue;
                }
            }
            let cn = &self.corner_normals[f as usize];
            let [u, v, w] = clamped(b);
            n = (cn[0] * u + cn[1] * v + cn[2] * w).try_normalize(0.0).unwrap_or(nf);
            passes += 1;
        }
        (n, inside)
    }

    /// Whether every edge of triangle `f` at the feature with corners `corners` (an edge: its two
    /// corners; a vertex: the two edges there) has a smooth neighbour across it. A ball on a
    /// sharp edge (a cylinder's rim, where the side's corner normals are smoothed among the side
    /// facets but the edge turns 90° to the top) is not shaded: its normal is the edge's, from
    /// the edge to the ball's centre, not the side's interpolated one.
    fn smooth_edges(&self, f: u32, corners: &[usize]) -> bool {
        let across = &self.neighbours[f as usize];
        match corners {
            // neighbours[f][k] is across the edge opposite corner k.
            [a, b] => across[3 - a - b].is_some(),
            [k] => across[(k + 1) % 3].is_some() && across[(k + 2) % 3].is_some(),
            _ => true,
        }
    }

    /// Whether the corner normals at the corners `corners` of triangle `f` are smoothed.
    fn smooth_at(&self, f: u32, corners: &[usize]) -> bool {
        let nf = self.face_normals[f as usize];
        corners.iter().all(|&k| self.corner_normals[f as usize][k].dot(&nf) < 1.0 - 1e-12)
    }
}

/// Passes of the force-shading iteration, and steps to neighbouring facets it may take.
const SHADING_PASSES: usize = 4;
const SHADING_WALKS: usize = 8;

/// Barycentric coordinates of `q` (in the triangle's plane), weights of a, b, c.
fn barycentric(t: &Triangle, q: &Point3) -> [f64; 3] {
    let (e0, e1, d) = (t.b - t.a, t.c - t.a, q - t.a);
    let (d00, d01, d11) = (e0.dot(&e0), e0.dot(&e1), e1.dot(&e1));
    let (d20, d21) = (d.dot(&e0), d.dot(&e1));
    let den = d00 * d11 - d01 * d01;
    if den <= 0.0 {
        return [1.0 / 3.0; 3];
    }
    let v = (d11 * d20 - d01 * d21) / den;
    let w = (d00 * d21 - d01 * d20) / den;
    [1.0 - v - w, v, w]
}

/// Barycentric coordinates clamped to the triangle.
fn clamped(b: [f64; 3]) -> [f64; 3] {
    let b = b.map(|x| x.max(0.0));
    let s = b[0] + b[1] + b[2];
    b.map(|x| x / s)
}

/// A contact candidate with one triangle of a mesh (local frame).
#[derive(Clone, Copy, Debug)]
struct Candidate {
    tri: u32,
    /// Mesh vertex indices of the closest feature (1 for a vertex, 2 for an edge, 3 for a face).
    feature: [u32; 3],
    corners: [usize; 3],
    len: usize,
    point: Point3,
    normal: Vector3,
    depth: f64,
}

impl Candidate {
    fn is_face(&self) -> bool {
        self.len == 3
    }
}

/// Reusable buffers of the contact queries, so that a step allocates nothing in steady state.
#[derive(Clone, Debug, Default)]
pub struct Scratch {
    candidates: Vec<Candidate>,
    found: Vec<Contact3>,
    shaded: Vec<(Point3, bool)>,
    /// Per mesh leaf met so far, keyed by (solid, leaf): the triangles near a centre, found with
    /// [`NEAR_MARGIN`] to spare, reused while the tool stays within that margin (the BVH query
    /// costs more than the rest of a step).
    near_cache: Vec<NearCache>,
}

/// Triangles of one mesh leaf near a remembered tool centre.
#[derive(Clone, Debug)]
struct NearCache {
    key: (usize, usize),
    centre: Point3,
    triangles: Vec<u32>,
}

/// How far the tool may move before the near triangles are searched again \[m\].
const NEAR_MARGIN: f64 = 0.005;

/// The triangles of `mesh` whose boxes meet the box of half extents `h` around `c` (local),
/// from the cache of `key` where the tool has not moved more than [`NEAR_MARGIN`] since.
fn near_triangles<'a>(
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

/// Appends to `out` the contacts of `tool` centred at `centre` (world) with solid number
/// `index`, one per patch of its surface.
pub fn tool_contacts(
    index: usize,
    solid: &ContactSolid,
    tool: ToolGeometry,
    centre: &Point3,
    scratch: &mut Scratch,
    out: &mut Vec<Contact3>,
) {
    let h = tool.half_extents();
    let reach = Aabb::new(centre - h, centre + h);
    if !solid.aabb.intersects(&reach) {
        return;
    }
    scratch.found.clear();
    for (li, leaf) in solid.leaves.iter().enumerate() {
        match (leaf, tool) {
            (Leaf::Convex { pose, shape }, ToolGeometry::Ball(r)) => {
                if let Some(c) = ball_convex(index, pose, shape.as_ref(), centre, r) {
                    scratch.found.push(c);
                }
            }
            (Leaf::Mesh { pose, mesh }, ToolGeometry::Ball(r)) => {
                ball_mesh((index, li), pose, mesh, centre, r, scratch);
            }
            (Leaf::Convex { pose, shape }, ToolGeometry::Roller(r)) => {
                if let Some(c) = roller_convex(index, pose, shape.as_ref(), centre, r, &solid.aabb) {
                    scratch.found.push(c);
                }
            }
            (Leaf::Mesh { pose, mesh }, ToolGeometry::Roller(r)) => {
                let local = pose.inverse_transform_point(centre);
                let near = near_triangles(&mut scratch.near_cache, (index, li), &mesh.mesh, &local, &h);
                for &t in near {
                    let tri = mesh.mesh.triangle(t);
                    if let Some(c) = roller_convex(index, pose, &tri, centre, r, &solid.aabb) {
                        scratch.found.push(c);
                    }
                }
            }
        }
    }
    merge_patches(&scratch.found, out);
}

/// Keeps of `found` (one solid's contacts) those not shadowed by a deeper one within the merge
/// angle (ties: the first), appending them to `out`.
fn merge_patches(found: &[Contact3], out: &mut Vec<Contact3>) {
    let cos = MERGE_ANGLE_DEG.to_radians().cos();
    for (i, a) in found.iter().enumerate() {
        let shadowed = found.iter().enumerate().any(|(j, b)| {
            j != i && a.normal.dot(&b.normal) > cos && (b.depth > a.depth || (b.depth == a.depth && j < i))
        });
        if !shadowed {
            out.push(*a);
        }
    }
}

/// The contact of a ball (centre `centre`, radius `r`, world) with a convex shape at `pose`.
fn ball_convex(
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
fn ball_mesh(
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
    let idx = m.mesh.indices();
    for &t in near.iter() {
        // The ball meets the facet's plane in a disc of radius ρ = √(r² − d²) around the
        // centre's foot; the facet lies within `radius` of its centroid in that plane. Neither
        // near enough to the other: out of reach (or behind the face: inside the solid).
        let (b, radius) = m.bounds[t as usize];
        let (to, nf) = (c - b, m.face_normals[t as usize]);
        let d = to.dot(&nf);
        let (rho2, apart2) = (r * r - d * d, to.norm_squared() - d * d);
        if d < 0.0 || rho2 <= 0.0 || apart2 >= rho2 + radius * (2.0 * rho2.sqrt() + radius) {
            continue;
        }
        let tri = m.mesh.triangle(t);
        let (proj, loc) = tri.project_local_point_and_get_location(&c, false);
        let d = c - proj.point;
        let dist = d.norm();
        let nf = m.face_normals[t as usize];
        if dist >= r || d.dot(&nf) < 0.0 {
            continue; // out of reach, or behind the face (inside the solid)
        }
        let v = idx[t as usize];
        let (feature, corners, len) = match loc {
            TrianglePointLocation::OnVertex(k) => ([v[k as usize]; 3], [k as usize; 3], 1),
            TrianglePointLocation::OnEdge(0, _) => ([v[0], v[1], 0], [0, 1, 1], 2),
            TrianglePointLocation::OnEdge(1, _) => ([v[1], v[2], 0], [1, 2, 2], 2),
            TrianglePointLocation::OnEdge(_, _) => ([v[0], v[2], 0], [0, 2, 2], 2),
            _ => (v, [0, 1, 2], 3),
        };
        let normal = if dist > 1e-12 { d / dist } else { nf };
        candidates.push(Candidate {
            tri: t,
            feature,
            corners,
            len,
            point: proj.point,
            normal,
            depth: r - dist,
        });
    }
    let first = found.len();
    shaded.clear();
    for a in candidates.iter() {
        // An edge or vertex point is a contact only where no triangle around it comes closer.
        if !a.is_face() {
            let shares = |b: &Candidate| a.feature[..a.len].iter().all(|x| idx[b.tri as usize].contains(x));
            if candidates.iter().any(|b| b.tri != a.tri && b.depth > a.depth + 1e-12 && shares(b)) {
                continue;
            }
        }
        // On an edge or vertex, smooth only if no facet around it turns sharply away: a rim
        // vertex is shared by side facets (smoothed together) and the top's (90° off).
        let sharp_around = || {
            let nf = m.face_normals[a.tri as usize];
            let shares = |b: &Candidate| a.feature[..a.len].iter().all(|x| idx[b.tri as usize].contains(x));
            candidates.iter().any(|b| {
                b.tri != a.tri
                    && shares(b)
                    && m.face_normals[b.tri as usize].dot(&nf) < MERGE_ANGLE_DEG.to_radians().cos()
            })
        };
        let smooth = a.is_face()
            || (m.smooth_at(a.tri, &a.corners[..a.len])
                && m.smooth_edges(a.tri, &a.corners[..a.len])
                && !sharp_around());
        let (n_local, inside) = if smooth { m.shaded_normal(a.tri, &c, a.normal) } else { (a.normal, false) };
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
    // A shared edge or vertex is found once per triangle around it; where the shading of one of
    // them met its facet inside, that one is the smooth surface's answer, and the others (stuck
    // at their borders) go.
    let mut k = 0;
    found.retain(|_| {
        k += 1;
        if k <= first {
            return true;
        }
        let (p, inside) = shaded[k - first - 1];
        inside || !shaded.iter().any(|&(q, i)| i && q == p)
    });
    if found.len() == first
        && m.mesh.pseudo_normals().is_some()
        && m.mesh.local_aabb().contains_local_point(&c)
    {
        // The centre went inside (a far too deep penetration): out through the closest point.
        let (proj, _) = m.mesh.project_local_point_and_get_location(&c, false);
        if proj.is_inside {
            let d = proj.point - c;
            let dist = d.norm();
            if let Some(n) = d.try_normalize(1e-12) {
                let normal = pose.rotation * n;
                found.push(Contact3 {
                    solid: index,
                    point: pose * proj.point,
                    normal,
                    depth: r + dist,
                    at: centre - normal * r,
                });
            }
        }
    }
}

/// The contact of the roller (axis centre `centre`, radius `r`, world) with a convex shape at
/// `pose`; `extent` bounds the solid (for where a line contact's force acts).
fn roller_convex(
    index: usize,
    pose: &Isometry<f64>,
    shape: &dyn Shape,
    centre: &Point3,
    r: f64,
    extent: &Aabb,
) -> Option<Contact3> {
    let cylinder = Cylinder::new(ROLLER_WIDTH / 2.0, r); // parry's axis is local y: the world's
    let tool_pose = Isometry::translation(centre.x, centre.y, centre.z);
    let c = parry3d_f64::query::contact(pose, shape, &tool_pose, &cylinder, 0.0).ok()??;
    if c.dist >= 0.0 {
        return None;
    }
    let normal = c.normal1.into_inner();
    let mut at = c.point2;
    if normal.y.abs() < 1e-6 {
        // A line contact along the roller's generator: the force acts at the middle of the part
        // of the roller's width the solid spans.
        let (lo, hi) = (centre.y - ROLLER_WIDTH / 2.0, centre.y + ROLLER_WIDTH / 2.0);
        let (lo, hi) = (lo.max(extent.mins.y), hi.min(extent.maxs.y));
        if lo <= hi {
            at.y = (lo + hi) / 2.0;
        }
    }
    Some(Contact3 { solid: index, point: c.point1, normal, depth: -c.dist, at })
}

/// The force the surface exerts on the tool at one contact \[N\]: normal penalty force that
/// never pulls, plus the regularised rolling resistance. `v_rel` is the tool's velocity relative
/// to the solid \[m/s\]. Returns (force, normal force magnitude).
pub fn contact_force(c: &Contact3, m: &Material, v_rel: &Vector3) -> (Vector3, f64) {
    let f_n = m.normal_force(c.depth, -v_rel.dot(&c.normal));
    let v_t = v_rel - c.normal * v_rel.dot(&c.normal);
    let speed = v_t.norm();
    if speed == 0.0 || f_n == 0.0 {
        return (c.normal * f_n, f_n);
    }
    (c.normal * f_n - v_t * (m.friction * f_n * rolling_slip(speed) / speed), f_n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry3d_f64::shape::{Ball, Cuboid};
    use proptest::prelude::*;

    fn solid(shape: SharedShape, pose: Isometry<f64>) -> ContactSolid {
        ContactSolid::new(&Solid3d {
            name: "s".into(),
            shape,
            pose,
            material: Material::WOOD,
            mesh: (Vec::new(), Vec::new()),
        })
    }

    fn contacts(s: &ContactSolid, tool: ToolGeometry, c: Point3) -> Vec<Contact3> {
        let mut out = Vec::new();
        tool_contacts(0, s, tool, &c, &mut Scratch::default(), &mut out);
        out
    }

    /// A UV sphere of radius `radius` centred at the origin: `stacks` bands × `slices`, outward
    /// counter-clockwise triangles (2·slices·(stacks − 1) of them).
    fn uv_sphere(radius: f64, stacks: usize, slices: usize) -> TriMesh {
        use std::f64::consts::{PI, TAU};
        let mut v = vec![Point3::new(0.0, 0.0, radius)];
        for i in 1..stacks {
            let th = PI * i as f64 / stacks as f64;
            for j in 0..slices {
                let ph = TAU * j as f64 / slices as f64;
                v.push(Point3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()) * radius);
            }
        }
        v.push(Point3::new(0.0, 0.0, -radius));
        let bottom = (v.len() - 1) as u32;
        let at = |i: usize, j: usize| (1 + (i - 1) * slices + j % slices) as u32;
        let mut t = Vec::new();
        for j in 0..slices {
            t.push([0, at(1, j), at(1, j + 1)]);
            t.push([bottom, at(stacks - 1, j + 1), at(stacks - 1, j)]);
        }
        for i in 1..stacks - 1 {
            for j in 0..slices {
                t.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
                t.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
            }
        }
        TriMesh::with_flags(v, t, parry3d_f64::shape::TriMeshFlags::ORIENTED).unwrap()
    }

    #[test]
    fn uv_sphere_has_2000_outward_facets() {
        let m = uv_sphere(0.06, 26, 40);
        assert_eq!(m.num_triangles(), 2000);
        let leaf = MeshLeaf::new(m);
        for (f, n) in leaf.face_normals.iter().enumerate() {
            let centroid = leaf.mesh.triangle(f as u32).center();
            assert!(n.dot(&centroid.coords) > 0.0, "facet {f} faces inward");
        }
    }

    #[test]
    fn ball_on_a_box_face_edge_and_inside() {
        let b = solid(SharedShape::cuboid(0.1, 0.1, 0.05), Isometry::translation(0.0, 0.0, 0.05));
        // 1 mm into the top face at z = 0.1.
        let v = contacts(&b, ToolGeometry::Ball(0.02), Point3::new(0.02, 0.03, 0.119));
        assert_eq!(v.len(), 1);
        assert!((v[0].depth - 0.001).abs() < 1e-12 && (v[0].normal - Vector3::z()).norm() < 1e-12);
        assert!((v[0].point - Point3::new(0.02, 0.03, 0.1)).norm() < 1e-12);
        assert!((v[0].at - Point3::new(0.02, 0.03, 0.099)).norm() < 1e-12);
        // Wrapping the edge x = 0.1, z = 0.1 at 45°: one contact, normal (1, 0, 1)/√2.
        let d = 0.0195 / 2f64.sqrt();
        let v = contacts(&b, ToolGeometry::Ball(0.02), Point3::new(0.1 + d, 0.0, 0.1 + d));
        assert_eq!(v.len(), 1);
        assert!((v[0].normal - Vector3::new(1.0, 0.0, 1.0).normalize()).norm() < 1e-12);
        assert!((v[0].depth - 0.0005).abs() < 1e-12);
        // The centre 1 mm inside under the top: out through the top, δ = r + 1 mm.
        let v = contacts(&b, ToolGeometry::Ball(0.02), Point3::new(0.0, 0.0, 0.099));
        assert!((v[0].depth - 0.021).abs() < 1e-12 && (v[0].normal - Vector3::z()).norm() < 1e-12);
        // Far away: nothing.
        assert!(contacts(&b, ToolGeometry::Ball(0.02), Point3::new(0.0, 0.0, 0.2)).is_empty());
    }

    #[test]
    fn ball_on_a_meshed_box_matches_the_cuboid() {
        // The same box as a 12-triangle mesh: face, edge and corner contacts as the exact box's,
        // one each (the other triangles around an edge or a face's diagonal are not closer).
        let (vs, ts) = crate_box_mesh();
        let mesh = solid(SharedShape::new(TriMesh::new(vs, ts).unwrap()), Isometry::identity());
        let exact = solid(SharedShape::cuboid(0.1, 0.1, 0.05), Isometry::translation(0.0, 0.0, 0.05));
        let d = 0.0195 / 3f64.sqrt();
        for c in [
            Point3::new(0.0, 0.0, 0.119),
            Point3::new(0.05, 0.05, 0.1185), // over the top's diagonal
            Point3::new(0.1 + 0.0195 / 2f64.sqrt(), 0.02, 0.1 + 0.0195 / 2f64.sqrt()),
            Point3::new(0.1 + d, 0.1 + d, 0.1 + d), // a corner
            Point3::new(0.0, -0.1185, 0.03),        // a side
        ] {
            let (a, b) =
                (contacts(&mesh, ToolGeometry::Ball(0.02), c), contacts(&exact, ToolGeometry::Ball(0.02), c));
            assert_eq!(a.len(), 1, "{c:?}: {a:?}");
            assert!((a[0].normal - b[0].normal).norm() < 1e-9, "{c:?}");
            assert!((a[0].depth - b[0].depth).abs() < 1e-12, "{c:?}");
        }
    }

    /// An axis-aligned box [−0.1, 0.1] × [−0.1, 0.1] × [0, 0.1] as 12 outward triangles.
    fn crate_box_mesh() -> (Vec<Point3>, Vec<[u32; 3]>) {
        let v: Vec<Point3> = (0..8)
            .map(|i| {
                Point3::new(
                    if i & 1 == 0 { -0.1 } else { 0.1 },
                    if i & 2 == 0 { -0.1 } else { 0.1 },
                    if i & 4 == 0 { 0.0 } else { 0.1 },
                )
            })
            .collect();
        let t = vec![
            [0, 2, 1],
            [1, 2, 3], // bottom (−z)
            [4, 5, 6],
            [5, 7, 6], // top (+z)
            [0, 1, 4],
            [1, 5, 4], // −y
            [2, 6, 3],
            [3, 6, 7], // +y
            [0, 4, 2],
            [2, 4, 6], // −x
            [1, 3, 5],
            [3, 7, 5], // +x
        ];
        (v, t)
    }

    #[test]
    fn ball_in_a_meshed_concave_corner_touches_both_faces() {
        // An L-shaped step extruded along y, as a mesh: the ball sits in the inner corner at
        // x = 0.05, z = 0.05 (floor z = 0.05 for x < 0.05, wall x = 0.05 up to z = 0.1).
        let p = [[0.0, 0.0], [0.1, 0.0], [0.1, 0.1], [0.05, 0.1], [0.05, 0.05], [0.0, 0.05]];
        let mut v = Vec::new();
        for y in [-0.1, 0.1] {
            v.extend(p.iter().map(|q| Point3::new(q[0], y, q[1])));
        }
        let mut t: Vec<[u32; 3]> = Vec::new();
        for i in 0..6u32 {
            let j = (i + 1) % 6;
            t.push([i, j + 6, j]);
            t.push([i, i + 6, j + 6]);
        }
        // The end caps (y = −0.1 faces −y, y = +0.1 faces +y), as fans of convex pieces.
        for [a, b, c] in [[0u32, 1, 4], [1, 2, 3], [1, 3, 4], [0, 4, 5]] {
            t.push([a, b, c]);
            t.push([a + 6, c + 6, b + 6]);
        }
        let s = solid(SharedShape::new(TriMesh::new(v, t).unwrap()), Isometry::identity());
        let v = contacts(&s, ToolGeometry::Ball(0.02), Point3::new(0.0305, 0.0, 0.0695));
        assert_eq!(v.len(), 2, "{v:?}");
        let sum: Vector3 = v.iter().map(|c| c.normal).sum();
        assert!((sum - Vector3::new(-1.0, 0.0, 1.0)).norm() < 1e-9, "{sum:?}");
        assert!(v.iter().all(|c| (c.depth - 0.0005).abs() < 1e-12));
    }

    #[test]
    fn rolling_resistance_opposes_the_tangential_velocity() {
        let c = Contact3 {
            solid: 0,
            point: Point3::origin(),
            normal: Vector3::z(),
            depth: 1e-4,
            at: Point3::origin(),
        };
        let m = Material { stiffness: 1e5, damping: 0.0, friction: 0.01 };
        // Moving at 2 cm/s along (3, 4, 0)/5 and pressing in: μ·F_n = 0.1 N against it, and the
        // normal velocity does not enter the tangential part.
        let v = Vector3::new(0.012, 0.016, 0.0);
        let (f, n) = contact_force(&c, &m, &v);
        assert!((n - 10.0).abs() < 1e-9);
        let want = -v.normalize() * 0.1;
        assert!((f.xy() - want.xy()).norm() < 1e-12 && (f.z - 10.0).abs() < 1e-9, "{f:?}");
        // Slowly (0.5 mm/s): regularised, 0.1·tanh(0.5).
        let (f, _) = contact_force(&c, &m, &Vector3::new(0.0, -5e-4, 0.0));
        assert!((f.y - 0.1 * 0.5f64.tanh()).abs() < 1e-12, "{f:?}");
        // Leaving fast: no force at all.
        let m = Material { damping: 300.0, ..m };
        assert_eq!(contact_force(&c, &m, &Vector3::new(0.05, 0.0, 0.1)).0, Vector3::zeros());
    }

    #[test]
    fn roller_on_a_face_sloped_in_y_touches_at_its_rim() {
        // A slab turned 30° about x: its top normal n = (0, −sin 30°, cos 30°). The roller's
        // deepest point is on its +y rim, straight below the axis: (0, +w/2, −r) from the centre
        // (it minimises n·p). The contact normal is the face's, with its lateral part.
        let rot = Isometry::rotation(Vector3::x() * 30f64.to_radians());
        let s = solid(SharedShape::cuboid(0.2, 0.2, 0.05), rot * Isometry::translation(0.0, 0.0, -0.05));
        let n = Vector3::new(0.0, -0.5, 3f64.sqrt() / 2.0);
        // The centre placed so that the rim point is 0.5 mm into the plane through the origin.
        let (r, w) = (0.02, ROLLER_WIDTH);
        let rim = Vector3::new(0.0, w / 2.0, -r);
        let centre = Point3::origin() - rim + n * (-0.0005);
        let v = contacts(&s, ToolGeometry::Roller(r), centre);
        assert_eq!(v.len(), 1, "{v:?}");
        assert!((v[0].normal - n).norm() < 1e-6, "{:?}", v[0].normal);
        assert!((v[0].depth - 0.0005).abs() < 1e-6, "{}", v[0].depth);
        assert!((v[0].at - (centre + rim)).norm() < 1e-5, "{:?}", v[0].at);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]
        /// A ball pressed into a 2000-facet sphere mesh feels the force of the exact ball to 1° in
        /// direction, and to the facets' sagitta in magnitude, anywhere on the upper hemisphere.
        /// (A facet lies inside the sphere by up to its sagitta, 0.29 mm here: the depths tried
        /// are those at which the ball reaches the facets wherever it is.)
        #[test]
        fn a_fine_mesh_feels_like_the_exact_sphere(theta in 0.0f64..1.55, phi in 0.0f64..std::f64::consts::TAU, depth in 4e-4f64..3e-3) {
            let (big, r) = (0.06, 0.02);
            let centre = Point3::new(0.2, 0.0, 0.0);
            let pose = Isometry::translation(centre.x, centre.y, centre.z);
            let mesh = solid(SharedShape::new(uv_sphere(big, 26, 40)), pose);
            let exact = solid(SharedShape::new(Ball::new(big)), pose);
            let dir = Vector3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos());
            let c = centre + dir * (big + r - depth);
            let a = contacts(&mesh, ToolGeometry::Ball(r), c);
            let b = contacts(&exact, ToolGeometry::Ball(r), c);
            prop_assert_eq!(b.len(), 1);
            prop_assert!(a.len() == 1, "{} contacts: {:?}", a.len(), a);
            let angle = a[0].normal.angle(&b[0].normal).to_degrees();
            prop_assert!(angle < 1.0, "{angle}° off at θ {theta}, φ {phi}");
            // A facet lies inside the sphere by at most its sagitta: 9° slices → R(1 − cos 4.5°·…).
            let sag = big * (1.0 - (9f64.to_radians() / 2.0).cos() * (6.93f64.to_radians() / 2.0).cos());
            prop_assert!(a[0].depth <= b[0].depth + 1e-12 && a[0].depth >= b[0].depth - sag - 1e-12);
        }
    }

    #[test]
    fn ball_on_a_table_cuboid_and_a_box_side_sums_two_normals() {
        let table = solid(
            SharedShape::new(Cuboid::new(Vector3::new(0.5, 0.5, 0.05))),
            Isometry::translation(0.0, 0.0, -0.05),
        );
        let b = solid(SharedShape::cuboid(0.05, 0.1, 0.05), Isometry::translation(0.1, 0.0, 0.05));
        let c = Point3::new(0.05 - 0.0195, 0.0, 0.0195);
        let mut out = Vec::new();
        let mut s = Scratch::default();
        tool_contacts(0, &table, ToolGeometry::Ball(0.02), &c, &mut s, &mut out);
        tool_contacts(1, &b, ToolGeometry::Ball(0.02), &c, &mut s, &mut out);
        assert_eq!(out.len(), 2);
        assert!(
            (out[0].normal - Vector3::z()).norm() < 1e-12 && (out[1].normal + Vector3::x()).norm() < 1e-12
        );
    }
}
