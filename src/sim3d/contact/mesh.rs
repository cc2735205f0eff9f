//! A triangle mesh ready for a ball's contacts ([`MeshLeaf`]): its face normals, the corner
//! normals of its smooth parts and the force shading that interpolates them, and a contact
//! candidate with one of its triangles ([`Candidate`]).

use crate::math::{Point3, Vector3};
use crate::scene::material::MERGE_ANGLE_DEG;
use parry3d_f64::shape::{TriMesh, Triangle};
use std::collections::HashMap;

/// A triangle mesh with the corner normals of its smooth parts.
#[derive(Clone)]
pub(super) struct MeshLeaf {
    /// The mesh, in its leaf's frame.
    pub(super) mesh: TriMesh,
    /// Per triangle, its outward unit normal.
    pub(super) face_normals: Vec<Vector3>,
    /// Per triangle, per corner, the averaged normal of the faces around that corner that turn
    /// by less than the merge angle from this one (Max's weights).
    pub(super) corner_normals: Vec<[Vector3; 3]>,
    /// Per triangle, across the edge opposite each corner, the neighbour on the same smooth
    /// patch (normals within the merge angle), if any.
    pub(super) neighbours: Vec<[Option<u32>; 3]>,
    /// Per triangle, its centroid and the radius about it that holds its vertices \[m\]: a cheap
    /// cull before projecting.
    pub(super) bounds: Vec<(Point3, f64)>,
}

impl MeshLeaf {
    /// Prepares `mesh`: its face normals, the corner normals of its smooth parts, each
    /// triangle's smooth neighbours and bounds.
    pub(super) fn new(mesh: TriMesh) -> Self {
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
    pub(super) fn shaded_normal(&self, mut f: u32, c: &Point3, mut n: Vector3) -> (Vector3, bool) {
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
    pub(super) fn smooth_edges(&self, f: u32, corners: &[usize]) -> bool {
        let across = &self.neighbours[f as usize];
        match corners {
            // neighbours[f][k] is across the edge opposite corner k.
            [a, b] => across[3 - a - b].is_some(),
            [k] => across[(k + 1) % 3].is_some() && across[(k + 2) % 3].is_some(),
            _ => true,
        }
    }

    /// Whether the corner normals at the corners `corners` of triangle `f` are smoothed.
    pub(super) fn smooth_at(&self, f: u32, corners: &[usize]) -> bool {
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
pub(super) struct Candidate {
    /// The triangle.
    pub(super) tri: u32,
    /// Mesh vertex indices of the closest feature (1 for a vertex, 2 for an edge, 3 for a face).
    pub(super) feature: [u32; 3],
    /// The triangle's corners (0, 1, 2) at the closest feature, as many as `feature` has.
    pub(super) corners: [usize; 3],
    /// How many of `feature` and `corners` count.
    pub(super) len: usize,
    /// The closest point of the triangle to the ball's centre.
    pub(super) point: Point3,
    /// Unit normal from that point to the centre (the face's when they coincide).
    pub(super) normal: Vector3,
    /// Penetration depth \[m\].
    pub(super) depth: f64,
}

impl Candidate {
    /// Whether its closest feature is the triangle's face (not an edge or a vertex).
    pub(super) fn is_face(&self) -> bool {
        self.len == 3
    }

    /// Whether triangle `b.tri` (of the mesh with triangles `idx`) has this one's closest feature
    /// (all of its vertices).
    pub(super) fn shares(&self, b: &Candidate, idx: &[[u32; 3]]) -> bool {
        self.feature[..self.len].iter().all(|x| idx[b.tri as usize].contains(x))
    }
}
